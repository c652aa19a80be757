//! An edge's profile: where it crosses halfway ([`halfway_crossings`]), and its edge spread
//! function, pooled from every pixel near a model outline ([`spread_profile`], [`Esf`]).

use super::rim::{contrast_of, fraction_of, luma};
use super::*;

/// Where a profile first falls below one half, scanning outwards from −2 px to +3.5 px in
/// quarter pixels (linear between samples); `frac(s)` is the fraction of "inside" colour at
/// offset s. `None` when the profile leaves the image first or never crosses.
pub fn halfway_crossing(frac: impl Fn(f64) -> Option<f64>) -> Option<f64> {
    let mut prev = (-2.0, frac(-2.0).unwrap_or(1.0));
    let mut s = -1.75;
    while s <= 3.5 + 1e-9 {
        let f = frac(s)?;
        if prev.1 >= 0.5 && f < 0.5 {
            let t = (prev.1 - 0.5) / (prev.1 - f).max(1e-12);
            return Some(prev.0 + t * (s - prev.0));
        }
        prev = (s, f);
        s += 0.25;
    }
    None
}

/// Moves contour points (pixel centres of the outermost object pixels) to their halfway
/// crossings along their outward unit `normals` (e.g.
/// [`crate::contour::outward_normals`] with k = 2);
/// points without enough contrast across the edge (or whose profile leaves the image) are put
/// half a pixel out.
pub fn halfway_crossings(
    bgr: &[u8],
    w: usize,
    h: usize,
    contour: &[[f64; 2]],
    normals: &[[f64; 2]],
) -> Vec<[f64; 2]> {
    halfway_crossings_of(EdgeSignal::Colour, bgr, w, h, contour, normals)
}

/// [`halfway_crossings`] of a `signal` (colour, or luma alone; a point is put half a pixel
/// out when that signal's contrast across it is under 20 levels).
pub fn halfway_crossings_of(
    signal: EdgeSignal,
    bgr: &[u8],
    w: usize,
    h: usize,
    contour: &[[f64; 2]],
    normals: &[[f64; 2]],
) -> Vec<[f64; 2]> {
    let at = |p: &[f64; 2], n: &[f64; 2], s: f64| {
        sample_bgr(bgr, w, h, p[0] + s * n[0], p[1] + s * n[1])
    };
    contour
        .iter()
        .zip(normals)
        .map(|(p, n)| {
            let e = (|| {
                let (cin, cout) = (at(p, n, -2.5)?, at(p, n, 3.5)?);
                let d = [cin[0] - cout[0], cin[1] - cout[1], cin[2] - cout[2]];
                let dd = contrast_of(signal, d);
                if dd < 400.0 {
                    return None; // too little contrast to locate the edge
                }
                halfway_crossing(|s: f64| at(p, n, s).map(|c| fraction_of(signal, c, cout, d, dd)))
            })()
            .unwrap_or(0.5);
            [p[0] + e * n[0], p[1] + e * n[1]]
        })
        .collect()
}

/// The edge spread function of a region's edge: the fraction of "inside" colour of the
/// pixels at each signed distance t ∈ [−3, 3] px (bins of 1/8 px, positive outwards) from
/// `outline` (a closed polygon in pixels, either orientation, vertices at most ≈ 1 px
/// apart). The inside colour is the mean of the pixels 3–5 px inside, the outside one of
/// those 3–5 px outside. Pixels are left out where `skip(x, y, t)` says so (the hand, other
/// objects) and near corners of the outline. [`Esf::profile`] gives the mean per grid point.
/// `None` when there are too few pixels inside or outside, or their colours are too alike.
pub fn spread_profile(
    bgr: &[u8],
    w: usize,
    h: usize,
    outline: &[[f64; 2]],
    skip: impl Fn(usize, usize, f64) -> bool,
) -> Option<Esf> {
    spread_profile_of(EdgeSignal::Colour, bgr, w, h, outline, skip)
}

/// [`spread_profile`] of a `signal` (colour, or luma alone: then its
/// [`Esf::luma_share`] is 1).
pub fn spread_profile_of(
    signal: EdgeSignal,
    bgr: &[u8],
    w: usize,
    h: usize,
    outline: &[[f64; 2]],
    skip: impl Fn(usize, usize, f64) -> bool,
) -> Option<Esf> {
    let n = outline.len();
    if n < 8 || w == 0 || h == 0 || bgr.len() < 3 * w * h {
        return None;
    }
    // Straight vertices: the outline turns by less than 30° within ±1.5 px.
    let seg_len: f64 =
        (0..n).map(|i| dist(outline[i], outline[(i + 1) % n])).sum::<f64>() / n as f64;
    let k = ((1.5 / seg_len.max(1e-6)).round() as usize).clamp(1, n / 4);
    let dir = |i: usize, j: usize| {
        let (p, q) = (outline[i % n], outline[j % n]);
        let l = dist(p, q).max(1e-12);
        [(q[0] - p[0]) / l, (q[1] - p[1]) / l]
    };
    let straight: Vec<bool> = (0..n)
        .map(|i| {
            let (a, b) = (dir(i + n - k, i), dir(i, i + k));
            a[0] * b[0] + a[1] * b[1] >= STRAIGHT_COS
        })
        .collect();
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in outline {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let clampi = |v: f64, hi: usize| (v.max(0.0) as usize).min(hi - 1);
    let (xa, ya, xb, yb) =
        (clampi(x0 - 5.5, w), clampi(y0 - 5.5, h), clampi(x1 + 5.5, w), clampi(y1 + 5.5, h));
    let mut band: Vec<(f64, [f64; 3])> = Vec::new();
    let (mut cin, mut nin, mut cout, mut nout) = ([0.0; 3], 0usize, [0.0; 3], 0usize);
    for y in ya..=yb {
        for x in xa..=xb {
            let p = [x as f64, y as f64];
            let (d, i) = nearest(outline, p);
            if d > 5.0 {
                continue;
            }
            let t = if inside(outline, p) { -d } else { d };
            if skip(x, y, t) {
                continue;
            }
            let at = 3 * (y * w + x);
            let c = [bgr[at] as f64, bgr[at + 1] as f64, bgr[at + 2] as f64];
            if t <= -3.0 {
                cin = [cin[0] + c[0], cin[1] + c[1], cin[2] + c[2]];
                nin += 1;
            } else if t >= 3.0 {
                cout = [cout[0] + c[0], cout[1] + c[1], cout[2] + c[2]];
                nout += 1;
            }
            if t.abs() < 3.0 + GRID && straight[i] {
                band.push((t, c));
            }
        }
    }
    if nin < 8 || nout < 8 {
        return None;
    }
    let cin = cin.map(|v| v / nin as f64);
    let cout = cout.map(|v| v / nout as f64);
    let d = [cin[0] - cout[0], cin[1] - cout[1], cin[2] - cout[2]];
    let dd = contrast_of(signal, d);
    if dd < 400.0 {
        return None;
    }
    // A luma profile's contrast is all luma.
    let contrast = match signal {
        EdgeSignal::Colour => d,
        EdgeSignal::Luma => [luma(d); 3],
    };
    // Each pixel is shared between the two grid points either side of its distance, in
    // proportion to how near it is to each.
    let mut esf = Esf { sum: vec![0.0; G_LEN], weight: vec![0.0; G_LEN], contrast };
    for (t, c) in band {
        let u = (t - G_START) / GRID;
        let (k, f) = (u.floor(), u - u.floor());
        let v = fraction_of(signal, c, cout, d, dd);
        for (kk, wt) in [(k, 1.0 - f), (k + 1.0, f)] {
            if (0.0..G_LEN as f64).contains(&kk) {
                esf.sum[kk as usize] += wt * v;
                esf.weight[kk as usize] += wt;
            }
        }
    }
    Some(esf)
}

/// The pixels of an edge spread function, pooled on [`grid`] (see [`spread_profile`]):
/// per grid point, the weighted sum of "inside" fractions and the weights.
#[derive(Debug, Clone, PartialEq)]
pub struct Esf {
    pub(super) sum: Vec<f64>,
    pub(super) weight: Vec<f64>,
    /// Inside minus outside colour (B, G, R levels) of the pixels it was measured on; zero
    /// for a pool of several edges.
    pub(super) contrast: [f64; 3],
}

impl Esf {
    /// An empty one.
    pub fn new() -> Esf {
        Esf { sum: vec![0.0; G_LEN], weight: vec![0.0; G_LEN], contrast: [0.0; 3] }
    }

    /// The share of this edge's contrast, as its profile measures it, that is a change of
    /// luma (BT.601 Y) rather than of chroma, in [0, 1]; 1 for a pool of several edges. A
    /// video that stores chroma at a lower resolution than luma spreads the two parts of an
    /// edge differently ([`StepResponse::mixed`]).
    pub fn luma_share(&self) -> f64 {
        let d = self.contrast;
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if dd <= 0.0 {
            return 1.0;
        }
        // A change of luma alone moves B, G and R alike; its part of the projection on d.
        let y = LUMA_BGR[0] * d[0] + LUMA_BGR[1] * d[1] + LUMA_BGR[2] * d[2];
        (y * (d[0] + d[1] + d[2]) / dd).clamp(0.0, 1.0)
    }

    /// Pools another edge's pixels into this one (e.g. all calibration markers').
    pub fn add(&mut self, other: &Esf) {
        for k in 0..G_LEN {
            self.sum[k] += other.sum[k];
            self.weight[k] += other.weight[k];
        }
        self.contrast = [0.0; 3];
    }

    /// The mean fraction per grid point. An outline that meets the pixel grid at few phases
    /// (a circle centred on a pixel, say) leaves grid points nearly without pixels: those are
    /// interpolated from their neighbours (an end of the grid, flat 3 px from the edge, from
    /// its one neighbour), unless two are in a row (then `None`).
    pub fn profile(&self) -> Option<Vec<f64>> {
        let ok: Vec<bool> = self.weight.iter().map(|w| *w >= MIN_WEIGHT).collect();
        if ok.windows(2).any(|p| !p[0] && !p[1]) {
            return None;
        }
        let mean: Vec<f64> =
            self.sum.iter().zip(&self.weight).map(|(s, w)| s / w.max(1e-12)).collect();
        Some(
            (0..G_LEN)
                .map(|i| match i {
                    _ if ok[i] => mean[i],
                    0 => mean[1],
                    _ if i == G_LEN - 1 => mean[i - 1],
                    _ => 0.5 * (mean[i - 1] + mean[i + 1]),
                })
                .collect(),
        )
    }
}

impl Default for Esf {
    fn default() -> Self {
        Esf::new()
    }
}
