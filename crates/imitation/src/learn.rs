//! Observation mode, symbolic part: from the objects seen at the key-frames of a
//! demonstration to the steps of a task (which object moved, where it went, relative to what).
//!
//! Which object was grasped and where it went is read from the observation itself: an object
//! whose pose differs between the first and the last key-frame was moved; the order of the
//! steps is the order in which the objects first left their place. A moved object that ends
//! near another object (outline gap under [`NEAR_GAP`]) was placed relative to it, with the
//! offset expressed in the reference object's frame; otherwise the placement is absolute.

use super::geometry::relative_offset;
use super::segment::{segment, HandSample};
pub use super::segment::{LearnError, MOVED_DISTANCE, MOVED_ROTATION};
use mimesis_core::scene::{SceneObject, Zone};
pub use mimesis_perception::KeyframeObjects;

/// Outline gap under which a placed object counts as placed next to another (metres); the
/// same 5 cm as the logic's `near/2`.
pub const NEAR_GAP: f64 = 0.05;

/// One pick-and-place found in a demonstration, with where it put its object.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservedPickPlace {
    /// Id of the object moved.
    pub object: String,
    /// First key-frame at which the object is seen at its new place.
    pub moved_at: usize,
    /// The object as it ended up.
    pub final_object: SceneObject,
    /// The reference object when the placement is relative: its id and the offset
    /// `(dx, dy, dθ)` of the moved object in the reference's frame (metres, radians).
    pub reference: Option<(String, [f64; 3])>,
    /// The zone the object was put into (it ended inside it and was not inside before).
    pub zone: Option<String>,
    /// Key-frame of the rest before the step's reach.
    pub from: usize,
    /// Key-frame of its release (= `moved_at`).
    pub to: usize,
}

/// Reads the steps of a demonstration from the objects at its key-frames (no hand, no
/// zones): see [`observed_steps`].
pub fn steps_from_keyframes(kfs: &[KeyframeObjects]) -> Result<Vec<ObservedPickPlace>, LearnError> {
    observed_steps(kfs, &[], &[])
}

/// Reads the steps of a demonstration: its segments ([`super::segment::segment`]), each with
/// its placement judged on the scene the step left behind — into the zone the object ended
/// inside and was not inside before; else relative to the nearest other object within
/// [`NEAR_GAP`] of its outline; else absolute.
pub fn observed_steps(
    kfs: &[KeyframeObjects],
    hand: &[HandSample],
    zones: &[Zone],
) -> Result<Vec<ObservedPickPlace>, LearnError> {
    let segments = segment(kfs, hand)?;
    Ok(segments
        .into_iter()
        .map(|s| {
            let (p0, p1) = (s.initial.pose, s.final_object.pose);
            let zone = zones
                .iter()
                .find(|z| z.contains(p1.x, p1.y) && !z.contains(p0.x, p0.y))
                .map(|z| z.id.clone());
            let moved = s.final_object.superellipse();
            let reference = s
                .scene_after
                .iter()
                .filter(|o| o.id != s.object)
                .map(|o| (o.superellipse().gap(&moved), o))
                .filter(|(g, _)| *g < NEAR_GAP)
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, r)| (r.id.clone(), relative_offset(&s.final_object, r)));
            ObservedPickPlace {
                object: s.object,
                moved_at: s.to,
                final_object: s.final_object,
                reference,
                zone,
                from: s.from,
                to: s.to,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    fn obj(id: &str, x: f64, y: f64, t: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a: 0.05, b: 0.025, m: 6.0 },
            pose: Pose { x, y, theta: t },
            color: Hsv { h: 55.0, s: 0.9, v: 0.9 },
        }
    }

    #[test]
    fn finds_the_moved_object_and_its_reference() {
        let kf = |frame, objects| KeyframeObjects { frame, objects };
        let kfs = vec![
            kf(
                0,
                vec![
                    obj("ps1", 0.3, 0.3, 0.0),
                    obj("ps2", 0.8, 0.4, 0.5),
                    obj("ps3", 0.5, 0.6, 0.0),
                ],
            ),
            kf(
                40,
                vec![
                    obj("ps1", 0.3, 0.3, 0.0),
                    obj("ps2", 0.8, 0.4, 0.5),
                    obj("ps3", 0.5, 0.6, 0.0),
                ],
            ),
            kf(
                90,
                vec![
                    obj("ps1", 0.78, 0.47, 0.6),
                    obj("ps2", 0.8, 0.4, 0.5),
                    obj("ps3", 0.5, 0.6, 0.0),
                ],
            ),
        ];
        let steps = steps_from_keyframes(&kfs).unwrap();
        assert_eq!(steps.len(), 1);
        assert_eq!(steps[0].object, "ps1");
        assert_eq!(steps[0].moved_at, 90);
        let (r, off) = steps[0].reference.clone().unwrap();
        assert_eq!(r, "ps2");
        let (x, y, t) = crate::geometry::resolve_offset(&kfs[2].objects[1], off);
        assert!((x - 0.78).abs() < 1e-12 && (y - 0.47).abs() < 1e-12 && (t - 0.6).abs() < 1e-12);
    }

    #[test]
    fn nothing_moved_is_an_error() {
        let kf = |frame| KeyframeObjects { frame, objects: vec![obj("ps1", 0.3, 0.3, 0.0)] };
        assert_eq!(steps_from_keyframes(&[kf(0), kf(9)]), Err(LearnError::NothingMoved));
        assert_eq!(steps_from_keyframes(&[kf(0)]), Err(LearnError::TooFewKeyframes(1)));
    }
}

/// Names what an object is: the `(domain, concept)` pairs whose regions hold its point
/// (e.g. `("color", "yellow")`, `("shape", "rectangle")`). Implemented by the conceptual
/// spaces' knowledge base; a test can implement it with fixed answers.
pub trait ConceptNamer {
    /// The concepts the object falls in, at most one per domain.
    fn concepts_of(&self, object: &SceneObject) -> Vec<(String, String)>;
}

/// Builds the symbolic task from the observed steps: one role per object involved (moved
/// objects and references, in order of first appearance), each keeping the concepts its
/// object falls in; the steps refer to roles, so an object moved in one step and used as
/// reference in another is one variable.
///
/// A step into a zone is placed by its zone (whatever it ended near); else relative to its
/// reference; else absolute. Roles are named `Obj` and `Ref` for a single pick-and-place
/// (the moved object first), `A`, `B`, `C`, … otherwise, where within a step the reference
/// comes before the object moved (`line_up`: A the first reference, B put next to it, C next
/// to B).
pub fn describe(
    name: &str,
    steps: &[ObservedPickPlace],
    initial: &[SceneObject],
    namer: &dyn ConceptNamer,
    provenance: &str,
) -> super::LearnedTask {
    use super::task::{Destination, LearnedRole, PickPlace};
    let mut ids: Vec<String> = Vec::new();
    let role_of = |id: &str, ids: &mut Vec<String>| match ids.iter().position(|x| x == id) {
        Some(i) => i,
        None => {
            ids.push(id.to_string());
            ids.len() - 1
        }
    };
    let composite = steps.len() >= 2;
    let mut out_steps = Vec::new();
    for s in steps {
        if composite && s.zone.is_none() {
            if let Some((r, _)) = &s.reference {
                role_of(r, &mut ids);
            }
        }
        let object = role_of(&s.object, &mut ids);
        let placement = match (&s.zone, &s.reference) {
            (Some(zone), _) => Destination::Zone { zone: zone.clone() },
            (None, Some((r, off))) => Destination::Relative {
                reference: role_of(r, &mut ids),
                dx: off[0],
                dy: off[1],
                dtheta: off[2],
            },
            (None, None) => Destination::Absolute {
                x: s.final_object.pose.x,
                y: s.final_object.pose.y,
                theta: s.final_object.pose.theta,
            },
        };
        out_steps.push(PickPlace { object, placement });
    }
    let simple = steps.len() == 1 && ids.len() <= 2;
    let roles = ids
        .iter()
        .enumerate()
        .map(|(i, id)| {
            let var = if simple {
                ["Obj", "Ref"][i].to_string()
            } else {
                let letter = (b'A' + (i % 26) as u8) as char;
                if i < 26 {
                    letter.to_string()
                } else {
                    format!("{letter}{}", i / 26)
                }
            };
            let concepts = initial
                .iter()
                .find(|o| o.id == *id)
                .map(|o| namer.concepts_of(o))
                .unwrap_or_default();
            LearnedRole { var, concepts, learned_from: id.clone() }
        })
        .collect();
    super::LearnedTask {
        name: name.to_string(),
        roles,
        steps: out_steps,
        provenance: provenance.to_string(),
    }
}

#[cfg(test)]
mod describe_tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    struct ByHue;
    impl ConceptNamer for ByHue {
        fn concepts_of(&self, o: &SceneObject) -> Vec<(String, String)> {
            let c = if o.color.h < 30.0 { "red" } else { "yellow" };
            vec![("color".into(), c.into()), ("shape".into(), "rectangle".into())]
        }
    }

    fn obj(id: &str, h: f64, x: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a: 0.05, b: 0.025, m: 6.0 },
            pose: Pose { x, y: 0.3, theta: 0.0 },
            color: Hsv { h, s: 0.9, v: 0.9 },
        }
    }

    #[test]
    fn shared_roles_across_steps() {
        let a = obj("ps1", 55.0, 0.2);
        let b = obj("ps2", 0.0, 0.6);
        let c = obj("ps3", 55.0, 0.9);
        let steps = vec![
            ObservedPickPlace {
                object: "ps1".into(),
                moved_at: 10,
                final_object: a.clone(),
                reference: Some(("ps2".into(), [0.0, 0.07, 0.0])),
                zone: None,
                from: 0,
                to: 10,
            },
            ObservedPickPlace {
                object: "ps3".into(),
                moved_at: 50,
                final_object: c.clone(),
                reference: Some(("ps1".into(), [0.0, 0.07, 0.0])),
                zone: None,
                from: 10,
                to: 50,
            },
        ];
        let t = describe("line_up", &steps, &[a, b, c], &ByHue, "demo");
        assert_eq!(t.roles.iter().map(|r| r.var.as_str()).collect::<Vec<_>>(), ["A", "B", "C"]);
        // A = ps2 (the first reference), B = ps1 (put next to it), C = ps3 (next to B).
        let from: Vec<&str> = t.roles.iter().map(|r| r.learned_from.as_str()).collect();
        assert_eq!(from, ["ps2", "ps1", "ps3"]);
        assert_eq!(t.steps[1].object, 2);
        assert!(matches!(t.steps[1].placement, crate::Destination::Relative { reference: 1, .. }));
        let dsl = t.to_dsl();
        assert!(dsl.contains("task line_up_step1(B, A) :-"), "{dsl}");
        assert!(dsl.contains("task line_up_step2(C, B) :-"), "{dsl}");
        assert!(dsl.contains("task line_up(A, B, C) :-"), "{dsl}");
        assert!(dsl.contains("=> line_up_step1(B, A),\n       line_up_step2(C, B)."), "{dsl}");
        assert!(dsl.contains("red(A)"), "{dsl}");
    }
}
