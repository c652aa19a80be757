//! Perception benchmarks (divan): hand tracking per 640×480 frame, re-sampling a frame's
//! interpolated chroma, one superellipse fit, and a
//! whole synthetic demo observed end to end (decode included). Set `MIMESIS_BENCH_DEMO` to a
//! `mimesis world demo` directory to also observe that demo.

fn main() {
    divan::main();
}

#[cfg(feature = "vision")]
mod vision {
    use mimesis::geom::Superellipse;
    use mimesis::perception::calibrate::view_from_calibration;
    use mimesis::perception::hand::HandTracker;
    use mimesis::perception::hand_model::HandModel;
    use mimesis::perception::synth::{oblique_camera, Canvas, MARKERS};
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

    /// A frame with the hand at `t` ∈ [0, 1] along a path across the table.
    fn frame(t: f64, with_hand: bool) -> Mat {
        let mut c = Canvas::new(640, 480, [30.0, 30.0, 35.0], oblique_camera()).unwrap();
        c.table(&MARKERS).unwrap();
        c.object(
            &Superellipse { a: 0.045, b: 0.03, m: 4.0, x: 0.35, y: 0.3, theta: 0.5 },
            (55.0, 0.85, 0.9),
        )
        .unwrap();
        c.object(
            &Superellipse { a: 0.035, b: 0.035, m: 2.0, x: 0.8, y: 0.35, theta: 0.0 },
            (0.0, 0.85, 0.8),
        )
        .unwrap();
        if with_hand {
            let s = (t * std::f64::consts::PI).sin();
            let (x, y) = (0.3 + 0.5 * t, 0.6 - 0.2 * s);
            c.hand(&HandModel::standard(), x, y, -1.6 + 0.3 * t, [0.6, 1.25]).unwrap();
        }
        c.finish().unwrap()
    }

    #[divan::bench(sample_count = 30)]
    fn hand_tracking_per_frame(b: divan::Bencher) {
        let calib = calibration();
        let view = view_from_calibration(&calib).unwrap();
        let frames: Vec<Mat> = (0..30).map(|i| frame(i as f64 / 30.0, true)).collect();
        let mut tracker = HandTracker::new(view).unwrap();
        let mut i = 0;
        b.bench_local(|| {
            let v = tracker.track(&frames[i % frames.len()]).unwrap();
            i += 1;
            v
        });
    }

    /// Putting a 640×480 frame's chroma back as repeated samples, done once per key-frame
    /// of a video whose chroma is interpolated (JPEG frames in a bag); the cost does not depend
    /// on the content.
    #[divan::bench(sample_count = 30)]
    fn repeat_chroma_per_key_frame(b: divan::Bencher) {
        let f = frame(0.5, true);
        b.bench_local(|| mimesis::perception::chroma::repeat_chroma(&f).unwrap());
    }

    #[divan::bench(sample_count = 50)]
    fn superellipse_fit(b: divan::Bencher) {
        let s = Superellipse { a: 0.045, b: 0.028, m: 3.5, x: 0.4, y: 0.3, theta: 0.6 };
        let pts: Vec<[f64; 2]> = s
            .outline(150)
            .iter()
            .enumerate()
            .map(|(i, p)| {
                [
                    p[0] + 2e-4 * ((i * 7919) % 13) as f64 / 13.0,
                    p[1] - 2e-4 * ((i * 104729) % 11) as f64 / 11.0,
                ]
            })
            .collect();
        b.bench(|| mimesis::perception::fit_contour(divan::black_box(&pts)).unwrap());
    }

    /// A 10 s, 30 fps synthetic demo, observed end to end (decoding included): in the
    /// world's demo format (`raw`: uncompressed RGBA, [`mimesis::world::open_video`]), in
    /// FFV1 (lossless; the world's format until it proved too slow to decode on noisy frames)
    /// and in MJPG (a camera's). The synthetic frames are noise-free, so FFV1 decodes fast
    /// here; a world demo (`whole_demo_world`) shows the real cost.
    #[divan::bench(sample_count = 3, args = ["raw", "ffv1", "mjpg"])]
    fn whole_demo_synthetic(b: divan::Bencher, codec: &str) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("demo.avi");
        let mut w = if codec == "raw" {
            mimesis::world::open_video(&path, [640, 480]).unwrap()
        } else {
            let fourcc = if codec == "ffv1" { *b"FFV1" } else { *b"MJPG" };
            mimesis::media::VideoWriter::create(&path, fourcc, 30.0, [640, 480]).unwrap()
        };
        let still = frame(0.0, true);
        let end = frame(1.0, true);
        for i in 0..300 {
            let f = if i < 60 {
                still.clone()
            } else if i < 240 {
                frame((i - 60) as f64 / 180.0, true)
            } else {
                end.clone()
            };
            w.write(&f).unwrap();
        }
        w.finish().unwrap();
        let calib = calibration();
        b.bench(|| mimesis::perception::observe(&path, &calib).unwrap());
    }

    /// A world demo (`MIMESIS_BENCH_DEMO=DIR`), observed end to end.
    #[divan::bench(sample_count = 2)]
    fn whole_demo_world(b: divan::Bencher) {
        let Ok(dir) = std::env::var("MIMESIS_BENCH_DEMO") else { return };
        let dir = std::path::PathBuf::from(dir);
        let calib = Calibration::load(&dir.join("calibration.json")).unwrap();
        b.bench(|| mimesis::perception::observe(&dir.join("demo.avi"), &calib).unwrap());
    }
}
