//! Queries: "can you do task X in this scene?" — the bindings of the task's variables ranked by
//! typicality, each with its plan instantiated and its grounding; or, when there is none, the
//! explanation (the first literal with no solution, the survivors before it, the near misses).

use std::collections::BTreeMap;
use std::ops::ControlFlow;

use rustc_hash::FxHashMap;
use serde::Serialize;

use super::ast::{CmpOp, Term};
use super::diag::{Diagnostic, Diagnostics, SourceFile};
use super::model::{instantiate, Model, Origin, EMPTY_ENV};
use super::parse::parse_query;
use super::program::{Arg, CLit, CRule, LitKind, PlanArg, PredKind, Task};
use super::topdown::search;
use super::value::{Env, Val, MAX_VARS};

/// How many bindings a query asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Want {
    /// Every binding (one crepe run).
    All,
    /// The `n` best bindings (top-down search with branch and bound; ties at the cut resolved
    /// in search order).
    Limit(usize),
    /// Whether there is one: the first binding found.
    Exists,
}

/// Which engine enumerates all bindings of a task's precondition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TaskEngine {
    /// Top-down search over the planned body (the default: a precondition is one
    /// non-recursive conjunctive query, and this stores no partial bindings).
    #[default]
    TopDown,
    /// One run of the crepe meta-interpreter on the precondition.
    Crepe,
}

/// Why a query could not be asked.
#[derive(Debug, thiserror::Error)]
pub enum QueryError {
    /// The query text is not a task atom.
    #[error("bad query:\n{0}")]
    Syntax(Diagnostics),
    /// No task of that name.
    #[error("unknown task `{name}`; known tasks: {}", if known.is_empty() { "none".to_string() } else { known.join(", ") })]
    UnknownTask {
        /// The name asked for.
        name: String,
        /// The tasks the rules define.
        known: Vec<String>,
    },
    /// Wrong number of arguments.
    #[error("task `{task}` takes {expected} argument{} ({}), the query gives {given}", if *expected == 1 { "" } else { "s" }, params.join(", "))]
    Arity {
        /// The task.
        task: String,
        /// Its parameters' count.
        expected: usize,
        /// Its parameters.
        params: Vec<String>,
        /// The count given.
        given: usize,
    },
    /// The task rests on anchored predicates whose concepts the knowledge base lacks.
    #[error("task `{task}` rests on concepts the knowledge base lacks: {}", missing.iter().map(|(n, d)| format!("concept `{n}` not in kb (domain {d})")).collect::<Vec<_>>().join("; "))]
    MissingConcepts {
        /// The task.
        task: String,
        /// (concept, domain) pairs.
        missing: Vec<(String, String)>,
    },
}

/// One anchored fact a binding rests on: symbol → domain → object (or motion) with typicality.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grounding {
    /// The anchored predicate (the concept's name).
    pub symbol: String,
    /// Its domain: `shape`, `color` or `action`.
    pub domain: String,
    /// The object or motion id it holds of.
    pub object: String,
    /// The typicality of the object's (motion's) point in the concept's region.
    pub typicality: f64,
}

/// A binding of the task's variables.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Binding {
    /// Query variable → value, in the query's order.
    #[serde(serialize_with = "ser_vars")]
    pub vars: Vec<(String, String)>,
    /// Product of the typicalities of the anchored facts it rests on (1 if none).
    pub score: f64,
    /// The plan, in primitive actions, instantiated.
    pub plan: Vec<String>,
    /// The anchored facts it rests on (best derivation), each traced to its object or motion.
    pub grounding: Vec<Grounding>,
    /// The tasks the plan calls directly (a composite task), in plan order, each with its
    /// arguments and the range of [`Binding::steps`] it expanded into. Their preconditions
    /// are not checked by the query (only the composite's own is): ask the called task with
    /// these arguments on the scene predicted after the earlier steps. JSON: omitted when
    /// empty, else `[{"task", "args", "from", "to"}]` (`to` exclusive).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub subtasks: Vec<SubtaskCall>,
    /// The plan as data, for execution: each primitive with its arguments.
    #[serde(skip)]
    pub steps: Vec<Step>,
}

/// A call of another task in an instantiated composite plan.
#[derive(Debug, Clone, PartialEq)]
pub struct SubtaskCall {
    /// The called task.
    pub task: String,
    /// Its arguments, instantiated: object (or zone) ids, or numbers as text.
    pub args: Vec<String>,
    /// Indices into [`Binding::steps`] (and [`Binding::plan`]) of its primitive steps.
    pub steps: std::ops::Range<usize>,
}

impl SubtaskCall {
    /// The call as text, e.g. `line_up_step1(o2, o1)`: a query that checks its precondition
    /// (symbols that are not plain names are quoted).
    pub fn query(&self) -> String {
        call_text(&self.task, &self.args)
    }
}

/// A task call as query text: `task(a, b)` (`task` without arguments), quoting the symbols the
/// query parser would not read as one symbol (`'Box-1'`).
pub fn call_text(task: &str, args: &[String]) -> String {
    let plain = |a: &str| {
        a.chars().next().is_some_and(|c| c.is_ascii_lowercase())
            && a.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            || (a.parse::<f64>().is_ok()
                && a.chars().all(|c| c.is_ascii_digit() || c == '.' || c == '-'))
    };
    let args: Vec<String> =
        args.iter().map(|a| if plain(a) { a.clone() } else { format!("'{a}'") }).collect();
    if args.is_empty() {
        task.to_string()
    } else {
        format!("{task}({})", args.join(", "))
    }
}

impl Serialize for SubtaskCall {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(4))?;
        m.serialize_entry("task", &self.task)?;
        m.serialize_entry("args", &self.args)?;
        m.serialize_entry("from", &self.steps.start)?;
        m.serialize_entry("to", &self.steps.end)?;
        m.end()
    }
}

/// A primitive action of an instantiated plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// `reach`, `grasp`, `release`, `transfer_relative`, `transfer_absolute` or
    /// `transfer_zone`.
    pub action: &'static str,
    /// The arguments: object (or other symbol) ids and numbers (metres, radians).
    pub args: Vec<StepArg>,
    /// The composite actions it was expanded from, outermost first.
    pub via: Vec<String>,
}

/// An argument of a plan step.
#[derive(Debug, Clone, PartialEq)]
pub enum StepArg {
    /// A symbol: an object id (or a zone, a motion).
    Symbol(String),
    /// A number (metres or radians, as the primitive's position implies).
    Number(f64),
}

pub(super) fn ser_vars<S: serde::Serializer>(
    v: &[(String, String)],
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(v.len()))?;
    for (k, x) in v {
        m.serialize_entry(k, x)?;
    }
    m.end()
}

/// A near miss: a binding failing exactly one literal of the precondition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NearMiss {
    /// The object the missing literal is about (the first object among its arguments).
    pub object: String,
    /// The binding of the query's variables.
    #[serde(serialize_with = "ser_vars")]
    pub vars: Vec<(String, String)>,
    /// The literal it fails, instantiated.
    pub missing: Vec<String>,
    /// The score of what it does satisfy.
    pub typicality: f64,
    /// When the missing literal is an anchored concept: how typical the object is of it
    /// all the same (graded typicality outside the region), if the concept knowledge says.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing_typicality: Option<f64>,
}

/// Why a task cannot be done, independent of the join order the planner chose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explanation {
    /// The first literal (in the rule's source order) after which no binding survives.
    pub literal: String,
    /// How many bindings satisfy the literals before it.
    pub survivors: u64,
    /// The near misses, best first (at most [`MAX_CLOSEST`]).
    pub closest: Vec<NearMiss>,
}

/// Most near misses listed.
pub const MAX_CLOSEST: usize = 5;
/// Counting survivors stops here (the count is then a lower bound).
pub const SURVIVOR_CAP: u64 = 10_000_000;

/// The answer to a query (the `mimesis query --json` document).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Answer {
    /// Always 1.
    pub version: u32,
    /// The task.
    pub task: String,
    /// Whether at least one binding exists.
    pub can_do: bool,
    /// The bindings, best first.
    pub bindings: Vec<Binding>,
    /// Why not, when it cannot.
    pub explanation: Option<Explanation>,
    /// True when it cannot: the system needs a demonstration.
    pub needs_demonstration: bool,
    /// Warnings (e.g. declared concepts the kb lacks that this task does not need).
    pub warnings: Vec<String>,
}

impl Answer {
    /// The answer as the pretty JSON document of docs/formats.md.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|_| "{}".to_string())
    }
}

/// A query compiled against a task: the precondition with the query's constants bound, and
/// the query's variable names.
struct Compiled {
    rule: CRule,
    /// For each task parameter: its variable number and the query's name for it.
    params: Vec<(u8, String)>,
    /// How many leading source literals pin a parameter to a query constant.
    npins: usize,
}

impl<'p> Model<'p> {
    /// Asks a query like `place_next_to(A, B)` (constants fix a parameter:
    /// `place_next_to(o3, B)`).
    pub fn query(&mut self, text: &str, want: Want) -> Result<Answer, QueryError> {
        let atom = parse_query(text).map_err(|items| {
            QueryError::Syntax(Diagnostics {
                sources: vec![SourceFile { name: "<query>".into(), text: text.into() }],
                items,
            })
        })?;
        let prog = self.prog;
        let Some(task) = prog.task(&atom.name) else {
            return Err(QueryError::UnknownTask {
                name: atom.name,
                known: prog.task_names().iter().map(|s| s.to_string()).collect(),
            });
        };
        if atom.args.len() != task.params.len() {
            return Err(QueryError::Arity {
                task: task.name.clone(),
                expected: task.params.len(),
                params: task.params.clone(),
                given: atom.args.len(),
            });
        }
        let deps = prog.task_dependencies(task);
        let missing: Vec<(String, String)> = self
            .missing_concepts
            .iter()
            .filter(|p| deps.contains(p))
            .map(|&p| {
                let pr = &prog.preds[p as usize];
                let d = match pr.kind {
                    PredKind::Anchored(d) => d.name(),
                    _ => "?",
                };
                (pr.name.clone(), d.to_string())
            })
            .collect();
        if !missing.is_empty() {
            return Err(QueryError::MissingConcepts { task: task.name.clone(), missing });
        }
        let warnings = self
            .missing_concepts
            .iter()
            .filter(|p| !deps.contains(p))
            .map(|&p| {
                format!(
                    "concept `{}` not in kb (declared anchored; not needed by this task)",
                    prog.preds[p as usize].name
                )
            })
            .collect();
        let c = self.compile(task, &atom.args);
        let found = self.solve(&c.rule, want);
        let bindings: Vec<Binding> =
            found.iter().map(|(env, s)| self.binding(task, &c, env, *s)).collect();
        let can_do = !bindings.is_empty();
        let explanation = (!can_do).then(|| self.explain(&c));
        Ok(Answer {
            version: 1,
            task: task.name.clone(),
            can_do,
            bindings,
            explanation,
            needs_demonstration: !can_do,
            warnings,
        })
    }

    fn compile(&mut self, task: &Task, args: &[Term]) -> Compiled {
        let mut rule = task.rule.clone();
        let mut params = Vec::new();
        let mut seen: FxHashMap<String, u8> = FxHashMap::default();
        let mut pins: Vec<(CLit, String)> = Vec::new();
        for (i, t) in args.iter().enumerate() {
            let Arg::Var(v) = task.rule.head[i] else { continue };
            let fixed = match t {
                Term::Var(n, _) => {
                    params.push((v, n.clone()));
                    match seen.get(n) {
                        Some(&w) => Some(Arg::Var(w)),
                        None => {
                            seen.insert(n.clone(), v);
                            None
                        }
                    }
                }
                Term::Wild(_) => {
                    params.push((v, task.params[i].clone()));
                    None
                }
                Term::Sym(s, _) => Some(Arg::Const(Val::sym(self.syms.intern(s)))),
                Term::Num(x, _) => Some(Arg::Const(Val::num(*x))),
            };
            if let Some(a) = fixed {
                let mut lit_args = [Arg::Any; super::value::MAX_ARITY];
                lit_args[0] = Arg::Var(v);
                lit_args[1] = a;
                pins.push((
                    CLit {
                        kind: LitKind::Cmp(CmpOp::Eq),
                        pred: 0,
                        arity: 2,
                        args: lit_args,
                        mask: 0,
                        src: 0,
                    },
                    format!("{} = {}", task.params[i], term_text(t)),
                ));
            }
        }
        // Pins (the query's constants) come first in source order: an explanation then speaks
        // of the pinned object (`yellow(o2)`), and near misses never drop a pin.
        let npins = pins.len();
        for (l, text) in pins.into_iter().rev() {
            rule.src_lits.insert(0, l);
            rule.lit_text.insert(0, text);
            rule.lit_spans.insert(0, rule.span.clone());
        }
        for (k, l) in rule.src_lits.iter_mut().enumerate() {
            l.src = k as u8;
        }
        super::plan::order_body(&mut rule, &self.prog.preds);
        self.ensure_indexes(&rule);
        Compiled { rule, params, npins }
    }

    /// The distinct bindings of the rule's head, best score first (ties by values).
    pub fn solve(&self, rule: &CRule, want: Want) -> Vec<(Env, f64)> {
        let head_vars: Vec<u8> = rule.head[..rule.head_arity]
            .iter()
            .filter_map(|a| if let Arg::Var(v) = a { Some(*v) } else { None })
            .collect();
        let key = |e: &Env| -> [Val; super::value::MAX_ARITY] {
            let mut k = [Val::NONE; super::value::MAX_ARITY];
            for (i, &v) in head_vars.iter().enumerate() {
                k[i] = e[v as usize];
            }
            k
        };
        let mut best: FxHashMap<[Val; super::value::MAX_ARITY], (Env, f64)> = FxHashMap::default();
        match want {
            Want::All if self.task_engine == TaskEngine::Crepe => {
                for (_, env) in super::meta::run(self, &[rule]) {
                    let s = self.env_score(rule, &env);
                    let e = best.entry(key(&env)).or_insert((env, s));
                    if s > e.1 {
                        *e = (env, s);
                    }
                }
            }
            Want::All => {
                // A task's precondition is one conjunctive query over complete facts (tasks
                // are not predicates, so never recursive): enumerate it top-down, storing no
                // partial bindings.
                let mut floor = -1.0;
                let _ = search(self, &rule.lits, &EMPTY_ENV, 1.0, &mut floor, &mut |env, s| {
                    let e = best.entry(key(env)).or_insert((*env, s));
                    if s > e.1 {
                        *e = (*env, s);
                    }
                    ControlFlow::Continue(-1.0)
                });
            }
            Want::Exists | Want::Limit(_) => {
                let k = if let Want::Limit(n) = want { n } else { 1 };
                if k == 0 {
                    return Vec::new();
                }
                let mut floor = 0.0;
                let _ = search(self, &rule.lits, &EMPTY_ENV, 1.0, &mut floor, &mut |env, s| {
                    let e = best.entry(key(env)).or_insert((*env, s));
                    if s > e.1 {
                        *e = (*env, s);
                    }
                    if want == Want::Exists {
                        return ControlFlow::Break(());
                    }
                    if best.len() > k {
                        // Drop the worst; the k-th best is the new floor.
                        let worst =
                            best.iter().min_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map(|(k, _)| *k);
                        if let Some(w) = worst {
                            best.remove(&w);
                        }
                    }
                    if best.len() >= k {
                        ControlFlow::Continue(
                            best.values().map(|x| x.1).fold(f64::INFINITY, f64::min),
                        )
                    } else {
                        ControlFlow::Continue(0.0)
                    }
                });
            }
        }
        // Best score first; ties in the order of the values' names (computed once each).
        let mut out: Vec<(Vec<String>, Env, f64)> = best
            .into_values()
            .map(|(e, s)| {
                (head_vars.iter().map(|&v| self.syms.show(e[v as usize])).collect(), e, s)
            })
            .collect();
        out.sort_by(|a, b| b.2.total_cmp(&a.2).then_with(|| a.0.cmp(&b.0)));
        if let Want::Limit(n) = want {
            out.truncate(n);
        }
        out.into_iter().map(|(_, e, s)| (e, s)).collect()
    }

    /// Score of a complete binding: product of the scores of its positive facts.
    pub fn env_score(&self, rule: &CRule, env: &Env) -> f64 {
        rule.lits
            .iter()
            .filter(|l| l.kind == LitKind::Base)
            .map(|l| {
                self.facts[l.pred as usize].get(&instantiate(&l.args, env)).copied().unwrap_or(0.0)
            })
            .product()
    }

    fn binding(&self, task: &Task, c: &Compiled, env: &Env, score: f64) -> Binding {
        let vars =
            c.params.iter().map(|(v, n)| (n.clone(), self.syms.show(env[*v as usize]))).collect();
        let plan = task
            .plan
            .iter()
            .map(|s| {
                let args: Vec<String> = s
                    .args
                    .iter()
                    .map(|a| match a {
                        PlanArg::Var(v) => self.syms.show(env[*v as usize]),
                        PlanArg::Const(x) => self.syms.show(*x),
                    })
                    .collect();
                format!("{}({})", s.action, args.join(", "))
            })
            .collect();
        let steps = task
            .plan
            .iter()
            .map(|s| Step {
                action: s.action,
                args: s
                    .args
                    .iter()
                    .map(|a| {
                        let v = match a {
                            PlanArg::Var(v) => env[*v as usize],
                            PlanArg::Const(x) => *x,
                        };
                        match v.as_f64() {
                            Some(x) => StepArg::Number(x),
                            None => StepArg::Symbol(self.syms.show(v)),
                        }
                    })
                    .collect(),
                via: s.via.clone(),
            })
            .collect();
        let subtasks = task
            .calls
            .iter()
            .map(|call| SubtaskCall {
                task: call.task.clone(),
                args: call.args.iter().map(|a| self.syms.show(plan_val(a, env))).collect(),
                steps: call.steps.clone(),
            })
            .collect();
        let mut grounding = Vec::new();
        self.ground_rule(&c.rule, env, 0, &mut grounding);
        Binding { vars, score, plan, grounding, subtasks, steps }
    }

    /// The anchored facts a complete binding of `rule` rests on, through the best derivation
    /// of every derived fact it uses.
    pub fn ground_rule(&self, rule: &CRule, env: &Env, depth: usize, out: &mut Vec<Grounding>) {
        if depth > 64 {
            return;
        }
        for l in &rule.src_lits {
            if !matches!(l.kind, LitKind::Base | LitKind::Rec) {
                continue;
            }
            let t = instantiate(&l.args, env);
            match self.origin.get(&(l.pred, t)) {
                Some(Origin::Anchored { domain, typicality }) => {
                    let g = Grounding {
                        symbol: self.prog.preds[l.pred as usize].name.clone(),
                        domain: domain.name().to_string(),
                        object: self.syms.show(t[0]),
                        typicality: *typicality,
                    };
                    if !out.contains(&g) {
                        out.push(g);
                    }
                }
                Some(Origin::Derived { rule, env }) => {
                    self.ground_rule(&self.prog.rules[*rule as usize], env, depth + 1, out);
                }
                _ => {}
            }
        }
    }

    /// Renders a literal with the given variable names, values taken from `env` where bound.
    fn render(&self, rule: &CRule, l: &CLit, names: &[String], env: &Env) -> String {
        let show = |a: &Arg| match a {
            Arg::Var(v) => {
                let x = env[*v as usize];
                if x.is_none() {
                    names[*v as usize].clone()
                } else {
                    self.syms.show(x)
                }
            }
            Arg::Const(c) => self.syms.show(*c),
            Arg::Any => "_".to_string(),
        };
        let _ = rule;
        match l.kind {
            LitKind::Cmp(op) => format!("{} {} {}", show(&l.args[0]), op.text(), show(&l.args[1])),
            _ => {
                let name = &self.prog.preds[l.pred as usize].name;
                let args: Vec<String> = l.args[..l.arity as usize].iter().map(show).collect();
                let neg =
                    if matches!(l.kind, LitKind::Neg | LitKind::NegLazy(_)) { "not " } else { "" };
                if args.is_empty() {
                    format!("{neg}{name}")
                } else {
                    format!("{neg}{name}({})", args.join(", "))
                }
            }
        }
    }

    fn explain(&mut self, c: &Compiled) -> Explanation {
        let rule = &c.rule;
        let mut names = rule.var_names.clone();
        for (v, n) in &c.params {
            names[*v as usize] = n.clone();
        }
        let n = rule.src_lits.len();
        // The pinned values, so that literals render with them (`yellow(o2)`).
        let mut pinned = EMPTY_ENV;
        for l in &rule.src_lits[..c.npins] {
            if let (Arg::Var(v), Arg::Const(x)) = (l.args[0], l.args[1]) {
                pinned[v as usize] = x;
            } else if let (Arg::Var(v), Arg::Var(w)) = (l.args[0], l.args[1]) {
                names[v as usize] = names[w as usize].clone();
            }
        }
        // Source-order prefixes: the first after which nothing survives.
        let mut literal = String::new();
        let mut survivors = 1u64;
        let mut prev_evaluable: Vec<usize> = Vec::new();
        for k in 1..=n {
            let ev = evaluable(&rule.src_lits[..k], rule.var_names.len());
            if ev == prev_evaluable {
                continue;
            }
            let count = self.count_lits(rule, &ev);
            if count == 0 {
                let newly: Vec<usize> =
                    ev.iter().copied().filter(|i| !prev_evaluable.contains(i)).collect();
                let pick = if newly.contains(&(k - 1)) {
                    k - 1
                } else {
                    newly.first().copied().unwrap_or(k - 1)
                };
                literal = self.render(rule, &rule.src_lits[pick], &names, &pinned);
                break;
            }
            survivors = count;
            prev_evaluable = ev;
        }
        // Near misses: drop each literal in turn.
        let object_pred = self.prog.pred_id("object").unwrap_or(0);
        let head_vars: Vec<u8> = c.params.iter().map(|p| p.0).collect();
        let mut misses: Vec<NearMiss> = Vec::new();
        for i in c.npins..n {
            let mut lits: Vec<CLit> = rule
                .src_lits
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, l)| *l)
                .collect();
            let mut bound = bound_vars(&lits, rule.var_names.len());
            // Task variables left unconstrained range over the scene's objects.
            for &v in &head_vars {
                if !bound[v as usize] {
                    let mut args = [Arg::Any; super::value::MAX_ARITY];
                    args[0] = Arg::Var(v);
                    lits.push(CLit {
                        kind: LitKind::Base,
                        pred: object_pred,
                        arity: 1,
                        args,
                        mask: 0,
                        src: 255,
                    });
                    bound[v as usize] = true;
                }
            }
            if !safe(&lits, &bound) {
                continue;
            }
            let mut r2 = rule.clone();
            r2.src_lits = lits;
            super::plan::order_body(&mut r2, &self.prog.preds);
            self.ensure_indexes(&r2);
            let dropped = rule.src_lits[i];
            let mut found: Vec<(Env, f64)> = Vec::new();
            let mut floor = 0.0;
            let key = |e: &Env| -> Vec<Val> { head_vars.iter().map(|&v| e[v as usize]).collect() };
            let model: &Model<'_> = self;
            let _ = search(model, &r2.lits, &EMPTY_ENV, 1.0, &mut floor, &mut |env, s| {
                if let Some(x) = found.iter_mut().find(|x| key(&x.0) == key(env)) {
                    if s > x.1 {
                        *x = (*env, s);
                    }
                } else {
                    found.push((*env, s));
                }
                found.sort_by(|a, b| b.1.total_cmp(&a.1));
                found.truncate(MAX_CLOSEST);
                ControlFlow::Continue(if found.len() >= MAX_CLOSEST {
                    found[MAX_CLOSEST - 1].1
                } else {
                    0.0
                })
            });
            for (env, s) in found {
                let mut e = env;
                for v in e.iter_mut().skip(rule.var_names.len()) {
                    *v = Val::NONE;
                }
                let missing = self.render(rule, &dropped, &names, &e);
                let object = dropped.args[..dropped.arity as usize]
                    .iter()
                    .filter_map(|a| match a {
                        Arg::Var(v) => Some(e[*v as usize]),
                        Arg::Const(c) => Some(*c),
                        Arg::Any => None,
                    })
                    .find(|v| self.object_of(*v).is_some())
                    .or_else(|| head_vars.first().map(|&v| e[v as usize]))
                    .map(|v| self.syms.show(v))
                    .unwrap_or_default();
                let vars = c
                    .params
                    .iter()
                    .map(|(v, n)| (n.clone(), self.syms.show(e[*v as usize])))
                    .collect();
                let missing_typicality = match (
                    dropped.kind,
                    self.prog.preds.get(dropped.pred as usize).map(|p| p.kind),
                ) {
                    (LitKind::Base, Some(PredKind::Anchored(_))) => self
                        .graded
                        .get(&(dropped.pred, super::model::arg_val(&dropped.args[0], &e)))
                        .copied(),
                    _ => None,
                };
                misses.push(NearMiss {
                    object,
                    vars,
                    missing: vec![missing],
                    typicality: s,
                    missing_typicality,
                });
            }
        }
        misses.sort_by(|a, b| {
            b.typicality
                .total_cmp(&a.typicality)
                .then_with(|| a.vars.cmp(&b.vars))
                .then_with(|| a.missing.cmp(&b.missing))
        });
        misses.dedup_by(|a, b| a.vars == b.vars && a.missing == b.missing);
        misses.truncate(MAX_CLOSEST);
        Explanation { literal, survivors, closest: misses }
    }

    fn count_lits(&mut self, rule: &CRule, which: &[usize]) -> u64 {
        let mut r2 = rule.clone();
        r2.src_lits = which.iter().map(|&i| rule.src_lits[i]).collect();
        super::plan::order_body(&mut r2, &self.prog.preds);
        self.ensure_indexes(&r2);
        super::topdown::count(self, &r2.lits, SURVIVOR_CAP)
    }
}

fn plan_val(a: &PlanArg, env: &Env) -> Val {
    match a {
        PlanArg::Var(v) => env[*v as usize],
        PlanArg::Const(x) => *x,
    }
}

fn term_text(t: &Term) -> String {
    match t {
        Term::Var(n, _) | Term::Sym(n, _) => n.clone(),
        Term::Wild(_) => "_".into(),
        Term::Num(x, _) => x.to_string(),
    }
}

/// Variables bound by the positive literals (and `=` chains) of `lits`.
fn bound_vars(lits: &[CLit], nvars: usize) -> Vec<bool> {
    super::program::bound_vars(lits, nvars.max(MAX_VARS))
}

fn lit_safe(l: &CLit, bound: &[bool]) -> bool {
    l.args[..l.arity as usize].iter().all(|a| match a {
        Arg::Var(v) => bound[*v as usize],
        _ => true,
    })
}

fn safe(lits: &[CLit], bound: &[bool]) -> bool {
    lits.iter().all(|l| {
        !matches!(l.kind, LitKind::Neg | LitKind::NegLazy(_) | LitKind::Cmp(_))
            || lit_safe(l, bound)
    })
}

/// Indices of the literals of a prefix that can be evaluated within it (their variables bound
/// by the prefix's positive literals).
fn evaluable(prefix: &[CLit], nvars: usize) -> Vec<usize> {
    let bound = bound_vars(prefix, nvars);
    (0..prefix.len())
        .filter(|&i| {
            let l = &prefix[i];
            matches!(l.kind, LitKind::Base | LitKind::Rec | LitKind::Lazy(_)) || lit_safe(l, &bound)
        })
        .collect()
}

impl Model<'_> {
    /// Grounding inspection of a symbol (docs/formats.md `ground`): its domain, what the concept
    /// knowledge says of it (prototype, region, points — via [`super::concepts::Concepts::describe`])
    /// and the scene objects or motions it holds for, with their typicality. `None` if the
    /// symbol is not an anchored predicate of the program.
    pub fn ground(
        &self,
        symbol: &str,
        concepts: &dyn super::concepts::Concepts,
    ) -> Option<serde_json::Value> {
        let p = self.prog.pred_id(symbol)?;
        let PredKind::Anchored(d) = self.prog.preds[p as usize].kind else { return None };
        let mut holds: Vec<(String, f64)> =
            self.facts[p as usize].iter().map(|(t, s)| (self.syms.show(t[0]), *s)).collect();
        holds.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        let mut doc = serde_json::json!({
            "version": 1,
            "symbol": symbol,
            "domain": d.name(),
            "in_kb": concepts.has(d.name(), symbol),
            "holds_for": holds.iter().map(|(o, t)| serde_json::json!({"object": o, "typicality": t})).collect::<Vec<_>>(),
        });
        if let (Some(extra), Some(obj)) = (concepts.describe(d.name(), symbol), doc.as_object_mut())
        {
            if let Some(e) = extra.as_object() {
                for (k, v) in e {
                    obj.insert(k.clone(), v.clone());
                }
            }
        }
        Some(doc)
    }
}

/// A diagnostic list for a query's own text (used by the CLI for a bad query).
pub fn query_diagnostics(text: &str, items: Vec<Diagnostic>) -> Diagnostics {
    Diagnostics { sources: vec![SourceFile { name: "<query>".into(), text: text.into() }], items }
}

/// Values shown by name, for tests and tools: every fact of a predicate, sorted.
pub fn facts_of(model: &Model<'_>, pred: &str) -> Vec<(Vec<String>, f64)> {
    let Some(p) = model.prog.pred_id(pred) else { return Vec::new() };
    let arity = model.prog.preds[p as usize].arity;
    let mut v: Vec<(Vec<String>, f64)> = model.facts[p as usize]
        .iter()
        .map(|(t, s)| (t[..arity].iter().map(|x| model.syms.show(*x)).collect(), *s))
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

/// A binding's variables as a sorted map (for comparisons in tests).
pub fn vars_map(b: &Binding) -> BTreeMap<String, String> {
    b.vars.iter().cloned().collect()
}
