//! Probe: the default kb as this version builds it (seed 1, in a scratch directory), scored
//! on world objects (seeds 14, 15, 16, 4,000 each: share named right, and how many are named
//! otherwise than by a kb learned from the world's palette alone), on cyan (which must stay
//! unknown) and magenta (which people call pink), and the names it gives the colours on the
//! command line (`h,s,v` each).
//! `cargo run --release -p mimesis-concepts --example colour_probe -- 186,0.36,0.28 …`
use mimesis_concepts::{
    build_default_kb, sample_objects, DefaultKbParams, PerceptionNoise, PerceptualSpace,
};
use mimesis_core::catalog::{COLORS, UNTRAINED_COLORS};
use mimesis_core::scene::{Hsv, Pose, SceneObject, Shape};

fn main() {
    let dir = std::env::temp_dir().join(format!("colour_probe_{}", std::process::id()));
    let build = |p: &DefaultKbParams, d: &std::path::Path| {
        build_default_kb(p, d).unwrap();
        PerceptualSpace::load(d).unwrap()
    };
    let kb = build(&DefaultKbParams::new(1), &dir.join("kb"));
    let world_only =
        DefaultKbParams { people_colors: false, camera_colors: false, ..DefaultKbParams::new(1) };
    let world = build(&world_only, &dir.join("world"));
    let noise = PerceptionNoise::default();
    for seed in [14, 15, 16] {
        let held = sample_objects(seed, 4000, COLORS, &noise, "h");
        let label = |k: &PerceptualSpace, o: &SceneObject| k.classify(o).color.label().to_string();
        let right =
            held.iter().filter(|o| label(&kb, &o.object) == o.color.as_deref().unwrap()).count();
        let differ = held.iter().filter(|o| label(&kb, &o.object) != label(&world, &o.object));
        println!(
            "seed {seed}: {:.2} % right, {} named otherwise than by the world-only kb",
            100.0 * right as f64 / held.len() as f64,
            differ.count()
        );
    }
    let cyan = sample_objects(21, 1000, &UNTRAINED_COLORS[..1], &noise, "u");
    let unknown = cyan
        .iter()
        .filter(|o| kb.classify(&o.object).color.label() == mimesis_concepts::UNKNOWN)
        .count();
    println!("cyan unknown: {unknown} / {}", cyan.len());
    let magenta = sample_objects(22, 1000, &UNTRAINED_COLORS[1..2], &noise, "u");
    let mut names = std::collections::BTreeMap::<String, usize>::new();
    for o in &magenta {
        *names.entry(kb.classify(&o.object).color.label().to_string()).or_default() += 1;
    }
    println!("magenta (people call it pink), of {}: {names:?}", magenta.len());
    for a in std::env::args().skip(1) {
        let v: Vec<f64> = a.split(',').map(|x| x.parse().unwrap()).collect();
        let o = SceneObject {
            id: "o".into(),
            shape: Shape { a: 0.03, b: 0.03, m: 2.0 },
            pose: Pose { x: 0.5, y: 0.4, theta: 0.0 },
            color: Hsv { h: v[0], s: v[1], v: v[2] },
        };
        let j = kb.classify(&o).color;
        println!("{a}: {} (nearest {}, typicality {:.2})", j.label(), j.nearest, j.typicality);
    }
    std::fs::remove_dir_all(&dir).ok();
}
