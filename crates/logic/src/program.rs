//! A loaded rule program: predicates resolved, variables numbered, strata computed, bodies
//! ordered for joining — everything the engines need, checked once at load time (`load.rs`
//! builds it), and the questions asked of it: tasks, predicates, dependencies, triggers.

use rustc_hash::{FxHashMap, FxHashSet};

use super::diag::{did_you_mean, DiagKind, Diagnostic, Diagnostics, SourceFile};
use super::ir::{Aggregate, AnchorDomain, CRule, LitKind, Pred, PredKind, Task, Trigger};
use super::situation::Concepts;
use super::value::{Symbols, Tuple};

/// A loaded, checked program: rules, tasks (their plans expanded into primitives) and
/// triggers, compiled.
///
/// ```
/// use mimesis_logic::Program;
///
/// let rules = "anchored red/1 in color.\n\
///              task pick_red(X) :- red(X) => reach(X), grasp(X).\n\
///              when red(X), in_zone(X, inbox) => pick_red(X).\n";
/// let program = Program::from_sources(&[("demo.rules".into(), rules.into())])?;
/// assert_eq!(program.task_names(), vec!["pick_red"]);
/// assert_eq!(program.task("pick_red").unwrap().params(), ["X"]);
/// assert_eq!(program.triggers()[0].task(), "pick_red");
///
/// // A fault is a diagnostic pointing into the source.
/// let err = Program::from_sources(&[("bad.rules".into(), "p(X) :- redd(X).\n".into())]);
/// let diags = err.unwrap_err();
/// assert!(diags.to_string().contains("unknown predicate `redd/1`"));
/// assert!(diags.to_string().contains("bad.rules:1:9"));
/// # Ok::<(), mimesis_logic::Diagnostics>(())
/// ```
#[derive(Debug, Clone)]
pub struct Program {
    /// The source files.
    pub(crate) sources: Vec<SourceFile>,
    /// All predicates, by id.
    pub(crate) preds: Vec<Pred>,
    /// Predicate ids by name.
    pub(crate) pred_ids: FxHashMap<String, u32>,
    /// The user's rules and facts, by id.
    pub(crate) rules: Vec<CRule>,
    /// Rule ids of each stratum, lowest first.
    pub(crate) strata: Vec<Vec<u32>>,
    /// The tasks, in source order.
    pub(crate) tasks: Vec<Task>,
    /// The triggers (`when body => task(args).`), in file and source order.
    pub(crate) triggers: Vec<Trigger>,
    /// Symbols of the constants in the rules.
    pub(crate) symbols: Symbols,
    /// The anchored predicates, in declaration order.
    pub(crate) anchored: Vec<u32>,
    /// The composite actions' names.
    pub(crate) actions: Vec<String>,
    /// The tuples of the `.input` relations, read from facts files (`facts.rs`).
    pub(crate) input_facts: Vec<(u32, Tuple)>,
    /// The tuples of the `.input` relations of more than four arguments.
    pub(crate) wide_input_facts: Vec<(u32, super::value::WideTuple)>,
    /// Each arithmetic literal's and aggregate's file and span, by site index (`CLit::pred`
    /// of an `Arith`, [`Aggregate::site`]).
    pub(crate) arith_sites: Vec<(usize, super::ast::Span)>,
    /// The aggregates of every rule, task and trigger, by index (`CLit::pred` of an `Agg`).
    pub(crate) aggs: Vec<Aggregate>,
    /// The most derivations (complete rule bindings) a model of the program may hold.
    pub(crate) max_derivations: usize,
    /// The most heap, in bytes, the process may hold while a model of the program is built
    /// or asked.
    pub(crate) max_memory: usize,
    /// Whether a model keeps each derived fact's best derivation ([`Program::set_keep_derivations`]).
    pub(crate) keep_derivations: bool,
}

/// The default of [`Program::set_max_derivations`]: about 600 MB of derived facts, their
/// indexes and best derivations.
pub const DEFAULT_MAX_DERIVATIONS: usize = 2_000_000;

/// What a name already means to a program: what a new task of that name would clash with
/// (or shadow), so a learner can refuse it before writing anything.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameUse {
    /// A task the rules define.
    #[error("a task of the rules ({location})")]
    Task {
        /// `file:line:col` of its definition.
        location: String,
    },
    /// A composite action the rules define (`action NAME(…) => … .`).
    #[error("a composite action of the rules")]
    Action,
    /// A primitive action of the plan language.
    #[error("a primitive action")]
    Primitive,
    /// A built-in predicate of the engine.
    #[error("a built-in predicate")]
    Builtin,
}

impl Program {
    /// Bounds the evaluation: a model whose rules find more than `n` derivations (complete
    /// bindings of a rule's body; each derived fact has at least one) fails with
    /// [`crate::ModelError::Limit`] instead of growing on. Default
    /// [`DEFAULT_MAX_DERIVATIONS`].
    pub fn set_max_derivations(&mut self, n: usize) {
        self.max_derivations = n;
    }

    /// The bound of [`Program::set_max_derivations`].
    pub fn max_derivations(&self) -> usize {
        self.max_derivations
    }

    /// Bounds the heap: while a model of the program is built or asked, a process holding
    /// more than `bytes` of heap stops the evaluation with [`crate::ModelError::Memory`].
    /// The heap is known only when the binary counts it
    /// ([`mimesis_core::memory::CountingAlloc`]); otherwise this bound never stops anything.
    /// Default [`mimesis_core::memory::DEFAULT_MAX_MEMORY`].
    pub fn set_max_memory(&mut self, bytes: usize) {
        self.max_memory = bytes;
    }

    /// The bounds of a batch evaluation (a Datalog program over files, `mimesis run`): no
    /// bound on derivations, the heap bounded at half the machine's memory
    /// ([`mimesis_core::memory::batch_max_memory`]). The defaults stay tight for scenes,
    /// queries and proofs, where a runaway rule should stop in a second.
    pub fn set_batch_bounds(&mut self) {
        self.max_derivations = usize::MAX;
        self.max_memory = mimesis_core::memory::batch_max_memory();
    }

    /// The bound of [`Program::set_max_memory`], in bytes.
    pub fn max_memory(&self) -> usize {
        self.max_memory
    }

    /// Whether a model of the program keeps, for each derived fact, its best derivation (the
    /// rule and the binding), which proofs (`explain`) and a task's grounding read. Default
    /// true. A caller that only reads relations (`mimesis run`) may turn it off: a model then
    /// holds less (about 150 bytes a derived fact), and a proof shows each derived fact as
    /// `elided`. The facts, their scores and every answer are the same either way.
    pub fn set_keep_derivations(&mut self, keep: bool) {
        self.keep_derivations = keep;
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

    /// Every task, in source order.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }

    /// The id of a predicate.
    pub fn pred_id(&self, name: &str) -> Option<u32> {
        self.pred_ids.get(name).copied()
    }

    /// The predicate with this id.
    pub fn pred(&self, id: u32) -> Option<&Pred> {
        self.preds.get(id as usize)
    }

    /// The domain of the anchored predicate of this name (`None` if it is not one).
    pub fn anchored_domain(&self, name: &str) -> Option<AnchorDomain> {
        match self.pred(self.pred_id(name)?)?.kind {
            PredKind::Anchored(d) => Some(d),
            _ => None,
        }
    }

    /// The source files, in load order (a diagnostic's `file` indexes this).
    pub fn sources(&self) -> &[SourceFile] {
        &self.sources
    }

    /// The predicates a task rests on, transitively (its body's and their rules' bodies').
    pub fn task_dependencies(&self, task: &Task) -> Vec<u32> {
        self.rule_dependencies(&task.rule)
    }

    /// The predicates a rule's body rests on, transitively.
    pub fn rule_dependencies(&self, rule: &CRule) -> Vec<u32> {
        self.reachable(body_preds(&self.aggs, rule))
    }

    /// The predicates reachable from `start` through the bodies of their rules, `start`
    /// included, sorted.
    pub(crate) fn reachable(&self, mut stack: Vec<u32>) -> Vec<u32> {
        let mut seen = vec![false; self.preds.len()];
        let mut out = Vec::new();
        while let Some(p) = stack.pop() {
            if p as usize >= seen.len() || std::mem::replace(&mut seen[p as usize], true) {
                continue;
            }
            out.push(p);
            for r in self.rules.iter().filter(|r| r.head_pred == p) {
                stack.extend(body_preds(&self.aggs, r));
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
        concepts: &dyn Concepts,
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

    /// The triggers, in file and source order (a [`crate::triggers::Firing::trigger`] indexes this).
    pub fn triggers(&self) -> &[Trigger] {
        &self.triggers
    }

    /// What `name` already means here, if anything: a task, a composite action, a primitive
    /// or a built-in (a predicate of the rules is no clash: tasks are not predicates).
    pub fn name_use(&self, name: &str) -> Option<NameUse> {
        if let Some(t) = self.task(name) {
            let location = match self.sources.get(t.rule.file) {
                Some(s) => {
                    let (l, c) = s.line_col(t.rule.span.start);
                    format!("{}:{l}:{c}", s.name)
                }
                None => "<unknown>".into(),
            };
            return Some(NameUse::Task { location });
        }
        if self.actions.iter().any(|a| a == name) {
            return Some(NameUse::Action);
        }
        if super::builtin::PRIMITIVES.iter().any(|p| p.0 == name) {
            return Some(NameUse::Primitive);
        }
        let builtin = self
            .pred_id(name)
            .and_then(|p| self.pred(p))
            .is_some_and(|p| matches!(p.kind, PredKind::Builtin(_)));
        builtin.then_some(NameUse::Builtin)
    }

    /// `file:line:col` of a trigger.
    pub fn trigger_location(&self, t: &Trigger) -> String {
        match self.sources.get(t.file) {
            Some(s) => {
                let (l, c) = s.line_col(t.span.start);
                format!("{}:{l}:{c}", s.name)
            }
            None => "<unknown>".into(),
        }
    }

    /// The predicates the triggers' conditions rest on and those of the tasks they call: what a
    /// model must derive to evaluate the triggers and then query the fired tasks.
    pub fn trigger_needs(&self) -> FxHashSet<u32> {
        let mut out: FxHashSet<u32> = FxHashSet::default();
        for t in &self.triggers {
            out.extend(t.deps.iter().copied());
            if let Some(task) = self.task(&t.task) {
                out.extend(self.task_dependencies(task));
            }
        }
        out
    }

    /// The program with each trigger's dependencies computed (once, at load time).
    pub(crate) fn with_trigger_dependencies(mut self) -> Program {
        let deps: Vec<Vec<u32>> =
            self.triggers.iter().map(|t| self.rule_dependencies(&t.rule)).collect();
        for (t, d) in self.triggers.iter_mut().zip(deps) {
            t.deps = d;
        }
        self
    }
}

/// The predicates a rule's body names, those inside its aggregates included: comparisons
/// name none, and an arithmetic literal's `pred` is its site, an aggregate's its index.
fn body_preds(aggs: &[Aggregate], rule: &CRule) -> Vec<u32> {
    let mut out = Vec::new();
    for l in &rule.src_lits {
        match l.kind {
            LitKind::Cmp(_) | LitKind::Arith(_) => {}
            LitKind::Agg(_) => super::plan::aggregate_preds(aggs, l.pred, &mut out),
            _ => out.push(l.pred),
        }
    }
    out
}
