//! The Action Space: classification of held-out teachers, recorded-style data against 1-NN,
//! generation hitting both ends, SOM errors, the unknown option.

use mimesis::concepts::synthetic::{recorded, teacher_reaches, Recording};
use mimesis::concepts::{ActionParams, ActionSpace, MotionSet, UNKNOWN};

fn accuracy(space: &ActionSpace, test: &MotionSet) -> f64 {
    let ok = test.motions.iter().filter(|m| space.classify(m).label() == m.label).count();
    ok as f64 / test.motions.len() as f64
}

fn one_nn(space: &ActionSpace, train: &MotionSet, test: &MotionSet) -> f64 {
    let pts: Vec<(Vec<f64>, &str)> =
        train.motions.iter().map(|m| (space.encode(m), m.label.as_str())).collect();
    let ok = test
        .motions
        .iter()
        .filter(|m| {
            let c = space.encode(m);
            let best = pts
                .iter()
                .min_by(|a, b| {
                    let da: f64 = a.0.iter().zip(&c).map(|(x, y)| (x - y).powi(2)).sum();
                    let db: f64 = b.0.iter().zip(&c).map(|(x, y)| (x - y).powi(2)).sum();
                    da.total_cmp(&db)
                })
                .unwrap();
            best.1 == m.label
        })
        .count();
    ok as f64 / test.motions.len() as f64
}

#[test]
fn held_out_teachers_are_classified() {
    let train = teacher_reaches(1001..=1020, 3);
    let space = ActionSpace::train(&train, &ActionParams::default()).unwrap();
    println!("explained variance {:?}", space.explained_variance);
    println!(
        "regions {} for {} labels",
        space.concepts.concepts.len(),
        space.concepts.names().len()
    );
    let som = space.som.as_ref().unwrap();
    println!("SOM QE {:.4} TE {:.4}", som.quantization_error, som.topographic_error);
    let mut worst: f64 = 1.0;
    for first in [500_001u64, 600_001, 700_001] {
        let test = teacher_reaches(first..first + 20, 3);
        let acc = accuracy(&space, &test);
        println!(
            "held-out teachers {first}..: accuracy {acc:.4}, 1-NN {:.4}",
            one_nn(&space, &train, &test)
        );
        worst = worst.min(acc);
    }
    assert!(worst >= 0.98, "accuracy {worst:.4} < 0.98");
    let ev: f64 = space.explained_variance.iter().sum();
    assert!(ev > 0.9 && ev <= 1.0 + 1e-9, "explained variance {ev}");
}

#[test]
fn recorded_style_data_beats_or_matches_1nn() {
    for kind in [Recording::PenStrokes, Recording::Mocap, Recording::Slider] {
        let train = recorded(kind, 1..=15, 3);
        let test = recorded(kind, 201..=215, 3);
        let space = ActionSpace::train(&train, &ActionParams::default()).unwrap();
        let (acc, nn) = (accuracy(&space, &test), one_nn(&space, &train, &test));
        println!(
            "{kind:?}: regions {:.4} vs 1-NN {:.4} ({} regions)",
            acc,
            nn,
            space.concepts.concepts.len()
        );
        assert!(acc >= nn, "{kind:?}: {acc:.4} < 1-NN {nn:.4}");
        assert!(acc >= 0.95, "{kind:?}: {acc:.4}");
    }
}

#[test]
fn generated_paths_hit_both_ends() {
    let train = teacher_reaches(1001..=1020, 3);
    let space = ActionSpace::train(&train, &ActionParams::default()).unwrap();
    let start = [0.4, 0.3, 0.2];
    for (label, end) in [
        ("move_right", [0.62, 0.31, 0.25]),
        ("move_forward", [0.41, 0.5, 0.1]),
        ("move_back_left", [0.25, 0.18, 0.4]),
    ] {
        let g = space.generate(label, start, end).unwrap();
        let (first, last) = (g.path[0], *g.path.last().unwrap());
        for c in 0..3 {
            assert!((first[c] - start[c]).abs() < 1e-9, "{label} start {first:?}");
            assert!((last[c] - end[c]).abs() < 1e-9, "{label} end {last:?} vs {end:?}");
        }
        println!("{label}: typicality {:.3}", g.typicality);
    }
    assert!(space.generate("fly", start, start).is_err());
}

#[test]
fn motions_unlike_any_primitive_are_unknown() {
    let train = teacher_reaches(1001..=1020, 3);
    let space = ActionSpace::train(&train, &ActionParams::default()).unwrap();
    // Circles: start and end at the same place, unlike every reach.
    let mut circles = teacher_reaches(3001..=3005, 1);
    for m in &mut circles.motions {
        let n = m.t.len();
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / (n - 1) as f64;
            m.q[0][i] = 0.5 + 0.1 * (a.cos() - 1.0);
            m.q[1][i] = 0.4 + 0.1 * a.sin();
        }
    }
    let unknown = circles.motions.iter().filter(|m| space.classify(m).label() == UNKNOWN).count();
    assert_eq!(unknown, circles.motions.len());
}

#[test]
fn a_label_one_convex_region_cannot_cover_gets_several() {
    let relabel = |mut s: MotionSet| {
        for m in &mut s.motions {
            if m.label == "move_left" || m.label == "move_right" {
                m.label = "sideways".into();
            }
        }
        s
    };
    let train = relabel(teacher_reaches(1001..=1020, 3));
    let space = ActionSpace::train(&train, &ActionParams::default()).unwrap();
    let regions = space.concepts.regions("sideways").len();
    println!("sideways: {regions} regions");
    assert!(regions >= 2);
    let test = relabel(teacher_reaches(500_001..=500_020, 3));
    let acc = accuracy(&space, &test);
    println!("with a two-mode label: accuracy {acc:.4}");
    assert!(acc >= 0.98);
    // Without splitting the same label is much worse: the single region spans the others.
    let one = ActionSpace::train(
        &train,
        &ActionParams { max_regions_per_label: 1, ..ActionParams::default() },
    )
    .unwrap();
    let acc1 = accuracy(&one, &test);
    println!("one region per label: accuracy {acc1:.4}");
    assert!(acc1 < acc);
}

#[test]
fn generation_meets_random_ends_and_unlabelled_data_is_refused() {
    use rand::{Rng, SeedableRng};
    let train = teacher_reaches(1001..=1020, 3);
    let space = ActionSpace::train(&train, &ActionParams::default()).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let names = space.concepts.names();
    for _ in 0..500 {
        let label = names[rng.gen_range(0..names.len())];
        let start = [rng.gen_range(0.0..1.2), rng.gen_range(0.0..0.8), rng.gen_range(-3.0..3.0)];
        let end = [rng.gen_range(0.0..1.2), rng.gen_range(0.0..0.8), rng.gen_range(-3.0..3.0)];
        let g = space.generate(label, start, end).unwrap();
        assert_eq!(g.path.len(), space.samples);
        for c in 0..3 {
            assert!((g.path[0][c] - start[c]).abs() < 1e-9);
            assert!((g.path[space.samples - 1][c] - end[c]).abs() < 1e-9, "{label} {c}");
        }
    }
    // A 2-D model cannot turn the hand.
    let pen = recorded(Recording::PenStrokes, 1..=5, 2);
    let flat = ActionSpace::train(&pen, &ActionParams::default()).unwrap();
    assert!(flat.generate("move_left", [0.0, 0.0, 0.0], [-50.0, 0.0, 0.0]).is_ok());
    assert!(flat.generate("move_left", [0.0, 0.0, 0.0], [-50.0, 0.0, 0.3]).is_err());
    let mut unlabelled = train.clone();
    for m in &mut unlabelled.motions {
        m.label.clear();
    }
    assert!(ActionSpace::train(&unlabelled, &ActionParams::default()).is_err());
}

#[test]
fn world_like_reaches_of_held_out_teachers() {
    use mimesis::concepts::synthetic::world_like_reaches;
    let train = world_like_reaches(1001..=1020, 6);
    let space = ActionSpace::train(&train, &ActionParams::default()).unwrap();
    for first in [500_001u64, 600_001] {
        let test = world_like_reaches(first..first + 20, 6);
        let acc = accuracy(&space, &test);
        println!("world-like (4 labels, ±20°), held-out teachers {first}..: accuracy {acc:.4}, 1-NN {:.4}", one_nn(&space, &train, &test));
        assert!(acc >= 0.98, "{acc:.4}");
    }
}

#[test]
fn degenerate_training_sets_are_errors_not_panics() {
    let mut same = teacher_reaches(1..=2, 1);
    let first = same.motions[0].clone();
    for (i, m) in same.motions.iter_mut().enumerate() {
        *m = mimesis::concepts::Motion {
            label: m.label.clone(),
            demo: format!("d{i}"),
            ..first.clone()
        };
    }
    assert!(ActionSpace::train(&same, &ActionParams::default()).is_err());
    let few = teacher_reaches(1..=1, 1);
    assert!(ActionSpace::train(&few, &ActionParams::default()).is_err(), "one demo per label");
    let pen = recorded(Recording::PenStrokes, 1..=3, 3);
    assert!(ActionSpace::train(&pen, &ActionParams { k: 64, ..ActionParams::default() }).is_err());
}
