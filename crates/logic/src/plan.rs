//! Load-time planning: strata of the user's predicates, the join order of each body, and
//! which variables a conjunction binds (safety).

use super::ast::CmpOp;
use super::diag::{DiagKind, Diagnostic};
use super::ir::{Aggregate, Arg, CLit, CRule, LitKind, Pred, PredKind};

/// How a rule's head depends on a body predicate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dep {
    /// A positive literal: the same stratum may hold both.
    Pos,
    /// Under `not`: the predicate must be complete first.
    Neg,
    /// Inside an aggregate: the predicate must be complete first.
    Agg,
}

/// The predicates an aggregate's body names (nested aggregates' included), with no
/// repetition: the arithmetic and comparison literals name none.
pub(crate) fn aggregate_preds(aggs: &[Aggregate], agg: u32, out: &mut Vec<u32>) {
    for l in &aggs[agg as usize].src_lits {
        match l.kind {
            LitKind::Agg(_) => aggregate_preds(aggs, l.pred, out),
            LitKind::Cmp(_) | LitKind::Arith(_) => {}
            _ if out.contains(&l.pred) => {}
            _ => out.push(l.pred),
        }
    }
}

/// Assigns each derived predicate a stratum (the longest chain of strongly connected
/// components of the dependency graph below its own: negation and aggregates only on
/// strictly lower strata), marks positive literals of the head's own component as
/// recursive, and
/// groups the rule ids by stratum. Errs on negation or an aggregate through recursion: one
/// diagnostic for each such literal, naming its cycle.
pub fn stratify(
    preds: &mut [Pred],
    rules: &mut [CRule],
    aggs: &[Aggregate],
) -> Result<Vec<Vec<u32>>, Vec<Diagnostic>> {
    let n = preds.len();
    // Edges head -> body predicate, with how it depends and the literal's place.
    let mut edges: Vec<Vec<(usize, Dep, usize, usize)>> = vec![Vec::new(); n];
    for (ri, r) in rules.iter().enumerate() {
        let h = r.head_pred as usize;
        for (li, l) in r.src_lits.iter().enumerate() {
            let (dep, on) = match l.kind {
                LitKind::Base | LitKind::Rec => (Dep::Pos, vec![l.pred]),
                LitKind::Neg => (Dep::Neg, vec![l.pred]),
                LitKind::Agg(_) => {
                    let mut v = Vec::new();
                    aggregate_preds(aggs, l.pred, &mut v);
                    (Dep::Agg, v)
                }
                _ => continue,
            };
            for q in on {
                if preds[q as usize].kind == PredKind::Derived {
                    edges[h].push((q as usize, dep, ri, li));
                }
            }
        }
    }
    let comp = tarjan(&edges);
    // Components come out dependencies first. A literal is recursive only when its
    // predicate is in the head's component (it really depends on the head again), so every
    // other literal joins complete facts of a lower stratum and only the strongly connected
    // parts of a program run to a fixpoint (a program without negation would otherwise be
    // one recursive stratum). A component's stratum is the longest chain of components below
    // it: components of one stratum never depend on each other, so they run together.
    let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ncomp];
    for (p, &c) in comp.iter().enumerate() {
        members[c].push(p);
    }
    let mut cstrat = vec![0usize; ncomp];
    for (c, ms) in members.iter().enumerate() {
        for &p in ms {
            for &(q, ..) in &edges[p] {
                if comp[q] != c {
                    cstrat[c] = cstrat[c].max(cstrat[comp[q]] + 1);
                }
            }
        }
    }
    let mut errors: Vec<Diagnostic> = Vec::new();
    // The literals already reported (an aggregate over two predicates of its cycle is one).
    let mut reported: Vec<(usize, usize)> = Vec::new();
    for (c, ms) in members.iter().enumerate() {
        for &p in ms {
            for &(q, dep, ri, li) in &edges[p] {
                if comp[q] == c && dep != Dep::Pos && !reported.contains(&(ri, li)) {
                    reported.push((ri, li));
                    // An aggregate or a negation inside a recursive cycle: both need their
                    // relations fully known first.
                    let (p_name, q_name) = (&preds[p].name, &preds[q].name);
                    let (message, what) = if dep == Dep::Agg && p == q {
                        (
                            format!(
                                "recursion through an aggregate: `{p_name}` aggregates over itself"
                            ),
                            "an aggregate needs its relations",
                        )
                    } else if dep == Dep::Agg {
                        (format!("recursion through an aggregate: `{p_name}` aggregates over `{q_name}`, which depends on `{p_name}` again"), "an aggregate needs its relations")
                    } else {
                        (format!("negation through recursion: `{p_name}` depends on `not {q_name}`, which depends on `{p_name}` again"), "negation needs its predicate")
                    };
                    let r = &rules[ri];
                    let names: Vec<&str> =
                        members[c].iter().map(|&m| preds[m].name.as_str()).collect();
                    errors.push(Diagnostic {
                        kind: DiagKind::Unstratifiable,
                        file: r.file,
                        span: r.lit_spans[li].clone(),
                        message,
                        label: format!(
                            "this {} is inside a recursive cycle",
                            if dep == Dep::Agg { "aggregate" } else { "negation" }
                        ),
                        hint: Some(format!(
                            "the cycle is {{{}}}; {what} fully known first — break the cycle",
                            names.join(", ")
                        )),
                    });
                }
            }
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    for (p, pr) in preds.iter_mut().enumerate() {
        if pr.kind == PredKind::Derived {
            pr.stratum = cstrat[comp[p]];
        }
    }
    let nstrata = rules.iter().map(|r| preds[r.head_pred as usize].stratum + 1).max().unwrap_or(0);
    let mut strata = vec![Vec::new(); nstrata];
    for r in rules.iter_mut() {
        let s = preds[r.head_pred as usize].stratum;
        r.stratum = s;
        for l in r.src_lits.iter_mut() {
            if l.kind == LitKind::Base
                && preds[l.pred as usize].kind == PredKind::Derived
                && comp[l.pred as usize] == comp[r.head_pred as usize]
            {
                l.kind = LitKind::Rec;
            }
        }
        r.lits = r.src_lits.clone();
        strata[s].push(r.id);
    }
    Ok(strata)
}

/// Strongly connected components (iterative Tarjan); ids in reverse topological order, so a
/// component's dependencies have smaller ids.
fn tarjan<D>(edges: &[Vec<(usize, D, usize, usize)>]) -> Vec<usize> {
    let n = edges.len();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on = vec![false; n];
    let mut comp = vec![usize::MAX; n];
    let mut stack = Vec::new();
    let mut next = 0;
    let mut ncomp = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root);
        on[root] = true;
        while let Some(&mut (v, ref mut ei)) = call.last_mut() {
            if *ei < edges[v].len() {
                let w = edges[v][*ei].0;
                *ei += 1;
                if index[w] == usize::MAX {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w);
                    on[w] = true;
                    call.push((w, 0));
                } else if on[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(u, _)) = call.last() {
                    low[u] = low[u].min(low[v]);
                }
                if low[v] == index[v] {
                    while let Some(w) = stack.pop() {
                        on[w] = false;
                        comp[w] = ncomp;
                        if w == v {
                            break;
                        }
                    }
                    ncomp += 1;
                }
            }
        }
    }
    comp
}

/// Orders a body for joining and records each literal's lookup shape: tests (negations,
/// comparisons, fully bound atoms) as soon as their variables are bound, then the positive
/// literal with the most bound arguments (selective first, anchored before dense built-ins),
/// source order breaking ties.
pub fn order_body(r: &mut CRule, preds: &[Pred], aggs: &[Aggregate]) {
    r.lits = order_lits(&r.src_lits, vec![false; r.var_names.len()], preds, aggs);
}

/// Plans every aggregate's body: its group keys bound from the start.
pub(crate) fn order_aggregates(aggs: &mut [Aggregate], preds: &[Pred]) {
    for i in 0..aggs.len() {
        let a = &aggs[i];
        // Sized by the variables it names too: an aggregate of a rule refused mid-way (its
        // diagnostics already recorded) is still planned, and must not panic.
        let named = a.src_lits.iter().flat_map(|l| l.args[..l.arity as usize].iter());
        let top = named
            .chain(a.target.iter())
            .filter_map(|x| match x {
                Arg::Var(v) => Some(*v as usize + 1),
                _ => None,
            })
            .chain(a.keys.iter().map(|&k| k as usize + 1))
            .max()
            .unwrap_or(0);
        let mut bound = vec![false; a.nvars.max(top)];
        for &k in &a.keys {
            bound[k as usize] = true;
        }
        let lits = order_lits(&a.src_lits, bound, preds, aggs);
        aggs[i].lits = lits;
    }
}

/// [`order_body`] of a list of literals, the variables of `bound` bound before the first.
fn order_lits(
    src_lits: &[CLit],
    mut bound: Vec<bool>,
    preds: &[Pred],
    aggs: &[Aggregate],
) -> Vec<CLit> {
    let mut left: Vec<usize> = (0..src_lits.len()).collect();
    let mut out = Vec::with_capacity(left.len());
    while !left.is_empty() {
        let mut best: Option<(u32, usize, usize)> = None;
        for (k, &i) in left.iter().enumerate() {
            let Some(cost) = join_cost(&src_lits[i], &bound, preds, aggs) else { continue };
            if best.map_or(true, |b| (cost, i) < (b.0, b.1)) {
                best = Some((cost, i, k));
            }
        }
        // Safety was checked, so something is always placeable; guard anyway.
        let (_, i, k) = best.unwrap_or((0, left[0], 0));
        left.remove(k);
        let mut l = src_lits[i];
        let mut mask = 0u16;
        for (j, a) in l.args[..l.arity as usize].iter().enumerate() {
            if is_bound(a, &bound) && !matches!(a, Arg::Any) {
                mask |= 1 << j;
            }
        }
        l.mask = mask;
        if matches!(
            l.kind,
            LitKind::Base
                | LitKind::Rec
                | LitKind::Lazy(_)
                | LitKind::Cmp(CmpOp::Eq)
                | LitKind::Arith(_)
                | LitKind::Agg(_)
        ) {
            for a in &l.args[..l.arity as usize] {
                if let Arg::Var(v) = a {
                    bound[*v as usize] = true;
                }
            }
        }
        out.push(l);
    }
    out
}

/// Whether an argument is bound (a constant, `_`, or a bound variable).
fn is_bound(a: &Arg, bound: &[bool]) -> bool {
    match a {
        Arg::Var(v) => bound[*v as usize],
        _ => true,
    }
}

/// The cost of joining literal `l` next, given the bound variables (lower first); `None`
/// when it cannot be placed yet (a test with an unbound variable).
fn join_cost(l: &CLit, bound: &[bool], preds: &[Pred], aggs: &[Aggregate]) -> Option<u32> {
    let args = &l.args[..l.arity as usize];
    let nb = args.iter().filter(|a| is_bound(a, bound)).count();
    let all = nb == args.len();
    let cost = match l.kind {
        LitKind::Neg | LitKind::NegLazy(_) => {
            if args.iter().all(|a| matches!(a, Arg::Any) || is_bound(a, bound)) {
                0
            } else {
                return None;
            }
        }
        LitKind::Cmp(op) => {
            if all {
                0
            } else if op == CmpOp::Eq && nb == 1 {
                1
            } else {
                return None;
            }
        }
        // Placeable once its operands are bound; it binds (or checks) its result.
        LitKind::Arith(_) => {
            if is_bound(&args[1], bound) && is_bound(&args[2], bound) {
                0
            } else {
                return None;
            }
        }
        // Placeable once its group keys are bound; it binds (or checks) its result.
        LitKind::Agg(_) => {
            if aggregate_ready(l, bound, aggs) {
                2
            } else {
                return None;
            }
        }
        LitKind::Base | LitKind::Rec => {
            if all {
                1
            } else if nb > 0 {
                10 + (args.len() - nb) as u32
            } else {
                // Unbound: small relations (anchored unary) first.
                let unary = matches!(preds[l.pred as usize].kind, PredKind::Anchored(_)) as u32;
                30 + (args.len() as u32) * 2 - unary
            }
        }
        LitKind::Lazy(_) => {
            if all {
                1
            } else if nb > 0 {
                50 + (args.len() - nb) as u32
            } else {
                80
            }
        }
    };
    Some(cost)
}

/// Whether an aggregate literal's group keys are all bound.
pub(crate) fn aggregate_ready(l: &CLit, bound: &[bool], aggs: &[Aggregate]) -> bool {
    aggs.get(l.pred as usize).is_some_and(|a| a.keys.iter().all(|&k| bound[k as usize]))
}

/// Which of `nvars` variables the literals bind: those of positive literals, then, to a
/// fixpoint, the other side of an `=` whose one side is bound, the result of an
/// arithmetic step whose operands are bound and that of an aggregate whose keys are.
pub fn bound_vars(lits: &[CLit], nvars: usize, aggs: &[Aggregate]) -> Vec<bool> {
    bound_from(lits, vec![false; nvars], aggs)
}

/// [`bound_vars`], the variables of `bound` bound to begin with.
pub(crate) fn bound_from(lits: &[CLit], mut bound: Vec<bool>, aggs: &[Aggregate]) -> Vec<bool> {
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
            let b = |a: &Arg, bound: &[bool]| match a {
                Arg::Var(v) => bound[*v as usize],
                _ => true,
            };
            if let (LitKind::Arith(_), Arg::Var(d)) = (l.kind, l.args[0]) {
                if !bound[d as usize] && b(&l.args[1], &bound) && b(&l.args[2], &bound) {
                    bound[d as usize] = true;
                    changed = true;
                }
            }
            if let (LitKind::Agg(_), Arg::Var(d)) = (l.kind, l.args[0]) {
                if !bound[d as usize] && aggregate_ready(l, &bound, aggs) {
                    bound[d as usize] = true;
                    changed = true;
                }
            }
            if l.kind == LitKind::Cmp(CmpOp::Eq) && b(&l.args[0], &bound) != b(&l.args[1], &bound) {
                for a in &l.args[..2] {
                    if let Arg::Var(v) = a {
                        bound[*v as usize] = true;
                    }
                }
                changed = true;
            }
        }
        if !changed {
            return bound;
        }
    }
}
