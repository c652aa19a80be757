//! The logic engine's costs: the crepe meta-interpreter on the benchmark rule set
//! (benches/logic/bench.rules: 10 concepts, 22 rules with recursion and 6 negations, 10 tasks)
//! against the same rules compiled directly as a crepe program (the ceiling), on scenes of
//! 20, 200 and 2,000 objects; and `--exists` / best binding against all bindings.
//!
//! The `triggers_*` benches time what a watcher does at every settled scene: the six triggers
//! of benches/logic/triggers.rules (over the same rules) on the same scenes with three zones.
//!
//! Run: `cargo bench --bench logic` (`cargo bench --bench logic -- triggers` for those alone).

use divan::{black_box, Bencher};
use mimesis::logic::builtin::on_holds;
use mimesis::logic::model::Model;
use mimesis::logic::near::{near_pairs, ObjGeom};
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::{Concepts, Situation};
use mimesis::logic::triggers::TriggerMonitor;
use mimesis::logic::value::Val;
use mimesis::scene::Zone;

const SIZES: [usize; 3] = [20, 200, 2000];
const TASKS: [&str; 10] = [
    "place_next_to",
    "place_at",
    "sort_warm",
    "gather",
    "unstack",
    "pair_up",
    "clean",
    "bridge",
    "cross",
    "far_apart",
];

#[path = "logic/workload.rs"]
mod workload;
use workload::{concepts, program, scene, COLORS, SHAPES};

fn main() {
    divan::main();
}

/// The same rules compiled directly: the ceiling.
mod direct {
    use crepe::crepe;

    pub const RED: u8 = 0;
    pub const YELLOW: u8 = 1;
    pub const GREEN: u8 = 2;
    pub const BLUE: u8 = 3;
    pub const PURPLE: u8 = 4;
    pub const RECT: u8 = 5;
    pub const CIRCLE: u8 = 6;
    pub const SQUARE: u8 = 7;
    pub const ELLIPSE: u8 = 8;
    pub const DIAMOND: u8 = 9;

    fn dist(x1: i64, y1: i64, x2: i64, y2: i64) -> f64 {
        ((x1 - x2) as f64).hypot((y1 - y2) as f64) / 1e6
    }

    crepe! {
        @input pub struct Obj(pub u32);
        @input pub struct Anch(pub u8, pub u32);
        @input pub struct Near(pub u32, pub u32);
        @input pub struct On(pub u32, pub u32);
        @input pub struct Width(pub u32, pub i64);
        @input pub struct Pos(pub u32, pub i64, pub i64);

        struct Warm(u32); struct Cool(u32); struct Boxy(u32); struct Round(u32);
        struct Graspable(u32); struct HasOn(u32); struct Clear(u32); struct Free(u32);
        struct Linked(u32, u32); struct WarmPair(u32, u32); struct HasNear(u32); struct Lonely(u32);
        struct Stack(u32, u32); struct Mixed(u32); struct Plain(u32); struct Target(u32);
        struct Movable(u32); struct Odd(u32);

        @output pub struct T1(pub u32, pub u32); @output pub struct T2(pub u32);
        @output pub struct T3(pub u32, pub u32); @output pub struct T4(pub u32, pub u32);
        @output pub struct T5(pub u32, pub u32); @output pub struct T6(pub u32, pub u32);
        @output pub struct T7(pub u32); @output pub struct T8(pub u32, pub u32);
        @output pub struct T9(pub u32, pub u32); @output pub struct T10(pub u32, pub u32);

        Warm(x) <- Anch(RED, x);
        Warm(x) <- Anch(YELLOW, x);
        Cool(x) <- Anch(GREEN, x);
        Cool(x) <- Anch(BLUE, x);
        Boxy(x) <- Anch(RECT, x);
        Boxy(x) <- Anch(SQUARE, x);
        Round(x) <- Anch(CIRCLE, x);
        Round(x) <- Anch(ELLIPSE, x);
        Graspable(x) <- Width(x, w), (w <= 60_000);
        HasOn(y) <- On(_, y);
        Clear(x) <- Obj(x), !HasOn(x);
        Free(x) <- Graspable(x), Clear(x);
        Linked(x, y) <- Near(x, y);
        Linked(x, z) <- Linked(x, y), Near(y, z), (x != z);
        WarmPair(x, y) <- Warm(x), Near(x, y), Cool(y);
        HasNear(x) <- Near(x, _);
        Lonely(x) <- Obj(x), !HasNear(x);
        Stack(x, y) <- On(x, y);
        Stack(x, z) <- On(x, y), Stack(y, z);
        Mixed(x) <- Linked(x, y), Warm(x), Cool(y);
        Plain(x) <- Obj(x), !Warm(x), !Cool(x);
        Target(x) <- Boxy(x), !Graspable(x);
        Movable(x) <- Free(x), !Target(x);
        Odd(x) <- Anch(PURPLE, x), Anch(DIAMOND, x);

        T1(o, r) <- Anch(YELLOW, o), Anch(RECT, o), Graspable(o), Anch(RED, r), Anch(RECT, r), (o != r);
        T2(o) <- Anch(YELLOW, o), Boxy(o), Free(o);
        T3(o, r) <- Warm(o), Movable(o), Target(r), Warm(r);
        T4(o, r) <- Cool(o), Free(o), Lonely(o), Round(r), Cool(r), (o != r);
        T5(o, r) <- Stack(o, r), Free(o);
        T6(o, r) <- WarmPair(o, r), Graspable(o);
        T7(o) <- Plain(o), Movable(o);
        T8(o, r) <- Mixed(o), Free(o), Boxy(r), Cool(r), Pos(o, x1, y1), Pos(r, x2, y2), (dist(x1, y1, x2, y2) < 0.3);
        T9(o, r) <- Movable(o), Round(o), Target(r), (o != r);
        T10(o, r) <- Lonely(o), Graspable(o), Odd(r), (o != r), Pos(o, x1, _), Pos(r, x2, _), (x1 < x2);
    }
}

/// Inputs of the direct program, computed as the meta-interpreter computes its scene facts.
fn direct_inputs(sit: &Situation, c: &EllipsoidConcepts) -> direct::Crepe {
    let mut rt = direct::Crepe::new();
    let objs: Vec<ObjGeom> = sit
        .scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| ObjGeom::new(Val::sym(i as u32), o.superellipse()))
        .collect();
    rt.extend((0..objs.len() as u32).map(direct::Obj));
    let names: Vec<(&str, &str)> = COLORS
        .iter()
        .map(|c| ("color", c.0))
        .chain(SHAPES.iter().map(|s| ("shape", s.0)))
        .collect();
    for (i, o) in sit.scene.objects.iter().enumerate() {
        for (k, (d, n)) in names.iter().enumerate() {
            if c.membership(d, n, o).is_some() {
                rt.extend([direct::Anch(k as u8, i as u32)]);
            }
        }
        let se = objs[i].outline();
        rt.extend([direct::Width(i as u32, Val::num(2.0 * se.a.min(se.b)).as_fixed().unwrap())]);
        rt.extend([direct::Pos(
            i as u32,
            Val::num(se.x).as_fixed().unwrap(),
            Val::num(se.y).as_fixed().unwrap(),
        )]);
    }
    for (i, j) in near_pairs(&objs) {
        rt.extend([direct::Near(i as u32, j as u32), direct::Near(j as u32, i as u32)]);
        if on_holds(objs[i].outline(), objs[j].outline()) {
            rt.extend([direct::On(i as u32, j as u32)]);
        }
        if on_holds(objs[j].outline(), objs[i].outline()) {
            rt.extend([direct::On(j as u32, i as u32)]);
        }
    }
    rt
}

fn direct_counts(rt: direct::Crepe) -> [usize; 10] {
    let (t1, t2, t3, t4, t5, t6, t7, t8, t9, t10) =
        rt.run_with_hasher::<rustc_hash::FxBuildHasher>();
    [
        t1.len(),
        t2.len(),
        t3.len(),
        t4.len(),
        t5.len(),
        t6.len(),
        t7.len(),
        t8.len(),
        t9.len(),
        t10.len(),
    ]
}

fn meta_counts(prog: &Program, sit: &Situation, c: &EllipsoidConcepts) -> [usize; 10] {
    let mut m = Model::build(prog, sit, c).unwrap();
    let mut out = [0; 10];
    for (k, t) in TASKS.iter().enumerate() {
        let vars = if prog.task(t).unwrap().params().len() == 1 { "(A)" } else { "(A, B)" };
        out[k] = m.query(&format!("{t}{vars}"), Want::All).unwrap().bindings.len();
    }
    out
}

fn query_text(prog: &Program, t: &str) -> String {
    let vars = if prog.task(t).unwrap().params().len() == 1 { "(A)" } else { "(A, B)" };
    format!("{t}{vars}")
}

/// All ten tasks from scratch: scene facts, derivation, ten queries (all bindings).
#[divan::bench(args = SIZES, sample_count = 20)]
fn meta_all_tasks(b: Bencher, n: usize) {
    let (prog, sit, c) = (program(), scene(n), concepts());
    // The two engines agree on the benchmark (same rules, same answers).
    assert_eq!(meta_counts(&prog, &sit, &c), direct_counts(direct_inputs(&sit, &c)), "n = {n}");
    b.bench(|| black_box(meta_counts(&prog, &sit, &c)));
}

/// The engine alone, as the direct program computes: derivation and the ten tasks' distinct
/// ranked bindings (no plans, grounding or JSON) — the like-for-like comparison with the ceiling.
#[divan::bench(args = SIZES, sample_count = 20)]
fn meta_engine(b: Bencher, n: usize) {
    let (prog, sit, c) = (program(), scene(n), concepts());
    b.bench(|| {
        let m = Model::build(&prog, &sit, &c).unwrap();
        let mut k = 0;
        for t in prog.tasks() {
            k += m.solve(t.rule(), Want::All).len();
        }
        black_box(k)
    });
}

/// As `meta_engine`, the tasks' preconditions also run on crepe (`TaskEngine::Crepe`) rather
/// than top-down.
#[divan::bench(args = SIZES, sample_count = 10)]
fn meta_engine_crepe_tasks(b: Bencher, n: usize) {
    let (prog, sit, c) = (program(), scene(n), concepts());
    b.bench(|| {
        let m = Model::build(&prog, &sit, &c).unwrap();
        let mut k = 0;
        for t in prog.tasks() {
            k += mimesis::logic::meta::run(&m, &[t.rule()]).len();
        }
        black_box(k)
    });
}

/// The ceiling: the same ten tasks compiled directly as one crepe program.
#[divan::bench(args = SIZES, sample_count = 20)]
fn direct_all_tasks(b: Bencher, n: usize) {
    let (sit, c) = (scene(n), concepts());
    b.bench(|| black_box(direct_counts(direct_inputs(&sit, &c))));
}

/// One task from scratch (the CLI's work): derive what it rests on, then query it.
#[divan::bench(args = SIZES, sample_count = 20)]
fn meta_one_task(b: Bencher, n: usize) {
    let (prog, sit, c) = (program(), scene(n), concepts());
    let q = query_text(&prog, "place_next_to");
    b.bench(|| {
        let mut m = Model::build_for(&prog, &sit, &c, Some(&["place_next_to"])).unwrap();
        black_box(m.query(&q, Want::All).unwrap().bindings.len())
    });
}

/// Per-scene derivation alone (shared by every query in that scene).
#[divan::bench(args = SIZES, sample_count = 20)]
fn meta_derive(b: Bencher, n: usize) {
    let (prog, sit, c) = (program(), scene(n), concepts());
    b.bench(|| black_box(Model::build(&prog, &sit, &c).unwrap().fact_count()));
}

/// The ten queries on a derived scene.
#[divan::bench(args = SIZES, sample_count = 20)]
fn meta_queries_only(b: Bencher, n: usize) {
    let (prog, sit, c) = (program(), scene(n), concepts());
    let mut m = Model::build(&prog, &sit, &c).unwrap();
    let qs: Vec<String> = TASKS.iter().map(|t| query_text(&prog, t)).collect();
    b.bench_local(|| {
        let mut k = 0;
        for q in &qs {
            k += m.query(q, Want::All).unwrap().bindings.len();
        }
        black_box(k)
    });
}

/// The cross-product task `cross`: all bindings, `--exists`, and the best one (`--limit 1`).
#[divan::bench(args = SIZES, sample_count = 20, consts = [0, 1, 2])]
fn cross_task<const MODE: usize>(b: Bencher, n: usize) {
    let (prog, sit, c) = (program(), scene(n), concepts());
    let mut m = Model::build(&prog, &sit, &c).unwrap();
    let want = [Want::All, Want::Exists, Want::Limit(1)][MODE];
    b.bench_local(|| black_box(m.query("cross(A, B)", want).unwrap().bindings.len()));
}

/// The benchmark rules with the triggers of benches/logic/triggers.rules.
fn trigger_program() -> Program {
    let files: Vec<(String, String)> =
        ["benches/logic/bench.rules", "benches/logic/triggers.rules"]
            .iter()
            .map(|p| (p.to_string(), std::fs::read_to_string(p).expect("run from the crate root")))
            .collect();
    Program::from_sources(&files).unwrap_or_else(|d| panic!("{d}"))
}

/// `scene(n)` with three zones (inbox, red_bin, blue_bin), each a ninth of the table area.
fn zoned_scene(n: usize) -> Situation {
    let mut sit = scene(n);
    let side = (n as f64).sqrt() * 0.2;
    let w = side / 3.0;
    sit.scene.zones = [("inbox", 0.5), ("red_bin", 1.5), ("blue_bin", 2.5)]
        .iter()
        .map(|(id, k)| Zone { id: id.to_string(), x: k * w, y: 0.5 * w, w, h: w, theta: 0.0 })
        .collect();
    sit
}

/// A watcher's work per settled scene: derive what the triggers rest on, evaluate every
/// trigger (all firings with grounding), keep the new ones (a fresh monitor: all are new).
#[divan::bench(args = SIZES, sample_count = 20)]
fn triggers_per_scene(b: Bencher, n: usize) {
    let (prog, sit, c) = (trigger_program(), zoned_scene(n), concepts());
    let fired = Model::build_for_triggers(&prog, &sit, &c).unwrap().firings().unwrap().len();
    assert!(fired > 0, "n = {n}: the benchmark triggers must fire");
    if std::env::var("MIMESIS_BENCH_COUNTS").is_ok() {
        let m = Model::build_for_triggers(&prog, &sit, &c).unwrap();
        let per: Vec<usize> =
            (0..prog.triggers().len()).map(|t| m.firings_of(t).unwrap().len()).collect();
        eprintln!("n = {n}: firings per trigger {per:?}");
    }
    b.bench(|| {
        let m = Model::build_for_triggers(&prog, &sit, &c).unwrap();
        let mut monitor = TriggerMonitor::new();
        black_box(monitor.check(&m).unwrap().len())
    });
}

/// Trigger evaluation alone on a derived scene (firings with grounding).
#[divan::bench(args = SIZES, sample_count = 20)]
fn triggers_firings_only(b: Bencher, n: usize) {
    let (prog, sit, c) = (trigger_program(), zoned_scene(n), concepts());
    let m = Model::build_for_triggers(&prog, &sit, &c).unwrap();
    b.bench(|| black_box(m.firings().unwrap().len()));
}

/// A scene where everything has fired already: evaluation plus the monitor's filtering.
#[divan::bench(args = SIZES, sample_count = 20)]
fn triggers_nothing_new(b: Bencher, n: usize) {
    let (prog, sit, c) = (trigger_program(), zoned_scene(n), concepts());
    let m = Model::build_for_triggers(&prog, &sit, &c).unwrap();
    let mut monitor = TriggerMonitor::new();
    monitor.check(&m).unwrap();
    b.bench_local(|| black_box(monitor.check(&m).unwrap().len()));
}
