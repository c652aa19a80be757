//! Subconceptual Area, perception (paper §2.1): calibration, hand tracking, key-frames and
//! superellipse objects from the pixels of a calibrated camera.
//!
//! The pure-math parts build without OpenCV: [`fit`] (robust superellipse fitting), [`edge`] (sub-pixel edges),
//! [`keyframes`] (zero-phase filtering and zero-velocity detection), [`bridge`] (gaps in the
//! hand track), [`moments`], [`identity`] (stable `ps` ids), [`occlusion`] (objects the arm hides), [`seen_in_part`] (objects never seen whole) and the [`observation`] JSON. The
//! pixel work is behind the `vision` feature: [`calibrate`], [`hand`] (with [`sleeve`], the
//! sleeve's colour learned from the video), [`objects`] (with
//! [`background`] and [`photo`], the table learned from a photo without markers, and
//! [`outline`], a mask's outer outlines) and [`observe()`].

pub mod bridge;
pub mod contour;
pub mod edge;
pub mod fit;
pub mod footprint;
pub mod hand_model;
pub mod identity;
pub mod keyframes;
pub mod moments;
pub mod observation;
pub mod occlusion;
pub mod partial;
pub mod plot;
pub mod seen_in_part;

#[cfg(feature = "vision")]
pub mod background;
#[cfg(feature = "vision")]
pub mod bare_arm;
#[cfg(feature = "vision")]
pub mod calibrate;
#[cfg(feature = "vision")]
pub mod chroma;
#[cfg(feature = "vision")]
pub mod colour;
#[cfg(feature = "vision")]
pub mod hand;
#[cfg(feature = "vision")]
pub mod labels;
#[cfg(feature = "vision")]
pub mod objects;
#[cfg(feature = "vision")]
mod observe;
#[cfg(feature = "vision")]
pub mod outline;
#[cfg(feature = "vision")]
pub mod photo;
#[cfg(feature = "vision")]
pub mod sleeve;
#[cfg(feature = "vision")]
pub mod split;
#[cfg(feature = "vision")]
pub mod synth;

pub use fit::{fit_contour, fit_contour_masked, Fit, FitError};
pub use keyframes::{KeyframeParams, Keyframes};
pub use observation::{HandSample, KeyframeObjects, Motion, Observation, Timing};
#[cfg(feature = "vision")]
pub use observe::{
    observe, observe_with, perceive_scene, perceive_scene_mat, perceive_scene_report,
    ObserveOptions, PerceptionError,
};
