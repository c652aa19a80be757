//! Simple motions generated from the Action Space (paper eq. 7), as the planar paths of the
//! robot's reach and transfer.
//!
//! A simple motion goes from one configuration `[x, y, θ]` to another (table frame, metres,
//! radians; θ is the tool yaw). Which primitive it is follows from its planar displacement:
//! the straight line, timed like a human move (minimum jerk), is classified in the Action
//! Space; when the classifier rejects it (a robot's move can be longer than any the teachers
//! made), the primitive whose prototype's own displacement points most nearly the same way is
//! taken. The path is then paper eq. 7 solved in that primitive's own metric
//! ([`generate_typical`]): among the coefficients meeting both ends, the ones closest to the
//! prototype in the Mahalanobis distance of the primitive's region — the most typical motion
//! of that primitive with these ends. The plane being isotropic, the displacement is first
//! turned onto the prototype's direction (at most ~45° with the four primitives) and the path
//! turned back; its length is eq. 7's business. The ends are met exactly.
//!
//! The yaw is not the teacher's: the tool's yaw at each end is fixed by the grasp (it follows
//! the object's axis), and has no counterpart in the hand's rotation, so eq. 7 constrains
//! `x, y` only and the tool turns in step with the progress along the path.
//!
//! Why not [`ActionSpace::generate`] as it is: its least-norm correction in raw coefficients
//! weighs the last components (≤ 3 % of the variance, wiggles in the motion's interior) as
//! cheaply as the main ones, and constrains the hand's yaw to the tool's. On the default kb,
//! over random robot moves with yaw changes up to ±1.6 rad, its paths stray up to 9.6× their
//! length off the straight line; the paths here at most 0.11× (a natural arc; the test below
//! bounds it).
//!
//! The motor draws straight legs between waypoints, each from rest to rest; the generated
//! path (`samples` instants, dense where the human motion was slow) is resampled by arc length
//! into legs of at most [`MAX_LEG`], keeping both ends exactly. So the Action Space gives the
//! path's geometry; the motor's legs give the timing within the speed
//! limits.

use serde::Serialize;

use nalgebra::{DMatrix, DVector};

use mimesis_concepts::{ActionSpace, ConceptError, Motion, CHANNELS};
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
    let g = generate_typical(space, &primitive, [0.0; 3], turned, [true, true, false])?;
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

/// A trajectory generated by [`generate_typical`].
#[derive(Debug, Clone, PartialEq)]
pub struct Typical {
    /// Index of the region followed (in `space.concepts.concepts`).
    pub region: usize,
    /// The coefficients solved for.
    pub coefficients: Vec<f64>,
    /// Their typicality in the region.
    pub typicality: f64,
    /// The path `[x, y, θ]` at the Action Space's `samples` instants.
    pub path: Vec<[f64; 3]>,
}

/// Paper eq. 7 in the primitive's metric: the coefficients `c` meeting `start` and `end` in
/// the channels `constrain` selects (`A c = b`, one equation per channel: the decoded end
/// displacement; an unconstrained channel ends where the typical motion takes it) that
/// minimise the
/// Mahalanobis distance `(c − p)ᵀ Σ⁻¹ (c − p)` to the prototype `p` of a region of
/// `primitive` with covariance `Σ`: `c = p + Σ Aᵀ (A Σ Aᵀ)⁻¹ (b − A p)`. With several regions,
/// the one needing the least such correction. Errors as [`ActionSpace::generate`]'s: an
/// unknown primitive, or a displacement in a channel the space lacks.
pub fn generate_typical(
    space: &ActionSpace,
    primitive: &str,
    start: [f64; 3],
    end: [f64; 3],
    constrain: [bool; 3],
) -> Result<Typical, ConceptError> {
    let present = space.present();
    for c in 0..3 {
        if constrain[c] && !present[c] && (end[c] - start[c]).abs() > 1e-12 {
            return Err(ConceptError::Unreachable {
                channel: CHANNELS[c].into(),
                residual: end[c] - start[c],
            });
        }
    }
    // Offsets of the present channels in the feature layout, and the constrained ones.
    let offsets: Vec<(usize, usize)> =
        (0..3).filter(|&c| present[c]).enumerate().map(|(r, c)| (c, r * space.samples)).collect();
    let rows: Vec<(usize, usize)> =
        offsets.iter().copied().filter(|&(c, _)| constrain[c]).collect();
    let idx: Vec<usize> = rows.iter().map(|r| r.0).collect();
    let k = space.k();
    let n = space.samples;
    let mut a = DMatrix::<f64>::zeros(idx.len(), k);
    let mut b = DVector::<f64>::zeros(idx.len());
    for (r, &(c, off)) in rows.iter().enumerate() {
        for i in 0..k {
            a[(r, i)] = space.components[i][off + n - 1] - space.components[i][off];
        }
        b[r] = (end[c] - start[c]) / space.scales[c] - (space.mean[off + n - 1] - space.mean[off]);
    }
    let regions: Vec<usize> = space
        .concepts
        .concepts
        .iter()
        .enumerate()
        .filter(|(_, c)| c.name == primitive)
        .map(|(i, _)| i)
        .collect();
    if regions.is_empty() {
        space.concepts.require(primitive)?;
    }
    let mut best: Option<(f64, usize, DVector<f64>)> = None;
    for &ri in &regions {
        let region = &space.concepts.concepts[ri];
        let p = DVector::from_column_slice(&region.prototype);
        let sigma = DMatrix::from_fn(k, k, |i, j| region.covariance[i][j]);
        let m = &a * &sigma * a.transpose();
        let rhs = &b - &a * &p;
        let y = match m.clone().cholesky() {
            Some(ch) => ch.solve(&rhs),
            None => m.svd(true, true).solve(&rhs, 1e-12).map_err(|e| ConceptError::Numeric {
                what: "generation".into(),
                message: e.into(),
            })?,
        };
        let cost = y.dot(&(&a * &sigma * a.transpose() * &y));
        let c = p + &sigma * a.transpose() * y;
        if best.as_ref().map_or(true, |(bc, _, _)| cost < *bc) {
            best = Some((cost, ri, c));
        }
    }
    let (_, region, c) = best.expect("at least one region");
    let miss = &a * &c - &b;
    for (r, &ch) in idx.iter().enumerate() {
        let err = miss[r] * space.scales[ch];
        if err.abs() > 1e-9 {
            return Err(ConceptError::Unreachable { channel: CHANNELS[ch].into(), residual: err });
        }
    }
    let coefficients: Vec<f64> = c.iter().copied().collect();
    let rel = space.decode(&coefficients);
    let path = (0..n).map(|j| std::array::from_fn(|ch| start[ch] + rel[ch][j])).collect();
    Ok(Typical {
        region,
        typicality: space.concepts.concepts[region].typicality(&coefficients),
        coefficients,
        path,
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
    /// up to ±1.6 rad, meet their ends and stay close to the straight line (typical motions),
    /// where the least-norm correction of `ActionSpace::generate` loops far off it.
    #[test]
    fn typical_paths_are_natural_moves() {
        let kb = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../kb");
        let Ok(space) = ActionSpace::load(&kb) else { return };
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut worst_typical, mut worst_plain) = (0.0f64, 0.0f64);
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
            if m.choice != Choice::Straight {
                let plain = space.generate(&m.primitive, from, to).unwrap();
                worst_plain = worst_plain.max(max_deviation(&plain.path) / len);
            }
        }
        eprintln!(
            "worst deviation / length: typical {worst_typical:.3}, least-norm {worst_plain:.3}"
        );
        assert!(worst_typical < 0.15, "{worst_typical}");
    }
}
