//! Demos with an object the teacher's arm never leaves whole in view, for tuning how
//! perception reads objects seen only in part:
//! `hidden_probe OUT_DIR CODEC SEED...` (CODEC: h264, mjpg, raw, ffv1). For each seed, one
//! object the teacher does not move is put where the hand and sleeve cover part of it (at
//! least 5 % of its outline) at every key-frame, at most 70 % at one or more; the demo is written to `OUT_DIR/<codec>p<seed>`
//! (demo.avi, calibration.json, truth.json), observed and scored against its truth. Seeds
//! where no such place exists are skipped (said on stderr). Prints each demo's figures and the
//! pooled ones.

#[cfg(feature = "vision")]
fn main() {
    use mimesis::world::hand::hand_polygons;
    use mimesis::world::{Demo, Difficulty, VideoCodec};

    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, codec, seeds @ ..] = args.as_slice() else {
        eprintln!("usage: hidden_probe OUT_DIR CODEC SEED...");
        std::process::exit(2);
    };
    let codec = match codec.as_str() {
        "h264" => VideoCodec::H264,
        "mjpg" => VideoCodec::Mjpg,
        "raw" => VideoCodec::Raw,
        "ffv1" => VideoCodec::Ffv1,
        c => {
            eprintln!("unknown codec {c}: h264, mjpg, raw or ffv1");
            std::process::exit(2);
        }
    };
    let mut total = mimesis::world::score::Score::default();
    for seed in seeds {
        let Ok(seed) = seed.parse::<u64>() else {
            eprintln!("not a seed: {seed}");
            std::process::exit(2);
        };
        let task = if seed % 2 == 0 { "place_at" } else { "place_next_to" };
        let mut d = Demo::new(task, seed, Difficulty::Normal).expect("a world demo");
        let kfs = d.keyframes();
        let covers: Vec<Vec<Vec<[f64; 2]>>> = kfs
            .iter()
            .map(|&k| {
                hand_polygons(&d.hand_at(k as f64), &d.look())
                    .into_iter()
                    .map(|p| p.points)
                    .collect()
            })
            .collect();
        let moved: Vec<usize> = d.steps.iter().map(|s| s.moved).collect();
        let roles: Vec<String> = d.generated.roles.iter().map(|(_, id)| id.clone()).collect();
        let objects = d.generated.scene.objects.clone();
        let Some(i) = (0..objects.len())
            .find(|i| !moved.contains(i) && !roles.contains(&objects[*i].id))
            .or_else(|| (0..objects.len()).find(|i| !moved.contains(i)))
        else {
            eprintln!("seed {seed}: no object stays still");
            continue;
        };
        let (x0, x1, y0, y1) =
            objects.iter().fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |b, o| {
                (b.0.min(o.pose.x), b.1.max(o.pose.x), b.2.min(o.pose.y), b.3.max(o.pose.y))
            });
        let o = &objects[i];
        // The place that leaves most of the object in view at its worst key-frame, covered in
        // part at every one, clear of every other object at every key-frame.
        let mut best: Option<(f64, [f64; 2])> = None;
        let n = 60;
        let mut most = 0;
        for gx in 0..=n {
            for gy in 0..=n {
                let x = x0 + (x1 - x0) * gx as f64 / n as f64;
                let y = y0 + (y1 - y0) * gy as f64 / n as f64;
                let mut p = o.clone();
                p.pose.x = x;
                p.pose.y = y;
                let outline = p.superellipse().outline(64);
                let mut worst = f64::MAX;
                let mut n_covered = 0;
                for (kf, polys) in kfs.iter().zip(&covers) {
                    let clear = d.objects_at(*kf as f64).iter().enumerate().all(|(j, q)| {
                        j == i
                            || (q.pose.x - x).hypot(q.pose.y - y)
                                > q.superellipse().bounding_radius()
                                    + p.superellipse().bounding_radius()
                                    + 0.01
                    });
                    let hidden = outline
                        .iter()
                        .filter(|q| polys.iter().any(|poly| inside(poly, **q)))
                        .count() as f64
                        / outline.len() as f64;
                    if !clear || hidden < 0.05 {
                        worst = f64::MIN;
                        continue;
                    }
                    n_covered += 1;
                    if hidden <= 0.7 && worst > f64::MIN {
                        worst = worst.min(1.0 - hidden);
                    }
                }
                most = most.max(n_covered);
                if worst == f64::MAX {
                    worst = f64::MIN;
                }
                if worst > f64::MIN && best.map_or(true, |b| worst > b.0) {
                    best = Some((worst, [x, y]));
                }
            }
        }
        let Some((seen, [x, y])) = best else {
            eprintln!(
                "seed {seed}: no place the arm covers in part at every key-frame (at most {most} of {})",
                kfs.len()
            );
            continue;
        };
        d.generated.scene.objects[i].pose.x = x;
        d.generated.scene.objects[i].pose.y = y;
        let dir = std::path::Path::new(out).join(format!("{}p{seed}", codec.name()));
        mimesis::world::write_demo_with(&d, &dir, false, codec).expect("demo written");
        let calib = mimesis::scene::Calibration::load(&dir.join("calibration.json")).unwrap();
        let obs = mimesis::perception::observe(&dir.join("demo.avi"), &calib).unwrap();
        let truth = d.truth();
        let mut one = mimesis::world::score::Score::default();
        let name = dir.display().to_string();
        one.add(&name, &obs, &truth);
        total.add(&name, &obs, &truth);
        println!(
            "{name}: {} put at ({x:.3}, {y:.3}) m, at least {:.0} % in view; found {}/{}, phantoms {}, centre beyond 2 mm {}; warnings {:?}",
            o.id,
            seen * 100.0,
            one.obj_found,
            one.obj_truth,
            one.phantoms,
            one.centre_bad,
            obs.warnings
        );
        for n in &one.notes {
            println!("  {n}");
        }
    }
    println!("{}", total.report());
}

/// Even-odd rule: whether `q` lies inside the closed polygon `poly`.
#[cfg(feature = "vision")]
fn inside(poly: &[[f64; 2]], q: [f64; 2]) -> bool {
    let mut r = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > q[1]) != (b[1] > q[1])
            && q[0] < (b[0] - a[0]) * (q[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            r = !r;
        }
        j = i;
    }
    r
}

#[cfg(not(feature = "vision"))]
fn main() {
    eprintln!("hidden_probe needs the `vision` feature (OpenCV)");
    std::process::exit(1);
}
