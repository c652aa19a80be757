//! Load-time planning: strata of the user's predicates, the join order of each body, and
//! which variables a conjunction binds (safety).

use super::ast::CmpOp;
use super::diag::{DiagKind, Diagnostic};
use super::ir::{Arg, CLit, CRule, LitKind, Pred, PredKind};

/// Assigns each derived predicate a stratum (negation only on strictly lower strata, as few
/// strata as possible), marks same-stratum positive literals as recursive, and groups the rule
/// ids by stratum. Errs on negation through recursion, naming the cycle.
pub fn stratify(preds: &mut [Pred], rules: &mut [CRule]) -> Result<Vec<Vec<u32>>, Diagnostic> {
    let n = preds.len();
    // Edges head -> body predicate, with negation flag and the literal's place.
    let mut edges: Vec<Vec<(usize, bool, usize, usize)>> = vec![Vec::new(); n];
    for (ri, r) in rules.iter().enumerate() {
        let h = r.head_pred as usize;
        for (li, l) in r.src_lits.iter().enumerate() {
            let neg = match l.kind {
                LitKind::Base | LitKind::Rec => false,
                LitKind::Neg => true,
                _ => continue,
            };
            if preds[l.pred as usize].kind == PredKind::Derived {
                edges[h].push((l.pred as usize, neg, ri, li));
            }
        }
    }
    let comp = tarjan(&edges);
    // Components come out dependencies first; stratum = longest path counting negations.
    let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ncomp];
    for (p, &c) in comp.iter().enumerate() {
        members[c].push(p);
    }
    let mut cstrat = vec![0usize; ncomp];
    for c in 0..ncomp {
        let mut s = 0;
        for &p in &members[c] {
            for &(q, neg, ri, li) in &edges[p] {
                let cq = comp[q];
                if cq == c {
                    if neg {
                        let r = &rules[ri];
                        let names: Vec<&str> =
                            members[c].iter().map(|&m| preds[m].name.as_str()).collect();
                        return Err(Diagnostic {
                            kind: DiagKind::Unstratifiable,
                            file: r.file,
                            span: r.lit_spans[li].clone(),
                            message: format!("negation through recursion: `{}` depends on `not {}`, which depends on `{}` again", preds[p].name, preds[q].name, preds[p].name),
                            label: "this negation is inside a recursive cycle".into(),
                            hint: Some(format!("the cycle is {{{}}}; negation needs its predicate fully known first — break the cycle", names.join(", "))),
                        });
                    }
                } else {
                    s = s.max(cstrat[cq] + usize::from(neg));
                }
            }
        }
        cstrat[c] = s;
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
                && preds[l.pred as usize].stratum == s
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
fn tarjan(edges: &[Vec<(usize, bool, usize, usize)>]) -> Vec<usize> {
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
pub fn order_body(r: &mut CRule, preds: &[Pred]) {
    let mut bound = vec![false; r.var_names.len()];
    let mut left: Vec<usize> = (0..r.src_lits.len()).collect();
    let mut out = Vec::with_capacity(left.len());
    while !left.is_empty() {
        let mut best: Option<(u32, usize, usize)> = None;
        for (k, &i) in left.iter().enumerate() {
            let Some(cost) = join_cost(&r.src_lits[i], &bound, preds) else { continue };
            if best.map_or(true, |b| (cost, i) < (b.0, b.1)) {
                best = Some((cost, i, k));
            }
        }
        // Safety was checked, so something is always placeable; guard anyway.
        let (_, i, k) = best.unwrap_or((0, left[0], 0));
        left.remove(k);
        let mut l = r.src_lits[i];
        let mut mask = 0u8;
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
        ) {
            for a in &l.args[..l.arity as usize] {
                if let Arg::Var(v) = a {
                    bound[*v as usize] = true;
                }
            }
        }
        out.push(l);
    }
    r.lits = out;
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
fn join_cost(l: &CLit, bound: &[bool], preds: &[Pred]) -> Option<u32> {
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

/// Which of `nvars` variables the literals bind: those of positive literals, then, to a
/// fixpoint, the other side of an `=` whose one side is bound and the result of an
/// arithmetic step whose operands are bound.
pub fn bound_vars(lits: &[CLit], nvars: usize) -> Vec<bool> {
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
