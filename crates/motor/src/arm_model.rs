//! The arm a plan is made for, whatever describes it: the DH PUMA ([`Robot`]) or a URDF chain
//! of six or more joints placed at the table ([`MountedChain`]). [`ArmKinematics`] is what the trajectory
//! planner, the checks, the prediction and the simulated arm need of an arm; [`ArmModel`]
//! holds either kind (what imitation and the world keep).

use nalgebra::{Isometry3, Point3};

use super::chain::{Chain, Xform};
use super::ik::numeric::relax_towards_middle;
use super::ik::solve::ChainSolver;
use super::ik::{Branch, ChainIkError, IkError};
use super::robot::{Config, GripperSpec, Robot, JOINTS};
use super::table::ToolPose;
use super::urdf::UrdfWarning;

/// Why a tool pose has no solution on an arm (the IK's own reason).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArmIkError {
    /// The DH PUMA's closed form.
    #[error(transparent)]
    Dh(#[from] IkError),
    /// A URDF chain's solver.
    #[error(transparent)]
    Chain(#[from] ChainIkError),
    /// Solutions exist, none within the joint limits.
    #[error("{found} solution(s), none within the joint limits")]
    NoneWithinLimits {
        /// Solutions found.
        found: usize,
    },
}

/// What planning and executing need of an arm; every pose is in the table frame (metres,
/// radians). A configuration is one value per movable joint, base to flange ([`Self::dof`]
/// of them: six for the PUMA and the UR5e, seven for the Panda); a slice of another length
/// is the caller's error (every trajectory is checked by [`crate::check_trajectory`] first).
pub trait ArmKinematics {
    /// The joints' names, base to flange.
    fn joint_names(&self) -> Vec<String>;
    /// Lower joint limits, rad.
    fn lower(&self) -> &[f64];
    /// Upper joint limits, rad.
    fn upper(&self) -> &[f64];
    /// Joint speed limits, rad/s.
    fn max_velocity(&self) -> &[f64];
    /// The number of joints of a configuration.
    fn dof(&self) -> usize {
        self.lower().len()
    }
    /// The gripper.
    fn gripper(&self) -> &GripperSpec;
    /// The tool pose reached at `q` (yaw from the tool x axis; meaningful pointing down).
    fn tool_pose(&self, q: &[f64]) -> ToolPose;
    /// The solution within limits nearest `current` that puts the tool at `pose`, with its
    /// closed-form branch when the solver labels branches (the DH PUMA). For a redundant arm
    /// (more than six joints) "nearest" resolves the redundancy: the solution a damped
    /// least-squares descent from `current` reaches, the least joint motion that corrects
    /// the pose.
    fn ik_tool_nearest(
        &self,
        pose: &ToolPose,
        current: &[f64],
    ) -> Result<(Vec<f64>, Option<Branch>), ArmIkError>;
    /// A polyline through the links, table frame, base to tool centre point (for drawing).
    fn link_points(&self, q: &[f64]) -> Vec<Point3<f64>>;
    /// A start configuration: the tool pointing down 0.1 m above the table's centre (a URDF
    /// arm that cannot, from its mount: above the point of the table nearest the centre that
    /// it can; over none: the middle of its joint ranges).
    fn home(&self) -> Vec<f64>;
}

/// A DH configuration from a slice (missing joints NaN: refused by every check downstream).
fn six(q: &[f64]) -> Config {
    std::array::from_fn(|i| q.get(i).copied().unwrap_or(f64::NAN))
}

impl ArmKinematics for Robot {
    fn joint_names(&self) -> Vec<String> {
        Robot::joint_names(self)
    }
    fn lower(&self) -> &[f64] {
        Robot::lower(self)
    }
    fn upper(&self) -> &[f64] {
        Robot::upper(self)
    }
    fn max_velocity(&self) -> &[f64] {
        Robot::max_velocity(self)
    }
    fn gripper(&self) -> &GripperSpec {
        Robot::gripper(self)
    }
    fn tool_pose(&self, q: &[f64]) -> ToolPose {
        Robot::tool_pose(self, &six(q))
    }
    fn ik_tool_nearest(
        &self,
        pose: &ToolPose,
        current: &[f64],
    ) -> Result<(Vec<f64>, Option<Branch>), ArmIkError> {
        let s = self.ik_tool(pose, &six(current))?;
        Ok((s.q.to_vec(), Some(s.branch)))
    }
    fn link_points(&self, q: &[f64]) -> Vec<Point3<f64>> {
        Robot::link_points(self, &six(q))
    }
    fn home(&self) -> Vec<f64> {
        Robot::home(self).to_vec()
    }
}

/// Why a chain cannot be used as a tabletop arm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MountError {
    /// Fewer than six joints cannot put the tool at every position and yaw over the table.
    #[error("robot '{robot}' has {found} movable joints between {base} and {tip}; imitation needs at least six to place the tool at any pose")]
    Joints {
        /// The robot's name.
        robot: String,
        /// The chain's base link.
        base: String,
        /// The chain's tip link.
        tip: String,
        /// Joints found.
        found: usize,
    },
    /// A number of the mount or tool is not finite.
    #[error("mount or tool of robot '{robot}': {what} is not a finite number")]
    NonFinite {
        /// The robot's name.
        robot: String,
        /// Which number.
        what: String,
    },
}

/// A URDF chain of six or more joints placed at the table: the base link's pose in the table
/// frame, the tool centre point in the tip link's frame, the gripper; IK by the chain's
/// [`ChainSolver`] (a redundant chain's redundancy resolved by [`ChainSolver::ik_track`]).
#[derive(Debug, Clone)]
pub struct MountedChain {
    solver: ChainSolver,
    mount: Isometry3<f64>,
    tool: Isometry3<f64>,
    gripper: GripperSpec,
    names: Vec<String>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    vmax: Vec<f64>,
    /// Found on first use: up to 117 IK problems, which commands that never start the arm
    /// (`fk`, `ik`) should not pay for.
    home: std::sync::OnceLock<Vec<f64>>,
    /// What the URDF file left to the specification's defaults among the chain's joints.
    warnings: Vec<UrdfWarning>,
}

/// Height of the tool centre point over the table at the home configuration, metres.
const HOME_HEIGHT: f64 = 0.1;

impl MountedChain {
    /// The chain with its base link at `mount` (table frame), tool centre point at `tool`
    /// (tip link frame) and `gripper`. Refused when the chain has fewer than six movable
    /// joints.
    pub fn new(
        chain: Chain,
        mount: Isometry3<f64>,
        tool: Isometry3<f64>,
        gripper: GripperSpec,
    ) -> Result<MountedChain, MountError> {
        if chain.dof() < JOINTS {
            return Err(MountError::Joints {
                robot: chain.robot.clone(),
                base: chain.base_link.clone(),
                tip: chain.tip_link.clone(),
                found: chain.dof(),
            });
        }
        let finite = |m: &Isometry3<f64>| m.to_homogeneous().iter().all(|v| v.is_finite());
        if !finite(&mount) || !finite(&tool) {
            return Err(MountError::NonFinite {
                robot: chain.robot.clone(),
                what: if finite(&mount) { "the tool pose" } else { "the mount pose" }.into(),
            });
        }
        let per = |f: &dyn Fn(&super::chain::ChainJoint) -> f64| -> Vec<f64> {
            chain.joints.iter().map(f).collect()
        };
        let (lower, upper, vmax) = (per(&|j| j.lower), per(&|j| j.upper), per(&|j| j.max_velocity));
        Ok(MountedChain {
            names: chain.joint_names(),
            solver: ChainSolver::new(chain),
            mount,
            tool,
            gripper,
            lower,
            upper,
            vmax,
            home: std::sync::OnceLock::new(),
            warnings: Vec::new(),
        })
    }

    /// The same arm, keeping what its URDF file left to defaults (see [`UrdfTree::warnings`](crate::UrdfTree::warnings)).
    pub fn with_warnings(mut self, warnings: Vec<UrdfWarning>) -> MountedChain {
        self.warnings = warnings;
        self
    }

    /// What the URDF file left to the specification's defaults among the chain's joints.
    pub fn warnings(&self) -> &[UrdfWarning] {
        &self.warnings
    }

    /// The tool pointing down `HOME_HEIGHT` over the table's centre, or, when the arm cannot
    /// do that from its mount, over the point nearest the centre it can (a 13 × 9 grid over
    /// the table); a redundant arm as far from its limits as its self-motion goes. `None` when
    /// it points down over none of them (the arm then starts at the middle of its joint
    /// ranges, and imitation explains that it cannot reach the objects).
    fn find_home(&self) -> Option<Vec<f64>> {
        use mimesis_core::scene::{TABLE_LENGTH, TABLE_WIDTH};
        let (cx, cy) = (TABLE_LENGTH / 2.0, TABLE_WIDTH / 2.0);
        let mut points: Vec<(f64, f64)> = (0..=12)
            .flat_map(|i| {
                (0..=8).map(move |j| (TABLE_LENGTH * i as f64 / 12.0, TABLE_WIDTH * j as f64 / 8.0))
            })
            .collect();
        points.sort_by(|a, b| {
            let d = |p: &(f64, f64)| (p.0 - cx).hypot(p.1 - cy);
            d(a).total_cmp(&d(b))
        });
        let mid = self.chain().mid_configuration();
        points.into_iter().find_map(|(x, y)| {
            let pose = ToolPose::new(x, y, HOME_HEIGHT, 0.0);
            let mut q = self.solve_within_limits(&pose, &mid)?;
            let target = Xform::from_isometry(&self.tip_for(&pose));
            relax_towards_middle(self.chain(), &target, &mut q, 500, 0.02, &self.solver.options);
            Some(q)
        })
    }

    /// A configuration within the joint limits that puts the tool at `pose`, by the full
    /// solver (every closed-form solution, or every seed of the numerical one): the one
    /// [`ChainSolutions::best_for`](crate::ik::solve::ChainSolutions::best_for) moves to from `seed` (near it, away from the limits).
    /// `None` when no solution within the limits reaches the pose.
    pub fn solve_within_limits(&self, pose: &ToolPose, seed: &[f64]) -> Option<Vec<f64>> {
        let target = Xform::from_isometry(&self.tip_for(pose));
        let solutions = self.solver.ik_xform(&target, seed).ok()?;
        Some(solutions.best_for(self.chain(), seed)?.q.clone())
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        self.solver.chain()
    }
    /// Its IK solver.
    pub fn solver(&self) -> &ChainSolver {
        &self.solver
    }
    /// The base link's pose in the table frame.
    pub fn mount(&self) -> &Isometry3<f64> {
        &self.mount
    }
    /// The tool centre point in the tip link's frame.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }
    /// The tip link pose in the base link's frame that puts the tool at `pose`.
    pub fn tip_for(&self, pose: &ToolPose) -> Isometry3<f64> {
        self.mount.inverse() * pose.isometry() * self.tool.inverse()
    }
}

impl ArmKinematics for MountedChain {
    fn joint_names(&self) -> Vec<String> {
        self.names.clone()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn max_velocity(&self) -> &[f64] {
        &self.vmax
    }
    fn gripper(&self) -> &GripperSpec {
        &self.gripper
    }
    fn tool_pose(&self, q: &[f64]) -> ToolPose {
        let t = self.mount * self.chain().fk(q) * self.tool;
        let x_axis = t.rotation * nalgebra::Vector3::x();
        let p = t.translation.vector;
        ToolPose { x: p.x, y: p.y, z: p.z, theta: x_axis.y.atan2(x_axis.x) }
    }
    fn ik_tool_nearest(
        &self,
        pose: &ToolPose,
        current: &[f64],
    ) -> Result<(Vec<f64>, Option<Branch>), ArmIkError> {
        let target = Xform::from_isometry(&self.tip_for(pose));
        let sols = self.solver.ik_track(&target, current)?;
        // The nearest solution, by joint distance alone: along a path the solution to follow
        // is the continuous one (the limit margin of `best_for` could pick another branch).
        let d2 = |q: &[f64]| q.iter().zip(current).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
        let found = sols.solutions.len();
        let best = sols
            .solutions
            .into_iter()
            .filter(|s| s.within_limits)
            .min_by(|a, b| d2(&a.q).total_cmp(&d2(&b.q)));
        match best {
            Some(s) => Ok((s.q, None)),
            None => Err(ArmIkError::NoneWithinLimits { found }),
        }
    }
    fn link_points(&self, q: &[f64]) -> Vec<Point3<f64>> {
        let mut pts = vec![self.mount * Point3::origin()];
        let frames = self.chain().frames(q);
        for f in &frames {
            let p = self.mount * Point3::from(f.p);
            if pts.last().map_or(true, |l: &Point3<f64>| (l - p).norm() > 1e-9) {
                pts.push(p);
            }
        }
        let tip = frames.last().copied().unwrap_or_else(Xform::identity);
        pts.push(self.mount * tip.to_isometry() * self.tool * Point3::origin());
        pts
    }
    fn home(&self) -> Vec<f64> {
        self.home
            .get_or_init(|| self.find_home().unwrap_or_else(|| self.chain().mid_configuration()))
            .clone()
    }
}

/// Either arm: what imitation and the simulated world hold.
#[derive(Debug, Clone)]
pub enum ArmModel {
    /// A six-joint DH robot file (the PUMA 560 by default).
    Dh(Box<Robot>),
    /// A URDF chain (six or more joints) placed at the table.
    Chain(Box<MountedChain>),
}

impl ArmModel {
    /// The arm as the planner's trait object.
    pub fn kinematics(&self) -> &dyn ArmKinematics {
        match self {
            ArmModel::Dh(r) => r.as_ref(),
            ArmModel::Chain(c) => c.as_ref(),
        }
    }
    /// What the arm's URDF file left to the specification's defaults, for the user to check
    /// (none for a DH robot).
    pub fn warnings(&self) -> &[UrdfWarning] {
        match self {
            ArmModel::Dh(_) => &[],
            ArmModel::Chain(c) => c.warnings(),
        }
    }
    /// The robot's name (the DH file's `name`, the URDF's robot name).
    pub fn name(&self) -> &str {
        match self {
            ArmModel::Dh(r) => &r.model().name,
            ArmModel::Chain(c) => &c.chain().robot,
        }
    }
}

impl ArmModel {
    /// [`ArmKinematics::home`].
    pub fn home(&self) -> Vec<f64> {
        self.kinematics().home()
    }
    /// [`ArmKinematics::tool_pose`].
    pub fn tool_pose(&self, q: &[f64]) -> ToolPose {
        self.kinematics().tool_pose(q)
    }
    /// [`ArmKinematics::gripper`].
    pub fn gripper(&self) -> &GripperSpec {
        self.kinematics().gripper()
    }
}

impl From<Robot> for ArmModel {
    fn from(r: Robot) -> Self {
        ArmModel::Dh(Box::new(r))
    }
}

impl From<MountedChain> for ArmModel {
    fn from(c: MountedChain) -> Self {
        ArmModel::Chain(Box::new(c))
    }
}

impl ArmKinematics for ArmModel {
    fn joint_names(&self) -> Vec<String> {
        self.kinematics().joint_names()
    }
    fn lower(&self) -> &[f64] {
        self.kinematics().lower()
    }
    fn upper(&self) -> &[f64] {
        self.kinematics().upper()
    }
    fn max_velocity(&self) -> &[f64] {
        self.kinematics().max_velocity()
    }
    fn gripper(&self) -> &GripperSpec {
        self.kinematics().gripper()
    }
    fn tool_pose(&self, q: &[f64]) -> ToolPose {
        self.kinematics().tool_pose(q)
    }
    fn ik_tool_nearest(
        &self,
        pose: &ToolPose,
        current: &[f64],
    ) -> Result<(Vec<f64>, Option<Branch>), ArmIkError> {
        self.kinematics().ik_tool_nearest(pose, current)
    }
    fn link_points(&self, q: &[f64]) -> Vec<Point3<f64>> {
        self.kinematics().link_points(q)
    }
    fn home(&self) -> Vec<f64> {
        self.kinematics().home()
    }
}
