//! Conceptual Area (paper §2.2, §3): the Perceptual Space, the Action Space and the convex
//! regions that anchor every symbol.
//!
//! * [`Domain`]s (`shape`, `color`, `action`) have quality dimensions with salience weights;
//!   distance is weighted Euclidean inside a domain, summed across domains; similarity is
//!   `exp(−c·d)` ([`domain`]).
//! * A concept is a convex region with a prototype: the Voronoi cell of its prototype among
//!   its domain's prototypes ∩ the Mahalanobis ellipsoid of its members ([`Concept`],
//!   [`ConceptSet`]); a point in no region is "unknown". Learned from labelled examples
//!   ([`ConceptSet::learn_labelled`]) or by k-means and named afterwards
//!   ([`ConceptSet::learn_clusters`], [`ConceptSet::name_clusters`]).
//! * The Perceptual Space (eq. 4): [`PerceptualPoint`] `[a, b, m, h, s, v]`, coordinates in
//!   the shape and colour domains, [`PerceptualSpace`] (kb/concepts/{color,shape}.json).
//! * The Action Space (eq. 5–7): [`ActionSpace`] — PCA of resampled motions, primitives as
//!   regions, classification with rejection, generation between two configurations, and a
//!   self-organising map ([`Som`]) (kb/actions.json).
//! * Input: the trajectory CSV ([`read_trajectory_csv`]) and the objects CSV
//!   ([`read_objects_csv`]); the default kb/ is built by [`build_default_kb`].
//!
//! **For anchoring** (logic): [`Knowledge::load`] reads all of kb/; then
//! [`Knowledge::has`] (does `red` exist in `color`?), [`Knowledge::object_membership`]
//! (membership + typicality of a `SceneObject`), [`Knowledge::point_membership`] (of a point
//! in any domain), [`Knowledge::names`] (the concepts of a domain), [`Knowledge::grounding`]
//! (prototype, region, bounds, member points of a concept).

mod action;
mod anchor;
pub mod camera_colors;
mod cluster;
pub mod color_names;
mod csv_util;
pub mod domain;
mod error;
mod kb_build;
mod motion;
mod objects;
mod objects_noise;
pub mod perceptual;
mod plot;
mod plot_perceptual;
mod region;
mod set;
mod som;
pub mod synthetic;

pub use action::{action_domain, ActionParams, ActionSpace, Generated};
pub use anchor::{Grounding, HalfSpace, Knowledge, RegionDescription};
pub use domain::{space_distance, space_similarity, Dimension, Domain, ACTION, COLOR, SHAPE};
pub use error::{ConceptError, CsvError, CsvErrorKind};
pub use kb_build::{build_default_kb, BuildReport, DefaultKbParams};
pub use motion::{
    channel_names, parse_trajectory_csv, read_trajectory_csv, Motion, MotionSet, Parametrisation,
    Preprocess, CHANNELS, MAX_MAGNITUDE,
};
pub use objects::{
    catalog_training_set, learn_domain, learn_perceptual, objects_to_csv, parse_objects_csv,
    perceptual_params, read_objects_csv, sample_objects, LabelledObject,
};
pub use objects_noise::PerceptionNoise;
pub use perceptual::{
    color_coords, shape_coords, ObjectJudgement, PerceptualPoint, PerceptualSpace,
};
pub use plot::plot_action_space;
pub use plot_perceptual::{concept_png, perceptual_space_png};
pub use region::{chi_radius, pooled_covariance, Concept, Member, PooledPrior, RegionParams};
pub use set::{ConceptSet, Judgement, Membership, UNKNOWN};
pub use som::{Som, SomParams};
