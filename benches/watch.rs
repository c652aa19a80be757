//! The watch loop (divan): frames per second of `Watcher::frame` (hand, image change, settle
//! detection and, at settled frames, the objects with identities) over the decoded frames of
//! a rendered world demo, and of the whole `watch` over the demo's video (decode included).
//! The demo is generated with the world's Rust API (seed 301, `place_next_to`, normal), or
//! read from `MIMESIS_BENCH_DEMO=DIR` (a `mimesis world demo` directory).

fn main() {
    divan::main();
}

#[cfg(feature = "vision")]
mod vision {
    use std::path::PathBuf;
    use std::sync::OnceLock;

    use mimesis::scene::Calibration;
    use mimesis::watch::source::{Frame, Next, Source};
    use mimesis::watch::{watch, Snapshot, WatchOptions, Watcher};

    fn demo() -> &'static PathBuf {
        static DIR: OnceLock<PathBuf> = OnceLock::new();
        DIR.get_or_init(|| {
            if let Ok(d) = std::env::var("MIMESIS_BENCH_DEMO") {
                return PathBuf::from(d);
            }
            let dir = std::env::temp_dir().join("mimesis_bench_watch_301");
            if !dir.join("demo.avi").is_file() {
                let d = mimesis::world::Demo::new(
                    "place_next_to",
                    301,
                    mimesis::world::Difficulty::Normal,
                )
                .unwrap();
                mimesis::world::write_demo(&d, &dir, false).unwrap();
            }
            dir
        })
    }

    fn frames() -> (Calibration, Vec<Frame>) {
        let dir = demo();
        let calib = Calibration::load(&dir.join("calibration.json")).unwrap();
        let mut src = Source::open(&dir.join("demo.avi"), 0.0).unwrap();
        let mut out = Vec::new();
        while let Next::Frame(f) = src.next_frame().unwrap() {
            out.push(f);
        }
        (calib, out)
    }

    /// One pass of the watcher over the demo's decoded frames (no decoding): the time per
    /// pass divided by the frame count is the time per frame.
    #[divan::bench(sample_count = 5)]
    fn watcher_over_decoded_demo(b: divan::Bencher) {
        let (calib, frames) = frames();
        let opts = WatchOptions::default();
        eprintln!("watcher_over_decoded_demo: {} frames per pass", frames.len());
        b.bench_local(|| {
            let mut w = Watcher::new(&frames[0].image, &calib, &opts, 30.0).unwrap();
            let mut n = 0;
            for f in &frames {
                n += w.frame(f).unwrap().is_some() as usize;
            }
            n
        });
    }

    /// The whole watch of the demo's video, decode included (no triggers).
    #[divan::bench(sample_count = 3)]
    fn watch_video(b: divan::Bencher) {
        let dir = demo();
        let calib = Calibration::load(&dir.join("calibration.json")).unwrap();
        let opts = WatchOptions::default();
        b.bench_local(|| {
            let mut src = Source::open(&dir.join("demo.avi"), 0.0).unwrap();
            let mut snaps: Vec<Snapshot> = Vec::new();
            let end = watch(&mut src, &calib, &opts, &mut snaps, &mut |_| {}).unwrap();
            eprintln!("watch_video: {} frames, {:.1} frames/s", end.frames, end.frames_per_second);
            end
        });
    }
}
