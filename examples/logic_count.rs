//! The scene-level benches' work repeated, for instruction counts
//! (`valgrind --tool=callgrind`): `cargo run --release --example logic_count -- 200 one 41`
//! does `meta_one_task`'s work (one task from scratch) 41 times at 200 objects, `ten` does
//! `meta_engine`'s (derivation and the ten tasks' ranked bindings). The counts of N and 1
//! iterations differ by N − 1 iterations' work, set-up cancelled.

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape};
use rand::{Rng, SeedableRng};

const SHAPES: [(&str, f64, f64); 5] = [
    ("rectangle", 2.0, 10.0),
    ("circle", 1.0, 2.0),
    ("square", 1.0, 10.0),
    ("ellipse", 2.0, 2.0),
    ("diamond", 1.0, 1.0),
];

/// The concepts of benches/logic.rs.
fn concepts() -> EllipsoidConcepts {
    let mut c = EllipsoidConcepts::default();
    for (n, h) in
        [("red", 0.0), ("yellow", 55.0), ("green", 120.0), ("blue", 220.0), ("purple", 280.0)]
    {
        c = c.with("color", n, &[h, 0.8, 0.8], &[25.0, 0.5, 0.5]);
    }
    for (n, r, m) in SHAPES {
        c = c.with("shape", n, &[r, f64::ln(m), 0.03], &[0.4, 0.5, 0.03]);
    }
    c
}

/// The scene of benches/logic.rs: `n` objects, about one near neighbour each, some stacked.
fn scene(n: usize) -> Situation {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
    let side = (n as f64).sqrt() * 0.2;
    let hues = [0.0, 55.0, 120.0, 220.0, 280.0, 30.0];
    let mut objects: Vec<SceneObject> = Vec::new();
    for i in 0..n {
        let (_, ratio, m) = SHAPES[rng.gen_range(0..SHAPES.len())];
        let a: f64 = rng.gen_range(0.015..0.045);
        let (x, y) = if i > 0 && rng.gen_bool(0.05) {
            let o = &objects[rng.gen_range(0..i)];
            (o.pose.x + 0.003, o.pose.y - 0.002)
        } else {
            (rng.gen_range(0.0..side), rng.gen_range(0.0..side))
        };
        let a = if i > 0
            && objects.iter().any(|o| (o.pose.x - x).abs() < 0.004 && (o.pose.y - y).abs() < 0.004)
        {
            a.min(0.01)
        } else {
            a
        };
        objects.push(SceneObject {
            id: format!("o{}", i + 1),
            shape: Shape { a, b: a / ratio, m },
            pose: Pose { x, y, theta: rng.gen_range(-1.5..1.5) },
            color: Hsv {
                h: hues[rng.gen_range(0..hues.len())],
                s: rng.gen_range(0.6..1.0),
                v: rng.gen_range(0.6..1.0),
            },
        });
    }
    Situation { scene: Scene { objects, ..Scene::default() }, motions: Vec::new() }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(200);
    let what = args.next().unwrap_or_else(|| "one".into());
    let reps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let text =
        std::fs::read_to_string("benches/logic/bench.rules").expect("run from the crate root");
    let prog = Program::from_sources(&[("benches/logic/bench.rules".into(), text)])
        .unwrap_or_else(|d| panic!("{d}"));
    let (sit, c) = (scene(n), concepts());
    let mut k = 0;
    for _ in 0..reps {
        if what == "ten" {
            let m = Model::build(&prog, &sit, &c).unwrap();
            for t in prog.tasks() {
                k += m.solve(t.rule(), Want::All).len();
            }
        } else {
            let mut m = Model::build_for(&prog, &sit, &c, Some(&["place_next_to"])).unwrap();
            k += m.query("place_next_to(A, B)", Want::All).unwrap().bindings.len();
        }
    }
    println!("{k}");
}
