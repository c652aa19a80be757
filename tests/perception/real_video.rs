//! A real camera's video of a bare-armed hand (`tests/data/videos/`, origins in its
//! SOURCES.md): `observe` reads each to the end, and the hand it tracks lies within the
//! truth's tolerance (50 px) of where a person marked it in at least the share measured, less
//! a margin (figures and what fails in docs/perception.md, "A real camera's video of a
//! bare-armed hand"). `box.mp4` is the tuning video, `cup.mp4` held out.
#![cfg(feature = "vision")]

use std::path::PathBuf;

use mimesis::perception::calibrate::view_from_calibration;
use mimesis::scene::Calibration;
use serde::Deserialize;

use crate::support;

fn videos() -> PathBuf {
    support::root().join("tests/data/videos")
}

/// A video's hand-marked truth (`<stem>.truth.json`).
#[derive(Debug, Deserialize)]
struct Truth {
    video: String,
    held_out: bool,
    tolerance_px: f64,
    marks: Vec<Mark>,
}

/// The hand's centre at one frame, pixels; `None` where no hand is visible.
#[derive(Debug, Deserialize)]
struct Mark {
    frame: usize,
    hand_px: Option<[f64; 2]>,
}

/// How many marked hands the observation's track lies within the tolerance of, of how many.
fn score(stem: &str) -> (usize, usize, bool) {
    let dir = videos();
    let truth: Truth = serde_json::from_str(
        &std::fs::read_to_string(dir.join(format!("{stem}.truth.json"))).unwrap(),
    )
    .unwrap();
    let calib = Calibration::load(&dir.join("videos.calibration.json")).unwrap();
    let obs = mimesis::perception::observe(&dir.join(&truth.video), &calib).unwrap();
    // No markers in a real room: said, and no error.
    assert!(obs.warnings.iter().any(|w| w.contains("calibration markers")), "{:?}", obs.warnings);
    let view = view_from_calibration(&calib).unwrap();
    let (mut within, mut marked) = (0, 0);
    for m in &truth.marks {
        let Some(p) = m.hand_px else { continue };
        marked += 1;
        let h = &obs.hand[m.frame];
        let q = view.to_image([h.x, h.y]).unwrap();
        let d = (q[0] - p[0]).hypot(q[1] - p[1]);
        println!(
            "{stem} {:4}: marked ({:.0}, {:.0}), tracked ({:.0}, {:.0}): {d:.0} px",
            m.frame, p[0], p[1], q[0], q[1]
        );
        within += usize::from(d <= truth.tolerance_px);
    }
    println!("{stem}: {within} of {marked} within {} px", truth.tolerance_px);
    (within, marked, truth.held_out)
}

#[test]
fn the_videos_are_small_enough_to_commit() {
    let size: u64 = ["box.mp4", "cup.mp4"]
        .iter()
        .map(|f| std::fs::metadata(videos().join(f)).unwrap().len())
        .sum();
    assert!(size < 3_000_000, "{size} bytes");
}

#[test]
fn the_tuning_video_s_hand_is_tracked() {
    // Measured 20 of 31 on 18 December 2026 (3 of 31 before the bare-arm tracker).
    let (within, marked, held_out) = score("box");
    assert!(!held_out);
    assert_eq!(marked, 31);
    assert!(within >= 17, "{within} of {marked}");
}

#[test]
fn the_held_out_video_s_hand_is_scored() {
    // Measured 1 of 15 on 18 December 2026, scored once (the same before the bare-arm
    // tracker): the floor is the measured share, so that it can only stay or rise.
    let (within, marked, held_out) = score("cup");
    assert!(held_out);
    assert_eq!(marked, 15);
    assert!(within >= 1, "{within} of {marked}");
}
