//! Evaluates the Action Space on the real recordings of `tests/data/motions/` against 1-NN and
//! nearest centroid in the same PCA space: `cargo run --release -p mimesis-concepts --example
//! recordings`.

use std::collections::BTreeMap;
use std::path::Path;

use mimesis_concepts::{
    read_trajectory_csv, ActionParams, ActionSpace, Motion, MotionSet, UNKNOWN,
};

struct Split {
    name: &'static str,
    train: MotionSet,
    test: MotionSet,
    all: MotionSet,
}

fn subset(set: &MotionSet, keep: impl Fn(&Motion) -> bool) -> MotionSet {
    MotionSet {
        channels: set.channels,
        motions: set.motions.iter().filter(|m| keep(m)).cloned().collect(),
    }
}

/// The first `per_label` demos of each label whose demo id passes `train`, and the test demos.
fn split(
    name: &'static str,
    file: &str,
    per_label: usize,
    is_test: impl Fn(&Motion, usize) -> bool,
) -> Split {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/motions");
    let all = read_trajectory_csv(&dir.join(file)).unwrap();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut train = Vec::new();
    let mut test = Vec::new();
    for m in &all.motions {
        let i = seen.entry(m.label.clone()).or_default();
        if is_test(m, *i) {
            test.push(m.clone());
        } else if *i < per_label {
            train.push(m.clone());
        }
        *i += 1;
    }
    Split {
        name,
        train: MotionSet { channels: all.channels, motions: train },
        test: MotionSet { channels: all.channels, motions: test },
        all,
    }
}

fn d2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum()
}

fn evaluate(s: &Split, params: &ActionParams) {
    let space = ActionSpace::train(&s.train, params).unwrap();
    let pts: Vec<(Vec<f64>, &str)> =
        s.train.motions.iter().map(|m| (space.encode(m), m.label.as_str())).collect();
    let mut centroids: BTreeMap<&str, (Vec<f64>, usize)> = BTreeMap::new();
    for (p, l) in &pts {
        let e = centroids.entry(l).or_insert((vec![0.0; p.len()], 0));
        for (a, b) in e.0.iter_mut().zip(p) {
            *a += b;
        }
        e.1 += 1;
    }
    let (mut ok, mut nn, mut nc, mut rej, mut cell) = (0, 0, 0, 0, 0);
    for m in &s.test.motions {
        let j = space.classify(m);
        ok += (j.label() == m.label) as usize;
        cell += (j.nearest == m.label) as usize;
        if std::env::var("VERBOSE").is_ok() && j.label() != m.label {
            let x = space.features(m);
            let c = space.project(&x);
            println!(
                "  {} {} → {} (nearest {}, typ {:.3}, residual {:.4} / {:.4})",
                m.demo,
                m.label,
                j.label(),
                j.nearest,
                j.typicality,
                space.residual(&x, &c),
                space.residual_limit
            );
        }
        rej += (j.label() == UNKNOWN) as usize;
        let c = space.encode(m);
        let best = pts.iter().min_by(|a, b| d2(&a.0, &c).total_cmp(&d2(&b.0, &c))).unwrap();
        nn += (best.1 == m.label) as usize;
        let bc = centroids
            .iter()
            .min_by(|a, b| {
                let ca: Vec<f64> = a.1 .0.iter().map(|v| v / a.1 .1 as f64).collect();
                let cb: Vec<f64> = b.1 .0.iter().map(|v| v / b.1 .1 as f64).collect();
                d2(&ca, &c).total_cmp(&d2(&cb, &c))
            })
            .unwrap();
        nc += (*bc.0 == m.label) as usize;
    }
    let n = s.test.motions.len() as f64;
    // Untrained labels: hold each label out of training, count its recordings rejected.
    let labels: Vec<String> = centroids.keys().map(|s| s.to_string()).collect();
    let (mut held_rej, mut held_n) = (0, 0);
    if labels.len() > 1 {
        for l in &labels {
            let train = subset(&s.train, |m| &m.label != l);
            let Ok(sp) = ActionSpace::train(&train, params) else { continue };
            for m in s.all.motions.iter().filter(|m| &m.label == l) {
                held_n += 1;
                held_rej += (sp.classify(m).label() == UNKNOWN) as usize;
            }
        }
    }
    println!(
        "{:<13} train {:>3} test {:>3}: AS {:.4} (cells {:.4})  1-NN {:.4}  NC {:.4}  rejected {:>2} ({:.1} %)  untrained rejected {}/{} ({:.1} %)  regions {}",
        s.name,
        s.train.motions.len(),
        s.test.motions.len(),
        ok as f64 / n,
        cell as f64 / n,
        nn as f64 / n,
        nc as f64 / n,
        rej,
        100.0 * rej as f64 / n,
        held_rej,
        held_n,
        100.0 * held_rej as f64 / held_n.max(1) as f64,
        space.concepts.concepts.len()
    );
}

fn main() {
    let split_test = |m: &Motion, _i: usize| m.demo.starts_with("test");
    // Tuning: LASA (4 + 3 of 7 per shape) and GunPoint's training split alone (5 per label
    // to train, the other 40 training series to validate); the rest is held out.
    let mut sets = vec![
        split("lasa", "lasa/lasa.csv", 4, |_m, i| i >= 4),
        split("gunpoint-val", "gunpoint/gunpoint.csv", 5, |m, i| {
            m.demo.starts_with("train") && i >= 5
        }),
    ];
    if std::env::var("HELDOUT").is_ok() {
        sets.push(split("gunpoint", "gunpoint/gunpoint.csv", 5, split_test));
        sets.push(split("wiimote", "wiimote/pickup_z.csv", 5, split_test));
        sets.push(split("basicmotions", "basicmotions/basicmotions.csv", 5, split_test));
    }
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let mut params = ActionParams { som: None, ..ActionParams::default() };
    if let Ok(v) = std::env::var("PARAM") {
        params.parametrisation = if v == "time" {
            mimesis_concepts::Parametrisation::Time
        } else {
            mimesis_concepts::Parametrisation::ArcLength
        };
    }
    if let Some(v) = env("REST") {
        params.rest = v;
    }
    if let Some(v) = env("PRIOR") {
        params.pooled_prior = v;
    }
    if let Some(v) = env("RF") {
        params.residual_factor = v;
    }
    if let Some(v) = env("COV") {
        params.region.coverage = v;
    }
    if let Some(v) = env("FLOOR") {
        params.region.floor = v;
    }
    if let Some(v) = env("SHRINK") {
        params.region.shrinkage = v;
    }
    if let Some(v) = env("K") {
        params.k = v as usize;
    }
    if let Some(v) = env("CAL") {
        params.calibrate = v > 0.0;
    }
    for s in &sets {
        evaluate(s, &params);
    }
}
