//! Deterministic scenes from a seed: objects drawn from the catalog, placed in the arm's reach
//! without overlaps, with the objects a task needs.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::task::{zone_for_color, Goal, TaskSpec, ZONE_LAYOUT};
use crate::WorldError;
use mimesis_core::catalog::{self, COLORS, SHAPES};
use mimesis_core::geom::Superellipse;
use mimesis_core::scene::{Pose, Scene, SceneObject, Zone, SCHEMA_VERSION};

/// The x range every object lies in (its whole outline), metres: the arm's reach.
pub const REACH_X: (f64, f64) = (0.15, 1.05);
/// The y range every object lies in (its whole outline), metres: the arm's reach.
pub const REACH_Y: (f64, f64) = (0.12, 0.68);
/// The smallest gap between two objects' outlines in a generated scene, metres.
pub const MIN_GAP: f64 = 0.02;
/// The most objects a scene may ask for; more never fit with the gaps above.
pub const MAX_OBJECTS: usize = 30;

/// Random arrangements tried before a scene is refused as too crowded.
const ATTEMPTS: usize = 25;

/// Placement gap used to check that a `place_next_to` target spot exists, metres (the teacher
/// places with a gap of 1.2–3 cm).
pub const NEXT_TO_GAP_MAX: f64 = 0.03;

/// Extra clearance (metres) `line_up` scenes and the teacher's first step keep around the
/// row's third spot, so that the teacher's placement error in the first step never makes the
/// second impossible.
pub const LINE_UP_CLEARANCE: f64 = 0.008;

/// The catalog classes of one object (ground truth for tests and concept training).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ObjectClass {
    /// Object id (`o1`, …).
    pub id: String,
    /// Colour class name.
    pub color: String,
    /// Shape class name.
    pub shape: String,
}

/// A generated scene with its ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedScene {
    /// The scene (valid, physical: on the table, no overlaps).
    pub scene: Scene,
    /// The catalog classes of every object, in the scene's order.
    pub classes: Vec<ObjectClass>,
    /// Role name → object id, for the task's roles (empty without a task).
    pub roles: Vec<(String, String)>,
}

impl GeneratedScene {
    /// The id of the object filling a role.
    pub fn role(&self, name: &str) -> Option<&str> {
        self.roles.iter().find(|(r, _)| r == name).map(|(_, id)| id.as_str())
    }

    /// Index in `scene.objects` of the object filling a role.
    pub fn role_index(&self, name: &str) -> Option<usize> {
        let id = self.role(name)?;
        self.scene.objects.iter().position(|o| o.id == id)
    }
}

/// Whether two outlines are at least `gap` apart (cheap bounding-circle test first, the exact
/// outline gap only when the circles are close).
pub fn clear_of(a: &Superellipse, b: &Superellipse, gap: f64) -> bool {
    let centres = (a.x - b.x).hypot(a.y - b.y);
    centres - a.bounding_radius() - b.bounding_radius() >= gap || a.gap(b) >= gap
}

/// Whether a placed outline lies wholly in the arm's reach.
pub fn in_reach(s: &Superellipse) -> bool {
    let r = s.bounding_radius();
    if s.x - r >= REACH_X.0 && s.x + r <= REACH_X.1 && s.y - r >= REACH_Y.0 && s.y + r <= REACH_Y.1
    {
        return true;
    }
    let (lo, hi) = s.bounding_box();
    lo[0] >= REACH_X.0 && hi[0] <= REACH_X.1 && lo[1] >= REACH_Y.0 && hi[1] <= REACH_Y.1
}

/// Whether a placed outline keeps at least `gap` metres outside a zone (every outline point
/// outside the zone grown by `gap`, and the centre outside the zone).
pub fn clear_of_zone(s: &Superellipse, z: &Zone, gap: f64) -> bool {
    let grown = Zone { w: z.w + 2.0 * gap, h: z.h + 2.0 * gap, ..z.clone() };
    let far = (s.x - z.x).hypot(s.y - z.y) - s.bounding_radius() > 0.5 * z.w.hypot(z.h) + gap;
    far || (!z.contains(s.x, s.y) && s.outline(64).iter().all(|p| !grown.contains(p[0], p[1])))
}

/// Whether a placed outline lies wholly inside a zone, at least `margin` metres inside its
/// edges.
pub fn inside_zone(s: &Superellipse, z: &Zone, margin: f64) -> bool {
    let shrunk = Zone { w: z.w - 2.0 * margin, h: z.h - 2.0 * margin, ..z.clone() };
    shrunk.w > 0.0 && shrunk.h > 0.0 && s.outline(64).iter().all(|p| shrunk.contains(p[0], p[1]))
}

/// Where `moved` goes to continue a row `first`, `second` (`line_up`'s second step): on the
/// line from `first`'s centre through `second`'s, beyond `second`, its outline `gap` metres
/// from `second`'s, turned like `second`. `None` when that spot is out of reach or closer
/// than [`MIN_GAP`] + `clearance` to an object of `others`.
pub fn continue_row(
    moved: &SceneObject,
    first: &SceneObject,
    second: &SceneObject,
    others: &[&SceneObject],
    gap: f64,
    clearance: f64,
) -> Option<Pose> {
    let (dx, dy) = (second.pose.x - first.pose.x, second.pose.y - first.pose.y);
    let len = dx.hypot(dy);
    if len < 1e-9 {
        return None;
    }
    let (ux, uy) = (dx / len, dy / len);
    let r = second.superellipse();
    let place = |d: f64| Superellipse {
        x: second.pose.x + d * ux,
        y: second.pose.y + d * uy,
        theta: second.pose.theta,
        ..moved.superellipse()
    };
    let m = moved.superellipse();
    let dir = uy.atan2(ux);
    let hi = r.bounding_radius() + m.bounding_radius() + gap + 0.01;
    let guess = r.radius(dir - r.theta) + m.radius(dir - second.pose.theta) + gap;
    let d = distance_for_gap(&r, place, gap, guess, hi, Solve::Fast);
    let cand = place(d);
    let inside = {
        let m = clearance;
        let (lo_b, hi_b) = cand.bounding_box();
        in_reach(&cand)
            && (m == 0.0
                || (lo_b[0] >= REACH_X.0 + m
                    && hi_b[0] <= REACH_X.1 - m
                    && lo_b[1] >= REACH_Y.0 + m
                    && hi_b[1] <= REACH_Y.1 - m))
    };
    (inside && others.iter().all(|o| clear_of(&o.superellipse(), &cand, MIN_GAP + clearance)))
        .then_some(Pose { x: cand.x, y: cand.y, theta: cand.theta })
}

/// The places where `line_up`'s second role (`b`) may go next to the first (`a`) so that the
/// third (`c`) can then continue the row: next-to candidates (gap `gap`, parallel or crosswise
/// to `a`) clear of `others` and of `c`, whose continuation for `c` exists with a margin
/// (`clearance`, metres) for the teacher's placement error.
pub fn line_up_candidates(
    a: &SceneObject,
    b: &SceneObject,
    c: &SceneObject,
    others: &[&SceneObject],
    gap: f64,
    clearance: f64,
) -> Vec<Pose> {
    let rt = a.pose.theta;
    let mut blockers: Vec<&SceneObject> = others.to_vec();
    blockers.push(c);
    next_to_spots(b, a, &blockers, gap, &[rt, rt + std::f64::consts::FRAC_PI_2], Solve::Fast)
        .into_iter()
        .filter(|p| {
            let placed = SceneObject { pose: *p, ..b.clone() };
            let mut around: Vec<&SceneObject> = others.to_vec();
            around.push(a);
            around.push(&placed);
            continue_row(c, a, &placed, &around, NEXT_TO_GAP_MAX, clearance).is_some()
        })
        .collect()
}

/// The zones of a sorting scene: the zones of the roles' colours, plus (half of the time) one
/// unused zone of another colour, in [`ZONE_LAYOUT`] order.
fn sorting_zones(rng: &mut ChaCha8Rng, colors: &[&str]) -> Vec<Zone> {
    let unused: Vec<&str> =
        ZONE_LAYOUT.iter().map(|z| z.0).filter(|c| !colors.contains(c)).collect();
    let extra = (!unused.is_empty() && rng.gen_bool(0.5)).then(|| *unused.choose(rng).unwrap());
    ZONE_LAYOUT
        .iter()
        .filter(|(c, _, _)| colors.contains(c) || extra == Some(*c))
        .filter_map(|(c, _, _)| zone_for_color(c))
        .collect()
}

/// Where an object may be put next to a reference: for each side of the reference (along its
/// own ±u and ±v axes) and each object orientation of `orientations` (radians; the
/// reference's own θ puts it parallel), the pose whose outline is `gap` metres from the
/// reference's, kept when it is in reach and at least [`MIN_GAP`] from every object of
/// `others`. The object's shape is `obj`'s; its current pose is ignored.
pub fn next_to_candidates(
    obj: &SceneObject,
    reference: &SceneObject,
    others: &[&SceneObject],
    gap: f64,
    orientations: &[f64],
) -> Vec<Pose> {
    next_to_spots(obj, reference, others, gap, orientations, Solve::Bisect)
}

/// How the distance along a ray at which two outlines are a gap apart is found.
#[derive(Clone, Copy)]
enum Solve {
    /// 14 bisections of the bracket (what `place_next_to` has always used; kept so its
    /// demos stay byte-identical).
    Bisect,
    /// Newton-like steps from the radii along the ray, safeguarded by the bracket: 2–5
    /// outline gaps instead of 14 (`line_up`'s many candidate checks).
    Fast,
}

/// The distance `d` along a ray at which `fixed.gap(placed(d))` reaches `gap` (the gap grows
/// with `d`: both shapes are convex), searched in `[0, hi]`; never short of the gap by more
/// than 20 µm (`Fast`) or the bracket's 2⁻¹⁴ (`Bisect`).
fn distance_for_gap(
    fixed: &Superellipse,
    placed: impl Fn(f64) -> Superellipse,
    gap: f64,
    guess: f64,
    hi: f64,
    how: Solve,
) -> f64 {
    let (mut lo, mut hi) = (0.0, hi);
    match how {
        Solve::Bisect => {
            for _ in 0..14 {
                let mid = 0.5 * (lo + hi);
                if fixed.gap(&placed(mid)) < gap {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        }
        Solve::Fast => {
            let mut d = guess.clamp(lo, hi);
            for _ in 0..40 {
                // The gap's slope along the ray is at most 1, near 1 when the outlines face
                // each other along it: a unit-slope step lands close, from either side.
                let f = fixed.gap(&placed(d)) - gap;
                if (0.0..2e-5).contains(&f) {
                    return d;
                }
                if f < 0.0 {
                    lo = d;
                } else {
                    hi = d;
                }
                if hi - lo < 1e-6 {
                    return hi;
                }
                let step = d - f + if f < 0.0 { 1e-5 } else { 0.0 };
                d = if step > lo && step < hi { step } else { 0.5 * (lo + hi) };
            }
            hi
        }
    }
}

fn next_to_spots(
    obj: &SceneObject,
    reference: &SceneObject,
    others: &[&SceneObject],
    gap: f64,
    orientations: &[f64],
    how: Solve,
) -> Vec<Pose> {
    let r = reference.superellipse();
    let mut out = Vec::new();
    for (k, &theta) in (0..4).flat_map(|k| orientations.iter().map(move |t| (k, t))) {
        let dir = reference.pose.theta + k as f64 * std::f64::consts::FRAC_PI_2;
        let (s, c) = dir.sin_cos();
        let place = |d: f64| Superellipse {
            x: reference.pose.x + d * c,
            y: reference.pose.y + d * s,
            theta,
            ..obj.superellipse()
        };
        let o = obj.superellipse();
        let hi = r.bounding_radius() + o.bounding_radius() + gap + 0.01;
        let guess = r.radius(dir - r.theta) + o.radius(dir - theta) + gap;
        let cand = place(distance_for_gap(&r, place, gap, guess, hi, how));
        if in_reach(&cand) && others.iter().all(|o| clear_of(&o.superellipse(), &cand, MIN_GAP)) {
            out.push(Pose { x: cand.x, y: cand.y, theta: cand.theta });
        }
    }
    out
}

fn sample_object(
    rng: &mut ChaCha8Rng,
    id: String,
    color: &catalog::ColorClass,
    shape: &catalog::ShapeClass,
) -> SceneObject {
    let sh = shape.sample(rng);
    let theta = rng.gen_range(-std::f64::consts::FRAC_PI_2..std::f64::consts::FRAC_PI_2);
    SceneObject { id, shape: sh, pose: Pose { x: 0.0, y: 0.0, theta }, color: color.sample(rng) }
}

/// Tries to put `o` somewhere free: in reach, at least [`MIN_GAP`] from every placed object
/// and from the `keep_free` outlines.
fn place(
    rng: &mut ChaCha8Rng,
    o: &mut SceneObject,
    placed: &[SceneObject],
    keep_free: &[Superellipse],
    ok: impl Fn(&SceneObject) -> bool,
) -> bool {
    for _ in 0..400 {
        o.pose.x = rng.gen_range(REACH_X.0..REACH_X.1);
        o.pose.y = rng.gen_range(REACH_Y.0..REACH_Y.1);
        let s = o.superellipse();
        if in_reach(&s)
            && placed.iter().all(|p| clear_of(&p.superellipse(), &s, MIN_GAP))
            && keep_free.iter().all(|k| clear_of(k, &s, MIN_GAP))
            && ok(o)
        {
            return true;
        }
    }
    false
}

/// Generates a scene from `seed` for `task` with the step count of the seed
/// ([`TaskSpec::steps_for_seed`]); see [`generate_task_scene`].
pub fn generate_scene(
    seed: u64,
    distractors: usize,
    task: Option<&TaskSpec>,
) -> Result<GeneratedScene, WorldError> {
    generate_task_scene(seed, distractors, task.map(|t| (t, t.steps_for_seed(seed))))
}

/// Generates a scene from `seed`: `distractors` objects of random catalog classes, plus, with a
/// task and its step count, one object for each role the task needs for that many steps
/// (placed first, ids `o1`, `o2`, … in role order; distractors never share a role's colour and
/// shape). Every object lies in the arm's reach ([`REACH_X`], [`REACH_Y`]), at least
/// [`MIN_GAP`] from every other; with a task, the scene leaves the task doable:
/// `place_next_to`'s object starts at least 12 cm from the reference and a free spot next to
/// the reference exists; `place_at`'s goal pose is free and at least 20 cm from the object's
/// start; `line_up`'s `B` and `C` start at least 12 cm from `A` (and `C` 6 cm from `B`), and a
/// spot next to `A` exists from which the row can be continued; `sort_by_color`'s scene has
/// the zones its objects need (plus, half of the time, one unused), every object starts at
/// least [`MIN_GAP`] outside every zone, and each role's object at least 18 cm (centre to
/// centre) from its own zone. The step count must pass [`TaskSpec::check_steps`].
pub fn generate_task_scene(
    seed: u64,
    distractors: usize,
    task: Option<(&TaskSpec, usize)>,
) -> Result<GeneratedScene, WorldError> {
    if let Some((t, n)) = task {
        t.check_steps(n)?;
    }
    let roles = task.map(|(t, n)| t.roles_for(n)).unwrap_or(&[]);
    let task = task.map(|(t, _)| t);
    let requested = distractors + roles.len();
    if requested > MAX_OBJECTS {
        return Err(WorldError::CannotPlace {
            requested,
            reason: crate::PlaceProblem::TooMany(MAX_OBJECTS),
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    let pairs: Vec<(&catalog::ColorClass, &catalog::ShapeClass)> = COLORS
        .iter()
        .flat_map(|c| SHAPES.iter().map(move |s| (c, s)))
        .filter(|(c, s)| !roles.iter().any(|r| r.color == c.name && r.shape == s.name))
        .collect();
    let sorting = task.is_some_and(|t| t.goal == Goal::SortByColor);
    let zones = if sorting {
        let colors: Vec<&str> = roles.iter().map(|r| r.color).collect();
        sorting_zones(&mut rng, &colors)
    } else {
        Vec::new()
    };
    let off_zones = |o: &SceneObject| {
        let s = o.superellipse();
        zones.iter().all(|z| clear_of_zone(&s, z, MIN_GAP))
    };
    'attempt: for _attempt in 0..ATTEMPTS {
        let mut objects: Vec<SceneObject> = Vec::new();
        let mut classes = Vec::new();
        let keep_free: Vec<Superellipse> = Vec::new();
        for (i, r) in roles.iter().enumerate() {
            let color = catalog::color(r.color).expect("roles name catalog colours");
            let shape = catalog::shape(r.shape).expect("roles name catalog shapes");
            let mut o = sample_object(&mut rng, format!("o{}", i + 1), color, shape);
            let ok = |o: &SceneObject| match (task.map(|t| t.goal), i) {
                (Some(Goal::NextTo), 1) => objects[0].superellipse().gap(&o.superellipse()) >= 0.12,
                (Some(Goal::At(g)), 0) => {
                    (o.pose.x - g.x).hypot(o.pose.y - g.y) >= 0.20 && {
                        let at =
                            Superellipse { x: g.x, y: g.y, theta: g.theta, ..o.superellipse() };
                        in_reach(&at)
                    }
                }
                (Some(Goal::LineUp), 1) => objects[0].superellipse().gap(&o.superellipse()) >= 0.12,
                (Some(Goal::LineUp), 2) => {
                    objects[0].superellipse().gap(&o.superellipse()) >= 0.12
                        && objects[1].superellipse().gap(&o.superellipse()) >= 0.06
                }
                (Some(Goal::SortByColor), _) => {
                    off_zones(o)
                        && zone_for_color(r.color)
                            .is_some_and(|z| (o.pose.x - z.x).hypot(o.pose.y - z.y) >= 0.18)
                }
                _ => true,
            };
            if !place(&mut rng, &mut o, &objects, &keep_free, ok) {
                continue 'attempt;
            }
            objects.push(o);
            classes.push(ObjectClass {
                id: format!("o{}", i + 1),
                color: r.color.into(),
                shape: r.shape.into(),
            });
        }
        // Space the goal needs stays free of distractors.
        let mut keep_free = keep_free;
        if let Some(t) = task {
            match t.goal {
                Goal::At(g) => keep_free.push(Superellipse {
                    x: g.x,
                    y: g.y,
                    theta: g.theta,
                    ..objects[0].superellipse()
                }),
                Goal::NextTo | Goal::LineUp | Goal::SortByColor => {}
            }
        }
        for k in 0..distractors {
            let (color, shape) = *pairs.choose(&mut rng).expect("the catalog is not empty");
            let id = format!("o{}", roles.len() + k + 1);
            let mut o = sample_object(&mut rng, id.clone(), color, shape);
            if !place(&mut rng, &mut o, &objects, &keep_free, |o| !sorting || off_zones(o)) {
                continue 'attempt;
            }
            objects.push(o);
            classes.push(ObjectClass { id, color: color.name.into(), shape: shape.name.into() });
        }
        if let Some(Goal::NextTo) = task.map(|t| t.goal) {
            let others: Vec<&SceneObject> = objects[2..].iter().collect();
            if next_to_candidates(
                &objects[0],
                &objects[1],
                &others,
                NEXT_TO_GAP_MAX,
                &[objects[1].pose.theta],
            )
            .is_empty()
            {
                continue 'attempt;
            }
        }
        if let Some(Goal::LineUp) = task.map(|t| t.goal) {
            let others: Vec<&SceneObject> = objects[3..].iter().collect();
            let c = line_up_candidates(
                &objects[0],
                &objects[1],
                &objects[2],
                &others,
                NEXT_TO_GAP_MAX,
                LINE_UP_CLEARANCE,
            );
            if c.is_empty() {
                continue 'attempt;
            }
        }
        let role_ids = roles
            .iter()
            .enumerate()
            .map(|(i, r)| (r.name.to_string(), format!("o{}", i + 1)))
            .collect();
        let scene = Scene { version: SCHEMA_VERSION, objects, zones: zones.clone() };
        return Ok(GeneratedScene { scene, classes, roles: role_ids });
    }
    Err(WorldError::CannotPlace { requested, reason: crate::PlaceProblem::NoArrangement(ATTEMPTS) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task;
    use mimesis_core::scene::Strictness;
    use std::path::Path;

    #[test]
    fn scenes_are_physical_in_reach_and_classed() {
        for seed in 0..20 {
            let g = generate_scene(seed, 5, Some(task::task("place_next_to").unwrap())).unwrap();
            g.scene.validate(Path::new("gen"), Strictness::Physical).unwrap();
            assert_eq!(g.scene.objects.len(), 7);
            for (o, c) in g.scene.objects.iter().zip(&g.classes) {
                assert_eq!(o.id, c.id);
                assert!(in_reach(&o.superellipse()));
                assert!(catalog::color(&c.color).unwrap().contains(o.color));
                assert!(catalog::shape(&c.shape).unwrap().contains(o.shape));
            }
            for (i, a) in g.scene.objects.iter().enumerate() {
                for b in &g.scene.objects[..i] {
                    assert!(a.superellipse().gap(&b.superellipse()) >= MIN_GAP - 1e-9);
                }
            }
            assert_eq!(g.classes[0].color, "yellow");
            assert_eq!(g.classes[1].color, "red");
            let unique = g.classes.iter().filter(|c| c.color == "yellow" && c.shape == "rectangle");
            assert_eq!(unique.count(), 1);
        }
    }

    #[test]
    fn deterministic_per_seed() {
        let t = task::task("place_at").unwrap();
        assert_eq!(generate_scene(9, 4, Some(t)).unwrap(), generate_scene(9, 4, Some(t)).unwrap());
        assert_ne!(generate_scene(9, 4, Some(t)).unwrap(), generate_scene(10, 4, Some(t)).unwrap());
    }

    #[test]
    fn too_many_objects_is_an_error() {
        assert!(matches!(generate_scene(1, 31, None), Err(WorldError::CannotPlace { .. })));
        assert!(matches!(generate_scene(1, 30, None), Ok(_) | Err(WorldError::CannotPlace { .. })));
        assert!(generate_scene(1, 12, None).is_ok());
    }
}
