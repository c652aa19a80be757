//! `mimesis world …` from the command line: files written, bad input refused with exit 2.

use std::process::Command;

fn mimesis(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mimesis")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn help_on_every_world_subcommand() {
    for sub in [
        &["world", "--help"][..],
        &["world", "demo", "--help"],
        &["world", "scene", "--help"],
        &["world", "motions", "--help"],
    ] {
        let (code, out, _) = mimesis(sub);
        assert_eq!(code, 0, "{sub:?}");
        assert!(out.contains("Usage"), "{sub:?}: {out}");
    }
}

#[test]
fn unknown_task_is_bad_input_listing_the_known_tasks() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    for args in [
        &["world", "demo", "--task", "juggle", "--seed", "1", "--out", out][..],
        &["world", "scene", "--seed", "1", "--objects", "3", "--task", "juggle", "--out", out],
    ] {
        let (code, _, err) = mimesis(args);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("juggle") && err.contains("place_next_to") && err.contains("place_at"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn too_many_objects_and_bad_seed_ranges_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let (code, _, err) = mimesis(&[
        "world",
        "scene",
        "--seed",
        "1",
        "--objects",
        "80",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("80") && err.contains("reach"), "{err}");
    let csv = dir.path().join("m.csv");
    for bad in ["5..2", "x..3", "1..", "-3"] {
        let (code, _, err) =
            mimesis(&["world", "motions", "--seeds", bad, "--out", csv.to_str().unwrap()]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("seed range"), "{err}");
    }
    assert!(!csv.exists());
}

#[test]
fn motions_writes_the_trajectory_csv() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sub/m.csv");
    let (code, _, err) =
        mimesis(&["world", "motions", "--seeds", "3..4", "--out", csv.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("label,demo,t,x,y,theta\n"));
    let demos: std::collections::BTreeSet<&str> =
        text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap()).collect();
    assert_eq!(demos.len(), 2 * 4 * mimesis::world::motions::REPS_PER_LABEL);
    assert!(demos.contains("t3_m0") && demos.contains("t4_m0"));
}

#[test]
fn scene_writes_its_three_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene");
    let (code, _, err) = mimesis(&[
        "world",
        "scene",
        "--seed",
        "5",
        "--objects",
        "4",
        "--task",
        "place_next_to",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let scene = mimesis::scene::Scene::load(&out.join("scene.json")).unwrap();
    assert_eq!(scene.objects.len(), 6, "4 objects plus the task's two");
    mimesis::scene::Calibration::load(&out.join("calibration.json")).unwrap();
    if cfg!(feature = "vision") {
        assert!(std::fs::metadata(out.join("scene.png")).unwrap().len() > 10_000);
    }
    let (code, _, err) =
        mimesis(&["check", "--physical", out.join("scene.json").to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[cfg(feature = "vision")]
#[test]
fn demo_writes_video_and_truth() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let (code, _, err) = mimesis(&[
        "world",
        "demo",
        "--task",
        "place_at",
        "--seed",
        "7",
        "--out",
        out.to_str().unwrap(),
        "--difficulty",
        "easy",
    ]);
    assert_eq!(code, 0, "{err}");
    for f in ["demo.avi", "calibration.json", "scene.json", "truth.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("truth.json")).unwrap()).unwrap();
    assert_eq!(truth["task"], "place_at");
    assert_eq!(truth["difficulty"], "easy");
    let (code, _, err) = mimesis(&[
        "world",
        "demo",
        "--task",
        "place_at",
        "--seed",
        "7",
        "--out",
        out.to_str().unwrap(),
        "--difficulty",
        "extreme",
    ]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn help_tells_of_steps_tasks_and_zones() {
    for sub in ["demo", "scene"] {
        let (code, out, _) = mimesis(&["world", sub, "--help"]);
        assert_eq!(code, 0);
        for word in ["--steps", "line_up", "sort_by_color", "red_bin", "zones"] {
            assert!(out.contains(word), "world {sub} --help lacks {word}: {out}");
        }
    }
}

#[test]
fn bad_step_counts_are_bad_input_naming_the_allowed_counts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let out = out.to_str().unwrap();
    for (task, steps, allowed) in [
        ("sort_by_color", "7", "2 to 4"),
        ("sort_by_color", "1", "2 to 4"),
        ("line_up", "3", "exactly 2"),
        ("place_at", "2", "exactly 1"),
    ] {
        for sub in ["demo", "scene"] {
            let (code, _, err) = mimesis(&[
                "world", sub, "--task", task, "--steps", steps, "--seed", "1", "--out", out,
            ]);
            assert_eq!(code, 2, "{sub} {task} {steps}: {err}");
            assert!(err.contains(task) && err.contains(steps) && err.contains(allowed), "{err}");
            assert!(!err.contains("panicked"), "{err}");
        }
    }
    assert!(!dir.path().join("d").exists(), "nothing written on bad input");
    // Not a number, and --steps without --task.
    let (code, _, err) = mimesis(&[
        "world", "demo", "--task", "line_up", "--steps", "two", "--seed", "1", "--out", out,
    ]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) =
        mimesis(&["world", "scene", "--objects", "3", "--steps", "2", "--seed", "1", "--out", out]);
    assert_eq!(code, 2, "{err}");
    // Without --task the object count is required.
    let (code, _, err) = mimesis(&["world", "scene", "--seed", "1", "--out", out]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--objects"), "{err}");
}

#[test]
fn task_scenes_have_the_roles_and_the_zones() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sort");
    let (code, _, err) = mimesis(&[
        "world",
        "scene",
        "--task",
        "sort_by_color",
        "--steps",
        "3",
        "--seed",
        "21",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let scene = mimesis::scene::Scene::load(&out.join("scene.json")).unwrap();
    let calib = mimesis::scene::Calibration::load(&out.join("calibration.json")).unwrap();
    assert_eq!(scene.zones, calib.zones);
    let ids: Vec<&str> = scene.zones.iter().map(|z| z.id.as_str()).collect();
    for z in ["red_bin", "blue_bin", "green_bin"] {
        assert!(ids.contains(&z), "{ids:?}");
    }
    // The same scene as the demo of that seed and step count starts from.
    let d = mimesis::world::Demo::new_with_steps(
        "sort_by_color",
        21,
        mimesis::world::Difficulty::Normal,
        3,
    )
    .unwrap();
    // (JSON keeps the numbers to within an ulp or so.)
    assert_eq!(scene.zones, d.scene().zones);
    assert_eq!(scene.objects.len(), d.scene().objects.len());
    for (a, b) in scene.objects.iter().zip(&d.scene().objects) {
        assert_eq!(a.id, b.id);
        assert!((a.pose.x - b.pose.x).abs() < 1e-12 && (a.pose.y - b.pose.y).abs() < 1e-12);
        assert!((a.shape.a - b.shape.a).abs() < 1e-12 && (a.color.h - b.color.h).abs() < 1e-9);
    }
    let (code, _, err) =
        mimesis(&["check", "--physical", out.join("scene.json").to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    // A line-up scene: its three roles, no zones; --objects sets the distractors.
    let out = dir.path().join("line");
    let (code, _, err) = mimesis(&[
        "world",
        "scene",
        "--task",
        "line_up",
        "--objects",
        "5",
        "--seed",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let scene = mimesis::scene::Scene::load(&out.join("scene.json")).unwrap();
    assert_eq!(scene.objects.len(), 8);
    assert!(scene.zones.is_empty());
}

#[cfg(feature = "vision")]
#[test]
fn multi_step_demo_writes_its_steps() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let (code, _, err) = mimesis(&[
        "world",
        "demo",
        "--task",
        "sort_by_color",
        "--steps",
        "2",
        "--seed",
        "8",
        "--difficulty",
        "easy",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("2 step(s)"), "{err}");
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("truth.json")).unwrap()).unwrap();
    assert_eq!(truth["task"], "sort_by_color");
    let steps = truth["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 2);
    assert_eq!(steps[0]["zone"], "red_bin");
    assert_eq!(steps[1]["zone"], "blue_bin");
    assert_eq!(steps[1]["from"], steps[0]["to"]);
    let calib = mimesis::scene::Calibration::load(&out.join("calibration.json")).unwrap();
    assert!(calib.zones.len() >= 2);
}

#[test]
fn demo_bag_writes_a_ros2_bag_instead_of_the_video() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let o = out.to_str().unwrap();
    let (code, _, err) = mimesis(&[
        "world", "demo", "--task", "place_at", "--seed", "2", "--out", o, "--bag", "jpeg",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.join("demo.avi").exists());
    for f in ["calibration.json", "scene.json", "truth.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let bag = mimesis::bag::Bag::open(&out.join("demo.mcap")).unwrap();
    let truth: mimesis::world::Truth =
        serde_json::from_str(&std::fs::read_to_string(out.join("truth.json")).unwrap()).unwrap();
    let t = bag.topic("/camera/image_raw/compressed").unwrap();
    assert_eq!(t.message_type, "sensor_msgs/msg/CompressedImage");
    assert_eq!(t.messages as usize, truth.frames);
    assert_eq!(bag.topics().len(), 1);
    // A bag is not a video codec.
    let (code, _, err) = mimesis(&[
        "world", "demo", "--task", "place_at", "--seed", "2", "--out", o, "--bag", "--codec",
        "mjpg",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--codec") && err.contains("--bag"), "{err}");
}

#[test]
fn a_bad_sleeve_colour_is_bad_input_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let out = out.to_str().unwrap();
    for (bad, says) in [("red", "H,S,V"), ("0,1.5,0.3", "saturation"), ("400,0.5,0.3", "hue")] {
        let (code, _, err) = mimesis(&[
            "world", "demo", "--task", "place_at", "--seed", "2", "--sleeve", bad, "--out", out,
        ]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("--sleeve") && err.contains(says), "{bad}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!dir.path().join("d").exists(), "nothing written on bad input");
}
