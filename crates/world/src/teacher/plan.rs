//! A demonstration's plan on the frame grid: rests and minimum-jerk moves between them, and
//! how the teacher's style builds it.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::{label_of, Style};
use crate::hand::HandPose;
use crate::FPS;
use mimesis_core::geom::wrap_angle;
use mimesis_core::motion::min_jerk;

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
pub(super) struct Builder<'a> {
    pub(super) style: &'a Style,
    pub(super) rng: &'a mut ChaCha8Rng,
    pub(super) pieces: Vec<Piece>,
    pub(super) frame: usize,
    pub(super) pose: HandPose,
}

impl<'a> Builder<'a> {
    pub(super) fn new(style: &'a Style, rng: &'a mut ChaCha8Rng, start: HandPose) -> Self {
        Builder { style, rng, pieces: Vec::new(), frame: 0, pose: start }
    }

    /// A rest of `secs` seconds (at least one frame). The rest's first frame is the current
    /// frame (the end of the previous move).
    pub(super) fn rest(&mut self, secs: f64, kind: RestKind) {
        let n = ((secs * FPS as f64).round() as usize).max(1);
        let start = self.frame;
        let end = start + n - 1;
        self.pieces.push(Piece::Rest { start, end, pose: self.pose, kind });
        self.frame = end;
    }

    pub(super) fn move_to(&mut self, to: HandPose, phase: Phase) {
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
    pub(super) fn go(&mut self, to: HandPose, phase: Phase, stop_prob: f64) {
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
    pub(super) fn last_keyframe(&self) -> usize {
        match self.pieces.last() {
            Some(Piece::Rest { start, end, .. }) => start + (end - start) / 2,
            _ => self.frame,
        }
    }

    pub(super) fn finish(self) -> Vec<Piece> {
        self.pieces
    }
}
