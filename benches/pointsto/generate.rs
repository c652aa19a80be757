//! Input facts of the points-to analysis (tests/logic/pointsto.rules) for a generated
//! object-oriented program: deterministic for a (size, seed), with the locality real code has
//! (modules of 40 methods that call each other, and lower modules' methods without passing
//! objects; a class hierarchy per module under one root; fields; a few static fields per
//! module), so the points-to sets grow with the program rather than with its square. About
//! 1,000 facts per module.
//!
//! Shared by the points-to bench (`benches/pointsto.rs`) and `examples/pointsto_facts.rs`,
//! which wrote the conformance case's facts (tests/logic/facts/pointsto: 2 modules) and the
//! compiled program's output its expected output was checked against.

#![allow(dead_code)] // each includer uses part of it

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[path = "../common/facts_io.rs"]
mod facts_io;
pub use facts_io::*;

const METHODS_PER_MODULE: usize = 40;
const CLASSES_PER_MODULE: usize = 8;
const NAMES: usize = 6;
const FIELDS: usize = 24;
const STATIC_FIELDS: usize = 4;
const VARS: usize = 8;
const CALLS: usize = 3;
/// The share of static calls into a lower module.
const CROSS: f64 = 0.05;

/// The facts of a generated program of `modules` modules (40 methods each).
pub fn generate(modules: usize, seed: u64) -> Facts {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rels = [
        "alloc", "assign", "load", "store", "sload", "sstore", "cast", "call", "vcall", "insite",
        "actual", "formal", "retvar", "callres", "thisvar", "htype", "method", "subtype", "entry",
    ];
    let mut out: Vec<(&'static str, Vec<Vec<String>>)> =
        rels.iter().map(|r| (*r, Vec::new())).collect();
    let mut push = |rel: &str, fields: Vec<String>| {
        out.iter_mut().find(|(r, _)| *r == rel).expect("a relation of the program").1.push(fields);
    };
    let s = |x: &str| x.to_string();
    let cls = |g: usize, c: usize| format!("c{g}_{c}");
    let var = |m: usize, j: usize| format!("v{m}_{j}");
    let mut site = 0usize;
    for g in 0..modules {
        // The module's classes: a tree under `object` (class 0 of a module extends the root).
        for c in 0..CLASSES_PER_MODULE {
            let sup = if c == 0 { s("object") } else { cls(g, rng.gen_range(0..c)) };
            push("subtype", vec![cls(g, c), sup]);
        }
        // Methods: the first 16 static, the others virtual (a class defining a name).
        let first = g * METHODS_PER_MODULE;
        let mut virtuals: Vec<(usize, usize)> = Vec::new(); // (class, name) per virtual method
        for k in 16..METHODS_PER_MODULE {
            let m = first + k;
            let (c, n) = loop {
                let cand = (rng.gen_range(0..CLASSES_PER_MODULE), rng.gen_range(0..NAMES));
                if !virtuals.contains(&cand) {
                    break cand;
                }
            };
            virtuals.push((c, n));
            push("method", vec![cls(g, c), format!("n{n}"), format!("m{m}")]);
            push("thisvar", vec![format!("m{m}"), var(m, 2)]);
        }
        if rng.gen_bool(0.9) || g == 0 {
            push("entry", vec![format!("m{first}")]);
        }
        for k in 0..METHODS_PER_MODULE {
            let m = first + k;
            let me = format!("m{m}");
            push("formal", vec![me.clone(), s("0"), var(m, 0)]);
            push("formal", vec![me.clone(), s("1"), var(m, 1)]);
            push("retvar", vec![me.clone(), var(m, 7)]);
            for j in 0..2 {
                let h = format!("h{m}_{j}");
                push("alloc", vec![var(m, rng.gen_range(2..VARS)), h.clone(), me.clone()]);
                push("htype", vec![h, cls(g, rng.gen_range(0..CLASSES_PER_MODULE))]);
            }
            // Copies flow forward through a method's variables (no copy cycles inside one).
            for _ in 0..3 {
                let from = rng.gen_range(0..VARS - 1);
                push("assign", vec![var(m, rng.gen_range(from + 1..VARS)), var(m, from)]);
            }
            let field = |rng: &mut ChaCha8Rng| format!("f{}", rng.gen_range(0..FIELDS));
            let f = field(&mut rng);
            push("load", vec![var(m, rng.gen_range(3..VARS)), var(m, rng.gen_range(0..VARS)), f]);
            let f = field(&mut rng);
            push("store", vec![var(m, rng.gen_range(0..VARS)), f, var(m, rng.gen_range(0..VARS))]);
            if rng.gen_bool(0.1) {
                let f = format!("sf{g}_{}", rng.gen_range(0..STATIC_FIELDS));
                push("sstore", vec![f, var(m, rng.gen_range(0..VARS))]);
            }
            if rng.gen_bool(0.1) {
                let f = format!("sf{g}_{}", rng.gen_range(0..STATIC_FIELDS));
                push("sload", vec![var(m, rng.gen_range(3..VARS)), f]);
            }
            if rng.gen_bool(0.3) {
                let t = cls(g, rng.gen_range(0..CLASSES_PER_MODULE));
                push(
                    "cast",
                    vec![var(m, rng.gen_range(3..VARS)), var(m, rng.gen_range(0..VARS)), t],
                );
            }
            for _ in 0..CALLS {
                let sid = format!("s{site}");
                site += 1;
                push("insite", vec![sid.clone(), me.clone()]);
                let mut cross = false;
                if rng.gen_bool(0.6) {
                    // A static call: mostly within the module, sometimes into a lower one.
                    cross = g > 0 && rng.gen_bool(CROSS);
                    let mg = if cross { rng.gen_range(0..g) } else { g };
                    let callee = mg * METHODS_PER_MODULE + rng.gen_range(0..16);
                    push("call", vec![sid.clone(), format!("m{callee}")]);
                } else {
                    let n = virtuals[rng.gen_range(0..virtuals.len())].1;
                    push(
                        "vcall",
                        vec![sid.clone(), var(m, rng.gen_range(2..VARS)), format!("n{n}")],
                    );
                }
                if cross {
                    continue; // into another module's API: no objects cross modules
                }
                let i = rng.gen_range(0..2);
                push("actual", vec![sid.clone(), i.to_string(), var(m, rng.gen_range(0..VARS))]);
                if rng.gen_bool(0.5) {
                    push("callres", vec![sid, var(m, rng.gen_range(3..VARS))]);
                }
            }
        }
    }
    out
}
