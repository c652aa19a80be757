//! From the table to the arm: a table pose (x, y, θ) at a height above the table becomes a tool
//! pose pointing straight down with yaw θ, and the flange pose the IK solves for.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::ik::{IkError, IkSolution};
use super::robot::{Config, Robot};

/// A tool pose over the table: the tool centre point at `(x, y, z)` in the table frame (metres,
/// z above the table surface), tool z axis pointing straight down, tool x axis at yaw `theta`
/// (radians from +x towards +y); the fingers close along the tool y axis, across `theta`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ToolPose {
    /// Tool centre point, metres, table frame.
    pub x: f64,
    /// Tool centre point, metres, table frame.
    pub y: f64,
    /// Height of the tool centre point above the table surface, metres.
    pub z: f64,
    /// Yaw of the tool x axis, radians.
    pub theta: f64,
}

impl ToolPose {
    /// A pose at table point `(x, y)`, height `z`, yaw `theta`.
    pub fn new(x: f64, y: f64, z: f64, theta: f64) -> ToolPose {
        ToolPose { x, y, z, theta }
    }

    /// The same pose at another height.
    pub fn at_height(self, z: f64) -> ToolPose {
        ToolPose { z, ..self }
    }

    /// The pose as an isometry in the table frame: `Tr(x, y, z) · Rz(θ) · Rx(π)`.
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x, self.y, self.z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.theta)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        )
    }

    /// Straight-line distance between the tool centre points, metres.
    pub fn distance(&self, other: &ToolPose) -> f64 {
        ((self.x - other.x).powi(2) + (self.y - other.y).powi(2) + (self.z - other.z).powi(2))
            .sqrt()
    }
}

impl Robot {
    /// Flange pose in the base frame that puts the tool at a [`ToolPose`].
    pub fn flange_for(&self, pose: &ToolPose) -> Isometry3<f64> {
        self.flange_for_tool(&pose.isometry())
    }

    /// The IK solution within limits nearest `current` that puts the tool at `pose`.
    pub fn ik_tool(&self, pose: &ToolPose, current: &Config) -> Result<IkSolution, IkError> {
        self.ik_nearest(&self.flange_for(pose), current)
    }

    /// The tool pose reached at `q`, read back as a [`ToolPose`] (yaw from the tool x axis;
    /// meaningful when the tool points down).
    pub fn tool_pose(&self, q: &Config) -> ToolPose {
        let t = self.fk_tool(q);
        let x_axis = t.rotation * Vector3::x();
        let p = t.translation.vector;
        ToolPose { x: p.x, y: p.y, z: p.z, theta: x_axis.y.atan2(x_axis.x) }
    }

    /// A comfortable start configuration: the tool pointing down above the table's centre at
    /// 0.1 m, yaw 0: of the solutions within limits the first in branch order (right, up,
    /// no-flip first). All zeros if none (a robot file placed elsewhere).
    pub fn home(&self) -> Config {
        let pose = ToolPose::new(
            mimesis_core::scene::TABLE_LENGTH / 2.0,
            mimesis_core::scene::TABLE_WIDTH / 2.0,
            0.1,
            0.0,
        );
        let sols = self.ik(&self.flange_for(&pose), &[0.0; 6]);
        match sols {
            Ok(s) => s
                .iter()
                .filter(|s| s.within_limits)
                .min_by_key(|s| {
                    (s.branch.shoulder as u8, s.branch.elbow as u8, s.branch.wrist as u8)
                })
                .map(|s| s.q)
                .unwrap_or([0.0; 6]),
            Err(_) => [0.0; 6],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tool_points_down_with_yaw() {
        let p = ToolPose::new(0.3, 0.2, 0.1, 0.7).isometry();
        let z = p.rotation * Vector3::z();
        let x = p.rotation * Vector3::x();
        assert!((z + Vector3::z()).norm() < 1e-15);
        assert!((x.y.atan2(x.x) - 0.7).abs() < 1e-15);
        let r = Robot::puma560();
        let q = r.home();
        let back = r.tool_pose(&q);
        assert!(
            (back.x - 0.6).abs() < 1e-9 && (back.z - 0.1).abs() < 1e-9 && back.theta.abs() < 1e-9
        );
    }
}
