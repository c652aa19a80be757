//! The conceptual-space simulation of a plan: each action checked against what the hand holds,
//! each placement against the table and the other objects, and the scene predicted after it.

use mimesis_core::geom::angle_diff_mod;
use mimesis_core::scene::{Pose, Scene, SceneObject, TABLE_LENGTH, TABLE_WIDTH};

use super::zones::{default_offset, fits_in_zone, zone_list, zone_spots, PLACEMENT_CLEARANCE};
use super::Action;
use crate::geometry::resolve_offset;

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
    #[error("step {step} ({action}): {problem}")]
    Sequence {
        /// 1-based step.
        step: usize,
        /// The action.
        action: String,
        /// Why.
        problem: HandProblem,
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

/// Why an action does not follow from what the hand holds (see [`PlanError::Sequence`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HandProblem {
    /// A reach while the hand holds an object.
    #[error("the hand must be empty to reach (it holds {held})")]
    NotEmpty {
        /// The object held.
        held: String,
    },
    /// A grasp while the hand holds an object.
    #[error("the hand already holds {held}")]
    AlreadyHolding {
        /// The object held.
        held: String,
    },
    /// A transfer or release of an object the hand does not hold.
    #[error("the hand does not hold {object}")]
    NotHeld {
        /// The object acted on.
        object: String,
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
        let seq =
            |problem: HandProblem| PlanError::Sequence { step, action: a.to_string(), problem };
        match a {
            Action::Reach(o) => {
                find(&cur, o, step, a)?;
                if let Some(h) = &held {
                    return Err(seq(HandProblem::NotEmpty { held: h.clone() }));
                }
            }
            Action::Grasp(o) => {
                find(&cur, o, step, a)?;
                if let Some(h) = &held {
                    return Err(seq(HandProblem::AlreadyHolding { held: h.clone() }));
                }
                held = Some(o.clone());
            }
            Action::Release(o) => {
                find(&cur, o, step, a)?;
                if held.as_deref() != Some(o) {
                    return Err(seq(HandProblem::NotHeld { object: o.clone() }));
                }
                held = None;
            }
            Action::TransferRelative { object, .. }
            | Action::TransferAbsolute { object, .. }
            | Action::TransferZone { object, .. } => {
                let obj = find(&cur, object, step, a)?.clone();
                if held.as_deref() != Some(object) {
                    return Err(seq(HandProblem::NotHeld { object: object.clone() }));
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
    use mimesis_core::scene::{Hsv, Shape, Zone};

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
        assert!(matches!(
            predict(&scene(), &seq),
            Err(PlanError::Sequence { step: 1, problem: HandProblem::NotHeld { .. }, .. })
        ));
        let unknown = vec![Action::Reach("o9".into())];
        assert!(matches!(predict(&scene(), &unknown), Err(PlanError::UnknownObject { .. })));
    }
}
