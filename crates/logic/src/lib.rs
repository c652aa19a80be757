//! Linguistic Area (paper §2.3): the task-rule DSL, its crepe engine, anchoring, explanations
//! and grounding.
//!
//! Rules are loaded into a [`Program`] (parsed, checked, compiled, stratified); a [`Model`]
//! applies it to one [`Situation`] — the scene's built-in facts, the anchored concepts (from
//! any [`Concepts`]), every derived predicate — and answers queries "can you do task X here?"
//! with ranked [`Binding`]s (plan instantiated, grounded down to the anchored facts), or with
//! an [`Explanation`] when it cannot. Triggers (`when … => task(…).`) fire from a model
//! ([`Model::firings`], [`TriggerMonitor`]).
//!
//! ```
//! use mimesis_core::scene::{Hsv, Pose, Scene, SceneObject, Shape};
//! use mimesis_logic::{EllipsoidConcepts, Model, Program, Situation, Want};
//!
//! let rules = "anchored red/1 in color.\n\
//!              task pick_red(X) :- red(X) => reach(X), grasp(X).\n";
//! let program = Program::from_sources(&[("demo.rules".into(), rules.into())])?;
//! let red = EllipsoidConcepts::default().with("color", "red", &[0.0, 0.85, 0.9], &[20.0, 0.4, 0.4]);
//! // Two objects on the table (metres, table frame): a blue one and a red one.
//! let object = |id: &str, x: f64, hue: f64| SceneObject {
//!     id: id.into(),
//!     shape: Shape { a: 0.04, b: 0.02, m: 4.0 },
//!     pose: Pose { x, y: 0.3, theta: 0.0 },
//!     color: Hsv { h: hue, s: 0.85, v: 0.9 },
//! };
//! let objects = vec![object("o1", 0.3, 220.0), object("o2", 0.6, 5.0)];
//! let situation = Situation { scene: Scene { objects, ..Scene::default() }, motions: Vec::new() };
//!
//! let mut model = Model::build(&program, &situation, &red)?;
//! let answer = model.query("pick_red(X)", Want::All)?;
//! assert!(answer.can_do);
//! assert_eq!(answer.bindings[0].vars, vec![("X".to_string(), "o2".to_string())]);
//! assert_eq!(answer.bindings[0].plan, vec!["reach(o2)", "grasp(o2)"]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Layers
//!
//! Each file uses only files of lower layers (its `use super::…` lines), so the file graph is
//! acyclic:
//!
//! 0. `value`, `ast`, `diag`, `builtin`, `situation`, `answer` — values, syntax trees,
//!    diagnostics, built-ins, the input (scene, concepts) and the output (answers) as data;
//! 1. `ir` (the compiled program's types), `parse`, `near`, `knowledge`, `regions`, `rounds`
//!    (a recursive stratum's facts and their rounds);
//! 2. `bind` (unification), `plan` (strata, join order, safety), `program` (its lookups),
//!    `ground` (where the anchored facts' points come from);
//! 3. `compile_agg` (aggregates' group keys, the safety of a conjunction's tests), `model` (a
//!    scene's facts: `model::scene`; indexes; the scoring fold: `model::fold`; the step
//!    function: `model::step`), `reference` (the naive evaluator), `facts`
//!    (the `.input` relations' files);
//! 4. `compile` (loader state, one rule compiled), `meta` (the crepe meta-interpreter),
//!    `seminaive` (recursive strata, semi-naive), `topdown` (search);
//! 5. `declare` (predicates), `expand` (composites, task calls, plans), `aggregate` (an
//!    aggregate evaluated on a model);
//! 6. `compile_trigger`, `derive` (a model built stratum by stratum), `solve`, `explain`;
//! 7. `load` (files, directories, the whole load), `query`, `triggers`;
//! 8. `relation` (any relation asked);
//! 9. `proof` (a fact's derivation tree);
//! 10. `ask` (a query, a relation or a proof, asked as the CLI asks).

mod aggregate;
pub mod answer;
pub mod ask;
pub mod ast;
mod bind;
pub mod builtin;
mod compile;
mod compile_agg;
mod compile_trigger;
mod declare;
mod derive;
pub mod diag;
mod expand;
mod explain;
pub mod facts;
pub mod ground;
pub mod ir;
pub mod knowledge;
pub mod load;
pub mod meta;
pub mod model;
pub mod near;
pub mod parse;
mod plan;
pub mod program;
pub mod proof;
pub mod query;
pub mod reference;
pub mod regions;
pub mod relation;
mod rounds;
mod seminaive;
pub mod situation;
mod solve;
mod topdown;
pub mod triggers;
pub mod value;

pub use answer::{AnchoredFact, Answer, Binding, Explanation, NearMiss, PrimitiveStep, StepArg};
pub use ask::{ask, ask_any, explain, Answered, AskError};
pub use diag::{DiagKind, Diagnostic, Diagnostics};
pub use facts::{FactsError, OutputTarget};
pub use ground::{ground, GroundError, GroundReport, ScenePoint};
pub use ir::{AnchorDomain, PredKind, Task, Trigger};
pub use load::LoadError;
pub use model::{Model, ModelError};
pub use program::{NameUse, Program};
pub use proof::{Explained, Proof};
pub use query::QueryError;
pub use regions::EllipsoidConcepts;
pub use relation::{RelationAnswer, Value};
pub use situation::{Anchoring, Concepts, MotionPoint, NoConcepts, Situation};
pub use solve::{Solutions, TaskEngine, Want};
pub use triggers::{Firing, TriggerMonitor, TriggerWarning};
