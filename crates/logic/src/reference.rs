//! A plain Rust reference evaluator: naive bottom-up, every built-in materialised, bodies
//! joined in source order by scanning whole relations. Slow and obviously right; the property
//! tests check the crepe engine against it on random rule sets and scenes.

use std::collections::BTreeMap;

use super::ast::{AggFunc, CmpOp};
use super::bind::{arg_val, compare, instantiate, unify, EMPTY_WIDE_ENV as EMPTY_ENV};
use super::builtin::{measure, metric, on_holds, pair_holds, Builtin, NEAR_GAP};
use super::ir::{Aggregate, AnchorDomain, Arg, CLit, CRule, LitKind, PredKind};
use super::program::Program;
use super::situation::{Concepts, Situation};
// Every relation and rule on the wide representation: one path, whatever the widths.
use super::value::{arith, Symbols, Val, WideEnv as Env, WideTuple as Tuple, MAX_ARITY};
use mimesis_core::geom::Superellipse;

/// What the reference computes: every fact of every predicate with its score, and every
/// task's bindings (task parameters in order) with their score. Values shown by name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Reference {
    /// Predicate name → tuple → score.
    pub facts: BTreeMap<String, BTreeMap<Vec<String>, f64>>,
    /// Task name → binding of its parameters → score.
    pub tasks: BTreeMap<String, BTreeMap<Vec<String>, f64>>,
}

/// Evaluates the program on the situation from scratch.
pub fn evaluate(prog: &Program, sit: &Situation, concepts: &dyn Concepts) -> Reference {
    let mut syms: Symbols = prog.symbols.clone();
    let scene = SceneSyms {
        objs: sit
            .scene
            .objects
            .iter()
            .map(|o| (Val::sym(syms.intern(&o.id)), o.superellipse()))
            .collect(),
        zones: sit.scene.zones.iter().map(|z| Val::sym(syms.intern(&z.id))).collect(),
        motions: sit.motions.iter().map(|m| Val::sym(syms.intern(&m.id))).collect(),
    };
    let mut facts: Vec<BTreeMap<Tuple, f64>> = vec![BTreeMap::new(); prog.preds.len()];
    for (p, pred) in prog.preds.iter().enumerate() {
        let f = &mut facts[p];
        match pred.kind {
            PredKind::Builtin(b) => builtin_facts(b, &scene, sit, f),
            PredKind::Anchored(d) => anchored_facts(d, &pred.name, &scene, sit, concepts, f),
            PredKind::Derived => {}
        }
    }
    for (p, t) in &prog.input_facts {
        facts[*p as usize].insert(tuple(t), 1.0);
    }
    for (p, t) in &prog.wide_input_facts {
        facts[*p as usize].insert(*t, 1.0);
    }
    derive(prog, &mut facts);
    report(prog, &facts, &syms)
}

/// The scene's objects (symbol, outline), zones and motions as symbols.
struct SceneSyms {
    objs: Vec<(Val, Superellipse)>,
    zones: Vec<Val>,
    motions: Vec<Val>,
}

/// A tuple of these values, the other slots `NONE`.
fn tuple(v: &[Val]) -> Tuple {
    let mut t = [Val::NONE; MAX_ARITY];
    t[..v.len()].copy_from_slice(v);
    t
}

/// Every fact of a built-in, dense ones included.
fn builtin_facts(b: Builtin, sc: &SceneSyms, sit: &Situation, f: &mut BTreeMap<Tuple, f64>) {
    let (objs, motions) = (&sc.objs, &sc.motions);
    match b {
        Builtin::Object => objs.iter().for_each(|o| {
            f.insert(tuple(&[o.0]), 1.0);
        }),
        Builtin::Motion => motions.iter().for_each(|m| {
            f.insert(tuple(&[*m]), 1.0);
        }),
        Builtin::Before => {
            for i in 0..motions.len() {
                for j in i + 1..motions.len() {
                    f.insert(tuple(&[motions[i], motions[j]]), 1.0);
                }
            }
        }
        Builtin::InZone => {
            for o in objs {
                for (z, zone) in sc.zones.iter().zip(&sit.scene.zones) {
                    if zone.contains(o.1.x, o.1.y) {
                        f.insert(tuple(&[o.0, *z]), 1.0);
                    }
                }
            }
        }
        Builtin::Width | Builtin::Length => objs.iter().for_each(|o| {
            f.insert(tuple(&[o.0, Val::num(measure(b, &o.1))]), 1.0);
        }),
        _ => pair_facts(b, objs, f),
    }
}

/// Every fact of a built-in over two distinct objects.
fn pair_facts(b: Builtin, objs: &[(Val, Superellipse)], f: &mut BTreeMap<Tuple, f64>) {
    for x in objs {
        for y in objs {
            if x.0 == y.0 {
                continue;
            }
            let holds = match b {
                Builtin::Near => x.1.gap(&y.1) < NEAR_GAP,
                Builtin::On => x.1.gap(&y.1) < NEAR_GAP && on_holds(&x.1, &y.1),
                Builtin::Distance | Builtin::Gap => {
                    f.insert(tuple(&[x.0, y.0, Val::num(metric(b, &x.1, &y.1))]), 1.0);
                    false
                }
                Builtin::Offset => {
                    let (dx, dy) = (Val::num(y.1.x - x.1.x), Val::num(y.1.y - x.1.y));
                    f.insert(tuple(&[x.0, y.0, dx, dy]), 1.0);
                    false
                }
                _ => pair_holds(b, &x.1, &y.1),
            };
            if holds {
                f.insert(tuple(&[x.0, y.0]), 1.0);
            }
        }
    }
}

/// The facts of an anchored predicate: the objects (motions) in its concept's region.
fn anchored_facts(
    d: AnchorDomain,
    name: &str,
    sc: &SceneSyms,
    sit: &Situation,
    concepts: &dyn Concepts,
    f: &mut BTreeMap<Tuple, f64>,
) {
    if !concepts.has(d.name(), name) {
        return;
    }
    let valid = |x: &f64| x.is_finite() && *x > 0.0;
    if d == AnchorDomain::Action {
        for (m, mp) in sc.motions.iter().zip(&sit.motions) {
            if let Some(ty) = concepts.motion_membership(name, mp).filter(valid) {
                f.insert(tuple(&[*m]), ty.min(1.0));
            }
        }
    } else {
        for (o, so) in sc.objs.iter().zip(&sit.scene.objects) {
            if let Some(ty) = concepts.membership(d.name(), name, so).filter(valid) {
                f.insert(tuple(&[o.0]), ty.min(1.0));
            }
        }
    }
}

/// The derived facts, stratum by stratum, each to its fixpoint (best score per fact).
fn derive(prog: &Program, facts: &mut [BTreeMap<Tuple, f64>]) {
    for stratum in &prog.strata {
        loop {
            let mut changed = false;
            for &rid in stratum {
                let r = &prog.rules[rid as usize];
                for (env, s) in bindings(prog, r, facts) {
                    let h = instantiate(&r.head, &env);
                    let e = facts[r.head_pred as usize].entry(h).or_insert(0.0);
                    if s > *e + 1e-12 {
                        *e = s;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
    }
}

/// The derived predicates' facts and the tasks' bindings, shown by name.
fn report(prog: &Program, facts: &[BTreeMap<Tuple, f64>], syms: &Symbols) -> Reference {
    let mut out = Reference::default();
    for (p, pred) in prog.preds.iter().enumerate() {
        if pred.kind == PredKind::Derived {
            let m = facts[p]
                .iter()
                .map(|(t, s)| (t[..pred.arity].iter().map(|v| syms.show(*v)).collect(), *s))
                .collect();
            out.facts.insert(pred.name.clone(), m);
        }
    }
    for task in &prog.tasks {
        let mut m: BTreeMap<Vec<String>, f64> = BTreeMap::new();
        for (env, s) in bindings(prog, &task.rule, facts) {
            let key: Vec<String> = task.rule.head[..task.rule.head_arity]
                .iter()
                .map(|a| match a {
                    Arg::Var(v) => syms.show(env[*v as usize]),
                    Arg::Const(c) => syms.show(*c),
                    Arg::Any => "_".into(),
                })
                .collect();
            let e = m.entry(key).or_insert(0.0);
            if s > *e {
                *e = s;
            }
        }
        out.tasks.insert(task.name.clone(), m);
    }
    out
}

fn positive(l: &CLit) -> bool {
    matches!(l.kind, LitKind::Base | LitKind::Rec | LitKind::Lazy(_))
}

/// Every complete binding of a body, with the product of its positive facts' scores.
fn bindings(prog: &Program, r: &CRule, facts: &[BTreeMap<Tuple, f64>]) -> Vec<(Env, f64)> {
    bindings_of(prog, &r.src_lits, EMPTY_ENV, facts)
}

/// The value of an aggregate for the keys bound in `env`: its body's distinct bindings
/// (every fact counts, whatever its score) folded; `None` for `min`/`max` of nothing, a
/// symbol summed or compared, or a sum out of range.
fn aggregate(
    prog: &Program,
    a: &Aggregate,
    env: &Env,
    facts: &[BTreeMap<Tuple, f64>],
) -> Option<Val> {
    let mut start = EMPTY_ENV;
    for &k in &a.keys {
        start[k as usize] = env[k as usize];
    }
    let envs = bindings_of(prog, &a.src_lits, start, facts);
    let vals: Option<Vec<i128>> =
        envs.iter().map(|(e, _)| a.target.and_then(|t| arg_val(&t, e).as_micro())).collect();
    match a.func {
        AggFunc::Count => Val::int(envs.len() as i64),
        AggFunc::Sum => Val::from_micro(vals?.iter().sum()),
        AggFunc::Min => vals?.into_iter().min().and_then(Val::from_micro),
        AggFunc::Max => vals?.into_iter().max().and_then(Val::from_micro),
    }
}

/// Whether an aggregate literal's keys are bound in `env`.
fn keys_bound(prog: &Program, l: &CLit, env: &Env) -> bool {
    prog.aggs[l.pred as usize].keys.iter().all(|&k| !env[k as usize].is_none())
}

/// Every complete binding of a conjunction extending `start`, with the product of its
/// positive facts' scores.
fn bindings_of(
    prog: &Program,
    lits: &[CLit],
    start: Env,
    facts: &[BTreeMap<Tuple, f64>],
) -> Vec<(Env, f64)> {
    let mut envs: Vec<(Env, f64)> = vec![(start, 1.0)];
    for l in lits.iter().filter(|l| positive(l)) {
        let mut next = Vec::new();
        for (env, s) in &envs {
            for (t, fs) in &facts[l.pred as usize] {
                if let Some(e) = unify(l, env, t) {
                    next.push((e, s * fs));
                }
            }
        }
        envs = next;
    }
    let tests: Vec<&CLit> = lits.iter().filter(|l| !positive(l)).collect();
    let mut out: BTreeMap<Env, f64> = BTreeMap::new();
    'env: for (mut env, s) in envs {
        // `=` binds an unbound side; repeat until nothing more binds.
        loop {
            let mut bound = false;
            for l in &tests {
                if let (LitKind::Arith(op), Arg::Var(d)) = (l.kind, l.args[0]) {
                    let (a, b) = (arg_val(&l.args[1], &env), arg_val(&l.args[2], &env));
                    if env[d as usize].is_none() {
                        if let Ok(Some(r)) = arith(op, a, b) {
                            env[d as usize] = r;
                            bound = true;
                        }
                    }
                }
                if let (LitKind::Agg(_), Arg::Var(d)) = (l.kind, l.args[0]) {
                    if env[d as usize].is_none() && keys_bound(prog, l, &env) {
                        let a = &prog.aggs[l.pred as usize];
                        if let Some(v) = aggregate(prog, a, &env, facts) {
                            env[d as usize] = v;
                            bound = true;
                        }
                    }
                }
                if l.kind == LitKind::Cmp(CmpOp::Eq) {
                    let val = |a: &Arg, e: &Env| match a {
                        Arg::Var(v) => e[*v as usize],
                        Arg::Const(c) => *c,
                        Arg::Any => Val::NONE,
                    };
                    let (a, b) = (val(&l.args[0], &env), val(&l.args[1], &env));
                    if let (Arg::Var(v), true, false) = (l.args[0], a.is_none(), b.is_none()) {
                        env[v as usize] = b;
                        bound = true;
                    } else if let (Arg::Var(v), true, false) = (l.args[1], b.is_none(), a.is_none())
                    {
                        env[v as usize] = a;
                        bound = true;
                    }
                }
            }
            if !bound {
                break;
            }
        }
        for l in &tests {
            let ok = match l.kind {
                LitKind::Cmp(op) => {
                    let val = |a: &Arg| match a {
                        Arg::Var(v) => env[*v as usize],
                        Arg::Const(c) => *c,
                        Arg::Any => Val::NONE,
                    };
                    let (a, b) = (val(&l.args[0]), val(&l.args[1]));
                    !a.is_none() && !b.is_none() && compare(op, a, b)
                }
                LitKind::Arith(op) => {
                    let (a, b) = (arg_val(&l.args[1], &env), arg_val(&l.args[2], &env));
                    let d = arg_val(&l.args[0], &env);
                    matches!(arith(op, a, b), Ok(Some(r)) if r == d)
                }
                LitKind::Agg(_) => {
                    let a = &prog.aggs[l.pred as usize];
                    keys_bound(prog, l, &env)
                        && aggregate(prog, a, &env, facts) == Some(arg_val(&l.args[0], &env))
                }
                _ => !facts[l.pred as usize].keys().any(|t| unify(l, &env, t).is_some()),
            };
            if !ok {
                continue 'env;
            }
        }
        let e = out.entry(env).or_insert(0.0);
        if s > *e {
            *e = s;
        }
    }
    out.into_iter().collect()
}
