//! The manipulation primitives as Cartesian segments of tool poses over the table: reach,
//! grasp, lift, transfer, lower, release, withdraw (paper §3: a task is reach, grasp, transfer;
//! the robot's own plan spells the transfer out as lift, transfer, lower, release, withdraw).
//!
//! Closing the hand is a reactive behaviour, as in the paper (§4): a grasp segment holds the
//! arm still and commands "close until contact"; the arm that executes it decides when the
//! fingers touch. Every segment starts where the previous one ended.

use serde::{Deserialize, Serialize};

use super::robot::GripperSpec;
use super::table::ToolPose;
use mimesis_core::geom::wrap_angle;
use mimesis_core::scene::Pose;

/// A primitive action of the robot's plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Primitive {
    /// Move above the object at the approach height, then down to the grasp height.
    Reach,
    /// Close the gripper until contact (arm still).
    Grasp,
    /// Rise straight up to the carry height.
    Lift,
    /// Move at the carry height to above the target, turning to the target yaw.
    Transfer,
    /// Descend straight down to the place height.
    Lower,
    /// Open the gripper (arm still).
    Release,
    /// Rise straight up to the approach height.
    Withdraw,
}

impl Primitive {
    /// The primitive's name, as in plans and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Primitive::Reach => "reach",
            Primitive::Grasp => "grasp",
            Primitive::Lift => "lift",
            Primitive::Transfer => "transfer",
            Primitive::Lower => "lower",
            Primitive::Release => "release",
            Primitive::Withdraw => "withdraw",
        }
    }
}

/// What the gripper is told to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GripperCommand {
    /// Open fully.
    Open,
    /// Close until the fingers touch something (or are shut).
    CloseUntilContact,
}

/// One segment of a plan: a polyline of tool poses (the first is where it starts), or a pause
/// of `dwell` seconds while the gripper acts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Which primitive this is.
    pub primitive: Primitive,
    /// Tool poses, table frame; straight lines between consecutive ones, each leg starting and
    /// stopping at rest.
    pub waypoints: Vec<ToolPose>,
    /// Gripper command issued at the start of the segment.
    pub gripper: Option<GripperCommand>,
    /// Time the arm holds still after the motion (the gripper acting), seconds.
    pub dwell: f64,
}

impl Segment {
    /// Where the segment ends.
    pub fn end(&self) -> ToolPose {
        *self.waypoints.last().expect("a segment has at least one waypoint")
    }
}

/// Heights and speeds of the primitives (metres, m/s, rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionParams {
    /// Tool height above the table when approaching and withdrawing, metres.
    pub approach_height: f64,
    /// Tool height at which the fingers close around an object (and open to set it down).
    pub grasp_height: f64,
    /// Tool height while carrying, metres.
    pub carry_height: f64,
    /// Largest tool speed along a straight leg, m/s.
    pub max_speed: f64,
    /// Largest yaw rate, rad/s.
    pub max_yaw_rate: f64,
}

impl Default for MotionParams {
    /// Heights inside the band the whole table is reachable in (0–0.12 m, docs/motor.md);
    /// 0.2 m/s and 1.2 rad/s, calm speeds for a tabletop.
    fn default() -> Self {
        MotionParams {
            approach_height: 0.10,
            grasp_height: 0.01,
            carry_height: 0.10,
            max_speed: 0.2,
            max_yaw_rate: 1.2,
        }
    }
}

fn dedup(mut w: Vec<ToolPose>) -> Vec<ToolPose> {
    w.dedup_by(|b, a| a.distance(b) < 1e-9 && wrap_angle(a.theta - b.theta).abs() < 1e-9);
    w
}

fn above(p: &Pose, z: f64, yaw: f64) -> ToolPose {
    ToolPose::new(p.x, p.y, z, yaw)
}

/// Reach: from `from` up to the approach height (if lower), across to above `object` at the
/// grasp yaw, down to the grasp height. `yaw` is the tool yaw to grasp with (see
/// [`grasp_yaw`]).
pub fn reach(from: ToolPose, object: &Pose, yaw: f64, p: &MotionParams) -> Segment {
    let up = from.at_height(from.z.max(p.approach_height));
    Segment {
        primitive: Primitive::Reach,
        waypoints: dedup(vec![
            from,
            up,
            above(object, p.approach_height, yaw),
            above(object, p.grasp_height, yaw),
        ]),
        gripper: None,
        dwell: 0.0,
    }
}

/// Grasp: hold still at `at` and close until contact; the pause lasts a full closing stroke.
pub fn grasp(at: ToolPose, g: &GripperSpec) -> Segment {
    Segment {
        primitive: Primitive::Grasp,
        waypoints: vec![at],
        gripper: Some(GripperCommand::CloseUntilContact),
        dwell: g.max_opening / g.closing_speed,
    }
}

/// Lift: straight up to the carry height.
pub fn lift(from: ToolPose, p: &MotionParams) -> Segment {
    Segment {
        primitive: Primitive::Lift,
        waypoints: dedup(vec![from, from.at_height(p.carry_height)]),
        gripper: None,
        dwell: 0.0,
    }
}

/// Transfer: at the carry height to above `(x, y)` with tool yaw `yaw`.
pub fn transfer(from: ToolPose, x: f64, y: f64, yaw: f64, p: &MotionParams) -> Segment {
    Segment {
        primitive: Primitive::Transfer,
        waypoints: dedup(vec![from, ToolPose::new(x, y, p.carry_height, yaw)]),
        gripper: None,
        dwell: 0.0,
    }
}

/// Lower: straight down to the grasp height (where the object is set down).
pub fn lower(from: ToolPose, p: &MotionParams) -> Segment {
    Segment {
        primitive: Primitive::Lower,
        waypoints: dedup(vec![from, from.at_height(p.grasp_height)]),
        gripper: None,
        dwell: 0.0,
    }
}

/// Release: hold still and open; the pause lasts a full opening stroke.
pub fn release(at: ToolPose, g: &GripperSpec) -> Segment {
    Segment {
        primitive: Primitive::Release,
        waypoints: vec![at],
        gripper: Some(GripperCommand::Open),
        dwell: g.max_opening / g.closing_speed,
    }
}

/// Withdraw: straight up to the approach height.
pub fn withdraw(from: ToolPose, p: &MotionParams) -> Segment {
    Segment {
        primitive: Primitive::Withdraw,
        waypoints: dedup(vec![from, from.at_height(p.approach_height)]),
        gripper: None,
        dwell: 0.0,
    }
}

/// The tool yaw to grasp an object whose major axis points at `object_theta`: the tool x axis
/// along the major axis, so the fingers close across the minor axis. A superellipse is
/// symmetric under a half turn, so `θ` and `θ + π` grasp alike; the one nearer `current_yaw`
/// is taken.
pub fn grasp_yaw(object_theta: f64, current_yaw: f64) -> f64 {
    let a = current_yaw + wrap_angle(object_theta - current_yaw);
    let b = current_yaw + wrap_angle(object_theta + std::f64::consts::PI - current_yaw);
    if (a - current_yaw).abs() <= (b - current_yaw).abs() {
        a
    } else {
        b
    }
}

/// The half-turn-symmetric difference `target − object` taken into `(−π/2, π/2]`: the least
/// turn that sets a superellipse down at the target orientation.
pub fn least_turn(object_theta: f64, target_theta: f64) -> f64 {
    let t = wrap_angle(target_theta - object_theta);
    if t > std::f64::consts::FRAC_PI_2 {
        t - std::f64::consts::PI
    } else if t <= -std::f64::consts::FRAC_PI_2 {
        t + std::f64::consts::PI
    } else {
        t
    }
}

/// The whole pick-and-place: reach, grasp, lift, transfer, lower, release, withdraw, moving
/// the object from `object` to `target` (its centre and major-axis direction, table frame).
/// The object turns with the tool, so the tool turns by the target's yaw minus the object's,
/// taken modulo π (the object's symmetry) to turn as little as possible; the object ends at
/// the target's orientation modulo π. [`crate::planner`] tries the other choices when
/// these leave the arm's reach.
pub fn pick_and_place(
    from: ToolPose,
    object: &Pose,
    target: &Pose,
    g: &GripperSpec,
    p: &MotionParams,
) -> Vec<Segment> {
    let yaw = grasp_yaw(object.theta, from.theta);
    pick_and_place_with(from, object, target, yaw, least_turn(object.theta, target.theta), g, p)
}

/// [`pick_and_place`] with the free choices explicit: the tool yaw at the grasp and the turn
/// (radians) the tool makes between grasp and release.
pub fn pick_and_place_with(
    from: ToolPose,
    object: &Pose,
    target: &Pose,
    grasp_yaw: f64,
    turn: f64,
    g: &GripperSpec,
    p: &MotionParams,
) -> Vec<Segment> {
    let mut plan = vec![reach(from, object, grasp_yaw, p)];
    plan.push(grasp(plan.last().unwrap().end(), g));
    plan.push(lift(plan.last().unwrap().end(), p));
    plan.push(transfer(plan.last().unwrap().end(), target.x, target.y, grasp_yaw + turn, p));
    plan.push(lower(plan.last().unwrap().end(), p));
    plan.push(release(plan.last().unwrap().end(), g));
    plan.push(withdraw(plan.last().unwrap().end(), p));
    plan
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;

    #[test]
    fn pick_and_place_chains_its_segments() {
        let r = Robot::puma560();
        let from = r.tool_pose(&r.home());
        let obj = Pose { x: 0.3, y: 0.2, theta: 2.9 };
        let target = Pose { x: 0.9, y: 0.6, theta: -0.5 };
        let plan = pick_and_place(from, &obj, &target, r.gripper(), &MotionParams::default());
        let names: Vec<_> = plan.iter().map(|s| s.primitive.name()).collect();
        assert_eq!(names, ["reach", "grasp", "lift", "transfer", "lower", "release", "withdraw"]);
        for w in plan.windows(2) {
            assert_eq!(w[0].end(), w[1].waypoints[0]);
        }
        let grasp_at = plan[1].waypoints[0];
        assert!((grasp_at.x - 0.3).abs() < 1e-12 && (grasp_at.z - 0.01).abs() < 1e-12);
        // Grasp yaw is the object's axis mod π; the tool turns by target − object mod π.
        assert!(
            mimesis_core::geom::angle_diff_mod(grasp_at.theta, 2.9, std::f64::consts::PI) < 1e-12
        );
        let place = plan[4].end();
        let obj_final = 2.9 + (place.theta - grasp_at.theta);
        assert!(mimesis_core::geom::angle_diff_mod(obj_final, -0.5, std::f64::consts::PI) < 1e-12);
        assert!((place.theta - grasp_at.theta).abs() <= std::f64::consts::FRAC_PI_2 + 1e-12);
    }
}
