//! Issue 3's accuracy targets, over world demos of held-out seeds (the code was tuned on seeds
//! 1–5), scored against truth.json — which perception never reads (it reads demo.avi and
//! calibration.json only). Lossless demos are held to them at 95 %; demos as a camera writes
//! them (H.264 at CRF 23, MJPG at quality 90: chroma at half resolution, quantised) to the
//! same targets at 90 % (p90).
//!
//! CI-sized tests run 4 demos (seeds 201–204) per codec. Generating 20 demos (seeds
//! 101–120) takes minutes, so those tests are `#[ignore]`d:
//! `cargo test --release --test perception -- world:: --ignored --nocapture`.
//! `MIMESIS_DEMOS=DIR` keeps the generated demos in DIR (reused when present);
//! `MIMESIS_WORLD_BIN` runs that `mimesis` binary's `world demo` instead of the world's Rust API.
#![cfg(feature = "vision")]

use mimesis::world::{BagImages, Difficulty, VideoCodec};
use std::path::{Path, PathBuf};

/// How a demonstration is recorded: a video in a codec, or a ROS 2 bag of images.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Rec {
    Video(VideoCodec),
    Bag(BagImages),
}

impl From<VideoCodec> for Rec {
    fn from(c: VideoCodec) -> Rec {
        Rec::Video(c)
    }
}

impl Rec {
    fn name(self) -> String {
        match self {
            Rec::Video(c) => c.name().to_string(),
            Rec::Bag(BagImages::Raw) => "bag-raw".into(),
            Rec::Bag(BagImages::Jpeg) => "bag-jpeg".into(),
        }
    }
    /// The recording's file in a demo directory.
    pub(crate) fn file(self) -> &'static str {
        match self {
            Rec::Video(_) => "demo.avi",
            Rec::Bag(_) => "demo.mcap",
        }
    }
    fn lossless(self) -> bool {
        match self {
            Rec::Video(c) => c.lossless(),
            Rec::Bag(i) => i == BagImages::Raw,
        }
    }
}

pub(crate) fn demo(dir: &Path, seed: u64, hard: bool, rec: impl Into<Rec>) -> PathBuf {
    let rec = rec.into();
    let name = format!("{}{}{seed}", rec.name(), if hard { "h" } else { "n" });
    let out = dir.join(name);
    if out.join("truth.json").is_file() && out.join(rec.file()).is_file() {
        return out;
    }
    let task = if seed % 2 == 0 { "place_at" } else { "place_next_to" };
    let Ok(bin) = std::env::var("MIMESIS_WORLD_BIN") else {
        let difficulty = if hard { Difficulty::Hard } else { Difficulty::Normal };
        let d = mimesis::world::Demo::new(task, seed, difficulty).unwrap();
        match rec {
            Rec::Video(codec) => mimesis::world::write_demo_with(&d, &out, false, codec),
            Rec::Bag(images) => mimesis::world::write_demo_bag(&d, &out, false, images),
        }
        .unwrap();
        return out;
    };
    let mut cmd = std::process::Command::new(bin);
    cmd.args(["world", "demo", "--task", task, "--seed", &seed.to_string(), "--out"]).arg(&out);
    match rec {
        Rec::Video(codec) => cmd.args(["--codec", codec.name()]),
        Rec::Bag(BagImages::Raw) => cmd.args(["--bag", "raw"]),
        Rec::Bag(BagImages::Jpeg) => cmd.args(["--bag", "jpeg"]),
    };
    if hard {
        cmd.args(["--difficulty", "hard"]);
    }
    let st = cmd.output().expect("run mimesis world demo");
    assert!(st.status.success(), "world demo failed: {}", String::from_utf8_lossy(&st.stderr));
    out
}

pub(crate) fn score_seeds(
    seeds: impl Iterator<Item = u64>,
    hard: bool,
    rec: impl Into<Rec>,
) -> mimesis::world::score::Score {
    let rec = rec.into();
    let keep = std::env::var("MIMESIS_DEMOS").ok().map(PathBuf::from);
    let tmp = tempfile::tempdir().unwrap();
    let dir = keep.unwrap_or_else(|| tmp.path().to_path_buf());
    std::fs::create_dir_all(&dir).unwrap();
    let mut total = mimesis::world::score::Score::default();
    let mut fps = Vec::new();
    for seed in seeds {
        let d = demo(&dir, seed, hard, rec);
        let calib = mimesis::scene::Calibration::load(&d.join("calibration.json")).unwrap();
        let obs = mimesis::perception::observe(&d.join(rec.file()), &calib).unwrap();
        fps.push((obs.timing.frames_per_second, obs.timing.processing_frames_per_second));
        let truth: mimesis::world::Truth =
            serde_json::from_str(&std::fs::read_to_string(d.join("truth.json")).unwrap()).unwrap();
        total.add(&d.display().to_string(), &obs, &truth);
    }
    println!("{} ({}):\n{}", rec.name(), if hard { "hard" } else { "normal" }, total.report());
    for n in &total.notes {
        println!("  {n}");
    }
    let n = fps.len() as f64;
    println!(
        "frames/s: end to end {:.0}, perception alone {:.0} (means over {} demos)",
        fps.iter().map(|f| f.0).sum::<f64>() / n,
        fps.iter().map(|f| f.1).sum::<f64>() / n,
        fps.len()
    );
    total
}

/// The share of `n` cases that are not `bad`.
pub(crate) fn within(bad: usize, n: usize) -> f64 {
    1.0 - bad as f64 / n.max(1) as f64
}

/// Issue 3's targets for normal demos. "Within" targets are per object at each key-frame,
/// allowing `1 − share` of cases outside (5 % for lossless video, 10 % for lossy).
pub(crate) fn assert_targets(s: &mimesis::world::score::Score, share: f64) {
    // Reported: where m is beyond [1.5, 5] it barely changes the outline, and the outline
    // the fitted m alone gives (within 0.5 mm) is a stricter stand-in for "m within 10 %".
    let m_all = within(s.m_bad + s.outline_m_bad, s.m_n + s.outline_n);
    println!(
        "within: a {:.3}, b {:.3}, centre {:.3}, m {:.3}, m or its outline {:.3}, outline {:.3}, θ {:.3} (of {}/{}/{}/{}/{}/{}/{} cases)",
        within(s.a_bad, s.obj_found),
        within(s.b_bad, s.obj_found),
        within(s.centre_bad, s.obj_found),
        within(s.m_bad, s.m_n),
        m_all,
        within(s.outline_bad, s.outline_n),
        within(s.theta_bad, s.theta_n),
        s.obj_found,
        s.obj_found,
        s.obj_found,
        s.m_n,
        s.m_n + s.outline_n,
        s.outline_n,
        s.theta_n
    );
    assert!(s.hand_rmse() <= 0.003, "hand RMSE {:.2} mm", s.hand_rmse() * 1e3);
    assert!(s.theta_rmse() <= 3f64.to_radians(), "θ RMSE {:.2}°", s.theta_rmse().to_degrees());
    assert!(
        s.precision() >= 0.95 && s.recall() >= 0.95,
        "key-frames P {:.3} R {:.3}",
        s.precision(),
        s.recall()
    );
    assert!(s.found() >= 0.98, "objects found {:.3}", s.found());
    assert!(within(s.a_bad, s.obj_found) >= share, "a beyond 3 %: {}/{}", s.a_bad, s.obj_found);
    assert!(within(s.b_bad, s.obj_found) >= share, "b beyond 3 %: {}/{}", s.b_bad, s.obj_found);
    assert!(within(s.m_bad, s.m_n) >= share, "m beyond 10 %: {}/{}", s.m_bad, s.m_n);
    assert!(
        within(s.centre_bad, s.obj_found) >= share,
        "centre beyond 2 mm: {}/{}",
        s.centre_bad,
        s.obj_found
    );
    assert_eq!(s.phantoms, 0, "phantom objects");
    assert!(within(s.theta_bad, s.theta_n) >= share, "θ beyond 3°: {}/{}", s.theta_bad, s.theta_n);
}

/// The share of cases within target asked of lossless video.
pub(crate) const LOSSLESS: f64 = 0.95;
/// The share asked of video as cameras compress it (p90).
pub(crate) const CAMERA: f64 = 0.90;

pub(crate) fn held_out_four(rec: impl Into<Rec>, share: f64) {
    let codec = rec.into();
    // Seeds 201–204 were never used for tuning; 4 demos keep each test about a minute long.
    let s = score_seeds(201..=204, false, codec);
    assert!(s.obj_found > 0 && s.m_n > 0 && s.outline_n > 0, "nothing to score: {}", s.report());
    assert_targets(&s, share);
    if codec.lossless() {
        // Exact pixels give exact outlines too.
        assert!(
            within(s.outline_bad, s.outline_n) >= share,
            "outline beyond 0.5 mm: {}/{}",
            s.outline_bad,
            s.outline_n
        );
    }
}

#[test]
fn four_held_out_lossless_demos_meet_the_targets() {
    held_out_four(VideoCodec::Raw, LOSSLESS);
}

#[test]
fn four_held_out_h264_demos_meet_the_targets() {
    held_out_four(VideoCodec::H264, CAMERA);
}

#[test]
fn four_held_out_mjpg_demos_meet_the_targets() {
    held_out_four(VideoCodec::Mjpg, CAMERA);
}

#[test]
#[ignore = "generates 20 world demos (minutes); run with --ignored"]
fn held_out_demos_meet_the_targets() {
    let s = score_seeds(101..=120, false, VideoCodec::Raw);
    assert_targets(&s, LOSSLESS);
}

#[test]
#[ignore = "generates 20 world demos per codec (minutes); run with --ignored"]
fn held_out_camera_demos_meet_the_targets() {
    for codec in [VideoCodec::H264, VideoCodec::Mjpg] {
        let s = score_seeds(101..=120, false, codec);
        assert_targets(&s, CAMERA);
    }
}

#[test]
#[ignore = "generates 10 hard world demos per codec (minutes); run with --ignored"]
fn hard_demos_are_reported() {
    // The hard figures are reported (see the printout), not held to the normal targets; what
    // must hold is that perception copes: no error, most key-frames and objects found.
    for codec in [VideoCodec::Raw, VideoCodec::H264] {
        let s = score_seeds(101..=110, true, codec);
        assert!(s.recall() >= 0.8, "key-frame recall {:.3}", s.recall());
        assert!(s.found() >= 0.8, "objects found {:.3}", s.found());
    }
}
