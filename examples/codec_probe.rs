//! Temporary probe: signed shape errors per object at each key-frame.
fn main() {
    #[cfg(feature = "vision")]
    for dir in std::env::args().skip(1) {
        let d = std::path::Path::new(&dir);
        let calib = mimesis::scene::Calibration::load(&d.join("calibration.json")).unwrap();
        let obs = mimesis::perception::observe(&d.join("demo.avi"), &calib).unwrap();
        let truth: mimesis::world::Truth =
            serde_json::from_str(&std::fs::read_to_string(d.join("truth.json")).unwrap()).unwrap();
        for tk in &truth.objects_at_keyframes {
            let Some(ok) = obs
                .objects_at_keyframes
                .iter()
                .filter(|o| o.frame.abs_diff(tk.frame) <= 3)
                .min_by_key(|o| o.frame.abs_diff(tk.frame))
            else {
                continue;
            };
            for t in &tk.objects {
                let Some(o) = ok.objects.iter().min_by(|a, b| {
                    (a.pose.x - t.pose.x)
                        .hypot(a.pose.y - t.pose.y)
                        .total_cmp(&(b.pose.x - t.pose.x).hypot(b.pose.y - t.pose.y))
                }) else {
                    continue;
                };
                println!("{dir} kf{} {} a {:.1}mm {:+.2}% b {:.1}mm {:+.2}% m {:.2}/{:.2} col h{:.0} s{:.2} v{:.2}", tk.frame, t.id, t.shape.a*1e3, (o.shape.a/t.shape.a-1.0)*100.0, t.shape.b*1e3, (o.shape.b/t.shape.b-1.0)*100.0, o.shape.m, t.shape.m, t.color.h, t.color.s, t.color.v);
            }
        }
    }
}
