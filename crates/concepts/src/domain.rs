//! Domains, quality dimensions and the metric of a conceptual space (Gärdenfors).
//!
//! A space is a set of domains (`shape`, `color`, `action`); each domain has quality
//! dimensions with salience weights. Distance is weighted Euclidean inside a domain and summed
//! (city-block) across domains, as Gärdenfors proposes for separable domains; similarity is
//! `exp(−c·d)`.
//!
//! Circular quantities (hue) are not stored as a wrapped coordinate: they are embedded on a
//! circle in two Euclidean coordinates (see [`crate::perceptual`]), so the ordinary
//! Euclidean metric already wraps at 360° and convex regions stay convex.

use serde::{Deserialize, Serialize};

use super::ConceptError;

/// The name of the shape domain.
pub const SHAPE: &str = "shape";
/// The name of the colour domain.
pub const COLOR: &str = "color";
/// The name of the action domain (the Action Space).
pub const ACTION: &str = "action";

/// A quality dimension of a domain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dimension {
    /// Name (e.g. `log_aspect`, `chroma_x`, `c1`).
    pub name: String,
    /// Salience weight `w` in `d² = Σ w (x − y)²` (dimensionless, ≥ 0).
    pub weight: f64,
}

/// A domain: named quality dimensions with salience weights and a similarity sensitivity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// `shape`, `color` or `action`.
    pub name: String,
    /// Its quality dimensions, in coordinate order.
    pub dimensions: Vec<Dimension>,
    /// Sensitivity `c` of the similarity `exp(−c·d)` (per unit of distance).
    pub sensitivity: f64,
}

impl Domain {
    /// A domain of equally salient dimensions.
    pub fn new(name: &str, dims: &[&str], sensitivity: f64) -> Domain {
        Domain {
            name: name.to_string(),
            dimensions: dims
                .iter()
                .map(|d| Dimension { name: d.to_string(), weight: 1.0 })
                .collect(),
            sensitivity,
        }
    }

    /// Number of quality dimensions.
    pub fn len(&self) -> usize {
        self.dimensions.len()
    }

    /// Whether the domain has no dimension (never true for the built-in domains).
    pub fn is_empty(&self) -> bool {
        self.dimensions.is_empty()
    }

    /// Checks that a point has this domain's number of coordinates.
    pub fn check(&self, x: &[f64]) -> Result<(), ConceptError> {
        if x.len() != self.len() {
            return Err(ConceptError::DimensionMismatch {
                domain: self.name.clone(),
                expected: self.len(),
                found: x.len(),
            });
        }
        Ok(())
    }

    /// Weighted Euclidean distance `sqrt(Σ wᵢ (xᵢ − yᵢ)²)` between two points of this domain,
    /// in the domain's quality units. Panics in debug builds if the lengths differ.
    #[inline]
    pub fn distance(&self, x: &[f64], y: &[f64]) -> f64 {
        debug_assert_eq!(x.len(), self.len());
        debug_assert_eq!(y.len(), self.len());
        self.distance2(x, y).sqrt()
    }

    /// Squared weighted Euclidean distance (cheaper for nearest-prototype search).
    #[inline]
    pub fn distance2(&self, x: &[f64], y: &[f64]) -> f64 {
        self.dimensions
            .iter()
            .zip(x.iter().zip(y))
            .map(|(d, (a, b))| d.weight * (a - b) * (a - b))
            .sum()
    }

    /// Similarity `exp(−c·d)` in `(0, 1]`, 1 for identical points.
    pub fn similarity(&self, x: &[f64], y: &[f64]) -> f64 {
        (-self.sensitivity * self.distance(x, y)).exp()
    }
}

/// Distance in a space of several domains: the sum of the within-domain distances
/// (each item: the domain and the two points' coordinates in it).
pub fn space_distance(parts: &[(&Domain, &[f64], &[f64])]) -> f64 {
    parts.iter().map(|(d, x, y)| d.distance(x, y)).sum()
}

/// Similarity in a space of several domains: `exp(−Σ c_D · d_D)`, the product of the domains'
/// similarities.
pub fn space_similarity(parts: &[(&Domain, &[f64], &[f64])]) -> f64 {
    (-parts.iter().map(|(d, x, y)| d.sensitivity * d.distance(x, y)).sum::<f64>()).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_distance_and_similarity() {
        let mut d = Domain::new("shape", &["u", "v"], 2.0);
        d.dimensions[1].weight = 4.0;
        assert!((d.distance(&[0.0, 0.0], &[3.0, 2.0]) - 5.0).abs() < 1e-12);
        assert_eq!(d.similarity(&[1.0, 1.0], &[1.0, 1.0]), 1.0);
        assert!((d.similarity(&[0.0, 0.0], &[3.0, 2.0]) - (-10.0f64).exp()).abs() < 1e-15);
        let e = Domain::new("color", &["a"], 1.0);
        let s = space_distance(&[(&d, &[0.0, 0.0], &[3.0, 2.0]), (&e, &[1.0], &[-1.0])]);
        assert!((s - 7.0).abs() < 1e-12);
        let sim = space_similarity(&[(&d, &[0.0, 0.0], &[3.0, 2.0]), (&e, &[1.0], &[-1.0])]);
        assert!((sim - (-12.0f64).exp()).abs() < 1e-15);
        assert!(d.check(&[1.0]).is_err());
    }
}
