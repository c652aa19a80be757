//! Property test: training and classifying on arbitrary small motion sets returns a result or
//! an error, never panics.

use mimesis::concepts::{ActionParams, ActionSpace, Motion, MotionSet};
use proptest::prelude::*;

fn motion_set() -> impl Strategy<Value = MotionSet> {
    let demo = (
        0usize..3,
        prop::collection::vec((0.001f64..10.0, -1e6f64..1e6, -1e3f64..1e3, -10.0f64..10.0), 2..12),
    );
    (prop::array::uniform3(any::<bool>()), prop::collection::vec(demo, 1..16)).prop_map(
        |(mut ch, demos)| {
            ch[0] = true;
            let motions = demos
                .into_iter()
                .enumerate()
                .map(|(i, (label, samples))| {
                    let mut t = 0.0;
                    let mut m = Motion {
                        label: ["a", "b", ""][label].to_string(),
                        demo: format!("d{i}"),
                        line: 0,
                        t: Vec::new(),
                        q: [Vec::new(), Vec::new(), Vec::new()],
                    };
                    for (dt, x, y, th) in samples {
                        t += dt;
                        m.t.push(t);
                        m.q[0].push(x);
                        m.q[1].push(if ch[1] { y } else { 0.0 });
                        m.q[2].push(if ch[2] { th } else { 0.0 });
                    }
                    m
                })
                .collect();
            MotionSet { channels: ch, motions }
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn training_never_panics(set in motion_set(), k in 1usize..8) {
        let params = ActionParams { k, samples: 8, ..ActionParams::default() };
        if let Ok(space) = ActionSpace::train(&set, &params) {
            for m in &set.motions {
                let j = space.classify(m);
                prop_assert!(j.typicality.is_finite() || j.concept.is_none());
            }
            if let Some(name) = space.concepts.names().first() {
                let _ = space.generate(name, [0.0; 3], [1.0, 0.0, 0.0]);
            }
        }
    }
}
