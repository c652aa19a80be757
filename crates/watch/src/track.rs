//! Object identities across settled scenes. Pure Rust.
//!
//! The whole objects of a snapshot (outline nowhere against the arm or the image border) are
//! matched to every object seen so far — its latest whole appearance — by perception's
//! [`assign_ids`] (still objects by place and look, then moved ones by look), so an object
//! keeps its `ps<N>` id however often it is moved. The hand at rest hides objects in part:
//! a partly hidden detection within 3 cm of a known object that is not seen whole here is that
//! object, as last seen whole; one that looks like (colour) a known object missing here is
//! that object, with the fit of its visible outline (the moved object, still under the
//! fingers at the release); any other is left out of the scene with a warning, since a
//! trigger must not fire on an object read from half its outline. A known object missing
//! where the arm covers its place is carried over.

use mimesis_core::scene::SceneObject;
use mimesis_perception::identity::{assign_ids, colour_distance, id_number, position_distance};

/// Partly hidden detections within this distance of a known object are that object, metres.
pub const PARTIAL_MATCH_RADIUS: f64 = 0.03;

/// Colour difference below which a partly hidden detection is taken for a missing known
/// object (units of what perception's colours vary by: 20° of hue weighted by saturation,
/// 0.15 of saturation or value).
pub const PARTIAL_COLOUR_MATCH: f64 = 1.0;

/// The objects seen so far, with stable ids.
#[derive(Debug, Clone, Default)]
pub struct SceneTracker {
    /// Every object seen whole so far, at its latest whole appearance.
    known: Vec<SceneObject>,
    next: u64,
}

/// One snapshot's objects, before identities.
#[derive(Debug, Clone, Default)]
pub struct SnapshotObjects {
    /// Objects seen whole.
    pub whole: Vec<SceneObject>,
    /// Objects whose outline is partly hidden (by the arm or the image border).
    pub partial: Vec<SceneObject>,
}

impl SceneTracker {
    /// A tracker that has seen nothing.
    pub fn new() -> SceneTracker {
        SceneTracker { known: Vec::new(), next: 1 }
    }

    /// Every object seen whole so far, latest appearance, by id.
    pub fn known(&self) -> &[SceneObject] {
        &self.known
    }

    /// The snapshot's objects with ids, sorted by id. `covered(o)` says whether the arm covers
    /// the place of known object `o`; `warnings` receives what was carried over or left out.
    pub fn update(
        &mut self,
        snap: SnapshotObjects,
        covered: &dyn Fn(&SceneObject) -> bool,
        warnings: &mut Vec<String>,
    ) -> Vec<SceneObject> {
        let mut out = self.identify_whole(snap.whole);
        let present = |out: &[SceneObject], id: &str| out.iter().any(|o| o.id == id);
        // Partly hidden detections ↔ known objects not seen whole here, closest first.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (pi, p) in snap.partial.iter().enumerate() {
            for (ki, k) in self.known.iter().enumerate() {
                let d = position_distance(k, p);
                if !present(&out, &k.id) && d < PARTIAL_MATCH_RADIUS {
                    pairs.push((d, pi, ki));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut used = vec![false; snap.partial.len()];
        for (_, pi, ki) in pairs {
            let k = &self.known[ki];
            if used[pi] || present(&out, &k.id) {
                continue;
            }
            used[pi] = true;
            warnings.push(format!("{} partly hidden: taken as last seen whole", k.id));
            out.push(k.clone());
        }
        for (pi, p) in snap.partial.iter().enumerate().filter(|(i, _)| !used[*i]) {
            let same = self
                .known
                .iter()
                .filter(|k| !present(&out, &k.id))
                .map(|k| (colour_distance(k, p), k))
                .filter(|(d, _)| *d < PARTIAL_COLOUR_MATCH)
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match same {
                Some((_, k)) => {
                    let mut o = p.clone();
                    o.id = k.id.clone();
                    warnings.push(format!(
                        "{} partly hidden at ({:.3}, {:.3}) m: fitted on its visible outline",
                        o.id, o.pose.x, o.pose.y
                    ));
                    out.push(o);
                }
                None => warnings.push(format!(
                    "a partly hidden object at ({:.3}, {:.3}) m (detection {pi}) not seen whole before: left out of this scene",
                    p.pose.x, p.pose.y
                )),
            }
        }
        // Known objects wholly hidden by the arm.
        for k in &self.known {
            if !present(&out, &k.id) && covered(k) {
                warnings.push(format!("{} hidden by the hand: carried over", k.id));
                out.push(k.clone());
            }
        }
        out.sort_by_key(|o| id_number(&o.id));
        out
    }

    /// Ids for the whole objects (perception's [`assign_ids`] against the known objects),
    /// and the known objects updated.
    fn identify_whole(&mut self, whole: Vec<SceneObject>) -> Vec<SceneObject> {
        if self.known.is_empty() {
            let mut frames = vec![whole];
            assign_ids(&mut frames);
            let objs = frames.pop().unwrap_or_default();
            self.next = objs.iter().map(|o| id_number(&o.id)).max().unwrap_or(0) + 1;
            self.known = objs.clone();
            return objs;
        }
        // assign_ids numbers the first frame afresh (by position): map those ids back to the
        // known ones (the objects are the same values, so the pose finds them).
        let mut frames = vec![self.known.clone(), whole];
        assign_ids(&mut frames);
        let back: Vec<(String, String)> = frames[0]
            .iter()
            .filter_map(|o| {
                self.known
                    .iter()
                    .find(|k| k.pose == o.pose && k.shape == o.shape && k.color == o.color)
                    .map(|k| (o.id.clone(), k.id.clone()))
            })
            .collect();
        let mut objs = frames.pop().unwrap_or_default();
        for o in &mut objs {
            o.id = match back.iter().find(|(a, _)| *a == o.id) {
                Some((_, known)) => known.clone(),
                None => {
                    let id = format!("ps{}", self.next);
                    self.next += 1;
                    id
                }
            };
            match self.known.iter_mut().find(|k| k.id == o.id) {
                Some(k) => *k = o.clone(),
                None => self.known.push(o.clone()),
            }
        }
        objs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    fn obj(h: f64, a: f64, x: f64, y: f64) -> SceneObject {
        SceneObject {
            id: String::new(),
            shape: Shape { a, b: a * 0.7, m: 4.0 },
            pose: Pose { x, y, theta: 0.0 },
            color: Hsv { h, s: 0.85, v: 0.85 },
        }
    }

    fn ids(v: &[SceneObject]) -> Vec<(String, f64)> {
        v.iter().map(|o| (o.id.clone(), o.pose.x)).collect()
    }

    #[test]
    fn ids_hold_across_snapshots_and_moves() {
        let mut t = SceneTracker::new();
        let mut w = Vec::new();
        let none = |_: &SceneObject| false;
        let s1 = t.update(
            SnapshotObjects {
                whole: vec![obj(55.0, 0.04, 0.5, 0.3), obj(0.0, 0.04, 0.3, 0.3)],
                partial: vec![],
            },
            &none,
            &mut w,
        );
        assert_eq!(ids(&s1), vec![("ps1".into(), 0.3), ("ps2".into(), 0.5)]);
        // The yellow one (ps2) moves next to the red one, a new blue one appears left of all.
        let s2 = t.update(
            SnapshotObjects {
                whole: vec![
                    obj(220.0, 0.03, 0.1, 0.5),
                    obj(0.0, 0.04, 0.3, 0.3),
                    obj(55.0, 0.04, 0.38, 0.3),
                ],
                partial: vec![],
            },
            &none,
            &mut w,
        );
        assert_eq!(ids(&s2), vec![("ps1".into(), 0.3), ("ps2".into(), 0.38), ("ps3".into(), 0.1)]);
        assert!(w.is_empty(), "{w:?}");
    }

    #[test]
    fn hidden_objects_are_carried_or_left_out() {
        let mut t = SceneTracker::new();
        let mut w = Vec::new();
        t.update(
            SnapshotObjects {
                whole: vec![obj(55.0, 0.04, 0.5, 0.3), obj(0.0, 0.04, 0.3, 0.3)],
                partial: vec![],
            },
            &|_| false,
            &mut w,
        );
        // ps1 (red, 0.3) wholly under the hand; ps2 (yellow) partly hidden 1 cm off;
        // a green piece never seen whole.
        let covered = |o: &SceneObject| o.pose.x < 0.4;
        let s = t.update(
            SnapshotObjects {
                whole: vec![],
                partial: vec![obj(55.0, 0.03, 0.51, 0.3), obj(120.0, 0.03, 0.9, 0.6)],
            },
            &covered,
            &mut w,
        );
        assert_eq!(ids(&s), vec![("ps1".into(), 0.3), ("ps2".into(), 0.5)]);
        assert_eq!(w.len(), 3, "{w:?}");
        assert!(w[2].contains("ps1 hidden by the hand"), "{w:?}");
        assert!(w[1].contains("left out"), "{w:?}");
    }

    #[test]
    fn a_moved_object_under_the_fingers_keeps_its_id_by_colour() {
        let mut t = SceneTracker::new();
        let mut w = Vec::new();
        t.update(
            SnapshotObjects {
                whole: vec![obj(55.0, 0.04, 0.5, 0.3), obj(0.0, 0.04, 0.3, 0.3)],
                partial: vec![],
            },
            &|_| false,
            &mut w,
        );
        let s = t.update(
            SnapshotObjects {
                whole: vec![obj(0.0, 0.04, 0.3, 0.3)],
                partial: vec![obj(55.0, 0.03, 0.38, 0.3)],
            },
            &|_| false,
            &mut w,
        );
        assert_eq!(ids(&s), vec![("ps1".into(), 0.3), ("ps2".into(), 0.38)]);
    }
}
