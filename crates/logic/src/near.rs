//! Which objects of a scene are near each other (outline gap under [`NEAR_GAP`]), found
//! without comparing every pair exactly: the scene-time cost of `near/2` and `on/2`.

use rustc_hash::FxHashMap;

use super::builtin::NEAR_GAP;
use super::value::Val;
use mimesis_core::geom::Superellipse;

/// An object of the scene as the engine sees it.
#[derive(Debug, Clone)]
pub struct ObjGeom {
    /// Its id as a symbol.
    pub(crate) sym: Val,
    /// Its outline in the table frame.
    pub(crate) se: Superellipse,
}

impl ObjGeom {
    /// An object with this symbol and outline (table frame, metres).
    pub fn new(sym: Val, se: Superellipse) -> ObjGeom {
        ObjGeom { sym, se }
    }

    /// Its outline (table frame, metres).
    pub fn outline(&self) -> &Superellipse {
        &self.se
    }
}

/// Pairs (i < j) of objects whose outline gap is under [`NEAR_GAP`]: a grid finds candidates,
/// circle bounds settle most pairs, a refined polygon gap all but a ±0.5 mm band around the
/// threshold, where `Superellipse::gap` decides.
pub fn near_pairs(objs: &[ObjGeom]) -> Vec<(usize, usize)> {
    let rmax: Vec<f64> = objs.iter().map(|o| o.se.bounding_radius()).collect();
    let rmin: Vec<f64> = objs.iter().map(|o| inner_radius(&o.se)).collect();
    // Each outline polygon made when a pair first needs it: most objects have none.
    let mut polys: Vec<Option<Vec<[f64; 2]>>> = vec![None; objs.len()];
    let cell = 2.0 * rmax.iter().copied().fold(0.0, f64::max) + NEAR_GAP + 1e-9;
    let mut grid: FxHashMap<(i64, i64), Vec<usize>> = FxHashMap::default();
    let key = |o: &ObjGeom| ((o.se.x / cell).floor() as i64, (o.se.y / cell).floor() as i64);
    for (i, o) in objs.iter().enumerate() {
        grid.entry(key(o)).or_default().push(i);
    }
    let mut out = Vec::new();
    for (i, o) in objs.iter().enumerate() {
        let (cx, cy) = key(o);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(cands) = grid.get(&(cx + dx, cy + dy)) else { continue };
                for &j in cands {
                    if j <= i {
                        continue;
                    }
                    let d = (o.se.x - objs[j].se.x).hypot(o.se.y - objs[j].se.y);
                    if d - rmax[i] - rmax[j] >= NEAR_GAP {
                        continue;
                    }
                    let near = d - rmin[i] - rmin[j] < NEAR_GAP || {
                        for k in [i, j] {
                            if polys[k].is_none() {
                                polys[k] = Some(objs[k].se.outline(64));
                            }
                        }
                        let (pi, pj) = (polys[i].as_deref(), polys[j].as_deref());
                        let g = poly_gap(pi.unwrap_or(&[]), pj.unwrap_or(&[]), &o.se, &objs[j].se);
                        if (g - NEAR_GAP).abs() > 0.0005 {
                            g < NEAR_GAP
                        } else {
                            o.se.gap(&objs[j].se) < NEAR_GAP
                        }
                    };
                    if near {
                        out.push((i, j));
                    }
                }
            }
        }
    }
    out
}

/// A radius the outline never comes closer to the centre than: the smaller semi-axis for an
/// exponent of 2 or more (the outline holds the ellipse of its axes), else that times
/// 2^(1/2 − 1/m) (at most 2^(1 − m/2) is |cos φ|^m + |sin φ|^m, at 45°).
fn inner_radius(se: &Superellipse) -> f64 {
    let r = se.a.min(se.b);
    if se.m >= 2.0 {
        r
    } else {
        r * 2f64.powf(0.5 - 1.0 / se.m)
    }
}

/// Gap between two outlines: the closest pair of edges of the 64-point polygons, refined at
/// the resolution of a 256-point outline around them (what `Superellipse::gap` computes,
/// without its all-pairs cost); 0 if a vertex of one lies inside the other.
fn poly_gap(pa: &[[f64; 2]], pb: &[[f64; 2]], a: &Superellipse, b: &Superellipse) -> f64 {
    // A vertex outside the circle about the other's rectangle (which holds the outline at any
    // exponent) is outside the other: only the others are tested exactly.
    let inside = |p: &[f64; 2], se: &Superellipse| {
        (p[0] - se.x).powi(2) + (p[1] - se.y).powi(2) <= (se.a * se.a + se.b * se.b) * 1.000001
            && se.contains(p[0], p[1])
    };
    if pa.iter().any(|p| inside(p, b)) || pb.iter().any(|p| inside(p, a)) {
        return 0.0;
    }
    let (ia, ib) = closest_vertices(pa, pb);
    let n = pa.len();
    let local = |se: &Superellipse, i: usize| -> Vec<[f64; 2]> {
        // Polar angles from 2 coarse steps before to 2 after, at 4x the resolution.
        (-8i64..=8)
            .map(|k| {
                let phi = std::f64::consts::TAU * (i as f64 + k as f64 / 4.0) / n as f64;
                let r = se.radius(phi);
                let (x, y) = se.to_frame(r * phi.cos(), r * phi.sin());
                [x, y]
            })
            .collect()
    };
    let (la, lb) = (local(a, ia), local(b, ib));
    let mut best = f64::INFINITY;
    for (poly, pts) in [(&la, &lb), (&lb, &la)] {
        for w in poly.windows(2) {
            for q in pts.iter() {
                best = best.min(seg_d2(*q, w[0], w[1]));
            }
        }
    }
    best.sqrt()
}

fn seg_d2(p: [f64; 2], s: [f64; 2], e: [f64; 2]) -> f64 {
    let (dx, dy) = (e[0] - s[0], e[1] - s[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 == 0.0 {
        0.0
    } else {
        (((p[0] - s[0]) * dx + (p[1] - s[1]) * dy) / l2).clamp(0.0, 1.0)
    };
    let (ux, uy) = (p[0] - s[0] - t * dx, p[1] - s[1] - t * dy);
    ux * ux + uy * uy
}

/// Indices of the closest pair of vertices of two polygons.
fn closest_vertices(pa: &[[f64; 2]], pb: &[[f64; 2]]) -> (usize, usize) {
    let mut best = (f64::INFINITY, 0, 0);
    for (i, p) in pa.iter().enumerate() {
        for (j, q) in pb.iter().enumerate() {
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            if d < best.0 {
                best = (d, i, j);
            }
        }
    }
    (best.1, best.2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Objects of every exponent (concave to boxy) and size, packed so that many pairs lie
    /// near the threshold; a fixed linear congruential sequence, so the test is the same on
    /// every run.
    fn scene(n: usize, seed: u64) -> Vec<ObjGeom> {
        let mut x = seed;
        let mut next = move || {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|i| {
                let a = 0.01 + 0.04 * next();
                let se = Superellipse {
                    a,
                    b: a * (0.3 + 0.7 * next()),
                    m: [0.6, 1.0, 1.5, 2.0, 4.0, 10.0][(next() * 6.0) as usize % 6],
                    x: next() * 0.6,
                    y: next() * 0.6,
                    theta: next() * 6.0 - 3.0,
                };
                ObjGeom::new(Val::sym(i as u32), se)
            })
            .collect()
    }

    #[test]
    fn the_inner_radius_is_never_passed_by_the_outline() {
        for o in scene(300, 3) {
            let r = inner_radius(&o.se);
            for p in o.se.outline(720) {
                assert!((p[0] - o.se.x).hypot(p[1] - o.se.y) >= r * (1.0 - 1e-12), "{:?}", o.se);
            }
        }
    }

    #[test]
    fn near_pairs_are_the_pairs_whose_gap_is_under_the_threshold() {
        for seed in [1, 2] {
            let objs = scene(80, seed);
            let found: std::collections::BTreeSet<(usize, usize)> =
                near_pairs(&objs).into_iter().collect();
            for i in 0..objs.len() {
                for j in i + 1..objs.len() {
                    let g = objs[i].se.gap(&objs[j].se);
                    if (g - NEAR_GAP).abs() < 1e-6 {
                        continue; // within the exact gap's own precision of the threshold
                    }
                    assert_eq!(found.contains(&(i, j)), g < NEAR_GAP, "{i} {j}: gap {g}");
                }
            }
        }
    }
}
