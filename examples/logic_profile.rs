//! Per-task timings of the benchmark rule set on a generated scene: where the time goes.
//! `cargo run --release --example logic_profile -- 200`

use std::time::Instant;

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape};
use rand::{Rng, SeedableRng};

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200);
    let text =
        std::fs::read_to_string("benches/logic/bench.rules").expect("run from the crate root");
    let prog =
        Program::from_sources(&[("bench.rules".into(), text)]).unwrap_or_else(|d| panic!("{d}"));
    let mut c = EllipsoidConcepts::default();
    for (nm, h) in
        [("red", 0.0), ("yellow", 55.0), ("green", 120.0), ("blue", 220.0), ("purple", 280.0)]
    {
        c = c.with("color", nm, &[h, 0.8, 0.8], &[25.0, 0.5, 0.5]);
    }
    let shapes = [
        ("rectangle", 2.0, 10.0),
        ("circle", 1.0, 2.0),
        ("square", 1.0, 10.0),
        ("ellipse", 2.0, 2.0),
        ("diamond", 1.0, 1.0),
    ];
    for (nm, r, m) in shapes {
        c = c.with("shape", nm, &[r, f64::ln(m), 0.03], &[0.4, 0.5, 0.03]);
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
    let side = (n as f64).sqrt() * 0.2;
    let hues = [0.0, 55.0, 120.0, 220.0, 280.0, 30.0];
    let objects = (0..n)
        .map(|i| {
            let (_, ratio, m) = shapes[rng.gen_range(0..5)];
            let a: f64 = rng.gen_range(0.015..0.045);
            SceneObject {
                id: format!("o{}", i + 1),
                shape: Shape { a, b: a / ratio, m },
                pose: Pose {
                    x: rng.gen_range(0.0..side),
                    y: rng.gen_range(0.0..side),
                    theta: rng.gen_range(-1.5..1.5),
                },
                color: Hsv {
                    h: hues[rng.gen_range(0..6)],
                    s: rng.gen_range(0.6..1.0),
                    v: rng.gen_range(0.6..1.0),
                },
            }
        })
        .collect();
    let sit = Situation { scene: Scene { objects, ..Scene::default() }, motions: Vec::new() };
    let objs: Vec<mimesis::logic::near::ObjGeom> = sit
        .scene
        .objects
        .iter()
        .map(|o| {
            mimesis::logic::near::ObjGeom::new(mimesis::logic::value::Val::sym(0), o.superellipse())
        })
        .collect();
    let t0 = Instant::now();
    let np = mimesis::logic::near::near_pairs(&objs);
    println!("near pairs: {} in {:.3} ms", np.len(), t0.elapsed().as_secs_f64() * 1e3);
    let t0 = Instant::now();
    let mut calls = 0;
    for i in 0..objs.len() {
        for j in i + 1..objs.len() {
            let d = (objs[i].outline().x - objs[j].outline().x)
                .hypot(objs[i].outline().y - objs[j].outline().y);
            if d - objs[i].outline().bounding_radius() - objs[j].outline().bounding_radius() < 0.05
            {
                calls += 1;
            }
        }
    }
    println!("candidate pairs {calls} in {:.3} ms", t0.elapsed().as_secs_f64() * 1e3);
    let mut best = f64::INFINITY;
    for _ in 0..20 {
        let t0 = Instant::now();
        let m = Model::build(&prog, &sit, &c).unwrap();
        best = best.min(t0.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(m.fact_count());
    }
    println!("derive (best of 20): {best:.3} ms");
    let mut best = f64::INFINITY;
    for _ in 0..20 {
        let t0 = Instant::now();
        std::hint::black_box(mimesis::logic::near::near_pairs(&objs).len());
        best = best.min(t0.elapsed().as_secs_f64() * 1e3);
    }
    println!("near pairs (best of 20): {best:.3} ms");
    let mut m = Model::build(&prog, &sit, &c).unwrap();
    let qs: Vec<String> = prog
        .tasks()
        .iter()
        .map(|t| format!("{}({})", t.name(), if t.params().len() == 1 { "A" } else { "A, B" }))
        .collect();
    for (label, answers) in [("solve only", false), ("full answers", true)] {
        let mut best = f64::INFINITY;
        for _ in 0..20 {
            let t0 = Instant::now();
            for (q, t) in qs.iter().zip(prog.tasks()) {
                if answers {
                    std::hint::black_box(m.query(q, Want::All).unwrap().bindings.len());
                } else {
                    std::hint::black_box(m.solve(t.rule(), Want::All).len());
                }
            }
            best = best.min(t0.elapsed().as_secs_f64() * 1e3);
        }
        println!("ten tasks, {label} (best of 20): {best:.3} ms");
    }
    for t in prog.tasks() {
        let t0 = Instant::now();
        let k = mimesis::logic::meta::run(&m, &[t.rule()]).len();
        println!(
            "{:24} crepe run: {:.3} ms, {k} complete",
            t.name(),
            t0.elapsed().as_secs_f64() * 1e3
        );
        let q = format!("{}({})", t.name(), if t.params().len() == 1 { "A" } else { "A, B" });
        for want in [Want::All, Want::Exists] {
            let t0 = Instant::now();
            let a = m.query(&q, want).unwrap();
            println!(
                "{q:24} {want:?}: {:.3} ms, can_do {}, {} bindings",
                t0.elapsed().as_secs_f64() * 1e3,
                a.can_do,
                a.bindings.len()
            );
        }
    }
}
