//! Synthetic demonstrations for training and testing the Action Space until motions perceived
//! from rendered demos replace them: minimum-jerk reaches in 8 directions performed by
//! teachers with their own style, and "recorded-style" data sets in other units and rates.
//!
//! A teacher (one seed) has a speed (duration of a reach), a curvature (sideways bulge of the
//! path), an overshoot (passing the target and coming back), a tremor (noise and a 8–12 Hz
//! oscillation), a direction bias and a wrist turn. Labels are in the teacher's view of the
//! table, as the world's (`world::teacher`): the teacher stands on the y = 0.8 side facing
//! −y, so `move_forward` is −y, `move_back` +y, `move_left` +x, `move_right` −x.

use rand::Rng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use super::{Motion, MotionSet};
use mimesis_core::motion::min_jerk;

/// The eight reach labels with their directions in the table frame (radians from +x).
pub const EIGHT_DIRECTIONS: [(&str, f64); 8] = [
    ("move_left", 0.0),
    ("move_back_left", 0.25 * std::f64::consts::PI),
    ("move_back", 0.5 * std::f64::consts::PI),
    ("move_back_right", 0.75 * std::f64::consts::PI),
    ("move_right", std::f64::consts::PI),
    ("move_forward_right", 1.25 * std::f64::consts::PI),
    ("move_forward", 1.5 * std::f64::consts::PI),
    ("move_forward_left", 1.75 * std::f64::consts::PI),
];

/// The world's four simple-motion labels (`world::teacher::LABELS`) with their directions.
pub const FOUR_DIRECTIONS: [(&str, f64); 4] = [
    ("move_left", 0.0),
    ("move_back", 0.5 * std::f64::consts::PI),
    ("move_right", std::f64::consts::PI),
    ("move_forward", 1.5 * std::f64::consts::PI),
];

/// A teacher's style.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TeacherStyle {
    /// Duration of a reach, seconds.
    pub duration: f64,
    /// Sideways bulge at mid-path as a fraction of the reach length (signed).
    pub curvature: f64,
    /// Overshoot as a fraction of the reach length.
    pub overshoot: f64,
    /// Tremor amplitude, metres.
    pub tremor: f64,
    /// Tremor frequency, Hz.
    pub tremor_hz: f64,
    /// Bias of every direction, radians.
    pub bias: f64,
    /// Wrist turn over a reach, radians per unit of direction sine (turns more on sideways
    /// reaches).
    pub turn: f64,
    /// Sampling rate, Hz.
    pub rate: f64,
    /// When set, the hand's θ is its natural orientation, the direction from this shoulder
    /// point (table frame, metres) to the palm, plus `turn / 2` as the wrist's bias — as the
    /// world's teachers hold their hand; otherwise θ turns by `turn · sin(direction)`.
    pub shoulder: Option<[f64; 2]>,
}

impl TeacherStyle {
    /// The style of teacher `seed`.
    pub fn of(seed: u64) -> TeacherStyle {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x7ea0_c4e5);
        TeacherStyle {
            duration: r.gen_range(0.6..1.6),
            curvature: r.gen_range(-0.15..0.15),
            overshoot: r.gen_range(0.0..0.12),
            tremor: r.gen_range(0.0005..0.003),
            tremor_hz: r.gen_range(8.0..12.0),
            bias: r.gen_range(-0.14..0.14),
            turn: r.gen_range(-0.3..0.3),
            rate: 30.0,
            shoulder: None,
        }
    }
}

/// One reach of `style` in direction `dir` (radians), length `len` (metres), starting at
/// `start`: samples `[x, y, θ]` in metres and radians at the teacher's rate.
pub fn reach(
    style: &TeacherStyle,
    dir: f64,
    len: f64,
    start: [f64; 3],
    rng: &mut impl Rng,
) -> (Vec<f64>, [Vec<f64>; 3]) {
    let n = ((style.duration * style.rate).round() as usize).max(8);
    let noise = Normal::new(0.0, style.tremor * 0.3).expect("positive sd");
    let phase = rng.gen_range(0.0..std::f64::consts::TAU);
    let (ux, uy) = (dir.cos(), dir.sin());
    let (px, py) = (-uy, ux);
    let split = 0.8;
    let mut t = Vec::with_capacity(n);
    let mut q: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for i in 0..n {
        let tau = i as f64 / (n - 1) as f64;
        // Along the path: to (1 + overshoot)·len in the first 80 % of the time, back after.
        let s = if style.overshoot > 0.0 {
            if tau < split {
                (1.0 + style.overshoot) * min_jerk(tau / split)
            } else {
                1.0 + style.overshoot - style.overshoot * min_jerk((tau - split) / (1.0 - split))
            }
        } else {
            min_jerk(tau)
        };
        let side = style.curvature * (std::f64::consts::PI * min_jerk(tau)).sin();
        let secs = tau * style.duration;
        let trem = style.tremor * (std::f64::consts::TAU * style.tremor_hz * secs + phase).sin();
        let x = start[0] + len * (s * ux + side * px) + trem * px + noise.sample(rng);
        let y = start[1] + len * (s * uy + side * py) + trem * py + noise.sample(rng);
        let th = match style.shoulder {
            Some([sx, sy]) => (y - sy).atan2(x - sx) + 0.5 * style.turn + noise.sample(rng) * 5.0,
            None => start[2] + style.turn * dir.sin() * min_jerk(tau) + noise.sample(rng) * 5.0,
        };
        t.push(secs);
        q[0].push(x);
        q[1].push(y);
        q[2].push(th);
    }
    (t, q)
}

/// Reaches in the 8 directions ([`EIGHT_DIRECTIONS`], ±5° per reach around the teacher's
/// bias) by the teachers `seeds`, `reps` of each per teacher, in metres, radians and seconds
/// at 30 Hz (2-D position + θ).
pub fn teacher_reaches(seeds: impl IntoIterator<Item = u64>, reps: usize) -> MotionSet {
    reaches(seeds, reps, &EIGHT_DIRECTIONS, 0.09, false)
}

/// Reaches with the world's four labels ([`FOUR_DIRECTIONS`]) and its spread of directions
/// (±20° per reach around the teacher's bias) and hand orientation (θ from a shoulder at
/// y = 1.25 behind the far edge, x in 0.45…0.75 per teacher): the default kb's training
/// motions until `mimesis world motions` replaces them.
pub fn world_like_reaches(seeds: impl IntoIterator<Item = u64>, reps: usize) -> MotionSet {
    reaches(seeds, reps, &FOUR_DIRECTIONS, 0.35, true)
}

/// Reaches in the given `(label, direction)`s, each direction jittered by ± `jitter` radians;
/// with `shoulder`, θ is the hand's natural orientation (see [`TeacherStyle::shoulder`]).
pub fn reaches(
    seeds: impl IntoIterator<Item = u64>,
    reps: usize,
    directions: &[(&str, f64)],
    jitter: f64,
    shoulder: bool,
) -> MotionSet {
    let mut motions = Vec::new();
    for seed in seeds {
        let mut style = TeacherStyle::of(seed);
        if shoulder {
            let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x05b0_01d3_u64);
            style.shoulder = Some([r.gen_range(0.45..0.75), 1.25]);
        }
        let mut rng =
            rand_chacha::ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        for rep in 0..reps {
            for (label, angle) in directions {
                let dir = angle + style.bias + rng.gen_range(-jitter..jitter);
                // World-like reaches start anywhere the world's do (θ depends on where).
                let (len, xs, ys) = if shoulder {
                    (0.12..0.32, 0.15..1.05, 0.12..0.70)
                } else {
                    (0.12..0.30, 0.3..0.9, 0.2..0.6)
                };
                let len = rng.gen_range(len);
                let start = [rng.gen_range(xs), rng.gen_range(ys), rng.gen_range(-1.0..1.0)];
                let (t, q) = reach(&style, dir, len, start, &mut rng);
                motions.push(Motion {
                    label: label.to_string(),
                    demo: format!("t{seed}_{label}_{rep}"),
                    line: 0,
                    t,
                    q,
                });
            }
        }
    }
    MotionSet { channels: [true, true, true], motions }
}

/// The kinds of recorded-style data sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recording {
    /// Pen strokes on a tablet: 2-D, pixels (y down), 100 Hz, strokes of 80–300 px.
    PenStrokes,
    /// Motion capture of the hand: x, y in millimetres and wrist angle in degrees, 120 Hz.
    Mocap,
    /// A linear slider: 1-D, centimetres, 50 Hz; labels `push`, `pull`, `push_return`,
    /// `pull_return`.
    Slider,
}

/// A recorded-style data set of `reps` demonstrations per label per teacher.
pub fn recorded(kind: Recording, seeds: impl IntoIterator<Item = u64>, reps: usize) -> MotionSet {
    let mut motions = Vec::new();
    let seeds: Vec<u64> = seeds.into_iter().collect();
    for &seed in &seeds {
        let mut style = TeacherStyle::of(seed);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x005e_ed0f_da7a);
        match kind {
            Recording::PenStrokes | Recording::Mocap => {
                let (unit, rate, flip, deg) = match kind {
                    Recording::PenStrokes => (2000.0, 100.0, true, false), // px per metre-equivalent
                    _ => (1000.0, 120.0, false, true),
                };
                style.rate = rate;
                for rep in 0..reps {
                    for (label, angle) in EIGHT_DIRECTIONS {
                        let dir = angle + style.bias + rng.gen_range(-0.09..0.09);
                        let len = rng.gen_range(0.04..0.15);
                        let (t, mut q) = reach(&style, dir, len, [0.1, 0.1, 0.0], &mut rng);
                        for v in q[0].iter_mut() {
                            *v *= unit;
                        }
                        for v in q[1].iter_mut() {
                            *v *= if flip { -unit } else { unit };
                        }
                        for v in q[2].iter_mut() {
                            *v = if deg { v.to_degrees() } else { 0.0 };
                        }
                        motions.push(Motion {
                            label: label.to_string(),
                            demo: format!("r{seed}_{label}_{rep}"),
                            line: 0,
                            t,
                            q,
                        });
                    }
                }
            }
            Recording::Slider => {
                style.rate = 50.0;
                for rep in 0..reps {
                    for (label, out, back) in [
                        ("push", 1.0, false),
                        ("pull", -1.0, false),
                        ("push_return", 1.0, true),
                        ("pull_return", -1.0, true),
                    ] {
                        let len = rng.gen_range(5.0..20.0);
                        let (t, q) = reach(&style, 0.0, len, [0.0; 3], &mut rng);
                        let n = t.len();
                        let x: Vec<f64> = (0..n)
                            .map(|i| {
                                let tau = i as f64 / (n - 1) as f64;
                                let s = if back {
                                    (std::f64::consts::PI * min_jerk(tau)).sin()
                                } else {
                                    q[0][i] / len
                                };
                                out * len * s + (q[0][i] - len * min_jerk(tau)) * 0.5
                            })
                            .collect();
                        motions.push(Motion {
                            label: label.to_string(),
                            demo: format!("s{seed}_{label}_{rep}"),
                            line: 0,
                            t,
                            q: [x, vec![0.0; n], vec![0.0; n]],
                        });
                    }
                }
            }
        }
    }
    let channels = match kind {
        Recording::PenStrokes => [true, true, false],
        Recording::Mocap => [true, true, true],
        Recording::Slider => [true, false, false],
    };
    MotionSet { channels, motions }
}
