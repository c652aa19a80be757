//! Loading a program: rule files read from a directory (and the knowledge base's learned
//! tasks), parsed, every predicate, composite action and task declared, then each rule, task
//! and trigger compiled, strata computed and bodies ordered. Every fault is a diagnostic;
//! loading never panics.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rustc_hash::FxHashSet;

use super::ast::{Atom, Dialect, Item, Literal, Span};
use super::builtin::BUILTINS;
use super::compile::{compile_rule, HeadRole, Loader};
use super::compile_trigger::{self, TriggerItem};
use super::declare::{declare_anchored, declare_decls, declare_heads, declare_io, declare_types};
use super::diag::{DiagKind, Diagnostic, Diagnostics, SourceFile};
use super::expand::{compile_plan, declare_composites, declare_tasks, Expander};
use super::ir::{CRule, PredKind, Task, Trigger};
use super::parse::parse_file;
use super::plan::{order_aggregates, order_body, stratify};
use super::program::Program;

/// Why a program could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A file or directory could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The rules have errors (rendered with their source lines).
    #[error("{0}")]
    Rules(Diagnostics),
}

/// Every rule file directly in `dir` (`*.rules`, and `*.dl` in Soufflé's syntax), sorted by
/// name; a missing directory gives none.
pub fn rule_files(dir: &Path) -> Result<Vec<PathBuf>, LoadError> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let rd = std::fs::read_dir(dir)
        .map_err(|source| LoadError::Io { path: dir.to_path_buf(), source })?;
    let mut out = Vec::new();
    for e in rd {
        let e = e.map_err(|source| LoadError::Io { path: dir.to_path_buf(), source })?;
        let p = e.path();
        if p.extension().is_some_and(|x| x == "rules" || x == "dl") && p.is_file() {
            out.push(p);
        }
    }
    out.sort();
    Ok(out)
}

impl Program {
    /// Loads every `*.rules` file of `rules_dir` and of `kb_dir/tasks/` (the learned tasks).
    pub fn load_dirs(rules_dir: &Path, kb_dir: &Path) -> Result<Program, LoadError> {
        if !rules_dir.is_dir() {
            return Err(LoadError::Io {
                path: rules_dir.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "not a directory"),
            });
        }
        let mut files = rule_files(rules_dir)?;
        files.extend(rule_files(&kb_dir.join("tasks"))?);
        Self::load_files(&files)
    }

    /// Loads these rule files.
    pub fn load_files(files: &[PathBuf]) -> Result<Program, LoadError> {
        let mut srcs = Vec::new();
        for p in files {
            let text = std::fs::read_to_string(p)
                .map_err(|source| LoadError::Io { path: p.clone(), source })?;
            srcs.push((p.display().to_string(), text));
        }
        Self::from_sources(&srcs).map_err(LoadError::Rules)
    }

    /// Loads rule texts given as `(name, text)` pairs: parses, resolves, checks (arity,
    /// safety, stratification, plans, caps), orders bodies. Never panics.
    pub fn from_sources(files: &[(String, String)]) -> Result<Program, Diagnostics> {
        let sources: Vec<SourceFile> = files
            .iter()
            .map(|(n, t)| SourceFile { name: Arc::from(n.as_str()), text: Arc::from(t.as_str()) })
            .collect();
        let mut ld = Loader::new(sources.clone());
        let mut items: Vec<(usize, Item)> = Vec::new();
        for (i, (name, text)) in files.iter().enumerate() {
            let (its, ds) = parse_file(text, i, Dialect::of_file(name));
            ld.diags.extend(ds);
            items.extend(its.into_iter().map(|it| (i, it)));
        }
        for (file, it) in &items {
            out_of_range(&mut ld, *file, it);
        }
        for (b, name, arity) in BUILTINS {
            ld.add_pred(name, arity, PredKind::Builtin(b), None);
        }
        let anchored = declare_anchored(&mut ld, &items);
        let types = declare_types(&mut ld, &items);
        declare_decls(&mut ld, &items, &types);
        declare_heads(&mut ld, &items);
        declare_io(&mut ld, &items);
        let composites = declare_composites(&mut ld, &items);
        let task_decls = declare_tasks(&mut ld, &items, &composites);
        let ex = Expander { comps: &composites, tasks: &task_decls };
        let Compiled { mut rules, mut tasks, mut triggers } = compile_items(&mut ld, &items, &ex);
        let strata = match stratify(&mut ld.preds, &mut rules, &ld.aggs) {
            Ok(s) => s,
            Err(ds) => {
                ld.diags.extend(ds);
                Vec::new()
            }
        };
        for r in rules.iter_mut() {
            order_body(r, &ld.preds, &ld.aggs);
        }
        order_aggregates(&mut ld.aggs, &ld.preds);
        // Tasks and triggers run after every stratum, on complete facts.
        for r in
            tasks.iter_mut().map(|t| &mut t.rule).chain(triggers.iter_mut().map(|t| &mut t.rule))
        {
            r.stratum = strata.len();
            order_body(r, &ld.preds, &ld.aggs);
        }
        if !ld.diags.is_empty() {
            return Err(Diagnostics { sources, items: sorted_once(ld.diags) });
        }
        Ok(Program {
            sources,
            preds: ld.preds,
            pred_ids: ld.pred_ids,
            rules,
            strata,
            tasks,
            triggers,
            symbols: ld.symbols,
            anchored,
            actions: composites.keys().cloned().collect(),
            input_facts: Vec::new(),
            wide_input_facts: Vec::new(),
            arith_sites: ld.arith_sites,
            aggs: ld.aggs,
            max_derivations: super::program::DEFAULT_MAX_DERIVATIONS,
            max_memory: mimesis_core::memory::DEFAULT_MAX_MEMORY,
            keep_derivations: true,
        }
        .with_trigger_dependencies())
    }
}

/// Refuses every number literal of the item the engine cannot hold exactly (the parser
/// marks them NaN).
fn out_of_range(ld: &mut Loader, file: usize, it: &Item) {
    let mut terms: Vec<&super::ast::Term> = Vec::new();
    fn of_atom<'a>(a: &'a Atom, out: &mut Vec<&'a super::ast::Term>) {
        out.extend(a.args.iter());
    }
    fn of_body<'a>(b: &'a [Literal], out: &mut Vec<&'a super::ast::Term>) {
        for l in b {
            match l {
                Literal::Pos(a) | Literal::Neg(a, _) => of_atom(a, out),
                Literal::Cmp(x, _, y, _) => out.extend([x, y]),
                Literal::Arith { dst, a, b, .. } => out.extend([dst, a, b]),
                Literal::Agg { dst, target, body, .. } => {
                    out.push(dst);
                    out.extend(target);
                    of_body(body, out);
                }
            }
        }
    }
    match it {
        Item::Rule { head, body, .. } => {
            of_atom(head, &mut terms);
            of_body(body, &mut terms);
        }
        Item::Task { head, body, plan, .. } => {
            of_atom(head, &mut terms);
            of_body(body, &mut terms);
            plan.iter().for_each(|a| of_atom(a, &mut terms));
        }
        Item::Trigger { body, call, more, .. } => {
            of_body(body, &mut terms);
            of_atom(call, &mut terms);
            more.iter().for_each(|a| of_atom(a, &mut terms));
        }
        Item::Action { head, steps, .. } => {
            of_atom(head, &mut terms);
            steps.iter().for_each(|a| of_atom(a, &mut terms));
        }
        Item::Anchored { .. } | Item::Decl { .. } | Item::Io { .. } | Item::Type { .. } => {}
    }
    for t in terms {
        if let super::ast::Term::Num(x, span) = t {
            if x.is_nan() {
                let text = ld.sources[file].text.get(span.clone()).unwrap_or("").to_string();
                ld.err(
                    DiagKind::Syntax,
                    file,
                    span.clone(),
                    format!("number `{text}` cannot be held exactly"),
                    "out of range",
                    Some(
                        "integers are exact within ±2^53, decimals within ±1e12 (six decimals)"
                            .into(),
                    ),
                );
            }
        }
    }
}

/// Diagnostics in file and position order, each once (a called task's fault is found once per
/// call).
fn sorted_once(mut items: Vec<Diagnostic>) -> Vec<Diagnostic> {
    items.sort_by_key(|d| (d.file, d.span.start));
    let mut seen = FxHashSet::default();
    items.retain(|d| seen.insert((d.file, d.span.clone(), d.message.clone())));
    items
}

/// The compiled rules, tasks and triggers, in file and source order.
struct Compiled {
    rules: Vec<CRule>,
    tasks: Vec<Task>,
    triggers: Vec<Trigger>,
}

/// Compiles every rule, task and trigger of the items.
fn compile_items(ld: &mut Loader, items: &[(usize, Item)], ex: &Expander<'_>) -> Compiled {
    let mut out = Compiled { rules: Vec::new(), tasks: Vec::new(), triggers: Vec::new() };
    for (file, it) in items {
        match it {
            Item::Rule { head, body, span } => {
                let id = out.rules.len() as u32;
                if let Some(r) = compile_rule(ld, *file, head, body, span, HeadRole::Rule) {
                    out.rules.push(CRule { id, ..r });
                }
            }
            Item::Task { head, body, plan, span } => {
                if let Some(t) = compile_task(ld, *file, (head, body, plan, span), &out.tasks, ex) {
                    out.tasks.push(t);
                }
            }
            Item::Trigger { body, call, more, span } => {
                let item = TriggerItem { body, call, more, span };
                let index = out.triggers.len();
                if let Some(t) = compile_trigger::compile(ld, *file, index, &item, ex.tasks) {
                    out.triggers.push(t);
                }
            }
            Item::Anchored { .. }
            | Item::Action { .. }
            | Item::Decl { .. }
            | Item::Io { .. }
            | Item::Type { .. } => {}
        }
    }
    out
}

/// Compiles `task head :- body => plan.`; a second task of the same name is refused.
fn compile_task(
    ld: &mut Loader,
    file: usize,
    (head, body, plan, span): (&Atom, &[Literal], &[Atom], &Span),
    done: &[Task],
    ex: &Expander<'_>,
) -> Option<Task> {
    if let Some(t) = done.iter().find(|t| t.name == head.name) {
        let hint = Some(format!(
            "first defined at {}; rename one of them",
            ld.line_of(t.rule.file, &t.rule.span)
        ));
        ld.err(
            DiagKind::Duplicate,
            file,
            head.name_span.clone(),
            format!("task `{}` is defined twice", head.name),
            "second definition",
            hint,
        );
        return None;
    }
    let rule = compile_rule(ld, file, head, body, span, HeadRole::Task)?;
    let (plan, calls) = compile_plan(ld, file, &rule, &head.name, plan, ex)?;
    let params = head.args.iter().map(|t| t.text()).collect();
    Some(Task { name: head.name.clone(), rule, params, plan, calls })
}
