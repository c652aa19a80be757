//! Evaluating an aggregate (`count`, `sum`, `min`, `max` over a body) inside a rule: once its
//! group keys are bound, its body's distinct bindings are enumerated on the model's complete
//! facts (the body's relations are in lower strata, so they are complete when it is reached)
//! and folded into one value, cached per (aggregate, keys) for the rest of the model's life.
//!
//! Graded truth: every fact the model holds counts, whatever its score; the aggregate literal
//! itself scores 1, as a negation does (it states a property of the set of facts, not of one
//! of them), so a derived fact's score is the product of its other positive literals'.

use std::ops::ControlFlow;

use rustc_hash::FxHashSet;

use super::ast::AggFunc;
use super::bind::arg_val;
use super::ir::{Aggregate, Arg, CLit};
use super::model::{Model, StepIter};
use super::topdown::search;
use super::value::{ArithFault, Val};

impl Model<'_> {
    /// The extension of `env` by an aggregate literal: its result bound (or checked).
    pub(crate) fn step_aggregate<const V: usize>(
        &self,
        l: &CLit,
        env: &[Val; V],
    ) -> StepIter<'_, V> {
        let Some(v) = self.aggregate(l.pred, env) else { return StepIter::Empty };
        let mut e = *env;
        match l.args[0] {
            Arg::Var(d) if e[d as usize].is_none() => e[d as usize] = v,
            d if arg_val(&d, env) == v => {}
            _ => return StepIter::Empty,
        }
        StepIter::One(Some((e, 1.0)))
    }

    /// Builds the indexes an aggregate's body looks up (nested aggregates' included).
    pub(crate) fn ensure_aggregate_indexes(&mut self, agg: u32) {
        let prog = self.prog;
        if let Some(a) = prog.aggs.get(agg as usize) {
            for l in &a.lits {
                self.ensure_lit_index(l);
            }
        }
    }

    /// The value of aggregate `id` for the group keys bound in `env`.
    fn aggregate<const V: usize>(&self, id: u32, env: &[Val; V]) -> Option<Val> {
        let agg = &self.prog.aggs[id as usize];
        let key: (u32, Vec<Val>) = (id, agg.keys.iter().map(|&k| env[k as usize]).collect());
        // The lock is not held while computing: a nested aggregate takes it again.
        if let Some(v) = self.agg_cache.lock().ok().and_then(|c| c.get(&key).copied()) {
            return v;
        }
        let mut start = [Val::NONE; V];
        for &k in &agg.keys {
            start[k as usize] = env[k as usize];
        }
        // Distinct bindings of the body: the keys are fixed, so these are the distinct
        // tuples of the aggregate's own variables (Soufflé counts tuples, not derivations).
        let mut seen: FxHashSet<[Val; V]> = FxHashSet::default();
        let mut floor = -1.0;
        let _ = search(self, &agg.lits, &start, 1.0, &mut floor, &mut |e, _| {
            seen.insert(*e);
            ControlFlow::Continue(-1.0)
        });
        let v = self.fold(agg, &seen);
        if let Ok(mut c) = self.agg_cache.lock() {
            c.insert(key, v);
        }
        v
    }

    /// Folds the bindings into the aggregate's value; an overflow of `sum` is recorded as the
    /// run's arithmetic fault (at the aggregate) and gives no value.
    fn fold<const V: usize>(&self, agg: &Aggregate, envs: &FxHashSet<[Val; V]>) -> Option<Val> {
        let target = |e: &[Val; V]| agg.target.map_or(Val::NONE, |t| arg_val(&t, e));
        match agg.func {
            AggFunc::Count => Val::int(envs.len() as i64),
            AggFunc::Sum => {
                let mut xs: Vec<i128> =
                    envs.iter().map(|e| target(e).as_micro()).collect::<Option<_>>()?;
                xs.sort_unstable();
                // Exact in i128 (no realistic count of values can overflow it); only the
                // total must be a number of the engine.
                let total: i128 = xs.iter().sum();
                match Val::from_micro(total) {
                    Some(v) => Some(v),
                    None => {
                        self.sum_overflow(agg, &xs);
                        None
                    }
                }
            }
            AggFunc::Min | AggFunc::Max => {
                let mut best: Option<(i128, Val)> = None;
                for e in envs {
                    let v = target(e);
                    let m = v.as_micro()?;
                    let better = match best {
                        None => true,
                        Some((b, _)) if agg.func == AggFunc::Min => m < b,
                        Some((b, _)) => m > b,
                    };
                    if better {
                        best = Some((m, v));
                    }
                }
                best.map(|b| b.1)
            }
        }
    }

    /// Records the overflow of a sum: the first partial sum (values in ascending order) that
    /// leaves the range, as its two operands.
    fn sum_overflow(&self, agg: &Aggregate, xs: &[i128]) {
        let mut acc: i128 = 0;
        let mut operands = (Val::NONE, Val::NONE);
        for &x in xs {
            let next = acc + x;
            if Val::from_micro(next).is_none() {
                operands = (
                    Val::from_micro(acc).unwrap_or(Val::NONE),
                    Val::from_micro(x).unwrap_or(Val::NONE),
                );
                break;
            }
            acc = next;
        }
        if let Ok(mut first) = self.arith_fault.lock() {
            first.get_or_insert((agg.site, ArithFault::Overflow, operands.0, operands.1));
        }
    }
}
