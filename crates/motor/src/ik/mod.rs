//! Inverse kinematics: every distinct joint configuration that puts the arm's last frame at a
//! pose, each checked by forward kinematics.
//!
//! * [`spherical`]: the closed form of the PUMA geometry (spherical wrist), on the DH
//!   [`crate::Robot`], eight branches;
//! * [`spherical_chain`]: the same closed form for a URDF chain with the PUMA's geometry;
//! * [`parallel`]: the closed form of arms with three parallel axes (UR-like), on a URDF
//!   [`crate::chain::Chain`] whose geometry fits, detected from the axes, eight solutions;
//! * [`numeric`]: damped least squares (Levenberg–Marquardt) from several diverse seeds, for
//!   any chain, redundant ones included;
//! * [`solve`]: the choice between them for a chain, and the choice among the solutions.
//!
//! The chain solvers share the types below: a solution is a joint vector (radians, metres
//! for prismatic joints) with its residual error against the target.

pub mod numeric;
pub mod parallel;
pub mod solve;
pub mod spherical;
pub mod spherical_chain;

pub use spherical::*;

use crate::rigid::PoseError;

/// The residual a chain solution must meet, metres and radians.
pub const CHAIN_TOL: f64 = 1e-9;

/// Which solver produced a chain's solutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The closed form of the PUMA geometry (spherical wrist).
    Spherical,
    /// The closed form of three parallel axes (UR-like).
    Parallel,
    /// Damped least squares from several seeds.
    Numeric,
}

/// One solution for a chain.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ChainSolution {
    /// Joint values, base to tip (radians; metres for prismatic joints), each turning joint
    /// shifted by a multiple of 2π into its limits where possible (nearest the seed).
    pub q: Vec<f64>,
    /// Whether every joint lies within its limits.
    pub within_limits: bool,
    /// Distance between the reached and the asked tip position, metres.
    pub position_error: f64,
    /// Angle between the reached and the asked tip orientation, radians.
    pub rotation_error: f64,
}

/// Why a chain pose has no solution.
/// Why a closed-form solver finds no configuration for a pose (see
/// [`ChainIkError::Unreachable`]). Distances in metres, angles in radians.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unreachable {
    /// A UR-like arm: the wrist point is nearer to the joint-1 axis than the shoulder offset.
    #[error("out of reach: the wrist point is {distance:.6} m from the joint-1 axis, nearer than the shoulder offset d4 = {offset:.6} m")]
    InsideShoulderOffset {
        /// Distance of the wrist point from the joint-1 axis, m.
        distance: f64,
        /// |d4|, m.
        offset: f64,
    },
    /// A UR-like arm: the tool axis cannot be aligned (the last shoulder branch tried).
    #[error("out of reach: the tool axis cannot be reached for θ1 = {theta1:.4} (cos θ5 = {cos_theta5:.6})")]
    ToolAxis {
        /// The shoulder angle tried, rad.
        theta1: f64,
        /// The cosine θ5 would need (beyond ±1).
        cos_theta5: f64,
    },
    /// A UR-like arm: the wrist lies outside the annulus the upper arm and forearm span.
    #[error("out of reach: the wrist is {distance:.6} m from the shoulder, outside the arm's {min:.6}…{max:.6} m")]
    WristDistance {
        /// Distance from the shoulder to the wrist, m.
        distance: f64,
        /// |a2 − a3|, m.
        min: f64,
        /// |a2| + |a3|, m.
        max: f64,
    },
    /// A spherical-wrist arm: the geometric solver's reason.
    #[error(transparent)]
    SphericalWrist(IkError),
    /// Every branch of the closed form gave a configuration, but none reproduces the pose
    /// within [`CHAIN_TOL`] (the chain departs from the geometry the closed form assumes).
    #[error("no branch of the closed form reproduces the pose within {tolerance:e}")]
    NoBranchMatches {
        /// The tolerance, m and rad.
        tolerance: f64,
    },
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChainIkError {
    /// The target is not a rigid transform.
    #[error("not a rigid transform: {0}")]
    Pose(#[from] PoseError),
    /// The seed has the wrong number of joints.
    #[error("the seed configuration has {found} values; the chain has {expected} joints")]
    SeedLength {
        /// Joints of the chain.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// The seed holds a non-finite value.
    #[error("seed configuration: joint {joint} = {value} is not a finite number")]
    BadSeed {
        /// 1-based joint number.
        joint: usize,
        /// The value.
        value: f64,
    },
    /// The tip cannot be that far from the first joint, whatever the joints do.
    #[error("out of reach: the target is {distance:.6} m from the first joint, beyond the chain's reach of {reach:.6} m")]
    OutOfReach {
        /// Distance from the first joint's origin to the target position, m.
        distance: f64,
        /// The chain's reach bound, m.
        reach: f64,
    },
    /// The closed form says the pose cannot be reached (the geometry's own reason).
    #[error("{reason}")]
    Unreachable {
        /// Which equation has no solution, with its numbers.
        reason: Unreachable,
    },
    /// The numerical solver did not converge from any seed.
    #[error("no solution found from {seeds} seeds: the best came within {position_error:.3e} m and {rotation_error:.3e} rad (probably out of reach or at the joint limits)")]
    NotConverged {
        /// Seeds tried.
        seeds: usize,
        /// Best residual position error, m.
        position_error: f64,
        /// Best residual rotation error, rad.
        rotation_error: f64,
    },
}
