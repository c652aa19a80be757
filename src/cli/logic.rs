//! `mimesis query`: can the robot do a task in this scene? Bindings with plans, or why not;
//! or the tuples of any relation. `mimesis run`: a Datalog program's `.output` relations.
//! `mimesis triggers`: which triggers fire in these scenes, each (trigger, binding) once.

use std::path::PathBuf;

use super::{CliError, CliResult};
use crate::logic::model::Model;
use crate::logic::program::Program;
use crate::logic::query::{Answer, QueryError, Want};
use crate::logic::situation::{Concepts, NoConcepts, Situation};
use crate::logic::triggers::{Firing, TriggerMonitor, TriggerWarning};
use crate::logic::{Answered, AskError, RelationAnswer};

/// What `query` and `explain` read: the rules, the kb, the facts and the scene.
#[derive(Debug, clap::Args)]
pub struct AskInput {
    /// Directory of rule files: every *.rules (and *.dl, Soufflé's syntax) there is loaded (plus KB/tasks/*.rules).
    #[arg(long, default_value = "rules")]
    rules: PathBuf,
    /// Knowledge-base directory: learned tasks (tasks/*.rules) and the concepts anchored
    /// predicates mean.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// The scene: a scene JSON, an observation JSON (its last key-frame's objects and its
    /// motions), or an image of the table with --calib. Without it: no objects, no motions.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Directory of the `.input` relations' facts files (NAME.facts, tab-separated, or
    /// NAME.csv with a header); default: the rules directory.
    #[arg(long, value_name = "DIR")]
    facts: Option<PathBuf>,
    /// The camera calibration, when --scene is an image.
    #[arg(long)]
    calib: Option<PathBuf>,
    /// The most objects the scene may hold (more is bad input: the spatial relations grow
    /// with the square of the count).
    #[arg(long, value_name = "N", default_value_t = super::DEFAULT_MAX_OBJECTS)]
    max_objects: usize,
    #[command(flatten)]
    bounds: EvalBounds,
}

/// The bounds of one evaluation of the rules, shared by every command that evaluates them.
#[derive(Debug, clap::Args)]
pub struct EvalBounds {
    /// The most derivations (complete bindings of a rule's body) the rules may find: more is
    /// bad input, the evaluation stops there (about 300 bytes of memory each).
    #[arg(long, value_name = "N", default_value_t = crate::logic::program::DEFAULT_MAX_DERIVATIONS)]
    max_derivations: usize,
    /// The most heap, in MiB, the command may hold while the rules are evaluated: more is bad
    /// input, the evaluation stops there.
    #[arg(long, value_name = "MIB", default_value_t = DEFAULT_MAX_MEMORY_MIB)]
    max_memory: usize,
}

impl EvalBounds {
    /// Sets both bounds on the program.
    pub fn apply(&self, prog: &mut Program) {
        prog.set_max_derivations(self.max_derivations);
        prog.set_max_memory(self.max_memory.saturating_mul(1 << 20));
    }
}

/// The loaded [`AskInput`]: the program with its facts, the situation, its name for messages
/// and the concepts.
pub struct Asked {
    /// The program, its `.input` facts read.
    pub prog: Program,
    /// The scene (no objects without --scene).
    pub sit: Situation,
    /// The scene's path, or `(no scene)`, for messages.
    pub scene_name: String,
    /// The kb's concepts.
    pub concepts: Box<dyn Concepts>,
}

impl AskInput {
    /// Loads the rules (and their facts files), the scene and the kb's concepts.
    pub fn load(&self) -> Result<Asked, CliError> {
        let mut prog = Program::load_dirs(&self.rules, &self.kb)
            .map_err(|e| CliError::bad_input(format!("cannot load the rules\n{e}")))?;
        load_facts(&mut prog, self.facts.as_deref().unwrap_or(&self.rules))?;
        self.bounds.apply(&mut prog);
        let sit = match &self.scene {
            Some(scene) => crate::imitation::input::load_situation(scene, self.calib.as_deref())
                .map_err(CliError::bad_input)?,
            None => Situation::default(),
        };
        if let Some(scene) = &self.scene {
            super::check_scene_size(scene, sit.scene.objects.len(), self.max_objects)?;
        }
        let scene_name =
            self.scene.as_ref().map_or("(no scene)".to_string(), |s| s.display().to_string());
        let concepts = concept_source(&self.kb)?;
        Ok(Asked { prog, sit, scene_name, concepts })
    }
}

/// Arguments of `mimesis query`.
#[derive(Debug, clap::Args)]
pub struct QueryArgs {
    /// The query: a task with variables (or constants fixing a parameter), e.g.
    /// 'place_next_to(A, B)' or 'place_next_to(o3, B)'; or any relation (derived, .input,
    /// anchored or built-in), e.g. 'path(a, B)'.
    query: String,
    #[command(flatten)]
    input: AskInput,
    /// Print the answer as the JSON document of docs/formats.md (stdout carries only it).
    #[arg(long)]
    json: bool,
    /// Only the N best bindings (found without enumerating the others).
    #[arg(long, value_name = "N", conflicts_with = "exists")]
    limit: Option<usize>,
    /// Only whether the task can be done: stops at the first binding.
    #[arg(long)]
    exists: bool,
    /// The most bindings answered without --limit: more is bad input, and nothing is printed
    /// (ask for the best with --limit K, or raise this).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_BINDINGS)]
    max_bindings: usize,
}

/// The default of `--max-memory`, in MiB (the engine's default bound).
pub const DEFAULT_MAX_MEMORY_MIB: usize = crate::memory::DEFAULT_MAX_MEMORY >> 20;

/// The default of `query --max-bindings`: far more than a person reads, small enough that the
/// answer's JSON stays a few megabytes.
pub const DEFAULT_MAX_BINDINGS: usize = 10_000;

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

/// A model that could not be built: an arithmetic fault names its own place in the rules; a
/// scene fault is prefixed with the scene.
pub fn model_error(scene_name: &str, e: crate::logic::ModelError) -> CliError {
    match e {
        crate::logic::ModelError::Arithmetic { .. } => CliError::bad_input(e),
        crate::logic::ModelError::Limit { limit } => CliError::bad_input(format!(
            "the rules derive more than {limit} facts and derivations (the limit of --max-derivations): raise it with --max-derivations N"
        )),
        crate::logic::ModelError::Memory { limit } => CliError::bad_input(format!(
            "the evaluation used more than {} MiB of memory (the limit of --max-memory): raise it with --max-memory MIB",
            limit >> 20
        )),
        other => CliError::bad_input(format!("{scene_name}: {other}")),
    }
}

/// A query that does not parse: the query, then its diagnostics.
pub fn bad_query(query: &str, d: crate::logic::Diagnostics) -> CliError {
    CliError::bad_input(format!("bad query `{query}`\n{d}"))
}

/// Reads the `.input` relations' facts files from `dir` into the program (nothing to do for
/// a program without `.input`).
pub fn load_facts(prog: &mut Program, dir: &std::path::Path) -> Result<(), CliError> {
    if prog.preds_iter().any(|p| p.is_input()) {
        prog.load_facts(dir).map_err(CliError::bad_input)?;
    }
    Ok(())
}

/// Runs `mimesis query`: a task's bindings and plans, or a relation's tuples.
pub fn run(a: QueryArgs) -> CliResult {
    let Asked { prog, sit, scene_name, concepts } = a.input.load()?;
    let want = match (a.exists, a.limit) {
        (true, _) => Want::Exists,
        (_, Some(n)) => Want::Limit(n),
        _ => Want::All,
    };
    let answered = crate::logic::ask_any(&prog, &sit, concepts.as_ref(), &a.query, want).map_err(
        |e| match e {
            AskError::Model(e) | AskError::Query(QueryError::Arithmetic(e)) => {
                model_error(&scene_name, e)
            }
            AskError::Query(QueryError::Syntax(d)) => bad_query(&a.query, d),
            other => CliError::bad_input(other),
        },
    )?;
    match answered {
        Answered::Task(answer) => print_task(&a, &answer),
        Answered::Relation(answer) => print_relation(&a, &answer),
    }
}

/// Prints a task's answer; exit 0 when it can be done, 1 when not.
fn print_task(a: &QueryArgs, answer: &Answer) -> CliResult {
    if a.limit.is_none() && !a.exists && answer.bindings.len() > a.max_bindings {
        return Err(CliError::bad_input(format!(
            "`{}` has more than {} bindings (the limit of --max-bindings): ask for the best with --limit K, or raise --max-bindings N",
            a.query, a.max_bindings
        )));
    }
    for w in &answer.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        println!("{}", answer.to_json());
    } else {
        print!("{}", human(&a.query, answer));
    }
    Ok(if answer.can_do { 0 } else { 1 })
}

/// Prints a relation's tuples; exit 0 when some holds, 1 when none.
fn print_relation(a: &QueryArgs, answer: &RelationAnswer) -> CliResult {
    if a.json {
        println!("{}", answer.to_json());
    } else {
        let n = answer.bindings.len();
        println!("{}: {n} tuple{}", answer.query, if n == 1 { "" } else { "s" });
        for b in &answer.bindings {
            let vars: Vec<String> = b.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            println!("  {}", if vars.is_empty() { "holds".to_string() } else { vars.join(", ") });
        }
    }
    Ok(if answer.holds() { 0 } else { 1 })
}

/// Arguments of `mimesis run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The program: a rule file (or a directory of them) with `.decl`, `.input` and `.output`;
    /// a `*.dl` file is read in Soufflé's syntax (lower-case variables, quoted symbols), and
    /// each `.printsize` relation's size is printed as NAME<TAB>N.
    program: PathBuf,
    /// Directory of the `.input` relations' facts files (NAME.facts, tab-separated, or
    /// NAME.csv with a header); default: the program's directory.
    #[arg(long, short = 'F', value_name = "DIR")]
    facts: Option<PathBuf>,
    /// Directory the `.output` relations are written to, as NAME.facts (tab-separated,
    /// sorted); created if missing.
    #[arg(long, short = 'D', value_name = "DIR", default_value = ".")]
    output: PathBuf,
    #[command(flatten)]
    bounds: BatchBounds,
}

/// The bounds of a batch evaluation (`mimesis run`): a Datalog program over files is meant to
/// use the machine, so by default only the memory bounds it, at half the machine's memory.
#[derive(Debug, clap::Args)]
pub struct BatchBounds {
    /// The most derivations (complete bindings of a rule's body) the rules may find: more is
    /// bad input, the evaluation stops there. Default: no bound (the memory bound stops an
    /// endless recursion).
    #[arg(long, value_name = "N")]
    max_derivations: Option<usize>,
    /// The most heap, in MiB, the command may hold while the rules are evaluated: more is bad
    /// input, the evaluation stops there. Default: half the machine's memory (MemTotal of
    /// /proc/meminfo; 4096 MiB where it cannot be read).
    #[arg(long, value_name = "MIB")]
    max_memory: Option<usize>,
}

impl BatchBounds {
    /// Sets both bounds on the program.
    pub fn apply(&self, prog: &mut Program) {
        prog.set_batch_bounds();
        if let Some(n) = self.max_derivations {
            prog.set_max_derivations(n);
        }
        if let Some(m) = self.max_memory {
            prog.set_max_memory(m.saturating_mul(1 << 20));
        }
    }
}

/// Runs `mimesis run`: evaluates the program (no scene) and writes its `.output` relations.
pub fn run_program(a: RunArgs) -> CliResult {
    let files = if a.program.is_dir() {
        crate::logic::load::rule_files(&a.program).map_err(CliError::bad_input)?
    } else {
        vec![a.program.clone()]
    };
    let mut prog = Program::load_files(&files)
        .map_err(|e| CliError::bad_input(format!("cannot load the rules\n{e}")))?;
    let default_dir = if a.program.is_dir() {
        a.program.clone()
    } else {
        a.program.parent().map(std::path::Path::to_path_buf).unwrap_or_default()
    };
    let facts_dir = a.facts.clone().unwrap_or(default_dir);
    let facts_dir = if facts_dir.as_os_str().is_empty() { PathBuf::from(".") } else { facts_dir };
    load_facts(&mut prog, &facts_dir)?;
    a.bounds.apply(&mut prog);
    // `run` writes relations only: no proof will read the derivations.
    prog.set_keep_derivations(false);
    let outputs = prog.output_relations();
    let sized = prog.printsize_relations();
    let model = Model::build(&prog, &Situation::default(), &NoConcepts)
        .map_err(|e| model_error(&a.program.display().to_string(), e))?;
    std::fs::create_dir_all(&a.output)
        .map_err(|e| CliError::bad_input(format!("cannot create {}: {e}", a.output.display())))?;
    for p in outputs {
        let name = prog.pred(p).map_or("?", |p| p.name()).to_string();
        let target = prog.output_target(p);
        let text = model.relation_text(p, target.delimiter);
        let count = text.lines().count();
        let Some(file) = target.file else {
            // Soufflé's `IO=stdout`: the relation between rules, its header line if asked.
            let header = target.header.map(|h| format!("{h}\n")).unwrap_or_default();
            print!("---------------\n{name}\n{header}===============\n{text}===============\n");
            continue;
        };
        let text = match target.header {
            Some(h) => format!("{h}\n{text}"),
            None => text,
        };
        let path = a.output.join(file);
        crate::kb::write_atomic(&path, text.as_bytes())
            .map_err(|e| CliError::bad_input(format!("cannot write {}: {e}", path.display())))?;
        eprintln!(
            "{name}: {count} tuple{} -> {}",
            if count == 1 { "" } else { "s" },
            path.display()
        );
    }
    // Soufflé's `.printsize` output: the relation's name and size, tab-separated.
    for p in sized {
        println!("{}\t{}", prog.pred(p).map_or("?", |p| p.name()), model.relation_len(p));
    }
    Ok(0)
}

/// The answer for people.
pub fn human(query: &str, a: &Answer) -> String {
    let mut s = String::new();
    if a.can_do {
        let n = a.bindings.len();
        s += &format!("{query}: can do ({n} binding{})\n", if n == 1 { "" } else { "s" });
        for b in &a.bindings {
            s += &format!(
                "  {}  (score {:.3})\n    plan: {}\n",
                vars_text(&b.vars),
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
                s += &grounding_text(g);
            }
        }
    } else {
        s += &format!("{query}: cannot do it here; it needs a demonstration\n");
        if let Some(e) = &a.explanation {
            s += &human_explanation(e);
        }
    }
    s
}

/// A binding's variables for people: `A = o1, B = o2`.
fn vars_text(vars: &[(String, String)]) -> String {
    let vars: Vec<String> = vars.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    vars.join(", ")
}

/// One anchored fact a binding rests on, for people, as a line of its own.
fn grounding_text(g: &crate::logic::AnchoredFact) -> String {
    format!("    {}({}) in {} with typicality {:.3}\n", g.symbol, g.object, g.domain, g.typicality)
}

/// Why a task cannot be done, for people: the literal no binding survives, the near misses.
pub fn human_explanation(e: &crate::logic::Explanation) -> String {
    let mut s = format!(
        "  no binding survives `{}` ({} binding{} satisfy what comes before it)\n",
        e.literal,
        e.survivors,
        if e.survivors == 1 { "" } else { "s" }
    );
    for c in &e.closest {
        s += &format!(
            "  closest: {} (typicality {:.3}) misses {}\n",
            vars_text(&c.vars),
            c.typicality,
            c.missing.join(", ")
        );
    }
    s
}

/// Arguments of `mimesis triggers`.
#[derive(Debug, clap::Args)]
pub struct TriggersArgs {
    /// Directory of rule files: every *.rules (and *.dl, Soufflé's syntax) there is loaded (plus KB/tasks/*.rules); the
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
    #[command(flatten)]
    bounds: EvalBounds,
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
    let mut prog = Program::load_dirs(&a.rules, &a.kb)
        .map_err(|e| CliError::bad_input(format!("cannot load the rules\n{e}")))?;
    if prog.triggers().is_empty() {
        return Err(CliError::bad_input(format!(
            "the rules in {} (and {}/tasks) define no trigger; write one as `when red(X), in_zone(X, inbox) => sort_red(X).`",
            a.rules.display(),
            a.kb.display()
        )));
    }
    a.bounds.apply(&mut prog);
    let concepts = concept_source(&a.kb)?;
    let mut monitor = TriggerMonitor::new();
    let mut scenes = Vec::new();
    for path in &a.scene {
        let sit = crate::imitation::input::load_situation(path, a.calib.as_deref())
            .map_err(CliError::bad_input)?;
        let model = Model::build_for_triggers(&prog, &sit, concepts.as_ref())
            .map_err(|e| model_error(&path.display().to_string(), e))?;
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
        let firings =
            monitor.check(&model).map_err(|e| model_error(&path.display().to_string(), e))?;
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
        s += &format!(
            "  fire {}  (score {:.3})  by trigger {} [{}]\n",
            f.call(),
            f.score,
            f.trigger,
            f.location
        );
        s += &format!("    {}\n", f.source.split_whitespace().collect::<Vec<_>>().join(" "));
        if !f.vars.is_empty() {
            s += &format!("    {}\n", vars_text(&f.vars));
        }
        for g in &f.grounding {
            s += &grounding_text(g);
        }
    }
    s
}
