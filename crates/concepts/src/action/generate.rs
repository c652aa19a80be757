//! Trajectories from the Action Space: decoding coefficients (paper eq. 5) and generating
//! the most typical motion of a primitive between two configurations (eq. 7).

use nalgebra::{DMatrix, DVector};

use super::{ActionSpace, Generated};
use crate::motion::CHANNELS;
use crate::{Concept, ConceptError};

impl ActionSpace {
    /// The trajectory of coefficients `c` (paper eq. 5), relative to its start, in data units:
    /// `out[channel][j]`.
    pub fn decode(&self, c: &[f64]) -> [Vec<f64>; 3] {
        let mut out: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; self.samples]);
        let mut off = 0;
        for (ch, p) in self.present().iter().enumerate() {
            if !*p {
                continue;
            }
            let value = |j: usize| {
                self.mean[off + j]
                    + self.components.iter().zip(c).map(|(phi, ci)| ci * phi[off + j]).sum::<f64>()
            };
            let v0 = value(0);
            for (j, o) in out[ch].iter_mut().enumerate() {
                *o = self.scales[ch] * (value(j) - v0);
            }
            off += self.samples;
        }
        out
    }

    /// Generates a trajectory of `primitive` from `start` to `end` (paper eq. 7; `[x, y, θ]`
    /// in the units of the training data): the most typical motion of the primitive with these
    /// ends. Every channel the space has is held to `end`; see
    /// [`ActionSpace::generate_constrained`] for the method and the errors.
    pub fn generate(
        &self,
        primitive: &str,
        start: [f64; 3],
        end: [f64; 3],
    ) -> Result<Generated, ConceptError> {
        self.generate_constrained(primitive, start, end, [true; 3])
    }

    /// Paper eq. 7 in the primitive's own metric. Starting at `start` holds by construction
    /// (motions are relative to their start); each channel `constrain` selects (of `x, y, θ`)
    /// gives one linear equation `A c = b` on the coefficients `c`: the decoded end
    /// displacement is `end − start`. An unconstrained channel ends where the typical motion
    /// takes it. Among the coefficients meeting the equations, the ones closest to the
    /// prototype `p` of a region of `primitive` in that region's Mahalanobis distance
    /// `(c − p)ᵀ Σ⁻¹ (c − p)`: `c = p + Σ Aᵀ (A Σ Aᵀ)⁻¹ (b − A p)`. With several regions, the
    /// one needing the least such correction.
    ///
    /// Why the region's metric and not the least-norm correction in raw coefficients: the
    /// latter weighs the last components (a few per cent of the variance, wiggles in the
    /// motion's interior) as cheaply as the main ones; on the default kb its paths between
    /// random robot configurations strayed up to 9.6× their length off the straight line,
    /// these stay within 0.11× (docs/imitation.md).
    ///
    /// Errors: an unknown primitive; [`ConceptError::Unreachable`] for a displacement asked
    /// in a constrained channel the space was not trained on, or an end the basis cannot meet
    /// to 1e-9; [`ConceptError::Numeric`] when the solve fails.
    pub fn generate_constrained(
        &self,
        primitive: &str,
        start: [f64; 3],
        end: [f64; 3],
        constrain: [bool; 3],
    ) -> Result<Generated, ConceptError> {
        let present = self.present();
        for c in 0..3 {
            if constrain[c] && !present[c] && (end[c] - start[c]).abs() > 1e-12 {
                return Err(ConceptError::Unreachable {
                    channel: CHANNELS[c].into(),
                    residual: end[c] - start[c],
                });
            }
        }
        // Offsets of the present channels in the feature layout, and the constrained ones.
        let n = self.samples;
        let rows: Vec<(usize, usize)> = (0..3)
            .filter(|&c| present[c])
            .enumerate()
            .map(|(r, c)| (c, r * n))
            .filter(|&(c, _)| constrain[c])
            .collect();
        let k = self.k();
        let mut a = DMatrix::<f64>::zeros(rows.len(), k);
        let mut b = DVector::<f64>::zeros(rows.len());
        for (r, &(c, off)) in rows.iter().enumerate() {
            for i in 0..k {
                a[(r, i)] = self.components[i][off + n - 1] - self.components[i][off];
            }
            b[r] = (end[c] - start[c]) / self.scales[c] - (self.mean[off + n - 1] - self.mean[off]);
        }
        let regions: Vec<(usize, &Concept)> = self
            .concepts
            .concepts
            .iter()
            .enumerate()
            .filter(|(_, c)| c.name == primitive)
            .collect();
        if regions.is_empty() {
            self.concepts.require(primitive)?;
        }
        let mut best: Option<(f64, usize, DVector<f64>)> = None;
        for &(ri, region) in &regions {
            let p = DVector::from_column_slice(&region.prototype[..k]);
            let sigma = DMatrix::from_fn(k, k, |i, j| region.covariance[i][j]);
            let m = &a * &sigma * a.transpose();
            let rhs = &b - &a * &p;
            let y = match m.clone().cholesky() {
                Some(ch) => ch.solve(&rhs),
                None => m.svd(true, true).solve(&rhs, 1e-12).map_err(|e| {
                    ConceptError::Numeric { what: "generation".into(), message: e.into() }
                })?,
            };
            let cost = y.dot(&(&a * &sigma * a.transpose() * &y));
            let c = p + &sigma * a.transpose() * y;
            if best.as_ref().map_or(true, |(bc, _, _)| cost < *bc) {
                best = Some((cost, ri, c));
            }
        }
        let (_, region, c) = best.expect("at least one region");
        let miss = &a * &c - &b;
        for (r, &(ch, _)) in rows.iter().enumerate() {
            let err = miss[r] * self.scales[ch];
            if err.abs() > 1e-9 {
                return Err(ConceptError::Unreachable {
                    channel: CHANNELS[ch].into(),
                    residual: err,
                });
            }
        }
        let coefficients: Vec<f64> = c.iter().copied().collect();
        let rel = self.decode(&coefficients);
        let path = (0..n).map(|j| std::array::from_fn(|ch| start[ch] + rel[ch][j])).collect();
        // A decoded path lies in the basis; its roughness is taken as the prototype's (the
        // primitive's typical departure from the basis, which generation does not draw).
        let proto = &self.concepts.concepts[region].prototype;
        let point: Vec<f64> = coefficients.iter().chain(&proto[k..]).copied().collect();
        Ok(Generated {
            primitive: primitive.to_string(),
            region,
            typicality: self.concepts.concepts[region].typicality(&point),
            coefficients,
            path,
        })
    }
}
