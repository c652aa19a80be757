//! The points-to analysis of tests/logic/pointsto.rules written as a compiled `crepe!`
//! program: the yardstick the engine's run of the same rules is measured against. Symbols are
//! interned to `u32`; the rules are the .rules file's, literal for literal, in its order.

#![allow(dead_code)] // each includer uses part of it

use crepe::crepe;
use rustc_hash::FxHashMap;

use super::generate::Facts;

crepe! {
    @input
    struct Alloc(u32, u32, u32);
    @input
    struct Assign(u32, u32);
    @input
    struct Load(u32, u32, u32);
    @input
    struct Store(u32, u32, u32);
    @input
    struct Sload(u32, u32);
    @input
    struct Sstore(u32, u32);
    @input
    struct Cast(u32, u32, u32);
    @input
    struct Call(u32, u32);
    @input
    struct Vcall(u32, u32, u32);
    @input
    struct Insite(u32, u32);
    @input
    struct Actual(u32, u32, u32);
    @input
    struct Formal(u32, u32, u32);
    @input
    struct Retvar(u32, u32);
    @input
    struct Callres(u32, u32);
    @input
    struct Thisvar(u32, u32);
    @input
    struct Htype(u32, u32);
    @input
    struct Method(u32, u32, u32);
    @input
    struct Subtype(u32, u32);
    @input
    struct Entry(u32);

    struct Subtypeof(u32, u32);
    struct Defines(u32, u32);
    struct Dispatch(u32, u32, u32);
    struct Spt(u32, u32);
    struct Passarg(u32, u32);
    struct Passret(u32, u32);
    @output
    struct Vpt(u32, u32);
    @output
    struct Hpt(u32, u32, u32);
    @output
    struct Cg(u32, u32);
    @output
    struct Reach(u32);
    @output
    struct Unreached(u32);

    Subtypeof(t, t) <- Htype(_, t);
    Subtypeof(t, p) <- Subtype(t, q), Subtypeof(q, p);
    Defines(t, n) <- Method(t, n, _);
    Dispatch(t, n, m) <- Method(t, n, m);
    Dispatch(t, n, m) <- Subtype(t, p), Dispatch(p, n, m), !Defines(t, n);

    Reach(m) <- Entry(m);
    Reach(m) <- Cg(_, m);
    Cg(s, m) <- Call(s, m), Insite(s, c), Reach(c);
    Cg(s, m) <- Vcall(s, b, n), Insite(s, c), Reach(c), Vpt(b, h), Htype(h, t), Dispatch(t, n, m);

    Vpt(v, h) <- Alloc(v, h, m), Reach(m);
    Vpt(v, h) <- Assign(v, w), Vpt(w, h);
    Vpt(v, h) <- Cast(v, w, t), Vpt(w, h), Htype(h, ht), Subtypeof(ht, t);
    Vpt(v, h) <- Load(v, b, f), Vpt(b, bh), Hpt(bh, f, h);
    Hpt(bh, f, h) <- Store(b, f, w), Vpt(b, bh), Vpt(w, h);
    Spt(f, h) <- Sstore(f, w), Vpt(w, h);
    Vpt(v, h) <- Sload(v, f), Spt(f, h);

    Passarg(p, a) <- Cg(s, m), Actual(s, i, a), Formal(m, i, p);
    Vpt(p, h) <- Passarg(p, a), Vpt(a, h);
    Passret(r, v) <- Cg(s, m), Retvar(m, v), Callres(s, r);
    Vpt(r, h) <- Passret(r, v), Vpt(v, h);
    Vpt(t, h) <- Vcall(s, b, n), Vpt(b, h), Htype(h, ht), Dispatch(ht, n, m), Cg(s, m), Thisvar(m, t);

    Unreached(m) <- Method(_, _, m), !Reach(m);
}

/// The facts interned: every field a `u32`, relation by relation.
pub struct Interned {
    /// Tuples by relation name.
    pub rels: FxHashMap<&'static str, Vec<Vec<u32>>>,
    /// Names by id.
    pub names: Vec<String>,
}

/// Interns the generated facts.
pub fn intern(facts: &Facts) -> Interned {
    let mut ids: FxHashMap<String, u32> = FxHashMap::default();
    let mut names = Vec::new();
    let mut rels = FxHashMap::default();
    for (rel, tuples) in facts {
        let v: Vec<Vec<u32>> = tuples
            .iter()
            .map(|t| {
                t.iter()
                    .map(|f| {
                        *ids.entry(f.clone()).or_insert_with(|| {
                            names.push(f.clone());
                            names.len() as u32 - 1
                        })
                    })
                    .collect()
            })
            .collect();
        rels.insert(*rel, v);
    }
    Interned { rels, names }
}

/// Runs the compiled program; returns the output relations' tuples (interned), by relation.
pub fn run(i: &Interned) -> Vec<(&'static str, Vec<Vec<u32>>)> {
    let mut rt = Crepe::new();
    let r = |n: &str| i.rels.get(n).map(Vec::as_slice).unwrap_or(&[]);
    rt.extend(r("alloc").iter().map(|t| Alloc(t[0], t[1], t[2])));
    rt.extend(r("assign").iter().map(|t| Assign(t[0], t[1])));
    rt.extend(r("load").iter().map(|t| Load(t[0], t[1], t[2])));
    rt.extend(r("store").iter().map(|t| Store(t[0], t[1], t[2])));
    rt.extend(r("sload").iter().map(|t| Sload(t[0], t[1])));
    rt.extend(r("sstore").iter().map(|t| Sstore(t[0], t[1])));
    rt.extend(r("cast").iter().map(|t| Cast(t[0], t[1], t[2])));
    rt.extend(r("call").iter().map(|t| Call(t[0], t[1])));
    rt.extend(r("vcall").iter().map(|t| Vcall(t[0], t[1], t[2])));
    rt.extend(r("insite").iter().map(|t| Insite(t[0], t[1])));
    rt.extend(r("actual").iter().map(|t| Actual(t[0], t[1], t[2])));
    rt.extend(r("formal").iter().map(|t| Formal(t[0], t[1], t[2])));
    rt.extend(r("retvar").iter().map(|t| Retvar(t[0], t[1])));
    rt.extend(r("callres").iter().map(|t| Callres(t[0], t[1])));
    rt.extend(r("thisvar").iter().map(|t| Thisvar(t[0], t[1])));
    rt.extend(r("htype").iter().map(|t| Htype(t[0], t[1])));
    rt.extend(r("method").iter().map(|t| Method(t[0], t[1], t[2])));
    rt.extend(r("subtype").iter().map(|t| Subtype(t[0], t[1])));
    rt.extend(r("entry").iter().map(|t| Entry(t[0])));
    let (vpt, hpt, cg, reach, unreached) = rt.run_with_hasher::<rustc_hash::FxBuildHasher>();
    vec![
        ("vpt", vpt.into_iter().map(|Vpt(a, b)| vec![a, b]).collect()),
        ("hpt", hpt.into_iter().map(|Hpt(a, b, c)| vec![a, b, c]).collect()),
        ("cg", cg.into_iter().map(|Cg(a, b)| vec![a, b]).collect()),
        ("reach", reach.into_iter().map(|Reach(a)| vec![a]).collect()),
        ("unreached", unreached.into_iter().map(|Unreached(a)| vec![a]).collect()),
    ]
}
