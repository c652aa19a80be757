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
    let polys: Vec<Vec<[f64; 2]>> = objs.iter().map(|o| o.se.outline(64)).collect();
    let rmin: Vec<f64> = objs
        .iter()
        .zip(&polys)
        .map(|(o, p)| {
            p.iter().map(|q| (q[0] - o.se.x).hypot(q[1] - o.se.y)).fold(f64::INFINITY, f64::min)
                * 0.99
        })
        .collect();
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
                        let g = poly_gap(&polys[i], &polys[j], &o.se, &objs[j].se);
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

/// Gap between two outlines: the closest pair of edges of the 64-point polygons, refined at
/// the resolution of a 256-point outline around them (what `Superellipse::gap` computes,
/// without its all-pairs cost); 0 if a vertex of one lies inside the other.
fn poly_gap(pa: &[[f64; 2]], pb: &[[f64; 2]], a: &Superellipse, b: &Superellipse) -> f64 {
    if pa.iter().any(|p| b.contains(p[0], p[1])) || pb.iter().any(|p| a.contains(p[0], p[1])) {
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
