//! The house of imitation mode: [`Imitator`] holds what it needs — the rules and learned
//! tasks, the concepts, the Action Space, the robot — and its tunables; planning
//! ([`crate::search`]), the pick-and-places ([`crate::pick_place`]), composite steps
//! ([`crate::composite`]) and execution ([`crate::execute`]) are its methods, one file each.

use std::path::{Path, PathBuf};

use mimesis_concepts::{ActionSpace, ConceptError, Knowledge};
use mimesis_logic::load::LoadError;
use mimesis_logic::model::ModelError;
use mimesis_logic::program::Program;
use mimesis_logic::query::QueryError;
use mimesis_logic::situation::{Concepts, NoConcepts};
use mimesis_motor::{load_arm, ArmModel, LoadArmError, SamplingParams};

/// Tunables of imitation mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImitationParams {
    /// How the motor samples and times the plan (heights, speeds, control rate).
    pub sampling: SamplingParams,
    /// Largest distance (metres) between where FK predicts the object ends and its target.
    pub placement_tolerance: f64,
    /// Largest orientation difference (radians, modulo the half turn) between the FK
    /// prediction and the target.
    pub yaw_tolerance: f64,
}

impl Default for ImitationParams {
    /// 1 mm and 0.1°: FK and the plan agree far better than that when the plan is sound.
    fn default() -> Self {
        ImitationParams {
            sampling: SamplingParams::default(),
            placement_tolerance: 1e-3,
            yaw_tolerance: 0.1f64.to_radians(),
        }
    }
}

/// What keeps imitation from starting: bad input, named.
#[derive(Debug, thiserror::Error)]
pub enum ImitationError {
    /// The rules could not be loaded.
    #[error("cannot load the rules\n{0}")]
    Rules(#[from] LoadError),
    /// The kb's concepts or Action Space could not be read.
    #[error("knowledge base: {0}")]
    Concepts(#[from] ConceptError),
    /// The kb has no Action Space to generate motions from.
    #[error("{} is missing: imitation generates its motions from the Action Space (build a kb with `mimesis kb build`)", path.display())]
    NoActionSpace {
        /// The file looked for.
        path: PathBuf,
    },
    /// The robot could not be found, read or placed at the table.
    #[error("{0}")]
    Robot(#[from] LoadArmError),
    /// The query could not be asked (unknown task, wrong arity, concepts missing).
    #[error("{0}")]
    Query(#[from] QueryError),
    /// No task of this name (before any query is built).
    #[error("unknown task `{name}`; known tasks: {}", if known.is_empty() { "none".to_string() } else { known.join(", ") })]
    UnknownTask {
        /// The name asked for.
        name: String,
        /// The tasks the rules define.
        known: Vec<String>,
    },
    /// The scene is unusable for the logic (e.g. duplicate ids), or its evaluation passed
    /// the program's bounds ([`ModelError::Limit`], [`ModelError::Memory`]).
    #[error("{}", scene_error_text(.0))]
    Scene(#[from] ModelError),
}

/// A model error as people read it: the scene's faults say they are the scene's; a bound
/// passed is the evaluation's, whatever the scene.
fn scene_error_text(e: &ModelError) -> String {
    match e {
        ModelError::Limit { .. } | ModelError::Memory { .. } => e.to_string(),
        _ => format!("scene: {e}"),
    }
}

/// Everything imitation mode needs: the rules, the concepts, the Action Space, the robot.
pub struct Imitator {
    /// The rules and learned tasks.
    pub program: Program,
    /// The colour and shape concepts (and the Action Space), when the kb has them.
    pub knowledge: Option<Knowledge>,
    /// The Action Space motions are generated from.
    pub actions: ActionSpace,
    /// The arm: the DH PUMA or a URDF chain placed at the table.
    pub robot: ArmModel,
    /// Tunables.
    pub params: ImitationParams,
}

impl Imitator {
    /// Loads `RULES/*.rules` and `KB/tasks/*.rules`, the concepts of `KB/concepts/`, the
    /// Action Space `KB/actions.json` (required) and the robot `KB/robots/puma560.json` (the
    /// built-in PUMA 560 when absent); [`Imitator::load_with_arm`] takes another arm.
    pub fn load(rules: &Path, kb: &Path) -> Result<Imitator, ImitationError> {
        let program = Program::load_dirs(rules, kb)?;
        let knowledge =
            if kb.join("concepts").exists() { Some(Knowledge::load(kb)?) } else { None };
        let actions = match knowledge.as_ref().and_then(|k| k.actions.clone()) {
            Some(a) => a,
            None => {
                let path = ActionSpace::file(kb);
                if !path.exists() {
                    return Err(ImitationError::NoActionSpace { path });
                }
                ActionSpace::load(kb)?
            }
        };
        let robot = load_arm(None, kb, None, None, None)?;
        Ok(Imitator { program, knowledge, actions, robot, params: ImitationParams::default() })
    }

    /// [`Imitator::load`] with another arm (see [`mimesis_motor::load_arm`]).
    pub fn load_with_arm(
        rules: &Path,
        kb: &Path,
        robot: ArmModel,
    ) -> Result<Imitator, ImitationError> {
        Ok(Imitator { robot, ..Imitator::load(rules, kb)? })
    }

    pub(crate) fn concepts(&self) -> &dyn Concepts {
        match &self.knowledge {
            Some(k) => k,
            None => &NoConcepts,
        }
    }

    /// The task's parameters, or the unknown-task error listing the known tasks.
    pub fn task_params(&self, task: &str) -> Result<Vec<String>, ImitationError> {
        self.program.task(task).map(|t| t.params().to_vec()).ok_or_else(|| {
            ImitationError::UnknownTask {
                name: task.to_string(),
                known: self.program.task_names().iter().map(|s| s.to_string()).collect(),
            }
        })
    }
}
