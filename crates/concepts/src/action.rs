//! The Action Space (paper eq. 5–7): simple motions as points of their PCA coefficients,
//! clustered into named action primitives, and new trajectories generated from them.
//!
//! A motion `[x(t), y(t), θ(t)]` is taken relative to its start, resampled at `samples`
//! instants of normalised time and scaled: positions (x and y share one scale, so the
//! geometry of a 2-D path is kept) by the RMS displacement over the training motions, θ by its
//! own RMS. The units of a recording (pixels, millimetres, degrees) therefore cancel out, and
//! neither positions nor angles dominate the PCA because of their units. PCA (nalgebra's eigen decomposition)
//! of the stacked channels gives `k` basis functions φᵢ(τ); a motion is the point `c` of its
//! `k` projection coefficients. Each label's points form one or more convex regions (k-means
//! within the label when one region does not cover its motions); a motion is classified by the
//! region it falls in, or rejected as unknown.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};
use ndarray::Array2;
use serde::{Deserialize, Serialize};

use super::cluster::kmeans;
use super::motion::{channel_names, Parametrisation, Preprocess, CHANNELS};
use super::region::{pooled_covariance, predictive_radius, PooledPrior};
use super::som::{Som, SomParams};
use super::{
    Concept, ConceptError, ConceptSet, Domain, Judgement, Member, Motion, MotionSet, RegionParams,
    ACTION,
};
use mimesis_core::scene::SCHEMA_VERSION;

/// How the Action Space is trained.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionParams {
    /// Number of principal components (the paper's k = 6).
    pub k: usize,
    /// Resampled length of every motion (instants of normalised time).
    pub samples: usize,
    /// Most regions one label may be split into.
    pub max_regions_per_label: usize,
    /// A label is split while fewer than this fraction of its training motions fall in its
    /// regions.
    pub target_fit: f64,
    /// Fewest training motions per region.
    pub min_region_members: usize,
    /// How regions are fitted (in scaled coefficient units).
    pub region: RegionParams,
    /// The self-organising map drawn beside k-means (`None`: no map).
    pub som: Option<SomParams>,
    /// Seed of k-means and the SOM.
    pub seed: u64,
    /// The residual limit as a multiple of the training residuals' 99th percentile.
    pub residual_factor: f64,
    /// How a motion's samples are spread over the `samples` instants (files without it:
    /// time, as before it existed).
    #[serde(default)]
    pub parametrisation: Parametrisation,
    /// Rest trimmed at the ends, as a fraction of the motion's extent (see
    /// [`Preprocess::rest`]; files without it: 0, nothing trimmed).
    #[serde(default)]
    pub rest: f64,
    /// Weight ν (in members) of the pooled within-region covariance each region's covariance
    /// is shrunk towards, and whose inverse is the metric of the cells' boundaries (see
    /// [`PooledPrior`], [`ConceptSet::metric`]); 0: each region on its own (files without it).
    #[serde(default)]
    pub pooled_prior: f64,
    /// Calibrate the extent of the regions and the residual limit on held-out training data
    /// instead of trusting the fit: the radius from the regions' leave-one-out Mahalanobis
    /// distances, the residual limit from 10-fold cross-validated residuals (files without
    /// it: false, χ² radius and training residuals).
    #[serde(default)]
    pub calibrate: bool,
}

impl Default for ActionParams {
    fn default() -> Self {
        ActionParams {
            k: 6,
            samples: 32,
            max_regions_per_label: 4,
            target_fit: 0.99,
            min_region_members: 30,
            region: RegionParams { coverage: 0.999_999, shrinkage: 0.2, floor: 0.02 },
            som: Some(SomParams::default()),
            seed: 1,
            residual_factor: 3.0,
            parametrisation: Parametrisation::Time,
            rest: 0.02,
            pooled_prior: 8.0,
            calibrate: true,
        }
    }
}

impl ActionParams {
    /// How motions are preprocessed for these parameters.
    pub fn preprocess(&self) -> Preprocess {
        Preprocess { samples: self.samples, parametrisation: self.parametrisation, rest: self.rest }
    }
}

/// A trained Action Space, stored as `kb/actions.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSpace {
    /// Schema version (1).
    pub version: u32,
    /// The channels it was trained on, from `x`, `y`, `theta`.
    pub channels: Vec<String>,
    /// Resampled length of a motion.
    pub samples: usize,
    /// Scale of each channel `x, y, θ` in the data's units (x and y share theirs).
    pub scales: [f64; 3],
    /// Mean trajectory (scaled), channel after channel, `samples` values each.
    pub mean: Vec<f64>,
    /// The k basis functions φᵢ (scaled), each laid out like `mean`.
    pub components: Vec<Vec<f64>>,
    /// Fraction of the total variance of the training motions carried by each component.
    pub explained_variance: Vec<f64>,
    /// The action primitives: regions in the `action` domain (`c1` … `ck`).
    pub concepts: ConceptSet,
    /// Rejection off the subspace: a motion whose RMS reconstruction residual (scaled units
    /// per feature) exceeds this is unknown whatever its coefficients — the basis cannot
    /// express it (e.g. a circle among reaches). `residual_factor` × the 99th percentile of
    /// the training residuals.
    pub residual_limit: f64,
    /// The self-organising map of the training points, if trained.
    pub som: Option<Som>,
    /// The parameters it was trained with.
    pub params: ActionParams,
}

/// A generated trajectory: `samples` configurations `[x, y, θ]` at evenly spaced normalised
/// times, in the units of the training data, from the start to the end configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Generated {
    /// The primitive used.
    pub primitive: String,
    /// The region (index in `concepts.concepts`) whose prototype was followed.
    pub region: usize,
    /// The coefficients solved for.
    pub coefficients: Vec<f64>,
    /// Their typicality for the primitive's region.
    pub typicality: f64,
    /// The path, `[x, y, θ]` per instant (absent channels stay at the start value).
    pub path: Vec<[f64; 3]>,
}

fn present(channels: &[String]) -> [bool; 3] {
    let mut p = [false; 3];
    for (c, name) in CHANNELS.iter().enumerate() {
        p[c] = channels.iter().any(|n| n == name);
    }
    p
}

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
            concepts: ConceptSet::new(action_domain(params.k), params.region),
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
        residuals.sort_by(f64::total_cmp);
        let q99 = residuals[((n as f64 * 0.99).ceil() as usize).min(n) - 1];
        space.residual_limit = params.residual_factor * q99.max(1e-9);
        let mut by_label: BTreeMap<&str, Vec<Member>> = BTreeMap::new();
        for (m, c) in set.motions.iter().zip(&coeffs) {
            if !m.label.is_empty() {
                by_label
                    .entry(m.label.as_str())
                    .or_default()
                    .push(Member { id: m.demo.clone(), point: c.clone() });
            }
        }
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

    /// Which of `x, y, θ` the space was trained on.
    pub fn present(&self) -> [bool; 3] {
        present(&self.channels)
    }

    /// Number of principal components k.
    pub fn k(&self) -> usize {
        self.components.len()
    }

    /// Checks that a set of motions has the channels this space was trained on.
    pub fn check_channels(&self, set: &MotionSet) -> Result<(), ConceptError> {
        if set.channels != self.present() {
            return Err(ConceptError::ChannelMismatch {
                model: self.channels.join(","),
                data: channel_names(&set.channels),
            });
        }
        Ok(())
    }

    /// The scaled feature vector of a motion (rest trimmed, relative to start, resampled as
    /// the space was trained: [`ActionParams::preprocess`]).
    pub fn features(&self, m: &Motion) -> Vec<f64> {
        let pre = Preprocess { samples: self.samples, ..self.params.preprocess() };
        stack(&m.preprocess(&pre), &self.present(), &self.scales, self.samples)
    }

    /// Projection coefficients of a feature vector: `cᵢ = φᵢ · (x − mean)`.
    #[inline]
    pub fn project(&self, features: &[f64]) -> Vec<f64> {
        self.components
            .iter()
            .map(|phi| {
                phi.iter().zip(features.iter().zip(&self.mean)).map(|(p, (x, m))| p * (x - m)).sum()
            })
            .collect()
    }

    /// RMS residual (scaled units per feature) of features `x` off the basis, given their
    /// coefficients `c`.
    pub fn residual(&self, x: &[f64], c: &[f64]) -> f64 {
        let mut s = 0.0;
        for (j, xj) in x.iter().enumerate() {
            let r = xj
                - self.mean[j]
                - self.components.iter().zip(c).map(|(phi, ci)| ci * phi[j]).sum::<f64>();
            s += r * r;
        }
        (s / x.len().max(1) as f64).sqrt()
    }

    /// The Action Space point of a motion (paper eq. 6).
    pub fn encode(&self, m: &Motion) -> Vec<f64> {
        self.project(&self.features(m))
    }

    /// Classifies a motion: the primitive whose region holds its point, or unknown (also when
    /// the motion lies too far off the basis, see [`ActionSpace::residual_limit`]).
    pub fn classify(&self, m: &Motion) -> Judgement {
        let x = self.features(m);
        let c = self.project(&x);
        let mut j = self.concepts.classify(&c).expect("points have k coordinates");
        if self.residual(&x, &c) > self.residual_limit {
            j.concept = None;
        }
        j
    }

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
            let p = DVector::from_column_slice(&region.prototype);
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
        Ok(Generated {
            primitive: primitive.to_string(),
            region,
            typicality: self.concepts.concepts[region].typicality(&coefficients),
            coefficients,
            path,
        })
    }

    /// `KB/actions.json`.
    pub fn file(kb: &Path) -> PathBuf {
        kb.join("actions.json")
    }

    /// Writes `KB/actions.json` atomically, holding the kb's write lock
    /// ([`mimesis_core::kb::lock`]).
    pub fn save(&self, kb: &Path) -> Result<(), ConceptError> {
        let _lock = mimesis_core::kb::lock(kb)?;
        Ok(mimesis_core::kb::save_json(&Self::file(kb), self)?)
    }

    /// Reads `KB/actions.json`, checking version and shapes.
    pub fn load(kb: &Path) -> Result<ActionSpace, ConceptError> {
        let path = Self::file(kb);
        let s: ActionSpace = mimesis_core::kb::load_json(&path)?;
        let f = s.channels.len() * s.samples;
        let ok = !s.channels.is_empty()
            && s.channels.iter().all(|c| CHANNELS.contains(&c.as_str()))
            && s.samples >= 2
            && s.mean.len() == f
            && !s.components.is_empty()
            && s.components.iter().all(|c| c.len() == f)
            && s.concepts.domain.len() == s.components.len()
            && s.scales.iter().all(|v| *v > 0.0)
            && s.residual_limit > 0.0;
        if !ok {
            return Err(mimesis_core::kb::KbError::Corrupt {
                path,
                line: 0,
                column: 0,
                message: "the basis, mean, channels and domain do not agree in size".into(),
            }
            .into());
        }
        s.concepts.check_consistent(&path)?;
        Ok(s)
    }
}

/// The `action` domain of k coefficients `c1` … `ck` (equal weights; similarity sensitivity 1
/// per unit of scaled coefficient).
pub fn action_domain(k: usize) -> Domain {
    let names: Vec<String> = (1..=k).map(|i| format!("c{i}")).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    Domain::new(ACTION, &refs, 1.0)
}

fn stack(r: &[Vec<f64>; 3], present: &[bool; 3], scales: &[f64; 3], n: usize) -> Vec<f64> {
    let mut v = Vec::with_capacity(3 * n);
    for c in 0..3 {
        if present[c] {
            v.extend(r[c].iter().map(|x| x / scales[c]));
        }
    }
    v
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

/// Fits the regions of `groups` (label, members) in the action domain: with a pooled prior
/// (`params.pooled_prior > 0`) each covariance is shrunk towards the pooled within-region one,
/// whose inverse becomes the cells' metric; with `params.calibrate` every radius is the χ
/// quantile at the coverage scaled by how much the leave-one-out distances exceed the χ
/// distribution (their median over its median): one scale for the whole space, because a
/// region of 4 members says little about its own tail.
fn fit_set(
    groups: Vec<(&str, Vec<Member>)>,
    params: &ActionParams,
) -> Result<ConceptSet, ConceptError> {
    let dim = params.k;
    let mut set = ConceptSet::new(action_domain(dim), params.region);
    let prior = if params.pooled_prior > 0.0 {
        let pts: Vec<Vec<&[f64]>> =
            groups.iter().map(|(_, g)| g.iter().map(|m| m.point.as_slice()).collect()).collect();
        pooled_covariance(&pts, dim).and_then(|(c, dof)| {
            let mut c = c;
            for i in 0..dim {
                c[(i, i)] += params.region.floor * params.region.floor;
            }
            PooledPrior::new(c, params.pooled_prior).map(|p| (p, dof))
        })
    } else {
        None
    };
    let (prior, pooled_dof) = match prior {
        Some((p, d)) => (Some(p), d as f64),
        None => (None, 0.0),
    };
    for (label, members) in groups {
        set.add(Concept::fit_with_prior(label, members, &params.region, prior.as_ref())?);
    }
    if let Some(p) = &prior {
        let inv = &p.precision;
        set.metric = Some((0..dim).map(|i| inv.row(i).iter().copied().collect()).collect());
    }
    if params.calibrate {
        let mut loo: Vec<f64> = set
            .concepts
            .iter()
            .flat_map(|c| c.leave_one_out(&params.region, prior.as_ref()))
            .filter(|d| d.is_finite())
            .collect();
        if !loo.is_empty() {
            loo.sort_by(f64::total_cmp);
            let mut sizes: Vec<usize> = set.concepts.iter().map(|c| c.members.len()).collect();
            sizes.sort_unstable();
            let n_typ = sizes[sizes.len() / 2];
            let dof_typ = (n_typ as f64 - 2.0) + if prior.is_some() { pooled_dof } else { 0.0 };
            // How much further held-out members fall than the model of the regions says,
            // at the median and in the tail (the first demonstrations of a shape, say, differ
            // from the later ones): never less than 1.
            let mut inflation: f64 = 1.0;
            for q in [0.5, 0.9] {
                let found = loo[((loo.len() as f64 * q) as usize).min(loo.len() - 1)];
                let model = predictive_radius(dim, n_typ.saturating_sub(1).max(1), dof_typ, q);
                inflation = inflation.max(found / model);
            }
            for c in &mut set.concepts {
                let n = c.members.len();
                // The covariance's degrees of freedom: its own members' and, through the
                // prior, the pooled estimate's.
                let dof = (n as f64 - 1.0) + if prior.is_some() { pooled_dof } else { 0.0 };
                c.radius = predictive_radius(dim, n, dof, params.region.coverage) * inflation;
            }
        }
    }
    Ok(set)
}

/// The regions of a label split into `kl` groups by k-means (on √weight-scaled coordinates);
/// groups of fewer than 2 members are dropped.
fn split_label(
    members: &[Member],
    kl: usize,
    params: &ActionParams,
) -> Result<Vec<Vec<Member>>, ConceptError> {
    if kl == 1 {
        return Ok(vec![members.to_vec()]);
    }
    let domain = action_domain(params.k);
    let sw: Vec<f64> = domain.dimensions.iter().map(|d| d.weight.sqrt()).collect();
    let scaled: Vec<Vec<f64>> =
        members.iter().map(|m| m.point.iter().zip(&sw).map(|(x, w)| x * w).collect()).collect();
    let refs: Vec<&[f64]> = scaled.iter().map(|p| p.as_slice()).collect();
    let (_, assign) = kmeans(&refs, params.k, kl, params.seed)?;
    let mut groups = vec![Vec::new(); kl];
    for (m, g) in members.iter().zip(assign) {
        groups[g].push(m.clone());
    }
    Ok(groups.into_iter().filter(|g| g.len() >= 2).collect())
}

/// The Bayesian information criterion of `groups` of points as a mixture of Gaussians (hard
/// assignment, each group its own mean and covariance floored by `floor`): lower is a better
/// description once the parameters are paid for. A label whose members form two clusters
/// scores lower split in two than whole; one cluster cut in two by k-means does not.
fn bic(groups: &[Vec<Member>], floor: f64) -> f64 {
    let total: usize = groups.iter().map(Vec::len).sum();
    let Some(k) = groups.iter().flatten().next().map(|m| m.point.len()) else {
        return f64::INFINITY;
    };
    let kf = k as f64;
    let mut log_l = 0.0;
    for g in groups.iter().filter(|g| !g.is_empty()) {
        let n = g.len() as f64;
        let mut mean = DVector::<f64>::zeros(k);
        for m in g {
            mean += DVector::from_column_slice(&m.point);
        }
        mean /= n;
        let mut cov = DMatrix::<f64>::identity(k, k) * (floor * floor).max(1e-12);
        for m in g {
            let d = DVector::from_column_slice(&m.point) - &mean;
            cov += &d * d.transpose() / n;
        }
        let ln_det = cov.determinant().max(f64::MIN_POSITIVE).ln();
        log_l += -0.5 * n * (ln_det + kf * (2.0 * std::f64::consts::PI).ln() + kf)
            + n * (n / total as f64).ln();
    }
    let parameters = groups.len() as f64 * (kf + kf * (kf + 1.0) / 2.0) + groups.len() as f64 - 1.0;
    -2.0 * log_l + parameters * (total as f64).ln()
}

/// Fits each label's regions, splitting a label by k-means while too few of its training
/// points fall in its regions.
fn fit_regions(
    by_label: &BTreeMap<&str, Vec<Member>>,
    params: &ActionParams,
) -> Result<ConceptSet, ConceptError> {
    let mut splits: BTreeMap<&str, usize> = by_label.keys().map(|l| (*l, 1)).collect();
    // k-means of a label into kl groups, computed once (it is deterministic).
    let mut memo: BTreeMap<(&str, usize), Vec<Vec<Member>>> = BTreeMap::new();
    let mut groups_of = |label: &'_ str, kl: usize| -> Result<Vec<Vec<Member>>, ConceptError> {
        let (key, members) = by_label.get_key_value(label).expect("a label of by_label");
        if let Some(g) = memo.get(&(*key, kl)) {
            return Ok(g.clone());
        }
        let g = split_label(members, kl, params)?;
        memo.insert((*key, kl), g.clone());
        Ok(g)
    };
    loop {
        let mut groups: Vec<(&str, Vec<Member>)> = Vec::new();
        for label in by_label.keys() {
            for g in groups_of(label, splits[label])? {
                groups.push((label, g));
            }
        }
        let set = fit_set(groups, params)?;
        let mut changed = false;
        for (label, members) in by_label {
            let kl = splits[label];
            // Only a label with many members is split: a region needs enough of them to
            // estimate its covariance, and a few demonstrations say nothing about modes.
            if kl >= params.max_regions_per_label
                || members.len() < (kl + 1) * params.min_region_members
            {
                continue;
            }
            let hits = members
                .iter()
                .filter(|m| set.classify(&m.point).map(|j| j.label() == *label).unwrap_or(false))
                .count();
            // Split while the label does not fit its regions, or while its members form more
            // clusters than it has regions (a convex region over two modes would claim the
            // empty space between them).
            let misfit = (hits as f64) < params.target_fit * members.len() as f64;
            if misfit
                || bic(&groups_of(label, kl + 1)?, params.region.floor)
                    < bic(&groups_of(label, kl)?, params.region.floor)
            {
                splits.insert(label, kl + 1);
                changed = true;
            }
        }
        if !changed {
            return Ok(set);
        }
    }
}
