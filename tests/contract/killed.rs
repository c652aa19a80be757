//! SIGKILL at random points of every command that writes (world demo, scene and motions,
//! learn, actions train, concepts train, imitate, run). After each kill: the kb is readable
//! by every command that reads it, each of its files whole (the old one or the new one, never
//! a half), its lock free for the next writer; a killed command's other outputs are either
//! absent or read back with the 0/1/2 contract (a video cut short is refused as such, never a
//! panic); and the same command run again completes.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Kill points per quick command, at pseudo-random fractions of its uninterrupted run time
/// (the slow ones, seconds each, get half).
const KILLS: usize = 6;

fn mimesis(dir: &Path, args: &[&str]) -> (i32, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).current_dir(dir).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Runs `args` to completion (it must succeed) and returns how long it took.
fn timed(dir: &Path, args: &[&str]) -> Duration {
    let t = Instant::now();
    let (code, err) = mimesis(dir, args);
    assert_eq!(code, 0, "{args:?}: {err}");
    t.elapsed()
}

/// Starts `args`, kills it with SIGKILL after `after` (if it still runs), and says whether it
/// was killed (rather than ended on its own first).
fn kill_after(dir: &Path, args: &[&str], after: Duration) -> bool {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while t.elapsed() < after {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let killed = child.try_wait().unwrap().is_none();
    let _ = child.kill(); // SIGKILL on Unix
    let _ = child.wait();
    killed
}

/// Fractions in (0, 1) of a fixed pseudo-random sequence (a 64-bit LCG), one per kill.
fn fractions(seed: u64, n: usize) -> Vec<f64> {
    let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            0.05 + 0.9 * ((x >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect()
}

/// Every JSON file below `dir` parses: none was left half-written.
fn json_is_whole(dir: &Path, what: &str) {
    for e in walk(dir) {
        if e.extension().is_some_and(|x| x == "json") {
            let text = std::fs::read_to_string(&e).unwrap();
            assert!(
                serde_json::from_str::<serde_json::Value>(&text).is_ok(),
                "{what}: {} is not whole JSON",
                e.display()
            );
        }
    }
}

/// Every JSON file of the kb parses; every reader of the kb accepts it.
fn kb_is_whole(dir: &Path, what: &str) {
    json_is_whole(&dir.join("kb"), what);
    let (code, err) = mimesis(dir, &["kb", "list"]);
    assert_eq!(code, 0, "{what}: kb list: {err}");
    let (code, err) = mimesis(dir, &["query", "--scene", "s/scene.json", "place_next_to(A, B)"]);
    assert!(code == 0 || code == 1, "{what}: query exit {code}: {err}");
    let (code, err) = mimesis(dir, &["actions", "classify", "--csv", "m.csv"]);
    assert_eq!(code, 0, "{what}: actions classify: {err}");
}

fn walk(d: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(d) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// Kills `args` at `n` points of its run, checks the kb (and `after_each`) after each, then
/// runs it once more to completion. Returns how many runs were killed mid-way.
fn kill_suite(dir: &Path, args: &[&str], seed: u64, n: usize, after_each: impl Fn(&str)) -> usize {
    let full = timed(dir, args);
    let mut killed = 0;
    for (i, f) in fractions(seed, n).into_iter().enumerate() {
        let what = format!("{args:?} killed at {:.0}% ({i})", f * 100.0);
        killed += usize::from(kill_after(dir, args, full.mul_f64(f)));
        kb_is_whole(dir, &what);
        after_each(&what);
    }
    // The lock a killed run held is free: the same command completes.
    let (code, err) = mimesis(dir, args);
    assert_eq!(code, 0, "{args:?} after the kills: {err}");
    killed
}

#[test]
fn sigkill_at_random_points_leaves_every_output_whole_or_refused() {
    let w = super::workdir(&["--seed", "5", "--objects", "3"]);
    let p = w.path();
    let (code, err) = mimesis(p, &["world", "motions", "--seeds", "1..3", "--out", "m.csv"]);
    assert_eq!(code, 0, "{err}");
    let mut killed = 0;

    // world demo: a demonstration cut short is read back as bad input or a (shorter) video.
    killed += kill_suite(
        p,
        &["world", "demo", "--task", "place_next_to", "--seed", "2", "--out", "d"],
        1,
        KILLS / 2,
        |what| {
            if p.join("d/demo.avi").is_file() && p.join("d/calibration.json").is_file() {
                let (code, err) =
                    mimesis(p, &["observe", "d/demo.avi", "--calib", "d/calibration.json"]);
                assert!([0, 1, 2].contains(&code), "{what}: observe exit {code}: {err}");
                assert!(!err.contains("panicked"), "{what}: {err}");
                if code == 2 {
                    assert!(err.contains("d/"), "{what}: the refusal names no file: {err}");
                }
            }
        },
    );

    // learn: the task is absent, or whole and shown.
    killed += kill_suite(p, &["learn", "d", "--name", "beside"], 2, KILLS / 2, |what| {
        if p.join("kb/tasks/beside.rules").exists() {
            let (code, err) = mimesis(p, &["kb", "show", "beside"]);
            assert_eq!(code, 0, "{what}: kb show: {err}");
        }
    });

    // actions train: the Action Space is the old one or the new one (checked by kb_is_whole).
    killed += kill_suite(p, &["actions", "train", "--csv", "m.csv"], 3, KILLS, |_| {});

    // imitate: each output file is absent or whole.
    killed += kill_suite(
        p,
        &[
            "imitate",
            "beside",
            "--scene",
            "d/scene.json",
            "--out",
            "run",
            "--no-prompt",
            "--no-video",
        ],
        4,
        KILLS,
        |what| json_is_whole(&p.join("run"), what),
    );

    // run: each .output relation's file is absent or whole (every line ended).
    let prog = super::support::root().join("tests/data/examples/path");
    let (tc, facts) = (prog.join("tc.rules"), prog.display().to_string());
    killed += kill_suite(
        p,
        &["run", tc.to_str().unwrap(), "--facts", &facts, "--output", "out"],
        5,
        KILLS,
        |what| {
            if let Ok(text) = std::fs::read_to_string(p.join("out/path.facts")) {
                assert!(text.is_empty() || text.ends_with('\n'), "{what}: path.facts cut short");
            }
        },
    );

    // concepts train: each concept file is the old one or the new one (kb_is_whole anchors
    // the query's colours and shapes with them).
    let (code, err) =
        mimesis(p, &["concepts", "sample", "--seed", "1", "--count", "400", "--out", "o.csv"]);
    assert_eq!(code, 0, "{err}");
    killed += kill_suite(p, &["concepts", "train", "--csv", "o.csv"], 6, KILLS, |_| {});

    // world scene and world motions: their JSON whole, their image and CSV read back with
    // the contract.
    killed += kill_suite(
        p,
        &["world", "scene", "--seed", "9", "--objects", "8", "--out", "w"],
        7,
        KILLS,
        |what| {
            json_is_whole(&p.join("w"), what);
            if p.join("w/scene.png").is_file() && p.join("w/calibration.json").is_file() {
                let (code, err) = mimesis(
                    p,
                    &["observe", "--scene", "w/scene.png", "--calib", "w/calibration.json"],
                );
                assert!([0, 1, 2].contains(&code), "{what}: observe exit {code}: {err}");
                assert!(!err.contains("panicked"), "{what}: {err}");
            }
        },
    );
    killed += kill_suite(
        p,
        &["world", "motions", "--seeds", "1..40", "--out", "m2.csv"],
        8,
        KILLS,
        |what| {
            if p.join("m2.csv").is_file() {
                let (code, err) = mimesis(p, &["actions", "classify", "--csv", "m2.csv"]);
                assert!([0, 1, 2].contains(&code), "{what}: classify exit {code}: {err}");
                assert!(!err.contains("panicked"), "{what}: {err}");
            }
        },
    );

    let runs = 6 * KILLS + 2 * (KILLS / 2);
    eprintln!("SIGKILL suite: {killed} of {runs} runs killed mid-way");
    // At least some kills must land mid-run, or the suite would test nothing.
    assert!(killed >= KILLS / 2, "only {killed} runs were killed mid-way");
}
