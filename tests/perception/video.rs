//! Perception end to end on synthetic videos written here (FFV1, OpenCV) — the model hand
//! moving over a table with objects — and on bad input: missing and corrupt videos, a video
//! with no hand, calibrations that cannot give a homography.
#![cfg(feature = "vision")]

use mimesis::geom::{wrap_angle, Superellipse};
use mimesis::perception::calibrate::view_from_calibration;
use mimesis::perception::hand::HandTracker;
use mimesis::perception::hand_model::HandModel;
use mimesis::perception::synth::{oblique_camera, Canvas, MARKERS};
use mimesis::perception::{observe, PerceptionError};
use mimesis::scene::Calibration;
use opencv::core::Mat;

fn calibration() -> Calibration {
    let h = oblique_camera();
    Calibration {
        version: 1,
        image_points: MARKERS.iter().map(|m| h.apply(*m).unwrap()).collect(),
        table_points: MARKERS.to_vec(),
        image_size: [640, 480],
        zones: Vec::new(),
    }
}

const OBJECTS: [(Superellipse, (f64, f64, f64)); 2] = [
    (Superellipse { a: 0.045, b: 0.03, m: 4.0, x: 0.35, y: 0.3, theta: 0.5 }, (55.0, 0.85, 0.9)),
    (Superellipse { a: 0.035, b: 0.035, m: 2.0, x: 0.85, y: 0.3, theta: 0.0 }, (0.0, 0.85, 0.8)),
];

fn frame(hand: Option<(f64, f64, f64)>) -> Mat {
    let mut c = Canvas::new(640, 480, [30.0, 30.0, 35.0], oblique_camera()).unwrap();
    c.table(&MARKERS).unwrap();
    for (s, col) in &OBJECTS {
        c.object(s, *col).unwrap();
    }
    if let Some((x, y, t)) = hand {
        c.hand(&HandModel::standard(), x, y, t, [0.6, 1.25]).unwrap();
    }
    c.finish().unwrap()
}

#[test]
fn tracks_the_model_hand_in_the_table_frame() {
    let view = view_from_calibration(&calibration()).unwrap();
    let mut tracker = HandTracker::new(view).unwrap();
    let (mut sq, mut sth, mut n) = (0.0, 0.0, 0);
    for k in 0..12 {
        let t = k as f64 / 11.0;
        let (x, y, th) = (0.3 + 0.5 * t, 0.62 - 0.15 * (t * 3.0).sin(), -1.9 + 0.6 * t);
        let v = tracker.track(&frame(Some((x, y, th)))).unwrap().expect("hand seen");
        let e = v.estimate;
        sq += (e.x - x).powi(2) + (e.y - y).powi(2);
        sth += wrap_angle(e.theta - th).powi(2);
        n += 1;
    }
    let (rmse, th_rmse) = ((sq / n as f64).sqrt(), (sth / n as f64).sqrt());
    assert!(rmse < 0.002, "position RMSE {:.2} mm", rmse * 1e3);
    assert!(th_rmse < 2f64.to_radians(), "θ RMSE {:.2}°", th_rmse.to_degrees());
    // No hand: nothing.
    assert!(tracker.track(&frame(None)).unwrap().is_none());
}

fn write_video(path: &std::path::Path, frames: &[Mat]) {
    let mut w = mimesis::media::VideoWriter::create(path, *b"FFV1", 30.0, [640, 480]).unwrap();
    for f in frames {
        w.write(f).unwrap();
    }
    w.finish().unwrap();
}

/// Rest at A (frames 0–19), minimum-jerk move to B (20–49), rest at B (50–74).
fn demo_frames() -> (Vec<Mat>, Vec<usize>) {
    let (a, b) = ((0.45, 0.62, -1.7), (0.65, 0.5, -1.4));
    let mut frames = Vec::new();
    let still_a = frame(Some(a));
    let still_b = frame(Some(b));
    for _ in 0..20 {
        frames.push(still_a.clone());
    }
    for i in 1..=30 {
        let s = mimesis::motion::min_jerk(i as f64 / 30.0);
        frames.push(frame(Some((
            a.0 + s * (b.0 - a.0),
            a.1 + s * (b.1 - a.1),
            a.2 + s * (b.2 - a.2),
        ))));
    }
    for _ in 0..25 {
        frames.push(still_b.clone());
    }
    (frames, vec![9, 62])
}

#[test]
fn observes_a_synthetic_demo() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("demo.avi");
    let (frames, truth) = demo_frames();
    write_video(&path, &frames);
    let mut calib = calibration();
    let bin =
        mimesis::scene::Zone { id: "red_bin".into(), x: 0.9, y: 0.2, w: 0.16, h: 0.16, theta: 0.1 };
    calib.zones.push(bin.clone());
    let obs = observe(&path, &calib).unwrap();
    assert_eq!(obs.zones, [bin], "the calibration's zones are carried");
    assert_eq!(obs.frames, frames.len());
    assert_eq!(obs.keyframes.len(), truth.len(), "{:?}", obs.keyframes);
    for (k, t) in obs.keyframes.iter().zip(&truth) {
        assert!(k.abs_diff(*t) <= 3, "{:?} vs {truth:?}", obs.keyframes);
    }
    assert_eq!(obs.motions.len(), 1);
    assert!(obs.motions[0].primitive.is_none());
    for kf in &obs.objects_at_keyframes {
        assert_eq!(kf.objects.len(), 2, "{kf:?}");
        let ids: Vec<&str> = kf.objects.iter().map(|o| o.id.as_str()).collect();
        assert_eq!(ids, ["ps1", "ps2"]);
    }
    let json = obs.to_json_pretty();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in [
        "version",
        "fps",
        "frames",
        "hand",
        "keyframes",
        "objects_at_keyframes",
        "motions",
        "timing",
        "warnings",
        "zones",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["zones"][0]["id"], "red_bin");
    let back: mimesis::perception::Observation = serde_json::from_str(&json).unwrap();
    assert_eq!(back.zones, obs.zones);
    assert!(v["timing"]["frames_per_second"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_video_without_hand_is_a_warning_not_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.avi");
    let f = frame(None);
    write_video(&path, &vec![f; 15]);
    let obs = observe(&path, &calibration()).unwrap();
    assert!(obs.warnings.iter().any(|w| w.contains("no hand")), "{:?}", obs.warnings);
    // No zones in the calibration: no `zones` key (docs/formats.md's observation unchanged).
    let v: serde_json::Value = serde_json::from_str(&obs.to_json_pretty()).unwrap();
    assert!(v.get("zones").is_none());
    assert_eq!(obs.objects_at_keyframes.len(), 1);
    assert_eq!(obs.objects_at_keyframes[0].objects.len(), 2);
}

#[test]
fn bad_videos_and_calibrations_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.avi");
    let e = observe(&missing, &calibration()).unwrap_err();
    assert!(
        matches!(e, PerceptionError::Video { .. }) && e.to_string().contains("nope.avi"),
        "{e}"
    );
    let corrupt = dir.path().join("corrupt.avi");
    std::fs::write(&corrupt, b"RIFF\x00\x00\x00\x00AVI garbage garbage garbage").unwrap();
    let e = observe(&corrupt, &calibration()).unwrap_err();
    assert!(matches!(e, PerceptionError::Video { .. }), "{e}");
    // A good video, bad calibrations.
    let good = dir.path().join("good.avi");
    write_video(&good, &vec![frame(None); 3]);
    let mut few = calibration();
    few.image_points.truncate(3);
    few.table_points.truncate(3);
    assert!(matches!(observe(&good, &few).unwrap_err(), PerceptionError::Calibration(_)));
    let mut collinear = calibration();
    collinear.table_points =
        vec![[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.3, 0.0], [0.4, 0.0], [0.5, 0.0]];
    assert!(matches!(observe(&good, &collinear).unwrap_err(), PerceptionError::Calibration(_)));
    let mut wrong_size = calibration();
    wrong_size.image_size = [320, 240];
    assert!(matches!(
        observe(&good, &wrong_size).unwrap_err(),
        PerceptionError::SizeMismatch { .. }
    ));
}

#[test]
fn a_truncated_video_and_an_image_renamed_avi_are_refused_as_such() {
    // Found in review: observe read the first 40 frames of a cut file without a warning, and a PNG
    // renamed .avi as a one-frame video; learn then failed with "cannot" (exit 1).
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.avi");
    let (frames, _) = demo_frames();
    write_video(&whole, &frames);
    let bytes = std::fs::read(&whole).unwrap();
    let cut = dir.path().join("cut.avi");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 5]).unwrap();
    match observe(&cut, &calibration()) {
        Err(PerceptionError::Truncated { decoded, stated, .. }) => {
            assert_eq!(stated, frames.len() as u64);
            assert!(decoded < stated, "{decoded} of {stated}");
        }
        other => panic!("a cut video: {other:?}"),
    }
    // The whole file is no truncated one.
    observe(&whole, &calibration()).unwrap();
    let png = dir.path().join("frame.png");
    mimesis::media::write_image(&png, &frames[0]).unwrap();
    let renamed = dir.path().join("renamed.avi");
    std::fs::rename(&png, &renamed).unwrap();
    match observe(&renamed, &calibration()) {
        Err(e @ PerceptionError::NotAVideo { .. }) => {
            assert!(e.to_string().contains("not a video but a PNG image"), "{e}")
        }
        other => panic!("a PNG renamed .avi: {other:?}"),
    }
}
