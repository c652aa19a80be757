//! Exit status 0 done, 1 cannot, 2 bad input: the same answer for the same kind of problem in
//! every command.

use std::path::Path;
use std::process::Command;

/// Runs mimesis in `dir`; (exit status, stdout, stderr).
fn run(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).current_dir(dir).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The scratch directory of these tests (see [`super::workdir`]).
fn workdir() -> tempfile::TempDir {
    super::workdir(&["--seed", "7", "--objects", "4", "--task", "place_next_to"])
}

fn edit_scene(dir: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s/scene.json")).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(dir.join(name), v.to_string()).unwrap();
    name.to_string()
}

#[test]
fn outputs_that_cannot_be_written_are_bad_input_everywhere() {
    let d = workdir();
    let p = d.path();
    std::fs::write(p.join("afile"), "").unwrap();
    for args in [
        &["world", "scene", "--seed", "1", "--objects", "3", "--out", "afile"][..],
        &["world", "motions", "--seeds", "1", "--out", "afile/m.csv"],
        &["world", "demo", "--task", "place_next_to", "--seed", "1", "--out", "afile/d"],
        &["concepts", "sample", "--seed", "1", "--count", "5", "--out", "afile/x.csv"],
    ] {
        let (code, _, err) = run(p, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("afile"), "{args:?}: {err}");
    }
    let (code, _, err) = run(p, &["world", "motions", "--seeds", "1..3", "--out", "m.csv"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(p, &["actions", "train", "--csv", "m.csv", "--kb", "afile"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn a_scene_with_no_objects_cannot_be_done_by_query_and_imitate_alike() {
    let d = workdir();
    let p = d.path();
    let empty = edit_scene(p, "empty.json", |v| v["objects"] = serde_json::json!([]));
    let (code, _, err) = run(p, &["check", &empty]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(p, &["query", "--scene", &empty, "place_next_to(A, B)"]);
    assert_eq!(code, 1, "{err}");
    let (code, out, err) =
        run(p, &["imitate", "place_next_to", "--scene", &empty, "--out", "run", "--no-prompt"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(p.join("run/outcome.json").is_file());
}

#[test]
fn ids_and_zones_check_refuses_are_refused_by_every_reader_and_the_reverse() {
    let d = workdir();
    let p = d.path();
    let spaced = edit_scene(p, "spaced.json", |v| v["objects"][0]["id"] = "my cup".into());
    let accented = edit_scene(p, "accented.json", |v| v["objects"][1]["id"] = "tasse_café".into());
    let zone = edit_scene(p, "zone.json", |v| {
        v["zones"] = serde_json::json!([{"id": "o1", "x": 0.3, "y": 0.3, "w": 0.1, "h": 0.1}])
    });
    for (file, field) in
        [(&spaced, "objects[0].id"), (&accented, "objects[1].id"), (&zone, "zones[0].id")]
    {
        for args in [
            vec!["check", file.as_str()],
            vec!["query", "--scene", file, "place_next_to(A, B)"],
            vec!["imitate", "place_next_to", "--scene", file, "--out", "run", "--no-prompt"],
            vec!["triggers", "--scene", file],
        ] {
            let (code, _, err) = run(p, &args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(err.contains(field), "{args:?}: {err}");
        }
    }
    // A calibration in the wrong units: check says so, like every command that uses it.
    let mut cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("s/calibration.json")).unwrap())
            .unwrap();
    for pt in cal["table_points"].as_array_mut().unwrap() {
        for v in pt.as_array_mut().unwrap() {
            *v = (v.as_f64().unwrap() * 1e-9).into();
        }
    }
    std::fs::write(p.join("tiny.json"), cal.to_string()).unwrap();
    for args in [
        vec!["check", "--calib", "tiny.json"],
        vec!["query", "--scene", "s/scene.png", "--calib", "tiny.json", "place_next_to(A, B)"],
    ] {
        let (code, _, err) = run(p, &args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("span"), "{args:?}: {err}");
    }
}

#[test]
fn a_knowledge_base_that_is_not_there_is_bad_input() {
    let d = tempfile::tempdir().unwrap();
    for args in [
        &["kb", "list", "--kb", "no/such/dir"][..],
        &["kb", "show", "t", "--kb", "no/such/dir"],
        &["kb", "forget", "t", "--kb", "no/such/dir"],
    ] {
        let (code, _, err) = run(d.path(), args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("no/such/dir"), "{args:?}: {err}");
    }
    std::fs::create_dir(d.path().join("empty")).unwrap();
    let (code, _, err) = run(d.path(), &["kb", "list", "--kb", "empty"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_refused_imitation_leaves_no_plan_of_an_earlier_run() {
    let d = workdir();
    let p = d.path();
    let (code, out, err) = run(
        p,
        &[
            "imitate",
            "place_next_to",
            "--scene",
            "s/scene.json",
            "--out",
            "run",
            "--no-prompt",
            "--no-video",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(p.join("run/plan.json").is_file() && p.join("run/trajectory.json").is_file());
    let none = edit_scene(p, "none.json", |v| {
        v["objects"].as_array_mut().unwrap().retain(|o| o["id"] != "o1")
    });
    let (code, out, err) =
        run(p, &["imitate", "place_next_to", "--scene", &none, "--out", "run", "--no-prompt"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(!p.join("run/plan.json").exists(), "an old plan.json beside the new outcome");
    assert!(!p.join("run/trajectory.json").exists());
    assert!(p.join("run/outcome.json").is_file());
}

#[test]
fn bad_rules_are_reported_once_the_same_way_by_every_command() {
    let d = workdir();
    let p = d.path();
    std::fs::create_dir(p.join("bad")).unwrap();
    std::fs::write(p.join("bad/a.rules"), "task u(X) :- objec(X) => reach(X).\n").unwrap();
    for args in [
        &["query", "--rules", "bad", "--scene", "s/scene.json", "u(X)"][..],
        &["imitate", "u", "--rules", "bad", "--scene", "s/scene.json", "--out", "o", "--no-prompt"],
        &["triggers", "--rules", "bad", "--scene", "s/scene.json"],
    ] {
        let (code, _, err) = run(p, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.starts_with("error: cannot load the rules\n"), "{args:?}: {err}");
        assert!(err.contains("bad/a.rules:1:14") && err.contains("did you mean `object`"), "{err}");
        assert!(!p.join("o").exists());
    }
}

#[test]
fn limits_on_scene_size_and_answer_size_say_which_and_how_to_raise_them() {
    let d = workdir();
    let p = d.path();
    // 2,001 copies of an object, spread out: one over the default limit of objects.
    let big = edit_scene(p, "big.json", |v| {
        let o = v["objects"][0].clone();
        let objects: Vec<serde_json::Value> = (0..2001)
            .map(|i| {
                let mut c = o.clone();
                c["id"] = format!("b{i}").into();
                c["pose"]["x"] = (0.05 * (i % 40) as f64).into();
                c["pose"]["y"] = (0.05 * (i / 40) as f64).into();
                c
            })
            .collect();
        v["objects"] = objects.into();
    });
    for args in [
        vec!["query", "--scene", big.as_str(), "place_next_to(A, B)"],
        vec!["imitate", "place_next_to", "--scene", big.as_str(), "--out", "run", "--no-prompt"],
    ] {
        let (code, out, err) = run(p, &args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("2001 objects") && err.contains("--max-objects"), "{err}");
        assert!(out.is_empty() && !p.join("run").exists());
    }
    // Every pair of objects: 30 bindings, over a limit of 10.
    let dir = p.join("pairs");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(
        dir.join("p.rules"),
        "task pair(X, Y) :- object(X), object(Y), X != Y => reach(X).\n",
    )
    .unwrap();
    let six = edit_scene(p, "six.json", |_| {});
    let (code, out, err) = run(
        p,
        &["query", "--rules", "pairs", "--scene", &six, "pair(X, Y)", "--max-bindings", "10"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("more than 10 bindings") && err.contains("--limit"), "{err}");
    assert!(out.is_empty());
    let (code, _, err) =
        run(p, &["query", "--rules", "pairs", "--scene", &six, "pair(X, Y)", "--limit", "3"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn imitate_past_an_evaluation_bound_is_bad_input_naming_the_flag_and_moves_nothing() {
    let d = workdir();
    let p = d.path();
    let base = ["imitate", "place_next_to", "--scene", "s/scene.json", "--no-prompt", "--no-video"];
    // (--max-memory takes the same path; a scene this small never holds a MiB of bindings.)
    let (code, out, err) =
        run(p, &[&base[..], &["--out", "r", "--max-derivations", "10"]].concat());
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("more than 10") && err.contains("--max-derivations"), "{err}");
    assert!(!err.contains("scene:"), "a bound is not the scene's fault: {err}");
    assert!(!p.join("r/trajectory.json").exists(), "nothing executed");
    let (code, _, err) = run(p, &[&base[..], &["--out", "r"]].concat());
    assert_eq!(code, 0, "under the default bounds it is done: {err}");
}
