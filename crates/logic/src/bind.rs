//! Bindings of a rule's variables against tuples: the value of an argument, a literal
//! instantiated, a lookup key, unification with a fact, comparisons. Shared by the engines
//! (model, meta-interpreter, top-down search) and the reference evaluator.

#![allow(clippy::needless_range_loop)] // fixed-size arrays indexed in step with an arity

use super::ast::CmpOp;
use super::ir::{Arg, CLit};
use super::value::{Env, Val, WideEnv, MAX_ARITY, MAX_VARS, NARROW_VARS};

// Every function is generic over the binding's width `V` (and the tuple's, `A`): the narrow
// path instantiates them at `Env` and `Tuple`, so its code is what it was before wide rules.

/// A partial binding with nothing bound.
pub const EMPTY_ENV: Env = [Val::NONE; NARROW_VARS];
/// A wide partial binding with nothing bound.
pub const EMPTY_WIDE_ENV: WideEnv = [Val::NONE; MAX_VARS];

/// A binding copied into one of another width: its first `W` values (the others `NONE`), for
/// a binding handed from one path to the other (a wide task's best binding to its proof).
#[inline]
pub fn widen<const V: usize, const W: usize>(env: &[Val; V]) -> [Val; W] {
    let mut w = [Val::NONE; W];
    let n = V.min(W);
    w[..n].copy_from_slice(&env[..n]);
    w
}

/// The value an argument has under a binding (`NONE` if unbound or `_`).
#[inline(always)]
pub fn arg_val<const V: usize>(a: &Arg, env: &[Val; V]) -> Val {
    match a {
        Arg::Var(v) => env[*v as usize],
        Arg::Const(c) => *c,
        Arg::Any => Val::NONE,
    }
}

/// The first `A` arguments under a binding, as a tuple (`A` at least the literal's arity).
#[inline]
pub fn instantiate<const A: usize, const V: usize>(
    args: &[Arg; MAX_ARITY],
    env: &[Val; V],
) -> [Val; A] {
    let mut t = [Val::NONE; A];
    for i in 0..A {
        t[i] = arg_val(&args[i], env);
    }
    t
}

/// The lookup key of a literal: its bound arguments (per its mask), the others `NONE`.
#[inline]
pub fn key_of<const A: usize, const V: usize>(l: &CLit, env: &[Val; V]) -> [Val; A] {
    let mut t = [Val::NONE; A];
    for i in 0..(l.arity as usize).min(A) {
        if l.mask & (1 << i) != 0 {
            t[i] = arg_val(&l.args[i], env);
        }
    }
    t
}

/// A tuple restricted to the positions of `mask`.
#[inline]
pub fn project<const A: usize>(t: &[Val; A], mask: u16) -> [Val; A] {
    let mut k = [Val::NONE; A];
    for i in 0..A {
        if mask & (1 << i) != 0 {
            k[i] = t[i];
        }
    }
    k
}

/// Extends `env` so that the literal's arguments equal `t`, if consistent.
#[inline]
pub fn unify<const A: usize, const V: usize>(
    l: &CLit,
    env: &[Val; V],
    t: &[Val; A],
) -> Option<[Val; V]> {
    let mut e = *env;
    for i in 0..(l.arity as usize).min(A) {
        match l.args[i] {
            Arg::Var(v) => {
                let cur = e[v as usize];
                if cur.is_none() {
                    e[v as usize] = t[i];
                } else if cur != t[i] {
                    return None;
                }
            }
            Arg::Const(c) => {
                if c != t[i] {
                    return None;
                }
            }
            Arg::Any => {}
        }
    }
    Some(e)
}

/// Compares two values: `=`/`!=` on any values, orderings on numbers only (false otherwise).
pub fn compare(op: CmpOp, a: Val, b: Val) -> bool {
    match op {
        CmpOp::Eq => a == b,
        CmpOp::Ne => a != b,
        _ => match (a.as_micro(), b.as_micro()) {
            (Some(x), Some(y)) => match op {
                CmpOp::Lt => x < y,
                CmpOp::Le => x <= y,
                CmpOp::Gt => x > y,
                _ => x >= y,
            },
            _ => false,
        },
    }
}
