//! Real recordings (tests/data/motions/, origins in its SOURCES.md): the Action Space learns
//! from 4–5 demonstrations per label and is compared with 1-NN and nearest centroid in the
//! same PCA space, over several draws of the training demonstrations. The design was chosen
//! on LASA and on GunPoint's *training* split (docs/concepts.md); GunPoint's test split,
//! Wiimote and BasicMotions were not looked at while choosing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use mimesis::concepts::{
    read_trajectory_csv, ActionParams, ActionSpace, Motion, MotionSet, UNKNOWN,
};

fn data(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/motions").join(file)
}

fn load(file: &str) -> MotionSet {
    read_trajectory_csv(&data(file)).unwrap()
}

/// One training set and a disjoint test set.
struct Draw {
    train: MotionSet,
    test: MotionSet,
}

fn of<'a>(set: &MotionSet, motions: impl Iterator<Item = &'a Motion>) -> MotionSet {
    MotionSet { channels: set.channels, motions: motions.cloned().collect() }
}

/// The motions passing `pool`, each with its rank among those of its label.
fn ranked(set: &MotionSet, pool: impl Fn(&Motion) -> bool) -> Vec<(&Motion, usize)> {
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

fn is_train(m: &Motion) -> bool {
    m.demo.starts_with("train")
}

fn is_test(m: &Motion) -> bool {
    m.demo.starts_with("test")
}

/// Counts over the draws of a data set.
#[derive(Debug, Default)]
struct Score {
    tests: usize,
    correct: usize,
    one_nn: usize,
    centroid: usize,
    rejected: usize,
    untrained: usize,
    untrained_rejected: usize,
}

impl Score {
    fn pc(a: usize, b: usize) -> f64 {
        100.0 * a as f64 / b.max(1) as f64
    }
    fn accuracy(&self) -> f64 {
        Self::pc(self.correct, self.tests)
    }
    fn nn(&self) -> f64 {
        Self::pc(self.one_nn, self.tests)
    }
    fn rejected(&self) -> f64 {
        Self::pc(self.rejected, self.tests)
    }
    fn untrained_rejected(&self) -> f64 {
        Self::pc(self.untrained_rejected, self.untrained)
    }
}

fn d2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum()
}

/// Trains with the default parameters (no SOM: it plays no part in classification); with a
/// label held out of a two-label set too few motions are left for k = 6, so k shrinks.
fn train(set: &MotionSet) -> ActionSpace {
    train_with(set, &ActionParams::default())
}

fn train_with(set: &MotionSet, params: &ActionParams) -> ActionSpace {
    let params = ActionParams { som: None, ..*params };
    let k = params.k.min(set.motions.len() - 1);
    ActionSpace::train(set, &ActionParams { k, ..params }).unwrap()
}

fn score(name: &str, draws: &[Draw]) -> Score {
    score_with(name, draws, &ActionParams::default())
}

fn score_with(name: &str, draws: &[Draw], params: &ActionParams) -> Score {
    let train = |set: &MotionSet| train_with(set, params);
    let mut s = Score::default();
    for d in draws {
        let space = train(&d.train);
        // 1-NN and nearest centroid in the same trained PCA space.
        let pts: Vec<(Vec<f64>, &str)> =
            d.train.motions.iter().map(|m| (space.coefficients(m), m.label.as_str())).collect();
        let mut sums: BTreeMap<&str, (Vec<f64>, f64)> = BTreeMap::new();
        for (p, l) in &pts {
            let e = sums.entry(l).or_insert((vec![0.0; p.len()], 0.0));
            e.0.iter_mut().zip(p).for_each(|(a, b)| *a += b);
            e.1 += 1.0;
        }
        let centroids: Vec<(&str, Vec<f64>)> =
            sums.iter().map(|(l, (v, n))| (*l, v.iter().map(|x| x / n).collect())).collect();
        for m in &d.test.motions {
            let j = space.classify(m);
            s.tests += 1;
            s.correct += (j.label() == m.label) as usize;
            s.rejected += (j.label() == UNKNOWN) as usize;
            let c = space.coefficients(m);
            let nn = pts.iter().min_by(|a, b| d2(&a.0, &c).total_cmp(&d2(&b.0, &c))).unwrap();
            s.one_nn += (nn.1 == m.label) as usize;
            let nc = centroids.iter().min_by(|a, b| d2(&a.1, &c).total_cmp(&d2(&b.1, &c))).unwrap();
            s.centroid += (nc.0 == m.label) as usize;
        }
        // A label never trained: hold each out in turn, count its recordings rejected.
        for (held, _) in &centroids {
            let rest = of(&d.train, d.train.motions.iter().filter(|m| m.label != *held));
            let space = train(&rest);
            for m in d.train.motions.iter().chain(&d.test.motions).filter(|m| m.label == *held) {
                s.untrained += 1;
                s.untrained_rejected += (space.classify(m).label() == UNKNOWN) as usize;
            }
        }
    }
    println!(
        "{name}: {} draws, {} tests: Action Space {:.1} %, 1-NN {:.1} %, nearest centroid {:.1} %, trained rejected {:.1} %, untrained rejected {:.1} % ({}/{})",
        draws.len(),
        s.tests,
        s.accuracy(),
        s.nn(),
        Score::pc(s.centroid, s.tests),
        s.rejected(),
        s.untrained_rejected(),
        s.untrained_rejected,
        s.untrained
    );
    s
}

/// LASA: 7 demonstrations per shape; draw d trains on demos d … d+3 (mod 7), tests on the
/// other 3. Draw 0 is demos 1–4 → 5–7, the split first measured.
fn lasa_draws(count: usize) -> Vec<Draw> {
    let set = load("lasa/lasa.csv");
    (0..count)
        .map(|d| {
            let r = ranked(&set, |_| true);
            let train = |i: usize| (i + 7 - d) % 7 < 4;
            Draw {
                train: of(&set, r.iter().filter(|(_, i)| train(*i)).map(|(m, _)| *m)),
                test: of(&set, r.iter().filter(|(_, i)| !train(*i)).map(|(m, _)| *m)),
            }
        })
        .collect()
}

#[test]
fn lasa_pen_shapes_of_the_issue_split() {
    let s = score("LASA, demos 1-4 → 5-7", &lasa_draws(1));
    assert_eq!(s.tests, 78);
    assert!(s.accuracy() >= s.nn(), "{s:?}");
    assert_eq!(s.rejected, 0, "{s:?}");
    assert!(s.untrained_rejected() >= 75.0, "{s:?}");
}

#[test]
fn lasa_pen_shapes_over_seven_draws() {
    let s = score("LASA, 7 draws", &lasa_draws(7));
    // The rejections are the first demonstration of some shapes (CShape_1, heee_1, …), far
    // from the person's later ones; 1-NN never rejects. Measured 98.9 % vs 98.7 %, 0.9 %
    // rejected, 77.6 % of an untrained shape unknown.
    assert!(s.accuracy() >= s.nn(), "{s:?}");
    assert!(s.rejected() <= 2.0, "{s:?}");
    assert!(s.untrained_rejected() >= 74.0, "{s:?}");
}

/// GunPoint: draw d trains on the d-th five of each gesture in the training split.
fn gunpoint_draws(validate: bool) -> Vec<Draw> {
    let set = load("gunpoint/gunpoint.csv");
    (0..4)
        .map(|d| {
            let r = ranked(&set, is_train);
            let test = if validate {
                of(&set, r.iter().filter(|(_, i)| i / 5 != d).map(|(m, _)| *m))
            } else {
                of(&set, set.motions.iter().filter(|m| is_test(m)))
            };
            Draw { train: of(&set, r.iter().filter(|(_, i)| i / 5 == d).map(|(m, _)| *m)), test }
        })
        .collect()
}

#[test]
fn gunpoint_hand_x_of_two_gestures() {
    let v = score("GunPoint, training split (tuned on)", &gunpoint_draws(true));
    assert!(v.accuracy() >= v.nn() && v.rejected() <= 2.0, "{v:?}");
    let s = score("GunPoint, test split (held out)", &gunpoint_draws(false));
    assert!(s.accuracy() >= s.nn(), "{s:?}");
    assert!(s.rejected() <= 2.0, "{s:?}");
    // With two gestures, holding one out leaves 5 motions of the other (k = 4): the
    // regions of so few say little, and only some of the other gesture is unknown.
    assert!(s.untrained_rejected() >= 5.0, "{s:?}");
}

#[test]
fn wiimote_gestures_held_out() {
    let set = load("wiimote/pickup_z.csv");
    let draw = |a: fn(&Motion) -> bool, b: fn(&Motion) -> bool| Draw {
        train: of(&set, set.motions.iter().filter(|m| a(m))),
        test: of(&set, set.motions.iter().filter(|m| b(m))),
    };
    let s = score("Wiimote z (held out)", &[draw(is_train, is_test), draw(is_test, is_train)]);
    assert!(s.accuracy() >= s.nn(), "{s:?}");
    assert!(s.rejected() <= 2.0, "{s:?}");
    // One acceleration channel of ten gestures, 65 % accuracy: an untrained gesture looks
    // like a trained one; measured 1.5 %.
    assert!(s.untrained_rejected() >= 1.0, "{s:?}");
}

#[test]
fn basic_motions_3d_held_out() {
    let set = load("basicmotions/basicmotions.csv");
    let draws: Vec<Draw> = (0..2)
        .map(|d| {
            let r = ranked(&set, is_train);
            Draw {
                train: of(&set, r.iter().filter(|(_, i)| i / 5 == d).map(|(m, _)| *m)),
                test: of(&set, set.motions.iter().filter(|m| is_test(m))),
            }
        })
        .collect();
    let s = score("BasicMotions 3-D (held out)", &draws);
    assert_eq!(set.channels, [true, true, true]);
    assert!(s.accuracy() >= s.nn(), "{s:?}");
    assert!(s.rejected() <= 2.0, "{s:?}");
    // Not asserted: an activity never trained is not recognised as unknown (measured 0 %):
    // ten seconds of a wrist's acceleration, relative to its start, vary within an activity
    // as much as between activities, so the regions of 5 recordings are wide.
    println!("untrained rejected {:.1} % (not asserted)", s.untrained_rejected());
}

#[test]
fn roughness_tells_activities_apart_that_the_coefficients_confuse() {
    // BasicMotions' training split only (5 of 10 recordings of each activity trained, the
    // other 5 validated; the test split stays held out): standing and walking have nearly
    // the same mean path, but a walk departs from the basis several times more than a stand.
    let set = load("basicmotions/basicmotions.csv");
    let draws: Vec<Draw> = [0, 1]
        .into_iter()
        .map(|d| {
            let r = ranked(&set, is_train);
            Draw {
                train: of(&set, r.iter().filter(|(_, i)| i / 5 == d).map(|(m, _)| *m)),
                test: of(&set, r.iter().filter(|(_, i)| i / 5 != d).map(|(m, _)| *m)),
            }
        })
        .collect();
    let rough = ActionParams { roughness: true, ..ActionParams::default() };
    let plain = score("BasicMotions, training split", &draws);
    let s = score_with("BasicMotions, training split, with roughness", &draws, &rough);
    // Measured 70.0 % against 60.0 % without and 37.5 % for 1-NN, none rejected.
    assert!(s.accuracy() > plain.accuracy() && s.accuracy() >= s.nn(), "{s:?} {plain:?}");
    assert!(s.rejected() <= 2.0, "{s:?}");
    // The point has one more coordinate; regions keep their prototype and generate.
    let space = train_with(&draws[0].train, &rough);
    assert_eq!(space.encode(&draws[0].test.motions[0]).len(), space.k() + 1);
    assert_eq!(space.concepts.domain.dimensions.last().unwrap().name, "roughness");
    for c in &space.concepts.concepts {
        let j = space.concepts.classify(&c.prototype).unwrap();
        assert_eq!(j.label(), c.name);
    }
    let g = space.generate("walking", [0.0; 3], [0.1, -0.2, 0.3]).unwrap();
    assert!(g.typicality > 0.0 && g.coefficients.len() == space.k());
    let last = g.path[g.path.len() - 1];
    assert!((last[0] - 0.1).abs() < 1e-9 && (last[2] - 0.3).abs() < 1e-9);
    // Saved and loaded, it classifies alike.
    let dir = tempfile::tempdir().unwrap();
    space.save(dir.path()).unwrap();
    let back = ActionSpace::load(dir.path()).unwrap();
    for m in &draws[0].test.motions {
        assert_eq!(back.classify(m).label(), space.classify(m).label(), "{}", m.demo);
    }
}

#[test]
fn actions_train_and_classify_real_recordings_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let run = |args: &[&str]| {
        let o =
            Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).current_dir(p).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    // 2-D pen (demos 1-4 → 5-7), 1-D hand x(t), 3-D acceleration.
    let lasa = lasa_draws(1).remove(0);
    let gun = gunpoint_draws(false).remove(0);
    let bm = load("basicmotions/basicmotions.csv");
    let bm_train =
        of(&bm, ranked(&bm, is_train).into_iter().filter(|(_, i)| *i < 5).map(|(m, _)| m));
    let bm_test = of(&bm, bm.motions.iter().filter(|m| is_test(m)));
    for (name, train, test, channels) in [
        ("lasa", &lasa.train, &lasa.test, 2),
        ("gunpoint", &gun.train, &gun.test, 1),
        ("basicmotions", &bm_train, &bm_test, 3),
    ] {
        std::fs::write(p.join(format!("{name}-train.csv")), train.to_csv()).unwrap();
        std::fs::write(p.join(format!("{name}-test.csv")), test.to_csv()).unwrap();
        let kb = format!("kb-{name}");
        let t = run(&[
            "actions",
            "train",
            "--motions",
            &format!("{name}-train.csv"),
            "--kb",
            &kb,
            "--json",
        ]);
        assert_eq!(t["channels"].as_array().unwrap().len(), channels, "{name}");
        let c = run(&[
            "actions",
            "classify",
            "--motions",
            &format!("{name}-test.csv"),
            "--kb",
            &kb,
            "--json",
        ]);
        let preds = c["predictions"].as_array().unwrap();
        assert_eq!(preds.len(), test.motions.len());
        // The binary reads the kb it wrote: the same answers as the library's space.
        let space = ActionSpace::load(&p.join(&kb)).unwrap();
        for (pr, m) in preds.iter().zip(&test.motions) {
            assert_eq!(pr["predicted"], space.classify(m).label(), "{name} {}", m.demo);
        }
        let unknown = preds.iter().filter(|p| p["predicted"] == UNKNOWN).count();
        println!("{name} via the CLI: accuracy {}, {unknown} unknown", c["accuracy"]);
        assert!(unknown * 50 <= preds.len(), "{name}: {unknown} of {} unknown", preds.len());
    }
    // With --roughness the primitives have one more coordinate.
    run(&[
        "actions",
        "train",
        "--motions",
        "basicmotions-train.csv",
        "--kb",
        "kb-rough",
        "--roughness",
        "--json",
    ]);
    let rough = ActionSpace::load(&p.join("kb-rough")).unwrap();
    assert!(rough.params.roughness);
    assert_eq!(rough.concepts.domain.len(), rough.k() + 1);
    // A tighter coverage shrinks the regions; an impossible one is bad input.
    let tight = run(&[
        "actions",
        "train",
        "--motions",
        "lasa-train.csv",
        "--kb",
        "kb-tight",
        "--coverage",
        "0.9",
        "--json",
    ]);
    assert_eq!(tight["primitives"].as_array().unwrap().len(), 26);
    let wide = ActionSpace::load(&p.join("kb-lasa")).unwrap();
    let narrow = ActionSpace::load(&p.join("kb-tight")).unwrap();
    assert!(narrow.concepts.concepts[0].radius < wide.concepts.concepts[0].radius);
    let o = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args([
            "actions",
            "train",
            "--motions",
            "lasa-train.csv",
            "--kb",
            "kb-bad",
            "--coverage",
            "1",
        ])
        .current_dir(p)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--coverage"));
    assert!(!p.join("kb-bad").exists());
}

#[test]
fn an_action_space_written_before_calibration_still_loads_and_classifies_as_before() {
    // kb/actions.json as written before the preprocessing, prior and calibration fields
    // existed: remove them and the space reads as time-resampled, untrimmed, per-region.
    let kb = Path::new(env!("CARGO_MANIFEST_DIR")).join("kb/actions.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(kb).unwrap()).unwrap();
    for key in ["parametrisation", "rest", "pooled_prior", "calibrate"] {
        assert!(v["params"].as_object_mut().unwrap().remove(key).is_some(), "{key}");
    }
    assert!(v["concepts"].as_object_mut().unwrap().remove("metric").is_some());
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("actions.json"), serde_json::to_string(&v).unwrap()).unwrap();
    let old = ActionSpace::load(dir.path()).unwrap();
    assert_eq!(old.params.rest, 0.0);
    assert!(!old.params.calibrate && old.params.pooled_prior == 0.0);
    assert!(old.concepts.metric.is_none());
    let reaches = mimesis::concepts::synthetic::world_like_reaches(500_001..=500_005, 2);
    let ok = reaches.motions.iter().filter(|m| old.classify(m).label() == m.label).count();
    assert!(ok * 10 >= reaches.motions.len() * 9, "{ok} of {}", reaches.motions.len());
}

#[test]
fn units_speed_and_start_do_not_decide_and_prototypes_generate() {
    let d = lasa_draws(1).remove(0);
    let space = train(&d.train);
    // The same recordings in micrometres, 3× slower and starting elsewhere: same answers.
    let moved = |s: &MotionSet| {
        let mut s = s.clone();
        for m in &mut s.motions {
            m.t.iter_mut().for_each(|t| *t = 3.0 * *t + 7.0);
            m.q[0].iter_mut().for_each(|x| *x = 1000.0 * *x + 5e4);
            m.q[1].iter_mut().for_each(|y| *y = 1000.0 * *y - 2e4);
        }
        s
    };
    let other = train(&moved(&d.train));
    for (a, b) in d.test.motions.iter().zip(&moved(&d.test).motions) {
        assert_eq!(space.classify(a).label(), other.classify(b).label(), "{}", a.demo);
    }
    // Regions are convex with their prototype inside; a robot can generate from each.
    for c in &space.concepts.concepts {
        let j = space.concepts.classify(&c.prototype).unwrap();
        assert_eq!(j.label(), c.name);
        assert!((j.typicality - 1.0).abs() < 1e-12);
    }
    let g = space.generate("GShape", [10.0, 20.0, 0.0], [-5.0, 3.0, 0.0]).unwrap();
    let (first, last) = (g.path[0], g.path[g.path.len() - 1]);
    assert!((first[0] - 10.0).abs() < 1e-9 && (first[1] - 20.0).abs() < 1e-9);
    assert!((last[0] + 5.0).abs() < 1e-9 && (last[1] - 3.0).abs() < 1e-9);
    assert!(g.typicality > 0.0);
}
