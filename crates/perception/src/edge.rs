//! Object edges to a fraction of a pixel. Pure Rust (on BGR bytes), so that it can be
//! property-tested without OpenCV.
//!
//! **The tentative edge.** A contour traced through the centres of an object's outermost
//! pixels is moved, point by point, along its outward normal to where the colour profile
//! crosses halfway between the object's colour (2.5 px inside) and the table's (3.5 px
//! outside), on bilinear samples ([`halfway_crossings`]). A superellipse fitted to those
//! points is the first estimate of the outline.
//!
//! **Why that is not the edge yet.** Halfway is the edge only for a plain step seen by a
//! camera that spreads it symmetrically. Cameras spread edges their own way (OpenCV's
//! anti-aliased drawing widens shapes by ≈ 0.7 px; optics blur), and objects' rims are often
//! shaded: an edge that turns away from the light is darker than the face, so the profile
//! falls from the face's colour to the rim's, and only then to the table's. A white object's
//! rim may sit halfway between face and table, which puts the halfway crossing half a pixel
//! or more inside the object (1 mm and more here).
//!
//! **What is done.** The edge spread function (ESF) of the slanted-edge method (ISO 12233):
//! every pixel near a model outline is one sample of the edge's profile, at its signed
//! distance from the outline; the pixels meet the outline at all sub-pixel phases, so their
//! mean per 1/8 px of distance is the profile, sampled far more finely than a pixel, with
//! its noise averaged out ([`spread_profile`]). Two such profiles and a model:
//! - the camera's [`StepResponse`] G(t): the ESF of the calibration markers (black discs of
//!   known radius, placed by the homography), measured once per video;
//!   [`StepResponse::ideal`] (pixels that integrate light over their square) without them;
//! - the object's ESF M(t) around the first estimate of its outline;
//! - M is fitted as seen by that camera: one plain step G(t − t_out), or two steps,
//!   M(t) = (1 − r) G(t − t_in) + r G(t − t_out), from the face to a rim of level r at t_in and
//!   from the rim to the table at the outer edge t_out = t_in + w ([`fit_rim`]). The outline
//!   then moves out by t_out.
//!
//! Only pixels near straight stretches of the outline, with the table outside and the hand
//! away, enter an ESF: near a corner a pixel's coverage no longer follows its distance, and
//! across another object's edge or the hand the profile is not this edge's.

/// Bilinear sample of a BGR image (continuous, 3 bytes per pixel) at (x, y), pixels (pixel
/// centres at integers). `None` outside the image.
pub fn sample_bgr(bgr: &[u8], w: usize, h: usize, x: f64, y: f64) -> Option<[f64; 3]> {
    if w == 0 || h == 0 || bgr.len() < 3 * w * h {
        return None;
    }
    if !(x >= 0.0 && y >= 0.0 && x <= (w - 1) as f64 && y <= (h - 1) as f64) {
        return None;
    }
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let (fx, fy) = (x - x0 as f64, y - y0 as f64);
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let p = |xx: usize, yy: usize| bgr[3 * (yy * w + xx) + k] as f64;
        *o = (1.0 - fy) * ((1.0 - fx) * p(x0, y0) + fx * p(x1, y0))
            + fy * ((1.0 - fx) * p(x0, y1) + fx * p(x1, y1));
    }
    Some(out)
}

/// First offset of the profile grid, pixels.
const G_START: f64 = -3.0;
/// Step of the profile grid, pixels.
const GRID: f64 = 0.125;
/// Samples of the profile grid (−3 … +3 px).
pub const G_LEN: usize = 49;
/// Largest RMS residual of a kept rim, fraction of the contrast (rims fit the world's
/// normal-difficulty profiles to 0.002–0.01).
const RIM_MAX_RMS: f64 = 0.03;
/// Largest RMS residual of any edge model: noisier profiles (JPEG blocks, soft shadows, a
/// lighting gradient across the object) give no correction.
const EDGE_MAX_RMS: f64 = 0.04;
/// Pixel weight a grid point of an ESF needs.
const MIN_WEIGHT: f64 = 2.0;
/// Largest turn of the outline within ±1.5 px of a straight stretch: 30° (a circle of 6 px
/// radius, as the calibration markers are, still counts; superellipse corners do not).
const STRAIGHT_COS: f64 = 0.866;
/// The range of rim levels fitted (above 1: a rim darker than a face darker than the table;
/// below 0.3 a "rim" would rather be a shadow on the table).
const RIM_LEVEL: (f64, f64) = (0.3, 1.3);
/// Narrowest rim fitted, pixels: narrower rims cannot be told from a shifted plain edge.
const RIM_MIN_WIDTH: f64 = 0.6;
/// A rim is kept only when it lowers the RMS residual of the plain edge's fit to this share
/// of it (the simpler model wins otherwise).
const RIM_GAIN: f64 = 0.7;

/// BT.601 luma weights of B, G and R (they sum to 1).
const LUMA_BGR: [f64; 3] = [0.114, 0.587, 0.299];

/// The offsets of the profile grid, pixels (−3 … +3 in steps of 1/8).
pub fn grid() -> impl Iterator<Item = f64> {
    (0..G_LEN).map(|i| G_START + GRID * i as f64)
}

/// A camera's step response: the mean fraction of "inside" colour of pixels whose centre
/// lies at signed distance t (pixels, positive outwards) from a plain edge. 1 well inside,
/// 0 well outside.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse {
    /// G at t = −3, −2.875, …, +3 px.
    values: Vec<f64>,
}

impl StepResponse {
    /// An ideal camera: each pixel integrates the light over its square — the share of a unit
    /// square beyond a line at distance t from its centre, averaged over the line's direction.
    pub fn ideal() -> StepResponse {
        // Computed once (≈ 1.6 M point tests): every scene context starts from it.
        static IDEAL: std::sync::OnceLock<StepResponse> = std::sync::OnceLock::new();
        IDEAL.get_or_init(Self::compute_ideal).clone()
    }

    fn compute_ideal() -> StepResponse {
        const DIRS: usize = 32;
        const SUB: usize = 32;
        let values = grid()
            .map(|t| {
                let mut acc = 0.0;
                for k in 0..DIRS {
                    let a = std::f64::consts::FRAC_PI_2 * (k as f64 + 0.5) / DIRS as f64;
                    let (c, s) = (a.cos(), a.sin());
                    // The pixel's centre lies t outside an edge of normal (c, s): a point q of
                    // the pixel (from its centre) is inside the object when q·(c, s) < −t.
                    let mut inside = 0usize;
                    for i in 0..SUB {
                        for j in 0..SUB {
                            let qx = (i as f64 + 0.5) / SUB as f64 - 0.5;
                            let qy = (j as f64 + 0.5) / SUB as f64 - 0.5;
                            if qx * c + qy * s < -t {
                                inside += 1;
                            }
                        }
                    }
                    acc += inside as f64 / (SUB * SUB) as f64;
                }
                acc / DIRS as f64
            })
            .collect();
        StepResponse { values }
    }

    /// A measured response from its values on [`grid`]. `None` unless there is one finite
    /// value per grid point and they make a plausible step: ≥ 0.85 at −3 px, ≤ 0.15 at +3 px,
    /// crossing one half within ±2 px.
    pub fn from_values(values: Vec<f64>) -> Option<StepResponse> {
        if values.len() != G_LEN || values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        if values[0] < 0.85 || values[G_LEN - 1] > 0.15 {
            return None;
        }
        let g = StepResponse { values };
        (g.half_point().abs() <= 2.0).then_some(g)
    }

    /// The variance of the spread this response describes, pixels²: of the line spread
    /// function −dG/dt about its mean (1/12 for the ideal camera's box pixels).
    pub fn variance(&self) -> f64 {
        let (mut w, mut m1, mut m2) = (0.0, 0.0, 0.0);
        for (i, t) in grid().enumerate().skip(1) {
            let l = (self.values[i - 1] - self.values[i]).max(0.0);
            let tc = t - 0.5 * GRID;
            w += l;
            m1 += l * tc;
            m2 += l * tc * tc;
        }
        if w <= 0.0 {
            return 0.0;
        }
        let mean = m1 / w;
        (m2 / w - mean * mean).max(0.0)
    }

    /// This response seen through a further Gaussian blur of `sigma` pixels across the edge
    /// (e.g. the interpolation of chroma stored at half resolution); itself for `sigma` ≤ 0.
    pub fn blurred(&self, sigma: f64) -> StepResponse {
        if sigma.is_nan() || sigma <= 0.0 {
            return self.clone();
        }
        // The kernel on a grid 8× finer than the profile's (G is linear in between).
        let step = GRID / 8.0;
        let reach = (4.0 * sigma / step).ceil() as i64;
        let kernel: Vec<(f64, f64)> = (-reach..=reach)
            .map(|k| {
                let u = k as f64 * step;
                (u, (-0.5 * (u / sigma).powi(2)).exp())
            })
            .collect();
        let total: f64 = kernel.iter().map(|(_, w)| w).sum();
        let values = grid()
            .map(|t| kernel.iter().map(|(u, w)| w * self.at(t - u)).sum::<f64>() / total)
            .collect();
        StepResponse { values }
    }

    /// The response of an edge whose contrast is `luma_share` luma seen through `self` and
    /// the rest chroma seen through `chroma` (a weighted mean of the two).
    pub fn mixed(&self, chroma: &StepResponse, luma_share: f64) -> StepResponse {
        let a = luma_share.clamp(0.0, 1.0);
        let values =
            self.values.iter().zip(&chroma.values).map(|(y, c)| a * y + (1.0 - a) * c).collect();
        StepResponse { values }
    }

    /// G(t), linear between grid points, constant beyond them.
    pub fn at(&self, t: f64) -> f64 {
        let u = (t - G_START) / GRID;
        if u <= 0.0 {
            return self.values[0];
        }
        if u >= (G_LEN - 1) as f64 {
            return self.values[G_LEN - 1];
        }
        let i = u.floor() as usize;
        let f = u - i as f64;
        self.values[i] * (1.0 - f) + self.values[i + 1] * f
    }

    /// Where G first falls below one half coming from inside, pixels: how far this camera
    /// spreads an edge outwards.
    pub fn half_point(&self) -> f64 {
        for i in 1..G_LEN {
            let (a, b) = (self.values[i - 1], self.values[i]);
            if a >= 0.5 && b < 0.5 {
                let t0 = G_START + GRID * (i - 1) as f64;
                return t0 + GRID * (a - 0.5) / (a - b).max(1e-12);
            }
        }
        0.0
    }
}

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
/// [`super::contour::outward_normals`] with k = 2);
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
    sum: Vec<f64>,
    weight: Vec<f64>,
    /// Inside minus outside colour (B, G, R levels) of the pixels it was measured on; zero
    /// for a pool of several edges.
    contrast: [f64; 3],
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

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Distance from `p` to the closed polygon, and the vertex nearest to the closest point.
fn nearest(poly: &[[f64; 2]], p: [f64; 2]) -> (f64, usize) {
    let n = poly.len();
    let mut best = (f64::INFINITY, 0);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let l2 = ex * ex + ey * ey;
        let u = if l2 > 0.0 {
            (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (p[0] - a[0] - u * ex).hypot(p[1] - a[1] - u * ey);
        if d < best.0 {
            best = (d, if u < 0.5 { i } else { (i + 1) % n });
        }
    }
    best
}

/// Whether `p` lies inside the closed polygon (crossing number).
fn inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = poly.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                c = !c;
            }
        }
    }
    c
}

/// Largest correction [`blur_shifts`] makes, pixels: near a corner sharper than the blur the
/// first-order law no longer holds, and a larger move would overshoot.
const MAX_BLUR_SHIFT: f64 = 0.6;

/// How far a blur of variance `sigma2` (pixels²) pulls the halfway contour of a shape in
/// from its outline, at each of `points`: κσ²/2 where the outline (a closed polygon in
/// pixels, e.g. a fitted superellipse's, vertices ≈ 1 px apart) is convex with curvature κ
/// (px⁻¹) nearest the point, 0 on straight or concave stretches, at most
/// [`MAX_BLUR_SHIFT`]. A Gaussian blur moves the level sets of a shape's indicator by mean
/// curvature flow to first order: corners are cut, straight edges stay. Moving measured
/// edge points out by this much undoes the cut, so that a box's squareness (its exponent m)
/// survives chroma blur.
pub fn blur_shifts(outline: &[[f64; 2]], points: &[[f64; 2]], sigma2: f64) -> Vec<f64> {
    let n = outline.len();
    if n < 8 || sigma2.is_nan() || sigma2 <= 0.0 {
        return vec![0.0; points.len()];
    }
    // Signed curvature at each vertex from its neighbours 2 apart (the circle through three
    // points), positive where the polygon turns the way it runs overall (convex).
    let area2: f64 = (0..n)
        .map(|i| {
            let (p, q) = (outline[i], outline[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    let orient = if area2 >= 0.0 { 1.0 } else { -1.0 };
    let kappa: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b, c) = (outline[(i + n - 2) % n], outline[i], outline[(i + 2) % n]);
            let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            let den = dist(a, b) * dist(b, c) * dist(a, c);
            if den > 1e-12 {
                orient * 2.0 * cross / den
            } else {
                0.0
            }
        })
        .collect();
    points
        .iter()
        .map(|p| {
            let (_, i) = nearest(outline, *p);
            (0.5 * kappa[i].max(0.0) * sigma2).min(MAX_BLUR_SHIFT)
        })
        .collect()
}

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
struct EdgeProfile<'a> {
    /// The edge spread function, on [`grid`].
    esf: &'a [f64],
    /// How the camera spreads this signal's edges.
    g: &'a StepResponse,
    /// The range of rim levels fitted.
    levels: (f64, f64),
}

/// The least-squares edge of [`fit_rim`] (one geometry over several profiles of the same edge,
/// their squared residuals summed; the level returned is the first profile's).
fn fit_edge(parts: &[EdgeProfile<'_>]) -> Option<RimFit> {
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
fn fraction(c: [f64; 3], cout: [f64; 3], d: [f64; 3], dd: f64) -> f64 {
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
fn contrast_of(signal: EdgeSignal, d: [f64; 3]) -> f64 {
    match signal {
        EdgeSignal::Colour => d[0] * d[0] + d[1] * d[1] + d[2] * d[2],
        EdgeSignal::Luma => luma(d).powi(2),
    }
}

/// The fraction of "inside" signal of `c` (see [`fraction`]); `dd` from [`contrast_of`].
fn fraction_of(signal: EdgeSignal, c: [f64; 3], cout: [f64; 3], d: [f64; 3], dd: f64) -> f64 {
    match signal {
        EdgeSignal::Colour => fraction(c, cout, d, dd),
        EdgeSignal::Luma => {
            let diff = [c[0] - cout[0], c[1] - cout[1], c[2] - cout[2]];
            luma(diff) * luma(d) / dd
        }
    }
}

/// BT.601 luma of a B, G, R triple (or difference).
fn luma(c: [f64; 3]) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The ESF of an edge at 0 with a rim of `level` and `width`, on the grid (ideal camera).
    fn rim_esf(level: f64, width: f64) -> Vec<f64> {
        let g = StepResponse::ideal();
        grid().map(|t| (1.0 - level) * g.at(t + width) + level * g.at(t)).collect()
    }

    #[test]
    fn the_ideal_camera_puts_halfway_on_the_edge() {
        let g = StepResponse::ideal();
        assert!(g.half_point().abs() < 0.01, "{}", g.half_point());
        assert!((g.at(-3.0) - 1.0).abs() < 1e-9 && g.at(3.0).abs() < 1e-9);
        // A pixel whose centre is on the edge is half covered.
        assert!((g.at(0.0) - 0.5).abs() < 0.01);
    }

    #[test]
    fn blurring_a_response_keeps_its_halfway_and_adds_the_variance() {
        let g = StepResponse::ideal();
        assert!((g.variance() - 1.0 / 12.0).abs() < 0.01, "{}", g.variance());
        let b = g.blurred(1.0);
        assert!(b.half_point().abs() < 0.02, "{}", b.half_point());
        // Variances of independent spreads add (the grid ends at ±3 px clip the tails).
        assert!((b.variance() - (1.0 / 12.0 + 1.0)).abs() < 0.12, "{}", b.variance());
        assert_eq!(g.blurred(0.0), g);
        let half = g.mixed(&b, 0.5);
        for t in grid() {
            assert!((half.at(t) - 0.5 * (g.at(t) + b.at(t))).abs() < 1e-12);
        }
    }

    #[test]
    fn luma_share_tells_brightness_from_colour() {
        let esf = |d: [f64; 3]| Esf { contrast: d, ..Esf::new() };
        // Grey against grey: all luma. A colour change at equal luma: none.
        assert!((esf([80.0, 80.0, 80.0]).luma_share() - 1.0).abs() < 1e-9);
        let w = LUMA_BGR;
        // d with W·d = 0: blue up, green down by the luma-preserving amount.
        let iso = [100.0, -100.0 * w[0] / w[1], 0.0];
        assert!(esf(iso).luma_share() < 1e-9, "{}", esf(iso).luma_share());
        // A pool of edges has no contrast of its own.
        assert_eq!(Esf::new().luma_share(), 1.0);
    }

    #[test]
    fn blur_shifts_restore_corners_not_sides() {
        // A 40 px square with corners rounded to 4 px radius, 1 px apart.
        let mut outline = Vec::new();
        let (h, r) = (20.0, 4.0);
        for q in 0..4 {
            let a0 = std::f64::consts::FRAC_PI_2 * q as f64;
            let (cx, cy) =
                ((h - r) * [1.0, -1.0, -1.0, 1.0][q], (h - r) * [1.0, 1.0, -1.0, -1.0][q]);
            for k in 0..=6 {
                let a = a0 + std::f64::consts::FRAC_PI_2 * k as f64 / 6.0;
                outline.push([cx + r * a.cos(), cy + r * a.sin()]);
            }
        }
        let c = std::f64::consts::FRAC_1_SQRT_2;
        let pts = [[h, 0.0], [(h - r) + r * c, (h - r) + r * c]];
        let s = blur_shifts(&outline, &pts, 1.0);
        assert!(s[0] < 0.05, "side {}", s[0]);
        // κσ²/2 = 1/(2·4) at the corner.
        assert!((s[1] - 0.125).abs() < 0.05, "corner {}", s[1]);
        assert_eq!(blur_shifts(&outline, &pts, 0.0), vec![0.0, 0.0]);
    }

    #[test]
    fn a_plain_edge_is_fitted_where_it_is() {
        for shift in [-0.7, 0.0, 0.33, 1.2] {
            let m: Vec<f64> = grid().map(|t| StepResponse::ideal().at(t - shift)).collect();
            let f = fit_rim(&m, &StepResponse::ideal()).unwrap();
            assert!((f.outer - shift).abs() < 0.01, "{shift}: {f:?}");
        }
    }

    #[test]
    fn a_rim_halfway_to_the_table_is_fitted_on_its_outer_edge() {
        for (level, width) in [(0.48, 1.0), (0.8, 1.0), (0.6, 1.5)] {
            let f = fit_rim(&rim_esf(level, width), &StepResponse::ideal()).unwrap();
            assert!(f.outer.abs() < 0.02, "{level} {width}: {f:?}");
            assert!((f.level - level).abs() < 0.05 && (f.width - width).abs() < 0.1, "{f:?}");
        }
    }

    #[test]
    fn bad_profiles_and_responses_are_refused() {
        let g = StepResponse::ideal();
        assert!(fit_rim(&[0.5; 3], &g).is_none());
        assert!(fit_rim(&[f64::NAN; G_LEN], &g).is_none());
        assert!(StepResponse::from_values(vec![0.5; G_LEN]).is_none());
        assert!(StepResponse::from_values(vec![1.0; 3]).is_none());
        assert_eq!(StepResponse::from_values(g.values.clone()), Some(g));
        assert!(spread_profile(&[0; 12], 2, 2, &[[0.0, 0.0]; 3], |_, _, _| false).is_none());
    }

    /// A synthetic BGR image of a filled disc (exact area coverage, by supersampling) on a
    /// grey table, with a rim 1 px wide.
    fn disc_image(cx: f64, cy: f64, r: f64, face: [f64; 3], rim: [f64; 3]) -> Vec<u8> {
        let (w, h) = (80usize, 80usize);
        let table = [150.0, 150.0, 150.0];
        let mut img = vec![0u8; 3 * w * h];
        const S: usize = 8;
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0.0; 3];
                for sy in 0..S {
                    for sx in 0..S {
                        let px = x as f64 - 0.5 + (sx as f64 + 0.5) / S as f64;
                        let py = y as f64 - 0.5 + (sy as f64 + 0.5) / S as f64;
                        let d = (px - cx).hypot(py - cy);
                        let c = if d <= r - 1.0 {
                            face
                        } else if d <= r {
                            rim
                        } else {
                            table
                        };
                        for k in 0..3 {
                            acc[k] += c[k];
                        }
                    }
                }
                for k in 0..3 {
                    img[3 * (y * w + x) + k] = (acc[k] / (S * S) as f64).round() as u8;
                }
            }
        }
        img
    }

    fn circle(cx: f64, cy: f64, r: f64) -> Vec<[f64; 2]> {
        (0..256)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 256.0;
                [cx + r * a.cos(), cy + r * a.sin()]
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]
        /// Discs with and without a shaded rim, any sub-pixel position (but not centred on a
        /// pixel with a whole radius: then all pixels lie at a few distances from the edge
        /// and the ESF has gaps), measured around an outline that is off by up to ±0.8 px: the
        /// fit finds the true outline (within 0.08 px).
        #[test]
        fn discs_are_found_on_their_outline(
            cx in 38.03f64..41.97, cy in 38.03f64..41.97, r in 14.03f64..21.97,
            off in -0.8f64..0.8, kind in 0usize..3,
        ) {
            let (face, rim) = match kind {
                0 => ([235.0, 235.0, 235.0], [193.0, 193.0, 193.0]),
                1 => ([40.0, 40.0, 200.0], [40.0, 40.0, 200.0]),
                _ => ([40.0, 220.0, 230.0], [33.0, 180.0, 189.0]),
            };
            let img = disc_image(cx, cy, r, face, rim);
            let esf = spread_profile(&img, 80, 80, &circle(cx, cy, r + off), |_, _, _| false)
                .and_then(|e| e.profile());
            prop_assert!(esf.is_some());
            let f = fit_rim(&esf.unwrap(), &StepResponse::ideal()).unwrap();
            prop_assert!((f.outer + off).abs() < 0.08, "outline off by {:.3} px: {:?}", f.outer + off, f);
        }
    }

    #[test]
    fn halfway_crossings_of_a_plain_disc_lie_on_it() {
        let (cx, cy, r) = (40.3, 39.6, 17.2);
        let img = disc_image(cx, cy, r, [40.0, 40.0, 200.0], [40.0, 40.0, 200.0]);
        let contour = outermost(&img, cx, cy, r);
        let normals = crate::contour::outward_normals(&contour, 2);
        let pts = halfway_crossings(&img, 80, 80, &contour, &normals);
        let mean: f64 =
            pts.iter().map(|p| (p[0] - cx).hypot(p[1] - cy) - r).sum::<f64>() / pts.len() as f64;
        assert!(mean.abs() < 0.1, "mean radial error {mean:.3} px");
    }

    /// The contour points of a disc image: the outermost pixels unlike the table, one per ray.
    fn outermost(img: &[u8], cx: f64, cy: f64, r: f64) -> Vec<[f64; 2]> {
        (0..96)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 96.0;
                let mut s = r + 3.0;
                loop {
                    let (x, y) = ((cx + s * a.cos()).round(), (cy + s * a.sin()).round());
                    let v = &img[3 * (y as usize * 80 + x as usize)..][..3];
                    let far = v.iter().map(|c| (*c as f64 - 150.0).abs()).fold(0.0, f64::max);
                    if far > 25.0 {
                        return [x, y];
                    }
                    s -= 0.5;
                }
            })
            .collect()
    }

    /// `img` with its chroma (each pixel's colour less its luma) box-blurred over 5 × 5
    /// pixels, its luma kept: as a video stores chroma at a lower resolution than luma.
    fn chroma_blurred(img: &[u8]) -> Vec<u8> {
        let px = |x: usize, y: usize| {
            let c = &img[3 * (y * 80 + x)..][..3];
            [c[0] as f64, c[1] as f64, c[2] as f64]
        };
        let mut out = img.to_vec();
        for y in 2..78 {
            for x in 2..78 {
                let mut chroma = [0.0; 3];
                for dy in 0..5 {
                    for dx in 0..5 {
                        let c = px(x + dx - 2, y + dy - 2);
                        let l = luma(c);
                        for k in 0..3 {
                            chroma[k] += (c[k] - l) / 25.0;
                        }
                    }
                }
                let l = luma(px(x, y));
                for k in 0..3 {
                    out[3 * (y * 80 + x) + k] = (l + chroma[k]).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
        out
    }

    #[test]
    fn luma_crossings_keep_their_place_when_chroma_is_blurred() {
        let (cx, cy, r) = (40.3, 39.6, 17.2);
        // A red disc, darker than the grey table.
        let img = chroma_blurred(&disc_image(cx, cy, r, [40.0, 40.0, 200.0], [40.0, 40.0, 200.0]));
        let contour = outermost(&img, cx, cy, r);
        let normals = crate::contour::outward_normals(&contour, 2);
        let err = |signal| {
            let pts = halfway_crossings_of(signal, &img, 80, 80, &contour, &normals);
            let e: Vec<f64> = pts.iter().map(|p| (p[0] - cx).hypot(p[1] - cy) - r).collect();
            let mean = e.iter().sum::<f64>() / e.len() as f64;
            let spread =
                (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / e.len() as f64).sqrt();
            (mean, spread)
        };
        let (mean, spread) = err(EdgeSignal::Luma);
        assert!(mean.abs() < 0.1 && spread < 0.1, "luma: mean {mean:.3}, spread {spread:.3} px");
        assert!(luma_sees_rim(luma_levels(&img, 80, 80, &contour, &normals)));
        // Its luma ESF is all luma.
        let esf =
            spread_profile_of(EdgeSignal::Luma, &img, 80, 80, &circle(cx, cy, r), |_, _, _| false)
                .unwrap();
        assert_eq!(esf.luma_share(), 1.0);
    }

    #[test]
    fn a_face_a_little_brighter_than_the_table_is_located_on_colour() {
        // Table 128: a black face, a white one, and a yellow one (luma 190) whose rim shaded
        // to 70 % would be as bright as the table.
        assert!(luma_sees_rim(Some((30.0, 128.0))));
        assert!(luma_sees_rim(Some((235.0, 128.0))));
        assert!(!luma_sees_rim(Some((190.0, 128.0))));
        // Too little contrast either way, or nothing sampled.
        assert!(!luma_sees_rim(Some((120.0, 128.0))));
        assert!(!luma_sees_rim(None));
    }

    #[test]
    fn images_too_small_or_short_give_no_samples() {
        assert!(sample_bgr(&[0; 5], 2, 2, 0.5, 0.5).is_none());
        assert!(sample_bgr(&[0; 12], 2, 2, 1.5, 0.5).is_none());
        assert_eq!(sample_bgr(&[10; 12], 2, 2, 0.5, 0.5), Some([10.0; 3]));
    }
}
