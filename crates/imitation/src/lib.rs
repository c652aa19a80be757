//! The system at work (paper §4): observation mode and imitation mode, end to end.
//!
//! Observation mode turns a demonstration into a [`LearnedTask`] — roles anchored in the
//! conceptual spaces and a plan of primitive actions — written as readable DSL text to
//! `kb/tasks/NAME.rules`. Imitation mode matches a task to a new scene through the logic and
//! checks the plan before anything moves ([`search`]: the motions generated from the Action
//! Space, [`generate`]; each pick-and-place down to joints, [`pick_place`]), then drives an
//! arm and judges the result ([`execute`]): an [`Outcome`], or why it cannot ([`reason`]).

pub mod composite;
pub mod execute;
pub mod generate;
pub mod geometry;
pub mod imitator;
pub mod input;
pub mod learn;
pub mod observe;
pub mod outcome;
pub mod pick_place;
pub mod placements;
pub mod plan;
pub mod reason;
pub mod search;
pub mod segment;
pub mod task;
pub mod trajectory;
pub mod unmatched;
pub mod vars;
pub mod widen;

pub use imitator::{ImitationError, ImitationParams, Imitator};
pub use outcome::{Outcome, Run};
pub use reason::{Cannot, LookError, Reason};
pub use search::{Decision, ImitationPlan};
pub use task::{Destination, LearnedRole, LearnedTask, PickPlace, TaskError, TaskStore};
