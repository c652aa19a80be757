//! `mimesis query`: can the robot do a task in this scene? Bindings with plans, or why not.
//! `mimesis triggers`: which triggers fire in these scenes, each (trigger, binding) once.

use std::path::PathBuf;

use super::{CliError, CliResult};
use crate::logic::model::Model;
use crate::logic::program::Program;
use crate::logic::query::{Answer, QueryError, Want};
use crate::logic::situation::{Concepts, NoConcepts};
use crate::logic::triggers::{Firing, TriggerMonitor, TriggerWarning};
use crate::logic::AskError;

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
    /// Print the answer as the JSON document of docs/formats.md (stdout carries only it).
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
    let want = match (a.exists, a.limit) {
        (true, _) => Want::Exists,
        (_, Some(n)) => Want::Limit(n),
        _ => Want::All,
    };
    let answer =
        crate::logic::ask(&prog, &sit, concepts.as_ref(), &a.query, want).map_err(|e| match e {
            AskError::Model(e) => CliError::bad_input(format!("{}: {e}", a.scene.display())),
            AskError::Query(QueryError::Syntax(d)) => CliError::bad_input(d),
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

/// Arguments of `mimesis triggers`.
#[derive(Debug, clap::Args)]
pub struct TriggersArgs {
    /// Directory of rule files: every *.rules there is loaded (plus KB/tasks/*.rules); the
    /// triggers are its `when … => task(…).` items.
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// Knowledge-base directory: learned tasks and the concepts anchored predicates mean.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// A scene (scene JSON, observation JSON, or an image with --calib). Repeat it for a
    /// sequence of scenes: each (trigger, binding) fires once, at the first scene where it
    /// holds; later scenes list only new firings.
    #[arg(long, required = true)]
    scene: Vec<PathBuf>,
    /// The camera calibration, when a --scene is an image.
    #[arg(long)]
    calib: Option<PathBuf>,
    /// Print the firings as one JSON document (stdout carries only it).
    #[arg(long)]
    json: bool,
}

/// The `mimesis triggers --json` document.
#[derive(Debug, serde::Serialize)]
pub struct TriggersDoc {
    /// Always 1.
    pub version: u32,
    /// How many triggers the rules define.
    pub triggers: usize,
    /// How many (trigger, binding) fired over all the scenes.
    pub fired: usize,
    /// Each scene in the order given, with its new firings.
    pub scenes: Vec<SceneFirings>,
}

/// One scene's part of the `mimesis triggers --json` document.
#[derive(Debug, serde::Serialize)]
pub struct SceneFirings {
    /// The scene file as given.
    pub scene: String,
    /// The firings new at this scene, in trigger order, best first within a trigger.
    pub firings: Vec<Firing>,
    /// Triggers that cannot fire in this scene, or rest on concepts the kb lacks.
    pub warnings: Vec<TriggerWarning>,
}

/// Runs `mimesis triggers`: exit 0 when something fired, 1 when nothing did, 2 on bad input.
pub fn run_triggers(a: TriggersArgs) -> CliResult {
    let prog = Program::load_dirs(&a.rules, &a.kb)
        .map_err(|e| CliError::bad_input(format!("cannot load the rules\n{e}")))?;
    if prog.triggers().is_empty() {
        return Err(CliError::bad_input(format!(
            "the rules in {} (and {}/tasks) define no trigger; write one as `when red(X), in_zone(X, inbox) => sort_red(X).`",
            a.rules.display(),
            a.kb.display()
        )));
    }
    let concepts = concept_source(&a.kb)?;
    let mut monitor = TriggerMonitor::new();
    let mut scenes = Vec::new();
    for path in &a.scene {
        let sit = crate::imitation::input::load_situation(path, a.calib.as_deref())
            .map_err(CliError::bad_input)?;
        let model = Model::build_for_triggers(&prog, &sit, concepts.as_ref())
            .map_err(|e| CliError::bad_input(format!("{}: {e}", path.display())))?;
        let warnings = model.trigger_warnings();
        for w in &warnings {
            eprintln!(
                "warning: {}: trigger {} ({}): {}",
                path.display(),
                w.trigger,
                w.location,
                w.message
            );
        }
        let firings = monitor.check(&model);
        if !a.json {
            print!("{}", human_firings(&path.display().to_string(), &firings));
        }
        scenes.push(SceneFirings { scene: path.display().to_string(), firings, warnings });
    }
    let fired = monitor.fired().len();
    if a.json {
        let doc = TriggersDoc { version: 1, triggers: prog.triggers().len(), fired, scenes };
        println!("{}", serde_json::to_string_pretty(&doc).unwrap_or_else(|_| "{}".into()));
    }
    Ok(if fired > 0 { 0 } else { 1 })
}

/// One scene's new firings for people.
pub fn human_firings(scene: &str, firings: &[Firing]) -> String {
    let n = firings.len();
    let mut s = format!(
        "{scene}: {}\n",
        if n == 0 {
            "no new firing".to_string()
        } else {
            format!("{n} new firing{}", if n == 1 { "" } else { "s" })
        }
    );
    for f in firings {
        let vars: Vec<String> = f.vars.iter().map(|(k, v)| format!("{k} = {v}")).collect();
        s += &format!(
            "  fire {}  (score {:.3})  by trigger {} [{}]\n",
            f.call(),
            f.score,
            f.trigger,
            f.location
        );
        s += &format!("    {}\n", f.source.split_whitespace().collect::<Vec<_>>().join(" "));
        if !vars.is_empty() {
            s += &format!("    {}\n", vars.join(", "));
        }
        for g in &f.grounding {
            s += &format!(
                "    {}({}) in {} with typicality {:.3}\n",
                g.symbol, g.object, g.domain, g.typicality
            );
        }
    }
    s
}
