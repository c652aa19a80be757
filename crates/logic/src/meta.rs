//! The one compiled crepe program: a meta-interpreter that runs the loaded rules as data.
//!
//! Rules and their planned body literals are input relations; a `Partial(rule, depth, env)`
//! grows one literal at a time. Literals on complete facts (lower strata, scene, anchored),
//! negations, comparisons and dense built-ins are evaluated by the model's step function
//! through its Fx-hashed indexes; literals on the stratum's own predicates (recursion) join
//! inside crepe on `Idx`, which crepe indexes by (predicate, lookup shape, key). A rule that
//! reaches full depth derives its head. Each call runs one stratum (`derive.rs`) or one task's
//! precondition (`solve.rs`).

// `ModelRef` is hashed by address; the model's interior-mutable fault cell is no part of it.
#![allow(clippy::mutable_key_type)]

use std::hash::{Hash, Hasher};

use crepe::crepe;
use rustc_hash::FxBuildHasher;

use super::bind::{instantiate, key_of, project, unify, EMPTY_ENV};
use super::ir::{Arg, CLit, CRule, LitKind};
use super::model::Model;
use super::value::{Env, Tuple, MAX_ARITY};

/// A literal of the program, compared and hashed by address: the literal is 16 arguments
/// wide, and crepe copies its relations' tuples at every join.
#[derive(Clone, Copy)]
pub(crate) struct LitRef<'a>(&'a CLit);

impl PartialEq for LitRef<'_> {
    fn eq(&self, o: &Self) -> bool {
        std::ptr::eq(self.0, o.0)
    }
}
impl Eq for LitRef<'_> {}
impl Hash for LitRef<'_> {
    fn hash<H: Hasher>(&self, h: &mut H) {
        (self.0 as *const CLit as usize).hash(h)
    }
}

/// A rule's head arguments, compared and hashed by address (as [`LitRef`]).
#[derive(Clone, Copy)]
pub(crate) struct HeadRef<'a>(&'a [Arg; MAX_ARITY]);

impl PartialEq for HeadRef<'_> {
    fn eq(&self, o: &Self) -> bool {
        std::ptr::eq(self.0, o.0)
    }
}
impl Eq for HeadRef<'_> {}
impl Hash for HeadRef<'_> {
    fn hash<H: Hasher>(&self, h: &mut H) {
        (self.0 as *const [Arg; MAX_ARITY] as usize).hash(h)
    }
}

/// A reference to the model, compared and hashed by address (there is one per run).
#[derive(Clone, Copy)]
pub(crate) struct ModelRef<'a>(&'a Model<'a>);

impl PartialEq for ModelRef<'_> {
    fn eq(&self, o: &Self) -> bool {
        std::ptr::eq(self.0, o.0)
    }
}
impl Eq for ModelRef<'_> {}
impl Hash for ModelRef<'_> {
    fn hash<H: Hasher>(&self, h: &mut H) {
        (self.0 as *const Model<'_> as usize).hash(h)
    }
}

crepe! {
    @input
    struct Ctx<'a>(ModelRef<'a>);
    @input
    struct Start(u32);
    @input
    struct Empty(u32);
    @input
    struct StepBase<'a>(u32, u8, LitRef<'a>);
    @input
    struct StepRec<'a>(u32, u8, LitRef<'a>);
    @input
    struct LastBase<'a>(u32, u8, LitRef<'a>);
    @input
    struct LastRec<'a>(u32, u8, LitRef<'a>);
    @input
    struct Head<'a>(u32, u32, HeadRef<'a>);
    @input
    struct Need(u32, u16);
    @input
    struct Seed(u32, Tuple);

    struct Partial(u32, u8, Env);
    struct Derived(u32, Tuple);
    struct Idx(u32, u16, Tuple, Tuple);

    @output
    struct Complete(u32, Env);

    Partial(r, 0, EMPTY_ENV) <- Start(r);
    Partial(r, d + 1, e2) <-
        Partial(r, d, e), StepBase(r, d, l), Ctx(c), for e2 in c.0.extensions(l.0, &e);
    Partial(r, d + 1, e2) <-
        Partial(r, d, e), StepRec(r, d, l),
        let p = l.0.pred, let m = l.0.mask, let k = key_of(l.0, &e),
        Idx(p, m, k, t),
        let Some(e2) = unify(l.0, &e, &t);
    // The last literal completes the rule directly: no partial is stored at full depth.
    Complete(r, e2) <-
        Partial(r, d, e), LastBase(r, d, l), Ctx(c), for e2 in c.0.extensions(l.0, &e);
    Complete(r, e2) <-
        Partial(r, d, e), LastRec(r, d, l),
        let p = l.0.pred, let m = l.0.mask, let k = key_of(l.0, &e),
        Idx(p, m, k, t),
        let Some(e2) = unify(l.0, &e, &t);
    Complete(r, EMPTY_ENV) <- Empty(r);
    Derived(p, t) <- Complete(r, e), Head(r, p, h), let t = instantiate(h.0, &e);
    Derived(p, t) <- Seed(p, t);
    Idx(p, m, k, t) <- Derived(p, t), Need(p, m), let k = project(&t, m);
}

/// Runs the rules (one stratum, or one task's precondition) on the model; returns every
/// complete binding `(rule id, env)`. Narrow rules only (`CRule::wide` false).
pub fn run(model: &Model<'_>, rules: &[&CRule]) -> Vec<(u32, Env)> {
    run_seeded(model, rules, Vec::new())
}

/// Like [`run`], with `seeds`: facts of the stratum's own predicates known before it runs
/// (tuples of `.input` relations that rules also derive), which its recursive literals join.
pub fn run_seeded<'a>(
    model: &'a Model<'_>,
    rules: &[&'a CRule],
    seeds: Vec<(u32, Tuple)>,
) -> Vec<(u32, Env)> {
    let mut rt = Crepe::new();
    rt.extend(seeds.into_iter().map(|(p, t)| Seed(p, t)));
    rt.extend([Ctx(ModelRef(model))]);
    let (mut starts, mut empties, mut base, mut rec, mut lbase, mut lrec, mut heads, mut need) = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
    );
    for r in rules {
        let n = r.lits.len();
        if n == 0 {
            empties.push(Empty(r.id));
        } else {
            starts.push(Start(r.id));
        }
        for (d, l) in r.lits.iter().enumerate() {
            let last = d + 1 == n;
            if l.kind == LitKind::Rec {
                need.push(Need(l.pred, l.mask));
                if last {
                    lrec.push(LastRec(r.id, d as u8, LitRef(l)));
                } else {
                    rec.push(StepRec(r.id, d as u8, LitRef(l)));
                }
            } else if last {
                lbase.push(LastBase(r.id, d as u8, LitRef(l)));
            } else {
                base.push(StepBase(r.id, d as u8, LitRef(l)));
            }
        }
        heads.push(Head(r.id, r.head_pred, HeadRef(&r.head)));
    }
    rt.extend(starts);
    rt.extend(empties);
    rt.extend(base);
    rt.extend(rec);
    rt.extend(lbase);
    rt.extend(lrec);
    rt.extend(heads);
    rt.extend(need);
    let (complete,) = rt.run_with_hasher::<FxBuildHasher>();
    complete.into_iter().map(|Complete(r, e)| (r, e)).collect()
}
