//! A teacher whose sleeve is not the world's blue (`mimesis world demo --sleeve H,S,V`): the
//! tracker learns the sleeve's colour from the video (`perception::sleeve`), so the hand's
//! direction and the objects are read as with the world's sleeve. Figures per colour in
//! docs/perception.md ("Sleeves of any colour").
#![cfg(feature = "vision")]

use mimesis::scene::Hsv;
use mimesis::world::{Difficulty, VideoCodec};

#[test]
fn red_green_and_grey_sleeves_are_learned_from_the_video() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, sleeve) in [
        ("red", Hsv { h: 0.0, s: 0.75, v: 0.35 }),
        ("green", Hsv { h: 130.0, s: 0.4, v: 0.3 }),
        ("grey", Hsv { h: 0.0, s: 0.0, v: 0.3 }),
    ] {
        let mut s = mimesis::world::score::Score::default();
        for seed in [203, 204] {
            let task = if seed % 2 == 0 { "place_at" } else { "place_next_to" };
            let d = mimesis::world::Demo::new(task, seed, Difficulty::Normal)
                .unwrap()
                .with_sleeve(sleeve);
            let out = tmp.path().join(format!("{name}{seed}"));
            let files = mimesis::world::write_demo_with(&d, &out, false, VideoCodec::H264).unwrap();
            let calib = mimesis::scene::Calibration::load(&files.calibration).unwrap();
            let obs = mimesis::perception::observe(&files.video, &calib).unwrap();
            let truth: mimesis::world::Truth =
                serde_json::from_str(&std::fs::read_to_string(out.join("truth.json")).unwrap())
                    .unwrap();
            s.add(&out.display().to_string(), &obs, &truth);
        }
        println!("{name} sleeve:\n{}", s.report());
        assert!(s.hand_rmse() <= 0.003, "{name}: hand RMSE {:.2} mm", s.hand_rmse() * 1e3);
        assert!(
            s.theta_rmse() <= 3f64.to_radians(),
            "{name}: θ RMSE {:.2}°",
            s.theta_rmse().to_degrees()
        );
        assert!(s.precision() >= 0.95 && s.recall() >= 0.95, "{name}: key-frames");
        assert!(
            s.found() >= 0.98 && s.phantoms == 0,
            "{name}: found {:.3}, phantoms {}",
            s.found(),
            s.phantoms
        );
    }
}
