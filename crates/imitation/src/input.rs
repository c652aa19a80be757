//! Where a scene comes from: a scene JSON, an observation JSON (its last key-frame's objects,
//! and its simple motions for the action-domain predicates), or an image of the table with
//! its calibration (perceived, objects only).

use std::path::{Path, PathBuf};

use mimesis_core::json::JsonError;
use mimesis_core::scene::{Scene, SceneError};
use mimesis_logic::situation::{MotionPoint, Situation};
use mimesis_perception::Observation;

/// Why a scene could not be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// A scene JSON that is wrong.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An observation JSON that is wrong.
    #[error("not an observation: {0}")]
    Observation(JsonError),
    /// An observation with no key-frame objects.
    #[error("{0}: the observation has no objects at any key-frame")]
    EmptyObservation(PathBuf),
    /// An image given without its calibration.
    #[error("{0}: an image is a scene only with its calibration (--calib CALIB)")]
    NeedsCalibration(PathBuf),
    /// The calibration is unusable.
    #[error(transparent)]
    Calibration(#[from] mimesis_core::scene::CalibrationError),
    /// Perception failed on the image.
    #[cfg(feature = "vision")]
    #[error(transparent)]
    Perception(#[from] mimesis_perception::PerceptionError),
    /// Images need the `vision` feature.
    #[cfg(not(feature = "vision"))]
    #[error("{0}: reading images needs the `vision` feature (OpenCV)")]
    NoVision(PathBuf),
    /// Unreadable file.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

fn is_image(p: &Path) -> bool {
    let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    matches!(ext.as_str(), "png" | "jpg" | "jpeg" | "bmp" | "tif" | "tiff")
}

/// The simple motions of an observation as the logic's motions (`m1`, `m2`, … in order).
pub fn motions_of(obs: &Observation) -> Vec<MotionPoint> {
    obs.motions
        .iter()
        .enumerate()
        .map(|(i, m)| MotionPoint {
            id: format!("m{}", i + 1),
            from: m.from as u32,
            to: m.to as u32,
            samples: obs.motion_trajectory(m),
            label: m.primitive.clone().zip(m.typicality),
        })
        .collect()
}

/// Reads a situation from `path`: an image (with `calib`), an observation JSON or a scene
/// JSON, told apart by extension and by the `objects_at_keyframes` key.
pub fn load_situation(path: &Path, calib: Option<&Path>) -> Result<Situation, InputError> {
    if is_image(path) {
        let Some(c) = calib else { return Err(InputError::NeedsCalibration(path.to_path_buf())) };
        let calibration = mimesis_core::scene::Calibration::load(c)?;
        #[cfg(feature = "vision")]
        {
            let scene = mimesis_perception::perceive_scene(path, &calibration)?;
            return Ok(Situation { scene, motions: Vec::new() });
        }
        #[cfg(not(feature = "vision"))]
        {
            let _ = calibration;
            return Err(InputError::NoVision(path.to_path_buf()));
        }
    }
    let text = std::fs::read_to_string(path)
        .map_err(|source| InputError::Io { path: path.to_path_buf(), source })?;
    situation_from_json(&text, path)
}

/// Reads a situation from JSON text: an observation (told by its `objects_at_keyframes` key)
/// or a scene; `path` only names the source in errors.
pub fn situation_from_json(text: &str, path: &Path) -> Result<Situation, InputError> {
    let is_observation = serde_json::from_str::<serde_json::Value>(text)
        .ok()
        .and_then(|v| v.get("objects_at_keyframes").map(|_| ()))
        .is_some();
    if !is_observation {
        let scene = Scene::from_json_str(text, path)?;
        return Ok(Situation { scene, motions: Vec::new() });
    }
    let obs: Observation =
        mimesis_core::json::from_str(text, path).map_err(InputError::Observation)?;
    let last = obs
        .objects_at_keyframes
        .iter()
        .rev()
        .find(|k| !k.objects.is_empty())
        .ok_or_else(|| InputError::EmptyObservation(path.to_path_buf()))?;
    let mut scene = Scene { objects: last.objects.clone(), ..Default::default() };
    scene.validate(path, mimesis_core::scene::Strictness::Fields)?;
    scene.clamp_colors();
    Ok(Situation { scene, motions: motions_of(&obs) })
}
