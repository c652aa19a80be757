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
//!
//! Here: the space, its use (features, projection, classification) and its file; `train`
//! (PCA and the residual limit), `regions` (each label's regions) and `generate` (paper eq. 5
//! and 7) add to it.

mod generate;
mod regions;
mod train;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::motion::{channel_names, Parametrisation, Preprocess, CHANNELS};
use super::som::{Som, SomParams};
use super::{ConceptError, ConceptSet, Domain, Judgement, Motion, MotionSet, RegionParams, ACTION};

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
    /// Add the motion's **roughness** to its coordinates: the natural log of its RMS residual
    /// off the basis (scaled units per feature), the part of the motion the k components do
    /// not express, as one more quality dimension after `c1 … ck` (see
    /// [`ActionSpace::point`]); false in files without it.
    #[serde(default, skip_serializing_if = "is_false")]
    pub roughness: bool,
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
            roughness: false,
        }
    }
}

fn is_false(b: &bool) -> bool {
    !*b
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
    /// The action primitives: regions in the `action` domain (`c1` … `ck`, and `roughness`
    /// when [`ActionParams::roughness`]).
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

    /// The PCA coefficients of a motion (paper eq. 6).
    pub fn coefficients(&self, m: &Motion) -> Vec<f64> {
        self.project(&self.features(m))
    }

    /// The Action Space point of a motion: its coefficients (paper eq. 6) and, when the space
    /// has it ([`ActionParams::roughness`]), its roughness.
    pub fn encode(&self, m: &Motion) -> Vec<f64> {
        let x = self.features(m);
        let c = self.project(&x);
        let r = self.residual(&x, &c);
        self.point(c, r)
    }

    /// The point of coefficients `c` whose residual off the basis is `residual`.
    pub fn point(&self, mut c: Vec<f64>, residual: f64) -> Vec<f64> {
        if self.params.roughness {
            c.push(roughness(residual));
        }
        c
    }

    /// Classifies a motion: the primitive whose region holds its point, or unknown (also when
    /// the motion lies too far off the basis, see [`ActionSpace::residual_limit`]).
    pub fn classify(&self, m: &Motion) -> Judgement {
        let x = self.features(m);
        let c = self.project(&x);
        let r = self.residual(&x, &c);
        let mut j =
            self.concepts.classify(&self.point(c, r)).expect("points have the domain's size");
        if r > self.residual_limit {
            j.concept = None;
        }
        j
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
            && s.concepts.domain.len() == s.components.len() + s.params.roughness as usize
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
/// per unit of scaled coefficient), and `roughness` after them when asked
/// ([`ActionParams::roughness`]).
pub fn action_domain(k: usize, with_roughness: bool) -> Domain {
    let mut names: Vec<String> = (1..=k).map(|i| format!("c{i}")).collect();
    if with_roughness {
        names.push("roughness".into());
    }
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    Domain::new(ACTION, &refs, 1.0)
}

/// Roughness of a motion whose RMS residual off the basis is `residual` (scaled units per
/// feature): `ln residual`, a residual below 1e-9 counted as 1e-9. A log, because residuals
/// spread multiplicatively: a run's is many times a walk's, a walk's many times a stand's.
pub fn roughness(residual: f64) -> f64 {
    residual.max(1e-9).ln()
}

pub(super) fn stack(
    r: &[Vec<f64>; 3],
    present: &[bool; 3],
    scales: &[f64; 3],
    n: usize,
) -> Vec<f64> {
    let mut v = Vec::with_capacity(3 * n);
    for c in 0..3 {
        if present[c] {
            v.extend(r[c].iter().map(|x| x / scales[c]));
        }
    }
    v
}
