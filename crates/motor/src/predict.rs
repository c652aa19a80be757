//! Predicting what a trajectory does to the object it grasps, from forward kinematics alone —
//! what imitation checks before handing the plan to an arm (the paper's future
//! work: simulate an action before executing it). No world, no rendering: the tool pose at the
//! close event and at the open event, and the object carried rigidly in between.

use super::arm_model::ArmKinematics;
use super::primitives::GripperCommand;
use super::table::ToolPose;
use super::trajectory::JointTrajectory;
use mimesis_core::geom::wrap_angle;
use mimesis_core::scene::Pose;

/// Largest horizontal distance (metres) from the tool centre point to an object's centre for
/// the object to be between the fingers when they close (the simulated arm uses it too).
pub const GRASP_TOLERANCE: f64 = 0.02;
/// Highest tool centre point (metres above the table) at which a closing gripper takes an
/// object lying on the table.
pub const MAX_GRASP_HEIGHT: f64 = 0.05;

/// What the trajectory does with one object, as predicted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Tool pose when the gripper closes.
    pub grasp: ToolPose,
    /// Tool pose when it opens.
    pub release: ToolPose,
    /// The object's pose after the release (table frame).
    pub object: Pose,
}

/// The object's pose after `trajectory`, if the trajectory grasps it: the first close event
/// with the tool centre point within [`GRASP_TOLERANCE`] (horizontally) of the object's centre
/// and no higher than [`MAX_GRASP_HEIGHT`] above the table, released at the next open event (or
/// still held at the end: then the pose at the last point). `None` when the object is never
/// grasped. (Whether it fits between the fingers is the arm's business: the gripper is
/// reactive.)
pub fn predict_placement(
    robot: &dyn ArmKinematics,
    trajectory: &JointTrajectory,
    object: &Pose,
) -> Option<Placement> {
    let point_at = |t: &super::trajectory::RosDuration| {
        trajectory
            .points
            .iter()
            .position(|p| p.time_from_start >= *t)
            .unwrap_or(trajectory.points.len().saturating_sub(1))
    };
    if trajectory.points.is_empty() {
        return None;
    }
    let mut events = trajectory.gripper_events.iter();
    let grasp = loop {
        let e = events.next()?;
        if e.command != GripperCommand::CloseUntilContact {
            continue;
        }
        let tool = robot.tool_pose(trajectory.q(point_at(&e.time_from_start)));
        if (tool.x - object.x).hypot(tool.y - object.y) <= GRASP_TOLERANCE
            && tool.z <= MAX_GRASP_HEIGHT
        {
            break tool;
        }
    };
    let release_index = events
        .find(|e| e.command == GripperCommand::Open)
        .map(|e| point_at(&e.time_from_start))
        .unwrap_or(trajectory.points.len() - 1);
    let release = robot.tool_pose(trajectory.q(release_index));
    // Rigid in the plane: the object's offset and yaw in the tool's yaw frame are kept.
    let (s, c) = grasp.theta.sin_cos();
    let (dx, dy) = (object.x - grasp.x, object.y - grasp.y);
    let local = [c * dx + s * dy, -s * dx + c * dy];
    let (s, c) = release.theta.sin_cos();
    let moved = Pose {
        x: release.x + c * local[0] - s * local[1],
        y: release.y + s * local[0] + c * local[1],
        theta: wrap_angle(object.theta + release.theta - grasp.theta),
    };
    Some(Placement { grasp, release, object: moved })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;
    use crate::{plan_pick_and_place, SamplingParams};

    #[test]
    fn predicts_the_target_of_a_pick_and_place() {
        let r = Robot::puma560();
        let q0 = r.home();
        let object = Pose { x: 0.3, y: 0.6, theta: -0.4 };
        let target = Pose { x: 1.0, y: 0.2, theta: 1.3 };
        let m = plan_pick_and_place(&r, &q0, &object, &target, &SamplingParams::default()).unwrap();
        let p = predict_placement(&r, &m.trajectory, &object).unwrap();
        assert!((p.object.x - 1.0).abs() < 1e-9 && (p.object.y - 0.2).abs() < 1e-9);
        assert!(
            mimesis_core::geom::angle_diff_mod(p.object.theta, 1.3, std::f64::consts::PI) < 1e-9
        );
        let elsewhere = Pose { x: 0.8, y: 0.6, theta: 0.0 };
        assert!(predict_placement(&r, &m.trajectory, &elsewhere).is_none());
    }
}
