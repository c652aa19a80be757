//! Placement symmetry: a relative placement stands for every placement congruent to it under
//! the reference's symmetry, and "next to" without an offset for both sides and both ends;
//! the planner tries them in turn (see [`equivalent_offsets`]).

use super::geometry::resolve_offset;
use super::plan::{default_offset, NEXT_TO_GAP};
use mimesis_core::scene::SceneObject;

/// The placements equivalent to putting `obj` at `offset` (metres, radians, in the
/// reference's frame) from `reference`, the literal one first.
///
/// A reference's frame is only defined up to its shape's symmetry: perception cannot tell a
/// rectangle at θ from one at θ + π, and both superellipses are mirror-symmetric, so an
/// offset rotated by the reference's orientation period (π for elongated shapes, π/2 for
/// squarish ones, π/4 steps for circles) or mirrored across the reference's axis
/// (`(dx, −dy, −dθ)`) puts the two objects in a congruent configuration: the same relation.
/// Without an offset ("next to"), the candidates are [`default_offset`] (beside the
/// reference, on the side the object comes from), the other side, then the two ends, all
/// parallel and [`NEXT_TO_GAP`] apart. After the first, candidates come nearest the object
/// first (shortest transfer).
pub fn equivalent_offsets(
    obj: &SceneObject,
    reference: &SceneObject,
    offset: Option<[f64; 3]>,
) -> Vec<[f64; 3]> {
    use std::f64::consts::{FRAC_PI_4, TAU};
    let mut out: Vec<[f64; 3]> = match offset {
        Some(o) => {
            let period = reference.superellipse().symmetry_period().unwrap_or(FRAC_PI_4);
            let n = (TAU / period).round().max(1.0) as usize;
            let mut v = Vec::with_capacity(2 * n);
            for mirror in [false, true] {
                let base = if mirror { [o[0], -o[1], -o[2]] } else { o };
                for k in 0..n {
                    let (s, c) = (k as f64 * period).sin_cos();
                    v.push([
                        c * base[0] - s * base[1],
                        s * base[0] + c * base[1],
                        base[2] + k as f64 * period,
                    ]);
                }
            }
            v
        }
        None => {
            let d = default_offset(obj, reference);
            let along = reference.shape.a + obj.shape.a + NEXT_TO_GAP;
            vec![d, [0.0, -d[1], 0.0], [along, 0.0, 0.0], [-along, 0.0, 0.0]]
        }
    };
    // Drop duplicates (a mirror of a symmetric offset is itself).
    let mut uniq: Vec<[f64; 3]> = Vec::new();
    for c in out.drain(..) {
        let same = |u: &[f64; 3]| {
            (u[0] - c[0]).abs() < 1e-9
                && (u[1] - c[1]).abs() < 1e-9
                && mimesis_core::geom::wrap_angle(u[2] - c[2]).abs() < 1e-9
        };
        if !uniq.iter().any(same) {
            uniq.push(c);
        }
    }
    let dist = |off: &[f64; 3]| {
        let (x, y, _) = resolve_offset(reference, *off);
        (x - obj.pose.x).hypot(y - obj.pose.y)
    };
    uniq[1..].sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    uniq
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};
    use proptest::prelude::*;

    fn obj(id: &str, a: f64, b: f64, m: f64, x: f64, y: f64, theta: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a, b, m },
            pose: Pose { x, y, theta },
            color: Hsv { h: 55.0, s: 0.9, v: 0.9 },
        }
    }

    fn placed(o: &SceneObject, r: &SceneObject, off: [f64; 3]) -> SceneObject {
        let (x, y, theta) = resolve_offset(r, off);
        SceneObject { pose: Pose { x, y, theta }, ..o.clone() }
    }

    proptest! {
        /// The placements equivalent under the reference's symmetry are congruent: the same
        /// distance between the centres and the same gap between the outlines as the literal
        /// one (references whose symmetry is exact: elongated, or a = b).
        #[test]
        fn equivalent_offsets_are_congruent(
            elongated in any::<bool>(),
            b in 0.02f64..0.04, aspect in 1.3f64..2.2, m in 2.0f64..8.0,
            ob in 0.02f64..0.03, oaspect in 1.0f64..2.0,
            rt in -3.0f64..3.0, dir in -3.2f64..3.2, dist in 0.09f64..0.2, dt in -1.5f64..1.5,
        ) {
            let a = if elongated { b * aspect } else { b };
            // a = b: a true circle (m = 2) or a square (m ≥ 2.6); symmetry_period treats m
            // within 0.3 of 2 as a circle, whose π/4 steps are then only nearly symmetries.
            let m = if !elongated && m < 2.6 { 2.0 } else { m };
            let r = obj("r", a, b, m, 0.6, 0.4, rt);
            let o = obj("o", ob * oaspect, ob, 6.0, 0.3, 0.2, 0.0);
            let off = [dist * dir.cos(), dist * dir.sin(), dt];
            let cands = equivalent_offsets(&o, &r, Some(off));
            prop_assert_eq!(cands[0], off);
            // Elongated: D2 (4 placements); squares: D4 (8); circles: π/4 steps and mirrors (16);
            // fewer when a mirror image is the offset itself.
            let n = if elongated { 4 } else if (m - 2.0).abs() < 0.3 { 16 } else { 8 };
            prop_assert!(cands.len() <= n && cands.len() * 2 >= n, "{} of {}", cands.len(), n);
            let g0 = placed(&o, &r, off).superellipse().gap(&r.superellipse());
            for c in &cands {
                prop_assert!((c[0].hypot(c[1]) - dist).abs() < 1e-9);
                let g = placed(&o, &r, *c).superellipse().gap(&r.superellipse());
                prop_assert!((g - g0).abs() < 1e-3, "gap {} vs {}", g, g0);
            }
        }

        /// "Next to" without an offset: both sides and both ends, all parallel to the
        /// reference with NEXT_TO_GAP between the outlines.
        #[test]
        fn next_to_candidates_keep_the_gap(
            b in 0.02f64..0.03, aspect in 1.5f64..2.2, m in 4.0f64..8.0, rt in -3.0f64..3.0,
            ox in 0.1f64..1.1, oy in 0.1f64..0.7,
        ) {
            let r = obj("r", b * aspect, b, m, 0.6, 0.4, rt);
            let o = obj("o", 0.025 * aspect, 0.025, m, ox, oy, 0.3);
            let cands = equivalent_offsets(&o, &r, None);
            prop_assert_eq!(cands.len(), 4);
            prop_assert_eq!(cands[0], default_offset(&o, &r));
            for c in &cands {
                let g = placed(&o, &r, *c).superellipse().gap(&r.superellipse());
                prop_assert!((g - NEXT_TO_GAP).abs() < 1e-3, "gap {}", g);
            }
        }
    }
}
