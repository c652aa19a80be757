//! One pick-and-place down to joints: the reach's and the transfer's planar paths generated
//! from the Action Space (eq. 7, [`crate::generate`]), the motor's lift, grasp, lower, release
//! and withdraw around them, a joint trajectory, and the checks before anything moves — the
//! object fits between the fingers, the trajectory keeps the limits, and forward kinematics
//! grasps this object and sets it down at its target.

use std::sync::Arc;

use serde::Serialize;

use super::generate::{generate_motion, GeneratedMotion};
use super::imitator::Imitator;
use super::reason::Reason;
use mimesis_concepts::ConceptError;
use mimesis_core::geom::angle_diff_mod;
use mimesis_core::scene::{Pose, Scene, SceneObject};
use mimesis_motor::primitives::{self, Primitive, Segment};
use mimesis_motor::{
    check_trajectory, grasp_choices, plan_trajectory, predict_placement, GraspChoice,
    JointTrajectory, ToolPose,
};

/// One pick-and-place of a plan, planned and checked (JSON: an entry of `plan.json`'s
/// `steps`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PickPlacePlan {
    /// The object moved.
    pub object: String,
    /// The reference object of a relative transfer.
    pub reference: Option<String>,
    /// The zone of a zone transfer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zone: Option<String>,
    /// The offset `(dx, dy, dθ)` in the reference's frame the target was resolved from (one
    /// of the placements [`crate::placements::equivalent_offsets`] gives).
    pub offset: Option<[f64; 3]>,
    /// The object's pose before.
    pub from: Pose,
    /// Its target pose (absolute, table frame; a relative offset resolved against the
    /// reference as it is in this scene).
    pub target: Pose,
    /// Where FK predicts the trajectory leaves it.
    pub predicted: Pose,
    /// Distance between `predicted` and `target`, metres.
    pub predicted_error: f64,
    /// The simple motions generated from the Action Space (reach, transfer).
    pub motions: Vec<GeneratedMotion>,
    /// The motor's plan: reach, grasp, lift, transfer, lower, release, withdraw.
    pub segments: Vec<Segment>,
    /// The joint trajectory of this pick-and-place alone (from the configuration the
    /// previous one ends in).
    #[serde(skip)]
    pub trajectory: JointTrajectory,
}

impl Imitator {
    /// One pick-and-place of `obj` to `target` in `scene` from configuration `start`, with
    /// its simple motions from the Action Space; tries the motor's [`grasp_choices`] in turn
    /// (least rotation first), as its planner does. The reason of the first choice that fails
    /// when none passes.
    pub(crate) fn plan_pick_place(
        &self,
        scene: &Scene,
        obj: &SceneObject,
        target: Pose,
        start: &[f64],
    ) -> Result<PickPlacePlan, Reason> {
        let g = self.robot.gripper();
        if 2.0 * obj.shape.b > g.max_opening + 1e-9 {
            return Err(Reason::TooWide {
                object: obj.id.clone(),
                width: 2.0 * obj.shape.b,
                opening: g.max_opening,
            });
        }
        let from = self.robot.tool_pose(start);
        let mut first_error: Option<Reason> = None;
        for GraspChoice { yaw, turn } in grasp_choices(from.theta, obj.pose.theta, target.theta) {
            let (segments, motions) = self
                .segments(from, &obj.pose, &target, yaw, turn)
                .map_err(|e| Reason::Generation { object: obj.id.clone(), error: Arc::new(e) })?;
            let traj = match plan_trajectory(&self.robot, start, &segments, &self.params.sampling) {
                Ok(t) => t,
                Err(error) => {
                    first_error.get_or_insert(Reason::Trajectory { object: obj.id.clone(), error });
                    continue;
                }
            };
            match self.check(scene, obj, &target, start, &traj) {
                Ok(predicted) => {
                    let predicted_error = (predicted.x - target.x).hypot(predicted.y - target.y);
                    return Ok(PickPlacePlan {
                        object: obj.id.clone(),
                        reference: None,
                        zone: None,
                        offset: None,
                        from: obj.pose,
                        target,
                        predicted,
                        predicted_error,
                        motions,
                        segments,
                        trajectory: traj,
                    });
                }
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        Err(first_error.expect("four choices were tried"))
    }

    /// The motor's plan with the reach's and the transfer's planar paths generated from the
    /// Action Space; lift, grasp, lower, release and withdraw are the motor's primitives.
    fn segments(
        &self,
        from: ToolPose,
        object: &Pose,
        target: &Pose,
        yaw: f64,
        turn: f64,
    ) -> Result<(Vec<Segment>, Vec<GeneratedMotion>), ConceptError> {
        let p = &self.params.sampling.motion;
        let g = self.robot.gripper();
        // Reach: up to the approach height, across along the generated path (descending to
        // the approach height if it started higher), down to the grasp height.
        let up = from.at_height(from.z.max(p.approach_height));
        let reach_m = generate_motion(
            &self.actions,
            "reach",
            [up.x, up.y, up.theta],
            [object.x, object.y, yaw],
        )?;
        let mut w = vec![from, up];
        w.extend(at_heights(&reach_m.waypoints, up.z, p.approach_height).into_iter().skip(1));
        w.push(ToolPose::new(object.x, object.y, p.grasp_height, yaw));
        let reach =
            Segment { primitive: Primitive::Reach, waypoints: dedup(w), gripper: None, dwell: 0.0 };
        let grasp = primitives::grasp(reach.end(), g);
        let lift = primitives::lift(grasp.end(), p);
        let a = lift.end();
        let transfer_m = generate_motion(
            &self.actions,
            "transfer",
            [a.x, a.y, a.theta],
            [target.x, target.y, yaw + turn],
        )?;
        let transfer = Segment {
            primitive: Primitive::Transfer,
            waypoints: dedup(at_heights(&transfer_m.waypoints, a.z, p.carry_height)),
            gripper: None,
            dwell: 0.0,
        };
        let lower = primitives::lower(transfer.end(), p);
        let release = primitives::release(lower.end(), g);
        let withdraw = primitives::withdraw(release.end(), p);
        Ok((
            vec![reach, grasp, lift, transfer, lower, release, withdraw],
            vec![reach_m, transfer_m],
        ))
    }

    /// Checks a pick-and-place's trajectory before anything moves; returns the object's pose
    /// FK predicts.
    fn check(
        &self,
        scene: &Scene,
        obj: &SceneObject,
        target: &Pose,
        start: &[f64],
        traj: &JointTrajectory,
    ) -> Result<Pose, Reason> {
        check_trajectory(&self.robot, traj, start)
            .map_err(|error| Reason::Limit { object: obj.id.clone(), error })?;
        let Some(p) = predict_placement(&self.robot, traj, &obj.pose) else {
            return Err(Reason::NoGrip { object: obj.id.clone() });
        };
        let d_target = (obj.pose.x - p.grasp.x).hypot(obj.pose.y - p.grasp.y);
        if let Some(other) = scene.objects.iter().find(|o| {
            o.id != obj.id && (o.pose.x - p.grasp.x).hypot(o.pose.y - p.grasp.y) < d_target
        }) {
            return Err(Reason::WrongObject { object: obj.id.clone(), nearer: other.id.clone() });
        }
        let d = (p.object.x - target.x).hypot(p.object.y - target.y);
        let r = angle_diff_mod(p.object.theta, target.theta, std::f64::consts::PI);
        if d > self.params.placement_tolerance || r > self.params.yaw_tolerance {
            return Err(Reason::Misplaced {
                object: obj.id.clone(),
                predicted: p.object,
                target: *target,
                distance: d,
                angle: r,
            });
        }
        Ok(p.object)
    }
}

/// Planar waypoints `[x, y, θ]` at heights going evenly from `z0` to `z1` (metres).
fn at_heights(w: &[[f64; 3]], z0: f64, z1: f64) -> Vec<ToolPose> {
    let n = w.len().max(2) - 1;
    w.iter()
        .enumerate()
        .map(|(i, p)| ToolPose::new(p[0], p[1], z0 + (z1 - z0) * i as f64 / n as f64, p[2]))
        .collect()
}

/// The waypoints without repeats (the motor's legs must move).
fn dedup(mut w: Vec<ToolPose>) -> Vec<ToolPose> {
    w.dedup_by(|b, a| a.distance(b) < 1e-9 && (a.theta - b.theta).abs() < 1e-9);
    w
}
