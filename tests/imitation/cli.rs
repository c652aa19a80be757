//! `mimesis imitate` end to end: the imitate JSON of docs/formats.md, the files it writes, exit
//! status 0 done / 1 cannot (explained) / 2 bad input, nothing half-written, never a panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use mimesis::world::{generate_scene, task};

use crate::support;

fn mimesis(args: &[&str]) -> (i32, String, String) {
    // stdin is not a terminal here: the command must not prompt.
    let out = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scene_file(dir: &Path, seed: u64, edit: impl FnOnce(&mut mimesis::scene::Scene)) -> PathBuf {
    let mut g = generate_scene(seed, 3, Some(task("place_next_to").unwrap())).unwrap();
    edit(&mut g.scene);
    let p = dir.join(format!("scene{seed}.json"));
    g.scene.save(&p).unwrap();
    p
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn imitate_done_prints_the_contract_and_writes_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), 21, |_| {});
    let out = tmp.path().join("run");
    let (code, stdout, err) = mimesis(&[
        "imitate",
        "place_next_to",
        "--scene",
        &s(&scene),
        "--out",
        &s(&out),
        "--json",
        "--no-prompt",
    ]);
    assert_eq!(code, 0, "{err}\n{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("stdout is only the JSON");
    for key in [
        "version",
        "task",
        "can_do",
        "executed",
        "goal_holds",
        "binding",
        "plan",
        "trajectory",
        "video",
        "final_scene",
        "explanation",
        "needs_demonstration",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {stdout}");
    }
    assert_eq!(v["version"], 1);
    assert_eq!(v["task"], "place_next_to");
    assert_eq!(
        (v["can_do"].clone(), v["executed"].clone(), v["goal_holds"].clone()),
        (true.into(), true.into(), true.into())
    );
    assert_eq!(v["binding"]["Obj"], "o1");
    assert_eq!(v["binding"]["Ref"], "o2");
    assert_eq!(v["plan"][0], "reach(o1)");
    assert!(v["explanation"].is_null() && v["needs_demonstration"] == false);
    let traj = PathBuf::from(v["trajectory"].as_str().unwrap());
    assert_eq!(traj, out.join("trajectory.json"));
    let t = mimesis::motor::JointTrajectory::load(&traj).unwrap();
    assert!(t.points.len() > 100 && t.gripper_events.len() == 2);
    let video = PathBuf::from(v["video"].as_str().unwrap());
    assert_eq!(video, out.join("imitation.avi"));
    assert!(std::fs::metadata(&video).unwrap().len() > 10_000);
    assert!(out.join("stills/still_5.png").exists());
    let outcome: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("outcome.json")).unwrap()).unwrap();
    assert_eq!(outcome, v);
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["version"], 1);
    assert_eq!(plan["steps"][0]["motions"][0]["role"], "reach");
    // The final scene has o1 where the step says it ended.
    let fin: mimesis::scene::Scene = serde_json::from_value(v["final_scene"].clone()).unwrap();
    let o1 = fin.object("o1").unwrap().pose;
    assert!((o1.x - v["steps"][0]["target"]["x"].as_f64().unwrap()).abs() < 0.01);
    // No temporary files left behind.
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "left behind: {name}");
    }

    // The same for people, without the video.
    let out2 = tmp.path().join("run2");
    let (code, stdout, err) = mimesis(&[
        "imitate",
        "place_next_to",
        "--scene",
        &s(&scene),
        "--out",
        &s(&out2),
        "--no-video",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("done, the goal holds") && stdout.contains("Obj = o1"), "{stdout}");
    assert!(!out2.join("imitation.avi").exists());
}

#[test]
fn impossible_task_is_explained_never_executed_and_asks_for_a_demonstration() {
    let tmp = tempfile::tempdir().unwrap();
    // No red object: the reference is taken away, and any red distractor with it.
    let scene = scene_file(tmp.path(), 22, |sc| {
        sc.objects.retain(|o| o.id != "o2" && !(o.color.h < 15.0 || o.color.h > 340.0))
    });
    let out = tmp.path().join("run");
    let (code, stdout, err) =
        mimesis(&["imitate", "place_next_to", "--scene", &s(&scene), "--out", &s(&out), "--json"]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["can_do"], false);
    assert_eq!(v["executed"], false);
    assert_eq!(v["goal_holds"], false);
    assert_eq!(v["needs_demonstration"], true);
    assert!(v["trajectory"].is_null() && v["video"].is_null());
    let msg = v["explanation"]["message"].as_str().unwrap();
    assert!(
        msg.starts_with("I can't do place_next_to here: no object is red ∧ rectangle"),
        "{msg}"
    );
    assert!(v["explanation"]["literal"].as_str().unwrap().contains("red"));
    assert!(!out.join("trajectory.json").exists() && !out.join("imitation.avi").exists());
    // The scene is unchanged.
    let fin: mimesis::scene::Scene = serde_json::from_value(v["final_scene"].clone()).unwrap();
    assert_eq!(fin, mimesis::scene::Scene::load(&scene).unwrap());
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), 23, |_| {});
    let png = tmp.path().join("scene.png");
    std::fs::write(&png, b"not really a png").unwrap();
    let broken = tmp.path().join("broken.json");
    std::fs::write(&broken, "{\"objects\": [").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["stack_all".into(), "--scene".into(), s(&scene)],
            "known tasks: place_at, place_next_to",
        ),
        (vec!["place_next_to".into(), "--scene".into(), s(&png)], "--calib"),
        (vec!["place_next_to".into(), "--scene".into(), s(&broken)], "broken.json"),
        (
            vec!["place_next_to".into(), "--scene".into(), s(&tmp.path().join("missing.json"))],
            "missing.json",
        ),
        (
            vec![
                "place_next_to".into(),
                "--scene".into(),
                s(&scene),
                "--kb".into(),
                s(&tmp.path().join("nokb")),
            ],
            "actions.json",
        ),
    ];
    for (i, (args, expect)) in cases.iter().enumerate() {
        let out = tmp.path().join(format!("out{i}"));
        let mut a: Vec<&str> = vec!["imitate"];
        a.extend(args.iter().map(String::as_str));
        let o = s(&out);
        a.extend(["--out", &o, "--json", "--no-prompt"]);
        let (code, stdout, err) = mimesis(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(stdout.is_empty(), "{stdout}");
        assert!(!out.exists(), "{args:?}: wrote {}", out.display());
    }
    let (code, stdout, _) = mimesis(&["imitate", "--help"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("--scene")
            && stdout.contains("--no-prompt")
            && stdout.contains("Exit status")
    );
}

#[cfg(feature = "vision")]
#[test]
fn imitate_a_perceived_scene_image() {
    let tmp = tempfile::tempdir().unwrap();
    let g = generate_scene(31, 3, Some(task("place_next_to").unwrap())).unwrap();
    let png = mimesis::world::write_scene(&g, tmp.path(), mimesis::world::Difficulty::Normal, 31)
        .unwrap();
    let out = tmp.path().join("run");
    let (code, stdout, err) = mimesis(&[
        "imitate",
        "place_next_to",
        "--scene",
        &s(&png),
        "--calib",
        &s(&tmp.path().join("calibration.json")),
        "--out",
        &s(&out),
        "--json",
        "--no-video",
    ]);
    assert_eq!(code, 0, "{err}\n{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["goal_holds"], true);
    // Perception names objects ps<N>; the bound ones are the world's role objects.
    let obj = v["binding"]["Obj"].as_str().unwrap();
    assert!(obj.starts_with("ps"), "{obj}");
    let fin: mimesis::scene::Scene = serde_json::from_value(v["final_scene"].clone()).unwrap();
    let moved = fin.object(obj).unwrap().pose;
    let truth_ref = g.scene.object(g.role("Ref").unwrap()).unwrap();
    // It was put next to the real red sponge (perceived within a few millimetres).
    let d = (moved.x - truth_ref.pose.x).hypot(moved.y - truth_ref.pose.y);
    assert!(d < truth_ref.shape.a + 0.12, "{d}");
}

/// A kb with the repository's concepts and Action Space and `tasks/NAME.rules` (if any).
fn kb_dir(dir: &Path, task: Option<(&str, &str)>) -> PathBuf {
    let kb = dir.join("kb");
    support::copy_repo_kb(&kb);
    if let Some((name, text)) = task {
        std::fs::write(kb.join("tasks").join(format!("{name}.rules")), text).unwrap();
    }
    kb
}

#[test]
fn a_composite_refused_at_a_later_step_exits_1_naming_step_and_literal() {
    let tmp = tempfile::tempdir().unwrap();
    let kb = kb_dir(
        tmp.path(),
        Some((
            "bins",
            "anchored yellow/1, red/1 in color.\nanchored rectangle/1 in shape.\n\
             task into_empty_bin(X) :- rectangle(X), not in_zone(_, bin)\n    \
             => reach(X), grasp(X), transfer_zone(X, bin), release(X).\n\
             task fill_bin(A, B) :- yellow(A), rectangle(A), red(B), rectangle(B), A != B\n    \
             => into_empty_bin(A), into_empty_bin(B).\n",
        )),
    );
    // A bin where no object lies (found by search: scene 401 has room at this spot).
    let scene = scene_file(tmp.path(), 401, |sc| {
        let spot = (0..32)
            .map(|k| (0.3 + 0.08 * (k % 8) as f64, 0.22 + 0.08 * (k / 8) as f64))
            .find(|&(x, y)| {
                sc.objects.iter().all(|o| {
                    let r = o.superellipse().bounding_radius() + 0.01;
                    (o.pose.x - x).abs() > 0.08 + r || (o.pose.y - y).abs() > 0.08 + r
                })
            })
            .expect("room for a bin");
        sc.zones.push(mimesis::scene::Zone {
            id: "bin".into(),
            x: spot.0,
            y: spot.1,
            w: 0.16,
            h: 0.16,
            theta: 0.0,
        });
    });
    let out = tmp.path().join("run");
    let args = ["imitate", "fill_bin", "--scene", &s(&scene), "--kb", &s(&kb), "--out", &s(&out)];
    let mut json_args = args.to_vec();
    json_args.extend(["--json", "--no-prompt", "--no-video"]);
    let (code, stdout, err) = mimesis(&json_args);
    assert_eq!(code, 1, "{err}\n{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("stdout is only the JSON");
    assert_eq!((v["can_do"].clone(), v["executed"].clone()), (false.into(), false.into()));
    assert_eq!(v["needs_demonstration"], false);
    let f = &v["explanation"]["failed_step"];
    assert_eq!(f["index"], 2, "{v:#}");
    assert_eq!(f["task"], "into_empty_bin");
    assert!(f["literal"].as_str().unwrap().contains("in_zone(_, bin)"), "{v:#}");
    assert!(!out.join("trajectory.json").exists());
    // In prose: the step and the literal.
    let mut prose = args.to_vec();
    prose.extend(["--no-prompt", "--no-video"]);
    let (code, stdout, _) = mimesis(&prose);
    assert_eq!(code, 1);
    assert!(
        stdout.contains("step 2 (into_empty_bin(o") && stdout.contains("in_zone(_, bin)"),
        "{stdout}"
    );
}

/// `mimesis learn` on a 2-step sort writes one file with both steps and the composite, and
/// learning it again widens it; `mimesis imitate` then does it step by step in a new scene.
#[cfg(feature = "vision")]
#[test]
fn learn_a_two_step_demo_then_imitate_it_step_by_step() {
    let tmp = tempfile::tempdir().unwrap();
    let kb = kb_dir(tmp.path(), None);
    let demo = tmp.path().join("demo");
    let d = mimesis::world::Demo::new_with_steps(
        "sort_by_color",
        8301,
        mimesis::world::Difficulty::Normal,
        2,
    )
    .unwrap();
    mimesis::world::write_demo(&d, &demo, false).unwrap();
    let (code, stdout, err) =
        mimesis(&["learn", &s(&demo), "--name", "sort2", "--kb", &s(&kb), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["version"], 1);
    assert_eq!(v["composite"], true);
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 2, "{v:#}");
    assert_eq!(steps[0]["task"], "sort2_step1");
    assert_eq!(steps[0]["zone"], "red_bin");
    assert_eq!(steps[1]["zone"], "blue_bin");
    assert_eq!(steps[1]["from"], steps[0]["to"]);
    let files: Vec<_> = std::fs::read_dir(kb.join("tasks")).unwrap().collect();
    assert_eq!(files.len(), 1, "one file for the composite and its steps");
    let rules = std::fs::read_to_string(kb.join("tasks/sort2.rules")).unwrap();
    assert!(rules.contains("=> sort2_step1(A),\n       sort2_step2(B)."), "{rules}");
    // Shown again: widened, still one file that loads.
    let (code, stdout, err) =
        mimesis(&["learn", &s(&demo), "--name", "sort2", "--kb", &s(&kb), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["widened"], true);
    assert_eq!(std::fs::read_dir(kb.join("tasks")).unwrap().count(), 1);
    // A new scene with the two roles and their bins.
    let spec = task("sort_by_color").unwrap();
    let g = mimesis::world::generate_task_scene(8302, 3, Some((spec, 2))).unwrap();
    let scene = tmp.path().join("scene.json");
    g.scene.save(&scene).unwrap();
    let out = tmp.path().join("run");
    let (code, stdout, err) = mimesis(&[
        "imitate",
        "sort2",
        "--scene",
        &s(&scene),
        "--kb",
        &s(&kb),
        "--out",
        &s(&out),
        "--json",
        "--no-prompt",
    ]);
    assert_eq!(code, 0, "{err}\n{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let subs = v["subtasks"].as_array().unwrap();
    assert_eq!(subs.len(), 2, "{v:#}");
    assert!(subs.iter().all(|s| s["executed"] == true && s["goal_holds"] == true), "{v:#}");
    assert_eq!(subs[1]["replanned"], true);
    assert_eq!(subs[0]["call"], "sort2_step1(o1)");
    assert!(out.join("imitation.avi").is_file() && out.join("trajectory.json").is_file());
}

#[test]
fn learn_reads_a_phone_s_mp4_in_the_demonstration_directory() {
    // A phone's demonstration: H.264 in MP4, named demo.mp4, beside the calibration.
    let tmp = tempfile::tempdir().unwrap();
    let kb = kb_dir(tmp.path(), None);
    let raw = tmp.path().join("raw");
    let d =
        mimesis::world::Demo::new("place_next_to", 1, mimesis::world::Difficulty::Normal).unwrap();
    mimesis::world::write_demo(&d, &raw, false).unwrap();
    let phone = tmp.path().join("phone");
    std::fs::create_dir_all(&phone).unwrap();
    std::fs::copy(raw.join("calibration.json"), phone.join("calibration.json")).unwrap();
    let mut r = mimesis::media::VideoReader::open(&raw.join("demo.avi")).unwrap();
    let mut w =
        mimesis::media::VideoWriter::create(&phone.join("demo.mp4"), *b"avc1", 30.0, r.size())
            .unwrap();
    let mut m = opencv::core::Mat::default();
    while r.read(&mut m).unwrap() {
        w.write(&m).unwrap();
    }
    w.finish().unwrap();
    assert!(!phone.join("demo.avi").exists());
    let (code, stdout, err) =
        mimesis(&["learn", &s(&phone), "--name", "from_phone", "--kb", &s(&kb), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["version"], 1, "{v:#}");
    assert!(kb.join("tasks/from_phone.rules").is_file());
    // An empty directory names what it lacks.
    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (code, _, err) = mimesis(&["learn", &s(&empty), "--name", "x", "--kb", &s(&kb)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("demo.mp4"), "{err}");
}

#[test]
fn a_scene_far_off_the_table_is_bad_input_naming_the_object_and_field() {
    // Found in review: an object at x = 1e308 reached the trajectory planner ("capacity
    // overflow", exit 101). The scene reader refuses it (|x|, |y| <= 1000 m).
    let tmp = tempfile::tempdir().unwrap();
    for (i, (x, y, field)) in
        [(1e308, None, "objects[0].pose.x"), (0.3, Some(-1e308), "objects[0].pose.y")]
            .into_iter()
            .enumerate()
    {
        let scene = scene_file(tmp.path(), 22 + i as u64, |sc| {
            sc.objects[0].pose.x = x;
            if let Some(y) = y {
                sc.objects[0].pose.y = y;
            }
        });
        let out = tmp.path().join(format!("run{i}"));
        let (code, _, err) =
            mimesis(&["imitate", "place_next_to", "--scene", &s(&scene), "--out", &s(&out)]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(field), "{err}");
        let (code, _, err) = mimesis(&["check", &s(&scene)]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(field), "{err}");
    }
}

#[test]
fn learn_refuses_a_name_the_rules_already_give_a_meaning_and_writes_nothing() {
    // Found in review: `learn --name place_next_to` exited 0, and every command then failed with
    // "defined twice". The name is refused before the demonstration is even looked at.
    let tmp = tempfile::tempdir().unwrap();
    let kb = tmp.path().join("kb");
    support::copy_repo_kb(&kb);
    let demo = tmp.path().join("demo");
    std::fs::create_dir_all(&demo).unwrap();
    let rules = tmp.path().join("rules");
    std::fs::create_dir_all(&rules).unwrap();
    std::fs::write(rules.join("a.rules"), "action pick(X) => reach(X), grasp(X).\n").unwrap();
    let shipped = support::root().join("rules");
    for (name, rules, clash) in [
        ("place_next_to", &shipped, "a task of the rules"),
        ("object", &shipped, "a built-in predicate"),
        ("near", &shipped, "a built-in predicate"),
        ("reach", &shipped, "a primitive action"),
        ("pick", &rules, "a composite action"),
    ] {
        let (code, _, err) =
            mimesis(&["learn", &s(&demo), "--name", name, "--kb", &s(&kb), "--rules", &s(rules)]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(&format!("`{name}` is already {clash}")), "{name}: {err}");
        assert_eq!(std::fs::read_dir(kb.join("tasks")).unwrap().count(), 0, "{name}");
    }
}
