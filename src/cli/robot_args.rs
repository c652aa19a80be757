//! The arm a command drives (`--robot`, `--base`, `--tip`, `--mount`, `--deg`): one set of
//! flags shared by `imitate` and `watch --execute`, turned into an [`ArmModel`] here.

use std::path::Path;

use super::CliError;
use crate::motor::{load_arm, pose_from_xyz_rpy, ArmModel};

/// The arm's flags.
#[derive(Debug, Clone, clap::Args)]
pub struct RobotArgs {
    /// The arm: a name (KB/robots/NAME.json or NAME.urdf, then the built-in puma560, ur5e,
    /// panda) or a path to a DH robot file (.json) or a URDF (.urdf) of six or more movable
    /// joints. Default: the PUMA 560. A URDF arm is placed at the table by NAME.mount.json
    /// next to it (the built-in ur5e and panda have one) or by --mount.
    #[arg(long, value_name = "NAME|PATH")]
    pub robot: Option<String>,
    /// URDF only: the base link (default: the root link).
    #[arg(long, value_name = "LINK")]
    pub base: Option<String>,
    /// URDF only: the tip link the tool is fixed to (default: the end of the longest chain of
    /// movable joints, or the hand where a gripper's fingers fork off it).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// URDF only: the base link's pose in the table frame, position (m) and roll, pitch, yaw
    /// (rad, or degrees with --deg), instead of the mount file's.
    #[arg(long, num_args = 6, allow_negative_numbers = true,
          value_names = ["X", "Y", "Z", "ROLL", "PITCH", "YAW"])]
    pub mount: Option<Vec<f64>>,
    /// --mount's angles are in degrees.
    #[arg(long)]
    pub deg: bool,
}

impl RobotArgs {
    /// The arm these flags ask for, robots looked up in `kb/robots/`; bad input (exit 2)
    /// names the flag or file at fault.
    pub fn load(&self, kb: &Path) -> Result<ArmModel, CliError> {
        let mount = match &self.mount {
            None => None,
            Some(m) => {
                if let Some(v) = m.iter().find(|v| !v.is_finite()) {
                    return Err(CliError::bad_input(format!(
                        "--mount: {v} is not a finite number"
                    )));
                }
                let unit = |x: f64| if self.deg { x.to_radians() } else { x };
                let pose =
                    pose_from_xyz_rpy([m[0], m[1], m[2]], [unit(m[3]), unit(m[4]), unit(m[5])])
                        .map_err(|e| CliError::bad_input(format!("--mount: {e}")))?;
                Some(pose)
            }
        };
        let arm =
            load_arm(self.robot.as_deref(), kb, self.base.as_deref(), self.tip.as_deref(), mount)
                .map_err(CliError::bad_input)?;
        for w in arm.warnings() {
            eprintln!("warning: {w}");
        }
        Ok(arm)
    }
}
