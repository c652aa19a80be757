//! IK for a chain: the closed form when the chain's geometry allows it (detected once, when
//! the solver is built), the numerical solver otherwise; and the choice among the solutions.

use nalgebra::{Isometry3, Matrix4};

use super::numeric::{self, NumericOptions};
use super::{ChainIkError, ChainSolution, Method};
use crate::chain::{Chain, Xform};
use crate::rigid::rigid_from_matrix;

/// Every distinct solution of one pose, and how they were found.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSolutions {
    /// The solver.
    pub method: Method,
    /// The solutions (at least one), within limits first as found.
    pub solutions: Vec<ChainSolution>,
}

impl ChainSolutions {
    /// The solution to move to from `current`: within limits, with the least
    /// `Σ (q − current)² − w · margin`, the margin being the smallest distance of a joint to
    /// its limits as a fraction of its range (w = 0.5 rad²: between two equally near
    /// solutions the one away from its limits wins; a far one never beats a near one by margin
    /// alone).
    pub fn best_for(&self, chain: &Chain, current: &[f64]) -> Option<&ChainSolution> {
        let cost = |s: &ChainSolution| {
            let d2: f64 = s.q.iter().zip(current).map(|(a, b)| (a - b) * (a - b)).sum();
            d2 - 0.5 * limit_margin(chain, &s.q)
        };
        self.solutions.iter().filter(|s| s.within_limits).min_by(|a, b| cost(a).total_cmp(&cost(b)))
    }
}

/// The smallest distance of a joint to its limits as a fraction of its range, 0 to 0.5
/// (0.5 for a chain of continuous joints).
pub fn limit_margin(chain: &Chain, q: &[f64]) -> f64 {
    chain
        .joints
        .iter()
        .zip(q)
        .filter(|(j, _)| j.lower.is_finite())
        .map(|(j, v)| ((v - j.lower).min(j.upper - v) / (j.upper - j.lower)).max(0.0))
        .fold(0.5, f64::min)
}

/// A chain with its IK solver chosen.
#[derive(Debug, Clone)]
pub struct ChainSolver {
    chain: Chain,
    parallel: Option<super::parallel::ParallelArm>,
    spherical: Option<super::spherical_chain::SphericalArm>,
    /// Options of the numerical solver.
    pub options: NumericOptions,
}

impl ChainSolver {
    /// Chooses the solver: a closed form when the geometry fits (three parallel axes, or the
    /// PUMA's spherical wrist), the numerical one otherwise.
    pub fn new(chain: Chain) -> ChainSolver {
        let parallel = super::parallel::ParallelArm::detect(&chain);
        let spherical = match parallel {
            None => super::spherical_chain::SphericalArm::detect(&chain),
            Some(_) => None,
        };
        ChainSolver { chain, parallel, spherical, options: NumericOptions::default() }
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The solver used.
    pub fn method(&self) -> Method {
        if self.parallel.is_some() {
            Method::Parallel
        } else if self.spherical.is_some() {
            Method::Spherical
        } else {
            Method::Numeric
        }
    }

    /// Every distinct solution for a tip pose in the base frame; `seed` (the current
    /// configuration) picks each turning joint's 2π representative and seeds the numerical
    /// solver.
    pub fn ik_xform(&self, target: &Xform, seed: &[f64]) -> Result<ChainSolutions, ChainIkError> {
        numeric::check_seed(&self.chain, seed)?;
        let method = self.method();
        let solutions = match (&self.parallel, &self.spherical) {
            (Some(p), _) => p.solve(&self.chain, target, seed)?,
            (None, Some(s)) => s.solve(&self.chain, target, seed)?,
            (None, None) => numeric::solve(&self.chain, target, seed, &self.options)?,
        };
        Ok(ChainSolutions { method, solutions })
    }

    /// [`ChainSolver::ik_xform`] for an isometry.
    pub fn ik(
        &self,
        target: &Isometry3<f64>,
        seed: &[f64],
    ) -> Result<ChainSolutions, ChainIkError> {
        self.ik_xform(&Xform::from_isometry(target), seed)
    }

    /// [`ChainSolver::ik`] for a 4×4 matrix, validated as a rigid transform first.
    pub fn ik_matrix(
        &self,
        t: &Matrix4<f64>,
        seed: &[f64],
    ) -> Result<ChainSolutions, ChainIkError> {
        self.ik(&rigid_from_matrix(t)?, seed)
    }

    /// The solutions to follow a path with, from `previous` (the configuration of the last
    /// sample): the closed forms' every solution (the caller takes the nearest); for the
    /// numerical solver the one descent from `previous`
    /// ([`numeric::descend_from`]: a redundant arm's redundancy resolved by the least joint
    /// motion, kept away from the limits). When that descent does not converge the path has
    /// left what the arm reaches continuously from there: another seed's solution would be a
    /// jump, so none is sought (`NotConverged` with the residual of the descent).
    pub fn ik_track(
        &self,
        target: &Xform,
        previous: &[f64],
    ) -> Result<ChainSolutions, ChainIkError> {
        if self.method() != Method::Numeric {
            return self.ik_xform(target, previous);
        }
        match numeric::descend_from(&self.chain, target, previous, &self.options)? {
            Ok(s) => Ok(ChainSolutions { method: Method::Numeric, solutions: vec![s] }),
            Err((position_error, rotation_error)) => {
                Err(ChainIkError::NotConverged { seeds: 1, position_error, rotation_error })
            }
        }
    }

    /// The first solution the solver finds (numerical: the first seed that converges).
    pub fn ik_first(&self, target: &Xform, seed: &[f64]) -> Result<ChainSolution, ChainIkError> {
        match self.method() {
            Method::Parallel | Method::Spherical => {
                Ok(self.ik_xform(target, seed)?.solutions.swap_remove(0))
            }
            Method::Numeric => {
                let opts = NumericOptions { max_solutions: 1, ..self.options };
                Ok(numeric::solve(&self.chain, target, seed, &opts)?.swap_remove(0))
            }
        }
    }
}
