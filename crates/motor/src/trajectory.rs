//! Joint trajectories: a plan of Cartesian segments sampled at the control rate becomes joint
//! positions on one IK branch, time-scaled so that no joint exceeds its speed limit, written
//! in the shape of ROS `trajectory_msgs/JointTrajectory` plus the gripper events.
//!
//! Each straight leg between two waypoints follows the minimum-jerk profile
//! ([`mimesis_core::motion::min_jerk`], `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`: at rest at both ends;
//! peak speed 1.875× the mean), position interpolated linearly and yaw linearly in angle.
//! Every sample is solved by IK for the solution nearest the previous sample; a sample whose
//! nearest solution lies on another branch (shoulder, elbow, or a wrist flip away from the
//! wrist singularity) is refused. A leg whose finite-difference joint speeds exceed a limit is
//! stretched in time and solved again.

use serde::{Deserialize, Serialize};

use super::arm_model::{ArmIkError, ArmKinematics};
use super::ik::Branch;
use super::primitives::{GripperCommand, MotionParams, Primitive, Segment};
use super::table::ToolPose;
use mimesis_core::geom::wrap_angle;
use mimesis_core::motion::{min_jerk, MIN_JERK_PEAK_RATE};
use mimesis_core::scene::SCHEMA_VERSION;

/// Default control rate, Hz.
pub const CONTROL_RATE_HZ: u32 = 100;
/// |θ5| (rad) under which a wrist flip is passing through the singularity, not a jump.
pub const WRIST_FLIP_BAND: f64 = 0.05;
/// Largest joint change between two samples (rad) accepted as motion to be time-scaled: more
/// is a jump (a 2π wrap forced by a joint limit), which no time-scaling can make continuous.
pub const MAX_STEP: f64 = 3.0;
/// Shortest leg duration, seconds.
pub const MIN_LEG_DURATION: f64 = 0.1;

/// A ROS `builtin_interfaces/Duration`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RosDuration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, `0..1_000_000_000`.
    pub nanosec: u32,
}

impl RosDuration {
    /// From seconds (rounded to the nanosecond; non-negative).
    pub fn from_secs(t: f64) -> RosDuration {
        let ns = (t.max(0.0) * 1e9).round() as i64;
        RosDuration { sec: (ns / 1_000_000_000) as i32, nanosec: (ns % 1_000_000_000) as u32 }
    }
    /// In seconds.
    pub fn as_secs(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// The header of a ROS message (stamp zero: "start now"; the frame the positions refer to).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Start time; zero means "as soon as received".
    pub stamp: RosDuration,
    /// Reference frame id.
    pub frame_id: String,
}

/// One `trajectory_msgs/JointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryPoint {
    /// Joint angles, radians, in `joint_names` order.
    pub positions: Vec<f64>,
    /// Joint speeds, rad/s (central differences; zero at both ends).
    pub velocities: Vec<f64>,
    /// Left empty (as ROS allows).
    #[serde(default)]
    pub accelerations: Vec<f64>,
    /// Left empty.
    #[serde(default)]
    pub effort: Vec<f64>,
    /// Time of the point from the trajectory's start.
    pub time_from_start: RosDuration,
}

/// A gripper command at a time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GripperEvent {
    /// When, from the trajectory's start (the arm is still at this point).
    pub time_from_start: RosDuration,
    /// What.
    pub command: GripperCommand,
}

/// Which points belong to which primitive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentSpan {
    /// The primitive.
    pub primitive: Primitive,
    /// First point index.
    pub start_index: usize,
    /// Last point index (inclusive).
    pub end_index: usize,
}

/// A joint trajectory in the shape of ROS `trajectory_msgs/JointTrajectory`, with the gripper
/// events and the primitive spans as extensions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// Schema version (1).
    pub version: u32,
    /// ROS header (`frame_id` = the robot's base frame).
    pub header: Header,
    /// The joints, base to flange.
    pub joint_names: Vec<String>,
    /// The points, one per control period.
    pub points: Vec<TrajectoryPoint>,
    /// Gripper commands, in time order.
    pub gripper_events: Vec<GripperEvent>,
    /// Primitive spans, in order.
    pub segments: Vec<SegmentSpan>,
    /// Control rate the points are sampled at, Hz.
    pub control_rate_hz: u32,
}

impl JointTrajectory {
    /// Joint positions of point `i`, radians, in `joint_names` order.
    pub fn q(&self, i: usize) -> &[f64] {
        &self.points[i].positions
    }
    /// Duration, seconds.
    pub fn duration(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.time_from_start.as_secs())
    }
    /// Writes the trajectory as pretty JSON, atomically (temp file + rename).
    pub fn save(&self, path: &std::path::Path) -> Result<(), mimesis_core::kb::KbError> {
        mimesis_core::kb::save_json(path, self)
    }
    /// Reads a trajectory written by [`JointTrajectory::save`] (version checked).
    pub fn load(path: &std::path::Path) -> Result<JointTrajectory, mimesis_core::kb::KbError> {
        mimesis_core::kb::load_json(path)
    }
}

/// Why a plan cannot become a joint trajectory.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// The plan is empty or a segment has no waypoint.
    #[error("the plan is empty or segment {segment} has no waypoint")]
    EmptyPlan {
        /// Index of the offending segment.
        segment: usize,
    },
    /// A waypoint or parameter is not a finite number.
    #[error("segment {segment} ({primitive}): {what} is not finite")]
    NonFinite {
        /// Segment index.
        segment: usize,
        /// Its primitive.
        primitive: &'static str,
        /// What.
        what: String,
    },
    /// The start configuration does not have one value per joint of the arm.
    #[error("the start configuration has {found} values; the arm has {expected} joints")]
    StartLength {
        /// The arm's joints.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// The plan does not start where the arm is.
    #[error("the plan starts at ({x:.4}, {y:.4}, {z:.4}) m, {distance:.4} m / {yaw_error:.4} rad from the tool's current pose")]
    StartMismatch {
        /// Plan start, table frame.
        x: f64,
        /// Plan start.
        y: f64,
        /// Plan start.
        z: f64,
        /// Position mismatch, m.
        distance: f64,
        /// Yaw mismatch, rad.
        yaw_error: f64,
    },
    /// A sample of the path has no IK solution within limits.
    #[error("segment {segment} ({primitive}) at t = {time:.2} s, tool at ({x:.4}, {y:.4}, {z:.4}) m: {source}")]
    Unreachable {
        /// Segment index.
        segment: usize,
        /// Its primitive.
        primitive: &'static str,
        /// Time of the sample, s.
        time: f64,
        /// Tool position, table frame, m.
        x: f64,
        /// Tool position.
        y: f64,
        /// Tool position.
        z: f64,
        /// The IK's reason (boxed: the error stays small).
        source: Box<ArmIkError>,
    },
    /// The path would have to change IK branch.
    #[error("segment {segment} ({primitive}) at t = {time:.2} s: staying on the path needs a branch flip from {from:?} to {to:?}")]
    BranchFlip {
        /// Segment index.
        segment: usize,
        /// Its primitive.
        primitive: &'static str,
        /// Time of the sample, s.
        time: f64,
        /// Branch so far.
        from: Branch,
        /// Branch of the nearest solution.
        to: Branch,
    },
    /// The nearest solution jumps (a joint would wrap by 2π to stay within its limits).
    #[error("segment {segment} ({primitive}) at t = {time:.2} s: joint {joint} would jump from {from:.4} to {to:.4} rad to stay within its limits")]
    Jump {
        /// Segment index.
        segment: usize,
        /// Its primitive.
        primitive: &'static str,
        /// Time of the sample, s.
        time: f64,
        /// 1-based joint number.
        joint: usize,
        /// Angle before, rad.
        from: f64,
        /// Angle after, rad.
        to: f64,
    },
    /// Time-scaling did not bring a leg under the speed limits.
    #[error("segment {segment} ({primitive}): joint {joint} would need {speed:.3} rad/s (limit {limit:.3}) even slowed down {factor:.0}×")]
    TooFast {
        /// Segment index.
        segment: usize,
        /// Its primitive.
        primitive: &'static str,
        /// 1-based joint number.
        joint: usize,
        /// Speed needed, rad/s.
        speed: f64,
        /// Limit, rad/s.
        limit: f64,
        /// Slow-down tried.
        factor: f64,
    },
}

/// How a plan is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplingParams {
    /// Control rate, Hz.
    pub rate_hz: u32,
    /// Tool speed and yaw-rate limits (only those two fields are used here).
    pub motion: MotionParams,
}

impl Default for SamplingParams {
    fn default() -> Self {
        SamplingParams { rate_hz: CONTROL_RATE_HZ, motion: MotionParams::default() }
    }
}

fn lerp_pose(a: &ToolPose, b: &ToolPose, s: f64) -> ToolPose {
    ToolPose {
        x: a.x + (b.x - a.x) * s,
        y: a.y + (b.y - a.y) * s,
        z: a.z + (b.z - a.z) * s,
        theta: a.theta + (b.theta - a.theta) * s,
    }
}

struct Tracker<'a> {
    robot: &'a dyn ArmKinematics,
    q: Vec<f64>,
    branch: Option<Branch>,
}

enum StepError {
    Ik(ArmIkError),
    Flip(Branch, Branch),
    Jump(usize, f64, f64),
}

impl Tracker<'_> {
    /// The solution for `pose` nearest the previous sample, on the same branch, without jumps.
    fn step(&self, pose: &ToolPose) -> Result<(Vec<f64>, Option<Branch>), StepError> {
        let (q, branch) = self.robot.ik_tool_nearest(pose, &self.q).map_err(StepError::Ik)?;
        // Branch labels come from the DH PUMA's closed form; a chain's solver gives none, and
        // its continuity is the nearest solution's, bounded by the jump check and the speeds.
        if let (Some(b), Some(now)) = (self.branch, branch) {
            let wrist_ok = now.wrist == b.wrist
                || self.q[4].abs() < WRIST_FLIP_BAND
                || q[4].abs() < WRIST_FLIP_BAND;
            if now.shoulder != b.shoulder || now.elbow != b.elbow || !wrist_ok {
                return Err(StepError::Flip(b, now));
            }
        }
        if let Some(j) = (0..q.len()).find(|&j| (q[j] - self.q[j]).abs() > MAX_STEP) {
            return Err(StepError::Jump(j, self.q[j], q[j]));
        }
        Ok((q, branch))
    }
}

/// Turns a plan into a joint trajectory starting from configuration `start` (the arm's current
/// one). The plan's first waypoint must be the tool pose at `start` (within 1 mm, 0.01 rad).
pub fn plan_trajectory(
    robot: &dyn ArmKinematics,
    start: &[f64],
    plan: &[Segment],
    params: &SamplingParams,
) -> Result<JointTrajectory, TrajectoryError> {
    if plan.is_empty() {
        return Err(TrajectoryError::EmptyPlan { segment: 0 });
    }
    for (i, s) in plan.iter().enumerate() {
        if s.waypoints.is_empty() {
            return Err(TrajectoryError::EmptyPlan { segment: i });
        }
        let nonfinite = |what: String| TrajectoryError::NonFinite {
            segment: i,
            primitive: s.primitive.name(),
            what,
        };
        for (k, w) in s.waypoints.iter().enumerate() {
            if ![w.x, w.y, w.z, w.theta].iter().all(|v| v.is_finite()) {
                return Err(nonfinite(format!("waypoint {k}")));
            }
        }
        if !(s.dwell.is_finite() && s.dwell >= 0.0) {
            return Err(nonfinite(format!("dwell = {}", s.dwell)));
        }
    }
    if start.len() != robot.dof() {
        return Err(TrajectoryError::StartLength { expected: robot.dof(), found: start.len() });
    }
    let here = robot.tool_pose(start);
    let first = plan[0].waypoints[0];
    let distance = here.distance(&first);
    let yaw_error = wrap_angle(here.theta - first.theta).abs();
    if distance > 1e-3 || yaw_error > 1e-2 {
        return Err(TrajectoryError::StartMismatch {
            x: first.x,
            y: first.y,
            z: first.z,
            distance,
            yaw_error,
        });
    }
    let rate = params.rate_hz.max(1) as f64;
    let dt = 1.0 / rate;
    let vmax = robot.max_velocity().to_vec();
    let mut positions: Vec<Vec<f64>> = vec![start.to_vec()];
    let mut spans = Vec::new();
    let mut events = Vec::new();
    let mut tracker = Tracker { robot, q: start.to_vec(), branch: None };
    // The path starts exactly at the tool (a sub-millimetre first leg absorbs the mismatch);
    // its yaw is continuous: the waypoints' yaws are unwrapped as we go.
    let mut prev_pose = here;
    for (si, seg) in plan.iter().enumerate() {
        let start_index = positions.len() - 1;
        if let Some(cmd) = seg.gripper {
            events.push(GripperEvent {
                time_from_start: RosDuration::from_secs(start_index as f64 * dt),
                command: cmd,
            });
        }
        for w in &seg.waypoints {
            let target =
                ToolPose { theta: prev_pose.theta + wrap_angle(w.theta - prev_pose.theta), ..*w };
            let leg = sample_leg(
                &mut tracker,
                &prev_pose,
                &target,
                si,
                seg.primitive,
                params,
                dt,
                &vmax,
                positions.len() - 1,
            )?;
            positions.extend(leg);
            prev_pose = target;
        }
        let hold = (seg.dwell * rate).ceil() as usize;
        let last = positions.last().unwrap().clone();
        positions.extend(std::iter::repeat(last).take(hold));
        spans.push(SegmentSpan {
            primitive: seg.primitive,
            start_index,
            end_index: positions.len() - 1,
        });
    }
    let n = positions.len();
    let dof = start.len();
    let points = (0..n)
        .map(|k| {
            let v = if k == 0 || k + 1 == n {
                vec![0.0; dof]
            } else {
                (0..dof).map(|j| (positions[k + 1][j] - positions[k - 1][j]) / (2.0 * dt)).collect()
            };
            TrajectoryPoint {
                positions: positions[k].clone(),
                velocities: v,
                accelerations: Vec::new(),
                effort: Vec::new(),
                time_from_start: RosDuration::from_secs(k as f64 * dt),
            }
        })
        .collect();
    Ok(JointTrajectory {
        version: SCHEMA_VERSION,
        header: Header { stamp: RosDuration { sec: 0, nanosec: 0 }, frame_id: "base".into() },
        joint_names: robot.joint_names(),
        points,
        gripper_events: events,
        segments: spans,
        control_rate_hz: params.rate_hz.max(1),
    })
}

/// Samples one straight leg (excluding its first sample, which the previous leg ended on),
/// stretching its duration until every joint stays under its speed limit.
#[allow(clippy::too_many_arguments)]
fn sample_leg(
    tracker: &mut Tracker<'_>,
    a: &ToolPose,
    b: &ToolPose,
    segment: usize,
    primitive: Primitive,
    params: &SamplingParams,
    dt: f64,
    vmax: &[f64],
    index0: usize,
) -> Result<Vec<Vec<f64>>, TrajectoryError> {
    let dist = a.distance(b);
    let turn = (b.theta - a.theta).abs();
    if dist < 1e-9 && turn < 1e-9 {
        return Ok(Vec::new());
    }
    let m = &params.motion;
    let mut duration = (MIN_JERK_PEAK_RATE * dist / m.max_speed)
        .max(MIN_JERK_PEAK_RATE * turn / m.max_yaw_rate)
        .max(MIN_LEG_DURATION);
    let mut factor = 1.0;
    for _attempt in 0..12 {
        let steps = (duration / dt).ceil().max(1.0) as usize;
        let mut out = Vec::with_capacity(steps);
        let mut t = Tracker { robot: tracker.robot, q: tracker.q.clone(), branch: tracker.branch };
        let mut worst = (0.0f64, 0usize, 0.0f64); // (ratio, joint, speed)
        for k in 1..=steps {
            let pose = lerp_pose(a, b, min_jerk(k as f64 / steps as f64));
            let time = (index0 + k) as f64 * dt;
            let (q, br) = t.step(&pose).map_err(|e| match e {
                StepError::Ik(source) => TrajectoryError::Unreachable {
                    segment,
                    primitive: primitive.name(),
                    time,
                    x: pose.x,
                    y: pose.y,
                    z: pose.z,
                    source: Box::new(source),
                },
                StepError::Flip(from, to) => TrajectoryError::BranchFlip {
                    segment,
                    primitive: primitive.name(),
                    time,
                    from,
                    to,
                },
                StepError::Jump(j, from, to) => TrajectoryError::Jump {
                    segment,
                    primitive: primitive.name(),
                    time,
                    joint: j + 1,
                    from,
                    to,
                },
            })?;
            for j in 0..q.len() {
                let speed = (q[j] - t.q[j]).abs() / dt;
                let ratio = speed / vmax[j];
                if ratio > worst.0 {
                    worst = (ratio, j, speed);
                }
            }
            t.q.clone_from(&q);
            if t.branch.is_none() {
                t.branch = br;
            }
            out.push(q);
        }
        if worst.0 <= 1.0 {
            tracker.q = t.q;
            tracker.branch = t.branch;
            return Ok(out);
        }
        // Speeds scale as 1/duration; a little margin for the rounding to whole periods.
        let stretch = worst.0 * 1.02;
        duration *= stretch;
        factor *= stretch;
        if factor > 1e4 {
            return Err(TrajectoryError::TooFast {
                segment,
                primitive: primitive.name(),
                joint: worst.1 + 1,
                speed: worst.2,
                limit: vmax[worst.1],
                factor,
            });
        }
    }
    Err(TrajectoryError::TooFast {
        segment,
        primitive: primitive.name(),
        joint: 1,
        speed: f64::NAN,
        limit: vmax[0],
        factor,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::pick_and_place;
    use crate::Robot;
    use mimesis_core::scene::Pose;

    #[test]
    fn pick_and_place_trajectory_is_continuous_and_within_limits() {
        let r = Robot::puma560();
        let q0 = r.home();
        let from = r.tool_pose(&q0);
        let plan = pick_and_place(
            from,
            &Pose { x: 0.2, y: 0.15, theta: 1.0 },
            &Pose { x: 1.0, y: 0.7, theta: -2.0 },
            r.gripper(),
            &MotionParams::default(),
        );
        let t = plan_trajectory(&r, &q0, &plan, &SamplingParams::default()).unwrap();
        assert_eq!(t.points[0].positions, q0.to_vec());
        assert_eq!(t.gripper_events.len(), 2);
        assert_eq!(t.gripper_events[0].command, GripperCommand::CloseUntilContact);
        assert_eq!(t.segments.len(), 7);
        let vmax = r.max_velocity();
        for k in 1..t.points.len() {
            let (a, b) = (t.q(k - 1), t.q(k));
            assert!(r.within_limits(b.try_into().unwrap(), 1e-9));
            for j in 0..6 {
                assert!((b[j] - a[j]).abs() * 100.0 <= vmax[j] * (1.0 + 1e-12));
                assert!(t.points[k].velocities[j].abs() <= vmax[j] * (1.0 + 1e-12));
            }
        }
        // The tool really is at the grasp point when the gripper closes.
        let k = t.segments[1].start_index;
        let at = ArmKinematics::tool_pose(&r, t.q(k));
        assert!(
            (at.x - 0.2).abs() < 1e-9 && (at.y - 0.15).abs() < 1e-9 && (at.z - 0.01).abs() < 1e-9
        );
        let dir = tempfile::tempdir().unwrap();
        t.save(&dir.path().join("trajectory.json")).unwrap();
        let loaded = JointTrajectory::load(&dir.path().join("trajectory.json")).unwrap();
        assert_eq!(loaded.points.len(), t.points.len());
        let json = serde_json::to_string(&t).unwrap();
        assert!(json.contains("\"time_from_start\":{\"sec\":0,\"nanosec\":10000000}"));
        let back: JointTrajectory = serde_json::from_str(&json).unwrap();
        assert_eq!(back.points.len(), t.points.len());
        assert_eq!(back.gripper_events, t.gripper_events);
        for (a, b) in back.points.iter().zip(&t.points) {
            assert_eq!(a.time_from_start, b.time_from_start);
            assert!(a.positions.iter().zip(&b.positions).all(|(x, y)| (x - y).abs() < 1e-15));
        }
    }

    #[test]
    fn fast_plans_are_slowed_to_the_joint_limits() {
        let r = Robot::puma560();
        let q0 = r.home();
        let from = r.tool_pose(&q0);
        let fast = MotionParams { max_speed: 2.0, max_yaw_rate: 20.0, ..MotionParams::default() };
        let turn = crate::primitives::transfer(from, from.x, from.y, from.theta + 1.5, &fast);
        let p = SamplingParams { motion: fast, ..SamplingParams::default() };
        let t = plan_trajectory(&r, &q0, &[turn], &p).unwrap();
        // Nominal: 1.875 · 1.5 / 20 = 0.14 s; joint 6 (2 rad/s) needs at least 1.875 · 1.5 / 2.
        assert!(t.duration() >= 1.875 * 1.5 / 2.0 * 0.99, "{}", t.duration());
        let peak = (1..t.points.len())
            .map(|k| (t.q(k)[5] - t.q(k - 1)[5]).abs() * 100.0)
            .fold(0.0, f64::max);
        assert!(peak <= 2.0 && peak > 1.8, "peak joint-6 speed {peak}");
    }

    #[test]
    fn a_plan_must_start_where_the_arm_is() {
        let r = Robot::puma560();
        let q0 = r.home();
        let plan = vec![crate::primitives::lift(
            ToolPose::new(0.1, 0.1, 0.01, 0.0),
            &MotionParams::default(),
        )];
        let e = plan_trajectory(&r, &q0, &plan, &SamplingParams::default()).unwrap_err();
        assert!(matches!(e, TrajectoryError::StartMismatch { .. }), "{e}");
    }
}
