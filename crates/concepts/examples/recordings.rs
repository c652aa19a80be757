//! Evaluates the Action Space on the real recordings of `tests/data/motions/` against 1-NN and
//! nearest centroid in the same PCA space, over several draws of the training demonstrations:
//! `cargo run --release -p mimesis-concepts --example recordings` (tuning sets), with
//! `HELDOUT=1` also the held-out ones. Parameters can be overridden from the environment
//! (`PARAM=time|arc`, `REST`, `PRIOR`, `RF`, `COV`, `FLOOR`, `SHRINK`, `K`, `CAL`, `MAXR`).

use std::collections::BTreeMap;
use std::path::Path;

use mimesis_concepts::{
    read_trajectory_csv, ActionParams, ActionSpace, Motion, MotionSet, Parametrisation, UNKNOWN,
};

/// One training set and its disjoint test set.
struct Draw {
    train: MotionSet,
    test: MotionSet,
}

fn load(file: &str) -> MotionSet {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/motions");
    read_trajectory_csv(&dir.join(file)).unwrap()
}

/// Each motion with its rank among the motions of its label that pass `pool`.
fn ranked<'a>(set: &'a MotionSet, pool: &dyn Fn(&Motion) -> bool) -> Vec<(&'a Motion, usize)> {
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    set.motions
        .iter()
        .filter(|m| pool(m))
        .map(|m| {
            let r = seen.entry(m.label.as_str()).or_default();
            *r += 1;
            (m, *r - 1)
        })
        .collect()
}

fn of(set: &MotionSet, motions: Vec<&Motion>) -> MotionSet {
    MotionSet { channels: set.channels, motions: motions.into_iter().cloned().collect() }
}

fn d2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum()
}

#[derive(Default)]
struct Tally {
    n: usize,
    ok: usize,
    nn: usize,
    nc: usize,
    rejected: usize,
    untrained: usize,
    untrained_rejected: usize,
    worst_margin: f64,
    draws: usize,
}

fn train_k(set: &MotionSet, params: &ActionParams) -> Option<ActionSpace> {
    match ActionSpace::train(set, params) {
        Ok(s) => Some(s),
        // Holding a label out of a two-label set leaves too few motions for k components.
        Err(_) if set.motions.len() > 2 => {
            let k = params.k.min(set.motions.len() - 1);
            ActionSpace::train(set, &ActionParams { k, ..*params }).ok()
        }
        Err(_) => None,
    }
}

fn evaluate(d: &Draw, params: &ActionParams, t: &mut Tally) {
    let space = ActionSpace::train(&d.train, params).unwrap();
    let pts: Vec<(Vec<f64>, &str)> =
        d.train.motions.iter().map(|m| (space.encode(m), m.label.as_str())).collect();
    let mut sums: BTreeMap<&str, (Vec<f64>, usize)> = BTreeMap::new();
    for (p, l) in &pts {
        let e = sums.entry(l).or_insert((vec![0.0; p.len()], 0));
        for (a, b) in e.0.iter_mut().zip(p) {
            *a += b;
        }
        e.1 += 1;
    }
    let centroids: Vec<(&str, Vec<f64>)> =
        sums.iter().map(|(l, (s, n))| (*l, s.iter().map(|v| v / *n as f64).collect())).collect();
    let (mut ok, mut nn) = (0, 0);
    for m in &d.test.motions {
        let j = space.classify(m);
        ok += (j.label() == m.label) as usize;
        t.rejected += (j.label() == UNKNOWN) as usize;
        if std::env::var("VERBOSE").is_ok() && j.label() != m.label {
            println!("  {} {} → {} (typicality {:.3})", m.demo, m.label, j.label(), j.typicality);
        }
        let c = space.encode(m);
        let best = pts.iter().min_by(|a, b| d2(&a.0, &c).total_cmp(&d2(&b.0, &c))).unwrap();
        nn += (best.1 == m.label) as usize;
        let bc = centroids.iter().min_by(|a, b| d2(&a.1, &c).total_cmp(&d2(&b.1, &c))).unwrap();
        t.nc += (bc.0 == m.label) as usize;
    }
    let n = d.test.motions.len();
    t.n += n;
    t.ok += ok;
    t.nn += nn;
    let margin = (ok as f64 - nn as f64) / n as f64;
    t.worst_margin = if t.draws == 0 { margin } else { t.worst_margin.min(margin) };
    t.draws += 1;
    // A label never trained: hold each out in turn, count its recordings rejected.
    for (l, _) in &centroids {
        let train = MotionSet {
            channels: d.train.channels,
            motions: d.train.motions.iter().filter(|m| m.label != *l).cloned().collect(),
        };
        let Some(sp) = train_k(&train, params) else { continue };
        for m in d.train.motions.iter().chain(&d.test.motions).filter(|m| m.label == *l) {
            t.untrained += 1;
            t.untrained_rejected += (sp.classify(m).label() == UNKNOWN) as usize;
        }
    }
}

fn report(name: &str, draws: &[Draw], params: &ActionParams) {
    let mut t = Tally::default();
    for d in draws {
        evaluate(d, params, &mut t);
    }
    let pc = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    println!(
        "{name:<13} {} draws, train {:>3}, {:>4} tests: AS {:5.1} %  1-NN {:5.1} %  NC {:5.1} %  worst draw AS − 1-NN {:+5.1}  rejected {:4.1} %  untrained rejected {:5.1} % ({}/{})",
        t.draws,
        draws[0].train.motions.len(),
        t.n,
        pc(t.ok, t.n),
        pc(t.nn, t.n),
        pc(t.nc, t.n),
        100.0 * t.worst_margin,
        pc(t.rejected, t.n),
        pc(t.untrained_rejected, t.untrained),
        t.untrained_rejected,
        t.untrained
    );
}

fn main() {
    let lasa = load("lasa/lasa.csv");
    let gun = load("gunpoint/gunpoint.csv");
    let train = |m: &Motion| m.demo.starts_with("train");
    let test = |m: &Motion| m.demo.starts_with("test");
    let all = |_: &Motion| true;
    // LASA: 7 demos per shape; draw d trains on demos d..d+3 (mod 7), tests on the other 3.
    let lasa_draws: Vec<Draw> = (0..7)
        .map(|d| {
            let r = ranked(&lasa, &all);
            let is_train = |i: usize| (i + 7 - d) % 7 < 4;
            Draw {
                train: of(&lasa, r.iter().filter(|(_, i)| is_train(*i)).map(|(m, _)| *m).collect()),
                test: of(&lasa, r.iter().filter(|(_, i)| !is_train(*i)).map(|(m, _)| *m).collect()),
            }
        })
        .collect();
    // GunPoint: draw d trains on the d-th 5 of each label in the training split; tuning
    // validates on the rest of the training split, the held-out test on the test split.
    let gun_draws = |validate: bool| -> Vec<Draw> {
        (0..4)
            .map(|d| {
                let r = ranked(&gun, &train);
                let pick = |i: usize| i / 5 == d;
                let test_set = if validate {
                    of(&gun, r.iter().filter(|(_, i)| !pick(*i)).map(|(m, _)| *m).collect())
                } else {
                    of(&gun, gun.motions.iter().filter(|m| test(m)).collect())
                };
                Draw {
                    train: of(&gun, r.iter().filter(|(_, i)| pick(*i)).map(|(m, _)| *m).collect()),
                    test: test_set,
                }
            })
            .collect()
    };
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let mut params = ActionParams { som: None, ..ActionParams::default() };
    if let Ok(v) = std::env::var("PARAM") {
        params.parametrisation =
            if v == "time" { Parametrisation::Time } else { Parametrisation::ArcLength };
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
    if let Some(v) = env("MAXR") {
        params.max_regions_per_label = v as usize;
    }
    if std::env::var("BENCH").is_ok() {
        params.som = ActionParams::default().som;
        // Training time on 10,000 synthetic motions (docs/concepts.md: ≤ 1 s).
        let many = mimesis_concepts::synthetic::teacher_reaches(1..=417, 3);
        let started = std::time::Instant::now();
        let space = ActionSpace::train(&many, &params).unwrap();
        println!(
            "{} motions: trained in {:.3} s ({} regions)",
            many.motions.len(),
            started.elapsed().as_secs_f64(),
            space.concepts.concepts.len()
        );
        return;
    }
    report("lasa", &lasa_draws, &params);
    report("gunpoint-val", &gun_draws(true), &params);
    if std::env::var("HELDOUT").is_ok() {
        report("gunpoint", &gun_draws(false), &params);
        let wii = load("wiimote/pickup_z.csv");
        let split =
            |s: &MotionSet, a: &dyn Fn(&Motion) -> bool, b: &dyn Fn(&Motion) -> bool| Draw {
                train: of(s, s.motions.iter().filter(|m| a(m)).collect()),
                test: of(s, s.motions.iter().filter(|m| b(m)).collect()),
            };
        report("wiimote", &[split(&wii, &train, &test), split(&wii, &test, &train)], &params);
        let bm = load("basicmotions/basicmotions.csv");
        let bm_draws: Vec<Draw> = (0..2)
            .map(|d| {
                let r = ranked(&bm, &train);
                Draw {
                    train: of(&bm, r.iter().filter(|(_, i)| i / 5 == d).map(|(m, _)| *m).collect()),
                    test: of(&bm, bm.motions.iter().filter(|m| test(m)).collect()),
                }
            })
            .collect();
        report("basicmotions", &bm_draws, &params);
    }
}
