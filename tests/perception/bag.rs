//! Observing a demonstration recorded as a ROS 2 bag (`mimesis world demo --bag`): a raw
//! bag (sensor_msgs/msg/Image, bgr8) gives exactly the observation of the lossless video of
//! the same demo, and a JPEG bag (sensor_msgs/msg/CompressedImage, as cameras record) meets
//! the perception targets asked of camera video (p90); bad bags are exit 2 naming the file
//! and what is wrong. The 20-seed figures are `#[ignore]`d:
//! `cargo test --release --test perception -- bag:: --ignored --nocapture`.
#![cfg(feature = "vision")]

use std::process::Command;

use mimesis::world::{BagImages, VideoCodec};

use crate::world::{assert_targets, demo, score_seeds, within, Rec, CAMERA, LOSSLESS};

#[test]
fn a_raw_bag_observes_exactly_as_the_lossless_video() {
    let tmp = tempfile::tempdir().unwrap();
    for seed in [201, 202] {
        let v = demo(tmp.path(), seed, false, VideoCodec::Raw);
        let b = demo(tmp.path(), seed, false, Rec::Bag(BagImages::Raw));
        let calib = mimesis::scene::Calibration::load(&v.join("calibration.json")).unwrap();
        let from_video = mimesis::perception::observe(&v.join("demo.avi"), &calib).unwrap();
        let from_bag = mimesis::perception::observe(&b.join("demo.mcap"), &calib).unwrap();
        assert_eq!(from_bag.frames, from_video.frames, "seed {seed}");
        assert!((from_bag.fps - 30.0).abs() < 1e-6, "the bag's stamps give 30 fps");
        assert_eq!(from_bag.hand, from_video.hand, "seed {seed}");
        assert_eq!(from_bag.keyframes, from_video.keyframes, "seed {seed}");
        assert_eq!(from_bag.objects_at_keyframes, from_video.objects_at_keyframes, "seed {seed}");
        assert_eq!(from_bag.warnings, from_video.warnings, "seed {seed}");
    }
}

#[test]
fn four_held_out_jpeg_bag_demos_meet_the_camera_targets() {
    // Per-frame JPEG through OpenCV (libjpeg, quality 90, 4:2:0), its chroma interpolated by
    // libjpeg's decoder: objects are read with the chroma samples repeated, as FFmpeg decodes
    // MJPG video (docs/perception.md); before, the short half-axis b was within 3 % in 84 %.
    let s = score_seeds(201..=204, false, Rec::Bag(BagImages::Jpeg));
    assert!(s.hand_rmse() <= 0.003, "hand RMSE {:.2} mm", s.hand_rmse() * 1e3);
    assert!(s.theta_rmse() <= 3f64.to_radians(), "θ RMSE {:.2}°", s.theta_rmse().to_degrees());
    assert!(s.precision() >= 0.95 && s.recall() >= 0.95, "key-frames");
    assert!(s.found() >= 0.98 && s.phantoms == 0, "objects found {:.3}", s.found());
    for (what, bad, n) in [
        ("a", s.a_bad, s.obj_found),
        ("b", s.b_bad, s.obj_found),
        ("m", s.m_bad, s.m_n),
        ("centre", s.centre_bad, s.obj_found),
        ("θ", s.theta_bad, s.theta_n),
    ] {
        assert!(within(bad, n) >= CAMERA, "{what} outside target: {bad}/{n}");
    }
}

#[test]
#[ignore = "generates 20 world demos per kind of bag (minutes); run with --ignored"]
fn held_out_bag_demos_meet_the_targets() {
    let s = score_seeds(101..=120, false, Rec::Bag(BagImages::Raw));
    assert_targets(&s, LOSSLESS);
    let s = score_seeds(101..=120, false, Rec::Bag(BagImages::Jpeg));
    assert_targets(&s, CAMERA);
}

fn observe(args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_mimesis")).arg("observe").args(args).output().unwrap();
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn bad_bags_are_exit_2_naming_the_file_and_the_element() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("d");
    let demo =
        mimesis::world::Demo::new("place_at", 2, mimesis::world::Difficulty::Normal).unwrap();
    let files = mimesis::world::write_demo_bag(&demo, &d, false, BagImages::Jpeg).unwrap();
    let bag = files.video.display().to_string();
    let calib = files.calibration.display().to_string();

    let (code, err) =
        observe(&[&bag, "--calib", &calib, "--topic", "/camera/image_raw", "--quiet"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("demo.mcap") && err.contains("no topic /camera/image_raw"), "{err}");
    assert!(
        err.contains("/camera/image_raw/compressed (sensor_msgs/msg/CompressedImage)"),
        "{err}"
    );

    // A bag whose camera topic carries joint states.
    let wrong = tmp.path().join("wrong.mcap");
    let mut w = mimesis::bag::BagWriter::create(&wrong).unwrap();
    let t = w
        .add_topic::<mimesis::bag::msgs::JointState>("/camera/image_raw", Default::default())
        .unwrap();
    w.write(&t, 0, &Default::default()).unwrap();
    w.finish().unwrap();
    let (code, err) = observe(&[&wrong.display().to_string(), "--calib", &calib, "--quiet"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("wrong.mcap") && err.contains("carries sensor_msgs/msg/JointState"),
        "{err}"
    );

    let bytes = std::fs::read(&files.video).unwrap();
    let cut = tmp.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let (code, err) = observe(&[&cut.display().to_string(), "--calib", &calib, "--quiet"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cut.mcap") && err.contains("truncated bag"), "{err}");

    let (code, err) = observe(&[&calib, "--calib", &calib, "--topic", "/camera/image_raw"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a ROS 2 bag"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn learn_reads_a_demo_directory_holding_a_bag() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("demo");
    let demo =
        mimesis::world::Demo::new("place_next_to", 3, mimesis::world::Difficulty::Normal).unwrap();
    mimesis::world::write_demo_bag(&demo, &d, false, BagImages::Jpeg).unwrap();
    // As rosbag2 names its files.
    std::fs::rename(d.join("demo.mcap"), d.join("recording_0.mcap")).unwrap();
    let kb = crate::support::fresh_kb();
    let o = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(["learn"])
        .arg(&d)
        .args(["--name", "put_near", "--json", "--kb"])
        .arg(kb.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}\n{out}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["steps"].as_array().unwrap().len(), 1);
    assert_eq!(v["steps"][0]["placement"], "relative", "{out}");
}

/// Bags written by other tools (`tests/data/bags/SOURCES.md`: the `mcap` Python package's
/// writer with zstd and lz4 chunks, the messages serialized by `rosbags`): `mimesis observe
/// --topic` reads the camera topic of each, the two give the same observation, and the hand
/// is where the world put it (the truth of those frames) within the camera targets (3 mm, 3°).
#[test]
fn observe_reads_compressed_bags_written_by_outside_tools() {
    let dir = crate::support::root().join("tests/data/bags");
    let calib = dir.join("outside.calibration.json").display().to_string();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("outside.truth.json")).unwrap())
            .unwrap();
    let mut seen = Vec::new();
    for name in ["zstd", "lz4"] {
        let bag = dir.join(format!("outside_{name}.mcap")).display().to_string();
        let o = Command::new(env!("CARGO_BIN_EXE_mimesis"))
            .args(["observe", &bag, "--topic", "/camera/image_raw/compressed", "--calib", &calib])
            .args(["--json", "--quiet"])
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let mut v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["frames"], 3, "{name}");
        assert!((v["fps"].as_f64().unwrap() - 30.0).abs() < 1e-6, "{name}");
        for (h, t) in v["hand"].as_array().unwrap().iter().zip(truth["hand"].as_array().unwrap()) {
            assert_eq!(h["visible"], true, "{name}");
            let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
            let d = (f(h, "x") - f(t, "x")).hypot(f(h, "y") - f(t, "y"));
            let dt = mimesis::geom::wrap_angle(f(h, "theta") - f(t, "theta")).abs();
            assert!(d <= 0.003 && dt <= 3f64.to_radians(), "{name}: {h} vs {t}");
        }
        v.as_object_mut().unwrap().remove("timing");
        seen.push(v);
    }
    assert_eq!(seen[0], seen[1], "the zstd and the lz4 bag are observed alike");
}
