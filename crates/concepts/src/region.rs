//! A concept's bounded convex set: the ellipsoid fitted to its members at a Mahalanobis radius.
//!
//! The full region of a concept is this ellipsoid intersected with the Voronoi cell of its
//! prototype among the prototypes of its domain (see [`super::ConceptSet`]); both are convex,
//! so the region is convex. A point far from every concept lies in no ellipsoid: "unknown".

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::ConceptError;

/// A point a concept was formed from, kept for grounding inspection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Member {
    /// Where the point came from (a `ps<N>` id, a demo name, a sample id).
    pub id: String,
    /// Its coordinates in the domain's quality dimensions.
    pub point: Vec<f64>,
}

/// How a region is fitted to its members.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionParams {
    /// Probability mass of a Gaussian of the members' covariance the ellipsoid should hold
    /// (sets the Mahalanobis radius through the χ² quantile), e.g. 0.999.
    pub coverage: f64,
    /// Shrinkage λ of the covariance towards its mean variance (0 = sample covariance), which
    /// keeps the ellipsoid well conditioned with few members.
    pub shrinkage: f64,
    /// Standard deviation added on every dimension, in the domain's quality units: the
    /// resolution below which differences do not matter (measurement noise).
    pub floor: f64,
}

impl Default for RegionParams {
    fn default() -> Self {
        RegionParams { coverage: 0.999, shrinkage: 0.1, floor: 0.01 }
    }
}

/// One convex region with its prototype: the Mahalanobis ellipsoid of its members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Concept {
    /// The symbol it means (`red`, `square`, `move_left`); several regions may share a name.
    pub name: String,
    /// The prototype: the members' mean, in quality coordinates.
    pub prototype: Vec<f64>,
    /// The regularised covariance of the members (quality units²), row by row.
    pub covariance: Vec<Vec<f64>>,
    /// Its inverse, row by row.
    pub precision: Vec<Vec<f64>>,
    /// Mahalanobis radius of the ellipsoid `(x − p)ᵀ Σ⁻¹ (x − p) ≤ r²`.
    pub radius: f64,
    /// The points the concept was formed from.
    pub members: Vec<Member>,
}

/// Upper χ² quantile with `n` degrees of freedom at probability `p` (Wilson–Hilferty; good to
/// about 1 % for the quantiles used here), returned as the radius √χ².
pub fn chi_radius(n: usize, p: f64) -> f64 {
    let n = n as f64;
    let z = normal_quantile(p);
    let k = 2.0 / (9.0 * n);
    let c = 1.0 - k + z * k.sqrt();
    (n * c * c * c).max(0.0).sqrt()
}

/// Standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9).
fn normal_quantile(p: f64) -> f64 {
    let p = p.clamp(1e-12, 1.0 - 1e-12);
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] =
        [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// A covariance shared by the concepts of a domain that a concept with few members is shrunk
/// towards (regularised discriminant analysis): the concept's covariance becomes
/// `(W + ν·Σ_pooled) / (n − 1 + ν)` for its scatter `W` about its mean and `n` members, so a
/// concept of 4 members borrows the shape of the others' spread while one of hundreds keeps
/// its own.
#[derive(Debug, Clone, PartialEq)]
pub struct PooledPrior {
    /// The pooled within-concept covariance (quality units²).
    pub covariance: DMatrix<f64>,
    /// Its inverse.
    pub precision: DMatrix<f64>,
    /// Its weight ν, in members.
    pub weight: f64,
}

impl PooledPrior {
    /// A prior from a pooled covariance; `None` when it is singular.
    pub fn new(covariance: DMatrix<f64>, weight: f64) -> Option<PooledPrior> {
        let precision = covariance.clone().try_inverse()?;
        Some(PooledPrior { covariance, precision, weight })
    }
}

/// Mean and scatter `W = Σ (x − mean)(x − mean)ᵀ` of points of dimension `n`.
fn mean_and_scatter(points: &[&[f64]], n: usize) -> (DVector<f64>, DMatrix<f64>) {
    let mut mean = DVector::<f64>::zeros(n);
    for p in points {
        mean += DVector::from_column_slice(p);
    }
    mean /= points.len().max(1) as f64;
    let mut w = DMatrix::<f64>::zeros(n, n);
    for p in points {
        let d = DVector::from_column_slice(p) - &mean;
        w += &d * d.transpose();
    }
    (mean, w)
}

/// The pooled within-group covariance of `groups` of points, shrunk towards its mean
/// variance by the Ledoit–Wolf intensity (estimated from the data, no parameter): the sum of
/// the groups' scatters over `N − G` (N points, G groups) is noisy when N − G is not much
/// more than the dimension, and the shrinkage is what keeps the inverse — the metric of the
/// cells — from amplifying that noise. Returns the covariance and its degrees of freedom
/// `N − G`; `None` when no group has two points.
pub fn pooled_covariance(groups: &[Vec<&[f64]>], n: usize) -> Option<(DMatrix<f64>, usize)> {
    let mut w = DMatrix::<f64>::zeros(n, n);
    let mut dof = 0usize;
    let mut centred: Vec<DVector<f64>> = Vec::new();
    for g in groups.iter().filter(|g| !g.is_empty()) {
        let (mean, gw) = mean_and_scatter(g, n);
        w += gw;
        dof += g.len() - 1;
        centred.extend(g.iter().map(|p| DVector::from_column_slice(p) - &mean));
    }
    if dof == 0 {
        return None;
    }
    let s = w / dof as f64;
    let mu = s.trace() / n as f64;
    let target = DMatrix::<f64>::identity(n, n) * mu;
    let d2 = (&s - &target).norm_squared();
    let count = centred.len() as f64;
    let b2: f64 = centred.iter().map(|z| (z * z.transpose() - &s).norm_squared()).sum::<f64>()
        / (count * count);
    let lambda = if d2 > 0.0 { (b2.min(d2) / d2).clamp(0.0, 1.0) } else { 1.0 };
    Some((target * lambda + s * (1.0 - lambda), dof))
}

/// Regularised incomplete beta function `I_x(a, b)` (continued fraction, Lentz's method).
fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    // The continued fraction converges fast for x < (a + 1)/(a + b + 2); use the symmetry
    // I_x(a, b) = 1 − I_{1−x}(b, a) otherwise.
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(b, a, 1.0 - x);
    }
    let tiny = 1e-300;
    let (mut c, mut d) = (1.0, 1.0 - (a + b) * x / (a + 1.0));
    if d.abs() < tiny {
        d = tiny;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = m as f64;
        for num in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            d = 1.0 + num * d;
            if d.abs() < tiny {
                d = tiny;
            }
            c = 1.0 + num / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    (ln_front.exp() * h / a).clamp(0.0, 1.0)
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, good to ~1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Quantile of the F distribution with `d1`, `d2` degrees of freedom at probability `p`
/// (bisection on the CDF, relative accuracy ~1e-10).
pub fn f_quantile(d1: f64, d2: f64, p: f64) -> f64 {
    let cdf = |f: f64| incomplete_beta(d1 / 2.0, d2 / 2.0, d1 * f / (d1 * f + d2));
    let (mut lo, mut hi) = (0.0, 1.0);
    while cdf(hi) < p && hi < 1e300 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-10 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// The Mahalanobis radius that holds a *new* member with probability `p` when the mean was
/// estimated from `n` members and the covariance with `dof` degrees of freedom (Gaussian
/// members; the predictive distribution is a multivariate t): `√((1 + 1/n) · dof·k/(dof − k + 1)
/// · F⁻¹_{k, dof−k+1}(p))` in `k` dimensions. With many members it tends to the χ radius
/// ([`chi_radius`]); with few it is much larger, because their covariance is uncertain.
/// Fewer than `k` degrees of freedom are taken as `k` (the tail cannot be estimated then).
pub fn predictive_radius(k: usize, n: usize, dof: f64, p: f64) -> f64 {
    let kf = k as f64;
    let dof = dof.max(kf);
    let d2 = dof - kf + 1.0;
    ((1.0 + 1.0 / n.max(1) as f64) * dof * kf / d2 * f_quantile(kf, d2, p)).sqrt()
}

/// The regularised covariance of a concept from its scatter `w` over `n` members.
fn regularised(
    w: &DMatrix<f64>,
    count: f64,
    params: &RegionParams,
    prior: Option<&PooledPrior>,
) -> DMatrix<f64> {
    let n = w.nrows();
    let mut cov = match prior {
        Some(p) => (w + &p.covariance * p.weight) / (count - 1.0 + p.weight),
        None => w / (count - 1.0),
    };
    let mean_var = cov.trace() / n as f64;
    cov *= 1.0 - params.shrinkage;
    for i in 0..n {
        cov[(i, i)] += params.shrinkage * mean_var + params.floor * params.floor;
    }
    cov
}

impl Concept {
    /// Fits the ellipsoid of `members` (at least 2, all of the same dimension).
    pub fn fit(
        name: &str,
        members: Vec<Member>,
        params: &RegionParams,
    ) -> Result<Concept, ConceptError> {
        Concept::fit_with_prior(name, members, params, None)
    }

    /// Fits the ellipsoid of `members` with its covariance shrunk towards `prior` (see
    /// [`PooledPrior`]); then towards its mean variance by `params.shrinkage` and floored.
    /// With a prior a single member is enough (its covariance is the prior's).
    pub fn fit_with_prior(
        name: &str,
        members: Vec<Member>,
        params: &RegionParams,
        prior: Option<&PooledPrior>,
    ) -> Result<Concept, ConceptError> {
        let needed = if prior.is_some_and(|p| p.weight > 0.0) { 1 } else { 2 };
        if members.len() < needed {
            return Err(ConceptError::TooFewExamples {
                what: format!("concept `{name}`"),
                found: members.len(),
                needed,
            });
        }
        let ok = params.coverage > 0.0
            && params.coverage < 1.0
            && (0.0..=1.0).contains(&params.shrinkage)
            && params.floor >= 0.0
            && prior.map_or(true, |p| p.weight >= 0.0 && p.weight.is_finite());
        if !ok {
            return Err(ConceptError::BadParameter(format!(
                "region parameters out of range: {params:?} (coverage in (0,1), shrinkage in [0,1], floor ≥ 0, prior weight ≥ 0)"
            )));
        }
        let n = members[0].point.len();
        if let Some(m) = members.iter().find(|m| m.point.len() != n) {
            return Err(ConceptError::DimensionMismatch {
                domain: name.to_string(),
                expected: n,
                found: m.point.len(),
            });
        }
        if let Some(p) = prior.filter(|p| p.covariance.nrows() != n) {
            return Err(ConceptError::DimensionMismatch {
                domain: name.to_string(),
                expected: n,
                found: p.covariance.nrows(),
            });
        }
        let points: Vec<&[f64]> = members.iter().map(|m| m.point.as_slice()).collect();
        let (mean, w) = mean_and_scatter(&points, n);
        let cov = regularised(&w, members.len() as f64, params, prior);
        let precision = cov.clone().try_inverse().ok_or_else(|| ConceptError::Numeric {
            what: format!("inverting the covariance of `{name}`"),
            message: "singular matrix (raise the floor)".into(),
        })?;
        let rows = |m: &DMatrix<f64>| (0..n).map(|i| m.row(i).iter().copied().collect()).collect();
        Ok(Concept {
            name: name.to_string(),
            prototype: mean.iter().copied().collect(),
            covariance: rows(&cov),
            precision: rows(&precision),
            radius: chi_radius(n, params.coverage),
            members,
        })
    }

    /// Leave-one-out Mahalanobis distances of the members: member i's distance from the
    /// region fitted (same `params` and `prior`) to the other members. They measure how far a
    /// *new* example of the concept falls, which the members' own distances understate (each
    /// pulled the fit towards itself). Empty when the region cannot be refitted without a
    /// member (one member and no prior, or two without a prior).
    pub fn leave_one_out(&self, params: &RegionParams, prior: Option<&PooledPrior>) -> Vec<f64> {
        let n = self.prototype.len();
        let count = self.members.len();
        let min_rest = if prior.is_some_and(|p| p.weight > 0.0) { 1 } else { 2 };
        if count < min_rest + 1 {
            return Vec::new();
        }
        let points: Vec<&[f64]> = self.members.iter().map(|m| m.point.as_slice()).collect();
        let (mean, w) = mean_and_scatter(&points, n);
        let c = count as f64;
        points
            .iter()
            .filter_map(|p| {
                // Rank-one downdate: the others' mean and scatter without refitting.
                let x = DVector::from_column_slice(p);
                let d = &x - &mean;
                let rest_mean = (&mean * c - &x) / (c - 1.0);
                let rest_w = &w - &d * d.transpose() * (c / (c - 1.0));
                let cov = regularised(&rest_w, c - 1.0, params, prior);
                let e = &x - rest_mean;
                let q = cov.cholesky()?.solve(&e);
                Some(e.dot(&q).max(0.0).sqrt())
            })
            .collect()
    }

    /// Mahalanobis distance of `x` from the prototype, `sqrt((x − p)ᵀ Σ⁻¹ (x − p))`.
    #[inline]
    pub fn mahalanobis(&self, x: &[f64]) -> f64 {
        let mut q = 0.0;
        for (i, row) in self.precision.iter().enumerate() {
            let di = x[i] - self.prototype[i];
            let mut s = 0.0;
            for (j, p) in row.iter().enumerate() {
                s += p * (x[j] - self.prototype[j]);
            }
            q += di * s;
        }
        q.max(0.0).sqrt()
    }

    /// Whether `x` lies in the bounded convex set (the ellipsoid), ignoring the Voronoi cell.
    pub fn in_ellipsoid(&self, x: &[f64]) -> bool {
        self.mahalanobis(x) <= self.radius
    }

    /// Typicality of `x` for this concept in `(0, 1]`: `exp(−ln 2 · d_M / r)` — 1 at the
    /// prototype, ½ on the boundary of the ellipsoid, falling off beyond it.
    pub fn typicality(&self, x: &[f64]) -> f64 {
        (-std::f64::consts::LN_2 * self.mahalanobis(x) / self.radius).exp()
    }

    /// Variance of the members along direction `u`: `uᵀ Σ u`.
    #[inline]
    pub fn variance_along(&self, u: &[f64]) -> f64 {
        let mut q = 0.0;
        for (i, row) in self.covariance.iter().enumerate() {
            let mut s = 0.0;
            for (j, c) in row.iter().enumerate() {
                s += c * u[j];
            }
            q += u[i] * s;
        }
        q.max(0.0)
    }

    /// Axis-aligned bounds of the ellipsoid: `pᵢ ± r·√Σᵢᵢ` per dimension, as `(lo, hi)`.
    pub fn bounds(&self) -> Vec<(f64, f64)> {
        self.prototype
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let h = self.radius * self.covariance[i][i].sqrt();
                (p - h, p + h)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f_quantiles_match_tables_and_the_predictive_radius_tends_to_chi() {
        // F tables: F(6, 7; 0.99) = 7.191, F(6, 76; 0.999) ≈ 4.25 (between 4.31 at 60 and
        // 4.04 at 120), F(1, 10; 0.95) = 4.965 = t²(10; 0.975).
        assert!((f_quantile(6.0, 7.0, 0.99) - 7.191).abs() < 0.01);
        assert!((f_quantile(1.0, 10.0, 0.95) - 4.965).abs() < 0.005);
        let f = f_quantile(6.0, 76.0, 0.999);
        assert!(f > 4.04 && f < 4.31, "{f}");
        let far = predictive_radius(6, 100_000, 100_000.0, 0.999);
        assert!((far - chi_radius(6, 0.999)).abs() / far < 0.01, "{far}");
        assert!(predictive_radius(6, 5, 12.0, 0.999) > 2.0 * chi_radius(6, 0.999));
        assert!((ln_gamma(5.0) - 24.0f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn quantiles_are_close_to_tables() {
        // χ² tables: n = 2, p = 0.999 → 13.816; n = 6 → 22.458.
        assert!((chi_radius(2, 0.999).powi(2) - 13.816).abs() / 13.816 < 0.03);
        assert!((chi_radius(6, 0.999).powi(2) - 22.458).abs() / 22.458 < 0.01);
        assert!((normal_quantile(0.975) - 1.959964).abs() < 1e-6);
    }

    #[test]
    fn ellipsoid_contains_its_members_and_rejects_far_points() {
        let members: Vec<Member> = (0..50)
            .map(|i| {
                let t = i as f64 / 49.0;
                Member { id: format!("m{i}"), point: vec![t, 0.1 * (t * 7.0).sin()] }
            })
            .collect();
        let c = Concept::fit("x", members.clone(), &RegionParams::default()).unwrap();
        assert!(members.iter().all(|m| c.in_ellipsoid(&m.point)));
        assert!((c.typicality(&c.prototype.clone()) - 1.0).abs() < 1e-12);
        assert!(!c.in_ellipsoid(&[0.5, 2.0]));
        assert!(c.typicality(&[0.5, 2.0]) < 0.5);
        let b = c.bounds();
        assert!(b[0].0 < 0.0 && b[0].1 > 1.0);
        assert!(Concept::fit("x", members[..1].to_vec(), &RegionParams::default()).is_err());
    }
}
