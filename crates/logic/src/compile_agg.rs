//! Aggregates at load time: each one's group keys (Soufflé's rule: the variables of its body
//! that also occur outside it) and its safety — keys bound outside, the aggregated value
//! bound inside, every test of its body bound — and the safety of a conjunction's tests,
//! which rules and aggregate bodies share.

use std::collections::BTreeSet;

use super::ast::{Literal, Span, Term};
use super::diag::{DiagKind, Diagnostic};
use super::ir::{Aggregate, Arg, CLit, LitKind};
use super::plan::{aggregate_ready, bound_from};
use super::value::MAX_ARITY;

/// The variables a literal names as itself: its arguments (an aggregate's: its result only).
fn lit_vars(l: &CLit) -> impl Iterator<Item = u8> + '_ {
    l.args[..l.arity as usize].iter().filter_map(|a| match a {
        Arg::Var(v) => Some(*v),
        _ => None,
    })
}

/// Every variable an aggregate's body and target name, nested aggregates' included.
fn all_vars(aggs: &[Aggregate], agg: u32, out: &mut BTreeSet<u8>) {
    let a = &aggs[agg as usize];
    if let Some(Arg::Var(v)) = a.target {
        out.insert(v);
    }
    for l in &a.src_lits {
        out.extend(lit_vars(l));
        if let LitKind::Agg(_) = l.kind {
            all_vars(aggs, l.pred, out);
        }
    }
}

/// Sets the group keys of the aggregates of a rule's body (and of theirs, nested): the
/// variables of an aggregate that occur outside it — in the head, in the other literals of
/// its conjunction (an aggregate's result included) or in the conjunctions around it.
pub(crate) fn assign_keys(aggs: &mut [Aggregate], lits: &[CLit], head: &[Arg; MAX_ARITY]) {
    let outside: BTreeSet<u8> = head
        .iter()
        .filter_map(|a| match a {
            Arg::Var(v) => Some(*v),
            _ => None,
        })
        .collect();
    assign_in(aggs, lits, &outside);
}

fn assign_in(aggs: &mut [Aggregate], scope: &[CLit], outside: &BTreeSet<u8>) {
    let mut here = outside.clone();
    for l in scope {
        here.extend(lit_vars(l));
    }
    for l in scope.iter().filter(|l| matches!(l.kind, LitKind::Agg(_))) {
        let mut all = BTreeSet::new();
        all_vars(aggs, l.pred, &mut all);
        let a = &mut aggs[l.pred as usize];
        a.keys = all.intersection(&here).copied().collect();
        let mut inner = here.clone();
        if let Some(Arg::Var(v)) = a.target {
            inner.insert(v);
        }
        let sub = a.src_lits.clone();
        assign_in(aggs, &sub, &inner);
    }
}

/// Checks the aggregates of a conjunction (`body` as written, `lits` compiled, in the same
/// order), `init` the variables bound before it: each one's keys bound by the conjunction
/// without it, its target and every test of its body bound inside; then their bodies'
/// aggregates, recursively.
pub(crate) fn check_aggregates(
    diags: &mut Vec<Diagnostic>,
    aggs: &[Aggregate],
    file: usize,
    body: &[Literal],
    lits: &[CLit],
    init: Vec<bool>,
    names: &[String],
) {
    let bound = bound_from(lits, init, aggs);
    for (l, src) in lits.iter().zip(body) {
        let (LitKind::Agg(func), Literal::Agg { target, body: sub, span, .. }) = (l.kind, src)
        else {
            continue;
        };
        let agg = &aggs[l.pred as usize];
        if !aggregate_ready(l, &bound, aggs) {
            for &k in agg.keys.iter().filter(|&&k| !bound[k as usize]) {
                let name = &names[k as usize];
                let msg = format!(
                    "`{name}` occurs inside and outside the aggregate but is bound only inside \
                     it: an aggregate binds nothing outside it but its result"
                );
                let hint = Some(format!(
                    "bind `{name}` outside the aggregate (e.g. `object({name}), N = count : {{ … }}`), \
                     or rename it inside the aggregate to make it the aggregate's own"
                ));
                err(diags, file, span.clone(), msg, "group key not bound", hint);
            }
            continue;
        }
        let mut inner = bound.clone();
        for (v, b) in inner.iter_mut().enumerate() {
            // Inside, only the keys are bound at the start (the others are the aggregate's own).
            *b = agg.keys.contains(&(v as u8));
        }
        let inner_bound = bound_from(&agg.src_lits, inner.clone(), aggs);
        let target = match target {
            Some(Term::Wild(s)) => Some(("_".to_string(), s.clone())),
            // A fresh variable (`#…`) is an expression's value: its steps are checked below.
            Some(Term::Var(n, s)) if !n.starts_with('#') => Some((n.clone(), s.clone())),
            _ => None,
        };
        if let (Some(Arg::Var(v)), Some((n, s))) = (agg.target, target) {
            if n == "_" {
                let msg =
                    format!("`{} _` aggregates nothing: `_` is a fresh variable", func.name());
                let hint =
                    Some(format!("name the value, e.g. `{} W : {{ weight(X, W) }}`", func.name()));
                err(diags, file, s.clone(), msg, "anonymous variable", hint);
            } else if !inner_bound[v as usize] {
                let what = func.name();
                let msg = format!(
                    "aggregate over an unbound variable: `{what} {n}` needs `{n}` bound by the \
                     aggregate's body"
                );
                let hint = Some(format!(
                    "name `{n}` in a positive literal inside the braces, e.g. `{what} {n} : {{ weight(X, {n}) }}`"
                ));
                err(diags, file, s.clone(), msg, "not bound by the body", hint);
            }
        }
        check_tests(diags, file, sub, &agg.src_lits, names, &inner_bound);
        check_aggregates(diags, aggs, file, sub, &agg.src_lits, inner, names);
    }
}

/// Records an unsafe-variable diagnostic.
fn err(
    diags: &mut Vec<Diagnostic>,
    file: usize,
    span: Span,
    message: String,
    label: &str,
    hint: Option<String>,
) {
    let label = label.to_string();
    diags.push(Diagnostic { kind: DiagKind::UnsafeVariable, file, span, message, label, hint });
}

/// Every variable of a negation, a comparison (bar `=` binding) or an arithmetic step's
/// operands must be in `bound`.
pub(crate) fn check_tests(
    diags: &mut Vec<Diagnostic>,
    file: usize,
    body: &[Literal],
    lits: &[CLit],
    names: &[String],
    bound: &[bool],
) {
    let mut unsafe_var = |name: &str, span: Span, what: &str| {
        let msg = format!("unsafe variable `{name}`: it appears {what} but in no positive literal");
        let hint = Some(format!("bind `{name}` with a positive literal, e.g. `object({name})`"));
        err(diags, file, span, msg, "not bound by the body", hint);
    };
    for (l, src) in lits.iter().zip(body.iter()) {
        if !matches!(
            l.kind,
            LitKind::Neg | LitKind::NegLazy(_) | LitKind::Cmp(_) | LitKind::Arith(_)
        ) {
            continue;
        }
        let terms: Vec<&Term> = match src {
            Literal::Cmp(a, _, b, _) => vec![a, b],
            // The operands must be bound; the result is bound by the step itself.
            Literal::Arith { a, b, .. } => vec![a, b],
            Literal::Neg(a, _) | Literal::Pos(a) => a.args.iter().collect(),
            // Checked by `check_aggregates`.
            Literal::Agg { .. } => continue,
        };
        let what = match l.kind {
            LitKind::Cmp(_) => "in a comparison",
            LitKind::Arith(_) => "in an arithmetic expression",
            _ => "in a negation",
        };
        for t in terms {
            if let Term::Var(n, s) = t {
                let v = names.iter().position(|x| x == n).unwrap_or(0);
                if !bound[v] {
                    unsafe_var(n, s.clone(), what);
                }
            }
        }
    }
}
