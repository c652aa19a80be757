//! The robot's eyes in the simulated world: the world's camera image of the table as the
//! simulated arm left it, perceived again from its pixels (never from the arm's scene
//! directly). What [`mimesis_imitation::Imitator::execute_steps`] looks with after each step.

use crate::render::{Actor, Renderer};
use crate::{Camera, Difficulty, WorldError};
use mimesis_core::scene::{Calibration, Scene, Zone};
use mimesis_perception::{perceive_scene_mat, PerceptionError};

/// Why the eyes could not see the table.
#[derive(Debug, thiserror::Error)]
pub enum EyesError {
    /// The world could not render the camera's view.
    #[error("rendering the camera's view: {0}")]
    Render(WorldError),
    /// Perception failed on the rendered image.
    #[error("perceiving the camera's view: {0}")]
    Perceive(PerceptionError),
}

/// Renders the world camera's view of a scene and perceives it.
pub struct SimEyes {
    renderer: Renderer,
    calibration: Calibration,
    frame: usize,
    /// Warnings perception gave, in order, each prefixed with the look's number.
    pub warnings: Vec<String>,
}

impl SimEyes {
    /// Eyes on the world's standard camera at normal difficulty (sensor noise, lighting
    /// gradient); `zones` are the table's zones (the calibration carries them, as the setup's).
    pub fn new(zones: Vec<Zone>, seed: u64) -> Result<SimEyes, WorldError> {
        let camera = Camera::standard();
        let mut renderer = Renderer::new(&camera, Difficulty::Normal, seed)?;
        renderer.set_zones(&zones)?;
        let mut calibration = camera.calibration();
        calibration.zones = zones;
        Ok(SimEyes { renderer, calibration, frame: 0, warnings: Vec::new() })
    }

    /// The scene as the camera sees it: `truth`'s objects rendered on the table with its
    /// zones taped (the arm withdrawn out of view, as it is after a pick-and-place) and
    /// perceived from the image; objects get perception's `ps` ids, zones come from the
    /// calibration.
    pub fn look(&mut self, truth: &Scene) -> Result<Scene, EyesError> {
        let img = self
            .renderer
            .render(self.frame, &truth.objects, &Actor::None)
            .map_err(EyesError::Render)?;
        self.frame += 1;
        let (seen, warnings) =
            perceive_scene_mat(&img, &self.calibration).map_err(EyesError::Perceive)?;
        let n = self.frame;
        self.warnings.extend(warnings.into_iter().map(|w| format!("look {n}: {w}")));
        Ok(seen)
    }
}
