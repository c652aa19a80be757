//! Training the Action Space: PCA of the motions' scaled features and the residual limit.

use std::collections::BTreeMap;

use nalgebra::DMatrix;
use ndarray::Array2;

use super::regions::fit_regions;
use super::{action_domain, stack, ActionParams, ActionSpace};
use crate::motion::CHANNELS;
use crate::som::Som;
use crate::{ConceptError, ConceptSet, Member, MotionSet};
use mimesis_core::scene::SCHEMA_VERSION;

impl ActionSpace {
    /// Trains PCA, the regions and the SOM on a set of motions. Unlabelled motions (empty
    /// label) shape the basis but form no region.
    pub fn train(set: &MotionSet, params: &ActionParams) -> Result<ActionSpace, ConceptError> {
        let n = set.motions.len();
        let nch = set.channels.iter().filter(|p| **p).count();
        let f = nch * params.samples;
        if params.samples < 2 {
            return Err(ConceptError::BadParameter("samples must be at least 2".into()));
        }
        if params.k == 0 || params.k > f {
            return Err(ConceptError::BadParameter(format!(
                "k = {} must be between 1 and the {f} features of a motion ({nch} channel(s) × {} samples)",
                params.k, params.samples
            )));
        }
        if n <= params.k {
            return Err(ConceptError::TooFewExamples {
                what: format!("PCA with k = {}", params.k),
                found: n,
                needed: params.k + 1,
            });
        }
        let rest_ok = (0.0..0.5).contains(&params.rest);
        if !rest_ok || params.pooled_prior.is_nan() || params.pooled_prior < 0.0 {
            return Err(ConceptError::BadParameter(format!(
                "rest = {} must be in [0, 0.5) and pooled_prior = {} at least 0",
                params.rest, params.pooled_prior
            )));
        }
        let pre = params.preprocess();
        let resampled: Vec<[Vec<f64>; 3]> =
            set.motions.iter().map(|m| m.preprocess(&pre)).collect();
        // Scales: RMS over all training samples, x and y pooled.
        let rms = |chs: &[usize]| {
            // Divided by the largest magnitude first, so values near f64's range (a motion
            // built in memory, not read from a CSV) do not overflow the squares.
            let big = resampled
                .iter()
                .flat_map(|r| chs.iter().flat_map(move |&ch| r[ch].iter()))
                .fold(0.0_f64, |m, v| m.max(v.abs()));
            if !(big > 0.0 && big.is_finite()) {
                return 1.0;
            }
            let (mut s, mut c) = (0.0, 0usize);
            for r in &resampled {
                for &ch in chs {
                    s += r[ch].iter().map(|v| (v / big).powi(2)).sum::<f64>();
                    c += r[ch].len();
                }
            }
            let v = big * (s / c.max(1) as f64).sqrt();
            if v > 0.0 && v.is_finite() {
                v
            } else {
                1.0
            }
        };
        let pos: Vec<usize> = (0..2).filter(|&c| set.channels[c]).collect();
        let pos_scale = rms(&pos);
        let th_scale = if set.channels[2] { rms(&[2]) } else { 1.0 };
        let scales = [pos_scale, pos_scale, th_scale];
        let mut x = Array2::<f64>::zeros((n, f));
        for (i, r) in resampled.iter().enumerate() {
            let row = stack(r, &set.channels, &scales, params.samples);
            for (j, v) in row.into_iter().enumerate() {
                x[(i, j)] = v;
            }
        }
        // Values are bounded when read (motion::MAX_MAGNITUDE), but a motion built in memory
        // may not be: the eigen-solver panics on NaN, so refuse them here.
        if let Some(i) = (0..n).find(|&i| x.row(i).iter().any(|v| !v.is_finite())) {
            return Err(ConceptError::Numeric {
                what: format!("features of motion `{}`", set.motions[i].demo),
                message: "not finite (a value too large for the scale of the others)".into(),
            });
        }
        let (mean, axes) = principal_axes(&x, params.k);
        let got = axes.len();
        if got != params.k {
            return Err(ConceptError::BadParameter(format!(
                "the motions span only {got} independent direction(s) of the Action Space; k = {} needs more varied motions or a smaller k",
                params.k
            )));
        }
        // A principal direction's sign is arbitrary, and rounding (its kernels depend on the
        // CPU's features) decides it: fix it (largest entry positive) so the same motions
        // give the same Action Space on every machine.
        let components: Vec<Vec<f64>> = axes
            .iter()
            .map(|(_, r)| {
                let big =
                    r.iter().copied().fold(0.0_f64, |m, v| if v.abs() > m.abs() { v } else { m });
                r.iter().map(|v| if big < 0.0 { -v } else { *v }).collect()
            })
            .collect();
        let total: f64 = (0..n)
            .map(|i| x.row(i).iter().zip(&mean).map(|(v, m)| (v - m).powi(2)).sum::<f64>())
            .sum();
        let explained_variance =
            axes.iter().map(|(l, _)| if total > 0.0 { l / total } else { 0.0 }).collect();
        let mut space = ActionSpace {
            version: SCHEMA_VERSION,
            channels: CHANNELS
                .iter()
                .zip(set.channels)
                .filter(|(_, p)| *p)
                .map(|(n, _)| n.to_string())
                .collect(),
            samples: params.samples,
            scales,
            mean,
            components,
            explained_variance,
            concepts: ConceptSet::new(action_domain(params.k, params.roughness), params.region),
            residual_limit: f64::INFINITY,
            som: None,
            params: *params,
        };
        let coeffs: Vec<Vec<f64>> =
            (0..n).map(|i| space.project(x.row(i).as_slice().expect("standard layout"))).collect();
        // Held-out residuals matter with few motions; with thousands the basis hardly depends
        // on any one of them (the optimism of in-sample residuals is of order k/n).
        let mut residuals: Vec<f64> = if params.calibrate && n < 2000 {
            cross_validated_residuals(&x, params.k)
        } else {
            (0..n)
                .map(|i| space.residual(x.row(i).as_slice().expect("standard layout"), &coeffs[i]))
                .collect()
        };
        let mut by_label: BTreeMap<&str, Vec<Member>> = BTreeMap::new();
        for ((m, c), r) in set.motions.iter().zip(&coeffs).zip(&residuals) {
            if !m.label.is_empty() {
                // A member's roughness is that of a motion the basis was not fitted to, as a
                // new motion's is.
                by_label
                    .entry(m.label.as_str())
                    .or_default()
                    .push(Member { id: m.demo.clone(), point: space.point(c.clone(), *r) });
            }
        }
        residuals.sort_by(f64::total_cmp);
        let q99 = residuals[((n as f64 * 0.99).ceil() as usize).min(n) - 1];
        space.residual_limit = params.residual_factor * q99.max(1e-9);
        if by_label.is_empty() {
            return Err(ConceptError::TooFewExamples {
                what: "action primitives (labelled motions)".into(),
                found: 0,
                needed: 2,
            });
        }
        space.concepts = fit_regions(&by_label, params)?;
        if let Some(sp) = &params.som {
            space.som = Some(Som::train(&coeffs, sp, params.seed)?);
        }
        Ok(space)
    }
}

/// RMS residuals off the basis of motions the basis was not fitted to: 10-fold (or
/// leave-one-out below 10 motions) cross-validation of the PCA. A new motion lies further off
/// a basis than the motions it was fitted to; with few motions per label, much further.
fn cross_validated_residuals(x: &Array2<f64>, k: usize) -> Vec<f64> {
    let (n, f) = x.dim();
    let folds = n.min(10);
    let mut out = vec![0.0; n];
    for fold in 0..folds {
        let rest: Vec<usize> = (0..n).filter(|i| i % folds != fold).collect();
        let (mean, axes) = principal_axes(&x.select(ndarray::Axis(0), &rest), k);
        for i in (0..n).filter(|i| i % folds == fold) {
            let e: Vec<f64> = x.row(i).iter().zip(&mean).map(|(v, m)| v - m).collect();
            let mut r = e.clone();
            for (_, phi) in &axes {
                let c: f64 = phi.iter().zip(&e).map(|(p, v)| p * v).sum();
                for (rj, pj) in r.iter_mut().zip(phi) {
                    *rj -= c * pj;
                }
            }
            out[i] = (r.iter().map(|v| v * v).sum::<f64>() / f.max(1) as f64).sqrt();
        }
    }
    out
}

/// The mean of the rows of `x` and up to `k` principal axes `(λ, φ)`, λ the variance along φ
/// times (rows − 1) — the squared singular value of the centred rows — largest first; axes
/// with no variance (below 1e-12 of the largest) are left out. nalgebra's symmetric eigen
/// decomposition of the features' scatter matrix: exact and deterministic, where a truncated
/// iterative solver can fail on a few motions (linfa-reduction's LOBPCG panics with "NaN
/// values in array" on rank-deficient sets).
fn principal_axes(x: &Array2<f64>, k: usize) -> (Vec<f64>, Vec<(f64, Vec<f64>)>) {
    let (n, f) = x.dim();
    let mut mean = vec![0.0; f];
    for row in x.outer_iter() {
        for (m, v) in mean.iter_mut().zip(row) {
            *m += v;
        }
    }
    for m in &mut mean {
        *m /= n.max(1) as f64;
    }
    let centred = DMatrix::from_fn(n, f, |r, c| x[(r, c)] - mean[c]);
    let scatter = centred.transpose() * &centred;
    if scatter.iter().any(|v| !v.is_finite()) {
        // Nothing to decompose (the eigen solver would not converge on it).
        return (mean, Vec::new());
    }
    let eig = scatter.symmetric_eigen();
    let mut order: Vec<usize> = (0..f).collect();
    order.sort_by(|a, b| eig.eigenvalues[*b].total_cmp(&eig.eigenvalues[*a]));
    let top = order.first().map_or(0.0, |&i| eig.eigenvalues[i]);
    let axes = order
        .into_iter()
        .take(k)
        .filter(|&i| top > 0.0 && eig.eigenvalues[i] > 1e-12 * top)
        .map(|i| (eig.eigenvalues[i], eig.eigenvectors.column(i).iter().copied().collect()))
        .collect();
    (mean, axes)
}
