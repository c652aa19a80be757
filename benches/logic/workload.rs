//! The scene-level benches' workload, shared by `benches/logic.rs` and
//! `examples/logic_count.rs` (its instruction counts): the bench's rules, concepts and
//! generated scenes.

use mimesis::logic::program::Program;
use mimesis::logic::regions::EllipsoidConcepts;
use mimesis::logic::situation::Situation;
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The colour concepts: name and hue (degrees).
pub const COLORS: [(&str, f64); 5] =
    [("red", 0.0), ("yellow", 55.0), ("green", 120.0), ("blue", 220.0), ("purple", 280.0)];
/// The shape concepts: name, a/b ratio and exponent m.
pub const SHAPES: [(&str, f64, f64); 5] = [
    ("rectangle", 2.0, 10.0),
    ("circle", 1.0, 2.0),
    ("square", 1.0, 10.0),
    ("ellipse", 2.0, 2.0),
    ("diamond", 1.0, 1.0),
];

/// Every colour and shape concept as an ellipsoid region.
pub fn concepts() -> EllipsoidConcepts {
    let mut c = EllipsoidConcepts::default();
    for (n, h) in COLORS {
        c = c.with("color", n, &[h, 0.8, 0.8], &[25.0, 0.5, 0.5]);
    }
    for (n, r, m) in SHAPES {
        c = c.with("shape", n, &[r, f64::ln(m), 0.03], &[0.4, 0.5, 0.03]);
    }
    c
}

/// `n` objects at the density of a busy table (about one near neighbour each), some stacked.
pub fn scene(n: usize) -> Situation {
    let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
    let side = (n as f64).sqrt() * 0.2;
    let hues = [0.0, 55.0, 120.0, 220.0, 280.0, 30.0];
    let mut objects: Vec<SceneObject> = Vec::new();
    for i in 0..n {
        let (_, ratio, m) = SHAPES[rng.gen_range(0..SHAPES.len())];
        let a: f64 = rng.gen_range(0.015..0.045);
        let (x, y) = if i > 0 && rng.gen_bool(0.05) {
            // Stack on an earlier object.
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

/// The bench's rules (`benches/logic/bench.rules`), loaded.
pub fn program() -> Program {
    let text =
        std::fs::read_to_string("benches/logic/bench.rules").expect("run from the crate root");
    Program::from_sources(&[("benches/logic/bench.rules".into(), text)])
        .unwrap_or_else(|d| panic!("{d}"))
}
