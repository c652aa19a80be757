//! Planning a pick-and-place down to joints: the plan has free choices — a superellipse can be
//! grasped at yaw θ or θ + π and turned either way to its target orientation (modulo π) — and
//! some choices run into a joint limit or a branch flip. The planner tries them, least rotation
//! first, and returns the first plan whose joint trajectory exists.

use super::arm_model::ArmKinematics;
use super::primitives::{grasp_yaw, least_turn, pick_and_place_with, Segment};
use super::trajectory::{plan_trajectory, JointTrajectory, SamplingParams, TrajectoryError};
use mimesis_core::scene::Pose;
use std::f64::consts::PI;

/// One free choice of a pick-and-place: how the tool grasps the object and how it turns it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspChoice {
    /// The tool yaw at the grasp, radians (table frame): along the object's major axis, one
    /// way or the other.
    pub yaw: f64,
    /// How far the tool (and the object with it) turns between grasp and release, radians.
    pub turn: f64,
}

/// The four ways to grasp an object whose major axis points at `object_theta` and set it down
/// at `target_theta` (orientations modulo π), from a tool at yaw `tool_yaw` (radians, table
/// frame): the grasp yaws θ and θ + π (the nearer one first) times both turning directions
/// (the least turn first), ordered by total rotation (tool yaw change plus turn), least first.
pub fn grasp_choices(tool_yaw: f64, object_theta: f64, target_theta: f64) -> [GraspChoice; 4] {
    let g0 = grasp_yaw(object_theta, tool_yaw);
    let t0 = least_turn(object_theta, target_theta);
    let other_turn = if t0 > 0.0 { t0 - PI } else { t0 + PI };
    let other_grasp = if g0 > tool_yaw { g0 - PI } else { g0 + PI };
    let mut choices = [(g0, t0), (g0, other_turn), (other_grasp, t0), (other_grasp, other_turn)]
        .map(|(yaw, turn)| GraspChoice { yaw, turn });
    choices.sort_by(|a, b| {
        let cost = |c: &GraspChoice| (c.yaw - tool_yaw).abs() + c.turn.abs();
        cost(a).total_cmp(&cost(b))
    });
    choices
}

/// A plan and its joint trajectory.
#[derive(Debug, Clone)]
pub struct PlannedMotion {
    /// The Cartesian segments (reach … withdraw).
    pub plan: Vec<Segment>,
    /// Their joint trajectory, from the start configuration.
    pub trajectory: JointTrajectory,
}

/// Plans moving the object at `object` to `target` (table frame; orientations modulo π) from
/// configuration `start`. Tries the [`grasp_choices`] in turn, least total rotation first;
/// when none works, the error of the first (least-rotation) choice.
pub fn plan_pick_and_place(
    robot: &dyn ArmKinematics,
    start: &[f64],
    object: &Pose,
    target: &Pose,
    params: &SamplingParams,
) -> Result<PlannedMotion, TrajectoryError> {
    let from = robot.tool_pose(start);
    let mut first_error = None;
    for c in grasp_choices(from.theta, object.theta, target.theta) {
        let plan = pick_and_place_with(
            from,
            object,
            target,
            c.yaw,
            c.turn,
            robot.gripper(),
            &params.motion,
        );
        match plan_trajectory(robot, start, &plan, params) {
            Ok(trajectory) => return Ok(PlannedMotion { plan, trajectory }),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.expect("four choices were tried"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_least_rotation_comes_first_and_all_four_are_distinct() {
        let c = grasp_choices(0.1, 0.3, 1.2);
        assert!((c[0].yaw - 0.3).abs() < 1e-12 && (c[0].turn - 0.9).abs() < 1e-12, "{c:?}");
        let cost = |g: &GraspChoice| (g.yaw - 0.1).abs() + g.turn.abs();
        assert!(c.windows(2).all(|w| cost(&w[0]) <= cost(&w[1])), "{c:?}");
        for (i, a) in c.iter().enumerate() {
            for b in &c[i + 1..] {
                assert!(a != b, "{c:?}");
            }
        }
    }
}
