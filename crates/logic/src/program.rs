//! A loaded rule program: predicates resolved, variables numbered, strata computed, bodies
//! ordered for joining — everything the engines need, checked once at load time.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rustc_hash::FxHashMap;

use super::ast::{Atom, CmpOp, Item, Literal, Span, Term};
use super::builtin::{Builtin, BUILTINS, PRIMITIVES};
use super::diag::{did_you_mean, DiagKind, Diagnostic, Diagnostics, SourceFile};
use super::parse::parse_file;
use super::value::{Symbols, Val, MAX_ARITY, MAX_VARS};

/// A conceptual domain an anchored predicate lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Domain {
    /// The Perceptual Space's shape domain (objects).
    Shape,
    /// The Perceptual Space's colour domain (objects).
    Color,
    /// The Action Space (simple motions).
    Action,
}

impl Domain {
    /// The domain's name as written in rules, kb and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Domain::Shape => "shape",
            Domain::Color => "color",
            Domain::Action => "action",
        }
    }

    fn parse(s: &str) -> Option<Domain> {
        match s {
            "shape" => Some(Domain::Shape),
            "color" => Some(Domain::Color),
            "action" => Some(Domain::Action),
            _ => None,
        }
    }
}

/// What a predicate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PredKind {
    /// One of the engine's built-ins.
    Builtin(Builtin),
    /// Anchored in a conceptual domain: holds where the concept's region does.
    Anchored(Domain),
    /// Defined by the user's rules and facts.
    Derived,
}

/// A predicate of the program.
#[derive(Debug, Clone)]
pub struct Pred {
    /// Its name.
    pub name: String,
    /// Its arity.
    pub arity: usize,
    /// What it is.
    pub kind: PredKind,
    /// Its stratum (derived predicates; 0 for the others, which are input to every stratum).
    pub stratum: usize,
    /// Where it is first declared or defined: file index and span.
    pub defined_at: Option<(usize, Span)>,
}

/// An argument of a compiled literal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Arg {
    /// Variable number `n` of the rule.
    Var(u8),
    /// A constant.
    Const(Val),
    /// `_` in a negated literal: any value.
    Any,
}

/// How a literal is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LitKind {
    /// A positive literal on facts complete before this stratum (lower strata, anchored,
    /// materialised built-ins): an index join.
    Base,
    /// A positive literal on a predicate of the same stratum (recursion): a join inside crepe.
    Rec,
    /// A dense built-in (left_of, distance, …) computed from poses when reached.
    Lazy(Builtin),
    /// `not p(…)` on complete facts.
    Neg,
    /// `not b(…)` on a dense built-in.
    NegLazy(Builtin),
    /// A comparison; `=` binds an unbound side.
    Cmp(CmpOp),
}

/// A body literal, compiled: Copy, so crepe can hold it as data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CLit {
    /// How it is evaluated.
    pub kind: LitKind,
    /// The predicate id (0 for comparisons).
    pub pred: u32,
    /// Number of arguments used.
    pub arity: u8,
    /// The arguments (comparisons: `args[0] op args[1]`).
    pub args: [Arg; MAX_ARITY],
    /// Bit i set: argument i is bound (constant or bound variable) when this literal is reached
    /// in the planned order — the lookup shape of its index.
    pub mask: u8,
    /// Position of the literal in the source body.
    pub src: u8,
}

/// A rule (or fact, or task precondition), compiled.
#[derive(Debug, Clone)]
pub struct CRule {
    /// Index in [`Program::rules`].
    pub id: u32,
    /// The head predicate (tasks: `u32::MAX`).
    pub head_pred: u32,
    /// The head arguments (variables or constants).
    pub head: [Arg; MAX_ARITY],
    /// Head arity.
    pub head_arity: usize,
    /// Body literals in the planned join order.
    pub lits: Vec<CLit>,
    /// Body literals in source order (for explanations, independent of the plan).
    pub src_lits: Vec<CLit>,
    /// Variable names, by number (`_` occurrences get names `_1`, `_2`, …).
    pub var_names: Vec<String>,
    /// Source text of each body literal, in source order.
    pub lit_text: Vec<String>,
    /// Span of each body literal, in source order.
    pub lit_spans: Vec<Span>,
    /// The stratum the rule runs in.
    pub stratum: usize,
    /// Where it is.
    pub file: usize,
    /// Its span.
    pub span: Span,
}

/// An argument of a plan step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanArg {
    /// A variable of the task rule.
    Var(u8),
    /// A constant.
    Const(Val),
}

/// A primitive step of a plan, composites already expanded.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanStep {
    /// The primitive action.
    pub action: &'static str,
    /// Its arguments.
    pub args: Vec<PlanArg>,
    /// The composite actions it came from, outermost first (empty for a written primitive).
    pub via: Vec<String>,
}

/// A call of another task in a task's plan (a composite task), expanded inline.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskCall {
    /// The called task.
    pub task: String,
    /// The call's arguments: variables of the calling task's rule, or constants.
    pub args: Vec<PlanArg>,
    /// The primitive steps of the calling task's plan the call expanded into.
    pub steps: Range<usize>,
}

/// A task: a precondition rule and a plan.
#[derive(Debug, Clone)]
pub struct Task {
    /// The task's name.
    pub name: String,
    /// The precondition; head arguments are the task's variables.
    pub rule: CRule,
    /// The task's variable names (head order).
    pub params: Vec<String>,
    /// The plan in primitive actions (called tasks and composite actions expanded).
    pub plan: Vec<PlanStep>,
    /// The tasks the plan calls directly, in plan order, with the steps each expanded into
    /// (empty for a task whose plan holds only actions).
    pub calls: Vec<TaskCall>,
}

/// A composite action: parameters and steps (other composites or primitives).
#[derive(Debug, Clone)]
pub struct Composite {
    /// Parameter names.
    pub params: Vec<String>,
    /// The steps as written.
    pub steps: Vec<Atom>,
    /// File and span.
    pub at: (usize, Span),
}

/// A loaded, checked program.
#[derive(Debug, Clone)]
pub struct Program {
    /// The source files.
    pub sources: Vec<SourceFile>,
    /// All predicates, by id.
    pub preds: Vec<Pred>,
    /// Predicate ids by name.
    pub pred_ids: FxHashMap<String, u32>,
    /// The user's rules and facts, by id.
    pub rules: Vec<CRule>,
    /// Rule ids of each stratum, lowest first.
    pub strata: Vec<Vec<u32>>,
    /// The tasks, by name.
    pub tasks: Vec<Task>,
    /// Composite actions by name.
    pub composites: FxHashMap<String, Composite>,
    /// The triggers (`when body => task(args).`), in file and source order.
    pub triggers: Vec<super::triggers::Trigger>,
    /// Symbols of the constants in the rules.
    pub symbols: Symbols,
    /// Where each anchored predicate was declared (first declaration).
    pub anchored: Vec<u32>,
}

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

pub(super) struct Loader {
    pub(super) sources: Vec<SourceFile>,
    pub(super) diags: Vec<Diagnostic>,
    pub(super) preds: Vec<Pred>,
    pub(super) pred_ids: FxHashMap<String, u32>,
    pub(super) symbols: Symbols,
}

impl Loader {
    pub(super) fn err(
        &mut self,
        kind: DiagKind,
        file: usize,
        span: Span,
        message: String,
        label: &str,
        hint: Option<String>,
    ) {
        self.diags.push(Diagnostic { kind, file, span, message, label: label.to_string(), hint });
    }

    fn add_pred(
        &mut self,
        name: &str,
        arity: usize,
        kind: PredKind,
        at: Option<(usize, Span)>,
    ) -> u32 {
        let id = self.preds.len() as u32;
        self.preds.push(Pred { name: name.to_string(), arity, kind, stratum: 0, defined_at: at });
        self.pred_ids.insert(name.to_string(), id);
        id
    }
}

/// Every `*.rules` file directly in `dir`, sorted by name; a missing directory gives none.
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
        if p.extension().is_some_and(|x| x == "rules") && p.is_file() {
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
        let mut ld = Loader {
            sources: sources.clone(),
            diags: Vec::new(),
            preds: Vec::new(),
            pred_ids: FxHashMap::default(),
            symbols: Symbols::default(),
        };
        let mut items: Vec<(usize, Item)> = Vec::new();
        for (i, (_, text)) in files.iter().enumerate() {
            let (its, ds) = parse_file(text, i);
            ld.diags.extend(ds);
            items.extend(its.into_iter().map(|it| (i, it)));
        }
        for (b, name, arity) in BUILTINS {
            ld.add_pred(name, arity, PredKind::Builtin(b), None);
        }
        let anchored = declare_anchored(&mut ld, &items);
        declare_heads(&mut ld, &items);
        let composites = declare_composites(&mut ld, &items);
        let task_decls = declare_tasks(&mut ld, &items, &composites);
        let mut rules = Vec::new();
        let mut tasks: Vec<Task> = Vec::new();
        let mut triggers = Vec::new();
        for (file, it) in &items {
            match it {
                Item::Rule { head, body, span } => {
                    let id = rules.len() as u32;
                    if let Some(r) = compile_rule(&mut ld, *file, head, body, span, HeadRole::Rule)
                    {
                        rules.push(CRule { id, ..r });
                    }
                }
                Item::Task { head, body, plan, span } => {
                    if let Some(t) = tasks.iter().find(|t| t.name == head.name) {
                        let (f0, s0) = (t.rule.file, t.rule.span.clone());
                        let (l, _) = ld.sources[f0].line_col(s0.start);
                        let hint = Some(format!(
                            "first defined at {}:{l}; rename one of them",
                            ld.sources[f0].name
                        ));
                        ld.err(
                            DiagKind::Duplicate,
                            *file,
                            head.name_span.clone(),
                            format!("task `{}` is defined twice", head.name),
                            "second definition",
                            hint,
                        );
                        continue;
                    }
                    if let Some(rule) =
                        compile_rule(&mut ld, *file, head, body, span, HeadRole::Task)
                    {
                        let ex = Expander { comps: &composites, tasks: &task_decls };
                        if let Some((plan, calls)) =
                            compile_plan(&mut ld, *file, &rule, &head.name, plan, &ex)
                        {
                            let params = head.args.iter().map(term_name).collect();
                            tasks.push(Task { name: head.name.clone(), rule, params, plan, calls });
                        }
                    }
                }
                Item::Trigger { body, call, more, span } => {
                    if let (Some(first), Some(last)) = (more.first(), more.last()) {
                        ld.err(
                            DiagKind::Plan,
                            *file,
                            first.span.start..last.span.end,
                            "a trigger calls one task".into(),
                            "a second task call",
                            Some(format!("to do several, define a composite task whose plan calls them (`task {}_and_more(…) :- … => {}(…), {}(…).`) and call it", call.name, call.name, first.name)),
                        );
                        continue;
                    }
                    let index = triggers.len();
                    if let Some(t) = super::triggers::compile(
                        &mut ld,
                        *file,
                        index,
                        body,
                        call,
                        span,
                        &task_decls,
                    ) {
                        triggers.push(t);
                    }
                }
                _ => {}
            }
        }
        let strata = stratify(&mut ld, &mut rules);
        for r in rules.iter_mut() {
            super::plan::order_body(r, &ld.preds);
        }
        for t in tasks.iter_mut() {
            t.rule.stratum = strata.len();
            super::plan::order_body(&mut t.rule, &ld.preds);
        }
        for t in triggers.iter_mut() {
            t.rule.stratum = strata.len();
            super::plan::order_body(&mut t.rule, &ld.preds);
        }
        if !ld.diags.is_empty() {
            let mut items = ld.diags;
            items.sort_by_key(|d| (d.file, d.span.start));
            // A called task's fault is found once per call: report it once.
            let mut seen = rustc_hash::FxHashSet::default();
            items.retain(|d| seen.insert((d.file, d.span.clone(), d.message.clone())));
            return Err(Diagnostics { sources, items });
        }
        Ok(Program {
            sources,
            preds: ld.preds,
            pred_ids: ld.pred_ids,
            rules,
            strata,
            tasks,
            composites,
            triggers,
            symbols: ld.symbols,
            anchored,
        }
        .with_trigger_dependencies())
    }

    /// The task of this name.
    pub fn task(&self, name: &str) -> Option<&Task> {
        self.tasks.iter().find(|t| t.name == name)
    }

    /// The names of all tasks, sorted.
    pub fn task_names(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self.tasks.iter().map(|t| t.name.as_str()).collect();
        v.sort();
        v
    }

    /// The id of a predicate.
    pub fn pred_id(&self, name: &str) -> Option<u32> {
        self.pred_ids.get(name).copied()
    }

    /// The predicates a task rests on, transitively (its body's and their rules' bodies').
    pub fn task_dependencies(&self, task: &Task) -> Vec<u32> {
        self.rule_dependencies(&task.rule)
    }

    /// The predicates a rule's body rests on, transitively.
    pub fn rule_dependencies(&self, rule: &CRule) -> Vec<u32> {
        let mut seen = vec![false; self.preds.len()];
        let mut stack: Vec<u32> = rule
            .src_lits
            .iter()
            .filter(|l| !matches!(l.kind, LitKind::Cmp(_)))
            .map(|l| l.pred)
            .collect();
        let mut out = Vec::new();
        while let Some(p) = stack.pop() {
            if std::mem::replace(&mut seen[p as usize], true) {
                continue;
            }
            out.push(p);
            for r in self.rules.iter().filter(|r| r.head_pred == p) {
                stack.extend(
                    r.src_lits
                        .iter()
                        .filter(|l| !matches!(l.kind, LitKind::Cmp(_)))
                        .map(|l| l.pred),
                );
            }
        }
        out.sort();
        out
    }

    /// Load-time check against the concept knowledge: a diagnostic at the declaration of every
    /// anchored predicate (among `only`, or all with `None`) whose concept `concepts` lacks,
    /// with a did-you-mean over the concepts it has in that domain.
    pub fn check_concepts(
        &self,
        concepts: &dyn super::concepts::Concepts,
        only: Option<&[u32]>,
    ) -> Result<(), Diagnostics> {
        let mut items = Vec::new();
        for &p in &self.anchored {
            if only.is_some_and(|o| !o.contains(&p)) {
                continue;
            }
            let pred = &self.preds[p as usize];
            let PredKind::Anchored(d) = pred.kind else { continue };
            if concepts.has(d.name(), &pred.name) {
                continue;
            }
            let names = concepts.names(d.name());
            let hint = match did_you_mean(&pred.name, names.iter().map(String::as_str)) {
                Some(n) => {
                    Some(format!("did you mean `{n}`? (a concept of the kb's {} domain)", d.name()))
                }
                None if names.is_empty() => Some(format!(
                    "the kb has no {} concepts yet: learn them from demonstrations first",
                    d.name()
                )),
                None => Some(format!("the kb's {} concepts are: {}", d.name(), names.join(", "))),
            };
            let (file, span) = pred.defined_at.clone().unwrap_or((0, 0..0));
            items.push(Diagnostic {
                kind: DiagKind::Anchoring,
                file,
                span,
                message: format!("concept `{}` not in kb (domain {})", pred.name, d.name()),
                label: "anchored here".into(),
                hint,
            });
        }
        if items.is_empty() {
            Ok(())
        } else {
            Err(self.diagnostics(items))
        }
    }

    /// Renders a diagnostic list against this program's sources.
    pub fn diagnostics(&self, items: Vec<Diagnostic>) -> Diagnostics {
        Diagnostics { sources: self.sources.clone(), items }
    }
}

fn term_name(t: &Term) -> String {
    match t {
        Term::Var(n, _) => n.clone(),
        Term::Wild(_) => "_".into(),
        Term::Sym(s, _) => s.clone(),
        Term::Num(x, _) => x.to_string(),
    }
}

fn declare_anchored(ld: &mut Loader, items: &[(usize, Item)]) -> Vec<u32> {
    let mut out = Vec::new();
    for (file, it) in items {
        let Item::Anchored { preds, domain, domain_span, .. } = it else { continue };
        let Some(dom) = Domain::parse(domain) else {
            let hint = did_you_mean(domain, ["shape", "color", "action"])
                .map(|d| format!("did you mean `{d}`?"))
                .or(Some("the domains are `shape`, `color` and `action`".into()));
            ld.err(
                DiagKind::Anchoring,
                *file,
                domain_span.clone(),
                format!("unknown conceptual domain `{domain}`"),
                "not a domain",
                hint,
            );
            continue;
        };
        for (name, arity, span) in preds {
            if *arity != 1 {
                ld.err(DiagKind::Arity, *file, span.clone(), format!("anchored predicate `{name}/{arity}` must be unary"), "arity must be 1", Some(format!("write `anchored {name}/1 in {domain}.`: a concept holds of one object or motion")));
                continue;
            }
            match ld.pred_ids.get(name).copied() {
                Some(id) => match ld.preds[id as usize].kind {
                    PredKind::Anchored(d) if d == dom => {}
                    PredKind::Anchored(d) => {
                        let msg = format!(
                            "`{name}` is anchored in `{}` elsewhere, here in `{domain}`",
                            d.name()
                        );
                        ld.err(
                            DiagKind::Anchoring,
                            *file,
                            span.clone(),
                            msg,
                            "conflicting domain",
                            Some("a concept lives in one domain; use another name".into()),
                        );
                    }
                    _ => {
                        ld.err(
                            DiagKind::Duplicate,
                            *file,
                            span.clone(),
                            format!("`{name}` is a built-in predicate and cannot be anchored"),
                            "built-in",
                            None,
                        );
                    }
                },
                None => {
                    let id =
                        ld.add_pred(name, 1, PredKind::Anchored(dom), Some((*file, span.clone())));
                    out.push(id);
                }
            }
        }
    }
    out
}

fn declare_heads(ld: &mut Loader, items: &[(usize, Item)]) {
    for (file, it) in items {
        let Item::Rule { head, .. } = it else { continue };
        let arity = head.args.len();
        match ld.pred_ids.get(&head.name).copied() {
            Some(id) => {
                let p = &ld.preds[id as usize];
                match p.kind {
                    PredKind::Derived if p.arity != arity => {
                        let msg = format!(
                            "`{}` is defined with {} argument{} elsewhere, here with {arity}",
                            head.name,
                            p.arity,
                            if p.arity == 1 { "" } else { "s" }
                        );
                        let hint = p.defined_at.clone().map(|(f, s)| {
                            format!(
                                "first defined at {}:{}",
                                ld.sources[f].name,
                                ld.sources[f].line_col(s.start).0
                            )
                        });
                        ld.err(
                            DiagKind::Arity,
                            *file,
                            head.span.clone(),
                            msg,
                            "wrong number of arguments",
                            hint,
                        );
                    }
                    PredKind::Derived => {}
                    PredKind::Builtin(_) => {
                        ld.err(
                            DiagKind::Duplicate,
                            *file,
                            head.name_span.clone(),
                            format!(
                                "`{}` is a built-in predicate; rules cannot define it",
                                head.name
                            ),
                            "built-in",
                            Some("choose another name for the derived predicate".into()),
                        );
                    }
                    PredKind::Anchored(d) => {
                        ld.err(DiagKind::Duplicate, *file, head.name_span.clone(), format!("`{}` is anchored in `{}`; rules cannot also define it", head.name, d.name()), "anchored", Some("anchored predicates hold where their concept's region does; derive a new name".into()));
                    }
                }
            }
            None => {
                if arity > MAX_ARITY {
                    let msg = format!(
                        "`{}` has {arity} arguments; the engine allows at most {MAX_ARITY}",
                        head.name
                    );
                    ld.err(
                        DiagKind::Caps,
                        *file,
                        head.span.clone(),
                        msg,
                        "too many arguments",
                        Some("split the relation into two".into()),
                    );
                }
                ld.add_pred(&head.name, arity, PredKind::Derived, Some((*file, head.span.clone())));
            }
        }
    }
}

fn declare_composites(ld: &mut Loader, items: &[(usize, Item)]) -> FxHashMap<String, Composite> {
    let mut out: FxHashMap<String, Composite> = FxHashMap::default();
    for (file, it) in items {
        let Item::Action { head, steps, span } = it else { continue };
        if PRIMITIVES.iter().any(|p| p.0 == head.name) {
            ld.err(
                DiagKind::Duplicate,
                *file,
                head.name_span.clone(),
                format!("`{}` is a primitive action and cannot be redefined", head.name),
                "primitive",
                None,
            );
            continue;
        }
        if out.contains_key(&head.name) {
            ld.err(
                DiagKind::Duplicate,
                *file,
                head.name_span.clone(),
                format!("composite action `{}` is defined twice", head.name),
                "second definition",
                None,
            );
            continue;
        }
        let mut params = Vec::new();
        for a in &head.args {
            match a {
                Term::Var(n, _) => params.push(n.clone()),
                other => ld.err(
                    DiagKind::Plan,
                    *file,
                    other.span(),
                    "a composite action's parameters must be variables".into(),
                    "not a variable",
                    None,
                ),
            }
        }
        out.insert(
            head.name.clone(),
            Composite { params, steps: steps.clone(), at: (*file, span.clone()) },
        );
    }
    out
}

/// Variable numbering of one rule.
struct Vars {
    names: Vec<String>,
    wild: usize,
}

impl Vars {
    fn get(&mut self, name: &str) -> usize {
        if let Some(i) = self.names.iter().position(|n| n == name) {
            return i;
        }
        self.names.push(name.to_string());
        self.names.len() - 1
    }
    fn fresh(&mut self) -> usize {
        self.wild += 1;
        self.names.push(format!("_{}", self.wild));
        self.names.len() - 1
    }
}

/// What a compiled rule's head is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum HeadRole {
    /// A rule or fact: the head is a predicate.
    Rule,
    /// A task: the head's arguments are its parameters.
    Task,
    /// A trigger: the head holds the distinct variables of its task call.
    Trigger,
}

pub(super) fn compile_rule(
    ld: &mut Loader,
    file: usize,
    head: &Atom,
    body: &[Literal],
    span: &Span,
    role: HeadRole,
) -> Option<CRule> {
    let is_task = role != HeadRole::Rule;
    let before = ld.diags.len();
    let mut vars = Vars { names: Vec::new(), wild: 0 };
    let mut over_cap = false;
    let mut conv = |ld: &mut Loader, t: &Term, vars: &mut Vars, neg: bool| -> Arg {
        let idx = match t {
            Term::Var(n, _) => vars.get(n),
            Term::Wild(_) if neg => return Arg::Any,
            Term::Wild(_) => vars.fresh(),
            Term::Sym(s, _) => return Arg::Const(Val::sym(ld.symbols.intern(s))),
            Term::Num(x, _) => return Arg::Const(Val::num(*x)),
        };
        if idx >= MAX_VARS {
            if !over_cap {
                ld.err(
                    DiagKind::Caps,
                    file,
                    t.span(),
                    format!("more than {MAX_VARS} variables in one rule"),
                    "variable over the cap",
                    Some("split the rule with an intermediate predicate".into()),
                );
            }
            over_cap = true;
            return Arg::Any;
        }
        Arg::Var(idx as u8)
    };
    let mut head_args = [Arg::Any; MAX_ARITY];
    for (i, t) in head.args.iter().enumerate() {
        if matches!(t, Term::Wild(_)) {
            ld.err(
                DiagKind::UnsafeVariable,
                file,
                t.span(),
                "`_` in a head".into(),
                "anonymous variable in the head",
                Some("a head's arguments must be named variables or constants".into()),
            );
        }
        if is_task && !matches!(t, Term::Var(..)) {
            ld.err(
                DiagKind::Plan,
                file,
                t.span(),
                "a task's parameters must be variables".into(),
                "not a variable",
                None,
            );
        }
        let a = conv(ld, t, &mut vars, false);
        if i < MAX_ARITY {
            head_args[i] = a;
        }
    }
    if is_task && head.args.len() > MAX_ARITY {
        let msg = format!(
            "`{}` has {} parameters; the engine allows at most {MAX_ARITY}",
            head.name,
            head.args.len()
        );
        ld.err(DiagKind::Caps, file, head.span.clone(), msg, "too many parameters", None);
    }
    let mut lits = Vec::new();
    let mut texts = Vec::new();
    let mut spans = Vec::new();
    for (pos, l) in body.iter().enumerate() {
        spans.push(l.span());
        texts.push(ld.sources[file].text.get(l.span()).unwrap_or("").trim().to_string());
        let (kind, pred, args, neg) = match l {
            Literal::Cmp(a, op, b, _) => (LitKind::Cmp(*op), 0u32, vec![a, b], false),
            Literal::Pos(a) | Literal::Neg(a, _) => {
                let neg = matches!(l, Literal::Neg(..));
                let Some(id) = resolve(ld, file, a) else { continue };
                let k = match (ld.preds[id as usize].kind, neg) {
                    (PredKind::Builtin(b), false) if !b.materialised() => LitKind::Lazy(b),
                    (PredKind::Builtin(b), true) if !b.materialised() => LitKind::NegLazy(b),
                    (_, true) => LitKind::Neg,
                    (_, false) => LitKind::Base,
                };
                (k, id, a.args.iter().collect(), neg)
            }
        };
        let mut cargs = [Arg::Any; MAX_ARITY];
        for (i, t) in args.iter().enumerate().take(MAX_ARITY) {
            cargs[i] = conv(ld, t, &mut vars, neg);
        }
        if let LitKind::Cmp(op) = kind {
            for t in &args {
                if let Term::Wild(s) = t {
                    ld.err(
                        DiagKind::UnsafeVariable,
                        file,
                        s.clone(),
                        "`_` in a comparison".into(),
                        "anonymous variable",
                        Some(format!(
                            "`_ {} …` can never be checked; name the variable",
                            op.text()
                        )),
                    );
                }
            }
        }
        lits.push(CLit {
            kind,
            pred,
            arity: args.len().min(MAX_ARITY) as u8,
            args: cargs,
            mask: 0,
            src: pos as u8,
        });
    }
    if ld.diags.len() > before {
        return None;
    }
    // Safety: every variable of the head, of a negation, of a comparison (bar `=` binding) must
    // be bound by a positive literal.
    let bound = bound_vars(&lits, vars.names.len());
    let unsafe_var = |ld: &mut Loader, name: &str, span: Span, what: &str| {
        let msg = format!("unsafe variable `{name}`: it appears {what} but in no positive literal");
        let hint = Some(format!("bind `{name}` with a positive literal, e.g. `object({name})`"));
        ld.err(DiagKind::UnsafeVariable, file, span, msg, "not bound by the body", hint);
    };
    for (i, t) in head.args.iter().enumerate() {
        if let (Term::Var(n, s), Some(Arg::Var(v))) = (t, head_args.get(i)) {
            if !bound[*v as usize] {
                let what =
                    if role == HeadRole::Trigger { "in the task call" } else { "in the head" };
                unsafe_var(ld, n, s.clone(), what);
            }
        }
    }
    for (l, src) in lits.iter().zip(body.iter()) {
        if matches!(l.kind, LitKind::Neg | LitKind::NegLazy(_) | LitKind::Cmp(_)) {
            let terms: Vec<&Term> = match src {
                Literal::Cmp(a, _, b, _) => vec![a, b],
                Literal::Neg(a, _) | Literal::Pos(a) => a.args.iter().collect(),
            };
            for t in terms {
                if let Term::Var(n, s) = t {
                    let v = vars.names.iter().position(|x| x == n).unwrap_or(0);
                    if !bound[v] {
                        let what = if matches!(l.kind, LitKind::Cmp(_)) {
                            "in a comparison"
                        } else {
                            "in a negation"
                        };
                        unsafe_var(ld, n, s.clone(), what);
                    }
                }
            }
        }
    }
    if ld.diags.len() > before {
        return None;
    }
    let head_pred =
        if is_task { u32::MAX } else { ld.pred_ids.get(&head.name).copied().unwrap_or(u32::MAX) };
    Some(CRule {
        id: 0,
        head_pred,
        head: head_args,
        head_arity: head.args.len().min(MAX_ARITY),
        src_lits: lits.clone(),
        lits,
        var_names: vars.names,
        lit_text: texts,
        lit_spans: spans,
        stratum: 0,
        file,
        span: span.clone(),
    })
}

fn resolve(ld: &mut Loader, file: usize, a: &Atom) -> Option<u32> {
    match ld.pred_ids.get(&a.name).copied() {
        Some(id) => {
            let p = &ld.preds[id as usize];
            if p.arity != a.args.len() {
                let (name, arity) = (p.name.clone(), p.arity);
                let msg = format!(
                    "`{name}` takes {arity} argument{}, {} given",
                    if arity == 1 { "" } else { "s" },
                    a.args.len()
                );
                let hint = match p.kind {
                    PredKind::Builtin(_) => Some(format!("`{name}/{arity}` is a built-in")),
                    _ => p.defined_at.clone().map(|(f, s)| {
                        format!(
                            "`{name}/{arity}` is defined at {}:{}",
                            ld.sources[f].name,
                            ld.sources[f].line_col(s.start).0
                        )
                    }),
                };
                ld.err(
                    DiagKind::Arity,
                    file,
                    a.span.clone(),
                    msg,
                    "wrong number of arguments",
                    hint,
                );
                return None;
            }
            Some(id)
        }
        None => {
            let names: Vec<String> = ld.preds.iter().map(|p| p.name.clone()).collect();
            let hint = match did_you_mean(&a.name, names.iter().map(String::as_str)) {
                Some(n) => Some(format!("did you mean `{n}`?")),
                None => Some(format!("define it with a rule, or declare it: `anchored {}/1 in color.` (or shape, action)", a.name)),
            };
            ld.err(
                DiagKind::UnknownPredicate,
                file,
                a.name_span.clone(),
                format!("unknown predicate `{}/{}`", a.name, a.args.len()),
                "not defined anywhere",
                hint,
            );
            None
        }
    }
}

/// A task as declared, before compilation: what a call of it needs.
pub(super) struct TaskDecl {
    /// Parameter names (head order; non-variables are refused when the task compiles).
    pub(super) params: Vec<String>,
    /// The plan as written.
    plan: Vec<Atom>,
    /// File and span of the head.
    pub(super) at: (usize, Span),
}

/// Every task's declaration (the first of each name), so that plans may call tasks defined
/// anywhere; a task named like an action is refused (a plan step would be ambiguous).
fn declare_tasks(
    ld: &mut Loader,
    items: &[(usize, Item)],
    comps: &FxHashMap<String, Composite>,
) -> FxHashMap<String, TaskDecl> {
    let mut out: FxHashMap<String, TaskDecl> = FxHashMap::default();
    for (file, it) in items {
        let Item::Task { head, plan, .. } = it else { continue };
        let clash = if PRIMITIVES.iter().any(|p| p.0 == head.name) {
            Some("a primitive action")
        } else if comps.contains_key(&head.name) {
            Some("a composite action")
        } else {
            None
        };
        if let Some(what) = clash {
            ld.err(
                DiagKind::Duplicate,
                *file,
                head.name_span.clone(),
                format!("task `{}` has the name of {what}", head.name),
                "clashes with an action",
                Some(format!("a plan step `{}(…)` would be ambiguous; rename the task", head.name)),
            );
            continue;
        }
        out.entry(head.name.clone()).or_insert_with(|| TaskDecl {
            params: head.args.iter().map(term_name).collect(),
            plan: plan.clone(),
            at: (*file, head.span.clone()),
        });
    }
    out
}

/// What plan steps may name besides primitives: composite actions and tasks.
struct Expander<'a> {
    comps: &'a FxHashMap<String, Composite>,
    tasks: &'a FxHashMap<String, TaskDecl>,
}

/// The state of one plan's expansion.
struct Expansion {
    /// The composite actions and tasks being expanded, outermost first (a step's `via`).
    via: Vec<String>,
    /// The tasks being expanded, the compiled task first (for cycles).
    task_stack: Vec<String>,
    /// The primitive steps so far.
    out: Vec<PlanStep>,
    /// The direct task calls so far.
    calls: Vec<TaskCall>,
}

fn compile_plan(
    ld: &mut Loader,
    file: usize,
    rule: &CRule,
    task: &str,
    plan: &[Atom],
    ex: &Expander<'_>,
) -> Option<(Vec<PlanStep>, Vec<TaskCall>)> {
    let before = ld.diags.len();
    let mut st = Expansion {
        via: Vec::new(),
        task_stack: vec![task.to_string()],
        out: Vec::new(),
        calls: Vec::new(),
    };
    for step in plan {
        let mut args = Vec::new();
        for t in &step.args {
            match t {
                Term::Var(n, s) => match rule.var_names.iter().position(|x| x == n) {
                    Some(v) => args.push(PlanArg::Var(v as u8)),
                    None => {
                        ld.err(
                            DiagKind::UnsafeVariable,
                            file,
                            s.clone(),
                            format!("plan variable `{n}` is not bound by the task's precondition"),
                            "unbound in the plan",
                            Some(format!("mention `{n}` in the task's body")),
                        );
                        args.push(PlanArg::Const(Val::NONE));
                    }
                },
                Term::Wild(s) => {
                    ld.err(
                        DiagKind::Plan,
                        file,
                        s.clone(),
                        "`_` in a plan".into(),
                        "anonymous",
                        Some("a plan step needs definite arguments".into()),
                    );
                }
                Term::Sym(x, _) => args.push(PlanArg::Const(Val::sym(ld.symbols.intern(x)))),
                Term::Num(x, _) => args.push(PlanArg::Const(Val::num(*x))),
            }
        }
        expand(ld, file, step, args, ex, &mut st);
    }
    (ld.diags.len() == before).then_some((st.out, st.calls))
}

/// The arguments of a step inside a composite action or a called task: its parameters
/// replaced by the call's arguments; any other variable is an error at `file`.
fn substitute(
    ld: &mut Loader,
    file: usize,
    step: &Atom,
    params: &[String],
    args: &[PlanArg],
    owner: &str,
    is_task: bool,
) -> Vec<PlanArg> {
    let mut sub = Vec::new();
    for t in &step.args {
        match t {
            Term::Var(n, sp) => match params.iter().position(|p| p == n) {
                Some(i) => sub.push(args[i]),
                None => {
                    let (msg, hint) = if is_task {
                        (
                            format!(
                                "plan variable `{n}` of task `{owner}` is not one of its parameters, so a call of `{owner}` cannot give it"
                            ),
                            format!(
                                "make `{n}` a parameter of `{owner}`, or call a task whose plan uses only its parameters"
                            ),
                        )
                    } else {
                        (
                            format!("variable `{n}` is not a parameter of `{owner}`"),
                            "a composite's steps may use only its parameters and constants"
                                .to_string(),
                        )
                    };
                    ld.err(DiagKind::UnsafeVariable, file, sp.clone(), msg, "unbound", Some(hint));
                    sub.push(PlanArg::Const(Val::NONE));
                }
            },
            Term::Sym(x, _) => sub.push(PlanArg::Const(Val::sym(ld.symbols.intern(x)))),
            Term::Num(x, _) => sub.push(PlanArg::Const(Val::num(*x))),
            Term::Wild(sp) => {
                ld.err(DiagKind::Plan, file, sp.clone(), "`_` in a plan".into(), "anonymous", None)
            }
        }
    }
    sub
}

fn expand(
    ld: &mut Loader,
    file: usize,
    step: &Atom,
    args: Vec<PlanArg>,
    ex: &Expander<'_>,
    st: &mut Expansion,
) {
    if let Some((name, arities, sig)) = PRIMITIVES.iter().find(|p| p.0 == step.name) {
        if !arities.contains(&args.len()) {
            ld.err(
                DiagKind::Arity,
                file,
                step.span.clone(),
                format!(
                    "`{name}` takes {} arguments, {} given",
                    arities.iter().map(|a| a.to_string()).collect::<Vec<_>>().join(" or "),
                    args.len()
                ),
                "wrong number of arguments",
                Some(format!("the primitive is `{sig}`")),
            );
            return;
        }
        if *name == "transfer_zone" {
            if let Some(t @ Term::Num(..)) = step.args.get(1) {
                ld.err(
                    DiagKind::Plan,
                    file,
                    t.span(),
                    "`transfer_zone` takes a zone, not a number".into(),
                    "not a zone",
                    Some("write the zone's id, e.g. `transfer_zone(Obj, red_bin)`".into()),
                );
                return;
            }
        }
        st.out.push(PlanStep { action: name, args, via: st.via.clone() });
        return;
    }
    if let Some(td) = ex.tasks.get(&step.name) {
        expand_call(ld, file, step, args, td, ex, st);
        return;
    }
    let Some(c) = ex.comps.get(&step.name) else {
        let mut names: Vec<&str> = PRIMITIVES.iter().map(|p| p.0).collect();
        names.extend(ex.comps.keys().map(String::as_str));
        names.extend(ex.tasks.keys().map(String::as_str));
        names.sort_unstable();
        let hint = did_you_mean(&step.name, names.iter().copied())
            .map(|n| format!("did you mean `{n}`?"))
            .or_else(|| {
                Some(format!(
                    "the primitives are {}; define a composite with `action {}(…) => … .` (or a task)",
                    PRIMITIVES.iter().map(|p| p.0).collect::<Vec<_>>().join(", "),
                    step.name
                ))
            });
        ld.err(
            DiagKind::Plan,
            file,
            step.name_span.clone(),
            format!("unknown action `{}`", step.name),
            "not an action",
            hint,
        );
        return;
    };
    if c.params.len() != args.len() {
        ld.err(
            DiagKind::Arity,
            file,
            step.span.clone(),
            format!("`{}` takes {} arguments, {} given", step.name, c.params.len(), args.len()),
            "wrong number of arguments",
            None,
        );
        return;
    }
    if st.via.contains(&step.name) || st.via.len() > 16 {
        ld.err(
            DiagKind::Plan,
            file,
            step.span.clone(),
            format!("composite action `{}` expands into itself", step.name),
            "recursive expansion",
            Some(format!("expansion path: {} -> {}", st.via.join(" -> "), step.name)),
        );
        return;
    }
    let cfile = c.at.0;
    st.via.push(step.name.clone());
    for s in &c.steps {
        let sub = substitute(ld, cfile, s, &c.params, &args, &step.name, false);
        expand(ld, cfile, s, sub, ex, st);
    }
    st.via.pop();
}

/// A call of task `td` in a plan: arity, no cycle, then its plan inline (its parameters
/// replaced by the call's arguments), recorded as a [`TaskCall`] when it is a direct call.
fn expand_call(
    ld: &mut Loader,
    file: usize,
    step: &Atom,
    args: Vec<PlanArg>,
    td: &TaskDecl,
    ex: &Expander<'_>,
    st: &mut Expansion,
) {
    let defined = format!(
        "`{}({})` is defined at {}:{}",
        step.name,
        td.params.join(", "),
        ld.sources[td.at.0].name,
        ld.sources[td.at.0].line_col(td.at.1.start).0
    );
    if td.params.len() != args.len() {
        ld.err(
            DiagKind::Arity,
            file,
            step.span.clone(),
            format!(
                "task `{}` takes {} argument{}, {} given",
                step.name,
                td.params.len(),
                if td.params.len() == 1 { "" } else { "s" },
                args.len()
            ),
            "wrong number of arguments",
            Some(defined),
        );
        return;
    }
    if let Some(k) = st.task_stack.iter().position(|t| *t == step.name) {
        let mut cycle = st.task_stack[k..].to_vec();
        cycle.push(step.name.clone());
        ld.err(
            DiagKind::Plan,
            file,
            step.span.clone(),
            format!("task `{}` calls itself: {}", step.name, cycle.join(" -> ")),
            "recursive task call",
            Some("a plan expands into primitive actions once, at load time: tasks may not call each other in a cycle".into()),
        );
        return;
    }
    if st.task_stack.len() > 16 {
        ld.err(
            DiagKind::Caps,
            file,
            step.span.clone(),
            "task calls nested more than 16 deep".into(),
            "too deep",
            None,
        );
        return;
    }
    let direct = st.task_stack.len() == 1;
    let from = st.out.len();
    st.via.push(step.name.clone());
    st.task_stack.push(step.name.clone());
    let tfile = td.at.0;
    for s in &td.plan {
        let sub = substitute(ld, tfile, s, &td.params, &args, &step.name, true);
        expand(ld, tfile, s, sub, ex, st);
    }
    st.task_stack.pop();
    st.via.pop();
    if direct {
        st.calls.push(TaskCall { task: step.name.clone(), args, steps: from..st.out.len() });
    }
}

fn stratify(ld: &mut Loader, rules: &mut [CRule]) -> Vec<Vec<u32>> {
    match super::plan::stratify(&mut ld.preds, rules) {
        Ok(s) => s,
        Err(d) => {
            ld.diags.push(d);
            Vec::new()
        }
    }
}

/// Which of `nvars` variables the literals bind: those of positive literals, then, to a
/// fixpoint, the other side of an `=` whose one side is bound.
pub(crate) fn bound_vars(lits: &[CLit], nvars: usize) -> Vec<bool> {
    let mut bound = vec![false; nvars];
    for l in lits {
        if matches!(l.kind, LitKind::Base | LitKind::Rec | LitKind::Lazy(_)) {
            for a in &l.args[..l.arity as usize] {
                if let Arg::Var(v) = a {
                    bound[*v as usize] = true;
                }
            }
        }
    }
    loop {
        let mut changed = false;
        for l in lits {
            if l.kind == LitKind::Cmp(CmpOp::Eq) {
                let b = |a: &Arg, bound: &[bool]| match a {
                    Arg::Var(v) => bound[*v as usize],
                    _ => true,
                };
                if b(&l.args[0], &bound) != b(&l.args[1], &bound) {
                    for a in &l.args[..2] {
                        if let Arg::Var(v) = a {
                            bound[*v as usize] = true;
                        }
                    }
                    changed = true;
                }
            }
        }
        if !changed {
            return bound;
        }
    }
}
