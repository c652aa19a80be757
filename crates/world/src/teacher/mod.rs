//! The teacher: a person demonstrating a task with human-like motion.
//!
//! A demonstration is a [`Plan`] on the frame grid: rests (planned hand speed exactly zero)
//! and moves between them. Each move is a minimum-jerk (bell-shaped speed) segment with the
//! teacher's style: a curved path, sometimes an overshoot corrected by a second, overlapping
//! minimum-jerk sub-movement (Flash & Henis), durations that grow with distance. The hand
//! trembles slightly on top of the plan (tremor is not part of the planned speed). Rests
//! happen at the start, at the grasp, at the release, at the end and, for some teachers, where
//! a motion changes direction (a stop, possibly of zero length: one frame).
//!
//! Key-frames follow docs/formats.md: the middle frame of each rest (`start + (len − 1) / 2`).
//!
//! Motion labels are given in the teacher's view: the teacher stands at the far edge (y = 0.8)
//! facing the robot (−y). `move_forward` is away from the teacher's body (−y), `move_back`
//! towards it (+y), `move_left` towards the teacher's left (+x), `move_right` towards the
//! teacher's right (−x). A move's label is that of the dominant axis of its displacement.

mod motions;
mod plan;

pub use motions::{training_motions, LabelledMotion};
pub use plan::{Move, Phase, Piece, Plan, RestKind};

use plan::Builder;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::hand::{grasp_offset, hand_box, HandLook, HandPose};
use mimesis_core::geom::wrap_angle;
use mimesis_core::scene::{Hsv, Pose, SceneObject};

/// The motion labels, in the teacher's view (see the module docs).
pub const LABELS: [&str; 4] = ["move_forward", "move_back", "move_left", "move_right"];

/// The label of a displacement `(dx, dy)` in the table frame, in the teacher's view.
pub fn label_of(dx: f64, dy: f64) -> &'static str {
    if dy.abs() >= dx.abs() {
        if dy < 0.0 {
            "move_forward"
        } else {
            "move_back"
        }
    } else if dx > 0.0 {
        "move_left"
    } else {
        "move_right"
    }
}

/// The unit displacement direction of a label, table frame.
pub fn label_direction(label: &str) -> Option<[f64; 2]> {
    match label {
        "move_forward" => Some([0.0, -1.0]),
        "move_back" => Some([0.0, 1.0]),
        "move_left" => Some([1.0, 0.0]),
        "move_right" => Some([-1.0, 0.0]),
        _ => None,
    }
}

/// A teacher's personal style: what makes two seeds two different people.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Duration factor of moves (1 = average; larger is slower).
    pub slowness: f64,
    /// Path curvature: the path bulges sideways by this fraction of its length (signed).
    pub curvature: f64,
    /// Overshoot at the end of a move, as a fraction of its length.
    pub overshoot: f64,
    /// Tremor amplitude, metres.
    pub tremor: f64,
    /// Tremor frequencies (x, y), hertz.
    pub tremor_hz: [f64; 2],
    /// Tremor phases, radians.
    pub tremor_phase: [f64; 3],
    /// Mean pause at the grasp, seconds.
    pub grasp_pause: f64,
    /// Mean pause at the release, seconds.
    pub release_pause: f64,
    /// Rest before the first move, seconds.
    pub start_rest: f64,
    /// Rest after the last move, seconds.
    pub end_rest: f64,
    /// Probability that a reach or transfer goes in two legs with a stop where it turns.
    pub stop_prob: f64,
    /// How far the hand's direction deviates from the forearm's, radians.
    pub wrist_bias: f64,
    /// Gap the teacher leaves when putting an object next to another, metres.
    pub place_gap: f64,
    /// The hand's appearance.
    pub look: HandLook,
}

impl Style {
    /// The teacher of this seed.
    pub fn of_seed(seed: u64) -> Style {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(2);
        let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
        Style {
            slowness: rng.gen_range(0.8..1.35),
            curvature: sign * rng.gen_range(0.02..0.12),
            overshoot: if rng.gen_bool(0.6) { rng.gen_range(0.02..0.07) } else { 0.0 },
            tremor: rng.gen_range(0.0003..0.0012),
            tremor_hz: [rng.gen_range(7.0..11.0), rng.gen_range(7.0..11.0)],
            tremor_phase: [
                rng.gen_range(0.0..6.3),
                rng.gen_range(0.0..6.3),
                rng.gen_range(0.0..6.3),
            ],
            grasp_pause: rng.gen_range(0.25..0.9),
            release_pause: rng.gen_range(0.2..0.8),
            start_rest: rng.gen_range(0.4..0.9),
            end_rest: rng.gen_range(0.6..1.0),
            stop_prob: rng.gen_range(0.0..0.7),
            wrist_bias: rng.gen_range(-0.15..0.15),
            place_gap: rng.gen_range(0.012..0.028),
            look: HandLook {
                skin: Hsv {
                    h: rng.gen_range(10.0..20.0),
                    s: rng.gen_range(0.38..0.52),
                    v: rng.gen_range(0.70..0.80),
                },
                sleeve: Hsv {
                    h: rng.gen_range(214.0..226.0),
                    s: rng.gen_range(0.31..0.39),
                    v: rng.gen_range(0.27..0.33),
                },
                scale: rng.gen_range(0.92..1.08),
                shoulder: [rng.gen_range(0.45..0.75), 1.25],
            },
        }
    }

    /// The hand direction that is natural at a palm position: along the forearm (from the
    /// shoulder to the palm) plus the teacher's wrist bias.
    pub fn natural_theta(&self, x: f64, y: f64) -> f64 {
        (y - self.look.shoulder[1]).atan2(x - self.look.shoulder[0]) + self.wrist_bias
    }

    /// Tremor offset `(dx, dy, dθ)` at time `t` seconds.
    pub fn tremor_at(&self, t: f64) -> [f64; 3] {
        let w = std::f64::consts::TAU;
        let p = self.tremor_phase;
        [
            self.tremor * (w * self.tremor_hz[0] * t + p[0]).sin(),
            self.tremor * (w * self.tremor_hz[1] * t + p[1]).sin(),
            0.004 * (w * 0.5 * (self.tremor_hz[0] + self.tremor_hz[1]) * t + p[2]).sin(),
        ]
    }
}

/// One pick-and-place step of a [`Demonstration`]: which object the hand carried, how, and
/// when.
#[derive(Debug, Clone, PartialEq)]
pub struct CarryStep {
    /// Index of the moved object in the scene.
    pub moved: usize,
    /// The object's pose relative to the hand while carried: `(u, v, dθ)` in the hand frame.
    pub grip: [f64; 3],
    /// Key-frame of the rest before the step's reach (the start rest or the previous step's
    /// release).
    pub from_frame: usize,
    /// Frame at which the object is taken (the grasp key-frame).
    pub grasp_frame: usize,
    /// Frame at which the object is let go (the release key-frame).
    pub release_frame: usize,
}

/// The teacher's demonstration of one or more pick-and-place steps in sequence (each object
/// moved to its target pose, before the teacher's own placement error, with the object's turn
/// chosen modulo its symmetry so the hand turns least), as one continuous motion: rest, then
/// for each step reach, grasp, transfer, release (the next reach starts from the release
/// rest), then withdraw and rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    /// The plan.
    pub plan: Plan,
    /// The steps, in time order.
    pub steps: Vec<CarryStep>,
}

/// Picks a rest pose near the far edge where the hand covers no object.
fn rest_pose(style: &Style, rng: &mut ChaCha8Rng, objects: &[SceneObject]) -> HandPose {
    for attempt in 0..80 {
        let y = if attempt < 40 { rng.gen_range(0.74..0.80) } else { rng.gen_range(0.80..0.88) };
        let x = (style.look.shoulder[0] + rng.gen_range(-0.25..0.25)).clamp(0.15, 1.05);
        let pose = HandPose { x, y, theta: style.natural_theta(x, y) };
        let mut b = hand_box(&pose, &style.look);
        b.a += 0.01;
        b.b += 0.01;
        let clear = objects.iter().all(|o| {
            let s = o.superellipse();
            s.outline(48).iter().all(|p| !b.contains(p[0], p[1])) && !b.contains(s.x, s.y)
        });
        if clear {
            return pose;
        }
    }
    let x = style.look.shoulder[0];
    HandPose { x, y: 0.9, theta: style.natural_theta(x, 0.9) }
}

fn compose(h: &HandPose, g: [f64; 3]) -> Pose {
    let (s, c) = h.theta.sin_cos();
    Pose { x: h.x + c * g[0] - s * g[1], y: h.y + s * g[0] + c * g[1], theta: h.theta + g[2] }
}

impl Demonstration {
    /// Plans the teacher `style` (randomness from `rng`) moving `objects[moved]` so that it
    /// ends at `target` (up to the teacher's small placement error), then withdrawing: a
    /// demonstration of one step.
    pub fn plan(
        style: &Style,
        rng: &mut ChaCha8Rng,
        objects: &[SceneObject],
        moved: usize,
        target: Pose,
    ) -> Demonstration {
        let one = |_: usize, _: &[SceneObject], _: &mut ChaCha8Rng| {
            Ok::<_, std::convert::Infallible>((moved, target))
        };
        match Demonstration::plan_steps(style, rng, objects, 1, one) {
            Ok(d) => d,
            Err(never) => match never {},
        }
    }

    /// Plans the teacher `style` (randomness from `rng`) performing `steps` pick-and-place
    /// steps in sequence. `step(k, objects, rng)` says which object step `k` moves (an index
    /// into `objects`) and the pose it must end at (before the teacher's placement error),
    /// given the objects as they really are when the step starts (moved by the earlier steps,
    /// tremor included); it is called for step 0 before anything else is drawn from `rng`,
    /// for later steps when the previous release is planned. Its error stops the planning.
    pub fn plan_steps<E>(
        style: &Style,
        rng: &mut ChaCha8Rng,
        objects: &[SceneObject],
        steps: usize,
        mut step: impl FnMut(usize, &[SceneObject], &mut ChaCha8Rng) -> Result<(usize, Pose), E>,
    ) -> Result<Demonstration, E> {
        let first = step(0, objects, rng)?;
        let start = rest_pose(style, rng, objects);
        let mut b = Builder::new(style, rng, start);
        b.rest(style.start_rest, RestKind::Start);
        // The objects as they really are (for the next step's target) and as the teacher
        // meant to put them (for the final rest pose).
        let mut now: Vec<SceneObject> = objects.to_vec();
        let mut after: Vec<SceneObject> = objects.to_vec();
        let mut carried = Vec::with_capacity(steps);
        for k in 0..steps {
            let (moved, target) = if k == 0 { first } else { step(k, &now, &mut *b.rng)? };
            let from_frame = match b.pieces.last() {
                Some(Piece::Rest { start, end, .. }) => start + (end - start) / 2,
                _ => b.frame,
            };
            let obj = now[moved].clone();
            let (grasp_frame, release_frame, planned) =
                Demonstration::carry(style, &mut b, &obj, target);
            after[moved].pose = planned;
            // Take the object from where the trembling hand really is at the grasp, so it
            // does not jump when it starts to move with the hand; it ends where the hand
            // really is at the release.
            let so_far = Plan { pieces: b.pieces.clone(), frames: b.frame + 1, style: *style };
            let h = so_far.actual(grasp_frame as f64);
            let (s, c) = h.theta.sin_cos();
            let (dx, dy) = (obj.pose.x - h.x, obj.pose.y - h.y);
            let grip = [c * dx + s * dy, -s * dx + c * dy, obj.pose.theta - h.theta];
            let mut end = compose(&so_far.actual(release_frame as f64), grip);
            end.theta = wrap_angle(end.theta);
            now[moved].pose = end;
            carried.push(CarryStep { moved, grip, from_frame, grasp_frame, release_frame });
        }
        // Withdraw to a rest clear of the objects as they are now.
        let rng2 = &mut *b.rng;
        let end = rest_pose(style, rng2, &after);
        b.go(end, Phase::Withdraw, 0.0);
        let er = style.end_rest;
        b.rest(er, RestKind::End);
        let frames = b.frame + 1;
        let pieces = b.finish();
        let plan = Plan { pieces, frames, style: *style };
        Ok(Demonstration { plan, steps: carried })
    }

    /// Plans one step from the builder's current pose: reach `obj`, grasp, transfer it to
    /// `target`, release. Returns the grasp and release key-frames and the pose the teacher
    /// put the object at (the planned one, placement error included, tremor not).
    fn carry(
        style: &Style,
        b: &mut Builder<'_>,
        obj: &SceneObject,
        target: Pose,
    ) -> (usize, usize, Pose) {
        // Grasp: the object under the fingers, the hand along the forearm.
        let se = obj.superellipse();
        let mut th = style.natural_theta(obj.pose.x, obj.pose.y);
        let mut off = grasp_offset(&style.look, se.radius(th - obj.pose.theta));
        for _ in 0..3 {
            let px = obj.pose.x - off * th.cos();
            let py = obj.pose.y - off * th.sin();
            th = style.natural_theta(px, py);
            off = grasp_offset(&style.look, se.radius(th - obj.pose.theta));
        }
        let grasp =
            HandPose { x: obj.pose.x - off * th.cos(), y: obj.pose.y - off * th.sin(), theta: th };
        let reach_stop = style.stop_prob * 0.5;
        b.go(grasp, Phase::Reach, reach_stop);
        let gp = style.grasp_pause * b.rng.gen_range(0.7..1.3);
        b.rest(gp, RestKind::Grasp);
        let grasp_frame = b.last_keyframe();
        // The grip: the object's pose in the hand frame.
        let (s, c) = grasp.theta.sin_cos();
        let (dx, dy) = (obj.pose.x - grasp.x, obj.pose.y - grasp.y);
        let grip = [c * dx + s * dy, -s * dx + c * dy, obj.pose.theta - grasp.theta];
        // Release pose: the object at the target (with the teacher's small placement error),
        // turned modulo its symmetry so the hand turns least from its natural direction.
        let err = [
            b.rng.gen_range(-0.003..0.003),
            b.rng.gen_range(-0.003..0.003),
            b.rng.gen_range(-0.03..0.03),
        ];
        let tx = target.x + err[0];
        let ty = target.y + err[1];
        let natural = style.natural_theta(tx, ty);
        let obj_theta = match obj.superellipse().symmetry_period() {
            None => natural + grip[2],
            Some(period) => {
                // Choose target.theta + k·period closest to the natural object direction.
                let want = natural + grip[2];
                let base = target.theta + err[2];
                let k = ((want - base) / period).round();
                base + k * period
            }
        };
        let hand_theta = obj_theta - grip[2];
        let (s, c) = hand_theta.sin_cos();
        let release = HandPose {
            x: tx - (c * grip[0] - s * grip[1]),
            y: ty - (s * grip[0] + c * grip[1]),
            theta: hand_theta,
        };
        b.go(release, Phase::Transfer, style.stop_prob);
        let rp = style.release_pause * b.rng.gen_range(0.7..1.3);
        b.rest(rp, RestKind::Release);
        let release_frame = b.last_keyframe();
        (grasp_frame, release_frame, Pose { x: tx, y: ty, theta: obj_theta })
    }

    /// The objects at frame time `f`: each step's object follows the actual hand between its
    /// grasp and release key-frames, and stays where it was put afterwards.
    pub fn objects_at(&self, initial: &[SceneObject], f: f64) -> Vec<SceneObject> {
        let mut out = initial.to_vec();
        for st in &self.steps {
            let g = st.grasp_frame as f64;
            let r = st.release_frame as f64;
            if f > g {
                let hand = self.plan.actual(f.min(r));
                let mut p = compose(&hand, st.grip);
                p.theta = wrap_angle(p.theta);
                out[st.moved].pose = p;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_follow_the_teacher_view() {
        assert_eq!(label_of(0.0, -0.2), "move_forward");
        assert_eq!(label_of(0.05, 0.2), "move_back");
        assert_eq!(label_of(0.3, 0.1), "move_left");
        assert_eq!(label_of(-0.3, 0.1), "move_right");
    }

    #[test]
    fn moves_have_bell_shaped_speed_and_no_hidden_stops() {
        for seed in 0..40 {
            for m in training_motions(seed, 2) {
                let speeds: Vec<f64> = (m.start..=m.end).map(|k| m.plan.planned_speed(k)).collect();
                assert_eq!(speeds[0], 0.0);
                assert_eq!(*speeds.last().unwrap(), 0.0);
                assert!(speeds[1..speeds.len() - 1].iter().all(|v| *v > 0.0), "{seed} {speeds:?}");
                let Piece::Move { motion, label, .. } = &m.plan.pieces[1] else { panic!() };
                assert!(motion.has_no_hidden_stop());
                assert_eq!(*label, m.label);
            }
        }
    }

    #[test]
    fn styles_differ_between_seeds() {
        assert_ne!(Style::of_seed(1), Style::of_seed(2));
        assert_eq!(Style::of_seed(3), Style::of_seed(3));
    }
}
