//! The situation a query is asked in (the scene, the observed motions) and what logic needs
//! of the conceptual spaces: whether a concept exists, and whether (and how typically) an
//! object or a motion falls in its region. `knowledge.rs` implements [`Concepts`] for the
//! Conceptual Area's knowledge base; `regions.rs` gives explicit regions for tests.

use mimesis_core::scene::SceneObject;

/// A simple motion of an observation, as anchoring sees it: the hand's path between two
/// key-frames (and a classification perception may already have made).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionPoint {
    /// The motion's id, `m1`, `m2`, … in temporal order.
    pub id: String,
    /// First key-frame (video frame number).
    pub from: u32,
    /// Last key-frame (video frame number).
    pub to: u32,
    /// Hand samples `[t (s), x (m), y (m), θ (rad)]`, table frame, in time order.
    pub samples: Vec<[f64; 4]>,
    /// A label already given by perception's classifier, with its typicality, if any.
    pub label: Option<(String, f64)>,
}

/// The concept knowledge anchoring consults. Typicality is in (0, 1]: 1 at the prototype,
/// falling towards the region's border; `None` means outside the region.
pub trait Concepts {
    /// Whether the knowledge base has a concept `name` in `domain` (`shape`, `color`, `action`).
    fn has(&self, domain: &str, name: &str) -> bool;
    /// Whether the object's point (in `domain`) lies in the concept's region, and how typical.
    fn membership(&self, domain: &str, name: &str, obj: &SceneObject) -> Option<f64>;
    /// Whether the motion's point in the Action Space lies in the concept's region.
    fn motion_membership(&self, name: &str, motion: &MotionPoint) -> Option<f64>;
    /// How typical the object is of the concept even when outside its region (a graded
    /// typicality, e.g. falling with the distance to the nearest region), for explanations:
    /// how close a near miss came. `None` when unknown (the default).
    fn graded(&self, _domain: &str, _name: &str, _obj: &SceneObject) -> Option<f64> {
        None
    }
    /// Anchoring's question about one object, asked once: its typicality when its point lies
    /// in the concept's region, else its graded typicality ([`Concepts::graded`]) if known.
    /// The default asks [`Concepts::membership`] and then [`Concepts::graded`]; a knowledge
    /// that computes both from one point overrides it to compute the point once.
    fn anchoring(&self, domain: &str, name: &str, obj: &SceneObject) -> Anchoring {
        match self.membership(domain, name, obj) {
            Some(t) => Anchoring::Member(t),
            None => Anchoring::Outside(self.graded(domain, name, obj)),
        }
    }
    /// For grounding inspection: a description of the concept (prototype, region, the points
    /// that formed it) as JSON, if the knowledge base keeps one.
    fn describe(&self, _domain: &str, _name: &str) -> Option<serde_json::Value> {
        None
    }
    /// The names of the concepts the knowledge base has in `domain` (for did-you-mean hints).
    fn names(&self, _domain: &str) -> Vec<String> {
        Vec::new()
    }
}

/// Where an object's point lies with respect to a concept's region ([`Concepts::anchoring`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Anchoring {
    /// Inside the region, with this typicality in (0, 1].
    Member(f64),
    /// Outside it, with its graded typicality if the knowledge gives one.
    Outside(Option<f64>),
}

/// No concepts at all: every anchored predicate is reported missing. The CLI's source until a
/// knowledge base with concepts exists.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoConcepts;

impl Concepts for NoConcepts {
    fn has(&self, _: &str, _: &str) -> bool {
        false
    }
    fn membership(&self, _: &str, _: &str, _: &SceneObject) -> Option<f64> {
        None
    }
    fn motion_membership(&self, _: &str, _: &MotionPoint) -> Option<f64> {
        None
    }
}

/// The scene a query is asked in: the objects (and zones), and the observed motions if any.
#[derive(Debug, Clone, Default)]
pub struct Situation {
    /// The scene.
    pub scene: mimesis_core::scene::Scene,
    /// The simple motions of an observation, in temporal order (empty for a still scene).
    pub motions: Vec<MotionPoint>,
}
