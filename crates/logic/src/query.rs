//! Queries: "can you do task X in this scene?" — the bindings of the task's variables ranked by
//! typicality, each with its plan instantiated and its grounding; or, when there is none, the
//! explanation (the first literal with no solution, the survivors before it, the near misses).

use std::collections::BTreeMap;

use rustc_hash::FxHashMap;

use super::ast::{CmpOp, Term};
use super::bind::widen;
use super::diag::Diagnostics;
use super::explain::CompiledQuery;
use super::ir::{Arg, CLit, LitKind, PlanArg, PredKind, Task};
use super::model::Model;
use super::parse::parse_query;
use super::plan::order_body;
use super::situation::Concepts;
use super::value::{Val, WideEnv, MAX_ARITY, MAX_VARS, NARROW_VARS};

pub use super::answer::{
    call_text, AnchoredFact, Answer, Binding, Explanation, NearMiss, PrimitiveStep, StepArg,
    SubtaskCall, MAX_CLOSEST, SURVIVOR_CAP,
};
pub use super::solve::{Solutions, TaskEngine, Want};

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
    /// Evaluating the query divided by zero or overflowed, or found more bindings of the
    /// task's body than the evaluation's bound ([`super::model::ModelError::Limit`]).
    #[error("{0}")]
    Arithmetic(super::model::ModelError),
    /// No relation (predicate) of that name.
    #[error("unknown relation `{name}`{}", suggestion.as_ref().map(|s| format!("; did you mean `{s}`?")).unwrap_or_default())]
    UnknownRelation {
        /// The name asked for.
        name: String,
        /// The closest known relation or task name.
        suggestion: Option<String>,
    },
    /// A relation asked with another number of arguments than it has.
    #[error("relation `{relation}` has {expected} argument{}, the query gives {given}", if *expected == 1 { "" } else { "s" })]
    RelationArity {
        /// The relation.
        relation: String,
        /// Its arity.
        expected: usize,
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

/// A query's best complete binding (on the wide binding, whatever the task's) and its score.
pub(crate) type Best = (WideEnv, f64);

/// A task's query answered: its bindings, or why there is none; and the best binding.
struct Solved {
    bindings: Vec<Binding>,
    explanation: Option<Explanation>,
    best: Option<Best>,
}

impl Model<'_> {
    /// Asks a query like `place_next_to(A, B)` (constants fix a parameter:
    /// `place_next_to(o3, B)`); every binding is enumerated by the default [`TaskEngine`].
    pub fn query(&mut self, text: &str, want: Want) -> Result<Answer, QueryError> {
        self.query_with(text, want, TaskEngine::default())
    }

    /// Like [`Model::query`], with `engine` enumerating every binding for [`Want::All`].
    pub fn query_with(
        &mut self,
        text: &str,
        want: Want,
        engine: TaskEngine,
    ) -> Result<Answer, QueryError> {
        self.query_found(text, want, engine).map(|(answer, ..)| answer)
    }

    /// Like [`Model::query_with`], also returning the compiled query and the best complete
    /// binding found (on the wide binding, whatever the task's), from which the answer's
    /// first binding was built: what a proof of the best answer starts from, without solving
    /// the task again.
    pub(crate) fn query_found(
        &mut self,
        text: &str,
        want: Want,
        engine: TaskEngine,
    ) -> Result<(Answer, CompiledQuery, Option<Best>), QueryError> {
        let atom = parse_query(text).map_err(QueryError::Syntax)?;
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
        let warnings = self.concept_warnings(task)?;
        let c = self.compile(task, &atom.args);
        let Solved { bindings, explanation, best } = if c.rule.wide {
            self.answer_at::<MAX_VARS>(task, &c, want, engine)?
        } else {
            self.answer_at::<NARROW_VARS>(task, &c, want, engine)?
        };
        let can_do = !bindings.is_empty();
        let answer = Answer {
            version: 1,
            task: task.name.clone(),
            can_do,
            bindings,
            explanation,
            needs_demonstration: !can_do,
            warnings,
        };
        Ok((answer, c, best))
    }

    /// The query's bindings on bindings of `V` variables (at least the task's), or the
    /// explanation when there is none; and the best binding, widened.
    fn answer_at<const V: usize>(
        &mut self,
        task: &Task,
        c: &CompiledQuery,
        want: Want,
        engine: TaskEngine,
    ) -> Result<Solved, QueryError> {
        let found = self.solve_at::<V>(&c.rule, want, engine);
        if let Some(e) = self.take_arith_fault() {
            return Err(QueryError::Arithmetic(e));
        }
        if let Some(e) = self.take_bound_error() {
            return Err(QueryError::Arithmetic(e));
        }
        let bindings: Vec<Binding> =
            found.iter().map(|(env, s)| self.binding(task, c, env, *s)).collect();
        let explanation = bindings.is_empty().then(|| self.explain::<V>(c));
        let best = found.first().map(|(e, s)| (widen(e), *s));
        Ok(Solved { bindings, explanation, best })
    }

    /// Refuses a task resting on concepts the knowledge base lacks; the warnings for the
    /// missing concepts it does not need.
    fn concept_warnings(&self, task: &Task) -> Result<Vec<String>, QueryError> {
        let prog = self.prog;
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
        Ok(self
            .missing_concepts
            .iter()
            .filter(|p| !deps.contains(p))
            .map(|&p| {
                format!(
                    "concept `{}` not in kb (declared anchored; not needed by this task)",
                    prog.preds[p as usize].name
                )
            })
            .collect())
    }

    /// The task's precondition with the query's constants pinned (`Param = const` literals
    /// first), planned and indexed.
    pub(crate) fn compile(&mut self, task: &Task, args: &[Term]) -> CompiledQuery {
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
                let mut lit_args = [Arg::Any; MAX_ARITY];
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
                    format!("{} = {}", task.params[i], t.text()),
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
        order_body(&mut rule, &self.prog.preds, &self.prog.aggs);
        self.ensure_indexes(&rule);
        CompiledQuery { rule, params, npins }
    }

    /// A binding of the query as answered: its variables, plan, subtasks and grounding.
    fn binding<const V: usize>(
        &self,
        task: &Task,
        c: &CompiledQuery,
        env: &[Val; V],
        score: f64,
    ) -> Binding {
        let vars =
            c.params.iter().map(|(v, n)| (n.clone(), self.syms.show(env[*v as usize]))).collect();
        let plan = task
            .plan
            .iter()
            .map(|s| {
                // One string per step, written in place.
                let mut text = String::with_capacity(s.action.len() + 8 * s.args.len() + 2);
                text.push_str(s.action);
                text.push('(');
                for (k, a) in s.args.iter().enumerate() {
                    if k > 0 {
                        text.push_str(", ");
                    }
                    self.syms.write_val(&mut text, plan_val(a, env));
                }
                text.push(')');
                text
            })
            .collect();
        let steps = task
            .plan
            .iter()
            .map(|s| PrimitiveStep {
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
        self.ground_rule(&c.rule, env, &mut grounding);
        Binding { vars, score, plan, grounding, subtasks, steps }
    }
}

fn plan_val<const V: usize>(a: &PlanArg, env: &[Val; V]) -> Val {
    match a {
        PlanArg::Var(v) => env[*v as usize],
        PlanArg::Const(x) => *x,
    }
}

impl Model<'_> {
    /// Grounding inspection of a symbol (docs/formats.md `ground`): its domain, what the concept
    /// knowledge says of it (prototype, region, points — via [`Concepts::describe`])
    /// and the scene objects or motions it holds for, with their typicality. `None` if the
    /// symbol is not an anchored predicate of the program.
    pub fn ground(&self, symbol: &str, concepts: &dyn Concepts) -> Option<serde_json::Value> {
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

/// Values shown by name, for tests and tools: every fact of a predicate, sorted.
pub fn facts_of(model: &Model<'_>, pred: &str) -> Vec<(Vec<String>, f64)> {
    let Some(p) = model.prog.pred_id(pred) else { return Vec::new() };
    let mut v: Vec<(Vec<String>, f64)> = model.facts[p as usize]
        .iter()
        .map(|(t, s)| (model.fact_args(p, t).iter().map(|x| model.syms.show(*x)).collect(), *s))
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

/// A binding's variables as a sorted map (for comparisons in tests).
pub fn vars_map(b: &Binding) -> BTreeMap<String, String> {
    b.vars.iter().cloned().collect()
}
