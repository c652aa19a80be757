//! The default knowledge base, produced deterministically from a seed:
//! `mimesis kb build --seed 1 --kb kb/` writes `kb/concepts/color.json`,
//! `kb/concepts/shape.json` and `kb/actions.json`.
//!
//! Perceptual concepts are learned from objects sampled from the world's classes
//! (`world::catalog::{COLORS, SHAPES}`) with perception-like noise ([`super::PerceptionNoise`]),
//! every class also as a camera shows it under other light ([`super::camera_colors`]:
//! samples drawn from `1000·seed + 900`; red and orange in shade, which people call brown,
//! from `1000·seed + 901`; a glossy black mirroring its surroundings from `1000·seed + 902`),
//! and the colour terms the world lacks (grey, pink,
//! brown) from the colours people gave those names ([`super::color_names`]);
//! the action primitives (`move_forward`, `move_back`, `move_left`, `move_right`, the world's
//! labels) from synthetic minimum-jerk reaches of 20 teachers
//! ([`super::synthetic::world_like_reaches`], 6 per label each). Teachers and samples are
//! drawn from seeds derived from `seed` (teachers `1000·seed + 1 … 1000·seed + 20`), so
//! held-out tests use other seeds.

use std::path::Path;

use serde::Serialize;

use super::camera_colors::{camera_glossy, camera_seen, camera_shaded, CameraLight};
use super::color_names::{people_named_objects, PEOPLE_TERMS};
use super::synthetic::world_like_reaches;
use super::{
    catalog_training_set, color_coords, learn_perceptual, ActionParams, ActionSpace, ConceptError,
};
use mimesis_core::catalog::COLORS;
use mimesis_core::scene::SCHEMA_VERSION;

/// What the default kb is built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultKbParams {
    /// The seed everything is derived from.
    pub seed: u64,
    /// Training objects: 40 × this (balanced over 8 colours and 5 shapes).
    pub objects_per_40: usize,
    /// Number of teachers of the reaches.
    pub teachers: u64,
    /// Reaches per direction per teacher.
    pub reps: usize,
    /// Action Space parameters.
    pub action: ActionParams,
    /// Whether the basic colour terms the world has no objects of (grey, pink, brown) are
    /// learned from people's colour names ([`super::color_names::PEOPLE_TERMS`]).
    pub people_colors: bool,
    /// Whether the world's colours are also learned as a camera shows them under another
    /// light's level and cast ([`super::camera_colors`]), as many of each as the world's own.
    pub camera_colors: bool,
}

impl DefaultKbParams {
    /// The defaults for `seed`.
    pub fn new(seed: u64) -> DefaultKbParams {
        DefaultKbParams {
            seed,
            objects_per_40: 10,
            teachers: 20,
            reps: 6,
            action: ActionParams { seed, ..ActionParams::default() },
            people_colors: true,
            camera_colors: true,
        }
    }

    /// The teacher seeds used for training.
    pub fn teacher_seeds(&self) -> std::ops::RangeInclusive<u64> {
        1000 * self.seed + 1..=1000 * self.seed + self.teachers
    }
}

/// What was built.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BuildReport {
    /// Schema version (1).
    pub version: u32,
    /// Files written.
    pub files: Vec<String>,
    /// Training objects.
    pub objects: usize,
    /// Training motions.
    pub motions: usize,
    /// Colour concepts.
    pub colors: Vec<String>,
    /// Shape concepts.
    pub shapes: Vec<String>,
    /// Action primitives.
    pub actions: Vec<String>,
    /// Explained variance of each principal component.
    pub explained_variance: Vec<f64>,
}

/// Builds the default kb under `kb` (all learning first, then the three atomic writes).
pub fn build_default_kb(p: &DefaultKbParams, kb: &Path) -> Result<BuildReport, ConceptError> {
    let mut objects = catalog_training_set(p.seed, p.objects_per_40);
    if p.camera_colors {
        let per_class = 40 * p.objects_per_40 / COLORS.len();
        let light = CameraLight::default();
        objects.extend(camera_seen(1000 * p.seed + 900, per_class, &light, "c"));
        // The world's red and orange in shade, which people call brown.
        objects.extend(camera_shaded(1000 * p.seed + 901, per_class, &light, "d"));
        // A glossy black mirroring what is around it: twice as many, as a reflection varies
        // in hue, saturation and level (with 50, one of five seeds left a black cap out).
        objects.extend(camera_glossy(1000 * p.seed + 902, 2 * per_class, &light, "g"));
    }
    let mut perceptual = learn_perceptual(&objects)?;
    if p.people_colors {
        // A colour some world concept's region already holds keeps the kb's name: people
        // call a near-white "very light pink" and a near-black "dark grey", and those
        // examples would pull the new regions over the world's white and black.
        let world = &perceptual.color;
        objects.extend(people_named_objects(&PEOPLE_TERMS, "n").into_iter().filter(|o| {
            let x = color_coords(&o.object.color);
            !world.concepts.iter().any(|c| c.in_ellipsoid(&x))
        }));
        perceptual = learn_perceptual(&objects)?;
    }
    let motions = world_like_reaches(p.teacher_seeds(), p.reps);
    let actions = ActionSpace::train(&motions, &p.action)?;
    perceptual.save(kb)?;
    actions.save(kb)?;
    let names = |s: &super::ConceptSet| s.names().into_iter().map(String::from).collect();
    Ok(BuildReport {
        version: SCHEMA_VERSION,
        files: vec![
            super::PerceptualSpace::file(kb, super::COLOR).display().to_string(),
            super::PerceptualSpace::file(kb, super::SHAPE).display().to_string(),
            ActionSpace::file(kb).display().to_string(),
        ],
        objects: objects.len(),
        motions: motions.motions.len(),
        colors: names(&perceptual.color),
        shapes: names(&perceptual.shape),
        actions: names(&actions.concepts),
        explained_variance: actions.explained_variance.clone(),
    })
}
