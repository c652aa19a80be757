//! The API anchoring needs, exercised through logic's `Concepts` trait: a thin adapter over
//! `concepts::Knowledge` (the wiring the lead puts in place) answers every question.

use std::path::Path;

use mimesis::concepts::{Knowledge, Motion};
use mimesis::logic::situation::{Concepts, MotionPoint};
use mimesis::scene::{Hsv, Pose, SceneObject, Shape};

struct Kb(Knowledge);

impl Concepts for Kb {
    fn has(&self, domain: &str, name: &str) -> bool {
        self.0.has(domain, name)
    }
    fn membership(&self, domain: &str, name: &str, obj: &SceneObject) -> Option<f64> {
        self.0.object_membership(domain, name, obj).ok().filter(|m| m.member).map(|m| m.typicality)
    }
    fn motion_membership(&self, name: &str, motion: &MotionPoint) -> Option<f64> {
        let m = Motion::from_samples("", &motion.id, &motion.samples).ok()?;
        self.0.motion_membership(name, &m).ok().filter(|m| m.member).map(|m| m.typicality)
    }
    fn describe(&self, domain: &str, name: &str) -> Option<serde_json::Value> {
        self.0.grounding(domain, name).ok().and_then(|g| serde_json::to_value(g).ok())
    }
    fn names(&self, domain: &str) -> Vec<String> {
        self.0.names(domain).map(|v| v.into_iter().map(String::from).collect()).unwrap_or_default()
    }
}

#[test]
fn anchoring_through_the_logic_trait() {
    let kb = Kb(Knowledge::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("kb")).unwrap());
    let sponge = SceneObject {
        id: "o1".into(),
        shape: Shape { a: 0.05, b: 0.03, m: 6.0 },
        pose: Pose { x: 0.4, y: 0.3, theta: 1.0 },
        color: Hsv { h: 55.0, s: 0.85, v: 0.9 },
    };
    assert!(
        kb.has("color", "yellow") && kb.has("shape", "rectangle") && kb.has("action", "move_left")
    );
    assert!(kb.membership("color", "yellow", &sponge).unwrap() > 0.5);
    assert!(kb.membership("color", "red", &sponge).is_none());
    assert!(kb.membership("shape", "rectangle", &sponge).is_some());
    assert!(kb.membership("shape", "square", &sponge).is_none());
    let cyan = SceneObject { color: Hsv { h: 185.0, s: 0.8, v: 0.8 }, ..sponge.clone() };
    assert!(kb.names("color").iter().all(|n| kb.membership("color", n, &cyan).is_none()));
    // A reach to the teacher's left (+x: the teacher faces −y from the far side), 30 Hz.
    let samples: Vec<[f64; 4]> = (0..30)
        .map(|i| {
            let s = mimesis::motion::min_jerk(i as f64 / 29.0);
            [i as f64 / 30.0, 0.4 + 0.2 * s, 0.4, 0.1]
        })
        .collect();
    let m = MotionPoint { id: "m1".into(), from: 10, to: 40, samples, label: None };
    assert!(kb.motion_membership("move_left", &m).is_some());
    assert!(kb.motion_membership("move_right", &m).is_none());
    let d = kb.describe("color", "yellow").unwrap();
    assert_eq!(d["version"], 1);
    assert_eq!(d["regions"][0]["prototype"].as_array().unwrap().len(), 3);
    assert!(kb.describe("color", "cyan").is_none());
}
