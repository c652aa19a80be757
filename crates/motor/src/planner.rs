//! Planning a pick-and-place down to joints: the plan has free choices — a superellipse can be
//! grasped at yaw θ or θ + π and turned either way to its target orientation (modulo π) — and
//! some choices run into a joint limit or a branch flip. The planner tries them, least rotation
//! first, and returns the first plan whose joint trajectory exists.

use super::primitives::{grasp_yaw, least_turn, pick_and_place_with, Segment};
use super::robot::{Config, Robot};
use super::trajectory::{plan_trajectory, JointTrajectory, SamplingParams, TrajectoryError};
use mimesis_core::scene::Pose;
use std::f64::consts::PI;

/// A plan and its joint trajectory.
#[derive(Debug, Clone)]
pub struct PlannedMotion {
    /// The Cartesian segments (reach … withdraw).
    pub plan: Vec<Segment>,
    /// Their joint trajectory, from the start configuration.
    pub trajectory: JointTrajectory,
}

/// Plans moving the object at `object` to `target` (table frame; orientations modulo π) from
/// configuration `start`. Tries the grasp yaws θ and θ + π and both turning directions, least
/// total rotation first; when none works, the error of the first (least-rotation) choice.
pub fn plan_pick_and_place(
    robot: &Robot,
    start: &Config,
    object: &Pose,
    target: &Pose,
    params: &SamplingParams,
) -> Result<PlannedMotion, TrajectoryError> {
    let from = robot.tool_pose(start);
    let g0 = grasp_yaw(object.theta, from.theta);
    let t0 = least_turn(object.theta, target.theta);
    let other_turn = if t0 > 0.0 { t0 - PI } else { t0 + PI };
    let other_grasp = if g0 > from.theta { g0 - PI } else { g0 + PI };
    let mut choices = [(g0, t0), (g0, other_turn), (other_grasp, t0), (other_grasp, other_turn)];
    choices.sort_by(|a, b| {
        let cost = |c: &(f64, f64)| (c.0 - from.theta).abs() + c.1.abs();
        cost(a).total_cmp(&cost(b))
    });
    let mut first_error = None;
    for (g, turn) in choices {
        let plan =
            pick_and_place_with(from, object, target, g, turn, robot.gripper(), &params.motion);
        match plan_trajectory(robot, start, &plan, params) {
            Ok(trajectory) => return Ok(PlannedMotion { plan, trajectory }),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.expect("four choices were tried"))
}
