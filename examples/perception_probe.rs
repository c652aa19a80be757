//! Probe: decode time of a video and per-frame hand-tracking time (for tuning; prints only).
fn main() {
    #[cfg(feature = "vision")]
    {
        use opencv::prelude::*;
        let args: Vec<String> = std::env::args().collect();
        let video = &args[1];
        let calib = mimesis::scene::Calibration::load(std::path::Path::new(&args[2])).unwrap();
        let t = std::time::Instant::now();
        let mut cap = mimesis::media::VideoReader::open(video.as_ref()).unwrap();
        let mut frames = Vec::new();
        let mut f = opencv::core::Mat::default();
        while cap.read(&mut f).unwrap() {
            frames.push(f.clone());
        }
        let dec = t.elapsed().as_secs_f64();
        println!(
            "decode: {} frames in {:.3} s ({:.2} ms/frame)",
            frames.len(),
            dec,
            1e3 * dec / frames.len() as f64
        );
        let view = mimesis::perception::calibrate::view_from_calibration(&calib).unwrap();
        println!(
            "edge spread {:?}",
            mimesis::perception::calibrate::step_response(&frames[0], &calib, &view)
                .unwrap()
                .map(|g| g.half_point())
        );
        let (scene, w) = mimesis::perception::perceive_scene_mat(&frames[0], &calib).unwrap();
        println!("{w:?}");
        if let Some(truth) = args.get(3) {
            let t: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(truth).unwrap()).unwrap();
            for to in t["objects_at_keyframes"][0]["objects"].as_array().unwrap() {
                let (x, y) = (to["pose"]["x"].as_f64().unwrap(), to["pose"]["y"].as_f64().unwrap());
                let o = scene
                    .objects
                    .iter()
                    .min_by(|p, q| {
                        ((p.pose.x - x).hypot(p.pose.y - y))
                            .total_cmp(&(q.pose.x - x).hypot(q.pose.y - y))
                    })
                    .unwrap();
                let (a, b, m) = (
                    to["shape"]["a"].as_f64().unwrap(),
                    to["shape"]["b"].as_f64().unwrap(),
                    to["shape"]["m"].as_f64().unwrap(),
                );
                println!("truth a {:.2} b {:.2} m {:.2} θ {:.1} | found a {:.2} b {:.2} m {:.2} θ {:.1} | da {:+.2} mm db {:+.2} mm", a * 1e3, b * 1e3, m, to["pose"]["theta"].as_f64().unwrap().to_degrees(), o.shape.a * 1e3, o.shape.b * 1e3, o.shape.m, o.pose.theta.to_degrees(), (o.shape.a - a) * 1e3, (o.shape.b - b) * 1e3);
            }
        }
        if let Some(truth) = args.get(3) {
            use opencv::core::{Point, Scalar, Vector};
            use opencv::imgproc;
            let t: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(truth).unwrap()).unwrap();
            let f0 = &frames[0];
            let mut hsv = opencv::core::Mat::default();
            imgproc::cvt_color_def(f0, &mut hsv, imgproc::COLOR_BGR2HSV).unwrap();
            let mut m = opencv::core::Mat::default();
            opencv::core::in_range(
                &hsv,
                &Scalar::new(0.0, 70.0, 0.0, 0.0),
                &Scalar::new(180.0, 255.0, 255.0, 0.0),
                &mut m,
            )
            .unwrap();
            let mut cs: Vector<Vector<Point>> = Vector::new();
            imgproc::find_contours_def(
                &m,
                &mut cs,
                imgproc::RETR_EXTERNAL,
                imgproc::CHAIN_APPROX_NONE,
            )
            .unwrap();
            let bgr = f0.data_bytes().unwrap();
            for to in t["objects_at_keyframes"][0]["objects"].as_array().unwrap() {
                let o: mimesis::scene::SceneObject = serde_json::from_value(to.clone()).unwrap();
                let se = o.superellipse();
                let c = view.to_image([se.x, se.y]).unwrap();
                let Some(cont) = cs.iter().find(|k| {
                    imgproc::point_polygon_test(
                        k,
                        opencv::core::Point2f::new(c[0] as f32, c[1] as f32),
                        false,
                    )
                    .unwrap()
                        > 0.0
                }) else {
                    continue;
                };
                let px: Vec<[f64; 2]> = cont.iter().map(|p| [p.x as f64, p.y as f64]).collect();
                let raw: Vec<f64> = px
                    .iter()
                    .map(|p| {
                        let q = view.to_table(*p).unwrap();
                        se.radial_distance(q[0], q[1]) / view.metres_per_pixel(q)
                    })
                    .collect();
                let normals = mimesis::perception::contour::outward_normals(&px, 2);
                let r = mimesis::perception::edge::halfway_crossings(bgr, 640, 480, &px, &normals);
                let d: Vec<f64> = r
                    .iter()
                    .map(|p| {
                        let q = view.to_table(*p).unwrap();
                        se.radial_distance(q[0], q[1]) / view.metres_per_pixel(q)
                    })
                    .collect();
                let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
                println!(
                    "{} raw contour {:+.2} px, refined (no bias) {:+.2} px, n {}",
                    o.id,
                    mean(&raw),
                    mean(&d),
                    d.len()
                );
            }
        }
        let mut tr = mimesis::perception::hand::HandTracker::new(view).unwrap();
        let t = std::time::Instant::now();
        let mut seen = 0;
        for f in &frames {
            if tr.track(f).unwrap().is_some() {
                seen += 1;
            }
        }
        let tt = t.elapsed().as_secs_f64();
        println!("track: {seen} seen, {:.3} ms/frame", 1e3 * tt / frames.len() as f64);
    }
}
