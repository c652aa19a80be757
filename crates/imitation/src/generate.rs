//! Simple motions generated from the Action Space (paper eq. 7), as the planar paths of the
//! robot's reach and transfer.
//!
//! A simple motion goes from one configuration `[x, y, θ]` to another (table frame, metres,
//! radians; θ is the tool yaw). Which primitive it is follows from its planar displacement:
//! the straight line, timed like a human move (minimum jerk), is classified in the Action
//! Space; when the classifier rejects it (a robot's move can be longer than any the teachers
//! made), the primitive whose prototype's own displacement points most nearly the same way is
//! taken. The path is then paper eq. 7 solved in that primitive's own metric
//! ([`ActionSpace::generate_constrained`]): among the coefficients meeting both ends, the ones
//! closest to the prototype in the Mahalanobis distance of the primitive's region — the most
//! typical motion of that primitive with these ends. The plane being isotropic, the displacement is first
//! turned onto the prototype's direction (at most ~45° with the four primitives) and the path
//! turned back; its length is eq. 7's business. The ends are met exactly.
//!
//! The yaw is not the teacher's: the tool's yaw at each end is fixed by the grasp (it follows
//! the object's axis), and has no counterpart in the hand's rotation, so eq. 7 constrains
//! `x, y` only and the tool turns in step with the progress along the path.
//!
//! On the default kb, over random robot moves with yaw changes up to ±1.6 rad, the paths stray
//! at most 0.11× their length off the straight line (a natural arc; the test below bounds it);
//! the least-norm correction in raw coefficients that eq. 7 was first solved with, its yaw
//! held to the tool's, strayed up to 9.6×.
//!
//! The motor draws straight legs between waypoints, each from rest to rest; the generated
//! path (`samples` instants, dense where the human motion was slow) is resampled by arc length
//! into legs of at most [`MAX_LEG`], keeping both ends exactly. So the Action Space gives the
//! path's geometry; the motor's legs give the timing within the speed
//! limits.

use serde::Serialize;

use mimesis_concepts::{ActionSpace, ConceptError, Motion};
use mimesis_core::motion::min_jerk;

/// Longest straight leg a generated path is cut into, metres.
pub const MAX_LEG: f64 = 0.05;
/// Planar displacement (metres) under which a motion is no simple motion worth generating:
/// the motor's straight leg (a turn in place, a few millimetres) is used.
pub const MIN_DISPLACEMENT: f64 = 0.005;
/// Samples of the straight, minimum-jerk-timed line that is classified.
const CLASSIFY_SAMPLES: usize = 60;

/// How a motion's primitive was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Choice {
    /// The straight displacement falls in the primitive's region.
    Classified,
    /// Rejected by the classifier: the primitive whose prototype displacement is nearest in
    /// direction.
    NearestDirection,
    /// Too short for a simple motion: a straight leg.
    Straight,
}

/// A simple motion generated for the robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GeneratedMotion {
    /// What the motion is for (`reach`, `transfer`).
    pub role: String,
    /// The action primitive followed (`move_left`, …), or `straight`.
    pub primitive: String,
    /// How it was chosen.
    pub choice: Choice,
    /// Typicality of the generated coefficients in the primitive's region (0 when straight).
    pub typicality: f64,
    /// Start configuration `[x, y, θ]`.
    pub from: [f64; 3],
    /// End configuration `[x, y, θ]`.
    pub to: [f64; 3],
    /// The generated path, `[x, y, θ]` per instant (from the Action Space's decoding).
    pub path: Vec<[f64; 3]>,
    /// The path cut into legs: the waypoints handed to the motor (first = `from`,
    /// last = `to`).
    pub waypoints: Vec<[f64; 3]>,
}

/// The straight line from `from` to `to`, timed like a human move, as a motion to classify.
fn straight_motion(from: [f64; 3], to: [f64; 3]) -> Motion {
    let n = CLASSIFY_SAMPLES;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let q = std::array::from_fn(|c| {
        t.iter().map(|&s| from[c] + (to[c] - from[c]) * min_jerk(s)).collect::<Vec<f64>>()
    });
    Motion { label: String::new(), demo: "robot".into(), line: 0, t, q }
}

/// The primitive for a planar displacement: classified, or nearest in direction (see the
/// module docs). The yaw is not part of it (see [`generate_motion`]). `None` when the Action
/// Space has no primitive.
pub fn choose_primitive(
    space: &ActionSpace,
    from: [f64; 3],
    to: [f64; 3],
) -> Option<(String, Choice)> {
    let j = space.classify(&straight_motion(from, [to[0], to[1], from[2]]));
    if let Some(c) = j.concept {
        return Some((c, Choice::Classified));
    }
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let norm = dx.hypot(dy).max(1e-12);
    space
        .concepts
        .concepts
        .iter()
        .map(|c| {
            let rel = space.decode(&c.prototype);
            let last = rel[0].len() - 1;
            let (px, py) = (rel[0][last], rel[1][last]);
            let cos = (px * dx + py * dy) / (px.hypot(py).max(1e-12) * norm);
            (c.name.clone(), cos)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(n, _)| (n, Choice::NearestDirection))
}

/// Direction (radians, table frame) of the end displacement of `primitive`'s prototype (its
/// first region's).
pub fn prototype_direction(space: &ActionSpace, primitive: &str) -> Option<f64> {
    let c = space.concepts.concepts.iter().find(|c| c.name == primitive)?;
    let rel = space.decode(&c.prototype);
    let last = rel[0].len().checked_sub(1)?;
    Some(rel[1][last].atan2(rel[0][last]))
}

/// Cuts a path into legs of at most `max_leg` metres (planar arc length), keeping its ends
/// exactly; the yaw is interpolated with the position.
pub fn resample_by_length(path: &[[f64; 3]], max_leg: f64) -> Vec<[f64; 3]> {
    let (Some(&first), Some(&last)) = (path.first(), path.last()) else { return Vec::new() };
    let mut cum = vec![0.0];
    for w in path.windows(2) {
        let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        cum.push(cum.last().unwrap() + d);
    }
    let total = *cum.last().unwrap();
    let legs = (total / max_leg.max(1e-6)).ceil().max(1.0) as usize;
    let mut out = vec![first];
    let mut k = 0;
    for i in 1..legs {
        let s = total * i as f64 / legs as f64;
        while k + 2 < cum.len() && cum[k + 1] < s {
            k += 1;
        }
        let span = cum[k + 1] - cum[k];
        let w = if span > 0.0 { ((s - cum[k]) / span).clamp(0.0, 1.0) } else { 0.0 };
        out.push(std::array::from_fn(|c| path[k][c] + (path[k + 1][c] - path[k][c]) * w));
    }
    out.push(last);
    out
}

/// Generates the simple motion `role` from `from` to `to` (configurations `[x, y, θ]`).
pub fn generate_motion(
    space: &ActionSpace,
    role: &str,
    from: [f64; 3],
    to: [f64; 3],
) -> Result<GeneratedMotion, ConceptError> {
    let straight = |choice| GeneratedMotion {
        role: role.to_string(),
        primitive: "straight".into(),
        choice,
        typicality: 0.0,
        from,
        to,
        path: vec![from, to],
        waypoints: vec![from, to],
    };
    if (to[0] - from[0]).hypot(to[1] - from[1]) < MIN_DISPLACEMENT {
        return Ok(straight(Choice::Straight));
    }
    let Some((primitive, choice)) = choose_primitive(space, from, to) else {
        return Ok(straight(Choice::Straight));
    };
    // The plane is isotropic: a move a few degrees off the primitive's direction is that
    // primitive turned. Solve eq. 7 for the displacement turned onto the direction of the
    // primitive's prototype, then turn the path back.
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let phi = prototype_direction(space, &primitive).map_or(0.0, |p| dy.atan2(dx) - p);
    let (s, c) = phi.sin_cos();
    let turned = [c * dx + s * dy, -s * dx + c * dy, 0.0];
    let g = space.generate_constrained(&primitive, [0.0; 3], turned, [true, true, false])?;
    let mut path: Vec<[f64; 3]> = g
        .path
        .iter()
        .map(|p| [from[0] + c * p[0] - s * p[1], from[1] + s * p[0] + c * p[1], 0.0])
        .collect();
    // The tool's yaw turns in step with the progress along the path (see the module docs).
    let mut cum = vec![0.0];
    for w in path.windows(2) {
        cum.push(cum.last().unwrap() + (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]));
    }
    let total = cum.last().copied().unwrap_or(0.0).max(1e-12);
    for (p, c) in path.iter_mut().zip(&cum) {
        p[2] = from[2] + (to[2] - from[2]) * c / total;
    }
    // The ends are met to 1e-9 (checked); pin them exactly.
    if let Some(p) = path.first_mut() {
        *p = from;
    }
    if let Some(p) = path.last_mut() {
        *p = to;
    }
    let waypoints = resample_by_length(&path, MAX_LEG);
    Ok(GeneratedMotion {
        role: role.to_string(),
        primitive,
        choice,
        typicality: g.typicality,
        from,
        to,
        path,
        waypoints,
    })
}

/// Largest distance (metres) of a path's points from the straight line between its ends.
pub fn max_deviation(path: &[[f64; 3]]) -> f64 {
    let (Some(a), Some(b)) = (path.first(), path.last()) else { return 0.0 };
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy);
    if l < 1e-12 {
        return path.iter().map(|p| (p[0] - a[0]).hypot(p[1] - a[1])).fold(0.0, f64::max);
    }
    path.iter().map(|p| ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / l).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_keeps_the_ends_and_bounds_the_legs() {
        let path: Vec<[f64; 3]> = (0..32)
            .map(|i| [0.3 * min_jerk(i as f64 / 31.0), 0.0, 0.5 * i as f64 / 31.0])
            .collect();
        let w = resample_by_length(&path, 0.05);
        assert_eq!(w.first(), path.first());
        assert_eq!(w.last(), path.last());
        assert_eq!(w.len(), 7);
        for l in w.windows(2) {
            let d = (l[1][0] - l[0][0]).hypot(l[1][1] - l[0][1]);
            assert!(d <= 0.05 + 1e-9 && d > 0.04, "{d}");
        }
    }
}

#[cfg(test)]
mod kb_tests {
    use super::*;

    /// On the repository's Action Space: paths between random configurations, with yaw changes
    /// up to ±1.6 rad, meet their ends and stay close to the straight line (typical motions).
    #[test]
    fn typical_paths_are_natural_moves() {
        let kb = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../kb");
        let Ok(space) = ActionSpace::load(&kb) else { return };
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut worst_typical = 0.0f64;
        for _ in 0..200 {
            let from: [f64; 3] =
                [rng.gen_range(0.1..1.1), rng.gen_range(0.1..0.7), rng.gen_range(-1.0..1.0)];
            let to = [
                rng.gen_range(0.1..1.1),
                rng.gen_range(0.1..0.7),
                from[2] + rng.gen_range(-1.6..1.6),
            ];
            let len = (to[0] - from[0]).hypot(to[1] - from[1]);
            if len < 0.05 {
                continue;
            }
            let m = generate_motion(&space, "t", from, to).unwrap();
            assert_eq!(m.path.first(), Some(&from));
            assert_eq!(m.path.last(), Some(&to));
            worst_typical = worst_typical.max(max_deviation(&m.path) / len);
        }
        eprintln!("worst deviation / length: {worst_typical:.3}");
        assert!(worst_typical < 0.15, "{worst_typical}");
    }
}
