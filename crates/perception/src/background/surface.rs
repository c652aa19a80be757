//! Which smooth surface is the table: the fits from the image's most common colours (wide and
//! narrow first bands), a fit two disjoint others share dropped as their blend, and of the
//! rest the one that holds the image's border around the others.

use super::{
    luma_chroma, residuals, robust_sigma, solve, ShadeMap, MIN_SURFACE_FRACTION, SURFACE_CHROMA,
    SURFACE_LUMA, TERMS,
};

/// How many of the most common colours the surface fit is started from.
pub(super) const START_BINS: usize = 6;

/// A smooth surface fitted from one start.
pub(super) struct SurfaceFit {
    pub(super) coef: [[f64; 3]; TERMS],
    /// Robust spread of ln(brightness ratio) and of chromaticity distance on the inliers.
    pub(super) sq: f64,
    pub(super) sc: f64,
    pub(super) inlier: Vec<bool>,
    /// Share of the samples within [`SURFACE_LUMA`] and [`SURFACE_CHROMA`] of the fit.
    pub(super) fraction: f64,
    /// The samples of the start colour.
    pub(super) seed: Vec<bool>,
}

/// The cubic fitted robustly from the samples `inlier` marks (the start): 8 refits on the
/// samples that agree with the last fit, within wide bands first (`narrow`: the narrowest
/// bands the surface's own spread may set, so that it does not bend into an alike surface
/// next to it), then bands set by the surface's own spread. `None` when too few samples determine it.
pub(super) fn refine(
    pos: &[[f64; TERMS]],
    col: &[[f64; 3]],
    lc: &[(f64, [f64; 2])],
    seed: Vec<bool>,
    narrow: bool,
) -> Option<SurfaceFit> {
    let mut inlier = seed.clone();
    let mut coef = [[0.0; 3]; TERMS];
    {
        let n = inlier.iter().filter(|b| **b).count().max(1) as f64;
        for (c, _) in col.iter().zip(&inlier).filter(|(_, b)| **b) {
            for k in 0..3 {
                coef[0][k] += c[k] / n;
            }
        }
    }
    let (mut sq, mut sc): (f64, f64) = (0.1, 0.02);
    for it in 0..8 {
        // Wide bands first, then bands set by the table's own spread (bounded, so a
        // textured image cannot widen them into accepting everything).
        let (bq, bc) = if it < 3 && !narrow {
            (0.25, 0.04)
        } else if it < 3 {
            (0.08, 0.012)
        } else {
            ((4.0 * sq).clamp(0.08, 0.25), (4.0 * sc).clamp(0.012, 0.04))
        };
        let (dq, dcs) = residuals(&coef, pos, lc);
        for i in 0..col.len() {
            inlier[i] = dq[i].abs() < bq && dcs[i] < bc;
        }
        let mut aq: Vec<f64> = dq.iter().zip(&inlier).filter(|x| *x.1).map(|x| *x.0).collect();
        let med = {
            let mut t = aq.clone();
            let k = t.len() / 2;
            if t.is_empty() {
                0.0
            } else {
                *t.select_nth_unstable_by(k, f64::total_cmp).1
            }
        };
        for v in aq.iter_mut() {
            *v = (*v - med).abs();
        }
        let mut ac: Vec<f64> = dcs.iter().zip(&inlier).filter(|x| *x.1).map(|x| *x.0).collect();
        sq = robust_sigma(&mut aq).max(0.005);
        sc = robust_sigma(&mut ac).max(0.001);
        coef = solve(pos, col, &inlier)?;
    }
    let (dq, dcs) = residuals(&coef, pos, lc);
    let on = dq.iter().zip(&dcs).filter(|(q, c)| q.abs() < SURFACE_LUMA && **c < SURFACE_CHROMA);
    let fraction = on.count() as f64 / col.len() as f64;
    Some(SurfaceFit { coef, sq, sc, inlier, fraction, seed })
}

/// The model's colour drift over the table
/// ([`TableModel::colour_drift`](super::TableModel::colour_drift)): over the samples within
/// [`SURFACE_LUMA`] and [`SURFACE_CHROMA`] of the cubic times the light map (`dq`, `dcs`
/// their residuals, `cell` their cells), the 95th percentile of the distance of the cubic's
/// chromaticity from its median. 0 when no sample is on the table.
pub(super) fn colour_drift(
    coef: &[[f64; 3]; TERMS],
    pos: &[[f64; TERMS]],
    dq: &[f64],
    dcs: &[f64],
    cell: &[usize],
    shade: &ShadeMap,
) -> f64 {
    let chroma: Vec<[f64; 2]> = pos
        .iter()
        .zip(dq.iter().zip(dcs))
        .zip(cell)
        .filter(|((_, (q, c)), &i)| {
            (**q - f64::from(shade.grid[i])).abs() < SURFACE_LUMA && **c < SURFACE_CHROMA
        })
        .map(|((t, _), _)| {
            let mut m = [0.0; 3];
            for (tk, ck) in t.iter().zip(coef) {
                for k in 0..3 {
                    m[k] += tk * ck[k];
                }
            }
            luma_chroma(m.map(|v| v.max(0.0))).1
        })
        .collect();
    if chroma.is_empty() {
        return 0.0;
    }
    let median = |k: usize| {
        let mut v: Vec<f64> = chroma.iter().map(|c| c[k]).collect();
        let n = v.len() / 2;
        *v.select_nth_unstable_by(n, f64::total_cmp).1
    };
    let (b, g) = (median(0), median(1));
    let mut d: Vec<f64> = chroma.iter().map(|c| (c[0] - b).hypot(c[1] - g)).collect();
    let k = (d.len() - 1) * 95 / 100;
    *d.select_nth_unstable_by(k, f64::total_cmp).1
}

/// The share of the table area's rim (its samples next to the image border or to a cell
/// outside the table area) that a surface holds, on the reduced grid (`on` per sample,
/// `cell` its cell of the `sw × sh` grid). The table is what the objects lie on: it
/// surrounds them and so meets the border around them, while objects meet it only where
/// they are cut by it (water_coins.jpg: the white ground holds 93 % of the rim, the
/// coins, which cover more of the image, 2.5 %).
pub(super) fn border_share(on: &[bool], cell: &[usize], (sw, sh): (usize, usize)) -> f64 {
    // -1 outside the table area, 0 off the surface, 1 on it.
    let mut g = vec![-1i8; sw * sh];
    for (&o, &c) in on.iter().zip(cell) {
        g[c] = i8::from(o);
    }
    let at = |x: i64, y: i64| -> i8 {
        if x < 0 || y < 0 || x >= sw as i64 || y >= sh as i64 {
            -1
        } else {
            g[y as usize * sw + x as usize]
        }
    };
    let (mut rim, mut held) = (0usize, 0usize);
    for (i, &v) in g.iter().enumerate() {
        let (x, y) = ((i % sw) as i64, (i / sw) as i64);
        let at_rim =
            [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|(dx, dy)| at(x + dx, y + dy) < 0);
        if v >= 0 && at_rim {
            rim += 1;
            held += usize::from(v == 1);
        }
    }
    held as f64 / rim.max(1) as f64
}

/// Whether surface `a` (a fit and its [`border_share`]) is the table rather than `b`: a
/// surface that can be a table ([`MIN_SURFACE_FRACTION`]) before one that cannot; of two
/// that can, the one that meets the border around the other ([`BORDER_MARGIN`] more of the
/// rim); otherwise the one that explains more of the image.
pub(super) fn lies_under(a: &(SurfaceFit, f64), b: &(SurfaceFit, f64)) -> bool {
    let (ta, tb) = (a.0.fraction >= MIN_SURFACE_FRACTION, b.0.fraction >= MIN_SURFACE_FRACTION);
    if ta != tb {
        return ta;
    }
    if ta && (a.1 - b.1).abs() > BORDER_MARGIN {
        return a.1 > b.1;
    }
    a.0.fraction > b.0.fraction
}

/// Whether fit `i` of `fits` (each with its samples on it) is two surfaces, one beside or on
/// the other: two other fits, disjoint (sharing under [`DISJOINT`] of the smaller's samples),
/// each hold at least [`PART_OF`] of its samples, together all but [`PART_OF`] of them. A
/// cubic with wide bands bends from one surface to the next when they are alike (a white
/// sheet on a pale grey table, seen at a slant, the far table as bright as the near sheet);
/// fits with narrow bands keep them apart, and the one below is then chosen by its rim.
pub(super) fn two_surfaces(fits: &[(SurfaceFit, f64, Vec<bool>)], i: usize) -> bool {
    let count = |a: &[bool], b: &[bool]| a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let on = |a: &[bool]| a.iter().filter(|x| **x).count();
    let a = &fits[i].2;
    let na = on(a);
    if na == 0 {
        return false;
    }
    let share = |n: usize| n as f64 / na as f64;
    let others: Vec<&Vec<bool>> =
        fits.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, f)| &f.2).collect();
    for (j, b) in others.iter().enumerate() {
        for c in &others[j + 1..] {
            if (count(b, c) as f64) >= DISJOINT * on(b).min(on(c)).max(1) as f64 {
                continue;
            }
            let (ab, ac) = (count(a, b), count(a, c));
            if share(ab) >= PART_OF && share(ac) >= PART_OF && share(ab + ac) >= 1.0 - PART_OF {
                return true;
            }
        }
    }
    false
}

/// Most of the smaller surface's samples two fits may share and still be two surfaces.
pub(super) const DISJOINT: f64 = 0.1;

/// Least share of a fit's samples each of two surfaces must hold for the fit to be their
/// blend, and most the two may leave of it.
pub(super) const PART_OF: f64 = 0.2;

/// How much more of the rim one surface must hold than another to be the one the other lies
/// on: well beyond what the same surface fitted from neighbouring starts varies by (stuff.jpg:
/// 0.89–0.91), well under what a table and its objects differ by (water_coins.jpg: 0.93
/// against 0.03).
pub(super) const BORDER_MARGIN: f64 = 0.2;
