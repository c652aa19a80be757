//! `mimesis query`: can the robot do a task in this scene? Bindings with plans, or why not.

use std::path::PathBuf;

use super::{CliError, CliResult};
use crate::logic::concepts::{Concepts, NoConcepts};
use crate::logic::model::Model;
use crate::logic::program::Program;
use crate::logic::query::{Answer, QueryError, Want};

/// Arguments of `mimesis query`.
#[derive(Debug, clap::Args)]
pub struct QueryArgs {
    /// The query: a task with variables (or constants fixing a parameter), e.g.
    /// 'place_next_to(A, B)' or 'place_next_to(o3, B)'.
    query: String,
    /// Directory of rule files: every *.rules there is loaded (plus KB/tasks/*.rules).
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// Knowledge-base directory: learned tasks (tasks/*.rules) and the concepts anchored
    /// predicates mean.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// The scene: a scene JSON, an observation JSON (its last key-frame's objects and its
    /// motions), or an image of the table with --calib.
    #[arg(long)]
    scene: PathBuf,
    /// The camera calibration, when --scene is an image.
    #[arg(long)]
    calib: Option<PathBuf>,
    /// Print the answer as the JSON document of DESIGN.md §4 (stdout carries only it).
    #[arg(long)]
    json: bool,
    /// Only the N best bindings (found without enumerating the others).
    #[arg(long, value_name = "N", conflicts_with = "exists")]
    limit: Option<usize>,
    /// Only whether the task can be done: stops at the first binding.
    #[arg(long)]
    exists: bool,
}

/// The concept knowledge the CLI anchors with: the conceptual spaces of `KB/concepts/` (and
/// `KB/actions.json`). A kb without concepts knows none, so a task resting on an anchored
/// predicate is refused with "concept X not in kb" (never answered from made-up regions); a
/// corrupt or newer concept file is bad input.
pub fn concept_source(kb: &std::path::Path) -> Result<Box<dyn Concepts>, CliError> {
    if !kb.join("concepts").exists() {
        return Ok(Box::new(NoConcepts));
    }
    let k = crate::concepts::Knowledge::load(kb).map_err(CliError::bad_input)?;
    Ok(Box::new(k))
}

/// Runs `mimesis query`.
pub fn run(a: QueryArgs) -> CliResult {
    let prog = Program::load_dirs(&a.rules, &a.kb)
        .map_err(|e| CliError::bad_input(format!("cannot load the rules\n{e}")))?;
    let sit = crate::imitation::input::load_situation(&a.scene, a.calib.as_deref())
        .map_err(CliError::bad_input)?;
    let concepts = concept_source(&a.kb)?;
    // Derive only what the asked task rests on; refuse it, pointing at the declaration, when
    // it rests on a concept the kb lacks.
    let task = a.query.split('(').next().unwrap_or("").trim().to_string();
    if let Some(t) = prog.task(&task) {
        let deps = prog.task_dependencies(t);
        prog.check_concepts(concepts.as_ref(), Some(&deps)).map_err(|d| {
            CliError::bad_input(format!("task `{task}` rests on concepts the kb lacks\n{d}"))
        })?;
    }
    let mut model = Model::build_for(&prog, &sit, concepts.as_ref(), Some(&[task.as_str()]))
        .map_err(|e| CliError::bad_input(format!("{}: {e}", a.scene.display())))?;
    let want = match (a.exists, a.limit) {
        (true, _) => Want::Exists,
        (_, Some(n)) => Want::Limit(n),
        _ => Want::All,
    };
    let answer = model.query(&a.query, want).map_err(|e| match e {
        QueryError::Syntax(d) => CliError::bad_input(d),
        other => CliError::bad_input(other),
    })?;
    for w in &answer.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        println!("{}", answer.to_json());
    } else {
        print!("{}", human(&a.query, &answer));
    }
    Ok(if answer.can_do { 0 } else { 1 })
}

/// The answer for people.
pub fn human(query: &str, a: &Answer) -> String {
    let mut s = String::new();
    if a.can_do {
        let n = a.bindings.len();
        s += &format!("{query}: can do ({n} binding{})\n", if n == 1 { "" } else { "s" });
        for b in &a.bindings {
            let vars: Vec<String> = b.vars.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            s += &format!(
                "  {}  (score {:.3})\n    plan: {}\n",
                vars.join(", "),
                b.score,
                b.plan.join(", ")
            );
            for c in &b.subtasks {
                s += &format!(
                    "    step{} {}..{} of the plan: {}\n",
                    if c.steps.len() == 1 { "" } else { "s" },
                    c.steps.start + 1,
                    c.steps.end,
                    c.query()
                );
            }
            for g in &b.grounding {
                s += &format!(
                    "    {}({}) in {} with typicality {:.3}\n",
                    g.symbol, g.object, g.domain, g.typicality
                );
            }
        }
    } else {
        s += &format!("{query}: cannot do it here; it needs a demonstration\n");
        if let Some(e) = &a.explanation {
            s += &format!(
                "  no binding survives `{}` ({} binding{} satisfy what comes before it)\n",
                e.literal,
                e.survivors,
                if e.survivors == 1 { "" } else { "s" }
            );
            for c in &e.closest {
                let vars: Vec<String> = c.vars.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                s += &format!(
                    "  closest: {} (typicality {:.3}) misses {}\n",
                    vars.join(", "),
                    c.typicality,
                    c.missing.join(", ")
                );
            }
        }
    }
    s
}
