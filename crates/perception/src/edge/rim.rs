//! An edge fitted as the camera sees it: a plain step or a face, a rim and the table
//! ([`fit_rim`]), on colour or on luma ([`EdgeSignal`], [`luma_sees_rim`]).

use super::*;

/// An object's edge as fitted by [`fit_rim`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RimFit {
    /// Where the outer edge lies relative to the outline the profile was measured around,
    /// pixels (positive outwards).
    pub outer: f64,
    /// The rim's level as a fraction of the face–table contrast (1: no rim).
    pub level: f64,
    /// The rim's width, pixels (0: no rim).
    pub width: f64,
    /// RMS residual of the fit, fraction of the contrast.
    pub rms: f64,
}

/// Fits an edge spread function `esf` (on [`grid`]) as seen by the camera `g`: a plain edge
/// G(t − t_out), or two steps, face → rim at t_out − w and rim → table at t_out. Least squares
/// over t_out in [−2, 2] px and w in [0.6, 2] px (coarse grid, then a fine one around the
/// best), the rim level r in closed form within [0.3, 1.3]. Rims narrower than 0.6 px are not
/// fitted: they look like a plain edge shifted by (1 − r)·w, so a fit would trade r, w and
/// t_out against each other on noise. The rim is kept only when it brings the RMS residual
/// below 0.7 of the plain edge's and below 0.03. `None` for a profile of the wrong length or
/// with non-finite values, and when even the better model leaves an RMS residual above 0.04
/// of the contrast (a shadow beside the object, JPEG blocks: the profile is not an edge's).
pub fn fit_rim(esf: &[f64], g: &StepResponse) -> Option<RimFit> {
    fit_edge(&[EdgeProfile { esf, g, levels: RIM_LEVEL }])
}

/// One signal's profile of an edge.
#[derive(Debug, Clone, Copy)]
pub(super) struct EdgeProfile<'a> {
    /// The edge spread function, on [`grid`].
    esf: &'a [f64],
    /// How the camera spreads this signal's edges.
    g: &'a StepResponse,
    /// The range of rim levels fitted.
    levels: (f64, f64),
}

/// The least-squares edge of [`fit_rim`] (one geometry over several profiles of the same edge,
/// their squared residuals summed; the level returned is the first profile's).
pub(super) fn fit_edge(parts: &[EdgeProfile<'_>]) -> Option<RimFit> {
    if parts.is_empty()
        || parts.iter().any(|p| p.esf.len() != G_LEN || p.esf.iter().any(|v| !v.is_finite()))
    {
        return None;
    }
    let ts: Vec<f64> = grid().collect();
    let eval_one = |part: &EdgeProfile<'_>, t_out: f64, w: f64| -> (f64, f64) {
        let (esf, g) = (part.esf, part.g);
        if w < 1e-9 {
            let e: f64 = ts.iter().zip(esf).map(|(t, m)| (m - g.at(t - t_out)).powi(2)).sum();
            return (e, 1.0);
        }
        let t_in = t_out - w;
        let (mut sxx, mut sxy) = (0.0, 0.0);
        for (t, m) in ts.iter().zip(esf) {
            let gi = g.at(t - t_in);
            let x = g.at(t - t_out) - gi;
            sxx += x * x;
            sxy += x * (m - gi);
        }
        let r = if sxx > 1e-9 { (sxy / sxx).clamp(part.levels.0, part.levels.1) } else { 1.0 };
        let e: f64 = ts
            .iter()
            .zip(esf)
            .map(|(t, m)| {
                let gi = g.at(t - t_in);
                (m - gi - r * (g.at(t - t_out) - gi)).powi(2)
            })
            .sum();
        (e, r)
    };
    let eval = |t_out: f64, w: f64| -> (f64, f64) {
        let mut total = 0.0;
        let mut first = 1.0;
        for (k, part) in parts.iter().enumerate() {
            let (e, r) = eval_one(part, t_out, w);
            total += e;
            if k == 0 {
                first = r;
            }
        }
        (total, first)
    };
    // (squared error, t_out, w, r)
    let search =
        |best: &mut (f64, f64, f64, f64), outs: &mut dyn Iterator<Item = f64>, ws: &[f64]| {
            for t_out in outs {
                for &w in ws {
                    let (e, r) = eval(t_out, w);
                    if e < best.0 {
                        *best = (e, t_out, w, r);
                    }
                }
            }
        };
    let mut plain = (f64::INFINITY, 0.0, 0.0, 1.0);
    search(&mut plain, &mut (0..=80).map(|i| -2.0 + 0.05 * i as f64), &[0.0]);
    let o = plain.1;
    search(&mut plain, &mut (-10..=10).map(|i| o + 0.005 * i as f64), &[0.0]);
    let mut best = (f64::INFINITY, 0.0, 0.0, 1.0);
    let coarse_w: Vec<f64> =
        (0..=14).map(|i| RIM_MIN_WIDTH + (2.0 - RIM_MIN_WIDTH) * i as f64 / 14.0).collect();
    search(&mut best, &mut (0..=80).map(|i| -2.0 + 0.05 * i as f64), &coarse_w);
    let (o, w) = (best.1, best.2);
    let fine_w: Vec<f64> =
        (-10..=10).map(|i| w + 0.02 * i as f64).filter(|v| *v >= RIM_MIN_WIDTH).collect();
    search(&mut best, &mut (-10..=10).map(|i| o + 0.005 * i as f64), &fine_w);
    let rms = |e: f64| (e / (G_LEN * parts.len()) as f64).sqrt();
    // (A NaN residual keeps the plain edge.)
    if best.0 >= RIM_GAIN * RIM_GAIN * plain.0 || best.0.is_nan() || rms(best.0) > RIM_MAX_RMS {
        best = plain;
    }
    if rms(best.0) > EDGE_MAX_RMS {
        return None;
    }
    let (e, outer, width, level) = best;
    Some(RimFit { outer, level, width, rms: rms(e) })
}

/// The fraction of "inside" colour of `c` on the line from `cout` (0) along `d` (1 at
/// `cout + d`; `dd` = |d|²).
pub(super) fn fraction(c: [f64; 3], cout: [f64; 3], d: [f64; 3], dd: f64) -> f64 {
    ((c[0] - cout[0]) * d[0] + (c[1] - cout[1]) * d[1] + (c[2] - cout[2]) * d[2]) / dd
}

/// What an edge's profile is measured on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EdgeSignal {
    /// The whole colour difference (B, G, R): the fraction of the way from the outside colour
    /// to the inside one. Any contrast counts, but where chroma is stored at a lower
    /// resolution its part of the edge is spread wider than luma's.
    #[default]
    Colour,
    /// Luma alone (BT.601 Y): as sharp as the camera, whatever its chroma resolution, for
    /// edges with enough brightness contrast ([`LUMA_MIN_CONTRAST`]).
    Luma,
}

/// Smallest luma contrast (levels of 255) across an edge for [`EdgeSignal::Luma`] to locate
/// it: a few times the noise of a compressed video's luma.
pub const LUMA_MIN_CONTRAST: f64 = 24.0;

/// The signal's contrast between `cin` and `cout` (squared, as [`fraction_of`] divides by
/// it) and its fraction of `c`.
pub(super) fn contrast_of(signal: EdgeSignal, d: [f64; 3]) -> f64 {
    match signal {
        EdgeSignal::Colour => d[0] * d[0] + d[1] * d[1] + d[2] * d[2],
        EdgeSignal::Luma => luma(d).powi(2),
    }
}

/// The fraction of "inside" signal of `c` (see [`fraction`]); `dd` from [`contrast_of`].
pub(super) fn fraction_of(
    signal: EdgeSignal,
    c: [f64; 3],
    cout: [f64; 3],
    d: [f64; 3],
    dd: f64,
) -> f64 {
    match signal {
        EdgeSignal::Colour => fraction(c, cout, d, dd),
        EdgeSignal::Luma => {
            let diff = [c[0] - cout[0], c[1] - cout[1], c[2] - cout[2]];
            luma(diff) * luma(d) / dd
        }
    }
}

/// BT.601 luma of a B, G, R triple (or difference).
pub(super) fn luma(c: [f64; 3]) -> f64 {
    LUMA_BGR[0] * c[0] + LUMA_BGR[1] * c[1] + LUMA_BGR[2] * c[2]
}

/// The median luma (levels of 255) 2.5 px inside and 3.5 px outside `contour` along its
/// outward `normals` (where [`halfway_crossings`] takes the two sides' colours): the object's
/// face and the table beside it. `None` without samples.
pub fn luma_levels(
    bgr: &[u8],
    w: usize,
    h: usize,
    contour: &[[f64; 2]],
    normals: &[[f64; 2]],
) -> Option<(f64, f64)> {
    let (mut fin, mut fout) = (Vec::new(), Vec::new());
    for (p, n) in contour.iter().zip(normals) {
        let cin = sample_bgr(bgr, w, h, p[0] - 2.5 * n[0], p[1] - 2.5 * n[1]);
        let cout = sample_bgr(bgr, w, h, p[0] + 3.5 * n[0], p[1] + 3.5 * n[1]);
        if let (Some(a), Some(b)) = (cin, cout) {
            fin.push(luma(a));
            fout.push(luma(b));
        }
    }
    if fin.is_empty() {
        return None;
    }
    let median = |v: &mut Vec<f64>| {
        let k = v.len() / 2;
        *v.select_nth_unstable_by(k, f64::total_cmp).1
    };
    Some((median(&mut fin), median(&mut fout)))
}

/// How dark a shaded rim may be, as a share of its face's luma, for [`luma_sees_rim`]: the
/// world's rims are 0.82 of the face; real edges turning from the light darker still.
pub const SHADED_RIM: f64 = 0.7;

/// Whether an edge between a face of luma `face` and a table of luma `table` (levels, from
/// [`luma_levels`]) can be located on luma alone, rim included: the face differs from the
/// table by [`LUMA_MIN_CONTRAST`], and so would a rim shaded down to [`SHADED_RIM`] of the
/// face. A darker face always qualifies (shading takes its rim further from the table); a
/// face only a little brighter than the table may have a rim as bright as the table, which
/// luma cannot tell from it (a yellow on the world's grey table: its luma edge lies a pixel
/// inside the object), so its edge is located on colour.
pub fn luma_sees_rim(levels: Option<(f64, f64)>) -> bool {
    let Some((face, table)) = levels else { return false };
    table - face >= LUMA_MIN_CONTRAST || SHADED_RIM * face - table >= LUMA_MIN_CONTRAST
}
