//! Evaluates the Action Space on the real recordings of `tests/data/motions/` against 1-NN and
//! nearest centroid in the same PCA space, over several draws of the training demonstrations:
//! `cargo run --release -p mimesis-concepts --example recordings` (tuning sets: LASA,
//! GunPoint's, Wiimote's and BasicMotions' training splits), with `HELDOUT=1` also the
//! held-out ones (their test splits). Parameters can be overridden from the environment
//! (`PARAM=time|arc`, `REST`, `PRIOR`, `RF`, `COV`, `FLOOR`, `SHRINK`, `K`, `CAL`, `MAXR`,
//! `ROUGH=1`); `DIAG=1` also prints where new recordings fall against the regions of a space
//! trained with and without their label (`PERLABEL=1`: per label held out).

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
        d.train.motions.iter().map(|m| (space.coefficients(m), m.label.as_str())).collect();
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
        let c = space.coefficients(m);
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

fn quantiles(v: &mut [f64]) -> String {
    if v.is_empty() {
        return "-".into();
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() as f64 * p) as usize).min(v.len() - 1)];
    format!("p10 {:.2} p50 {:.2} p90 {:.2} max {:.2}", q(0.1), q(0.5), q(0.9), v[v.len() - 1])
}

/// Where recordings fall relative to the regions of a space trained without their label
/// (untrained) and with it (trained, new recordings): Mahalanobis distance to the region of
/// their cell over its radius, and residual off the basis over the residual limit.
fn diagnose(name: &str, draws: &[Draw], params: &ActionParams) {
    let (mut tr_d, mut tr_r, mut un_d, mut un_r) = (vec![], vec![], vec![], vec![]);
    let (mut tr_l, mut un_l) = (vec![], vec![]);
    for d in draws {
        let labels: std::collections::BTreeSet<&str> =
            d.train.motions.iter().map(|m| m.label.as_str()).collect();
        for l in labels {
            let train = MotionSet {
                channels: d.train.channels,
                motions: d.train.motions.iter().filter(|m| m.label != l).cloned().collect(),
            };
            let Some(sp) = train_k(&train, params) else { continue };
            // Each label's RMS residual over its training motions (in sample).
            let mut own: BTreeMap<&str, (f64, usize)> = BTreeMap::new();
            for m in &train.motions {
                let x = sp.features(m);
                let r = sp.residual(&x, &sp.project(&x));
                let e = own.entry(m.label.as_str()).or_default();
                e.0 += r * r;
                e.1 += 1;
            }
            let at = |m: &Motion| {
                let x = sp.features(m);
                let c0 = sp.project(&x);
                let res = sp.residual(&x, &c0);
                let c = sp.point(c0, res);
                let i = sp.concepts.cell(&c).or(sp.concepts.nearest(&c).map(|(i, _)| i)).unwrap();
                let r = &sp.concepts.concepts[i];
                let (s2, n) = own[r.name.as_str()];
                (
                    r.mahalanobis(&c) / r.radius,
                    res / sp.residual_limit,
                    res / (s2 / n as f64).sqrt(),
                )
            };
            if std::env::var("PERLABEL").is_ok() {
                let mut u: Vec<f64> =
                    d.test.motions.iter().filter(|m| m.label == l).map(|m| at(m).0).collect();
                let mut t: Vec<f64> =
                    d.test.motions.iter().filter(|m| m.label != l).map(|m| at(m).0).collect();
                let protos: Vec<String> = sp
                    .concepts
                    .concepts
                    .iter()
                    .map(|c| format!("{} {:.2}", c.name, c.prototype.last().unwrap()))
                    .collect();
                let mut ru: Vec<f64> = d
                    .test
                    .motions
                    .iter()
                    .filter(|m| m.label == l)
                    .map(|m| *sp.encode(m).last().unwrap())
                    .collect();
                println!("  held out {l}: untrained d/r {}  trained d/r {}\n    radius {:.2} protos {:?} untrained rough {}", quantiles(&mut u), quantiles(&mut t), sp.concepts.concepts[0].radius, protos, quantiles(&mut ru));
            }
            for m in &d.test.motions {
                let (a, b, e) = at(m);
                if m.label == l {
                    un_d.push(a);
                    un_r.push(b);
                    un_l.push(e);
                } else {
                    tr_d.push(a);
                    tr_r.push(b);
                    tr_l.push(e);
                }
            }
        }
    }
    println!(
        "{name}: trained   d/r {}\n    res/lim {}\n    res/own {}",
        quantiles(&mut tr_d),
        quantiles(&mut tr_r),
        quantiles(&mut tr_l)
    );
    println!(
        "{name}: untrained d/r {}\n    res/lim {}\n    res/own {}",
        quantiles(&mut un_d),
        quantiles(&mut un_r),
        quantiles(&mut un_l)
    );
}

fn report(name: &str, draws: &[Draw], params: &ActionParams) {
    if std::env::var("DIAG").is_ok() {
        diagnose(name, draws, params);
    }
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
    if let Some(v) = env("ROUGH") {
        params.roughness = v > 0.0;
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
    // Wiimote and BasicMotions, within their training splits (the test splits stay held out):
    // Wiimote trains on 3 of the 5 recordings of each gesture and validates on the other 2
    // (two draws: the first 3, the last 3); BasicMotions on 5 of 10, validated on the other 5.
    let wii = load("wiimote/pickup_z.csv");
    let within = |s: &MotionSet, is_train: &dyn Fn(usize) -> bool| Draw {
        train: of(
            s,
            ranked(s, &train).iter().filter(|(_, i)| is_train(*i)).map(|(m, _)| *m).collect(),
        ),
        test: of(
            s,
            ranked(s, &train).iter().filter(|(_, i)| !is_train(*i)).map(|(m, _)| *m).collect(),
        ),
    };
    report("wiimote-val", &[within(&wii, &|i| i < 3), within(&wii, &|i| i >= 2)], &params);
    let bm = load("basicmotions/basicmotions.csv");
    report("bm-val", &[within(&bm, &|i| i < 5), within(&bm, &|i| i >= 5)], &params);
    if std::env::var("HELDOUT").is_ok() {
        report("gunpoint", &gun_draws(false), &params);
        let split =
            |s: &MotionSet, a: &dyn Fn(&Motion) -> bool, b: &dyn Fn(&Motion) -> bool| Draw {
                train: of(s, s.motions.iter().filter(|m| a(m)).collect()),
                test: of(s, s.motions.iter().filter(|m| b(m)).collect()),
            };
        report("wiimote", &[split(&wii, &train, &test), split(&wii, &test, &train)], &params);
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
