//! Property test: training and classifying on arbitrary small motion sets returns a result or
//! an error, never panics.

use mimesis::concepts::{
    ActionParams, ActionSpace, Motion, MotionSet, Parametrisation, Preprocess, MAX_MAGNITUDE,
};
use proptest::prelude::*;

fn motion_set() -> impl Strategy<Value = MotionSet> {
    motion_set_of(1e6)
}

/// Motion sets whose positions reach ±`big`, angles ±`big`/1000.
fn motion_set_of(big: f64) -> impl Strategy<Value = MotionSet> {
    let demo = (
        0usize..3,
        prop::collection::vec(
            (0.001f64..10.0, -big..big, -big / 1e3..big / 1e3, -10.0f64..10.0),
            2..12,
        ),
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

    /// Values up to the CSV's bound (±1e100, as read) and beyond it (a motion built in
    /// memory) give a space or an error, never a panic in the decomposition.
    #[test]
    fn training_on_huge_values_never_panics(
        set in prop_oneof![motion_set_of(MAX_MAGNITUDE), motion_set_of(1e300)],
    ) {
        let params = ActionParams { k: 2, samples: 8, som: None, ..ActionParams::default() };
        if let Ok(space) = ActionSpace::train(&set, &params) {
            for m in &set.motions {
                let _ = space.classify(m);
            }
        }
    }

    /// Preprocessing gives `samples` finite values per channel starting at 0, whatever the
    /// motion, the parametrisation and the rest threshold.
    #[test]
    fn preprocessing_is_finite_and_starts_at_the_origin(
        set in motion_set(),
        samples in 2usize..40,
        arc in any::<bool>(),
        rest in 0.0f64..0.49,
    ) {
        let parametrisation = if arc { Parametrisation::ArcLength } else { Parametrisation::Time };
        let p = Preprocess { samples, parametrisation, rest };
        for m in &set.motions {
            let (a, b) = m.active_span(rest);
            prop_assert!(a < b && b < m.t.len());
            let out = m.preprocess(&p);
            for ch in &out {
                prop_assert_eq!(ch.len(), samples);
                prop_assert!(ch.iter().all(|v| v.is_finite()));
                prop_assert_eq!(ch[0], 0.0);
            }
        }
    }
}
