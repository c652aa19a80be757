//! The perception-streaming half of `mimesis watch` on real rendered demos: settled scenes
//! from a video and from a frames directory fed live, identities across them, the idle
//! timeout, the end of the stream, and bad inputs.
#![cfg(feature = "vision")]

use std::path::{Path, PathBuf};
use std::time::Duration;

use mimesis::scene::{Calibration, SceneObject};
use mimesis::watch::source::Source;
use mimesis::watch::{watch, EndReason, Event, HandState, Snapshot, WatchError, WatchOptions};
use mimesis::world::{Demo, Difficulty};

/// A `place_next_to` demo of `seed` (kept in `MIMESIS_DEMOS` when set).
fn demo(dir: &Path, seed: u64) -> (PathBuf, Demo) {
    demo_at(dir, seed, Difficulty::Normal)
}

fn demo_at(dir: &Path, seed: u64, difficulty: Difficulty) -> (PathBuf, Demo) {
    let out = dir.join(format!("{difficulty:?}{seed}"));
    let d = Demo::new("place_next_to", seed, difficulty).unwrap();
    if !(out.join("demo.avi").is_file() && out.join("truth.json").is_file()) {
        mimesis::world::write_demo(&d, &out, false).unwrap();
    }
    (out, d)
}

fn demos_dir(tmp: &tempfile::TempDir) -> PathBuf {
    let d = std::env::var("MIMESIS_DEMOS").map(PathBuf::from).unwrap_or(tmp.path().to_path_buf());
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(input: &Path, calib: &Calibration, opts: &WatchOptions) -> (Vec<Snapshot>, Vec<Event>) {
    let mut src = Source::open(input, opts.idle_timeout).unwrap();
    let mut snaps: Vec<Snapshot> = Vec::new();
    let mut events = Vec::new();
    watch(&mut src, calib, opts, &mut snaps, &mut |e| events.push(e.clone())).unwrap();
    (snaps, events)
}

/// The perceived object nearest to a truth object's position, within 3 cm.
fn perceived<'a>(snap: &'a Snapshot, truth: &SceneObject) -> Option<&'a SceneObject> {
    snap.scene
        .objects
        .iter()
        .map(|o| ((o.pose.x - truth.pose.x).hypot(o.pose.y - truth.pose.y), o))
        .filter(|(d, _)| *d < 0.03)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, o)| o)
}

fn near(a: &SceneObject, b: &SceneObject) -> bool {
    a.superellipse().gap(&b.superellipse()) < 0.05
}

/// Checks the snapshots of a demo against the world's truth: every snapshot in a rest of the
/// hand, every object found where the world has it, the moved object under one id, and
/// `near(Obj, Ref)` (what a trigger would test) as in the world's scene at that frame: false
/// before the release, true after.
fn check_against_truth(snaps: &[Snapshot], d: &Demo, stride: usize) {
    assert!(snaps.len() >= 2, "{} settled scenes", snaps.len());
    let kf = d.keyframes();
    let release = kf[2];
    let mut moved_ids = Vec::new();
    let mut nears = Vec::new();
    for s in snaps {
        let f = (s.frame * stride) as f64;
        let truth = d.objects_at(f);
        let hand = d.hand_at(f);
        let prev = d.hand_at(f - stride as f64);
        assert!(
            (hand.x - prev.x).hypot(hand.y - prev.y) < 0.004,
            "snapshot at frame {} while the hand moves",
            s.frame
        );
        let obj = truth.iter().find(|o| o.id == "o1").unwrap();
        let rf = truth.iter().find(|o| o.id == "o2").unwrap();
        let (Some(po), Some(pr)) = (perceived(s, obj), perceived(s, rf)) else {
            panic!("frame {}: roles not perceived: {:?}", s.frame, s.scene.objects);
        };
        moved_ids.push(po.id.clone());
        // The event: the world's own scene has Obj near Ref from the release on.
        let after = near(obj, rf);
        nears.push(after);
        assert_eq!(near(po, pr), after, "frame {} (release at {release})", s.frame);
        if matches!(s.hand, HandState::OutOfView)
            || !s.warnings.iter().any(|w| w.contains("hidden"))
        {
            assert_eq!(s.scene.objects.len(), truth.len(), "frame {}: {:?}", s.frame, s.warnings);
        }
    }
    assert!(nears.contains(&true) && nears.contains(&false), "{nears:?}");
    moved_ids.dedup();
    assert_eq!(moved_ids.len(), 1, "the moved object changed id: {moved_ids:?}");
    // The first settled scene is the start rest, the last one after the release.
    assert!(snaps[0].frame * stride < kf[1]);
    assert!(snaps.last().unwrap().frame * stride >= release);
}

/// At `--difficulty hard` (shadows, motion blur, lighting drift, JPEG), held-out seeds (slow:
/// `--ignored`): what a `near` trigger needs — no settled scene with the yellow and the red
/// rectangle perceived near each other before the world has them near (no early firing); and
/// how often the last settled scene has them near (the firing happens) and both roles are
/// perceived where the world has them.
#[test]
#[ignore]
fn settled_scenes_of_hard_videos_never_fire_early() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = demos_dir(&tmp);
    let (mut total, mut found, mut ends_near, mut skipped) = (0, 0, 0, 0);
    for seed in 311..=320 {
        let (out, d) = demo_at(&dir, seed, Difficulty::Hard);
        let calib = Calibration::load(&out.join("calibration.json")).unwrap();
        let (snaps, _) = run(&out.join("demo.avi"), &calib, &WatchOptions::default());
        // The roles' ids, from the first settled scene (the start rest, hand far away).
        let t0 = d.objects_at(snaps[0].frame as f64);
        let id_of = |id: &str| {
            let o = t0.iter().find(|o| o.id == id).unwrap();
            perceived(&snaps[0], o).map(|p| p.id.clone())
        };
        let (Some(yid), Some(rid)) = (id_of("o1"), id_of("o2")) else {
            eprintln!("seed {seed}: a role is not perceived in the first settled scene: skipped");
            skipped += 1;
            continue;
        };
        let mut last_near = false;
        for s in &snaps {
            let truth = d.objects_at(s.frame as f64);
            let obj = truth.iter().find(|o| o.id == "o1").unwrap();
            let rf = truth.iter().find(|o| o.id == "o2").unwrap();
            total += 1;
            if perceived(s, obj).is_some_and(|o| o.id == yid)
                && perceived(s, rf).is_some_and(|o| o.id == rid)
            {
                found += 1;
            }
            let (y, r) = (s.scene.object(&yid), s.scene.object(&rid));
            let perceived_near = matches!((y, r), (Some(y), Some(r)) if near(y, r));
            assert!(
                !perceived_near || near(obj, rf),
                "seed {seed} frame {}: near too early",
                s.frame
            );
            last_near = perceived_near;
        }
        ends_near += last_near as usize;
    }
    eprintln!(
        "hard: {found} of {total} settled scenes perceive both roles where the world has them; \
         {ends_near} of {} demos end with them perceived near ({skipped} skipped)",
        10 - skipped
    );
    // Touching objects may merge into one blob in hard frames (perception's limit): most end near.
    assert!(skipped <= 2 && ends_near + 3 >= 10 - skipped, "{ends_near} of {}", 10 - skipped);
}

#[test]
fn settled_scenes_of_a_video_follow_the_demo() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = demos_dir(&tmp);
    for seed in [301, 302] {
        let (out, d) = demo(&dir, seed);
        let calib = Calibration::load(&out.join("calibration.json")).unwrap();
        let (snaps, events) = run(&out.join("demo.avi"), &calib, &WatchOptions::default());
        check_against_truth(&snaps, &d, 1);
        let Some(Event::End(end)) = events.last() else { panic!("no end event") };
        assert_eq!(end.reason, EndReason::EndOfStream);
        assert_eq!(end.frames, d.frames());
        assert_eq!(end.snapshots, snaps.len());
    }
}

/// Copies every `stride`-th frame of `video` into `dir` as PNG, the way a camera process
/// would (a temporary name, then renamed into place), `pause` apart.
fn feed_frames(video: &Path, dir: &Path, stride: usize, pause: Duration) -> usize {
    use opencv::prelude::*;
    let mut cap = mimesis::media::VideoReader::open(video).unwrap();
    let mut m = opencv::core::Mat::default();
    let (mut i, mut n) = (0, 0);
    while cap.read(&mut m).unwrap() && !m.empty() {
        if i % stride == 0 {
            let tmp = dir.join(format!(".frame_{i:06}.part.png"));
            mimesis::media::write_image(&tmp, &m).unwrap();
            // A name starting with `.` is never read: the frame appears whole.
            std::fs::rename(&tmp, dir.join(format!("frame_{i:06}.png"))).unwrap();
            n += 1;
            std::thread::sleep(pause);
        }
        i += 1;
    }
    n
}

#[test]
fn a_frames_directory_fed_live_settles_like_the_video_and_stops_when_idle() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = demos_dir(&tmp);
    let (out, d) = demo(&dir, 303);
    let calib = Calibration::load(&out.join("calibration.json")).unwrap();
    let frames = tmp.path().join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    // A frame that does not decode, written first: skipped with a warning.
    std::fs::write(frames.join("frame_000000.broken.png"), b"not a png").unwrap();
    let video = out.join("demo.avi");
    let f2 = frames.clone();
    let feeder = std::thread::spawn(move || feed_frames(&video, &f2, 2, Duration::from_millis(15)));
    let opts = WatchOptions { fps: Some(15.0), idle_timeout: 1.5, ..Default::default() };
    let t0 = std::time::Instant::now();
    let (snaps, events) = run(&frames, &calib, &opts);
    let fed = feeder.join().unwrap();
    check_against_truth(&snaps, &d, 2);
    let Some(Event::End(end)) = events.last() else { panic!("no end event") };
    assert_eq!(end.reason, EndReason::IdleTimeout, "{}", end.message);
    assert_eq!(end.frames, fed, "every frame fed was read");
    assert!(t0.elapsed() >= Duration::from_millis(1500));
    assert!(events.iter().any(|e| matches!(e, Event::Warning(w) if w.message.contains("frame_000000.broken.png") && w.message.contains("skipped"))));
    // The frame files of the snapshots are named.
    assert!(snaps.iter().all(|s| s.file.as_deref().is_some_and(|f| f.starts_with("frame_"))));
}

#[test]
fn bad_inputs_are_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = demos_dir(&tmp);
    let (out, _) = demo(&dir, 301);
    let calib = Calibration::load(&out.join("calibration.json")).unwrap();
    let opts = WatchOptions { idle_timeout: 0.3, ..Default::default() };
    // Missing.
    let e = Source::open(&tmp.path().join("nope.avi"), 0.3).err().unwrap();
    assert!(matches!(e, WatchError::Input { .. }) && e.to_string().contains("nope.avi"), "{e}");
    // Corrupt video: refused at open or when no frame decodes.
    let bad = tmp.path().join("bad.avi");
    std::fs::write(&bad, vec![7u8; 5000]).unwrap();
    let e = match Source::open(&bad, 0.3) {
        Err(e) => e,
        Ok(mut s) => watch(&mut s, &calib, &opts, &mut Vec::new(), &mut |_| {}).err().unwrap(),
    };
    assert!(matches!(e, WatchError::Input { .. } | WatchError::NoFrames { .. }), "{e}");
    assert!(e.to_string().contains("bad.avi"), "{e}");
    // An empty directory: no frame within the idle timeout.
    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(empty.join("notes.txt"), "not a frame").unwrap();
    let mut s = Source::open(&empty, 0.3).unwrap();
    let e = watch(&mut s, &calib, &opts, &mut Vec::new(), &mut |_| {}).err().unwrap();
    assert!(matches!(e, WatchError::NoFrames { waited, .. } if waited >= 0.3), "{e}");
    // Frames of another size than the calibration's.
    let mut other = calib.clone();
    other.image_size = [800, 600];
    let mut s = Source::open(&out.join("demo.avi"), 0.3).unwrap();
    let e = watch(&mut s, &other, &opts, &mut Vec::new(), &mut |_| {}).err().unwrap();
    assert!(matches!(e, WatchError::SizeMismatch { got: [640, 480], .. }), "{e}");
    // A bad idle timeout.
    let e = Source::open(&empty, -1.0).err().unwrap();
    assert!(e.to_string().contains("--idle-timeout"), "{e}");
}
