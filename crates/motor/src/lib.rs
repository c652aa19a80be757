//! Subconceptual Area, robot control (paper §2.1.1, §4): the DH model of the PUMA arm, forward
//! and closed-form inverse kinematics, any serial arm from a URDF file ([`Chain`], [`urdf`]) with
//! closed-form or numerical IK ([`ChainSolver`]), table poses to tool poses, the manipulation primitives
//! as Cartesian segments, joint trajectories at the control rate, and the [`Arm`] trait a
//! simulated or real arm implements.
//!
//! How imitation drives the arm (see `docs/motor.md`):
//!
//! ```
//! use mimesis_motor::{plan_trajectory, primitives, Robot, SamplingParams};
//! use mimesis_core::scene::Pose;
//! let robot = Robot::puma560();
//! let q0 = robot.home();
//! let plan = primitives::pick_and_place(
//!     robot.tool_pose(&q0),
//!     &Pose { x: 0.3, y: 0.2, theta: 0.5 },  // the object, table frame
//!     &Pose { x: 0.8, y: 0.5, theta: 1.2 },  // where it goes
//!     robot.gripper(),
//!     &primitives::MotionParams::default(),
//! );
//! let trajectory = plan_trajectory(&robot, &q0, &plan, &SamplingParams::default()).unwrap();
//! assert_eq!(trajectory.gripper_events.len(), 2);
//! // then: arm.execute(&trajectory) on any `Arm` (world::arm::SimArm in the simulation).
//! ```

pub mod arm;
pub mod arm_model;
pub mod batch;
pub mod chain;
pub mod dh_fit;
pub mod fk;
pub mod ik;
pub mod mount;
pub mod planner;
pub mod predict;
pub mod primitives;
pub mod reach;
pub mod rigid;
pub mod robot;
pub mod robots;
pub mod table;
pub mod trajectory;
pub mod urdf;

pub use arm::{check_trajectory, Arm, ArmError, ArmState, Execution, GripperOutcome};
pub use arm_model::{ArmIkError, ArmKinematics, ArmModel, MountError, MountedChain};
pub use chain::{Chain, ChainJoint, JointKind, Xform};
pub use fk::Frame;
pub use ik::solve::{ChainSolutions, ChainSolver};
pub use ik::{
    Branch, ChainIkError, ChainSolution, Elbow, IkError, IkSolution, Method, Shoulder, Solutions,
    Wrist,
};
pub use mount::{load_arm, LoadArmError, MountFile, MountProblem};
pub use planner::{grasp_choices, plan_pick_and_place, GraspChoice, PlannedMotion};
pub use predict::{predict_placement, Placement};
pub use primitives::{GripperCommand, MotionParams, Primitive, Segment};
pub use reach::{reach_map, ReachMap, ReachParams};
pub use rigid::{pose_from_xyz_rpy, rigid_from_matrix, rigid_from_rows, PoseError};
pub use robot::{
    Config, GripperSpec, JointSpec, Origin, Robot, RobotError, RobotModel, RobotProblem, JOINTS,
};
pub use robots::{find_robot, FindRobotError, RobotSource};
pub use table::ToolPose;
pub use trajectory::{
    plan_trajectory, GripperEvent, JointTrajectory, RosDuration, SamplingParams, TrajectoryError,
    TrajectoryPoint,
};
pub use urdf::{load_chain, UrdfError, UrdfTree, UrdfWarning};
