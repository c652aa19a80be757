//! Prints the filtered hand speed of an observation JSON with the truth key-frames (tuning).
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let obs: mimesis::perception::Observation =
        serde_json::from_str(&std::fs::read_to_string(&args[1]).unwrap()).unwrap();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&args[2]).unwrap()).unwrap();
    let tk: Vec<u64> =
        truth["keyframes"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let xy: Vec<[f64; 2]> = obs.hand.iter().map(|h| [h.x, h.y]).collect();
    let th: Vec<[f64; 2]> = truth["hand"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| [h["x"].as_f64().unwrap(), h["y"].as_f64().unwrap()])
        .collect();
    let p = mimesis::perception::KeyframeParams::default();
    let k = mimesis::perception::keyframes::detect(&xy, obs.fps, &p);
    let kt = mimesis::perception::keyframes::detect(&th, obs.fps, &p);
    println!("found {:?} truth {:?} (on truth positions: {:?})", k.frames, tk, kt.frames);
    // Each stage of the rests: by speed, the still stretch, the planned extent.
    let kf = mimesis::perception::keyframes::rests(&k.speed, &p);
    for r in &kf {
        let s = mimesis::perception::keyframes::still_extent(*r, &k.smoothed, p.still_radius);
        let e = mimesis::perception::keyframes::planned_extent(s, &xy, &p);
        println!("rest by speed {r:?} still {s:?} planned {e:?}");
    }
    println!("final rests {:?}", k.rests);
    if args.get(3).is_some_and(|a| a == "--rests") {
        return;
    }
    for (i, v) in k.speed.iter().enumerate() {
        let mark = if tk.contains(&(i as u64)) {
            "  <== truth"
        } else if k.frames.contains(&i) {
            "  <-- found"
        } else {
            ""
        };
        println!("{i:4} {:.4} {:.4}{mark}", v, kt.speed[i]);
    }
}
