//! Why a task cannot be done, independent of the join order the planner chose: the first
//! literal (in source order) after which no binding survives, how many survive before it, and
//! the near misses — the best bindings failing exactly one literal.

use std::ops::ControlFlow;

use super::answer::{Explanation, NearMiss, MAX_CLOSEST, SURVIVOR_CAP};
use super::bind::arg_val;
use super::ir::{Aggregate, Arg, CLit, CRule, LitKind, PredKind};
use super::model::Model;
use super::plan::order_body;
use super::topdown::{count, search};
use super::value::{Val, MAX_ARITY, MAX_VARS};

/// A query compiled against a task: the precondition with the query's constants bound, and
/// the query's variable names.
pub(crate) struct CompiledQuery {
    pub(crate) rule: CRule,
    /// For each task parameter: its variable number and the query's name for it.
    pub(crate) params: Vec<(u8, String)>,
    /// How many leading source literals pin a parameter to a query constant.
    pub(crate) npins: usize,
}

impl CompiledQuery {
    /// The names literals are rendered with (the query's for its variables), and the pinned
    /// values, so that literals render with them (`yellow(o2)`).
    fn names_and_pins<const V: usize>(&self) -> (Vec<String>, [Val; V]) {
        let mut names = self.rule.var_names.clone();
        for (v, n) in &self.params {
            names[*v as usize] = n.clone();
        }
        let mut pinned = [Val::NONE; V];
        for l in &self.rule.src_lits[..self.npins] {
            if let (Arg::Var(v), Arg::Const(x)) = (l.args[0], l.args[1]) {
                pinned[v as usize] = x;
            } else if let (Arg::Var(v), Arg::Var(w)) = (l.args[0], l.args[1]) {
                names[v as usize] = names[w as usize].clone();
            }
        }
        (names, pinned)
    }

    /// The task's parameters' variable numbers.
    fn head_vars(&self) -> Vec<u8> {
        self.params.iter().map(|p| p.0).collect()
    }
}

impl Model<'_> {
    /// Why the compiled query has no binding (on bindings of `V` variables, at least the
    /// query's).
    pub(crate) fn explain<const V: usize>(&mut self, c: &CompiledQuery) -> Explanation {
        let (names, pinned) = c.names_and_pins::<V>();
        let (literal, survivors) = self.first_dead_end(&c.rule, &names, &pinned);
        let mut misses: Vec<NearMiss> = Vec::new();
        for i in c.npins..c.rule.src_lits.len() {
            misses.extend(self.near_misses::<V>(c, i, &names));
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

    /// Source-order prefixes: the first literal after which nothing survives, rendered, and
    /// how many bindings satisfy the literals before it.
    fn first_dead_end<const V: usize>(
        &mut self,
        rule: &CRule,
        names: &[String],
        pinned: &[Val; V],
    ) -> (String, u64) {
        let mut survivors = 1u64;
        let mut prev_evaluable: Vec<usize> = Vec::new();
        for k in 1..=rule.src_lits.len() {
            let ev = evaluable(&rule.src_lits[..k], rule.var_names.len(), &self.prog.aggs);
            if ev == prev_evaluable {
                continue;
            }
            let count = self.count_lits::<V>(rule, &ev);
            if count == 0 {
                let newly: Vec<usize> =
                    ev.iter().copied().filter(|i| !prev_evaluable.contains(i)).collect();
                let pick = if newly.contains(&(k - 1)) {
                    k - 1
                } else {
                    newly.first().copied().unwrap_or(k - 1)
                };
                return (self.render(&rule.src_lits[pick], names, pinned, rule.file), survivors);
            }
            survivors = count;
            prev_evaluable = ev;
        }
        (String::new(), survivors)
    }

    /// The best bindings of the precondition without its literal `i`, as near misses.
    fn near_misses<const V: usize>(
        &mut self,
        c: &CompiledQuery,
        i: usize,
        names: &[String],
    ) -> Vec<NearMiss> {
        let rule = &c.rule;
        let Some(r2) = self.without_literal(c, i) else { return Vec::new() };
        let head_vars = c.head_vars();
        let mut found: Vec<([Val; V], f64)> = Vec::new();
        let mut floor = 0.0;
        let key = |e: &[Val; V]| -> Vec<Val> { head_vars.iter().map(|&v| e[v as usize]).collect() };
        let model: &Model<'_> = self;
        let _ = search(model, &r2.lits, &[Val::NONE; V], 1.0, &mut floor, &mut |env, s| {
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
        let dropped = rule.src_lits[i];
        found
            .into_iter()
            .map(|(mut e, s)| {
                for v in e.iter_mut().skip(rule.var_names.len()) {
                    *v = Val::NONE;
                }
                self.near_miss(c, &dropped, names, &e, s)
            })
            .collect()
    }

    /// The precondition without its literal `i`, planned and indexed; task variables it
    /// leaves unconstrained range over the scene's objects. `None` if it is not safe.
    fn without_literal(&mut self, c: &CompiledQuery, i: usize) -> Option<CRule> {
        let rule = &c.rule;
        let object_pred = self.prog.pred_id("object").unwrap_or(0);
        let mut lits: Vec<CLit> =
            rule.src_lits.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, l)| *l).collect();
        let mut bound = bound_vars(&lits, rule.var_names.len(), &self.prog.aggs);
        for v in c.head_vars() {
            if !bound[v as usize] {
                let mut args = [Arg::Any; MAX_ARITY];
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
        if !safe(&lits, &bound, &self.prog.aggs) {
            return None;
        }
        let mut r2 = rule.clone();
        r2.src_lits = lits;
        order_body(&mut r2, &self.prog.preds, &self.prog.aggs);
        self.ensure_indexes(&r2);
        Some(r2)
    }

    /// A binding `e` (score `s`) that satisfies everything but `dropped`, as a near miss.
    fn near_miss<const V: usize>(
        &self,
        c: &CompiledQuery,
        dropped: &CLit,
        names: &[String],
        e: &[Val; V],
        s: f64,
    ) -> NearMiss {
        let missing = self.render(dropped, names, e, c.rule.file);
        let object = dropped.args[..dropped.arity as usize]
            .iter()
            .filter_map(|a| match a {
                Arg::Var(v) => Some(e[*v as usize]),
                Arg::Const(c) => Some(*c),
                Arg::Any => None,
            })
            .find(|v| self.object_of(*v).is_some())
            .or_else(|| c.params.first().map(|p| e[p.0 as usize]))
            .map(|v| self.syms.show(v))
            .unwrap_or_default();
        let vars =
            c.params.iter().map(|(v, n)| (n.clone(), self.syms.show(e[*v as usize]))).collect();
        let missing_typicality =
            match (dropped.kind, self.prog.preds.get(dropped.pred as usize).map(|p| p.kind)) {
                (LitKind::Base, Some(PredKind::Anchored(_))) => {
                    self.graded.get(&(dropped.pred, arg_val(&dropped.args[0], e))).copied()
                }
                _ => None,
            };
        NearMiss { object, vars, missing: vec![missing], typicality: s, missing_typicality }
    }

    /// Renders a literal with the given variable names, values taken from `env` where bound.
    /// An unbound fresh variable (`#start-end`, an expression's or aggregate's value) is shown
    /// as the source text it stands for, in `file`.
    fn render<const V: usize>(
        &self,
        l: &CLit,
        names: &[String],
        env: &[Val; V],
        file: usize,
    ) -> String {
        let written = |name: &str| -> Option<String> {
            let (a, b) = name.strip_prefix('#')?.split_once('-')?;
            let span = a.parse::<usize>().ok()?..b.parse::<usize>().ok()?;
            Some(self.prog.sources.get(file)?.text.get(span)?.trim().to_string())
        };
        let show = |a: &Arg| match a {
            Arg::Var(v) => {
                let x = env[*v as usize];
                if x.is_none() {
                    let name = &names[*v as usize];
                    written(name).unwrap_or_else(|| name.clone())
                } else {
                    self.syms.show(x)
                }
            }
            Arg::Const(c) => self.syms.show(*c),
            Arg::Any => "_".to_string(),
        };
        match l.kind {
            LitKind::Cmp(op) => format!("{} {} {}", show(&l.args[0]), op.text(), show(&l.args[1])),
            LitKind::Arith(op) => format!(
                "{} = {} {} {}",
                show(&l.args[0]),
                show(&l.args[1]),
                op.text(),
                show(&l.args[2])
            ),
            LitKind::Agg(_) => {
                let text = self.prog.aggs.get(l.pred as usize).map_or("", |a| a.text.as_str());
                format!("{} = {text}", show(&l.args[0]))
            }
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

    /// How many bindings satisfy the literals `which` of the rule (up to [`SURVIVOR_CAP`]).
    fn count_lits<const V: usize>(&mut self, rule: &CRule, which: &[usize]) -> u64 {
        let mut r2 = rule.clone();
        r2.src_lits = which.iter().map(|&i| rule.src_lits[i]).collect();
        order_body(&mut r2, &self.prog.preds, &self.prog.aggs);
        self.ensure_indexes(&r2);
        count::<V>(self, &r2.lits, SURVIVOR_CAP)
    }
}

/// Variables bound by the positive literals (and `=` chains) of `lits`.
fn bound_vars(lits: &[CLit], nvars: usize, aggs: &[Aggregate]) -> Vec<bool> {
    super::plan::bound_vars(lits, nvars.max(MAX_VARS), aggs)
}

/// Whether a test's variables are bound (an aggregate's: its group keys).
fn lit_safe(l: &CLit, bound: &[bool], aggs: &[Aggregate]) -> bool {
    if let LitKind::Agg(_) = l.kind {
        return super::plan::aggregate_ready(l, bound, aggs);
    }
    l.args[..l.arity as usize].iter().all(|a| match a {
        Arg::Var(v) => bound[*v as usize],
        _ => true,
    })
}

fn safe(lits: &[CLit], bound: &[bool], aggs: &[Aggregate]) -> bool {
    lits.iter().all(|l| {
        !matches!(
            l.kind,
            LitKind::Neg
                | LitKind::NegLazy(_)
                | LitKind::Cmp(_)
                | LitKind::Arith(_)
                | LitKind::Agg(_)
        ) || lit_safe(l, bound, aggs)
    })
}

/// Indices of the literals of a prefix that can be evaluated within it (their variables bound
/// by the prefix's positive literals).
fn evaluable(prefix: &[CLit], nvars: usize, aggs: &[Aggregate]) -> Vec<usize> {
    let bound = bound_vars(prefix, nvars, aggs);
    (0..prefix.len())
        .filter(|&i| {
            let l = &prefix[i];
            matches!(l.kind, LitKind::Base | LitKind::Rec | LitKind::Lazy(_))
                || lit_safe(l, &bound, aggs)
        })
        .collect()
}
