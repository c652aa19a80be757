//! Scores the hand tracker on a real video against a person's marks (`tests/data/videos/`: a
//! `*.truth.json` holds the hand's centre in pixels at marked frames):
//! `cargo run --release -p mimesis-perception --example hand_video_score -- VIDEO TRUTH CALIB
//! [--observe]`. Tracks every frame as `observe` does (the bare-arm tracker when the first
//! frame shows no calibration markers) or, with `--observe`, runs the whole `observe`; maps
//! the palm centre back to pixels and prints each mark's distance and the share within the
//! truth's tolerance. Prints only.
use mimesis_perception::calibrate::view_from_calibration;
use mimesis_perception::hand::HandTracker;
use opencv::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (video, truth, calib) = (&args[1], &args[2], &args[3]);
    let calib = mimesis_core::scene::Calibration::load(std::path::Path::new(calib)).unwrap();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(truth).unwrap()).unwrap();
    let view = view_from_calibration(&calib).unwrap();
    let track: Vec<Option<[f64; 2]>> = if args.iter().any(|a| a == "--observe") {
        let obs = mimesis_perception::observe(video.as_ref(), &calib).unwrap();
        println!("key-frames {:?}; warnings {:?}", obs.keyframes, obs.warnings);
        obs.hand.iter().map(|h| view.to_image([h.x, h.y])).collect()
    } else {
        let mut cap = mimesis_media::VideoReader::open(video.as_ref()).unwrap();
        let mut f = opencv::core::Mat::default();
        let mut out = Vec::new();
        let mut tracker = None;
        let t = std::time::Instant::now();
        while cap.read(&mut f).unwrap() && !f.empty() {
            let tr = match &mut tracker {
                Some(t) => t,
                None => tracker.insert(HandTracker::for_first_frame(&f, &calib, view).unwrap()),
            };
            let v = tr.track(&f).unwrap();
            out.push(v.and_then(|v| view.to_image([v.estimate.x, v.estimate.y])));
        }
        println!(
            "{} frames, {:.2} ms a frame",
            out.len(),
            1e3 * t.elapsed().as_secs_f64() / out.len() as f64
        );
        out
    };
    let tol = truth["tolerance_px"].as_f64().unwrap();
    let (mut marked, mut within) = (0, 0);
    for m in truth["marks"].as_array().unwrap() {
        let i = m["frame"].as_u64().unwrap() as usize;
        let Some(p) = m["hand_px"].as_array() else { continue };
        let p = [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()];
        marked += 1;
        let got = track.get(i).copied().flatten();
        match got {
            Some(g) => {
                let d = (g[0] - p[0]).hypot(g[1] - p[1]);
                within += usize::from(d <= tol);
                println!(
                    "{i:4}: ({:.0}, {:.0}) -> ({:.0}, {:.0}) {d:.0} px",
                    p[0], p[1], g[0], g[1]
                );
            }
            None => println!("{i:4}: ({:.0}, {:.0}) -> unseen", p[0], p[1]),
        }
    }
    println!("within {tol} px: {within} / {marked}");
}
