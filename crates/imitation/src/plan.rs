//! Plans in primitive actions, and the conceptual-space simulation of a plan before it runs
//! (the paper's future work): the scene predicted after each step, checked for sense.

use std::fmt;

use mimesis_core::geom::angle_diff_mod;
use mimesis_core::scene::{Pose, Scene, SceneObject, Zone, TABLE_LENGTH, TABLE_WIDTH};

use super::geometry::resolve_offset;
use mimesis_logic::answer::{PrimitiveStep, StepArg};

/// A primitive action of a plan, with its arguments resolved to object ids and numbers.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Move the open hand above the object.
    Reach(String),
    /// Close the hand on the object (reactive: until contact).
    Grasp(String),
    /// Carry the held object next to the reference object: to the offset `(dx, dy, dθ)` in the
    /// reference's frame (metres, radians), or, without an offset, beside the reference (see
    /// [`default_offset`]).
    TransferRelative {
        /// The carried object.
        object: String,
        /// The reference object.
        reference: String,
        /// Offset in the reference's frame.
        offset: Option<[f64; 3]>,
    },
    /// Carry the held object to an absolute table pose.
    TransferAbsolute {
        /// The carried object.
        object: String,
        /// Target pose, table frame.
        pose: Pose,
    },
    /// Carry the held object into a zone of the scene: to `pose` when given (a spot chosen
    /// by the planner), else to the first free spot [`zone_spots`] gives.
    TransferZone {
        /// The carried object.
        object: String,
        /// The zone's id.
        zone: String,
        /// The spot, table frame.
        pose: Option<Pose>,
    },
    /// Open the hand, setting the object down.
    Release(String),
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Action::Reach(o) => write!(f, "reach({o})"),
            Action::Grasp(o) => write!(f, "grasp({o})"),
            Action::TransferRelative { object, reference, offset } => {
                if let Some(offset) = offset {
                    write!(
                        f,
                        "transfer_relative({object}, {reference}, {:.3}, {:.3}, {:.3})",
                        offset[0], offset[1], offset[2]
                    )
                } else {
                    write!(f, "transfer_relative({object}, {reference})")
                }
            }
            Action::TransferAbsolute { object, pose } => write!(
                f,
                "transfer_absolute({object}, {:.3}, {:.3}, {:.3})",
                pose.x, pose.y, pose.theta
            ),
            Action::TransferZone { object, zone, .. } => {
                write!(f, "transfer_zone({object}, {zone})")
            }
            Action::Release(o) => write!(f, "release({o})"),
        }
    }
}

/// Gap (metres) between the outlines of an object placed next to a reference without an
/// explicit offset.
pub const NEXT_TO_GAP: f64 = 0.02;

/// Where `transfer_relative(Obj, Ref)` without an offset puts the object: beside the
/// reference, across its minor axis on the side the object comes from, turned parallel to it,
/// with [`NEXT_TO_GAP`] between the outlines.
pub fn default_offset(obj: &SceneObject, reference: &SceneObject) -> [f64; 3] {
    let (_, v) = reference.superellipse().to_local(obj.pose.x, obj.pose.y);
    let side = if v < 0.0 { -1.0 } else { 1.0 };
    [0.0, side * (reference.shape.b + obj.shape.b + NEXT_TO_GAP), 0.0]
}

/// Minimum gap (metres) a placed object must keep from every other object.
pub const PLACEMENT_CLEARANCE: f64 = 0.003;

/// Spacing (metres) of the grid of candidate spots inside a zone.
pub const ZONE_GRID: f64 = 0.01;
/// Spots [`zone_spots`] gives per orientation (the planner tries them in turn).
pub const ZONE_SPOTS_PER_TURN: usize = 6;
/// Margin (metres) kept between a placed object's outline and a zone's border.
pub const ZONE_MARGIN: f64 = 0.005;

fn zone_list(scene: &Scene) -> String {
    if scene.zones.is_empty() {
        "none".into()
    } else {
        scene.zones.iter().map(|z| z.id.as_str()).collect::<Vec<_>>().join(", ")
    }
}

/// Whether `obj` put at `pose` lies wholly inside zone `z`, [`ZONE_MARGIN`] from its border.
pub fn fits_in_zone(obj: &SceneObject, pose: Pose, z: &Zone) -> bool {
    let mut o = obj.clone();
    o.pose = pose;
    let shrunk = Zone { w: z.w - 2.0 * ZONE_MARGIN, h: z.h - 2.0 * ZONE_MARGIN, ..z.clone() };
    shrunk.w > 0.0
        && shrunk.h > 0.0
        && o.superellipse().outline(72).iter().all(|p| shrunk.contains(p[0], p[1]))
}

/// The free spots of zone `z` for `obj`, best first: the object wholly inside the zone
/// ([`fits_in_zone`]), on the table and [`PLACEMENT_CLEARANCE`] clear of every other object;
/// orientations with the least turn first (the object's own, then the zone's axes, a quarter
/// turn apart, nearest the object's first), spots nearest the zone's centre first, on a
/// [`ZONE_GRID`] grid, at most [`ZONE_SPOTS_PER_TURN`] per orientation. Empty when nothing
/// fits.
pub fn zone_spots(scene: &Scene, obj: &SceneObject, z: &Zone) -> Vec<Pose> {
    use std::f64::consts::FRAC_PI_2;
    let mut thetas = vec![obj.pose.theta];
    let period = obj.superellipse().symmetry_period().unwrap_or(std::f64::consts::TAU);
    let mut axes: Vec<f64> = (0..4).map(|k| z.theta + k as f64 * FRAC_PI_2).collect();
    axes.sort_by(|a, b| {
        angle_diff_mod(*a, obj.pose.theta, period).total_cmp(&angle_diff_mod(
            *b,
            obj.pose.theta,
            period,
        ))
    });
    for t in axes {
        if thetas.iter().all(|u| angle_diff_mod(*u, t, period) > 1e-6) {
            thetas.push(mimesis_core::geom::wrap_angle(t));
        }
    }
    let (nu, nv) = ((z.w / 2.0 / ZONE_GRID).floor() as i64, (z.h / 2.0 / ZONE_GRID).floor() as i64);
    let mut offsets: Vec<(f64, f64)> = Vec::new();
    for i in -nu..=nu {
        for j in -nv..=nv {
            offsets.push((i as f64 * ZONE_GRID, j as f64 * ZONE_GRID));
        }
    }
    offsets.sort_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)));
    let (s, c) = z.theta.sin_cos();
    let others: Vec<_> =
        scene.objects.iter().filter(|o| o.id != obj.id).map(|o| o.superellipse()).collect();
    let mut out = Vec::new();
    for &theta in &thetas {
        let mut found = 0;
        for &(u, v) in &offsets {
            if found == ZONE_SPOTS_PER_TURN {
                break;
            }
            let pose = Pose { x: z.x + c * u - s * v, y: z.y + s * u + c * v, theta };
            if !fits_in_zone(obj, pose, z) {
                continue;
            }
            let mut placed = obj.clone();
            placed.pose = pose;
            let (lo, hi) = placed.superellipse().bounding_box();
            if lo[0] < 0.0 || lo[1] < 0.0 || hi[0] > TABLE_LENGTH || hi[1] > TABLE_WIDTH {
                continue;
            }
            let se = placed.superellipse();
            if others.iter().all(|o| se.gap(o) >= PLACEMENT_CLEARANCE) {
                out.push(pose);
                found += 1;
            }
        }
    }
    out
}

/// Why a plan does not make sense in its scene.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The plan names an object the scene lacks.
    #[error("step {step} ({action}): no object {object} in the scene")]
    UnknownObject {
        /// 1-based step.
        step: usize,
        /// The action.
        action: String,
        /// The missing id.
        object: String,
    },
    /// An action on an object the hand does not hold (or grasping while holding another).
    #[error("step {step} ({action}): {reason}")]
    Sequence {
        /// 1-based step.
        step: usize,
        /// The action.
        action: String,
        /// Why.
        reason: String,
    },
    /// The target leaves the object (partly) off the table.
    #[error("step {step} ({action}): the target ({x:.3}, {y:.3}) puts {object} off the table")]
    OffTable {
        /// 1-based step.
        step: usize,
        /// The action.
        action: String,
        /// The object.
        object: String,
        /// Target x.
        x: f64,
        /// Target y.
        y: f64,
    },
    /// The zone is not among the scene's zones.
    #[error("step {step} ({action}): no zone {zone} in the scene (zones: {known})")]
    UnknownZone {
        /// 1-based step.
        step: usize,
        /// The action.
        action: String,
        /// The zone asked for.
        zone: String,
        /// The scene's zones, comma-separated (or "none").
        known: String,
    },
    /// No free spot in the zone holds the object.
    #[error("step {step} ({action}): no free spot in {zone} holds {object}")]
    ZoneFull {
        /// 1-based step.
        step: usize,
        /// The action.
        action: String,
        /// The object.
        object: String,
        /// The zone.
        zone: String,
    },
    /// A spot given for a zone transfer lies outside the zone.
    #[error(
        "step {step} ({action}): the spot ({x:.3}, {y:.3}) does not hold {object} inside {zone}"
    )]
    OutsideZone {
        /// 1-based step.
        step: usize,
        /// The action.
        action: String,
        /// The object.
        object: String,
        /// The zone.
        zone: String,
        /// Spot x.
        x: f64,
        /// Spot y.
        y: f64,
    },
    /// The placed object would overlap another.
    #[error("step {step} ({action}): {object} would land on {other} (gap {gap_mm:.1} mm)")]
    Collision {
        /// 1-based step.
        step: usize,
        /// The action.
        action: String,
        /// The placed object.
        object: String,
        /// The object in the way.
        other: String,
        /// The gap, millimetres (0 when overlapping).
        gap_mm: f64,
    },
}

/// One transfer of a plan: the object, where it was and where it goes.
#[derive(Debug, Clone, PartialEq)]
pub struct Transfer {
    /// The object.
    pub object: String,
    /// Its pose before.
    pub from: Pose,
    /// Its target pose.
    pub to: Pose,
}

/// The result of simulating a plan: the transfers and the scene after each action.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Every transfer, in order.
    pub transfers: Vec<Transfer>,
    /// The scene after each action (same length as the plan).
    pub scenes: Vec<Scene>,
}

impl Prediction {
    /// The scene predicted at the end of the plan.
    pub fn final_scene<'a>(&'a self, initial: &'a Scene) -> &'a Scene {
        self.scenes.last().unwrap_or(initial)
    }
}

fn find<'a>(
    scene: &'a Scene,
    id: &str,
    step: usize,
    a: &Action,
) -> Result<&'a SceneObject, PlanError> {
    scene.object(id).ok_or_else(|| PlanError::UnknownObject {
        step,
        action: a.to_string(),
        object: id.to_string(),
    })
}

/// Where transfer `a` (step `step`, 1-based) of `obj` goes in the scene `cur` the plan has
/// reached: a relative offset resolved against the reference as it is there, an absolute pose,
/// or a zone's given spot (which must hold the object inside the zone) or first free spot.
fn transfer_target(
    cur: &Scene,
    obj: &SceneObject,
    a: &Action,
    step: usize,
) -> Result<Pose, PlanError> {
    match a {
        Action::TransferRelative { reference, offset, .. } => {
            let r = find(cur, reference, step, a)?;
            let off = offset.unwrap_or_else(|| default_offset(obj, r));
            let (x, y, theta) = resolve_offset(r, off);
            Ok(Pose { x, y, theta })
        }
        Action::TransferAbsolute { pose, .. } => Ok(*pose),
        Action::TransferZone { object, zone, pose } => {
            let z =
                cur.zones.iter().find(|z| z.id == *zone).ok_or_else(|| PlanError::UnknownZone {
                    step,
                    action: a.to_string(),
                    zone: zone.clone(),
                    known: zone_list(cur),
                })?;
            match pose {
                Some(p) if !fits_in_zone(obj, *p, z) => Err(PlanError::OutsideZone {
                    step,
                    action: a.to_string(),
                    object: object.clone(),
                    zone: zone.clone(),
                    x: p.x,
                    y: p.y,
                }),
                Some(p) => Ok(*p),
                None => {
                    zone_spots(cur, obj, z).into_iter().next().ok_or_else(|| PlanError::ZoneFull {
                        step,
                        action: a.to_string(),
                        object: object.clone(),
                        zone: zone.clone(),
                    })
                }
            }
        }
        Action::Reach(_) | Action::Grasp(_) | Action::Release(_) => {
            unreachable!("only transfers have a target")
        }
    }
}

/// Checks that `obj` set down at `to` (by action `a`, step `step`) lies on the table and
/// [`PLACEMENT_CLEARANCE`] clear of every other object of `cur`.
fn check_placement(
    cur: &Scene,
    obj: &SceneObject,
    to: Pose,
    a: &Action,
    step: usize,
) -> Result<(), PlanError> {
    let mut placed = obj.clone();
    placed.pose = to;
    let (lo, hi) = placed.superellipse().bounding_box();
    if lo[0] < 0.0 || lo[1] < 0.0 || hi[0] > TABLE_LENGTH || hi[1] > TABLE_WIDTH {
        return Err(PlanError::OffTable {
            step,
            action: a.to_string(),
            object: obj.id.clone(),
            x: to.x,
            y: to.y,
        });
    }
    let se = placed.superellipse();
    for other in cur.objects.iter().filter(|o| o.id != obj.id) {
        let gap = se.gap(&other.superellipse());
        if gap < PLACEMENT_CLEARANCE {
            return Err(PlanError::Collision {
                step,
                action: a.to_string(),
                object: obj.id.clone(),
                other: other.id.clone(),
                gap_mm: gap * 1000.0,
            });
        }
    }
    Ok(())
}

/// Simulates a plan on a scene in the conceptual space: checks that each action applies to
/// what the hand holds (a plan ending with the object still held releases it at its target), that every placement stays on the table and clear of other objects,
/// and returns the predicted scenes. Nothing moves in the world.
pub fn predict(scene: &Scene, plan: &[Action]) -> Result<Prediction, PlanError> {
    let mut cur = scene.clone();
    let mut held: Option<String> = None;
    let mut transfers = Vec::new();
    let mut scenes = Vec::new();
    for (i, a) in plan.iter().enumerate() {
        let step = i + 1;
        let seq = |reason: String| PlanError::Sequence { step, action: a.to_string(), reason };
        match a {
            Action::Reach(o) => {
                find(&cur, o, step, a)?;
                if held.is_some() {
                    return Err(seq("the hand must be empty to reach".into()));
                }
            }
            Action::Grasp(o) => {
                find(&cur, o, step, a)?;
                if let Some(h) = &held {
                    return Err(seq(format!("the hand already holds {h}")));
                }
                held = Some(o.clone());
            }
            Action::Release(o) => {
                find(&cur, o, step, a)?;
                if held.as_deref() != Some(o) {
                    return Err(seq(format!("the hand does not hold {o}")));
                }
                held = None;
            }
            Action::TransferRelative { object, .. }
            | Action::TransferAbsolute { object, .. }
            | Action::TransferZone { object, .. } => {
                let obj = find(&cur, object, step, a)?.clone();
                if held.as_deref() != Some(object) {
                    return Err(seq(format!("the hand does not hold {object}")));
                }
                let to = transfer_target(&cur, &obj, a, step)?;
                check_placement(&cur, &obj, to, a, step)?;
                transfers.push(Transfer { object: object.clone(), from: obj.pose, to });
                for o in cur.objects.iter_mut().filter(|o| o.id == *object) {
                    o.pose = to;
                }
            }
        }
        scenes.push(cur.clone());
    }
    // A plan may end with the object in the hand (the paper's plans end with the transfer):
    // the arm's pick-and-place releases it at the target, so nothing more is predicted.
    let _ = held;
    Ok(Prediction { transfers, scenes })
}

/// Position (metres) and orientation (radians) tolerances of the goal check.
pub const GOAL_TOLERANCE: (f64, f64) = (0.01, 10.0 * std::f64::consts::PI / 180.0);

/// Whether the object `id` of `scene` lies within 1 cm and 10° (modulo its shape's symmetry)
/// of `target`; returns the errors `(metres, radians)` too.
pub fn goal_holds(scene: &Scene, id: &str, target: Pose) -> Option<(bool, f64, f64)> {
    let o = scene.object(id)?;
    let d = (o.pose.x - target.x).hypot(o.pose.y - target.y);
    let r = o
        .superellipse()
        .symmetry_period()
        .map_or(0.0, |p| angle_diff_mod(o.pose.theta, target.theta, p));
    Some((d <= GOAL_TOLERANCE.0 && r <= GOAL_TOLERANCE.1, d, r))
}

/// Whether the object `id` of `scene` has its centre inside the scene's zone `zone` (the
/// logic's `in_zone/2`); `None` when the object or the zone is missing.
pub fn in_zone(scene: &Scene, id: &str, zone: &str) -> Option<bool> {
    let o = scene.object(id)?;
    let z = scene.zones.iter().find(|z| z.id == zone)?;
    Some(z.contains(o.pose.x, o.pose.y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Shape};

    fn obj(id: &str, x: f64, y: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a: 0.05, b: 0.025, m: 6.0 },
            pose: Pose { x, y, theta: 0.0 },
            color: Hsv { h: 55.0, s: 0.9, v: 0.9 },
        }
    }

    fn scene() -> Scene {
        Scene {
            objects: vec![obj("o1", 0.3, 0.3), obj("o2", 0.8, 0.4), obj("o3", 0.8, 0.55)],
            ..Default::default()
        }
    }

    fn pick_place(o: &str, to: Action) -> Vec<Action> {
        vec![Action::Reach(o.into()), Action::Grasp(o.into()), to, Action::Release(o.into())]
    }

    #[test]
    fn predicts_a_relative_transfer() {
        let plan = pick_place(
            "o1",
            Action::TransferRelative {
                object: "o1".into(),
                reference: "o2".into(),
                offset: Some([0.0, -0.08, 0.0]),
            },
        );
        let p = predict(&scene(), &plan).unwrap();
        let end = p.final_scene(&scene()).object("o1").unwrap().pose;
        assert!((end.x - 0.8).abs() < 1e-12 && (end.y - 0.32).abs() < 1e-12);
        let (ok, d, _) =
            goal_holds(p.final_scene(&scene()), "o1", Pose { x: 0.805, y: 0.32, theta: 0.0 })
                .unwrap();
        assert!(ok && (d - 0.005).abs() < 1e-9);
    }

    fn bin() -> Zone {
        Zone { id: "red_bin".into(), x: 0.5, y: 0.55, w: 0.16, h: 0.16, theta: 0.3 }
    }

    #[test]
    fn a_zone_transfer_finds_a_free_spot_inside() {
        let mut sc = scene();
        sc.zones.push(bin());
        let zt = Action::TransferZone { object: "o1".into(), zone: "red_bin".into(), pose: None };
        let p = predict(&sc, &pick_place("o1", zt.clone())).unwrap();
        let end = p.final_scene(&sc);
        assert_eq!(in_zone(end, "o1", "red_bin"), Some(true));
        let o = end.object("o1").unwrap();
        assert!(fits_in_zone(o, o.pose, &sc.zones[0]));
        // The object keeps its orientation (least turn) and sits at the centre.
        assert!((o.pose.x - 0.5).abs() < 1e-9 && o.pose.theta.abs() < 1e-9, "{:?}", o.pose);
        // A second object in the zone's middle: the spot moves aside, still inside and clear.
        sc.objects.push(SceneObject {
            shape: Shape { a: 0.02, b: 0.02, m: 2.0 },
            pose: Pose { x: 0.5, y: 0.55, theta: 0.3 },
            ..obj("o4", 0.0, 0.0)
        });
        let spots = zone_spots(&sc, sc.object("o1").unwrap(), &sc.zones[0]);
        assert!(!spots.is_empty());
        for s in &spots {
            let mut o = sc.object("o1").unwrap().clone();
            o.pose = *s;
            assert!(fits_in_zone(&o, *s, &sc.zones[0]));
            assert!(
                o.superellipse().gap(&sc.object("o4").unwrap().superellipse())
                    >= PLACEMENT_CLEARANCE
            );
        }
        // A zone too small, a zone missing, a spot outside.
        let mut tiny = sc.clone();
        tiny.zones[0].w = 0.05;
        assert!(matches!(
            predict(&tiny, &pick_place("o1", zt.clone())),
            Err(PlanError::ZoneFull { step: 3, .. })
        ));
        let none = scene();
        assert!(matches!(
            predict(&none, &pick_place("o1", zt)),
            Err(PlanError::UnknownZone { .. })
        ));
        let outside = Action::TransferZone {
            object: "o1".into(),
            zone: "red_bin".into(),
            pose: Some(Pose { x: 0.2, y: 0.6, theta: 0.0 }),
        };
        assert!(matches!(
            predict(&sc, &pick_place("o1", outside)),
            Err(PlanError::OutsideZone { .. })
        ));
    }

    #[test]
    fn refuses_collisions_off_table_and_bad_sequences() {
        let onto = pick_place(
            "o1",
            Action::TransferRelative {
                object: "o1".into(),
                reference: "o2".into(),
                offset: Some([0.0, 0.11, 0.0]),
            },
        );
        assert!(
            matches!(predict(&scene(), &onto), Err(PlanError::Collision { ref other, .. }) if other == "o3")
        );
        let off = pick_place(
            "o1",
            Action::TransferAbsolute {
                object: "o1".into(),
                pose: Pose { x: 1.19, y: 0.4, theta: 0.0 },
            },
        );
        assert!(matches!(predict(&scene(), &off), Err(PlanError::OffTable { step: 3, .. })));
        let seq = vec![Action::Release("o1".into())];
        assert!(matches!(predict(&scene(), &seq), Err(PlanError::Sequence { step: 1, .. })));
        let unknown = vec![Action::Reach("o9".into())];
        assert!(matches!(predict(&scene(), &unknown), Err(PlanError::UnknownObject { .. })));
    }
}

/// Why a step of the logic's instantiated plan is not a primitive action imitation can run
/// (the logic checks the primitives' names and arities when it loads the rules; the kinds of
/// the arguments are known only once they are bound).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("plan step {text:?}: {problem}")]
pub struct ActionError {
    /// The step as text, e.g. `transfer_absolute(o1, o2, 0.4, 0)`.
    pub text: String,
    /// What is wrong with it.
    pub problem: ActionProblem,
}

/// What is wrong with a plan step (see [`ActionError`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActionProblem {
    /// The step names no primitive action.
    #[error("not a primitive action (reach, grasp, release, transfer_relative, transfer_absolute, transfer_zone)")]
    NotPrimitive,
    /// The primitive takes another number of arguments.
    #[error("{action} takes {expected:?} arguments, found {found}")]
    Arity {
        /// The primitive.
        action: &'static str,
        /// The numbers of arguments it takes.
        expected: &'static [usize],
        /// The number given.
        found: usize,
    },
    /// An argument that must name an object (or a zone) is a number.
    #[error("argument {} must be an object id, found {found:?}", index + 1)]
    NotSymbol {
        /// 0-based argument index.
        index: usize,
        /// The argument as text.
        found: String,
    },
    /// An argument that must be a number (metres, radians) is a symbol or not finite.
    #[error("argument {} must be a finite number, found {found:?}", index + 1)]
    NotNumber {
        /// 0-based argument index.
        index: usize,
        /// The argument as text.
        found: String,
    },
}

fn arg_text(a: &StepArg) -> String {
    match a {
        StepArg::Symbol(s) => s.clone(),
        StepArg::Number(x) => x.to_string(),
    }
}

impl TryFrom<&PrimitiveStep> for Action {
    type Error = ActionError;

    /// The primitive action of a step of the logic's typed plan ([`Binding::steps`]), e.g.
    /// `reach(o1)`, `transfer_relative(o1, o2)`, `transfer_relative(o1, o2, 0.0, 0.08, 0.0)`,
    /// `transfer_absolute(o1, 0.5, 0.4, 1.57)`, `transfer_zone(o1, red_bin)`, `release(o1)`.
    ///
    /// [`Binding::steps`]: mimesis_logic::answer::Binding::steps
    fn try_from(step: &PrimitiveStep) -> Result<Action, ActionError> {
        let err = |problem: ActionProblem| ActionError {
            text: format!(
                "{}({})",
                step.action,
                step.args.iter().map(arg_text).collect::<Vec<_>>().join(", ")
            ),
            problem,
        };
        let args = &step.args;
        let id = |i: usize| match args.get(i) {
            Some(StepArg::Symbol(s)) => Ok(s.clone()),
            a => Err(err(ActionProblem::NotSymbol {
                index: i,
                found: a.map(arg_text).unwrap_or_default(),
            })),
        };
        let num = |i: usize| match args.get(i) {
            Some(StepArg::Number(x)) if x.is_finite() => Ok(*x),
            a => Err(err(ActionProblem::NotNumber {
                index: i,
                found: a.map(arg_text).unwrap_or_default(),
            })),
        };
        let arity = |expected: &'static [usize]| {
            if expected.contains(&args.len()) {
                Ok(())
            } else {
                Err(err(ActionProblem::Arity { action: step.action, expected, found: args.len() }))
            }
        };
        match step.action {
            "reach" | "grasp" | "release" => {
                arity(&[1])?;
                let o = id(0)?;
                Ok(match step.action {
                    "reach" => Action::Reach(o),
                    "grasp" => Action::Grasp(o),
                    _ => Action::Release(o),
                })
            }
            "transfer_relative" => {
                arity(&[2, 4, 5])?;
                let offset = if args.len() == 2 {
                    None
                } else {
                    let mut o = [0.0; 3];
                    for (k, v) in o.iter_mut().enumerate().take(args.len() - 2) {
                        *v = num(k + 2)?;
                    }
                    Some(o)
                };
                Ok(Action::TransferRelative { object: id(0)?, reference: id(1)?, offset })
            }
            "transfer_zone" => {
                arity(&[2])?;
                Ok(Action::TransferZone { object: id(0)?, zone: id(1)?, pose: None })
            }
            "transfer_absolute" => {
                arity(&[3, 4])?;
                let theta = if args.len() == 4 { num(3)? } else { 0.0 };
                Ok(Action::TransferAbsolute {
                    object: id(0)?,
                    pose: Pose { x: num(1)?, y: num(2)?, theta },
                })
            }
            _ => Err(err(ActionProblem::NotPrimitive)),
        }
    }
}

#[cfg(test)]
mod step_tests {
    use super::*;

    fn step(action: &'static str, args: &[&str]) -> PrimitiveStep {
        let args = args
            .iter()
            .map(|a| match a.parse::<f64>() {
                Ok(x) => StepArg::Number(x),
                Err(_) => StepArg::Symbol(a.to_string()),
            })
            .collect();
        PrimitiveStep { action, args, via: Vec::new() }
    }

    #[test]
    fn reads_the_primitives() {
        assert_eq!(Action::try_from(&step("reach", &["o1"])).unwrap(), Action::Reach("o1".into()));
        let a = Action::try_from(&step("transfer_relative", &["o1", "o2", "0.0", "0.085", "-0.1"]));
        assert_eq!(
            a.unwrap(),
            Action::TransferRelative {
                object: "o1".into(),
                reference: "o2".into(),
                offset: Some([0.0, 0.085, -0.1])
            }
        );
        let a = Action::try_from(&step("transfer_absolute", &["ps1", "0.5", "0.4", "1.5"]));
        assert!(matches!(a, Ok(Action::TransferAbsolute { pose: Pose { x, .. }, .. }) if x == 0.5));
        let a = Action::try_from(&step("transfer_zone", &["o1", "red_bin"])).unwrap();
        assert_eq!(a.to_string(), "transfer_zone(o1, red_bin)");
    }

    #[test]
    fn refuses_what_is_no_primitive_action() {
        let bad = [
            (step("fly", &["o1"]), "not a primitive action"),
            (step("reach", &["o1", "o2"]), "reach takes [1] arguments, found 2"),
            (step("reach", &["0.5"]), "argument 1 must be an object id, found \"0.5\""),
            (
                step("transfer_absolute", &["o1", "o2", "0.4", "0"]),
                "plan step \"transfer_absolute(o1, o2, 0.4, 0)\": argument 2 must be a finite number, found \"o2\"",
            ),
            (step("transfer_absolute", &["o1", "inf", "0.4"]), "must be a finite number"),
        ];
        for (s, expect) in bad {
            let e = Action::try_from(&s).unwrap_err().to_string();
            assert!(e.contains(expect), "{e}");
        }
    }

    #[test]
    fn display_writes_the_plan_language() {
        let o = || "o1".to_string();
        let cases = [
            (Action::Reach(o()), "reach(o1)"),
            (
                Action::TransferRelative { object: o(), reference: "o2".into(), offset: None },
                "transfer_relative(o1, o2)",
            ),
            (
                Action::TransferAbsolute { object: o(), pose: Pose { x: 0.5, y: 0.4, theta: 1.0 } },
                "transfer_absolute(o1, 0.500, 0.400, 1.000)",
            ),
            (
                Action::TransferZone { object: o(), zone: "red_bin".into(), pose: None },
                "transfer_zone(o1, red_bin)",
            ),
        ];
        for (a, t) in cases {
            assert_eq!(a.to_string(), t);
        }
    }
}
