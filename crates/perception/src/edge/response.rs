//! A camera's step response G(t): how it spreads a plain edge, measured on the calibration
//! markers or ideal (pixels integrating light over their square).

use super::*;

/// A camera's step response: the mean fraction of "inside" colour of pixels whose centre
/// lies at signed distance t (pixels, positive outwards) from a plain edge. 1 well inside,
/// 0 well outside.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse {
    /// G at t = −3, −2.875, …, +3 px.
    pub(super) values: Vec<f64>,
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
