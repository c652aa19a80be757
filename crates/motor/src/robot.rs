//! The robot model: a six-joint arm in standard Denavit–Hartenberg form, its joint and velocity
//! limits, where its base stands on the table and the gripper on its flange.
//!
//! The file format (`kb/robots/*.json`) is [`RobotModel`]; [`Robot`] is the validated model the
//! kinematics run on. The closed-form inverse kinematics needs the PUMA geometry (spherical
//! wrist, α = π/2, 0, −π/2, π/2, −π/2, 0, a1 = d2 = a4 = a5 = a6 = d5 = 0), so a file that
//! breaks it is refused with the field named.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

use mimesis_core::json::JsonError;
use mimesis_core::kb::KbError;
use mimesis_core::scene::SCHEMA_VERSION;

/// A joint configuration: the six joint angles, radians.
pub type Config = [f64; 6];

/// Number of joints of the arms this module models.
pub const JOINTS: usize = 6;

/// The built-in default robot file (the same bytes as `kb/robots/puma560.json`).
pub const PUMA560_JSON: &str = include_str!("../../../kb/robots/puma560.json");

fn default_version() -> u32 {
    SCHEMA_VERSION
}

/// One joint in standard DH: `A = Rz(q + offset) · Tz(d) · Tx(a) · Rx(alpha)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Name (as in the trajectory's `joint_names`).
    pub name: String,
    /// Link length a, metres.
    pub a: f64,
    /// Link twist α, radians.
    pub alpha: f64,
    /// Link offset d, metres.
    pub d: f64,
    /// Joint-angle offset, radians: the DH angle is `q + offset`.
    #[serde(default)]
    pub offset: f64,
    /// Lower joint limit, radians.
    pub lower: f64,
    /// Upper joint limit, radians.
    pub upper: f64,
    /// Largest joint speed allowed, rad/s (> 0).
    pub max_velocity: f64,
}

/// A rigid placement: translation (metres) and roll–pitch–yaw (radians, URDF convention
/// `R = Rz(yaw) · Ry(pitch) · Rx(roll)`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    /// Translation x, y, z, metres.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw, radians.
    pub rpy: [f64; 3],
}

impl Origin {
    /// The placement as an isometry.
    pub fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.xyz;
        let [r, p, w] = self.rpy;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, p, w),
        )
    }
}

/// The parallel gripper on the flange.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperSpec {
    /// Widest opening between the fingers, metres.
    pub max_opening: f64,
    /// Closing (and opening) speed of the fingers, m/s.
    pub closing_speed: f64,
}

/// A robot file as stored in `kb/robots/` (see `kb/robots/puma560.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotModel {
    /// Schema version; absent means 1.
    #[serde(default = "default_version")]
    pub version: u32,
    /// Human name, e.g. `PUMA 560`.
    pub name: String,
    /// Where the numbers come from and why (free text).
    #[serde(default)]
    pub notes: Vec<String>,
    /// The six joints, base to flange.
    pub joints: Vec<JointSpec>,
    /// Pose of the robot's base frame (DH frame 0) in the table frame.
    pub base: Origin,
    /// Pose of the tool centre point in the flange frame (frame 6).
    pub tool: Origin,
    /// The gripper.
    pub gripper: GripperSpec,
}

/// What is wrong with a robot file, naming the file and field.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The file could not be read or is not a robot document.
    #[error(transparent)]
    Kb(#[from] KbError),
    /// The text is not a robot document.
    #[error(transparent)]
    Parse(#[from] JsonError),
    /// A field holds a value this module cannot use.
    #[error("{path}: {field} = {value}: {reason}")]
    Invalid {
        /// The file (or `<input>`).
        path: PathBuf,
        /// The field, e.g. `joints[3].a`.
        field: String,
        /// The offending value, as text.
        value: String,
        /// The rule it breaks.
        reason: RobotProblem,
    },
}

/// The rule a robot document's field breaks ([`RobotError::Invalid`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotProblem {
    /// A `version` this program does not read.
    #[error("this program reads version {SCHEMA_VERSION}")]
    Version,
    /// Another number of joints than six.
    #[error("the arm must have exactly 6 joints")]
    JointCount,
    /// NaN or infinite.
    #[error("must be a finite number")]
    NotFinite,
    /// A joint's lower limit not below its upper one (radians or metres).
    #[error("must be below upper = {upper}")]
    LowerNotBelowUpper {
        /// The joint's upper limit.
        upper: f64,
    },
    /// A joint range wider than two turns.
    #[error("a joint range wider than two turns (4π) is not supported")]
    RangeOverTwoTurns,
    /// A speed, opening or closing speed that is not positive.
    #[error("must be > 0")]
    NotPositive,
    /// A twist that is not the PUMA's, which the closed-form IK needs.
    #[error("the closed-form IK needs the PUMA twists (π/2, 0, −π/2, π/2, −π/2, 0); joint {joint} must have alpha = {alpha}")]
    Twist {
        /// The joint, from 1.
        joint: usize,
        /// The twist it must have, radians.
        alpha: f64,
    },
    /// A link length or offset the PUMA geometry (spherical wrist) has as 0.
    #[error("must be 0 for the closed-form IK (PUMA geometry, spherical wrist)")]
    NotZero,
    /// An upper arm of no length.
    #[error("upper-arm length must be > 0")]
    UpperArm,
    /// A forearm of no length.
    #[error("forearm length must be > 0")]
    Forearm,
}

/// Per-joint DH data precomputed for the kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dh {
    pub a: f64,
    pub d: f64,
    pub ca: f64,
    pub sa: f64,
    pub offset: f64,
}

/// A validated robot: DH chain, limits, base and tool. Cheap to clone.
///
/// Joint angles are radians ([`Config`]); poses are isometries in metres: the flange (frame 6)
/// in the base frame for [`Robot::fk`]/[`Robot::ik`], the tool in the table frame for
/// [`Robot::fk_tool`].
///
/// ```
/// use mimesis_motor::Robot;
///
/// let robot = Robot::puma560();
/// let q = [0.1, 0.5, -0.8, 0.2, 0.6, 0.3];
/// assert!(robot.within_limits(&q, 0.0));
/// let flange = robot.fk(&q);
/// // Closed-form IK gives every branch that reaches the pose; one of them is q again.
/// let solutions = robot.ik(&flange, &q).unwrap();
/// assert!(solutions.len() <= 8);
/// let back = solutions.nearest_to(&q).unwrap();
/// assert!(mimesis_motor::ik::distance2(&back.q, &q) < 1e-18);
/// ```
#[derive(Debug, Clone)]
pub struct Robot {
    model: RobotModel,
    pub(crate) dh: [Dh; JOINTS],
    pub(crate) lower: Config,
    pub(crate) upper: Config,
    pub(crate) vmax: Config,
    base: Isometry3<f64>,
    base_inv: Isometry3<f64>,
    tool: Isometry3<f64>,
    tool_inv: Isometry3<f64>,
}

/// The α pattern and zero parameters the closed-form IK relies on.
const ALPHA: [f64; JOINTS] = [FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, 0.0];
const GEOMETRY_TOL: f64 = 1e-12;

impl Robot {
    /// The default robot: the PUMA 560 of docs/motor.md (`kb/robots/puma560.json`, built in).
    pub fn puma560() -> Robot {
        Robot::from_json_str(PUMA560_JSON, Path::new("kb/robots/puma560.json"))
            .expect("the built-in PUMA 560 file is valid")
    }

    /// Reads and validates a robot file (`mimesis_core::kb::load_json`: version checked).
    pub fn load(path: &Path) -> Result<Robot, RobotError> {
        let model: RobotModel = mimesis_core::kb::load_json(path)?;
        Robot::new(model, path)
    }

    /// Parses and validates a robot document; `path` only names the source in errors.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Robot, RobotError> {
        let model: RobotModel = mimesis_core::json::from_str(text, path)?;
        if model.version != SCHEMA_VERSION {
            return Err(RobotError::Invalid {
                path: path.to_path_buf(),
                field: "version".into(),
                value: model.version.to_string(),
                reason: RobotProblem::Version,
            });
        }
        Robot::new(model, path)
    }

    /// Validates a model: six finite joints with `lower < upper`, positive speeds, the PUMA
    /// geometry the closed-form IK needs, finite base and tool, a sane gripper.
    pub fn new(model: RobotModel, path: &Path) -> Result<Robot, RobotError> {
        let bad = |field: String, value: String, reason: RobotProblem| RobotError::Invalid {
            path: path.to_path_buf(),
            field,
            value,
            reason,
        };
        if model.joints.len() != JOINTS {
            return Err(bad(
                "joints".into(),
                format!("{} joints", model.joints.len()),
                RobotProblem::JointCount,
            ));
        }
        let mut dh = [Dh { a: 0.0, d: 0.0, ca: 1.0, sa: 0.0, offset: 0.0 }; JOINTS];
        let (mut lower, mut upper, mut vmax) = ([0.0; JOINTS], [0.0; JOINTS], [0.0; JOINTS]);
        for (i, j) in model.joints.iter().enumerate() {
            let f = |name: &str| format!("joints[{i}].{name}");
            for (name, v) in [
                ("a", j.a),
                ("alpha", j.alpha),
                ("d", j.d),
                ("offset", j.offset),
                ("lower", j.lower),
                ("upper", j.upper),
                ("max_velocity", j.max_velocity),
            ] {
                if !v.is_finite() {
                    return Err(bad(f(name), v.to_string(), RobotProblem::NotFinite));
                }
            }
            if j.lower >= j.upper {
                return Err(bad(
                    f("lower"),
                    j.lower.to_string(),
                    RobotProblem::LowerNotBelowUpper { upper: j.upper },
                ));
            }
            if j.upper - j.lower > 4.0 * std::f64::consts::PI {
                return Err(bad(f("upper"), j.upper.to_string(), RobotProblem::RangeOverTwoTurns));
            }
            if j.max_velocity <= 0.0 {
                return Err(bad(
                    f("max_velocity"),
                    j.max_velocity.to_string(),
                    RobotProblem::NotPositive,
                ));
            }
            if (j.alpha - ALPHA[i]).abs() > GEOMETRY_TOL {
                return Err(bad(
                    f("alpha"),
                    j.alpha.to_string(),
                    RobotProblem::Twist { joint: i + 1, alpha: ALPHA[i] },
                ));
            }
            let must_be_zero = match i {
                0 => Some(("a", j.a)),
                1 => Some(("d", j.d)),
                3 => Some(("a", j.a)),
                4 => (j.a != 0.0).then_some(("a", j.a)).or(Some(("d", j.d))),
                5 => Some(("a", j.a)),
                _ => None,
            };
            if let Some((name, v)) = must_be_zero {
                if v != 0.0 {
                    return Err(bad(f(name), v.to_string(), RobotProblem::NotZero));
                }
            }
            let (sa, ca) = if i == 1 || i == 5 { (0.0, 1.0) } else { j.alpha.sin_cos() };
            // Exact 0/±1 for the right angles: keeps FK free of 6e-17 residues.
            let (sa, ca) = (sa.round_if_unit(), ca.round_if_unit());
            dh[i] = Dh { a: j.a, d: j.d, ca, sa, offset: j.offset };
            lower[i] = j.lower;
            upper[i] = j.upper;
            vmax[i] = j.max_velocity;
        }
        if dh[1].a <= 0.0 {
            return Err(bad("joints[1].a".into(), dh[1].a.to_string(), RobotProblem::UpperArm));
        }
        if dh[2].a == 0.0 && dh[3].d == 0.0 {
            return Err(bad("joints[3].d".into(), "0".into(), RobotProblem::Forearm));
        }
        for (field, o) in [("base", &model.base), ("tool", &model.tool)] {
            for (k, v) in o.xyz.iter().chain(o.rpy.iter()).enumerate() {
                if !v.is_finite() {
                    let which = if k < 3 { format!("xyz[{k}]") } else { format!("rpy[{}]", k - 3) };
                    let v = v.to_string();
                    return Err(bad(format!("{field}.{which}"), v, RobotProblem::NotFinite));
                }
            }
        }
        let g = &model.gripper;
        if !(g.max_opening.is_finite() && g.max_opening > 0.0) {
            return Err(bad(
                "gripper.max_opening".into(),
                g.max_opening.to_string(),
                RobotProblem::NotPositive,
            ));
        }
        if !(g.closing_speed.is_finite() && g.closing_speed > 0.0) {
            return Err(bad(
                "gripper.closing_speed".into(),
                g.closing_speed.to_string(),
                RobotProblem::NotPositive,
            ));
        }
        let base = model.base.isometry();
        let tool = model.tool.isometry();
        Ok(Robot {
            dh,
            lower,
            upper,
            vmax,
            base,
            base_inv: base.inverse(),
            tool,
            tool_inv: tool.inverse(),
            model,
        })
    }

    /// The model as read from its file.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }
    /// The joint names, base to flange.
    pub fn joint_names(&self) -> Vec<String> {
        self.model.joints.iter().map(|j| j.name.clone()).collect()
    }
    /// Lower joint limits, radians.
    pub fn lower(&self) -> &Config {
        &self.lower
    }
    /// Upper joint limits, radians.
    pub fn upper(&self) -> &Config {
        &self.upper
    }
    /// Joint speed limits, rad/s.
    pub fn max_velocity(&self) -> &Config {
        &self.vmax
    }
    /// Pose of the base frame in the table frame.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.base
    }
    /// Pose of the tool centre point in the flange frame.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }
    /// The gripper.
    pub fn gripper(&self) -> &GripperSpec {
        &self.model.gripper
    }

    /// Whether every joint lies within its limits (with `slack` radians of tolerance).
    pub fn within_limits(&self, q: &Config, slack: f64) -> bool {
        (0..JOINTS).all(|i| q[i] >= self.lower[i] - slack && q[i] <= self.upper[i] + slack)
    }

    /// Flange pose in the base frame that puts the tool centre point at `tool_in_table`
    /// (a pose in the table frame): `base⁻¹ · tool_in_table · tool⁻¹`.
    pub fn flange_for_tool(&self, tool_in_table: &Isometry3<f64>) -> Isometry3<f64> {
        self.base_inv * tool_in_table * self.tool_inv
    }

    /// Tool centre point in the table frame for a flange pose in the base frame.
    pub fn tool_in_table(&self, flange_in_base: &Isometry3<f64>) -> Isometry3<f64> {
        self.base * flange_in_base * self.tool
    }
}

trait RoundIfUnit {
    fn round_if_unit(self) -> Self;
}
impl RoundIfUnit for f64 {
    fn round_if_unit(self) -> f64 {
        let r = self.round();
        if (self - r).abs() < 1e-15 {
            r
        } else {
            self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_model_keeps_every_digit() {
        let r = Robot::puma560();
        let m = r.model();
        assert_eq!(m.joints[0].d, 0.67183);
        assert_eq!(m.joints[1].a, 0.4318);
        assert_eq!(m.joints[2].a, 0.0203);
        assert_eq!(m.joints[2].d, 0.15005);
        assert_eq!(m.joints[3].d, 0.4318);
        assert_eq!(r.dh[0].sa, 1.0);
        assert_eq!(r.dh[0].ca, 0.0);
        assert_eq!(r.dh[2].sa, -1.0);
        assert!((r.upper[5] - 266f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn bad_fields_are_named() {
        let mut m = Robot::puma560().model().clone();
        m.joints[3].a = 0.1;
        let e = Robot::new(m, Path::new("r.json")).unwrap_err().to_string();
        assert!(e.contains("joints[3].a = 0.1"), "{e}");
        let mut m = Robot::puma560().model().clone();
        m.joints[1].lower = 5.0;
        let e = Robot::new(m, Path::new("r.json")).unwrap_err().to_string();
        assert!(e.contains("joints[1].lower"), "{e}");
        let mut m = Robot::puma560().model().clone();
        m.joints.pop();
        assert!(Robot::new(m, Path::new("r.json")).unwrap_err().to_string().contains("6 joints"));
        let mut m = Robot::puma560().model().clone();
        m.joints[4].max_velocity = f64::NAN;
        let e = Robot::new(m, Path::new("r.json")).unwrap_err().to_string();
        assert!(e.contains("joints[4].max_velocity"), "{e}");
        let e = Robot::from_json_str("{\"name\": 3}", Path::new("x.json")).unwrap_err();
        assert!(matches!(e, RobotError::Parse(JsonError { line: 1, .. })), "{e}");
    }
}
