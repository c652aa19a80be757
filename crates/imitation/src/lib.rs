//! The system at work (paper §4): observation mode and imitation mode, end to end.
//!
//! Observation mode turns a demonstration into a [`LearnedTask`] — roles anchored in the
//! conceptual spaces and a plan of primitive actions — written as readable DSL text to
//! `kb/tasks/NAME.rules`. Imitation mode ([`execute`]) matches a task to a new scene through
//! the logic, generates the motions from the Action Space ([`generate`]), checks the plan
//! before anything moves and drives an arm.

pub mod execute;
pub mod generate;
pub mod geometry;
pub mod input;
pub mod learn;
pub mod observe;
pub mod plan;
pub mod segment;
pub mod steps;
pub mod task;
pub mod widen;

pub use execute::{Decision, ImitationError, ImitationParams, ImitationPlan, Imitator, Outcome};
pub use task::{LearnedTask, Placement, Role, Step, TaskError, TaskStore};
