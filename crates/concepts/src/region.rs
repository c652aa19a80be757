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

impl Concept {
    /// Fits the ellipsoid of `members` (at least 2, all of the same dimension).
    pub fn fit(
        name: &str,
        members: Vec<Member>,
        params: &RegionParams,
    ) -> Result<Concept, ConceptError> {
        if members.len() < 2 {
            return Err(ConceptError::TooFewExamples {
                what: format!("concept `{name}`"),
                found: members.len(),
                needed: 2,
            });
        }
        let ok = params.coverage > 0.0
            && params.coverage < 1.0
            && (0.0..=1.0).contains(&params.shrinkage)
            && params.floor >= 0.0;
        if !ok {
            return Err(ConceptError::BadParameter(format!(
                "region parameters out of range: {params:?} (coverage in (0,1), shrinkage in [0,1], floor ≥ 0)"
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
        let count = members.len() as f64;
        let mut mean = DVector::<f64>::zeros(n);
        for m in &members {
            mean += DVector::from_column_slice(&m.point);
        }
        mean /= count;
        let mut cov = DMatrix::<f64>::zeros(n, n);
        for m in &members {
            let d = DVector::from_column_slice(&m.point) - &mean;
            cov += &d * d.transpose();
        }
        cov /= count - 1.0;
        let mean_var = cov.trace() / n as f64;
        cov *= 1.0 - params.shrinkage;
        for i in 0..n {
            cov[(i, i)] += params.shrinkage * mean_var + params.floor * params.floor;
        }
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
