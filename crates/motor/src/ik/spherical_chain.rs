//! The PUMA closed form ([`super::spherical`]) for a URDF chain whose geometry is the PUMA's:
//! six turning joints that fit standard DH with twists π/2, 0, −π/2, π/2, −π/2, 0 and
//! a1 = a4 = a5 = a6 = d5 = 0 (a spherical wrist, shoulder and forearm offsets allowed),
//! recognised from the axes ([`crate::dh_fit`]). The chain is rewritten as a DH [`Robot`] in the
//! DH joint variables `s_i·q_i` (limits mapped the same way) and solved there; every solution
//! is mapped back and verified by the chain's own FK.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::path::Path;

use super::numeric::{finish_measured, push_distinct};
use super::{ChainIkError, ChainSolution, Unreachable, CHAIN_TOL};
use crate::chain::{Chain, Xform};
use crate::dh_fit::DhFit;
use crate::fk::Frame;
use crate::robot::{GripperSpec, JointSpec, Origin, Robot, RobotModel};

const ALPHA: [f64; 6] = [FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, 0.0];

/// A chain recognised as a PUMA-like arm.
#[derive(Debug, Clone)]
pub struct SphericalArm {
    fit: DhFit,
    robot: Robot,
    base_inv: Xform,
    tip_inv: Xform,
}

impl SphericalArm {
    /// Recognises the geometry, or `None`.
    pub fn detect(chain: &Chain) -> Option<SphericalArm> {
        let fit = DhFit::fit(chain, ALPHA)?;
        let joints = (0..6)
            .map(|i| {
                let j = &chain.joints[i];
                let (lo, hi) = if j.lower.is_finite() {
                    let (a, b) = (fit.sign[i] * j.lower, fit.sign[i] * j.upper);
                    (a.min(b), a.max(b))
                } else {
                    (-TAU, TAU)
                };
                JointSpec {
                    name: j.name.clone(),
                    a: fit.a[i],
                    alpha: ALPHA[i],
                    d: fit.d[i],
                    offset: fit.offset[i],
                    lower: lo,
                    upper: hi,
                    max_velocity: j.max_velocity,
                }
            })
            .collect();
        let identity = Origin { xyz: [0.0; 3], rpy: [0.0; 3] };
        let model = RobotModel {
            version: mimesis_core::scene::SCHEMA_VERSION,
            name: chain.robot.clone(),
            notes: Vec::new(),
            joints,
            base: identity,
            tool: identity,
            gripper: GripperSpec { max_opening: 0.1, closing_speed: 0.1 },
        };
        // Robot::new checks every zero the closed form relies on.
        let robot = Robot::new(model, Path::new(&chain.robot)).ok()?;
        Some(SphericalArm { base_inv: fit.base.inverse(), tip_inv: fit.tip.inverse(), fit, robot })
    }

    /// Every distinct solution (up to eight) for the tip pose `target` in the base frame.
    pub fn solve(
        &self,
        chain: &Chain,
        target: &Xform,
        seed: &[f64],
    ) -> Result<Vec<ChainSolution>, ChainIkError> {
        let t06 = self.base_inv.then(target).then(&self.tip_inv);
        let frame = Frame {
            r: std::array::from_fn(|i| std::array::from_fn(|j| t06.r[(i, j)])),
            p: [t06.p.x, t06.p.y, t06.p.z],
        };
        let dh_seed: [f64; 6] = std::array::from_fn(|i| self.fit.sign[i] * seed[i]);
        let sols = self
            .robot
            .ik_frame(&frame, &dh_seed)
            .map_err(|e| ChainIkError::Unreachable { reason: Unreachable::SphericalWrist(e) })?;
        let mut out = Vec::new();
        for s in &sols {
            let th: [f64; 6] = std::array::from_fn(|i| s.q[i] + self.fit.offset[i]);
            let res = self.fit.residual(&th, &t06);
            if res.0 <= CHAIN_TOL && res.1 <= CHAIN_TOL {
                let q: [f64; 6] = std::array::from_fn(|i| self.fit.sign[i] * s.q[i]);
                push_distinct(&mut out, finish_measured(chain, &q, seed, res));
            }
        }
        if out.is_empty() {
            return Err(ChainIkError::Unreachable {
                reason: Unreachable::NoBranchMatches { tolerance: CHAIN_TOL },
            });
        }
        Ok(out)
    }
}
