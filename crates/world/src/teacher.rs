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

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::hand::{grasp_offset, hand_box, HandLook, HandPose};
use crate::FPS;
use mimesis_core::geom::wrap_angle;
use mimesis_core::motion::min_jerk;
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

/// Why the hand rests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestKind {
    /// Before the first move.
    Start,
    /// Holding the object at the grasp.
    Grasp,
    /// Letting go of the object.
    Release,
    /// A stop where the motion changes direction.
    Stop,
    /// After the last move.
    End,
}

/// What a move is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Towards the object.
    Reach,
    /// Carrying the object.
    Transfer,
    /// Back to rest after the release.
    Withdraw,
    /// A single labelled training motion.
    Motion,
}

/// A minimum-jerk move between two hand poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// Start pose (planned).
    pub from: HandPose,
    /// End pose (planned).
    pub to: HandPose,
    /// Sideways bulge of the path as a fraction of its length (signed, to the left of travel).
    pub curvature: f64,
    /// Overshoot vector, metres (corrected before the end).
    pub overshoot: [f64; 2],
}

/// Progress fraction of the primary sub-movement's end and of the correction's start.
const PRIMARY_END: f64 = 0.8;
const CORRECTION_START: f64 = 0.55;

impl Move {
    /// The planned pose at normalised time `tau` ∈ [0, 1].
    pub fn at(&self, tau: f64) -> HandPose {
        let (a, b) = (self.from, self.to);
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let len = dx.hypot(dy);
        let s = min_jerk(tau);
        let (mut x, mut y) = (a.x + dx * s, a.y + dy * s);
        if len > 0.0 {
            let bulge = self.curvature * len * 4.0 * s * (1.0 - s);
            x += -dy / len * bulge;
            y += dx / len * bulge;
        }
        let o = self.overshoot;
        if o != [0.0, 0.0] {
            // Primary sub-movement aims past the target; the correction brings it back.
            let s1 = min_jerk(tau / PRIMARY_END);
            let s2 = min_jerk((tau - CORRECTION_START) / (1.0 - CORRECTION_START));
            x += (dx + o[0]) * s1 - dx * s - o[0] * s2;
            y += (dy + o[1]) * s1 - dy * s - o[1] * s2;
        }
        let dth = wrap_angle(b.theta - a.theta);
        HandPose { x, y, theta: a.theta + dth * s }
    }

    /// Planned linear speed profile sampled at `n` points of normalised time (units: metres
    /// per unit of normalised time).
    fn speed_profile(&self, n: usize) -> Vec<f64> {
        (0..=n)
            .map(|i| {
                let t0 = i as f64 / n as f64;
                let h = 1e-4;
                let p = self.at((t0 - h).max(0.0));
                let q = self.at((t0 + h).min(1.0));
                (q.x - p.x).hypot(q.y - p.y) / (2.0 * h)
            })
            .collect()
    }

    /// Whether the planned speed stays clearly away from zero inside the move: every interior
    /// local minimum at least 25 % of the peak (no hidden stop).
    pub fn has_no_hidden_stop(&self) -> bool {
        let v = self.speed_profile(400);
        let peak = v.iter().cloned().fold(0.0, f64::max);
        (1..v.len() - 1).all(|i| !(v[i] < v[i - 1] && v[i] <= v[i + 1]) || v[i] >= 0.25 * peak)
    }
}

/// A piece of a plan, on the frame grid.
#[derive(Debug, Clone, PartialEq)]
pub enum Piece {
    /// The hand holds still (planned speed zero) from frame `start` to `end`, inclusive.
    Rest {
        /// First frame.
        start: usize,
        /// Last frame (= `start` for a stop of zero length).
        end: usize,
        /// Where.
        pose: HandPose,
        /// Why.
        kind: RestKind,
    },
    /// The hand moves from frame `start` (the last frame of the previous rest) to frame `end`
    /// (the first of the next).
    Move {
        /// First frame (speed zero there).
        start: usize,
        /// Last frame (speed zero there).
        end: usize,
        /// The motion.
        motion: Move,
        /// Label in the teacher's view.
        label: &'static str,
        /// What it is for.
        phase: Phase,
    },
}

/// A whole demonstration's hand motion, on the frame grid at [`FPS`].
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Rests and moves, alternating, starting and ending with a rest.
    pub pieces: Vec<Piece>,
    /// Number of frames.
    pub frames: usize,
    /// The teacher's style (tremor is applied from it).
    pub style: Style,
}

impl Plan {
    /// The planned hand pose at frame time `f` (frames, fractional allowed).
    pub fn planned(&self, f: f64) -> HandPose {
        for p in &self.pieces {
            match p {
                // Pieces come in time order: a rest reached here starts at or before `f`.
                Piece::Rest { end, pose, .. } if f <= *end as f64 + 1e-9 => return *pose,
                Piece::Move { start, end, motion, .. } if f < *end as f64 => {
                    let tau = (f - *start as f64) / (*end - *start) as f64;
                    return motion.at(tau);
                }
                _ => {}
            }
        }
        match self.pieces.last() {
            Some(Piece::Rest { pose, .. }) => *pose,
            Some(Piece::Move { motion, .. }) => motion.to,
            None => HandPose { x: 0.0, y: 0.0, theta: 0.0 },
        }
    }

    /// The actual hand pose at frame time `f`: the plan plus the teacher's tremor.
    pub fn actual(&self, f: f64) -> HandPose {
        let p = self.planned(f);
        let tr = self.style.tremor_at(f / FPS as f64);
        HandPose { x: p.x + tr[0], y: p.y + tr[1], theta: wrap_angle(p.theta + tr[2]) }
    }

    /// Planned linear speed at frame `k`, metres per second (central difference on the frame
    /// grid refined by 1/1000 of a frame; exactly zero inside rests).
    pub fn planned_speed(&self, k: usize) -> f64 {
        for p in &self.pieces {
            if let Piece::Rest { start, end, .. } = p {
                if (*start..=*end).contains(&k) {
                    return 0.0;
                }
            }
        }
        let h = 1e-3;
        let a = self.planned(k as f64 - h);
        let b = self.planned(k as f64 + h);
        (b.x - a.x).hypot(b.y - a.y) / (2.0 * h) * FPS as f64
    }

    /// The key-frames: the middle frame of each rest, in order.
    pub fn keyframes(&self) -> Vec<usize> {
        self.rests().map(|(s, e, _)| s + (e - s) / 2).collect()
    }

    /// The rests as `(start, end, kind)`.
    pub fn rests(&self) -> impl Iterator<Item = (usize, usize, RestKind)> + '_ {
        self.pieces.iter().filter_map(|p| match p {
            Piece::Rest { start, end, kind, .. } => Some((*start, *end, *kind)),
            _ => None,
        })
    }

    /// The key-frame of the first rest of this kind.
    pub fn keyframe_of(&self, kind: RestKind) -> Option<usize> {
        self.rests().find(|r| r.2 == kind).map(|(s, e, _)| s + (e - s) / 2)
    }
}

/// Builds a plan from waypoints, frame by frame.
struct Builder<'a> {
    style: &'a Style,
    rng: &'a mut ChaCha8Rng,
    pieces: Vec<Piece>,
    frame: usize,
    pose: HandPose,
}

impl<'a> Builder<'a> {
    fn new(style: &'a Style, rng: &'a mut ChaCha8Rng, start: HandPose) -> Self {
        Builder { style, rng, pieces: Vec::new(), frame: 0, pose: start }
    }

    /// A rest of `secs` seconds (at least one frame). The rest's first frame is the current
    /// frame (the end of the previous move).
    fn rest(&mut self, secs: f64, kind: RestKind) {
        let n = ((secs * FPS as f64).round() as usize).max(1);
        let start = self.frame;
        let end = start + n - 1;
        self.pieces.push(Piece::Rest { start, end, pose: self.pose, kind });
        self.frame = end;
    }

    fn move_to(&mut self, to: HandPose, phase: Phase) {
        let from = self.pose;
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let len = dx.hypot(dy);
        let secs = self.style.slowness
            * (0.35 + 1.1 * len.sqrt() + 0.12 * wrap_angle(to.theta - from.theta).abs())
            * self.rng.gen_range(0.9..1.1);
        let n = ((secs * FPS as f64).round() as usize).max(8);
        let curvature = self.style.curvature * self.rng.gen_range(0.6..1.4);
        let mut overshoot = [0.0, 0.0];
        if self.style.overshoot > 0.0 && len > 0.08 {
            // Mostly along the travel, partly sideways, so the speed never vanishes inside.
            let o = self.style.overshoot * self.rng.gen_range(0.6..1.3) * len;
            let side =
                self.rng.gen_range(0.35..0.7) * if self.rng.gen_bool(0.5) { 1.0 } else { -1.0 };
            let (ux, uy) = (dx / len, dy / len);
            overshoot = [o * (ux - side * uy), o * (uy + side * ux)];
        }
        let mut motion = Move { from, to, curvature, overshoot };
        for _ in 0..4 {
            if motion.has_no_hidden_stop() {
                break;
            }
            motion.overshoot = [motion.overshoot[0] * 0.5, motion.overshoot[1] * 0.5];
        }
        if !motion.has_no_hidden_stop() {
            motion.overshoot = [0.0, 0.0];
        }
        let start = self.frame;
        self.frame += n;
        self.pieces.push(Piece::Move {
            start,
            end: self.frame,
            motion,
            label: label_of(dx, dy),
            phase,
        });
        self.pose = to;
    }

    /// A move, sometimes in two legs with a stop where the direction changes.
    fn go(&mut self, to: HandPose, phase: Phase, stop_prob: f64) {
        let from = self.pose;
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        if dx.abs() > 0.1 && dy.abs() > 0.1 && self.rng.gen_bool(stop_prob.clamp(0.0, 1.0)) {
            // Two legs: first along y (towards or away from the body), then along x.
            let frac = self.rng.gen_range(0.75..1.0);
            let vx = from.x + dx * self.rng.gen_range(0.0..0.15);
            let vy = from.y + dy * frac;
            let via = HandPose {
                x: vx,
                y: vy,
                theta: from.theta + wrap_angle(to.theta - from.theta) * 0.5,
            };
            self.move_to(via, phase);
            let stop = if self.rng.gen_bool(0.4) { 0.0 } else { self.rng.gen_range(0.05..0.25) };
            self.rest(stop, RestKind::Stop);
            self.move_to(to, phase);
        } else {
            self.move_to(to, phase);
        }
    }

    /// The key-frame of the last rest planned.
    fn last_keyframe(&self) -> usize {
        match self.pieces.last() {
            Some(Piece::Rest { start, end, .. }) => start + (end - start) / 2,
            _ => self.frame,
        }
    }

    fn finish(self) -> Vec<Piece> {
        self.pieces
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

/// One labelled simple motion performed alone (for training the Action Space).
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledMotion {
    /// The intended label.
    pub label: &'static str,
    /// The plan: a rest, the move, a rest.
    pub plan: Plan,
    /// First frame of the move.
    pub start: usize,
    /// Last frame of the move.
    pub end: usize,
}

/// The simple motions teacher `seed` performs for training: `reps` of each label, in a
/// shuffled order, each from a random start in the arm's reach, 12–32 cm long, within ±20° of
/// the label's direction, with the teacher's style.
pub fn training_motions(seed: u64, reps: usize) -> Vec<LabelledMotion> {
    use rand::seq::SliceRandom;
    let style = Style::of_seed(seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(4);
    let mut labels: Vec<&'static str> =
        LABELS.iter().flat_map(|l| std::iter::repeat(*l).take(reps)).collect();
    labels.shuffle(&mut rng);
    let mut out = Vec::new();
    for label in labels {
        let d = label_direction(label).expect("a known label");
        let (from, to) = loop {
            let len = rng.gen_range(0.12..0.32);
            let ang = d[1].atan2(d[0]) + rng.gen_range(-0.35..0.35);
            let x0 = rng.gen_range(0.15..1.05);
            let y0 = rng.gen_range(0.12..0.70);
            let (x1, y1) = (x0 + len * ang.cos(), y0 + len * ang.sin());
            if (0.15..=1.05).contains(&x1) && (0.12..=0.70).contains(&y1) {
                let a = HandPose { x: x0, y: y0, theta: style.natural_theta(x0, y0) };
                let b = HandPose { x: x1, y: y1, theta: style.natural_theta(x1, y1) };
                break (a, b);
            }
        };
        let mut b = Builder::new(&style, &mut rng, from);
        b.rest(0.3, RestKind::Start);
        let start = b.frame;
        b.move_to(to, Phase::Motion);
        let end = b.frame;
        b.rest(0.3, RestKind::End);
        let frames = b.frame + 1;
        let plan = Plan { pieces: b.finish(), frames, style };
        out.push(LabelledMotion { label, plan, start, end });
    }
    out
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
