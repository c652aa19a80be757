//! Segmenting a demonstration into its simple tasks (paper §4: "a complex task is
//! automatically segmented into several simpler tasks"): each reach–grasp–transfer–release
//! is one step, read from the objects seen at the key-frames and the hand's trajectory.
//!
//! An object is carried while its pose changes between two key-frames where it is seen; a
//! step is a maximal run of consecutive key-frame intervals in which the same object moves
//! (a transfer interrupted by a stop spans two intervals). Two steps are separated by an
//! interval where nothing moves (the withdraw and the next reach), so an object moved twice
//! in a row is two steps. A change of pose that the hand never came near (perception
//! mistaking one object for another under the arm) is no step: during a step the hand passes
//! within [`HAND_REACH`] of where the object was or where it went.
//!
//! Each step's key-frames follow the world's `truth.json` `steps`: `from` is the key-frame of
//! the rest before the step's reach (the start rest or the previous step's release), `to` the
//! key-frame where the object is first seen at its new place (the release).

use mimesis_core::scene::SceneObject;
pub use mimesis_perception::{HandSample, KeyframeObjects};

/// Largest distance (metres) between the palm centre and the carried object's centre at
/// some frame of its step: the palm holds the object from behind, its centre 12–16 cm from
/// the object's in the world's demos, so this leaves a margin.
pub const HAND_REACH: f64 = 0.22;

/// Displacement above which an object counts as moved (metres).
pub const MOVED_DISTANCE: f64 = 0.02;
/// Rotation above which an object counts as moved (radians), for symmetric-safe comparison
/// the shape's symmetry is not used: a pure rotation in place of more than this is a move.
pub const MOVED_ROTATION: f64 = 0.35;

/// Why no task could be read from a demonstration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnError {
    /// Fewer than two key-frames carry objects.
    #[error("the demonstration has {0} key-frame(s) with objects: at least a first and a last are needed to see what changed")]
    TooFewKeyframes(usize),
    /// Nothing moved.
    #[error("no detectable task: no object moved by more than {:.0} mm or {:.0}° between the first and the last key-frame (did the hand ever grasp?)", MOVED_DISTANCE * 1000.0, MOVED_ROTATION.to_degrees())]
    NothingMoved,
}

/// One simple task of a demonstration: a pick-and-place as the key-frames show it (not the
/// motor's Cartesian `Segment`).
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSegment {
    /// Id of the object carried.
    pub object: String,
    /// Key-frame of the rest before the step's reach.
    pub from: usize,
    /// Key-frame where the object is first seen at its new place.
    pub to: usize,
    /// The object before the step.
    pub initial: SceneObject,
    /// The object after it.
    pub final_object: SceneObject,
    /// Every object as last seen at or before `to` (the scene the step left behind; the
    /// carried object at its new place).
    pub scene_after: Vec<SceneObject>,
    /// Every object as last seen at or before the key-frame where the carried object was
    /// last seen at its old place (the scene the step started from).
    pub scene_before: Vec<SceneObject>,
}

/// Whether an object moved between two sightings: its centre by more than
/// [`MOVED_DISTANCE`], or its orientation by more than [`MOVED_ROTATION`] modulo its shape's
/// symmetry (a square's θ is only known up to a quarter turn, a circle's not at all:
/// perception may report either between two key-frames).
pub fn moved(a: &SceneObject, b: &SceneObject) -> bool {
    let d = (a.pose.x - b.pose.x).hypot(a.pose.y - b.pose.y);
    let rot = a
        .superellipse()
        .symmetry_period()
        .map_or(0.0, |p| mimesis_core::geom::angle_diff_mod(a.pose.theta, b.pose.theta, p));
    d > MOVED_DISTANCE || rot > MOVED_ROTATION
}

/// The objects as last seen at or before key-frame index `k`.
fn last_seen(kfs: &[&KeyframeObjects], k: usize) -> Vec<SceneObject> {
    let mut out: Vec<SceneObject> = Vec::new();
    for kf in kfs[..=k].iter().rev() {
        for o in &kf.objects {
            if !out.iter().any(|q| q.id == o.id) {
                out.push(o.clone());
            }
        }
    }
    out.sort_by(|a, b| a.id.cmp(&b.id));
    out
}

/// Whether the hand came within [`HAND_REACH`] of `a` or `b` between frames `f0` and `f1`.
/// An observation without hand samples gives no evidence against.
fn hand_came_near(
    hand: &[HandSample],
    f0: usize,
    f1: usize,
    a: &SceneObject,
    b: &SceneObject,
) -> bool {
    let mut any = false;
    for h in hand.iter().filter(|h| h.frame >= f0 && h.frame <= f1) {
        any = true;
        for o in [a, b] {
            if (h.x - o.pose.x).hypot(h.y - o.pose.y) <= HAND_REACH {
                return true;
            }
        }
    }
    !any
}

/// The steps of a demonstration, in the order they were done (see the module docs). Key-frames
/// without objects are ignored; `hand` may be empty.
pub fn segment(
    kfs: &[KeyframeObjects],
    hand: &[HandSample],
) -> Result<Vec<DemoSegment>, LearnError> {
    let kfs: Vec<&KeyframeObjects> = kfs.iter().filter(|k| !k.objects.is_empty()).collect();
    if kfs.len() < 2 {
        return Err(LearnError::TooFewKeyframes(kfs.len()));
    }
    let mut ids: Vec<String> =
        kfs.iter().flat_map(|k| k.objects.iter().map(|o| o.id.clone())).collect();
    ids.sort();
    ids.dedup();
    // Movement events: (object, key-frame index where last seen before, where seen after).
    struct Event {
        object: String,
        a: usize,
        b: usize,
        from: SceneObject,
        to: SceneObject,
    }
    let mut events: Vec<Event> = Vec::new();
    for id in &ids {
        let seen: Vec<(usize, &SceneObject)> = kfs
            .iter()
            .enumerate()
            .filter_map(|(k, kf)| kf.objects.iter().find(|o| o.id == *id).map(|o| (k, o)))
            .collect();
        let mut run: Option<Event> = None;
        for w in seen.windows(2) {
            let ((a, oa), (b, ob)) = (w[0], w[1]);
            if moved(oa, ob) {
                run = Some(match run.take() {
                    // Still moving since the last interval: one carry through a stop.
                    Some(mut e) if e.b == a => {
                        e.b = b;
                        e.to = ob.clone();
                        e
                    }
                    Some(e) => {
                        events.push(e);
                        Event { object: id.clone(), a, b, from: oa.clone(), to: ob.clone() }
                    }
                    None => Event { object: id.clone(), a, b, from: oa.clone(), to: ob.clone() },
                });
            } else if let Some(e) = run.take() {
                events.push(e);
            }
        }
        events.extend(run);
    }
    // A pose change the hand never came near is perception's, not the teacher's.
    events.retain(|e| {
        moved(&e.from, &e.to)
            && hand_came_near(hand, kfs[e.a].frame, kfs[e.b].frame, &e.from, &e.to)
    });
    if events.is_empty() {
        return Err(LearnError::NothingMoved);
    }
    events.sort_by_key(|e| (e.b, e.a));
    let mut out = Vec::with_capacity(events.len());
    let mut prev_to = 0usize;
    for e in events {
        out.push(DemoSegment {
            object: e.object.clone(),
            from: kfs[prev_to.min(e.a)].frame,
            to: kfs[e.b].frame,
            initial: e.from,
            final_object: e.to,
            scene_after: last_seen(&kfs, e.b),
            scene_before: last_seen(&kfs, e.a),
        });
        prev_to = e.b;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    fn obj(id: &str, x: f64, y: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a: 0.04, b: 0.025, m: 4.0 },
            pose: Pose { x, y, theta: 0.0 },
            color: Hsv { h: 120.0, s: 0.8, v: 0.8 },
        }
    }

    fn kf(frame: usize, objects: Vec<SceneObject>) -> KeyframeObjects {
        KeyframeObjects { frame, objects }
    }

    /// line_up by hand: ps2 next to ps1 (with a stop mid-transfer), then ps3 next to ps2.
    fn line_up() -> Vec<KeyframeObjects> {
        let a = obj("ps1", 0.5, 0.4);
        let b0 = obj("ps2", 0.2, 0.6);
        let c0 = obj("ps3", 0.9, 0.2);
        let b1 = obj("ps2", 0.59, 0.4);
        let c1 = obj("ps3", 0.68, 0.4);
        let mid = obj("ps2", 0.4, 0.5);
        vec![
            kf(10, vec![a.clone(), b0.clone(), c0.clone()]),
            kf(40, vec![a.clone(), b0.clone(), c0.clone()]), // grasp (hidden: carried over)
            kf(60, vec![a.clone(), mid, c0.clone()]),        // a stop while carrying
            kf(80, vec![a.clone(), b1.clone(), c0.clone()]), // release
            kf(120, vec![a.clone(), b1.clone(), c0.clone()]), // grasp of ps3
            kf(160, vec![a.clone(), b1.clone(), c1.clone()]), // release
            kf(200, vec![a, b1, c1]),
        ]
    }

    #[test]
    fn two_steps_with_a_stop() {
        let s = segment(&line_up(), &[]).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].object.as_str(), s[0].from, s[0].to), ("ps2", 10, 80));
        assert_eq!((s[1].object.as_str(), s[1].from, s[1].to), ("ps3", 80, 160));
        // The scene after step 1 has ps3 still at its start, ps2 at its new place.
        let c = s[0].scene_after.iter().find(|o| o.id == "ps3").unwrap();
        assert!((c.pose.x - 0.9).abs() < 1e-12);
        let b = s[0].scene_after.iter().find(|o| o.id == "ps2").unwrap();
        assert!((b.pose.x - 0.59).abs() < 1e-12);
    }

    #[test]
    fn the_same_object_moved_twice_is_two_steps() {
        let a0 = obj("ps1", 0.3, 0.3);
        let a1 = obj("ps1", 0.6, 0.3);
        let a2 = obj("ps1", 0.6, 0.6);
        let b = obj("ps2", 0.9, 0.6);
        let kfs = vec![
            kf(0, vec![a0.clone(), b.clone()]),
            kf(20, vec![a0, b.clone()]),
            kf(40, vec![a1.clone(), b.clone()]),
            kf(60, vec![a1, b.clone()]),
            kf(80, vec![a2.clone(), b.clone()]),
            kf(99, vec![a2, b]),
        ];
        let s = segment(&kfs, &[]).unwrap();
        assert_eq!(s.len(), 2);
        assert!(s.iter().all(|x| x.object == "ps1"));
        assert_eq!((s[1].from, s[1].to), (40, 80));
    }

    #[test]
    fn a_jump_far_from_the_hand_is_no_step() {
        let kfs = line_up();
        // The hand stays at the far edge, nowhere near ps3 (which moved in step 2).
        let mut hand: Vec<HandSample> = (0..=200)
            .map(|f| HandSample { frame: f, x: 0.25, y: 0.65, theta: 0.0, visible: true })
            .collect();
        let s = segment(&kfs, &hand).unwrap();
        assert_eq!(s.len(), 1, "only ps2 was near the hand");
        for h in hand.iter_mut().filter(|h| h.frame >= 120) {
            h.x = 0.85;
            h.y = 0.35;
        }
        assert_eq!(segment(&kfs, &hand).unwrap().len(), 2);
    }

    #[test]
    fn nothing_moved_and_too_few_keyframes() {
        let o = obj("ps1", 0.3, 0.3);
        assert_eq!(
            segment(&[kf(0, vec![o.clone()]), kf(5, vec![o.clone()])], &[]),
            Err(LearnError::NothingMoved)
        );
        assert_eq!(segment(&[kf(0, vec![o])], &[]), Err(LearnError::TooFewKeyframes(1)));
    }
}
