//! Anchoring on the knowledge base: the Conceptual Area's [`Knowledge`] as the logic's
//! [`Concepts`]. An anchored predicate holds of an object when the object's point lies in the
//! concept's convex region; its typicality is kept for ranking and explanations.

use super::situation::{Anchoring, Concepts, MotionPoint};
use mimesis_concepts::{Knowledge, Motion, ACTION};
use mimesis_core::scene::SceneObject;

/// The hand path of a motion as the Action Space reads it (time, x, y, θ channels).
pub fn motion_of(m: &MotionPoint) -> Motion {
    let mut q = [Vec::new(), Vec::new(), Vec::new()];
    let mut t = Vec::with_capacity(m.samples.len());
    for s in &m.samples {
        t.push(s[0]);
        for (k, ch) in q.iter_mut().enumerate() {
            ch.push(s[k + 1]);
        }
    }
    Motion { label: String::new(), demo: m.id.clone(), line: 0, t, q }
}

impl Concepts for Knowledge {
    fn has(&self, domain: &str, name: &str) -> bool {
        Knowledge::has(self, domain, name)
    }

    fn membership(&self, domain: &str, name: &str, obj: &SceneObject) -> Option<f64> {
        let m = self.object_membership(domain, name, obj).ok()?;
        m.member.then_some(m.typicality)
    }

    fn graded(&self, domain: &str, name: &str, obj: &SceneObject) -> Option<f64> {
        self.object_membership(domain, name, obj).ok().map(|m| m.typicality)
    }

    fn anchoring(&self, domain: &str, name: &str, obj: &SceneObject) -> Anchoring {
        match self.object_membership(domain, name, obj) {
            Ok(m) if m.member => Anchoring::Member(m.typicality),
            Ok(m) => Anchoring::Outside(Some(m.typicality)),
            Err(_) => Anchoring::Outside(None),
        }
    }

    fn motion_membership(&self, name: &str, motion: &MotionPoint) -> Option<f64> {
        let space = self.actions.as_ref()?;
        if motion.samples.len() < 2 {
            return None;
        }
        let x = space.encode(&motion_of(motion));
        let m = self.point_membership(ACTION, name, &x).ok()?;
        m.member.then_some(m.typicality)
    }

    fn describe(&self, domain: &str, name: &str) -> Option<serde_json::Value> {
        serde_json::to_value(self.grounding(domain, name).ok()?).ok()
    }

    fn names(&self, domain: &str) -> Vec<String> {
        Knowledge::names(self, domain)
            .map(|v| v.into_iter().map(String::from).collect())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    #[test]
    fn the_shipped_kb_anchors_a_yellow_rectangle() {
        let kb = Knowledge::load(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../kb").as_path(),
        )
        .expect("the default kb/ loads");
        let o = SceneObject {
            id: "o1".into(),
            shape: Shape { a: 0.05, b: 0.025, m: 6.0 },
            pose: Pose { x: 0.5, y: 0.4, theta: 0.3 },
            color: Hsv { h: 55.0, s: 0.85, v: 0.92 },
        };
        let c: &dyn Concepts = &kb;
        assert!(c.has("color", "yellow") && c.has("shape", "rectangle"));
        assert!(c.membership("color", "yellow", &o).is_some());
        assert!(c.membership("shape", "rectangle", &o).is_some());
        assert!(c.membership("color", "red", &o).is_none());
        assert!(c.names("color").contains(&"red".to_string()));
        assert!(c.describe("color", "yellow").is_some());
    }
}
