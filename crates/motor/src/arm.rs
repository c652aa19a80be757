//! The edge to the outside: an [`Arm`] executes a joint trajectory with its gripper events and
//! reports what it achieved. The simulated arm of `world::arm` implements it; a real driver
//! (e.g. a ROS bridge sending the trajectory as `trajectory_msgs/JointTrajectory`) would too.

use serde::{Deserialize, Serialize};

use super::arm_model::ArmKinematics;
use super::primitives::GripperCommand;
use super::trajectory::JointTrajectory;

/// The arm's state at one control period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmState {
    /// Time from the trajectory's start, seconds.
    pub time: f64,
    /// Joint angles reached, radians, base to flange (one per joint of the arm).
    pub q: Vec<f64>,
    /// Opening between the fingers, metres.
    pub gripper_width: f64,
    /// Whether the gripper holds something (fingers stopped on contact).
    pub holding: bool,
}

/// What a gripper command achieved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GripperOutcome {
    /// When it was commanded, seconds from the start.
    pub time: f64,
    /// The command.
    pub command: GripperCommand,
    /// For a close: whether the fingers stopped on contact (something is held).
    pub contact: bool,
    /// Finger opening after the command, metres.
    pub width: f64,
    /// What was grasped, if the arm knows (the simulation names the object).
    pub object: Option<String>,
}

/// The result of executing a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Execution {
    /// One state per trajectory point.
    pub states: Vec<ArmState>,
    /// One outcome per gripper event.
    pub gripper: Vec<GripperOutcome>,
}

/// Why an arm refused or failed a trajectory.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArmError {
    /// The joint names are not the arm's.
    #[error("joint_names {found:?} are not this arm's {expected:?}")]
    JointNames {
        /// The arm's joints.
        expected: Vec<String>,
        /// The trajectory's.
        found: Vec<String>,
    },
    /// The trajectory has no point.
    #[error("the trajectory has no point")]
    Empty,
    /// A point does not have one finite position per joint.
    #[error("point {index}: positions must be {expected} finite numbers, found {found:?}")]
    BadPoint {
        /// Point index.
        index: usize,
        /// The arm's number of joints.
        expected: usize,
        /// The positions given.
        found: Vec<f64>,
    },
    /// Times do not increase.
    #[error("point {index}: time_from_start {time} s does not increase")]
    TimeNotIncreasing {
        /// Point index.
        index: usize,
        /// Its time, s.
        time: f64,
    },
    /// The trajectory does not start where the arm is.
    #[error("the trajectory starts {distance:.4} rad from the arm's current configuration")]
    StartMismatch {
        /// Max joint difference, rad.
        distance: f64,
    },
    /// A position lies outside a joint's limits.
    #[error("point {index}: joint {joint} = {value:.4} rad outside [{lower:.4}, {upper:.4}]")]
    OutsideLimits {
        /// Point index.
        index: usize,
        /// 1-based joint number.
        joint: usize,
        /// The value, rad.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// Two consecutive points need a joint speed beyond its limit.
    #[error("point {index}: joint {joint} would move at {speed:.4} rad/s, limit {limit:.4}")]
    TooFast {
        /// Point index.
        index: usize,
        /// 1-based joint number.
        joint: usize,
        /// The speed, rad/s.
        speed: f64,
        /// Limit, rad/s.
        limit: f64,
    },
    /// A driver failure (the real world answering back).
    #[error("arm driver: {0}")]
    Driver(String),
}

/// Something that moves like the robot: executes joint trajectories.
pub trait Arm {
    /// The current joint configuration, radians, one value per joint.
    fn current(&self) -> Vec<f64>;
    /// Executes `trajectory` (which must start at [`Arm::current`]) and its gripper events;
    /// returns the states reached at every point and what every gripper command achieved.
    fn execute(&mut self, trajectory: &JointTrajectory) -> Result<Execution, ArmError>;
}

/// The checks any arm makes before moving: the joints are `robot`'s, at least one point, every
/// position finite and within limits, times increasing, finite-difference speeds within the
/// limits (1e-9 relative slack), and the first point at `current` (within 1e-6 rad).
pub fn check_trajectory(
    robot: &dyn ArmKinematics,
    t: &JointTrajectory,
    current: &[f64],
) -> Result<(), ArmError> {
    let names = robot.joint_names();
    if t.joint_names != names {
        return Err(ArmError::JointNames { expected: names, found: t.joint_names.clone() });
    }
    if t.points.is_empty() {
        return Err(ArmError::Empty);
    }
    let (lo, hi, vmax) = (robot.lower(), robot.upper(), robot.max_velocity());
    let dof = names.len();
    let mut prev: Option<(f64, &[f64])> = None;
    for (index, p) in t.points.iter().enumerate() {
        if p.positions.len() != dof || !p.positions.iter().all(|v| v.is_finite()) {
            return Err(ArmError::BadPoint { index, expected: dof, found: p.positions.clone() });
        }
        let q = t.q(index);
        for j in 0..dof {
            if q[j] < lo[j] - 1e-9 || q[j] > hi[j] + 1e-9 {
                return Err(ArmError::OutsideLimits {
                    index,
                    joint: j + 1,
                    value: q[j],
                    lower: lo[j],
                    upper: hi[j],
                });
            }
        }
        let time = p.time_from_start.as_secs();
        if let Some((t0, q0)) = prev {
            if time <= t0 {
                return Err(ArmError::TimeNotIncreasing { index, time });
            }
            for j in 0..dof {
                let speed = (q[j] - q0[j]).abs() / (time - t0);
                if speed > vmax[j] * (1.0 + 1e-9) {
                    return Err(ArmError::TooFast { index, joint: j + 1, speed, limit: vmax[j] });
                }
            }
        } else {
            let distance = if current.len() == dof {
                (0..dof).map(|j| (q[j] - current[j]).abs()).fold(0.0, f64::max)
            } else {
                f64::INFINITY
            };
            if distance > 1e-6 {
                return Err(ArmError::StartMismatch { distance });
            }
        }
        prev = Some((time, q));
    }
    Ok(())
}
