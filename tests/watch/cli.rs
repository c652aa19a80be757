//! `mimesis watch` end to end on a rendered `place_next_to` demo: triggers fire exactly once
//! per binding, not before the event, with their grounding; `--execute` runs the fired task on
//! the simulated arm; a stalled frames directory, bad rules and bad inputs stop cleanly with
//! the exit codes of the other commands, and nothing is written into kb/.
#![cfg(feature = "vision")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mimesis::scene::{Calibration, SceneObject, Zone};
use mimesis::world::{Demo, Difficulty};
use serde_json::Value;

const SEED: u64 = 301;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mimesis"))
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn near(a: &SceneObject, b: &SceneObject) -> bool {
    a.superellipse().gap(&b.superellipse()) < 0.05
}

struct Setup {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
    demo: Demo,
    video: PathBuf,
    calib: PathBuf,
    rules: PathBuf,
    kb: PathBuf,
}

/// The demo, a calibration with a `dropzone` around where the yellow sponge ends (and not
/// where it starts), the repository's rules plus `triggers`, a copy of the kb.
fn setup(triggers: &str) -> Setup {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let demo = Demo::new("place_next_to", SEED, Difficulty::Normal).unwrap();
    let out = demo_dir(&demo);
    let start = demo.objects_at(0.0);
    let end = demo.objects_at(demo.frames() as f64 - 1.0);
    let (o0, o1) =
        (start.iter().find(|o| o.id == "o1").unwrap(), end.iter().find(|o| o.id == "o1").unwrap());
    let zone =
        Zone { id: "dropzone".into(), x: o1.pose.x, y: o1.pose.y, w: 0.08, h: 0.08, theta: 0.0 };
    assert!(!zone.contains(o0.pose.x, o0.pose.y), "the sponge must start outside the zone");
    let mut calib = Calibration::load(&out.join("calibration.json")).unwrap();
    calib.zones = vec![zone];
    let calib_path = dir.join("calibration.json");
    calib.save(&calib_path).unwrap();
    let rules = dir.join("rules");
    std::fs::create_dir_all(&rules).unwrap();
    for f in ["library.rules", "paper.rules"] {
        std::fs::copy(repo("rules").join(f), rules.join(f)).unwrap();
    }
    std::fs::write(rules.join("triggers.rules"), triggers).unwrap();
    let kb = dir.join("kb");
    copy_dir(&repo("kb"), &kb);
    Setup { dir, video: out.join("demo.avi"), demo, calib: calib_path, rules, kb, _tmp: tmp }
}

/// The demo's directory, rendered once for all the tests (they run in parallel): into
/// `MIMESIS_DEMOS` when set, else `$TMPDIR/mimesis-watch-cli-demos` (kept: the demo is the
/// same every time), written under a temporary name and renamed, so no test reads a
/// half-written video.
fn demo_dir(demo: &Demo) -> PathBuf {
    static DIR: std::sync::Mutex<Option<PathBuf>> = std::sync::Mutex::new(None);
    let mut g = DIR.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(d) = g.as_ref() {
        return d.clone();
    }
    let base = std::env::var("MIMESIS_DEMOS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| std::env::temp_dir().join("mimesis-watch-cli-demos"));
    let out = base.join(format!("n{SEED}"));
    if !out.join("demo.avi").is_file() {
        let part = base.join(format!(".n{SEED}.partial.{}", std::process::id()));
        mimesis::world::write_demo(demo, &part, false).unwrap();
        std::fs::rename(&part, &out).unwrap();
    }
    *g = Some(out.clone());
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Every file under `dir` with its bytes.
fn snapshot_tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(snapshot_tree(&p));
        } else {
            out.push((p.clone(), std::fs::read(&p).unwrap()));
        }
    }
    out.sort();
    out
}

fn watch(s: &Setup, input: &Path, extra: &[&str]) -> Output {
    bin()
        .arg("watch")
        .arg(input)
        .arg("--calib")
        .arg(&s.calib)
        .arg("--rules")
        .arg(&s.rules)
        .arg("--kb")
        .arg(&s.kb)
        .args(extra)
        .output()
        .unwrap()
}

fn events(o: &Output) -> Vec<Value> {
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    text.lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .inspect(|v| assert_eq!(v["version"], 1, "{v}"))
        .collect()
}

const TRIGGERS: &str = "
when yellow(X), rectangle(X), red(Y), rectangle(Y), near(X, Y) => place_next_to(X, Y).
when yellow(X), rectangle(X), in_zone(X, dropzone) => place_at(X).
when red(X), in_zone(X, inbox) => place_at(X).
";

#[test]
fn triggers_fire_once_per_binding_after_the_event_with_their_grounding() {
    let s = setup(TRIGGERS);
    let kb_before = snapshot_tree(&s.kb);
    let o = watch(&s, &s.video, &["--json"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let ev = events(&o);
    let end = ev.last().unwrap();
    assert_eq!(end["event"], "end");
    assert_eq!(end["reason"], "end_of_stream");
    assert_eq!(end["frames"], s.demo.frames());
    let settled: Vec<&Value> = ev.iter().filter(|e| e["event"] == "settled").collect();
    let fired: Vec<&Value> = ev.iter().filter(|e| e["event"] == "fired").collect();
    assert!(settled.len() >= 3, "{} settled scenes", settled.len());
    assert_eq!(end["snapshots"], settled.len());
    assert_eq!(end["firings"], fired.len());
    // Exactly one firing per trigger that can fire here: near, then the zone.
    let by_trigger = |t: u64| fired.iter().filter(|f| f["trigger"] == t).collect::<Vec<_>>();
    assert_eq!(by_trigger(0).len(), 1, "{fired:?}");
    assert_eq!(by_trigger(1).len(), 1, "{fired:?}");
    assert_eq!(by_trigger(2).len(), 0, "{fired:?}");
    // Not before the event: the first frame the world has the sponge near the red one.
    let event_frame = (0..s.demo.frames())
        .find(|&f| {
            let objs = s.demo.objects_at(f as f64);
            let g = |id: &str| objs.iter().find(|o| o.id == id).unwrap().clone();
            near(&g("o1"), &g("o2"))
        })
        .unwrap();
    for f in &fired {
        let frame = f["frame"].as_u64().unwrap() as usize;
        assert!(frame >= event_frame, "fired at {frame}, the event is at {event_frame}");
        // Fired at the first settled scene after the event.
        let first_after = settled
            .iter()
            .map(|e| e["frame"].as_u64().unwrap() as usize)
            .find(|&sf| sf >= event_frame)
            .unwrap();
        assert_eq!(frame, first_after);
    }
    // The binding is the sponge and the red rectangle, grounded in the concepts.
    let f0 = by_trigger(0)[0];
    assert_eq!(f0["task"], "place_next_to");
    let (x, y) = (f0["vars"]["X"].as_str().unwrap(), f0["vars"]["Y"].as_str().unwrap());
    assert_eq!(f0["args"], serde_json::json!([x, y]));
    assert_eq!(by_trigger(1)[0]["args"], serde_json::json!([x]));
    let grounding = f0["grounding"].as_array().unwrap();
    for (sym, obj) in [("yellow", x), ("rectangle", x), ("red", y), ("rectangle", y)] {
        let g = grounding
            .iter()
            .find(|g| g["symbol"] == sym && g["object"] == obj)
            .unwrap_or_else(|| panic!("no {sym}({obj}) in {grounding:?}"));
        let t = g["typicality"].as_f64().unwrap();
        assert!(t > 0.0 && t <= 1.0, "{g}");
    }
    assert!(f0["rule"].as_str().unwrap().contains("near(X, Y)"));
    // The zone the third trigger needs is not in the calibration: warned once.
    let inbox: Vec<&Value> = ev
        .iter()
        .filter(|e| e["event"] == "warning" && e["message"].as_str().unwrap().contains("inbox"))
        .collect();
    assert_eq!(inbox.len(), 1, "{inbox:?}");
    // Watching writes nothing into the kb.
    assert_eq!(snapshot_tree(&s.kb), kb_before);
}

#[test]
fn readable_log_names_the_firing_and_its_grounding() {
    let s = setup(TRIGGERS);
    let o = watch(&s, &s.video, &["--out", s.dir.join("out").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.matches("FIRED place_next_to(").count(), 1, "{text}");
    assert!(text.contains("yellow(") && text.contains("typicality"), "{text}");
    assert!(text.lines().last().unwrap().starts_with("end: end of the stream"), "{text}");
    // Every settled scene saved whole as a scene JSON.
    let n = text.matches("settled #").count();
    for k in 1..=n {
        let p = s.dir.join(format!("out/snapshots/snapshot_{k:03}.json"));
        mimesis::scene::Scene::load(&p).unwrap();
    }
    assert!(String::from_utf8_lossy(&o.stderr).contains("inbox"));
}

#[test]
fn execute_runs_the_fired_task_and_a_failing_run_stops_the_watch() {
    // A free spot of seed 301's table, in the arm's reach.
    let s = setup(
        "task put_away(X) :- yellow(X), rectangle(X) => reach(X), grasp(X), transfer_absolute(X, 0.95, 0.6, 0).
         when yellow(X), rectangle(X), in_zone(X, dropzone) => put_away(X).\n",
    );
    let out = s.dir.join("out");
    let o =
        watch(&s, &s.video, &["--json", "--execute", "--no-video", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let ev = events(&o);
    let fired: Vec<&Value> = ev.iter().filter(|e| e["event"] == "fired").collect();
    assert_eq!(fired.len(), 1);
    let x = &fired[0]["execution"];
    assert_eq!(x["status"], "done", "{x}");
    assert_eq!(x["binding"]["X"], fired[0]["args"][0], "{x}");
    let dir = PathBuf::from(x["dir"].as_str().unwrap());
    let outcome: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("outcome.json")).unwrap()).unwrap();
    assert_eq!(outcome["goal_holds"], true);
    assert!(dir.join("trajectory.json").is_file());
    // The same on another arm (the flags of `imitate`): the UR5e's joints run it.
    let out3 = s.dir.join("out3");
    let o = watch(
        &s,
        &s.video,
        &["--json", "--execute", "--no-video", "--robot", "ur5e", "--out", out3.to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let ev = events(&o);
    let x = &ev.iter().find(|e| e["event"] == "fired").unwrap()["execution"];
    assert_eq!(x["status"], "done", "{x}");
    let dir = PathBuf::from(x["dir"].as_str().unwrap());
    let t: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trajectory.json")).unwrap())
            .unwrap();
    assert_eq!(t["joint_names"][0], "shoulder_pan_joint", "{}", t["joint_names"]);
    // The same, with the run's directory blocked by a file: the run fails, the watch stops
    // right there with exit 1 and an end event naming the task.
    let out2 = s.dir.join("out2");
    std::fs::create_dir_all(&out2).unwrap();
    std::fs::write(out2.join("fired_001_put_away"), "in the way").unwrap();
    let o = watch(
        &s,
        &s.video,
        &["--json", "--execute", "--no-video", "--out", out2.to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let ev = events(&o);
    let end = ev.last().unwrap();
    assert_eq!(end["reason"], "execution_failed", "{end}");
    assert!(end["message"].as_str().unwrap().contains("put_away("), "{end}");
    let fired = ev.iter().find(|e| e["event"] == "fired").unwrap();
    assert_eq!(fired["execution"]["status"], "error");
    assert!(end["frames"].as_u64().unwrap() < s.demo.frames() as u64);
}

#[test]
fn a_stalled_frames_directory_stops_with_a_message() {
    let s = setup(TRIGGERS);
    let frames = s.dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let mut cap = mimesis::media::VideoReader::open(&s.video).unwrap();
    let mut m = opencv::core::Mat::default();
    // The first 20 frames (the start rest): then the camera stops.
    for i in 0..20 {
        assert!(cap.read(&mut m).unwrap());
        let p = frames.join(format!("f{i:04}.png"));
        mimesis::media::write_image(&p, &m).unwrap();
    }
    let t0 = std::time::Instant::now();
    let o = watch(&s, &frames, &["--json", "--idle-timeout", "0.8"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(t0.elapsed().as_secs_f64() >= 0.8);
    let ev = events(&o);
    let end = ev.last().unwrap();
    assert_eq!(end["reason"], "idle_timeout");
    assert!(end["message"].as_str().unwrap().contains("--idle-timeout 0.8"), "{end}");
    assert_eq!(end["frames"], 20);
    assert!(ev.iter().any(|e| e["event"] == "settled" && e["file"] == "f0008.png"), "{ev:?}");
    assert!(ev.iter().all(|e| e["event"] != "fired"));
}

#[test]
fn bad_rules_and_inputs_exit_2_with_a_clear_message() {
    let s = setup(TRIGGERS);
    let run = |rules: Option<&str>, input: &Path, extra: &[&str]| {
        if let Some(r) = rules {
            std::fs::write(s.rules.join("triggers.rules"), r).unwrap();
        }
        let o = watch(&s, input, extra);
        (o.status.code(), String::from_utf8_lossy(&o.stderr).to_string(), o.stdout)
    };
    // A trigger that can never fire.
    let (code, err, out) = run(Some("when red(X), X != X => place_at(X).\n"), &s.video, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("never fire") && err.contains("triggers.rules"), "{err}");
    assert!(out.is_empty());
    // An unknown predicate in a trigger.
    let (code, err, _) = run(Some("when redd(X) => place_at(X).\n"), &s.video, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("redd"), "{err}");
    // No trigger at all.
    let (code, err, _) = run(Some("% nothing\n"), &s.video, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no trigger"), "{err}");
    std::fs::write(s.rules.join("triggers.rules"), TRIGGERS).unwrap();
    // A missing video, a corrupt one, an empty directory.
    let (code, err, _) = run(None, &s.dir.join("nope.avi"), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("nope.avi"), "{err}");
    let bad = s.dir.join("bad.avi");
    std::fs::write(&bad, vec![3u8; 4096]).unwrap();
    let (code, err, _) = run(None, &bad, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("bad.avi"), "{err}");
    let empty = s.dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (code, err, _) = run(None, &empty, &["--idle-timeout", "0.3"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no frame"), "{err}");
    // --execute needs --out.
    let (code, err, _) = run(None, &s.video, &["--execute"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--out"), "{err}");
    // The arm's flags choose the arm of --execute; an unknown arm is named.
    let (code, err, _) = run(None, &s.video, &["--robot", "ur5e"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--execute"), "{err}");
    let out = s.dir.join("o");
    let o = out.to_str().unwrap();
    let (code, err, _) = run(None, &s.video, &["--execute", "--out", o, "--robot", "kuka"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("kuka"), "{err}");
}

const SORT_TRIGGERS: &str = "
anchored blue/1, green/1 in color.
task tidy(X) :- object(X) => reach(X), grasp(X), transfer_absolute(X, 1.0, 0.65, 0).
when red(X), in_zone(X, red_bin) => tidy(X).
when blue(X), in_zone(X, blue_bin) => tidy(X).
when green(X), in_zone(X, green_bin) => tidy(X).
when yellow(X), in_zone(X, yellow_bin) => tidy(X).
";

/// The world's `sort_by_color` demos (zones in calibration.json): each object the teacher drops
/// into the bin of its colour fires its colour's trigger once, for that object, at the first
/// settled scene after it lies in the bin — no firing before, none for anything else.
#[test]
fn sorting_into_bins_fires_each_bin_trigger_once_when_the_object_lands() {
    let s = setup(SORT_TRIGGERS);
    let colours = ["red", "blue", "green", "yellow"];
    for seed in [402, 405] {
        let out = s.dir.join(format!("sort{seed}"));
        let demo = Demo::new("sort_by_color", seed, Difficulty::Normal).unwrap();
        mimesis::world::write_demo(&demo, &out, false).unwrap();
        let truth: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("truth.json")).unwrap())
                .unwrap();
        let calib = Calibration::load(&out.join("calibration.json")).unwrap();
        let o = bin()
            .args(["watch", "--json", "--rules"])
            .arg(&s.rules)
            .arg("--kb")
            .arg(&s.kb)
            .arg("--calib")
            .arg(out.join("calibration.json"))
            .arg(out.join("demo.avi"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let ev = events(&o);
        let fired: Vec<&Value> = ev.iter().filter(|e| e["event"] == "fired").collect();
        let steps = truth["steps"].as_array().unwrap();
        assert_eq!(fired.len(), steps.len(), "seed {seed}: {fired:?}");
        for st in steps {
            let zone_id = st["zone"].as_str().unwrap();
            let zone = calib.zones.iter().find(|z| z.id == zone_id).unwrap();
            let colour = zone_id.trim_end_matches("_bin");
            let trigger = colours.iter().position(|c| *c == colour).unwrap();
            let f: Vec<&&Value> = fired.iter().filter(|f| f["trigger"] == trigger).collect();
            assert_eq!(f.len(), 1, "seed {seed}, {zone_id}: {f:?}");
            let (f, id) = (f[0], st["object"].as_str().unwrap());
            // The frame the object first lies in its bin, in the world.
            let landed = (0..demo.frames())
                .find(|&k| {
                    demo.objects_at(k as f64)
                        .iter()
                        .any(|o| o.id == id && zone.contains(o.pose.x, o.pose.y))
                })
                .unwrap();
            let frame = f["frame"].as_u64().unwrap() as usize;
            assert!(frame >= landed, "seed {seed} {zone_id}: fired at {frame}, landed at {landed}");
            let first_after = ev
                .iter()
                .filter(|e| e["event"] == "settled")
                .map(|e| e["frame"].as_u64().unwrap() as usize)
                .find(|&k| k >= landed)
                .unwrap();
            assert_eq!(frame, first_after, "seed {seed} {zone_id}");
            // The fired object is the one the world moved there.
            let settled =
                ev.iter().find(|e| e["event"] == "settled" && e["frame"] == frame).unwrap();
            let arg = f["args"][0].as_str().unwrap();
            let p = settled["objects"].as_array().unwrap().iter().find(|o| o["id"] == arg).unwrap();
            let t = demo.objects_at(frame as f64).into_iter().find(|o| o.id == id).unwrap();
            let d = (p["pose"]["x"].as_f64().unwrap() - t.pose.x)
                .hypot(p["pose"]["y"].as_f64().unwrap() - t.pose.y);
            assert!(d < 0.03, "seed {seed} {zone_id}: {arg} is {d:.3} m from {id}");
            assert_eq!(f["grounding"][0]["symbol"], colour);
        }
    }
}
