//! Semi-naive evaluation of a recursive stratum, beside crepe.
//!
//! crepe's generated joins iterate a rule's body clauses in the order written, the first one
//! in full. In the meta-interpreter a recursive literal joins `Partial` (every partial binding
//! of every rule) with the stratum's own facts, so each round in which only facts are new
//! scans every stored partial binding: quadratic in the rounds, 20 s on a points-to analysis
//! of 50,000 facts that compiled crepe does in under 1 s. Here each rule runs once per
//! recursive literal per round, that literal drawn from the round's new facts (the delta) and
//! placed first, the literals before it in the plan restricted to older facts and those after
//! it to all facts so far: each complete binding is found exactly once, in the round its last
//! same-stratum fact arrived. The other literals go through the model's step function (the
//! same indexes, negations, comparisons, arithmetic and dense built-ins as the crepe path),
//! with lookup shapes recomputed for the literal moved first. Partial bindings are never
//! stored: only facts, their per-shape indexes, and the complete bindings (which the scoring
//! fold needs; when every derivation scores 1, only each new fact's first binding, the one the
//! fold would keep). One binding is bound and unbound in place as the joins go.
//!
//! This is also the wide path: a stratum with a wide rule (a relation of more than four
//! arguments, or more than twelve variables) runs here with tuples of
//! [`MAX_ARITY`](super::value::MAX_ARITY) values and bindings of
//! [`MAX_VARS`](super::value::MAX_VARS) (the evaluation is generic over both widths; the
//! narrow instantiation is the one every other stratum uses).

use rustc_hash::FxHashMap;

use super::bind::{key_of, unbind, unify_in_place};
use super::ir::{Arg, CLit, CRule, LitKind};
use super::model::{Model, ModelError};
use super::rounds::{Key, Rounds};
use super::value::{Env, Tuple, Val, MAX_ARITY, MAX_VARS, NARROW_ARITY, NARROW_VARS};

/// Per key, the facts (`A` values wide) of that key and their rounds, in arrival order.
type ByKey<const A: usize> = FxHashMap<[Val; A], Vec<([Val; A], u32)>>;

/// One predicate of the stratum: its facts (`A` values wide) with the round each arrived in.
struct Rel<const A: usize> {
    /// Its predicate.
    pred: u32,
    /// Every fact and its round.
    round: Rounds<A>,
    /// Every fact and its round, in arrival order (so in round order).
    list: Vec<([Val; A], u32)>,
    /// Per lookup shape (mask): key → facts and their rounds, in arrival order.
    idx: FxHashMap<u16, ByKey<A>>,
}

impl<const A: usize> Rel<A> {
    fn new(pred: u32) -> Self {
        Rel { pred, round: Rounds::default(), list: Vec::new(), idx: FxHashMap::default() }
    }

    fn insert(&mut self, t: [Val; A], round: u32) {
        self.round.insert(&t, round);
        self.list.push((t, round));
        for (&m, ix) in self.idx.iter_mut() {
            ix.entry(super::bind::project(&t, m)).or_default().push((t, round));
        }
    }

    fn ensure_index(&mut self, mask: u16) {
        if mask == 0 || self.idx.contains_key(&mask) {
            return;
        }
        let mut ix: ByKey<A> = FxHashMap::default();
        for &(t, r) in &self.list {
            ix.entry(super::bind::project(&t, mask)).or_default().push((t, r));
        }
        self.idx.insert(mask, ix);
    }
}

/// A rule's body in one evaluation order: its literals with their lookup shapes, and for each
/// recursive literal which facts it may use.
struct Plan<'r> {
    rule: &'r CRule,
    /// The head's relation (its slot among the stratum's).
    head: usize,
    /// Each literal, which facts it uses, for a recursive one its relation's slot, and how
    /// the others are evaluated.
    lits: Vec<(CLit, Use, usize, How)>,
}

/// Which facts of the stratum a recursive literal joins in a plan.
#[derive(Clone, Copy, PartialEq)]
enum Use {
    /// Not a recursive literal.
    Base,
    /// Facts of earlier rounds only (it precedes the delta literal in the rule's plan).
    Old,
    /// Every fact so far.
    All,
    /// The current round's new facts (the delta literal, first in the order).
    Delta,
}

/// How a literal that is not recursive is evaluated (decided once per plan, not per step).
#[derive(Clone, Copy, PartialEq)]
enum How {
    /// A join on a narrow relation's index, bound in place ([`Model::join_slice`]).
    Join,
    /// A test that binds nothing, or a comparison that may bind ([`Model::passes`]).
    Test,
    /// Through the step function (arithmetic, aggregates, dense built-ins, wide relations).
    Step,
}

/// How literal `l` (not recursive) is evaluated.
fn how(l: &CLit) -> How {
    match l.kind {
        _ if l.is_wide() => How::Step,
        LitKind::Base if l.mask != l.full_mask() => How::Join,
        LitKind::Base | LitKind::Neg | LitKind::Cmp(_) => How::Test,
        _ => How::Step,
    }
}

/// A set of variables (up to [`MAX_VARS`]) as bits.
type VarSet = u128;

/// The variables an evaluated literal leaves bound (as a bit set), given those bound before.
fn binds(l: &CLit, bound: VarSet) -> VarSet {
    let var_bits = |args: &[Arg]| {
        args.iter().fold(0, |b: VarSet, a| if let Arg::Var(v) = a { b | 1 << v } else { b })
    };
    match l.kind {
        LitKind::Base | LitKind::Rec | LitKind::Lazy(_) => {
            bound | var_bits(&l.args[..l.arity as usize])
        }
        LitKind::Cmp(_) => bound | var_bits(&l.args[..2]),
        // An aggregate binds its value (its group keys are bound before it in the plan).
        LitKind::Arith(_) | LitKind::Agg(_) => bound | var_bits(&l.args[..1]),
        LitKind::Neg | LitKind::NegLazy(_) => bound,
    }
}

/// The lookup shape of a literal for these bound variables (its own for the kinds that look
/// nothing up).
fn shape(l: &CLit, bound: VarSet) -> u16 {
    if !matches!(l.kind, LitKind::Base | LitKind::Rec | LitKind::Neg) {
        return l.mask;
    }
    let mut mask = 0u16;
    for i in 0..l.arity as usize {
        match l.args[i] {
            Arg::Const(_) => mask |= 1 << i,
            Arg::Var(v) if bound & (1 << v) != 0 => mask |= 1 << i,
            _ => {}
        }
    }
    mask
}

/// The literal with its lookup shape for these bound variables.
fn reshaped(l: &CLit, bound: VarSet) -> CLit {
    CLit { mask: shape(l, bound), ..*l }
}

/// Whether every variable of `args` is in `bound` (`_` needs nothing).
fn all_bound(args: &[Arg], bound: VarSet) -> bool {
    args.iter().all(|a| !matches!(a, Arg::Var(v) if bound & (1 << v) == 0))
}

/// The order a rule's body is evaluated in when literal `d` comes first: then, greedily, the
/// first literal of the plan that filters (a negation, comparison or arithmetic whose inputs
/// are bound), else the first fact literal sharing a bound variable, else the plan's next.
/// The plan's own order was chosen for its first literal; this keeps joins connected (no
/// cross product where the plan had a join) and every literal safe where the plan had it so.
fn order_from(lits: &[CLit], d: usize) -> Vec<usize> {
    let mut order = vec![d];
    let mut bound = binds(&lits[d], 0);
    let mut left: Vec<usize> = (0..lits.len()).filter(|&j| j != d).collect();
    while !left.is_empty() {
        let ready = |j: usize| {
            let l = &lits[j];
            match l.kind {
                LitKind::Neg | LitKind::NegLazy(_) => all_bound(&l.args[..l.arity as usize], bound),
                LitKind::Cmp(super::ast::CmpOp::Eq) => {
                    all_bound(&l.args[..1], bound) || all_bound(&l.args[1..2], bound)
                }
                LitKind::Cmp(_) => all_bound(&l.args[..2], bound),
                LitKind::Arith(_) => all_bound(&l.args[1..3], bound),
                _ => false,
            }
        };
        let connected = |j: usize| {
            let l = &lits[j];
            matches!(l.kind, LitKind::Base | LitKind::Rec) && shape(l, bound) != 0
        };
        let at = (0..left.len())
            .find(|&i| ready(left[i]))
            .or_else(|| (0..left.len()).find(|&i| connected(left[i])))
            .unwrap_or(0);
        let j = left.remove(at);
        bound = binds(&lits[j], bound);
        order.push(j);
    }
    order
}

/// The stratum's rules run to their fixpoint on the model: every complete binding `(rule id,
/// env)`, each once. `seeds` are facts of the stratum's predicates known before it runs.
/// More than `limit` complete bindings is [`ModelError::Limit`]. A stratum with a wide rule
/// runs on wide tuples and bindings; a wide rule's binding comes back as its interned row
/// (`env[0]`, [`Model::wide_env`]).
///
/// `unit` (a narrow stratum whose every derivation scores 1, `derive.rs`): only each new
/// fact's first binding is kept ([`Found::firsts`]), the others are counted.
pub(crate) fn run(
    model: &mut Model<'_>,
    rules: &[&CRule],
    seeds: Vec<(u32, Tuple)>,
    limit: usize,
    unit: bool,
) -> Result<Found, ModelError> {
    if !rules.iter().any(|r| r.wide) {
        let acc = run_width::<NARROW_ARITY, NARROW_VARS>(model, rules, &seeds, limit, unit)?;
        return Ok(Found {
            count: acc.count,
            bindings: acc.out,
            firsts: acc.firsts,
            first_envs: acc.first_envs,
        });
    }
    // Bindings as wide as the stratum needs: most wide rules have few variables, and every
    // step copies its binding.
    let nvars = rules.iter().map(|r| r.var_names.len()).max().unwrap_or(0);
    if nvars <= MID_VARS {
        let wide = run_width::<MAX_ARITY, MID_VARS>(model, rules, &seeds, limit, false)?;
        let bindings = narrowed(model, rules, wide.out);
        return Ok(Found { count: wide.count, bindings, ..Found::default() });
    }
    let wide = run_width::<MAX_ARITY, MAX_VARS>(model, rules, &seeds, limit, false)?;
    let bindings = narrowed(model, rules, wide.out);
    Ok(Found { count: wide.count, bindings, ..Found::default() })
}

/// What a stratum's evaluation found.
#[derive(Default)]
pub(crate) struct Found {
    /// How many complete bindings (derivations) it found.
    pub(crate) count: usize,
    /// Every complete binding `(rule id, env)`, in the order found (empty in `unit` mode).
    pub(crate) bindings: Vec<(u32, Env)>,
    /// In `unit` mode: each new fact `(predicate, tuple)` with the rule of the first
    /// binding that derived it.
    pub(crate) firsts: Vec<(u32, Tuple, u32)>,
    /// The bindings of `firsts`, one each, when the program keeps derivations
    /// ([`crate::program::Program::set_keep_derivations`]); else empty.
    pub(crate) first_envs: Vec<Env>,
}

/// What the rounds accumulate (`A`-value tuples, `V`-variable bindings).
struct Acc<const A: usize, const V: usize> {
    /// Complete bindings found.
    count: usize,
    /// Every complete binding, unless `unit`.
    out: Vec<(u32, [Val; V])>,
    /// Heads found this round, by their relation's slot (deduplicated when the round ends).
    new: Vec<(usize, [Val; A])>,
    /// In `unit` mode, the rule of each of `new`.
    new_rule: Vec<u32>,
    /// In `unit` mode when derivations are kept, the binding of each of `new`.
    new_env: Vec<[Val; V]>,
    /// Heads found and not yet looked up among the known facts (their relation's slot, the
    /// head, the rule), at most [`BATCH`]: each one's slot in the table is fetched from
    /// memory when found and looked at only when the batch is full ([`Acc::flush`]), so the
    /// lookups' cache misses overlap instead of coming one after the other.
    pending: Vec<(usize, [Val; A], u32, Key)>,
    /// Their bindings, when `unit` and derivations are kept.
    pending_env: Vec<[Val; V]>,
    /// Whether derivations are kept ([`crate::program::Program::set_keep_derivations`]).
    keep: bool,
    /// In `unit` mode, each new fact with the rule of its first binding.
    firsts: Vec<(u32, [Val; A], u32)>,
    /// Their bindings, when derivations are kept.
    first_envs: Vec<[Val; V]>,
    unit: bool,
}

/// How many heads are looked up together ([`Acc::pending`]).
const BATCH: usize = 16;

impl<const A: usize, const V: usize> Acc<A, V> {
    /// Looks the pending heads up among the known facts, in the order found: the new ones go
    /// to `new` (with their rule, and their binding when kept). Known facts do not change
    /// within a round, so a head looked up late gets the answer it would have got at once.
    fn flush(&mut self, rels: &[Rel<A>]) {
        for (i, &(at, head, rule, k)) in self.pending.iter().enumerate() {
            if rels[at].round.get_key(k, &head).is_none() {
                self.new.push((at, head));
                if self.unit {
                    self.new_rule.push(rule);
                    if self.keep {
                        self.new_env.push(self.pending_env[i]);
                    }
                }
            }
        }
        self.pending.clear();
        self.pending_env.clear();
    }
}

/// Bindings of a stratum's wide rules of at most this many variables run on this width.
const MID_VARS: usize = 32;

/// Wide bindings as the scoring fold takes them: a wide rule's interned as a row (`env[0]`),
/// a narrow rule's as its first [`NARROW_VARS`] values.
fn narrowed<const V: usize>(
    model: &mut Model<'_>,
    rules: &[&CRule],
    wide: Vec<(u32, [Val; V])>,
) -> Vec<(u32, Env)> {
    let by_id: FxHashMap<u32, &CRule> = rules.iter().map(|r| (r.id, *r)).collect();
    wide.into_iter()
        .map(|(id, w)| {
            let mut e = super::bind::EMPTY_ENV;
            let r = by_id[&id];
            if r.wide {
                e[0] = model.rows.intern(&w[..r.var_names.len()]);
            } else {
                e.copy_from_slice(&w[..NARROW_VARS]);
            }
            (id, e)
        })
        .collect()
}

/// [`run`] on tuples of `A` values and bindings of `V` variables.
fn run_width<const A: usize, const V: usize>(
    model: &mut Model<'_>,
    rules: &[&CRule],
    seeds: &[(u32, Tuple)],
    limit: usize,
    unit: bool,
) -> Result<Acc<A, V>, ModelError> {
    // The stratum's relations, by slot (looked up by slot per step, not hashed).
    let mut rels: Vec<Rel<A>> = Vec::new();
    let mut slot_of: FxHashMap<u32, usize> = FxHashMap::default();
    let mut slot = |p: u32, rels: &mut Vec<Rel<A>>| {
        *slot_of.entry(p).or_insert_with(|| {
            rels.push(Rel::new(p));
            rels.len() - 1
        })
    };
    for r in rules {
        slot(r.head_pred, &mut rels);
        for l in r.lits.iter().filter(|l| l.kind == LitKind::Rec) {
            slot(l.pred, &mut rels);
        }
    }
    for &(p, t) in seeds {
        let mut w = [Val::NONE; A];
        let args = model.fact_args(p, &t);
        w[..args.len()].copy_from_slice(args);
        let at = slot(p, &mut rels);
        let rel = &mut rels[at];
        if !rel.round.contains(&w) {
            rel.insert(w, 0);
        }
    }
    // The plans: rules without recursive literals in their own order (run once), the others
    // once per recursive literal, that literal first.
    let mut once = Vec::new();
    let mut per_delta = Vec::new();
    for r in rules {
        let recs: Vec<usize> =
            (0..r.lits.len()).filter(|&i| r.lits[i].kind == LitKind::Rec).collect();
        let head = slot(r.head_pred, &mut rels);
        if recs.is_empty() {
            let lits = r.lits.iter().map(|l| (*l, Use::Base, 0, how(l))).collect();
            once.push(Plan { rule: r, head, lits });
            continue;
        }
        for &d in &recs {
            let mut bound: VarSet = 0;
            let mut lits = Vec::with_capacity(r.lits.len());
            for j in order_from(&r.lits, d) {
                let l = reshaped(&r.lits[j], bound);
                bound = binds(&l, bound);
                let u = match l.kind {
                    LitKind::Rec if j == d => Use::Delta,
                    LitKind::Rec if j < d => Use::Old,
                    LitKind::Rec => Use::All,
                    _ => Use::Base,
                };
                let at = if u == Use::Base { 0 } else { slot(l.pred, &mut rels) };
                lits.push((l, u, at, how(&l)));
            }
            per_delta.push(Plan { rule: r, head, lits });
        }
    }
    for p in once.iter().chain(&per_delta) {
        for (l, u, at, _) in &p.lits {
            if *u == Use::Base {
                model.ensure_lit_index(l);
            } else if *u != Use::Delta {
                rels[*at].ensure_index(l.mask);
            }
        }
    }
    let model: &Model<'_> = model;
    let keep = model.prog.keep_derivations;
    let mut acc = Acc {
        count: 0,
        out: Vec::new(),
        new: Vec::new(),
        new_rule: Vec::new(),
        new_env: Vec::new(),
        pending: Vec::with_capacity(BATCH),
        pending_env: Vec::new(),
        keep,
        firsts: Vec::new(),
        first_envs: Vec::new(),
        unit,
    };
    // One binding, bound and unbound in place as the joins go (`extend`).
    let mut env = [Val::NONE; V];
    let mut ev = Eval { model, rels: &rels, round: 0, acc: &mut acc, limit };
    for p in &once {
        ev.extend(p, 0, &mut env);
    }
    // Round 0's delta: the seeds.
    let mut delta: FxHashMap<u32, Vec<[Val; A]>> = FxHashMap::default();
    for rel in &rels {
        if !rel.list.is_empty() {
            delta.insert(rel.pred, rel.list.iter().map(|&(t, _)| t).collect());
        }
    }
    // The plans by their delta predicate: a round runs only those with news (a chain of
    // 40,000 rules has 40,000 rounds; looking at every plan in each was quadratic).
    let mut by_delta: FxHashMap<u32, Vec<usize>> = FxHashMap::default();
    for (i, p) in per_delta.iter().enumerate() {
        by_delta.entry(p.lits[0].0.pred).or_default().push(i);
    }
    let mut round = 0u32;
    let mut plans: Vec<usize> = Vec::new();
    loop {
        let mut ev = Eval { model, rels: &rels, round, acc: &mut acc, limit };
        // In plan order, so bindings come out in the same order whatever the news.
        plans.clear();
        for p in delta.keys() {
            plans.extend(by_delta.get(p).into_iter().flatten().copied());
        }
        plans.sort_unstable();
        for &i in &plans {
            let p = &per_delta[i];
            let (l, _, _, _) = &p.lits[0];
            let Some(ts) = delta.get(&l.pred) else { continue };
            let mut set = [0u8; MAX_ARITY];
            for t in ts {
                if let Some(n) = unify_in_place(l, &mut env, t, &mut set) {
                    ev.extend(p, 1, &mut env);
                    unbind(&mut env, &set[..n]);
                }
            }
        }
        if acc.count > limit {
            return Err(ModelError::Limit { limit });
        }
        round += 1;
        delta.clear();
        acc.flush(&rels);
        for (i, (at, t)) in acc.new.drain(..).enumerate() {
            let rel = &mut rels[at];
            if !rel.round.contains(&t) {
                rel.insert(t, round);
                delta.entry(rel.pred).or_default().push(t);
                if acc.unit {
                    acc.firsts.push((rel.pred, t, acc.new_rule[i]));
                    if keep {
                        acc.first_envs.push(acc.new_env[i]);
                    }
                }
            }
        }
        acc.new_rule.clear();
        acc.new_env.clear();
        if delta.is_empty() {
            break;
        }
    }
    Ok(acc)
}

/// One round's evaluation: the facts so far, and what it finds.
struct Eval<'a, 'm, const A: usize, const V: usize> {
    model: &'a Model<'m>,
    rels: &'a [Rel<A>],
    round: u32,
    acc: &'a mut Acc<A, V>,
    /// The most complete bindings: past it the evaluation stops (and the caller fails).
    limit: usize,
}

impl<const A: usize, const V: usize> Eval<'_, '_, A, V> {
    /// Extends `env` by the plan's literals from the `k`-th on. Joins bind `env` in place and
    /// unbind what they bound before the next candidate, so `env` is as it was on return
    /// (a binding is copied only when it is complete, or by the step function's kinds).
    fn extend(&mut self, p: &Plan<'_>, k: usize, env: &mut [Val; V]) {
        // Only the flag here: the heap is looked at (every 4,096 calls) where a binding is
        // kept, the one place this evaluation allocates.
        if self.acc.count > self.limit || self.model.over_memory() {
            return;
        }
        let Some((l, u, at, how)) = p.lits.get(k) else {
            if self.model.out_of_memory() {
                return;
            }
            let r = p.rule;
            let head: [Val; A] = super::bind::instantiate(&r.head, env);
            let acc = &mut *self.acc;
            acc.count += 1;
            let k = super::rounds::key(&head);
            self.rels[p.head].round.prefetch(k);
            acc.pending.push((p.head, head, r.id, k));
            if acc.unit && acc.keep {
                acc.pending_env.push(*env);
            }
            if acc.pending.len() == BATCH {
                acc.flush(self.rels);
            }
            if !acc.unit {
                acc.out.push((r.id, *env));
            }
            return;
        };
        let mut set = [0u8; MAX_ARITY];
        if *u == Use::Base {
            match (how, self.model.passes_if(*how == How::Test, l, env)) {
                (How::Join, _) => {
                    for (t, _) in self.model.join_slice(l, env) {
                        if let Some(n) = unify_in_place(l, env, t, &mut set) {
                            self.extend(p, k + 1, env);
                            unbind(env, &set[..n]);
                        }
                    }
                }
                (How::Test, Some(true)) => self.extend(p, k + 1, env),
                (How::Test, Some(false)) => {}
                _ => {
                    for (mut e, _) in self.model.step(l, env) {
                        self.extend(p, k + 1, &mut e);
                    }
                }
            }
            return;
        }
        let rel = &self.rels[*at];
        let round = self.round;
        // Every fact in `rel` arrived by this round; `Old` takes the earlier rounds'.
        let fresh = |r: u32| *u != Use::Old || r < round;
        let full = l.full_mask();
        if l.mask == full {
            let t: [Val; A] = super::bind::instantiate(&l.args, env);
            if rel.round.get(&t).is_some_and(fresh) {
                self.extend(p, k + 1, env);
            }
        } else if l.mask == 0 {
            for &(t, r) in &rel.list {
                if !fresh(r) {
                    break; // arrival order is round order
                }
                if let Some(n) = unify_in_place(l, env, &t, &mut set) {
                    self.extend(p, k + 1, env);
                    unbind(env, &set[..n]);
                }
            }
        } else if let Some(ts) = rel.idx.get(&l.mask).and_then(|ix| ix.get(&key_of::<A, V>(l, env)))
        {
            for (t, r) in ts {
                if !fresh(*r) {
                    break;
                }
                if let Some(n) = unify_in_place(l, env, t, &mut set) {
                    self.extend(p, k + 1, env);
                    unbind(env, &set[..n]);
                }
            }
        }
    }
}
