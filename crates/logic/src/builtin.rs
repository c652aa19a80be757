//! The engine's own predicates and actions: always there, they look like any other.

use mimesis_core::geom::Superellipse;

/// Default threshold of `near/2`: outline gap under 5 cm.
pub const NEAR_GAP: f64 = 0.05;

/// A built-in predicate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Builtin {
    /// `object(X)`: X is an object of the scene.
    Object,
    /// `motion(M)`: M is a simple motion of the observation (`m1`, `m2`, …).
    Motion,
    /// `before(M1, M2)`: motion M1 ends no later than M2 starts (M1 earlier in the sequence).
    Before,
    /// `near(X, Y)`: distinct objects whose outlines are less than 5 cm apart.
    Near,
    /// `on(X, Y)`: X's centre lies inside Y's outline and X is the smaller (X rests on Y).
    On,
    /// `in_zone(X, Z)`: X's centre lies in the scene zone Z.
    InZone,
    /// `zone(Z)`: Z is a zone of the scene.
    Zone,
    /// `left_of(X, Y)`: X's centre has a smaller table x than Y's (the robot's left).
    LeftOf,
    /// `right_of(X, Y)`: X's centre has a larger table x than Y's.
    RightOf,
    /// `in_front_of(X, Y)`: X is closer to the robot (smaller table y) than Y.
    InFrontOf,
    /// `behind(X, Y)`: X is farther from the robot (larger table y) than Y.
    Behind,
    /// `distance(X, Y, D)`: D is the distance between the centres of X and Y, metres.
    Distance,
    /// `gap(X, Y, D)`: D is the gap between the outlines of X and Y, metres (0 if touching).
    Gap,
    /// `offset(X, Y, Dx, Dy)`: Y's centre minus X's centre in the table frame, metres.
    Offset,
    /// `width(X, W)`: X's smaller extent, 2b, metres (what the gripper must open to).
    Width,
    /// `length(X, L)`: X's larger extent, 2a, metres.
    Length,
}

/// Every built-in with its name and arity.
pub const BUILTINS: [(Builtin, &str, usize); 16] = [
    (Builtin::Object, "object", 1),
    (Builtin::Motion, "motion", 1),
    (Builtin::Before, "before", 2),
    (Builtin::Near, "near", 2),
    (Builtin::On, "on", 2),
    (Builtin::InZone, "in_zone", 2),
    (Builtin::Zone, "zone", 1),
    (Builtin::LeftOf, "left_of", 2),
    (Builtin::RightOf, "right_of", 2),
    (Builtin::InFrontOf, "in_front_of", 2),
    (Builtin::Behind, "behind", 2),
    (Builtin::Distance, "distance", 3),
    (Builtin::Gap, "gap", 3),
    (Builtin::Offset, "offset", 4),
    (Builtin::Width, "width", 2),
    (Builtin::Length, "length", 2),
];

impl Builtin {
    /// Whether the relation is stored as facts per scene (sparse: object, motion, near, …)
    /// rather than computed when asked (dense: left_of, distance, …).
    pub fn materialised(self) -> bool {
        matches!(
            self,
            Builtin::Object
                | Builtin::Motion
                | Builtin::Before
                | Builtin::Near
                | Builtin::On
                | Builtin::InZone
                | Builtin::Zone
        )
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        BUILTINS.iter().find(|b| b.0 == self).map(|b| b.1).unwrap_or("?")
    }

    /// Its arity.
    pub fn arity(self) -> usize {
        BUILTINS.iter().find(|b| b.0 == self).map(|b| b.2).unwrap_or(0)
    }

    /// The built-in of this name, if any.
    pub fn by_name(name: &str) -> Option<(Builtin, usize)> {
        BUILTINS.iter().find(|b| b.1 == name).map(|b| (b.0, b.2))
    }
}

/// Whether the dense pairwise built-in holds between two objects.
pub fn pair_holds(b: Builtin, x: &Superellipse, y: &Superellipse) -> bool {
    match b {
        Builtin::LeftOf => x.x < y.x,
        Builtin::RightOf => x.x > y.x,
        Builtin::InFrontOf => x.y < y.y,
        Builtin::Behind => x.y > y.y,
        _ => false,
    }
}

/// `on(X, Y)` from two outlines.
pub fn on_holds(x: &Superellipse, y: &Superellipse) -> bool {
    y.contains(x.x, x.y) && x.area() < y.area()
}

/// The metric value of `distance` or `gap` between two outlines, metres.
pub fn metric(b: Builtin, x: &Superellipse, y: &Superellipse) -> f64 {
    match b {
        Builtin::Gap => x.gap(y),
        _ => (x.x - y.x).hypot(x.y - y.y),
    }
}

/// The value of a unary measuring built-in (`width`, `length`), metres.
pub fn measure(b: Builtin, x: &Superellipse) -> f64 {
    match b {
        Builtin::Width => 2.0 * x.a.min(x.b),
        _ => 2.0 * x.a.max(x.b),
    }
}

/// Whether the built-in is about one object (`width`, `length`) rather than a pair.
pub fn unary(b: Builtin) -> bool {
    matches!(b, Builtin::Width | Builtin::Length)
}

/// A primitive action of the plan language: name and accepted arities.
pub const PRIMITIVES: [(&str, &[usize], &str); 6] = [
    ("reach", &[1], "reach(Obj)"),
    ("grasp", &[1], "grasp(Obj)"),
    ("release", &[1], "release(Obj)"),
    ("transfer_relative", &[2, 5], "transfer_relative(Obj, Ref[, Dx, Dy, Dtheta])"),
    ("transfer_absolute", &[4], "transfer_absolute(Obj, X, Y, Theta)"),
    ("transfer_zone", &[2], "transfer_zone(Obj, Zone)"),
];
