//! Linguistic Area (paper §2.3): the task-rule DSL, its crepe engine, anchoring, explanations
//! and grounding.

pub mod ast;
pub mod builtin;
pub mod concepts;
pub mod diag;
pub mod knowledge;
pub mod meta;
pub mod model;
pub mod parse;
pub mod plan;
pub mod program;
pub mod query;
pub mod reference;
pub mod regions;
pub mod topdown;
pub mod triggers;
pub mod value;
