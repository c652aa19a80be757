//! Placing a URDF arm at the table: the mount file `NAME.mount.json` next to `NAME.urdf`
//! (base link pose in the table frame, tool centre point in the tip link's frame, gripper;
//! docs/formats.md), and [`load_arm`], the `--robot NAME|PATH [--mount …]` of imitation.

use std::path::{Path, PathBuf};

use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

use super::arm_model::{ArmModel, MountError, MountedChain};
use super::robot::{GripperSpec, Origin};
use super::robots::{find_robot, FindRobotError, RobotSource};
use super::urdf::UrdfError;
use mimesis_core::json::JsonError;

/// The built-in mount files: robot name and text (the same bytes as `kb/robots/`).
pub const BUILTIN_MOUNTS: [(&str, &str); 2] = [
    ("ur5e", include_str!("../../../kb/robots/ur5e.mount.json")),
    ("panda", include_str!("../../../kb/robots/panda.mount.json")),
];

/// A mount file (`kb/robots/NAME.mount.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountFile {
    /// Schema version (1).
    pub version: u32,
    /// Where the numbers come from and why (free text).
    #[serde(default)]
    pub notes: Vec<String>,
    /// The base link's pose in the table frame.
    pub base: Origin,
    /// The tool centre point in the tip link's frame (tool z along the approach, fingers
    /// closing along tool y).
    pub tool: Origin,
    /// The gripper.
    pub gripper: GripperSpec,
}

/// Why an arm for imitation could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadArmError {
    /// The robot could not be found or read.
    #[error(transparent)]
    Find(#[from] FindRobotError),
    /// The URDF has no such chain.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The mount file could not be read.
    #[error("cannot read {}: {reason}", path.display())]
    MountRead {
        /// The mount file.
        path: PathBuf,
        /// What the system said.
        reason: String,
    },
    /// The mount file is not a mount document.
    #[error(transparent)]
    MountJson(JsonError),
    /// A field of the mount file holds a value that cannot place an arm.
    #[error("{}: {field} = {value}: {reason}", path.display())]
    MountInvalid {
        /// The mount file.
        path: PathBuf,
        /// The field, e.g. `base.xyz[2]` or `gripper.max_opening`.
        field: String,
        /// Its value as written.
        value: String,
        /// The rule it breaks.
        reason: MountProblem,
    },
    /// A URDF arm without a mount file and without `--mount`.
    #[error("robot '{robot}' has no placement at the table: write {} (docs/formats.md) or give --mount X Y Z ROLL PITCH YAW", expected.display())]
    NoMount {
        /// The robot asked for.
        robot: String,
        /// The mount file looked for.
        expected: PathBuf,
    },
    /// `--mount`, `--base` or `--tip` given for a DH robot file (it carries its base).
    #[error(
        "--mount, --base and --tip apply to URDF robots (a DH robot file carries its base pose)"
    )]
    NotUrdf,
    /// The chain cannot be an imitation arm.
    #[error(transparent)]
    Mount(#[from] MountError),
}

/// The rule a mount file's field breaks ([`LoadArmError::MountInvalid`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MountProblem {
    /// A `version` this program does not read.
    #[error("this program reads version 1")]
    Version,
    /// NaN or infinite.
    #[error("not a finite number")]
    NotFinite,
    /// A gripper opening or speed that is not positive.
    #[error("must be a number above 0")]
    NotPositive,
}

impl MountFile {
    /// Parses a mount document; `path` names the source in errors.
    pub fn parse(text: &str, path: &Path) -> Result<MountFile, LoadArmError> {
        let invalid = |field: String, value: String, reason| LoadArmError::MountInvalid {
            path: path.to_path_buf(),
            field,
            value,
            reason,
        };
        let m: MountFile =
            mimesis_core::json::from_str(text, path).map_err(LoadArmError::MountJson)?;
        if m.version != 1 {
            let v = m.version.to_string();
            return Err(invalid("version".into(), v, MountProblem::Version));
        }
        let vectors = [
            ("base.xyz", &m.base.xyz),
            ("base.rpy", &m.base.rpy),
            ("tool.xyz", &m.tool.xyz),
            ("tool.rpy", &m.tool.rpy),
        ];
        for (name, v) in vectors {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                let field = format!("{name}[{i}]");
                return Err(invalid(field, v[i].to_string(), MountProblem::NotFinite));
            }
        }
        let g = &m.gripper;
        for (name, v) in [("max_opening", g.max_opening), ("closing_speed", g.closing_speed)] {
            if !(v.is_finite() && v > 0.0) {
                let field = format!("gripper.{name}");
                return Err(invalid(field, v.to_string(), MountProblem::NotPositive));
            }
        }
        Ok(m)
    }
}

/// The arm imitation drives for `--robot NAME|PATH` (None: the PUMA 560 of `KB/robots/
/// puma560.json`, or the built-in one), `--base`/`--tip` links and `--mount` (the base link's
/// pose in the table frame, overriding the mount file's). A URDF arm `DIR/NAME.urdf` is placed
/// by `DIR/NAME.mount.json` (built-in arms by their built-in mount) unless `mount` is given.
/// What a URDF arm's file left to the specification's defaults is kept for the caller to tell
/// the user ([`ArmModel::warnings`]).
pub fn load_arm(
    robot: Option<&str>,
    kb: &Path,
    base: Option<&str>,
    tip: Option<&str>,
    mount: Option<Isometry3<f64>>,
) -> Result<ArmModel, LoadArmError> {
    let arg = robot.or_else(|| kb.join("robots/puma560.json").is_file().then_some("puma560"));
    match find_robot(arg, kb)? {
        RobotSource::Dh(r) => {
            if mount.is_some() || base.is_some() || tip.is_some() {
                return Err(LoadArmError::NotUrdf);
            }
            Ok(ArmModel::Dh(r))
        }
        RobotSource::Urdf(tree) => {
            let chain = tree.chain(base, tip)?;
            let warnings = tree.warnings(&chain);
            let name = arg.unwrap_or_default();
            let as_path = Path::new(name);
            let mount_path = if as_path.is_file() {
                as_path.with_extension("mount.json")
            } else {
                kb.join("robots").join(format!("{name}.mount.json"))
            };
            let file = if mount_path.is_file() {
                let text = std::fs::read_to_string(&mount_path).map_err(|e| {
                    LoadArmError::MountRead { path: mount_path.clone(), reason: e.to_string() }
                })?;
                Some(MountFile::parse(&text, &mount_path)?)
            } else if let Some((n, text)) = BUILTIN_MOUNTS.iter().find(|(n, _)| *n == name) {
                Some(MountFile::parse(text, Path::new(&format!("<built-in {n}.mount.json>")))?)
            } else {
                None
            };
            let (base_pose, tool, gripper) = match (file, mount) {
                (Some(f), m) => {
                    (m.unwrap_or_else(|| f.base.isometry()), f.tool.isometry(), f.gripper)
                }
                (None, Some(m)) => (m, DEFAULT_TOOL.isometry(), DEFAULT_GRIPPER),
                (None, None) => {
                    return Err(LoadArmError::NoMount {
                        robot: name.to_string(),
                        expected: mount_path,
                    })
                }
            };
            let arm = MountedChain::new(chain, base_pose, tool, gripper)?.with_warnings(warnings);
            Ok(ArmModel::Chain(Box::new(arm)))
        }
    }
}

/// The tool of an arm placed by `--mount` alone: the PUMA's parallel gripper, its tool centre
/// point 0.12 m along the tip link's z axis.
pub const DEFAULT_TOOL: Origin = Origin { xyz: [0.0, 0.0, 0.12], rpy: [0.0, 0.0, 0.0] };
/// The gripper of an arm placed by `--mount` alone: 0.10 m opening at 0.10 m/s.
pub const DEFAULT_GRIPPER: GripperSpec = GripperSpec { max_opening: 0.10, closing_speed: 0.10 };
