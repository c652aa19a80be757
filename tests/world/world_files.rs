//! The simulated world end to end: scenes, calibration, rendered pixels, the demo video.

#![cfg(feature = "vision")]

use std::path::Path;

use mimesis::media::VideoReader;
use opencv::core::{Mat, Vec3b};
use opencv::prelude::*;

use mimesis::geom::Homography;
use mimesis::scene::{Calibration, Hsv, Scene, Strictness};
use mimesis::world::hand::hand_box;
use mimesis::world::render::{max_abs_diff, render_frames};
use mimesis::world::{self, Actor, ArmPose, Camera, Demo, Difficulty, Gripper, Renderer};

/// BGR (0–255) → HSV (hue in degrees).
fn hsv(p: Vec3b) -> Hsv {
    mimesis::perception::objects::bgr_to_hsv(
        p[0] as f64 / 255.0,
        p[1] as f64 / 255.0,
        p[2] as f64 / 255.0,
    )
}

/// Mean colour of the 5×5 pixels around `p`, as HSV.
fn colour_at(img: &Mat, p: [f64; 2]) -> Hsv {
    colour_in(img, p, 2)
}

/// The mean colour of the 5 × (2·rows + 1) pixels around `p` (5 along the row).
fn colour_in(img: &Mat, p: [f64; 2], rows: i32) -> Hsv {
    let (u, v) = (p[0].round() as i32, p[1].round() as i32);
    let mut acc = [0.0; 3];
    let n = (5 * (2 * rows + 1)) as f64;
    for dv in -rows..=rows {
        for du in -2..=2 {
            let px = *img.at_2d::<Vec3b>(v + dv, u + du).unwrap();
            for k in 0..3 {
                acc[k] += px[k] as f64 / n;
            }
        }
    }
    hsv(Vec3b::from([acc[0].round() as u8, acc[1].round() as u8, acc[2].round() as u8]))
}

fn hue_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

fn same_colour(seen: Hsv, truth: Hsv) -> bool {
    let hue_ok = truth.s < 0.2 || hue_diff(seen.h, truth.h) < 8.0;
    hue_ok && (seen.s - truth.s).abs() < 0.15 && (seen.v - truth.v).abs() < 0.2
}

#[test]
fn scene_json_round_trips_through_files() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 0..5 {
        let g =
            world::generate_scene(seed, 6, Some(world::task("place_next_to").unwrap())).unwrap();
        world::write_scene(&g, dir.path(), Difficulty::Normal, seed).unwrap();
        let back = Scene::load(&dir.path().join("scene.json")).unwrap();
        back.validate(Path::new("scene.json"), Strictness::Physical).unwrap();
        assert_eq!(back.objects.len(), g.scene.objects.len());
        for (a, b) in back.objects.iter().zip(&g.scene.objects) {
            assert_eq!(a.id, b.id);
            let pairs = [
                (a.shape.a, b.shape.a),
                (a.shape.b, b.shape.b),
                (a.shape.m, b.shape.m),
                (a.pose.x, b.pose.x),
                (a.pose.y, b.pose.y),
                (a.pose.theta, b.pose.theta),
                (a.color.h, b.color.h),
                (a.color.s, b.color.s),
                (a.color.v, b.color.v),
            ];
            for (x, y) in pairs {
                assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{x} vs {y}");
            }
        }
        let c = Calibration::load(&dir.path().join("calibration.json")).unwrap();
        assert_eq!(c, Camera::standard().calibration());
        assert!(dir.path().join("scene.png").exists());
    }
}

#[test]
fn homography_from_calibration_round_trips_under_half_a_millimetre() {
    let cam = Camera::standard();
    // The perception path: a homography fitted to the fiducials of calibration.json.
    let fitted = cam.calibration().table_to_image().unwrap();
    let back: Homography = fitted.inverse().unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..=60 {
        for j in 0..=40 {
            let p = [i as f64 * 0.02, j as f64 * 0.02];
            let q = cam.project([p[0], p[1], 0.0]).unwrap();
            let r = back.apply(q).unwrap();
            worst = worst.max((r[0] - p[0]).hypot(r[1] - p[1]));
        }
    }
    assert!(worst < 0.5e-3, "table -> pixel -> table error {worst} m");
}

#[test]
fn rendered_scene_shows_each_object_colour_at_its_centre() {
    for difficulty in [Difficulty::Easy, Difficulty::Normal, Difficulty::Hard] {
        for seed in 0..6 {
            let g = world::generate_scene(seed, 7, None).unwrap();
            let cam = Camera::standard();
            let h = cam.table_to_image();
            let mut r = Renderer::new(&cam, difficulty, seed).unwrap();
            let img = r.render(0, &g.scene.objects, &Actor::None).unwrap();
            for o in &g.scene.objects {
                let p = h.apply([o.pose.x, o.pose.y]).unwrap();
                let seen = colour_at(&img, p);
                assert!(
                    same_colour(seen, o.color),
                    "{difficulty} seed {seed} {}: saw {seen:?}, truth {:?}",
                    o.id,
                    o.color
                );
            }
            // Off the objects the table is a low-saturation grey.
            let t = colour_at(&img, h.apply([0.6, 0.09]).unwrap());
            assert!(t.s < 0.2 && t.v > 0.45 && t.v < 0.75, "{difficulty} table {t:?}");
        }
    }
}

#[test]
fn demo_frames_show_objects_hand_and_the_move() {
    let demo = Demo::new("place_next_to", 1, Difficulty::Normal).unwrap();
    let frames = render_frames(&demo).unwrap();
    assert_eq!(frames.len(), demo.frames());
    let h = demo.camera.table_to_image();
    let look = demo.look();
    let truth = demo.truth();
    let mut checked = 0;
    for kf in &truth.objects_at_keyframes {
        let hand = &truth.hand[kf.frame];
        let hp = world::HandPose { x: hand.x, y: hand.y, theta: hand.theta };
        let mut cover = hand_box(&hp, &look);
        cover.a += 0.01;
        cover.b += 0.01;
        for o in &kf.objects {
            if cover.contains(o.pose.x, o.pose.y) {
                continue; // under the hand
            }
            let seen = colour_at(&frames[kf.frame], h.apply([o.pose.x, o.pose.y]).unwrap());
            assert!(
                same_colour(seen, o.color),
                "frame {} {}: saw {seen:?}, truth {:?}",
                kf.frame,
                o.id,
                o.color
            );
            checked += 1;
        }
        // Skin at the palm centre: hue 5–25°, saturation 0.3–0.6, value 0.45–0.95.
        let s = colour_at(&frames[kf.frame], h.apply([hand.x, hand.y]).unwrap());
        assert!(
            (5.0..=25.0).contains(&s.h)
                && (0.3..=0.6).contains(&s.s)
                && (0.45..=0.95).contains(&s.v),
            "skin {s:?}"
        );
    }
    assert!(checked >= 3 * truth.objects_at_keyframes.len());
    // The moved object: yellow where it started at the first frame, gone from there at the end,
    // yellow where it was put.
    let moved = demo.scene().object(&truth.moved).unwrap();
    let end = truth.final_scene.object(&truth.moved).unwrap();
    let start_px = h.apply([moved.pose.x, moved.pose.y]).unwrap();
    let end_px = h.apply([end.pose.x, end.pose.y]).unwrap();
    assert!(same_colour(colour_at(&frames[0], start_px), moved.color));
    let last = frames.last().unwrap();
    assert!(colour_at(last, start_px).s < 0.2, "the start spot is bare table at the end");
    assert!(same_colour(colour_at(last, end_px), end.color));
    assert!(colour_at(&frames[0], end_px).s < 0.2, "the target spot is bare table at the start");
}

#[test]
fn frames_are_deterministic_per_seed() {
    for difficulty in [Difficulty::Normal, Difficulty::Hard] {
        let d = Demo::new("place_at", 3, difficulty).unwrap();
        let mut a = Renderer::new(&d.camera, difficulty, 3).unwrap();
        let mut b = Renderer::new(&d.camera, difficulty, 3).unwrap();
        let mut c = Renderer::new(&d.camera, difficulty, 4).unwrap();
        for k in [0, 30, 60] {
            let fa = world::render::render_demo_frame(&d, &mut a, k).unwrap();
            let fb = world::render::render_demo_frame(&d, &mut b, k).unwrap();
            let fc = world::render::render_demo_frame(&d, &mut c, k).unwrap();
            assert_eq!(max_abs_diff(&fa, &fb).unwrap(), 0.0, "{difficulty} frame {k}");
            assert!(max_abs_diff(&fa, &fc).unwrap() > 0.0, "noise differs between seeds");
        }
    }
}

#[test]
fn demo_video_round_trips_losslessly_and_files_match_the_contract() {
    let dir = tempfile::tempdir().unwrap();
    let demo = Demo::new("place_next_to", 2, Difficulty::Normal).unwrap();
    let frames = render_frames(&demo).unwrap();
    // Raw and FFV1 are lossless: the pixels read back are the pixels rendered.
    let (raw, ffv1, h264, mjpg) = (
        dir.path().join("raw"),
        dir.path().join("ffv1"),
        dir.path().join("h264"),
        dir.path().join("mjpg"),
    );
    let files = world::write_demo(&demo, &raw, false).unwrap();
    assert_eq!(files.video, raw.join("demo.avi"), "the library's demo is raw, in demo.avi");
    world::write_demo_with(&demo, &ffv1, false, world::VideoCodec::Ffv1).unwrap();
    world::write_demo_with(&demo, &mjpg, false, world::VideoCodec::Mjpg).unwrap();
    world::write_demo_with(&demo, &h264, false, world::VideoCodec::default()).unwrap();
    assert_eq!(world::VideoCodec::default(), world::VideoCodec::H264, "a camera's by default");
    for dir in [&raw, &ffv1, &h264, &mjpg] {
        let video = dir.join("demo.avi");
        let lossless = dir == &raw || dir == &ffv1;
        let mut cap = VideoReader::open(&video).unwrap();
        assert_eq!(cap.fps().round(), 30.0);
        let mut n = 0;
        let mut m = Mat::default();
        while cap.read(&mut m).unwrap() {
            assert_eq!((m.cols(), m.rows()), (640, 480));
            if lossless {
                let d = max_abs_diff(&m, &frames[n]).unwrap();
                assert_eq!(d, 0.0, "{}: frame {n} changed in the video", video.display());
            } else {
                // As a camera gives it: close to the frames rendered, not equal.
                let psnr = opencv::core::psnr(&m, &frames[n], 255.0).unwrap();
                assert!(
                    psnr >= world::LOSSY_MIN_PSNR,
                    "{}: frame {n} at {psnr:.1} dB",
                    video.display()
                );
            }
            n += 1;
        }
        assert_eq!(n, demo.frames(), "{}", video.display());
    }
    let size = |d: &Path| std::fs::metadata(d.join("demo.avi")).unwrap().len();
    assert!(size(&ffv1) < size(&raw), "FFV1 is smaller than raw");
    assert!(size(&mjpg) < size(&ffv1), "MJPG is smaller than FFV1");
    // A camera's H.264: a 10 s demo in well under a megabyte (raw: 200 MB and more).
    assert!(size(&h264) < 1_000_000, "H.264 demo of {} bytes", size(&h264));
    // truth.json: exactly the contract's fields first, the same bytes again for the same seed.
    let text = std::fs::read_to_string(&files.truth).unwrap();
    assert_eq!(text, Demo::new("place_next_to", 2, Difficulty::Normal).unwrap().truth_json());
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "version",
        "fps",
        "frames",
        "task",
        "hand",
        "keyframes",
        "objects_at_keyframes",
        "final_scene",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    assert_eq!(v["version"], 1);
    assert_eq!(v["fps"], 30);
    assert_eq!(v["hand"].as_array().unwrap().len(), demo.frames());
    for key in ["frame", "x", "y", "theta", "visible"] {
        assert!(v["hand"][0].get(key).is_some());
    }
    Scene::from_json_str(&v["final_scene"].to_string(), Path::new("final_scene")).unwrap();
    Scene::load(&files.scene).unwrap();
    Calibration::load(&files.calibration).unwrap();
}

#[test]
fn the_arm_is_drawn_over_the_table() {
    let cam = Camera::standard();
    let h = cam.table_to_image();
    let mut r = Renderer::new(&cam, Difficulty::Easy, 1).unwrap();
    let g = world::generate_scene(1, 3, None).unwrap();
    let o = &g.scene.objects[0];
    let arm = ArmPose {
        points: vec![
            [0.6, -0.25, 0.0],
            [0.6, -0.25, 0.5],
            [0.45, 0.1, 0.45],
            [o.pose.x, o.pose.y, 0.25],
            [o.pose.x, o.pose.y, 0.12],
        ],
        radius: 0.04,
        gripper: Some(Gripper { yaw: 0.3, opening: 0.06, length: 0.05 }),
    };
    let bare = r.render(0, &g.scene.objects, &Actor::None).unwrap();
    let with = r.render(0, &g.scene.objects, &Actor::Arm(arm.clone())).unwrap();
    let mid = cam.project([(0.45 + o.pose.x) / 2.0, (0.1 + o.pose.y) / 2.0, 0.35]).unwrap();
    let link = colour_at(&with, mid);
    assert!(link.s < 0.2 && link.v > 0.6, "arm link colour {link:?}");
    assert!(max_abs_diff(&bare, &with).unwrap() > 100.0);
    // The base stands in front of the table (y < 0): seen below the table's near edge.
    let base = cam.project([0.6, -0.25, 0.0]).unwrap();
    assert!(base[1] > h.apply([0.6, 0.0]).unwrap()[1]);
}

#[test]
fn zones_are_taped_faintly_and_never_perceived_as_objects() {
    let task = world::task("sort_by_color").unwrap();
    for difficulty in [Difficulty::Easy, Difficulty::Normal, Difficulty::Hard] {
        for seed in 0..4u64 {
            let steps = 2 + (seed % 3) as usize;
            let g = world::generate_task_scene(seed, 3, Some((task, steps))).unwrap();
            let cam = Camera::standard();
            let h = cam.table_to_image();
            let mut r = Renderer::new(&cam, difficulty, seed).unwrap();
            r.set_zones(&g.scene.zones).unwrap();
            let img = r.render(0, &g.scene.objects, &Actor::None).unwrap();
            for z in &g.scene.zones {
                // On the tape (the middle of the near and far strips, along the strip: it is
                // 2.5–4 px wide in the image): a faint grey, darker than the table just
                // inside the zone.
                for dy in [-1.0, 1.0] {
                    let y = z.y + dy * (z.h / 2.0 - world::render::TAPE_WIDTH / 2.0);
                    let tape = colour_in(&img, h.apply([z.x, y]).unwrap(), 0);
                    let inside = colour_at(&img, h.apply([z.x, y - dy * 0.02]).unwrap());
                    assert!(tape.s < 0.15, "{difficulty} {} tape {tape:?}", z.id);
                    assert!(
                        tape.v < inside.v - 0.02 && tape.v > 0.7 * inside.v,
                        "{difficulty} {} tape {tape:?} table {inside:?}",
                        z.id
                    );
                }
            }
            // Perception sees exactly the objects: the tape makes no phantom.
            let calib = Calibration { zones: g.scene.zones.clone(), ..cam.calibration() };
            let (seen, _) = mimesis::perception::perceive_scene_mat(&img, &calib).unwrap();
            assert_eq!(seen.zones, g.scene.zones);
            let mut objects = g.scene.objects.clone();
            objects.extend(r.distractors());
            for s in &seen.objects {
                let near = objects
                    .iter()
                    .map(|o| (o.pose.x - s.pose.x).hypot(o.pose.y - s.pose.y))
                    .fold(f64::INFINITY, f64::min);
                assert!(near < 0.01, "{difficulty} seed {seed}: phantom {s:?}");
            }
            let found = seen.objects.len();
            assert!(
                found == g.scene.objects.len() || found == objects.len(),
                "{difficulty} seed {seed}: {found} objects seen of {}",
                g.scene.objects.len()
            );
        }
    }
    // An empty table with all four zones: nothing at all.
    let zones: Vec<_> = ["red", "blue", "green", "yellow"]
        .iter()
        .map(|c| world::zone_for_color(c).unwrap())
        .collect();
    let cam = Camera::standard();
    let mut r = Renderer::new(&cam, Difficulty::Normal, 9).unwrap();
    r.set_zones(&zones).unwrap();
    let img = r.render(0, &[], &Actor::None).unwrap();
    let calib = Calibration { zones, ..cam.calibration() };
    let (seen, _) = mimesis::perception::perceive_scene_mat(&img, &calib).unwrap();
    assert!(seen.objects.is_empty(), "{:?}", seen.objects);
}

#[test]
fn multi_step_demo_frames_show_each_object_where_each_step_put_it() {
    let demo = Demo::new_with_steps("sort_by_color", 3, Difficulty::Normal, 2).unwrap();
    let h = demo.camera.table_to_image();
    let mut r = world::render::Renderer::for_demo(&demo).unwrap();
    let truth = demo.truth();
    let last = world::render::render_demo_frame(&demo, &mut r, demo.frames() - 1).unwrap();
    let first = world::render::render_demo_frame(&demo, &mut r, 0).unwrap();
    for s in &truth.steps {
        let start = demo.scene().object(&s.object).unwrap();
        let end = truth.final_scene.object(&s.object).unwrap();
        let (a, b) = (
            h.apply([start.pose.x, start.pose.y]).unwrap(),
            h.apply([end.pose.x, end.pose.y]).unwrap(),
        );
        assert!(same_colour(colour_at(&first, a), start.color), "{}", s.object);
        assert!(colour_at(&first, b).s < 0.2, "{}: its zone spot is bare at the start", s.object);
        let hand = truth.hand.last().unwrap();
        let mut cover =
            hand_box(&world::HandPose { x: hand.x, y: hand.y, theta: hand.theta }, &demo.look());
        cover.a += 0.01;
        cover.b += 0.01;
        if !cover.contains(start.pose.x, start.pose.y) {
            assert!(colour_at(&last, a).s < 0.2, "{}: its start spot is bare at the end", s.object);
        }
        assert!(same_colour(colour_at(&last, b), end.color), "{}", s.object);
    }
}

#[test]
fn the_tape_does_not_change_how_perception_fits_the_sorted_objects() {
    // Every object of 4-step sorts where the teacher put it, inside its zone: perceived on the
    // table with the tape and without it. The tape must not spoil the fits (at hard, shadows
    // fall on it).
    for difficulty in [Difficulty::Normal, Difficulty::Hard] {
        let (mut sum, mut worst, mut n) = ([0.0f64; 2], [0.0f64; 2], 0);
        for seed in 0..12u64 {
            let d = Demo::new_with_steps("sort_by_color", seed, difficulty, 4).unwrap();
            let f = d.final_scene();
            let cam = Camera::standard();
            for (k, zones) in [vec![], f.zones.clone()].into_iter().enumerate() {
                let mut r = Renderer::new(&cam, difficulty, seed).unwrap();
                r.set_zones(&zones).unwrap();
                let img = r.render(0, &f.objects, &Actor::None).unwrap();
                let calib = Calibration { zones, ..cam.calibration() };
                let (seen, _) = mimesis::perception::perceive_scene_mat(&img, &calib).unwrap();
                for st in &d.steps {
                    let o = &f.objects[st.moved];
                    let dist = |p: &mimesis::scene::SceneObject| {
                        (p.pose.x - o.pose.x).hypot(p.pose.y - o.pose.y)
                    };
                    let p = seen.objects.iter().min_by(|a, b| dist(a).total_cmp(&dist(b))).unwrap();
                    assert!(dist(p) < 0.01, "{difficulty} seed {seed}: {} not found", o.id);
                    let e = (p.shape.a - o.shape.a).abs().max((p.shape.b - o.shape.b).abs());
                    sum[k] += e;
                    worst[k] = worst[k].max(e);
                    n += 1 - k;
                }
            }
        }
        let mean = [sum[0] / n as f64, sum[1] / n as f64];
        assert!(
            mean[1] <= mean[0] + 2e-4 && worst[1] <= worst[0] + 1e-3,
            "{difficulty}: size error without tape {:?} m (mean) {:?} (worst), with tape {:?} {:?}",
            mean[0],
            worst[0],
            mean[1],
            worst[1]
        );
    }
}
