//! Extending a partial binding by one literal: the step both engines (crepe's and the
//! semi-naive one) take, over the facts, the indexes and the built-ins computed lazily.

#![allow(clippy::needless_range_loop)] // fixed-size arrays indexed in step with an arity

use super::{FactMap, Index, Model};
use crate::ast::CmpOp;
use crate::bind::{arg_val, compare, instantiate, key_of, unify};
use crate::builtin::{measure, metric, pair_holds, unary, Builtin};
use crate::ir::{Arg, CLit, LitKind};
use crate::value::{arith, Env, Tuple, Val, WideTuple, NARROW_ARITY};

/// Iterator over the extensions of a partial binding (of `V` variables) by one literal, with
/// the score of the fact used (1 for tests and built-ins).
pub(crate) enum StepIter<'a, const V: usize = { crate::value::NARROW_VARS }> {
    /// No extension.
    Empty,
    /// At most one.
    One(Option<([Val; V], f64)>),
    /// An index join.
    Join {
        /// The literal.
        lit: &'a CLit,
        /// The binding so far.
        env: [Val; V],
        /// The candidate facts.
        it: std::slice::Iter<'a, (Tuple, f64)>,
    },
    /// An index join on a wide relation.
    JoinWide {
        /// The literal.
        lit: &'a CLit,
        /// The binding so far.
        env: [Val; V],
        /// The candidate facts.
        it: std::slice::Iter<'a, (WideTuple, f64)>,
    },
    /// Computed extensions (dense built-ins).
    Many(std::vec::IntoIter<([Val; V], f64)>),
}

impl<const V: usize> Iterator for StepIter<'_, V> {
    type Item = ([Val; V], f64);
    fn next(&mut self) -> Option<([Val; V], f64)> {
        match self {
            StepIter::Empty => None,
            StepIter::One(o) => o.take(),
            StepIter::Join { lit, env, it } => next_join(lit, env, it),
            StepIter::JoinWide { lit, env, it } => next_join(lit, env, it),
            StepIter::Many(v) => v.next(),
        }
    }
}

/// The next extension of `env` by `lit` among the candidate facts `it` (narrow or wide).
#[inline(always)]
fn next_join<const A: usize, const V: usize>(
    lit: &CLit,
    env: &[Val; V],
    it: &mut std::slice::Iter<'_, ([Val; A], f64)>,
) -> Option<([Val; V], f64)> {
    for (t, s) in it.by_ref() {
        if let Some(e) = unify(lit, env, t) {
            return Some((e, *s));
        }
    }
    None
}

/// Whether a fact of `l`'s relation matches `env` (what a negation asks): by its index when
/// an argument is `_`, else by the instantiated fact.
#[inline(always)]
fn exists<const A: usize, const V: usize>(
    facts: Option<&FactMap<A>>,
    index: &Index<A>,
    l: &CLit,
    env: &[Val; V],
) -> bool {
    let any = l.args[..l.arity as usize].iter().any(|a| matches!(a, Arg::Any));
    if any {
        index.contains_key(&(l.pred, l.mask, key_of(l, env)))
    } else {
        facts.is_some_and(|f| f.contains_key(&instantiate::<A, V>(&l.args, env)))
    }
}

/// The extensions of `env` by a positive or negated literal on facts held as `A`-value
/// tuples (`facts`: its relation's; `index`: the indexes of that width), the candidate facts
/// of a join wrapped by `join`: one step for narrow and wide relations alike.
#[inline(always)]
fn step_facts<'a, const A: usize, const V: usize>(
    facts: Option<&'a FactMap<A>>,
    index: &'a Index<A>,
    l: &'a CLit,
    env: &[Val; V],
    join: impl FnOnce(&'a CLit, [Val; V], std::slice::Iter<'a, ([Val; A], f64)>) -> StepIter<'a, V>,
) -> StepIter<'a, V> {
    if l.kind == LitKind::Neg {
        return StepIter::One((!exists(facts, index, l, env)).then_some((*env, 1.0)));
    }
    if l.mask == l.full_mask() {
        match facts.and_then(|f| f.get(&instantiate::<A, V>(&l.args, env))) {
            Some(&s) => StepIter::One(Some((*env, s))),
            None => StepIter::Empty,
        }
    } else {
        match index.get(&(l.pred, l.mask, key_of(l, env))) {
            Some(v) => join(l, *env, v.iter()),
            None => StepIter::Empty,
        }
    }
}

impl Model<'_> {
    /// The object index of a value, if it names an object.
    pub(crate) fn object_of(&self, v: Val) -> Option<usize> {
        self.obj_by_sym.get(&v).copied()
    }

    /// The extensions of `env` by literal `l` without their scores, each counted against the
    /// memory bound (one step can yield thousands: a join on an unbound variable), and none
    /// once the heap is past it.
    pub(crate) fn extensions<'a>(
        &'a self,
        l: &'a CLit,
        env: &Env,
    ) -> impl Iterator<Item = Env> + 'a {
        self.step(l, env).map(|x| x.0).take_while(move |_| !self.out_of_memory())
    }

    /// A literal on a wide relation (positive or negated), on the wide facts and indexes.
    #[cold]
    fn step_wide<'a, const V: usize>(&'a self, l: &'a CLit, env: &[Val; V]) -> StepIter<'a, V> {
        step_facts(self.wide_facts.get(&l.pred), &self.wide_index, l, env, |lit, env, it| {
            StepIter::JoinWide { lit, env, it }
        })
    }

    /// The candidate facts of a positive literal on a narrow relation looked up by a partial
    /// key (what [`Model::step`] joins, in the same order), for the semi-naive joins that bind
    /// in place. Only for such a literal (`seminaive` decides it once per plan).
    #[inline]
    pub(crate) fn join_slice<const V: usize>(&self, l: &CLit, env: &[Val; V]) -> &[(Tuple, f64)] {
        self.index.get(&(l.pred, l.mask, key_of(l, env))).map_or(&[], |v| v.as_slice())
    }

    /// [`Model::passes`] when `test`, else `None`.
    #[inline]
    pub(crate) fn passes_if<const V: usize>(
        &self,
        test: bool,
        l: &CLit,
        env: &[Val; V],
    ) -> Option<bool> {
        if test {
            self.passes(l, env)
        } else {
            None
        }
    }

    /// Whether an evaluation passed the memory bound (the flag [`Model::out_of_memory`]
    /// sets; the heap is not looked at).
    #[inline]
    pub(crate) fn over_memory(&self) -> bool {
        self.over_memory.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Whether `env` passes a literal that binds nothing (a positive narrow literal with every
    /// argument bound, a narrow negation, a comparison of bound values), as [`Model::step`]
    /// decides it; `None` for any other literal.
    #[inline]
    pub(crate) fn passes<const V: usize>(&self, l: &CLit, env: &[Val; V]) -> Option<bool> {
        match l.kind {
            _ if l.is_wide() => None,
            LitKind::Base if l.mask == l.full_mask() => Some(
                self.facts[l.pred as usize]
                    .contains_key(&instantiate::<NARROW_ARITY, V>(&l.args, env)),
            ),
            LitKind::Neg => Some(!exists(Some(&self.facts[l.pred as usize]), &self.index, l, env)),
            LitKind::Cmp(op) => {
                let (a, b) = (arg_val(&l.args[0], env), arg_val(&l.args[1], env));
                if op == CmpOp::Eq && (a.is_none() || b.is_none()) {
                    return None; // it binds
                }
                Some(!a.is_none() && !b.is_none() && compare(op, a, b))
            }
            _ => None,
        }
    }

    /// The extensions of `env` by literal `l` (not `Rec`, which crepe joins itself).
    pub(crate) fn step<'a, const V: usize>(
        &'a self,
        l: &'a CLit,
        env: &[Val; V],
    ) -> StepIter<'a, V> {
        if self.out_of_memory() {
            return StepIter::Empty;
        }
        match l.kind {
            LitKind::Base | LitKind::Neg if l.is_wide() => self.step_wide(l, env),
            LitKind::Base | LitKind::Neg => {
                let facts = Some(&self.facts[l.pred as usize]);
                step_facts(facts, &self.index, l, env, |lit, env, it| StepIter::Join {
                    lit,
                    env,
                    it,
                })
            }
            LitKind::Rec => StepIter::Empty,
            LitKind::Agg(_) => self.step_aggregate(l, env),
            LitKind::Lazy(b) => {
                // Most calls have their objects bound and yield at most one extension: that
                // one needs no vector.
                let (mut first, mut more) = (None, Vec::new());
                self.lazy(b, l, env, &mut |e| {
                    match first {
                        None => first = Some(e),
                        Some(_) => more.push((e, 1.0)),
                    }
                    true
                });
                match first {
                    None => StepIter::Empty,
                    Some(e) if more.is_empty() => StepIter::One(Some((e, 1.0))),
                    Some(e) => {
                        more.insert(0, (e, 1.0));
                        StepIter::Many(more.into_iter())
                    }
                }
            }
            LitKind::NegLazy(b) => {
                let mut none = true;
                self.lazy(b, l, env, &mut |_| {
                    none = false;
                    false
                });
                StepIter::One(none.then_some((*env, 1.0)))
            }
            LitKind::Arith(op) => {
                let (a, b) = (arg_val(&l.args[1], env), arg_val(&l.args[2], env));
                match arith(op, a, b) {
                    Ok(Some(r)) => {
                        let mut e = *env;
                        match l.args[0] {
                            Arg::Var(v) if e[v as usize].is_none() => e[v as usize] = r,
                            d if arg_val(&d, env) == r => {}
                            _ => return StepIter::Empty,
                        }
                        StepIter::One(Some((e, 1.0)))
                    }
                    Ok(None) => StepIter::Empty,
                    Err(f) => {
                        // The first fault is kept and reported by whoever ran the rules.
                        if let Ok(mut first) = self.arith_fault.lock() {
                            first.get_or_insert((l.pred, f, a, b));
                        }
                        StepIter::Empty
                    }
                }
            }
            LitKind::Cmp(op) => {
                let (a, b) = (arg_val(&l.args[0], env), arg_val(&l.args[1], env));
                if op == CmpOp::Eq && (a.is_none() || b.is_none()) {
                    let mut e = *env;
                    match (l.args[0], l.args[1]) {
                        (Arg::Var(v), _) if a.is_none() && !b.is_none() => e[v as usize] = b,
                        (_, Arg::Var(v)) if b.is_none() && !a.is_none() => e[v as usize] = a,
                        _ => return StepIter::Empty,
                    }
                    StepIter::One(Some((e, 1.0)))
                } else if !a.is_none() && !b.is_none() && compare(op, a, b) {
                    StepIter::One(Some((*env, 1.0)))
                } else {
                    StepIter::Empty
                }
            }
        }
    }

    /// The candidate objects of an argument: the one it is bound to (none if it is bound to
    /// no object), or all.
    fn candidates<const V: usize>(&self, a: &Arg, env: &[Val; V]) -> std::ops::Range<usize> {
        let v = arg_val(a, env);
        if v.is_none() {
            0..self.objs.len()
        } else {
            match self.object_of(v) {
                Some(i) => i..i + 1,
                None => 0..0,
            }
        }
    }

    /// Calls `emit` with each of a dense built-in's extensions of `env`, in object order,
    /// until it returns false.
    fn lazy<const V: usize>(
        &self,
        b: Builtin,
        l: &CLit,
        env: &[Val; V],
        emit: &mut dyn FnMut([Val; V]) -> bool,
    ) {
        let xs = self.candidates(&l.args[0], env);
        if unary(b) {
            for i in xs {
                let x = &self.objs[i];
                let t = [x.sym, Val::num(measure(b, &x.se)), Val::NONE, Val::NONE];
                if let Some(e) = unify(l, env, &t) {
                    if !emit(e) {
                        return;
                    }
                }
            }
            return;
        }
        let ys = self.candidates(&l.args[1], env);
        for i in xs {
            for j in ys.clone() {
                if i == j {
                    continue;
                }
                let (x, y) = (&self.objs[i], &self.objs[j]);
                let mut t = [x.sym, y.sym, Val::NONE, Val::NONE];
                match b {
                    Builtin::Distance | Builtin::Gap => t[2] = Val::num(metric(b, &x.se, &y.se)),
                    Builtin::Offset => {
                        t[2] = Val::num(y.se.x - x.se.x);
                        t[3] = Val::num(y.se.y - x.se.y);
                    }
                    _ => {
                        if !pair_holds(b, &x.se, &y.se) {
                            continue;
                        }
                    }
                }
                if let Some(e) = unify(l, env, &t) {
                    if !emit(e) {
                        return;
                    }
                }
            }
        }
    }
}
