//! Asking a query the way every front end does (`mimesis query`, the studio): refuse a task
//! resting on concepts the knowledge base lacks (pointing at the declaration), derive only
//! what the asked task (or relation) rests on, then answer.

use super::diag::Diagnostics;
use super::model::{Model, ModelError};
use super::program::Program;
use super::proof::Explained;
use super::query::{Answer, QueryError, Want};
use super::relation::RelationAnswer;
use super::situation::{Concepts, Situation};

/// Why a query could not be answered.
#[derive(Debug, thiserror::Error)]
pub enum AskError {
    /// The asked task (or relation) rests on anchored predicates whose concepts the kb lacks.
    #[error("{} `{task}` rests on concepts the kb lacks\n{diagnostics}", if *relation { "relation" } else { "task" })]
    MissingConcepts {
        /// The task or relation.
        task: String,
        /// Whether it is a relation (else a task).
        relation: bool,
        /// One diagnostic per missing concept, at its declaration.
        diagnostics: Diagnostics,
    },
    /// The situation could not be turned into facts.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The query itself is bad (syntax, unknown task, arity).
    #[error(transparent)]
    Query(#[from] QueryError),
    /// Neither a task nor a relation of that name ([`ask_any`]).
    #[error("unknown task `{name}` (and no relation of that name){}; known tasks: {}", suggestion.as_ref().map(|s| format!("; did you mean `{s}`?")).unwrap_or_default(), if tasks.is_empty() { "none".to_string() } else { tasks.join(", ") })]
    Unknown {
        /// The name asked for.
        name: String,
        /// The closest task or relation name.
        suggestion: Option<String>,
        /// The tasks the rules define, sorted.
        tasks: Vec<String>,
    },
}

/// What [`ask_any`] answered: a task's bindings and plans, or a relation's tuples.
#[derive(Debug, Clone, PartialEq)]
pub enum Answered {
    /// The query named a task.
    Task(Answer),
    /// The query named a relation (input, derived or built-in).
    Relation(RelationAnswer),
}

/// The task name of a query text: what comes before its `(`, trimmed.
pub fn task_of(query: &str) -> &str {
    query.split('(').next().unwrap_or("").trim()
}

/// Answers `query` (e.g. `place_next_to(A, B)`) in `situation`.
pub fn ask(
    prog: &Program,
    situation: &Situation,
    concepts: &dyn Concepts,
    query: &str,
    want: Want,
) -> Result<Answer, AskError> {
    let task = task_of(query);
    if let Some(t) = prog.task(task) {
        let deps = prog.task_dependencies(t);
        prog.check_concepts(concepts, Some(&deps)).map_err(|diagnostics| {
            AskError::MissingConcepts { task: task.to_string(), relation: false, diagnostics }
        })?;
    }
    let mut model = Model::build_for(prog, situation, concepts, Some(&[task]))?;
    Ok(model.query(query, want)?)
}

/// Answers `query`, a task (`place_next_to(A, B)`, as [`ask`]) or any relation (`path(a, B)`:
/// every matching tuple; `want` is for tasks). A task of the name wins over a relation; a
/// relation resting on concepts the kb lacks is refused as a task is.
pub fn ask_any(
    prog: &Program,
    situation: &Situation,
    concepts: &dyn Concepts,
    query: &str,
    want: Want,
) -> Result<Answered, AskError> {
    let atom = super::parse::parse_query(query).map_err(QueryError::Syntax)?;
    let name = atom.name.as_str();
    if prog.task(name).is_some() {
        return ask(prog, situation, concepts, query, want).map(Answered::Task);
    }
    let Some(pid) = prog.pred_id(name) else {
        let names = prog.preds_iter().map(|p| p.name()).chain(prog.task_names());
        return Err(AskError::Unknown {
            name: name.to_string(),
            suggestion: super::diag::did_you_mean(name, names),
            tasks: prog.task_names().into_iter().map(str::to_string).collect(),
        });
    };
    let deps = prog.relation_dependencies(pid);
    prog.check_concepts(concepts, Some(&deps)).map_err(|diagnostics| {
        AskError::MissingConcepts { task: name.to_string(), relation: true, diagnostics }
    })?;
    let mut model =
        Model::build_needed_preds(prog, situation, concepts, deps.into_iter().collect())?;
    Ok(Answered::Relation(model.query_relation(query)?))
}

/// Explains `query`, a task (`place_next_to(o1, B)`) or any relation (`path(a, B)`), in
/// `situation`: the proof of its best answer, or why a task cannot be done. Like [`ask`], it
/// refuses a query resting on concepts the knowledge base lacks and derives only what the query
/// rests on.
pub fn explain(
    prog: &Program,
    situation: &Situation,
    concepts: &dyn Concepts,
    query: &str,
) -> Result<Explained, AskError> {
    let name = task_of(query);
    let deps: Vec<u32> = if let Some(t) = prog.task(name) {
        prog.task_dependencies(t).into_iter().collect()
    } else if let Some(p) = prog.pred_id(name) {
        prog.relation_dependencies(p).into_iter().collect()
    } else {
        Vec::new()
    };
    let relation = prog.task(name).is_none();
    prog.check_concepts(concepts, Some(&deps)).map_err(|diagnostics| {
        AskError::MissingConcepts { task: name.to_string(), relation, diagnostics }
    })?;
    let mut model =
        Model::build_needed_preds(prog, situation, concepts, deps.iter().copied().collect())?;
    Ok(model.explain_query(query)?)
}
