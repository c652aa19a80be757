//! Scores `mimesis observe` against world demos: `perception_score DEMO_DIR...` (each with
//! demo.avi — or a ROS 2 bag, demo.mcap —, calibration.json and truth.json). Prints the
//! pooled figures of issue 3.

fn main() {
    #[cfg(feature = "vision")]
    {
        let mut total = mimesis::world::score::Score::default();
        for dir in std::env::args().skip(1) {
            let d = std::path::Path::new(&dir);
            let calib = mimesis::scene::Calibration::load(&d.join("calibration.json")).unwrap();
            let video = match d.join("demo.avi") {
                v if v.is_file() => v,
                _ => d.join("demo.mcap"),
            };
            let obs = mimesis::perception::observe(&video, &calib).unwrap();
            let truth: mimesis::world::Truth =
                serde_json::from_str(&std::fs::read_to_string(d.join("truth.json")).unwrap())
                    .unwrap();
            let mut one = mimesis::world::score::Score::default();
            one.add(&dir, &obs, &truth);
            println!(
                "{dir}: hand {:.2} mm θ {:.2}° kf {:?} vs {:?}; {:.1} fps; warnings {:?}",
                one.hand_rmse() * 1e3,
                one.theta_rmse().to_degrees(),
                obs.keyframes,
                truth.keyframes,
                obs.timing.frames_per_second,
                obs.warnings
            );
            total.add(&dir, &obs, &truth);
        }
        println!("{}", total.report());
        for n in &total.notes {
            println!("  {n}");
        }
    }
}
