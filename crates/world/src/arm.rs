//! The simulated arm: executes a joint trajectory by forward kinematics, closes its gripper
//! reactively (until the fingers touch the object between them), carries the grasped object
//! rigidly and sets it down where it opens; reports where every object ended up and the arm's
//! 3-D link points at every control period, for the renderer.

use mimesis_core::geom::wrap_angle;
use mimesis_core::scene::{Pose, Scene};
use mimesis_motor::{
    check_trajectory, Arm, ArmError, ArmKinematics, ArmModel, ArmState, Config, Execution,
    GripperCommand, GripperOutcome, JointTrajectory, Robot, ToolPose,
};

pub use mimesis_motor::predict::{GRASP_TOLERANCE, MAX_GRASP_HEIGHT};

/// The 3-D positions (table frame, metres) of the base, the six DH frame origins and the tool
/// centre point for configuration `q`: what a renderer joins with lines to draw the arm.
pub fn joint_points(robot: &Robot, q: &Config) -> Vec<[f64; 3]> {
    robot.joint_origins(q).iter().map(|p| [p.x, p.y, p.z]).collect()
}

/// One control period of a simulated execution.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSample {
    /// Time from the start, seconds.
    pub time: f64,
    /// Joint angles, radians, one per joint of the arm.
    pub q: Vec<f64>,
    /// The tool pose reached (table frame).
    pub tool: ToolPose,
    /// The arm's link polyline, table frame (see [`ArmKinematics::link_points`]).
    pub links: Vec<[f64; 3]>,
    /// Finger opening, metres.
    pub gripper_width: f64,
    /// The object carried and its pose, if any.
    pub held: Option<(String, Pose)>,
}

#[derive(Debug, Clone, Copy)]
struct Held {
    index: usize,
    /// Object centre in the tool's yaw frame, metres.
    local: [f64; 2],
    /// Object yaw minus tool yaw, radians.
    dtheta: f64,
}

/// A simulated arm acting on a [`Scene`].
#[derive(Debug, Clone)]
pub struct SimArm {
    robot: ArmModel,
    q: Vec<f64>,
    scene: Scene,
    width: f64,
    held: Option<Held>,
    samples: Vec<SimSample>,
}

impl SimArm {
    /// An arm (the DH PUMA or a URDF chain placed at the table) at configuration `q` over
    /// `scene`, gripper open; `q` has one value per joint (checked by every execution).
    pub fn new(robot: impl Into<ArmModel>, q: impl Into<Vec<f64>>, scene: Scene) -> SimArm {
        let q = q.into();
        let robot = robot.into();
        let width = robot.gripper().max_opening;
        SimArm { robot, q, scene, width, held: None, samples: Vec::new() }
    }
    /// The scene as it is now (objects where the arm left them).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    /// Every control period executed so far.
    pub fn samples(&self) -> &[SimSample] {
        &self.samples
    }
    /// The robot model.
    pub fn robot(&self) -> &ArmModel {
        &self.robot
    }
    /// The id of the object held, if any.
    pub fn holding(&self) -> Option<&str> {
        self.held.map(|h| self.scene.objects[h.index].id.as_str())
    }

    /// Width of object `i` across the closing direction of a tool at yaw `yaw` (metres).
    fn width_across(&self, i: usize, yaw: f64) -> f64 {
        let o = &self.scene.objects[i];
        let (s, c) = yaw.sin_cos();
        // Fingers close along the tool y axis: (sin θ, −cos θ) for a tool pointing down.
        let dir = [s, -c];
        let proj: Vec<f64> = o
            .superellipse()
            .outline(360)
            .iter()
            .map(|p| (p[0] - o.pose.x) * dir[0] + (p[1] - o.pose.y) * dir[1])
            .collect();
        let max = proj.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = proj.iter().copied().fold(f64::INFINITY, f64::min);
        max - min
    }

    fn close(&mut self, tool: &ToolPose, time: f64) -> GripperOutcome {
        let max_open = self.robot.gripper().max_opening;
        let mut best: Option<(usize, f64)> = None;
        if tool.z <= MAX_GRASP_HEIGHT && self.held.is_none() {
            for (i, o) in self.scene.objects.iter().enumerate() {
                let d = (o.pose.x - tool.x).hypot(o.pose.y - tool.y);
                if d <= GRASP_TOLERANCE && best.map_or(true, |(_, bd)| d < bd) {
                    best = Some((i, d));
                }
            }
        }
        let grasped = best.and_then(|(i, _)| {
            let w = self.width_across(i, tool.theta);
            (w <= self.width.min(max_open)).then_some((i, w))
        });
        match grasped {
            Some((i, w)) => {
                let o = &self.scene.objects[i].pose;
                let (s, c) = tool.theta.sin_cos();
                let (dx, dy) = (o.x - tool.x, o.y - tool.y);
                self.held = Some(Held {
                    index: i,
                    local: [c * dx + s * dy, -s * dx + c * dy],
                    dtheta: o.theta - tool.theta,
                });
                self.width = w;
                GripperOutcome {
                    time,
                    command: GripperCommand::CloseUntilContact,
                    contact: true,
                    width: w,
                    object: Some(self.scene.objects[i].id.clone()),
                }
            }
            None if self.held.is_some() => GripperOutcome {
                time,
                command: GripperCommand::CloseUntilContact,
                contact: true,
                width: self.width,
                object: self.holding().map(str::to_string),
            },
            None => {
                self.width = 0.0;
                GripperOutcome {
                    time,
                    command: GripperCommand::CloseUntilContact,
                    contact: false,
                    width: 0.0,
                    object: None,
                }
            }
        }
    }

    fn open(&mut self, time: f64) -> GripperOutcome {
        let object = self.holding().map(str::to_string);
        // The object stays where it is: it was moved with the tool up to this point.
        self.held = None;
        self.width = self.robot.gripper().max_opening;
        GripperOutcome {
            time,
            command: GripperCommand::Open,
            contact: false,
            width: self.width,
            object,
        }
    }

    fn carry(&mut self, tool: &ToolPose) {
        if let Some(h) = self.held {
            let (s, c) = tool.theta.sin_cos();
            let o = &mut self.scene.objects[h.index].pose;
            o.x = tool.x + c * h.local[0] - s * h.local[1];
            o.y = tool.y + s * h.local[0] + c * h.local[1];
            o.theta = wrap_angle(tool.theta + h.dtheta);
        }
    }
}

impl Arm for SimArm {
    fn current(&self) -> Vec<f64> {
        self.q.clone()
    }

    fn execute(&mut self, t: &JointTrajectory) -> Result<Execution, ArmError> {
        check_trajectory(&self.robot, t, &self.q)?;
        let mut states = Vec::with_capacity(t.points.len());
        let mut outcomes = Vec::with_capacity(t.gripper_events.len());
        let mut next_event = 0;
        for (i, p) in t.points.iter().enumerate() {
            let time = p.time_from_start.as_secs();
            self.q.clear();
            self.q.extend_from_slice(t.q(i));
            let tool = self.robot.tool_pose(&self.q);
            self.carry(&tool);
            // Events fire at the first point at or after their time (the arm is at rest there).
            while next_event < t.gripper_events.len()
                && t.gripper_events[next_event].time_from_start <= p.time_from_start
            {
                let outcome = match t.gripper_events[next_event].command {
                    GripperCommand::CloseUntilContact => self.close(&tool, time),
                    GripperCommand::Open => self.open(time),
                };
                outcomes.push(outcome);
                next_event += 1;
            }
            let held = self.held.map(|h| {
                let o = &self.scene.objects[h.index];
                (o.id.clone(), o.pose)
            });
            let links = self.robot.link_points(&self.q).iter().map(|p| [p.x, p.y, p.z]).collect();
            self.samples.push(SimSample {
                time,
                q: self.q.clone(),
                tool,
                links,
                gripper_width: self.width,
                held,
            });
            states.push(ArmState {
                time,
                q: self.q.clone(),
                gripper_width: self.width,
                holding: self.held.is_some(),
            });
        }
        Ok(Execution { states, gripper: outcomes })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, SceneObject, Shape};
    use mimesis_motor::primitives::{pick_and_place, MotionParams};
    use mimesis_motor::{plan_trajectory, SamplingParams};

    fn object(id: &str, x: f64, y: f64, theta: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a: 0.05, b: 0.03, m: 4.0 },
            pose: Pose { x, y, theta },
            color: Hsv { h: 55.0, s: 0.85, v: 0.9 },
        }
    }

    #[test]
    fn picks_carries_and_places_the_object() {
        let robot = Robot::puma560();
        let q0 = robot.home();
        let scene = Scene {
            objects: vec![object("o1", 0.25, 0.2, 0.4), object("o2", 0.9, 0.6, 0.0)],
            ..Scene::default()
        };
        let target = Pose { x: 0.8, y: 0.45, theta: 2.0 };
        let plan = pick_and_place(
            robot.tool_pose(&q0),
            &scene.objects[0].pose,
            &target,
            robot.gripper(),
            &MotionParams::default(),
        );
        let traj = plan_trajectory(&robot, &q0, &plan, &SamplingParams::default()).unwrap();
        let mut arm = SimArm::new(robot.clone(), q0, scene);
        let exec = arm.execute(&traj).unwrap();
        assert_eq!(exec.states.len(), traj.points.len());
        assert_eq!(exec.gripper.len(), 2);
        assert!(exec.gripper[0].contact);
        assert_eq!(exec.gripper[0].object.as_deref(), Some("o1"));
        // Closed on the minor axis: 2b = 0.06 m.
        assert!((exec.gripper[0].width - 0.06).abs() < 1e-3, "{}", exec.gripper[0].width);
        let o1 = arm.scene().object("o1").unwrap().pose;
        assert!((o1.x - 0.8).abs() < 1e-9 && (o1.y - 0.45).abs() < 1e-9, "{o1:?}");
        assert!(mimesis_core::geom::angle_diff_mod(o1.theta, 2.0, std::f64::consts::PI) < 1e-9);
        assert_eq!(arm.scene().object("o2").unwrap().pose, Pose { x: 0.9, y: 0.6, theta: 0.0 });
        assert!(arm.holding().is_none());
        assert_eq!(arm.samples().len(), traj.points.len());
        assert_eq!(joint_points(&robot, &q0).len(), 8);
        // A second run must start where the first ended.
        assert!(matches!(arm.execute(&traj), Err(ArmError::StartMismatch { .. })));
    }

    #[test]
    fn closing_on_nothing_holds_nothing() {
        let robot = Robot::puma560();
        let q0 = robot.home();
        let scene = Scene { objects: vec![object("o1", 1.0, 0.7, 0.0)], ..Scene::default() };
        let plan = pick_and_place(
            robot.tool_pose(&q0),
            &Pose { x: 0.3, y: 0.3, theta: 0.0 },
            &Pose { x: 0.5, y: 0.5, theta: 0.0 },
            robot.gripper(),
            &MotionParams::default(),
        );
        let traj = plan_trajectory(&robot, &q0, &plan, &SamplingParams::default()).unwrap();
        let mut arm = SimArm::new(robot, q0, scene.clone());
        let exec = arm.execute(&traj).unwrap();
        assert!(!exec.gripper[0].contact);
        assert_eq!(exec.gripper[0].width, 0.0);
        assert_eq!(arm.scene(), &scene);
    }
}
