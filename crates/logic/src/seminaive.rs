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

use super::bind::{arg_val, key_of};
use super::ir::{Arg, CLit, CRule, LitKind};
use super::model::{Model, ModelError};
use super::rounds::{Key, Rounds, Table};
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
    /// Per lookup shape (mask): key → facts and their rounds, in arrival order. A plan's
    /// literal names its shape's position here ([`Step::ix`]), so a step hashes only the key.
    idx: Vec<(u16, ByKey<A>)>,
}

impl<const A: usize> Rel<A> {
    fn new(pred: u32) -> Self {
        Rel { pred, round: Rounds::default(), list: Vec::new(), idx: Vec::new() }
    }

    fn insert(&mut self, t: [Val; A], round: u32) {
        self.round.insert(&t, round);
        self.list.push((t, round));
        for (m, ix) in self.idx.iter_mut() {
            ix.entry(super::bind::project(&t, *m)).or_default().push((t, round));
        }
    }

    /// The position in [`Rel::idx`] of the index of shape `mask` (made if new; `mask` not 0).
    fn ensure_index(&mut self, mask: u16) -> usize {
        if let Some(i) = self.idx.iter().position(|(m, _)| *m == mask) {
            return i;
        }
        let mut ix: ByKey<A> = FxHashMap::default();
        for &(t, r) in &self.list {
            ix.entry(super::bind::project(&t, mask)).or_default().push((t, r));
        }
        self.idx.push((mask, ix));
        self.idx.len() - 1
    }
}

/// A rule's body in one evaluation order: its literals with their lookup shapes, and for each
/// recursive literal which facts it may use.
struct Plan<'r> {
    rule: &'r CRule,
    /// The head's relation (its slot among the stratum's).
    head: usize,
    /// Its literals in order.
    lits: Vec<Step>,
}

/// One literal of a plan, with what is decided about it once rather than per step.
#[derive(Clone, Copy)]
struct Step {
    lit: CLit,
    /// Which facts it uses (recursive literals).
    uses: Use,
    /// A recursive literal's relation (its slot among the stratum's).
    at: usize,
    /// How a literal that is not recursive is evaluated.
    how: How,
    /// A recursive literal's index of its shape, in its relation's [`Rel::idx`]; a base
    /// literal's packed index, in [`Eval::base`] (`usize::MAX`: none, the model's index).
    ix: usize,
    /// A base literal's key positions (its shape's, at most two: `klen`), for its packed index.
    kpos: [u8; 2],
    klen: u8,
    /// How a candidate fact binds the binding.
    binder: Binder,
}

impl Step {
    fn new(lit: CLit, uses: Use, at: usize) -> Step {
        // The delta literal and a recursive literal with nothing bound scan facts that were
        // not looked up by key; every other join draws its candidates by the shape's key.
        let keyed = uses != Use::Delta && lit.mask != 0;
        let (mut kpos, mut klen) = ([0u8; 2], 0u8);
        for i in (0..lit.arity).filter(|&i| lit.mask & (1 << i) != 0) {
            if klen < 3 {
                if klen < 2 {
                    kpos[klen as usize] = i;
                }
                klen += 1;
            }
        }
        Step {
            lit,
            uses,
            at,
            how: how(&lit),
            ix: usize::MAX,
            kpos,
            klen,
            binder: Binder::new(&lit, keyed),
        }
    }

    /// The key of this base literal's packed index under `env` ([`BaseIndex`]): the values
    /// of its shape's positions, 32 bits each; `None` when one does not pack.
    #[inline(always)]
    fn packed_key<const V: usize>(&self, env: &[Val; V]) -> Option<u64> {
        let a = arg_val(&self.lit.args[self.kpos[0] as usize], env).packed32()?;
        let b = if self.klen == 2 {
            arg_val(&self.lit.args[self.kpos[1] as usize], env).packed32()?
        } else {
            0
        };
        Some(a as u64 | (b as u64) << 32)
    }
}

/// A base relation's facts by one lookup shape of one or two positions, keyed by their packed
/// values ([`Step::packed_key`]) in an open-addressing table: the facts of a key are the
/// model's index's own slice, in its order, so a join sees what [`Model::join_slice`] gives.
/// A probe costs one multiplication and, mostly, one cache line, where the model's one map
/// of every relation and shape hashes a 40-byte key; most probes of a recursive program find
/// nothing (a load of a field no object of the round has), so the probe is the step. Keys
/// that do not pack are looked up in the model's index.
type BaseIndex<'m> = Table<u64, &'m [(Tuple, f64)]>;

/// The packed index of base literal `s`'s relation and shape (of one or two positions) on
/// the model's facts. It depends on the shape alone, not on the literal (whose shape may
/// hold constants): each fact's key, the values at the shape's positions, maps to the model's
/// facts of that key, looked up through a literal with a variable at each of them.
fn base_index<'m, const V: usize>(model: &'m Model<'_>, s: &Step) -> BaseIndex<'m> {
    let mut by_key = s.lit;
    let positions = (0..by_key.arity as usize).filter(|&i| by_key.mask & (1 << i) != 0);
    for i in positions.clone() {
        by_key.args[i] = Arg::Var(i as u8);
    }
    let key = Step { lit: by_key, ..*s };
    let mut table = BaseIndex::sparse();
    for f in model.facts[by_key.pred as usize].keys() {
        let mut env = [Val::NONE; V];
        for i in positions.clone() {
            env[i] = f[i];
        }
        let Some(k) = key.packed_key(&env) else { continue };
        if table.get(k).is_none() {
            // Not empty: `f` is one of them.
            table.insert(k, model.join_slice(&by_key, &env));
        }
    }
    table
}

/// How a literal's candidate facts extend a binding, worked out from its lookup shape: which
/// positions bind a free variable, which must equal what is bound. Where the candidates were
/// drawn by the shape's key, the shape's positions match already and are not tested again.
/// The variables a literal binds are free whenever it is reached (the shape is the bound
/// positions), so binding a candidate is copies and tests, and unbinding is one pass.
#[derive(Clone, Copy)]
struct Binder {
    /// `(position, variable)`: the variable, free before the literal, takes the fact's value.
    set: [(u8, u8); MAX_ARITY],
    nset: u8,
    /// `(position, argument)`: the fact's value must equal the argument's (after `set`).
    test: [(u8, Arg); MAX_ARITY],
    ntest: u8,
}

impl Binder {
    fn new(l: &CLit, keyed: bool) -> Binder {
        let mut b = Binder {
            set: [(0, 0); MAX_ARITY],
            nset: 0,
            test: [(0, Arg::Any); MAX_ARITY],
            ntest: 0,
        };
        for i in 0..l.arity as usize {
            let in_shape = l.mask & (1 << i) != 0;
            let a = l.args[i];
            let test = match a {
                Arg::Any => false,
                Arg::Const(_) => !(in_shape && keyed),
                Arg::Var(_) if in_shape => !keyed,
                Arg::Var(v) => b.set[..b.nset as usize].iter().any(|&(_, w)| w == v),
            };
            if test {
                b.test[b.ntest as usize] = (i as u8, a);
                b.ntest += 1;
            } else if let (Arg::Var(v), false) = (a, in_shape) {
                b.set[b.nset as usize] = (i as u8, v);
                b.nset += 1;
            }
        }
        b
    }

    /// Binds `env`'s free variables of the literal to fact `t`'s values: whether `t` matches.
    /// The variables are bound either way ([`Binder::unbind`] clears them).
    #[inline(always)]
    fn bind<const A: usize, const V: usize>(&self, env: &mut [Val; V], t: &[Val; A]) -> bool {
        for &(i, v) in &self.set[..self.nset as usize] {
            env[v as usize] = t[i as usize];
        }
        self.test[..self.ntest as usize].iter().all(|(i, a)| arg_val(a, env) == t[*i as usize])
    }

    /// Clears what [`Binder::bind`] bound.
    #[inline]
    fn unbind<const V: usize>(&self, env: &mut [Val; V]) {
        for &(_, v) in &self.set[..self.nset as usize] {
            env[v as usize] = Val::NONE;
        }
    }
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
            let lits = r.lits.iter().map(|l| Step::new(*l, Use::Base, 0)).collect();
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
                lits.push(Step::new(l, u, at));
            }
            per_delta.push(Plan { rule: r, head, lits });
        }
    }
    for p in once.iter_mut().chain(&mut per_delta) {
        for s in &mut p.lits {
            if s.uses == Use::Base {
                model.ensure_lit_index(&s.lit);
            } else if s.uses != Use::Delta && s.lit.mask != 0 && s.lit.mask != s.lit.full_mask() {
                s.ix = rels[s.at].ensure_index(s.lit.mask);
            }
        }
    }
    let model: &Model<'_> = model;
    // The packed indexes of the plans' base joins, one per (predicate, shape).
    let mut base: Vec<BaseIndex<'_>> = Vec::new();
    let mut base_of: FxHashMap<(u32, u16), usize> = FxHashMap::default();
    for p in once.iter_mut().chain(&mut per_delta) {
        for s in &mut p.lits {
            if s.uses == Use::Base && s.how == How::Join && (1..=2).contains(&s.klen) {
                s.ix = *base_of.entry((s.lit.pred, s.lit.mask)).or_insert_with(|| {
                    base.push(base_index::<V>(model, s));
                    base.len() - 1
                });
            }
        }
    }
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
    let mut ev = Eval { model, base: &base, rels: &rels, round: 0, acc: &mut acc, limit };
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
        by_delta.entry(p.lits[0].lit.pred).or_default().push(i);
    }
    let mut round = 0u32;
    let mut plans: Vec<usize> = Vec::new();
    loop {
        let mut ev = Eval { model, base: &base, rels: &rels, round, acc: &mut acc, limit };
        // In plan order, so bindings come out in the same order whatever the news.
        plans.clear();
        for p in delta.keys() {
            plans.extend(by_delta.get(p).into_iter().flatten().copied());
        }
        plans.sort_unstable();
        for &i in &plans {
            let p = &per_delta[i];
            let s = &p.lits[0];
            let Some(ts) = delta.get(&s.lit.pred) else { continue };
            for t in ts {
                if s.binder.bind(&mut env, t) {
                    ev.next(p, 1, &mut env);
                }
            }
            s.binder.unbind(&mut env);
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
    /// The packed indexes of base joins ([`Step::ix`]).
    base: &'a [BaseIndex<'a>],
    rels: &'a [Rel<A>],
    round: u32,
    acc: &'a mut Acc<A, V>,
    /// The most complete bindings: past it the evaluation stops (and the caller fails).
    limit: usize,
}

impl<const A: usize, const V: usize> Eval<'_, '_, A, V> {
    /// [`Eval::extend`] from the `k`-th literal, unless that literal is a base join whose
    /// packed index has no fact of `env`'s key: most candidates of a recursive program's joins
    /// end there (points-to: 11.3 M of 11.7 M), and the probe costs less than the call.
    /// A join's facts found by the probe are joined at once ([`Eval::join`]), not looked up
    /// again.
    #[inline(always)]
    fn next(&mut self, p: &Plan<'_>, k: usize, env: &mut [Val; V]) {
        if let Some(s) = p.lits.get(k).filter(|s| s.uses == Use::Base) {
            if let (Some(ix), Some(key)) = (self.base.get(s.ix), s.packed_key(env)) {
                match ix.get(key) {
                    None => return,
                    Some(facts) if s.how == How::Join => return self.join(p, k, env, facts),
                    Some(_) => {}
                }
            }
        }
        self.extend(p, k, env)
    }

    /// The `k`-th literal, a base join, over its candidate `facts`; then the literals after it.
    fn join(&mut self, p: &Plan<'_>, k: usize, env: &mut [Val; V], facts: &[(Tuple, f64)]) {
        if self.acc.count > self.limit || self.model.over_memory() {
            return;
        }
        let b = &p.lits[k].binder;
        for (t, _) in facts {
            if b.bind(env, t) {
                self.next(p, k + 1, env);
            }
        }
        b.unbind(env);
    }

    /// Extends `env` by the plan's literals from the `k`-th on. Joins bind `env` in place and
    /// unbind what they bound before the next candidate, so `env` is as it was on return
    /// (a binding is copied only when it is complete, or by the step function's kinds).
    fn extend(&mut self, p: &Plan<'_>, k: usize, env: &mut [Val; V]) {
        // Only the flag here: the heap is looked at (every 4,096 calls) where a binding is
        // kept, the one place this evaluation allocates.
        if self.acc.count > self.limit || self.model.over_memory() {
            return;
        }
        let Some(s) = p.lits.get(k) else {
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
        let (l, u, b) = (&s.lit, s.uses, &s.binder);
        if u == Use::Base {
            match (s.how, self.model.passes_if(s.how == How::Test, l, env)) {
                (How::Join, _) => {
                    let facts = match (self.base.get(s.ix), s.packed_key(env)) {
                        (Some(ix), Some(key)) => ix.get(key).unwrap_or(&[]),
                        _ => self.model.join_slice(l, env),
                    };
                    self.join(p, k, env, facts)
                }
                (How::Test, Some(true)) => self.next(p, k + 1, env),
                (How::Test, Some(false)) => {}
                _ => {
                    for (mut e, _) in self.model.step(l, env) {
                        self.next(p, k + 1, &mut e);
                    }
                }
            }
            return;
        }
        let rel = &self.rels[s.at];
        let round = self.round;
        // Every fact in `rel` arrived by this round; `Old` takes the earlier rounds'.
        let fresh = |r: u32| u != Use::Old || r < round;
        let full = l.full_mask();
        if l.mask == full {
            let t: [Val; A] = super::bind::instantiate(&l.args, env);
            if rel.round.get(&t).is_some_and(fresh) {
                self.next(p, k + 1, env);
            }
        } else if l.mask == 0 {
            for &(t, r) in &rel.list {
                if !fresh(r) {
                    break; // arrival order is round order
                }
                if b.bind(env, &t) {
                    self.next(p, k + 1, env);
                }
            }
            b.unbind(env);
        } else if let Some(ts) = rel.idx[s.ix].1.get(&key_of::<A, V>(l, env)) {
            for (t, r) in ts {
                if !fresh(*r) {
                    break;
                }
                if b.bind(env, t) {
                    self.next(p, k + 1, env);
                }
            }
            b.unbind(env);
        }
    }
}
