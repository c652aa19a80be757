//! Numerical IK for any chain: Levenberg–Marquardt on the 6-D pose error (position in metres,
//! orientation as the rotation vector of `R_target·Rᵀ`, radians, both in the base frame) with
//! the geometric Jacobian, from several diverse seeds.
//!
//! The step is `Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e`, a 6×6 solve whatever the number of joints (the same
//! step as `(JᵀJ + λI)⁻¹ Jᵀ e`), with `λ = ‖e‖² + μ` (Sugihara 2011: large far from the
//! target, vanishing at it, so the last iterations are Gauss–Newton and converge
//! quadratically); `μ` grows tenfold when a step does not reduce the error and shrinks when it
//! does. Joints are kept within their limits after every step (a turning joint shifted by 2π
//! where that brings it inside, else clamped).
//!
//! Seeds: the given one (the current configuration), the middle of the limits, then
//! configurations drawn uniformly within the limits from a fixed-seed generator (so results
//! are reproducible). Distinct converged solutions are kept, up to
//! [`NumericOptions::max_solutions`].

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

use super::spherical::shift_into;
use super::{ChainIkError, ChainSolution, CHAIN_TOL};
use crate::chain::{Chain, JointKind, Xform};

/// How hard the numerical solver tries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumericOptions {
    /// Stop after this many distinct solutions.
    pub max_solutions: usize,
    /// Seeds tried at most (the given one included).
    pub max_seeds: usize,
    /// Iterations per seed.
    pub max_iterations: usize,
    /// Convergence: position (m) and rotation (rad) residual.
    pub tolerance: f64,
}

impl Default for NumericOptions {
    fn default() -> Self {
        NumericOptions { max_solutions: 8, max_seeds: 40, max_iterations: 100, tolerance: 1e-11 }
    }
}

/// Two solutions closer than this in every joint are one.
pub const DISTINCT: f64 = 1e-6;

/// The pose error of `t` against `target`: position (m) then rotation vector (rad), base frame.
#[inline]
pub fn pose_error(t: &Xform, target: &Xform) -> Vector6<f64> {
    let dp = target.p - t.p;
    let dr = rotation_vector(&(target.r * t.r.transpose()));
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The rotation vector (axis × angle, radians) of a rotation matrix, accurate near the
/// identity (from the skew part; `acos` of the trace loses half the digits there).
pub fn rotation_vector(m: &Matrix3<f64>) -> Vector3<f64> {
    let v = 0.5 * Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
    let s = v.norm();
    let c = 0.5 * (m.trace() - 1.0);
    if c > 0.0 {
        // sin θ = s, θ < π/2: well conditioned.
        if s < 1e-300 {
            v
        } else {
            v * (s.atan2(c) / s)
        }
    } else {
        Rotation3::from_matrix_unchecked(*m).scaled_axis()
    }
}

/// The angle (radians) of a rotation matrix: [`rotation_vector`]'s norm, without its `atan2`
/// where the rotation is tiny (below 1e-6 rad, `sin θ` is `θ` to 2e-13 relative), what a
/// solution's check meets.
pub fn rotation_angle(m: &Matrix3<f64>) -> f64 {
    let v = 0.5 * Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
    let s = v.norm();
    if s < 1e-6 && m.trace() > 1.0 {
        s
    } else {
        rotation_vector(m).norm()
    }
}

/// Tip pose and geometric Jacobian (one 6-vector column per joint: linear then angular
/// velocity of the tip in the base frame per unit joint speed).
fn fk_jacobian(chain: &Chain, q: &[f64], cols: &mut [Vector6<f64>]) -> Xform {
    let mut t = Xform::identity();
    // First pass: each column holds the joint's axis (world) and origin; the tip comes last.
    for ((j, col), &v) in chain.joints.iter().zip(cols.iter_mut()).zip(q) {
        t = t.then(&j.origin);
        let w = t.r * j.axis;
        *col = Vector6::new(w.x, w.y, w.z, t.p.x, t.p.y, t.p.z);
        t = j.then_motion(&t, v);
    }
    let tip = t.then(&chain.tip);
    for (j, col) in chain.joints.iter().zip(cols.iter_mut()) {
        let w = Vector3::new(col[0], col[1], col[2]);
        *col = if j.turns() {
            let o = Vector3::new(col[3], col[4], col[5]);
            let v = w.cross(&(tip.p - o));
            Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
        } else {
            Vector6::new(w.x, w.y, w.z, 0.0, 0.0, 0.0)
        };
    }
    tip
}

fn errors(e: &Vector6<f64>) -> (f64, f64) {
    (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm())
}

/// Keeps each joint within its limits: 2π shifts for turning joints, else clamping.
fn into_limits(chain: &Chain, q: &mut [f64]) {
    for (v, j) in q.iter_mut().zip(&chain.joints) {
        match j.kind {
            JointKind::Continuous => {}
            JointKind::Revolute => {
                if *v < j.lower || *v > j.upper {
                    let (s, ok) = shift_into(*v, j.lower, j.upper, *v);
                    *v = if ok { s.clamp(j.lower, j.upper) } else { v.clamp(j.lower, j.upper) };
                }
            }
            JointKind::Prismatic => *v = v.clamp(j.lower, j.upper),
        }
    }
}

/// Whether joint value `v` lies beyond a limit that a 2π shift cannot bring it back within.
fn blocked(j: &crate::chain::ChainJoint, v: f64) -> bool {
    match j.kind {
        JointKind::Continuous => false,
        JointKind::Prismatic => v < j.lower || v > j.upper,
        JointKind::Revolute => {
            (v < j.lower || v > j.upper) && !shift_into(v, j.lower, j.upper, v).1
        }
    }
}

/// One Levenberg–Marquardt descent from `q` (changed in place); the final residuals.
/// `patient`: no giving up on slow progress (a tracked sample has no other seed to try).
fn descend(
    chain: &Chain,
    target: &Xform,
    q: &mut [f64],
    opts: &NumericOptions,
    patient: bool,
) -> (f64, f64) {
    let n = chain.dof();
    let mut cols = vec![Vector6::zeros(); n];
    let mut trial = q.to_vec();
    let t = fk_jacobian(chain, q, &mut cols);
    let mut e = pose_error(&t, target);
    let mut err2 = e.norm_squared();
    let mut mu = 1e-6;
    let mut checkpoint = err2;
    for it in 0..opts.max_iterations {
        let (ep, er) = errors(&e);
        if ep < opts.tolerance && er < opts.tolerance {
            break;
        }
        // A seed that has not halved its error in ten iterations is stuck (at a limit or in a
        // local minimum): the next seed is cheaper than waiting.
        if it % 10 == 9 && !patient {
            if err2 > 0.25 * checkpoint && err2 > 1e-8 {
                break;
            }
            checkpoint = err2;
        }
        // Joints a step would push through a limit they cannot wrap around are held where
        // they are and the others take the step (an active set): clamping them instead stalls
        // the descent at the limit.
        let mut held = 0u64;
        let mut accepted = false;
        for _ in 0..8 + n {
            let mut a = Matrix6::<f64>::zeros();
            for (k, c) in cols.iter().enumerate() {
                if held & (1 << k.min(63)) == 0 {
                    a += c * c.transpose();
                }
            }
            let lambda = err2 + mu;
            for k in 0..6 {
                a[(k, k)] += lambda;
            }
            let Some(ch) = a.cholesky() else {
                mu *= 10.0;
                continue;
            };
            let y = ch.solve(&e);
            let mut newly = false;
            for (k, (c, j)) in cols.iter().zip(&chain.joints).enumerate() {
                let bit = 1 << k.min(63);
                if held & bit != 0 {
                    trial[k] = q[k];
                    continue;
                }
                let v = q[k] + c.dot(&y);
                if blocked(j, v) && k < 64 {
                    held |= bit;
                    newly = true;
                }
                trial[k] = v;
            }
            if newly {
                continue;
            }
            into_limits(chain, &mut trial);
            let terr2 = pose_error(&chain.fk_xform(&trial), target).norm_squared();
            if terr2 < err2 {
                q.copy_from_slice(&trial);
                mu = (mu * 0.1).max(1e-12);
                accepted = true;
                break;
            }
            mu *= 10.0;
        }
        if !accepted {
            break;
        }
        let t = fk_jacobian(chain, q, &mut cols);
        e = pose_error(&t, target);
        err2 = e.norm_squared();
    }
    errors(&e)
}

/// The i-th seed: the given one, the middle of the limits, then uniform draws.
fn seed_config(
    chain: &Chain,
    i: usize,
    given: &[f64],
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Vec<f64> {
    match i {
        0 => given.to_vec(),
        1 => chain.mid_configuration(),
        _ => chain
            .joints
            .iter()
            .map(|j| {
                if j.lower.is_finite() {
                    rng.gen_range(j.lower..=j.upper)
                } else {
                    rng.gen_range(-PI..=PI)
                }
            })
            .collect(),
    }
}

/// Validates a seed and a target for a chain.
pub fn check_seed(chain: &Chain, seed: &[f64]) -> Result<(), ChainIkError> {
    if seed.len() != chain.dof() {
        return Err(ChainIkError::SeedLength { expected: chain.dof(), found: seed.len() });
    }
    if let Some(j) = seed.iter().position(|v| !v.is_finite()) {
        return Err(ChainIkError::BadSeed { joint: j + 1, value: seed[j] });
    }
    Ok(())
}

/// Finishes a converged or closed-form joint vector: each turning joint shifted by 2π to the
/// representative within limits nearest the seed; residuals measured by FK.
pub fn finish(chain: &Chain, target: &Xform, q: &[f64], seed: &[f64]) -> ChainSolution {
    finish_with(chain, target, q, seed, |q| chain.fk_xform(q))
}

/// [`finish`] with the residuals measured by another FK of the same chain (a closed form's
/// DH model, checked equal to the chain when it was recognised).
pub fn finish_with(
    chain: &Chain,
    target: &Xform,
    q: &[f64],
    seed: &[f64],
    fk: impl Fn(&[f64]) -> Xform,
) -> ChainSolution {
    let mut s = finish_measured(chain, q, seed, (0.0, 0.0));
    (s.position_error, s.rotation_error) = errors(&pose_error(&fk(&s.q), target));
    s
}

/// [`finish`] for a solution whose residuals were measured already (by a closed form's FK,
/// before the 2π shifts, which leave the pose unchanged).
pub fn finish_measured(
    chain: &Chain,
    q: &[f64],
    seed: &[f64],
    (position_error, rotation_error): (f64, f64),
) -> ChainSolution {
    let mut out = q.to_vec();
    let mut within = true;
    for (k, j) in chain.joints.iter().enumerate() {
        match j.kind {
            JointKind::Prismatic => {
                within &= out[k] >= j.lower - 1e-12 && out[k] <= j.upper + 1e-12
            }
            JointKind::Continuous => {
                let (v, _) = shift_into(out[k], -1e300, 1e300, seed[k]);
                out[k] = v;
            }
            JointKind::Revolute => {
                let (v, ok) = shift_into(out[k], j.lower, j.upper, seed[k]);
                out[k] = v;
                within &= ok;
            }
        }
    }
    ChainSolution { q: out, within_limits: within, position_error, rotation_error }
}

/// Adds `s` to `out` unless an equal solution is already there.
pub fn push_distinct(out: &mut Vec<ChainSolution>, s: ChainSolution) -> bool {
    let dup = out.iter().any(|o| o.q.iter().zip(&s.q).all(|(a, b)| (a - b).abs() < DISTINCT));
    if !dup {
        out.push(s);
    }
    !dup
}

/// Largest joint motion (rad) per tracked sample along a redundant chain's self-motion,
/// towards the middle of the limits: 0.2 rad/s at the 100 Hz control rate, well under the
/// joints' speed limits, so the path keeps away from the limits without being slowed.
pub const TRACK_RELAX_STEP: f64 = 0.002;

/// The solution one descent from `seed` reaches, if it converges within [`CHAIN_TOL`] with
/// every joint within its limits: for a redundant chain the least joint motion from `seed`
/// that corrects the pose (each damped least-squares step is the minimum-norm one), then one
/// step of at most [`TRACK_RELAX_STEP`] along the self-motion away from the joint limits
/// ([`relax_towards_middle`]): what following a path sample by sample wants (a joint left at
/// its limit would block the descent of a later sample). `Err` with the residuals (m, rad)
/// the descent ended at when it does not converge within the limits.
#[allow(clippy::type_complexity)]
pub fn descend_from(
    chain: &Chain,
    target: &Xform,
    seed: &[f64],
    opts: &NumericOptions,
) -> Result<Result<ChainSolution, (f64, f64)>, ChainIkError> {
    check_seed(chain, seed)?;
    let mut q = seed.to_vec();
    into_limits(chain, &mut q);
    let (ep, er) = descend(chain, target, &mut q, opts, true);
    if ep > CHAIN_TOL || er > CHAIN_TOL {
        return Ok(Err((ep, er)));
    }
    relax_towards_middle(chain, target, &mut q, 1, TRACK_RELAX_STEP, opts);
    let sol = finish(chain, target, &q, seed);
    if sol.within_limits && sol.position_error <= CHAIN_TOL && sol.rotation_error <= CHAIN_TOL {
        Ok(Ok(sol))
    } else {
        Ok(Err((sol.position_error, sol.rotation_error)))
    }
}

/// Moves a solution of a redundant chain (more than six joints) along its self-motion, the
/// joint motions that leave the tip where it is, towards the middle of the joint limits:
/// `steps` times the gradient step of `Σ ((q_j − mid_j) / range_j)²` projected on the
/// Jacobian's null space (Liégeois 1977), each joint moving at most `max_step` (rad; at the
/// limit, none in the middle), the pose restored to [`CHAIN_TOL`] by a descent after each
/// step (a step that cannot be restored is undone). `q` must be a solution of `target`; a
/// chain of six joints or fewer has no self-motion and is left as it is.
pub fn relax_towards_middle(
    chain: &Chain,
    target: &Xform,
    q: &mut [f64],
    steps: usize,
    max_step: f64,
    opts: &NumericOptions,
) {
    let n = chain.dof();
    if n <= 6 || q.len() != n {
        return;
    }
    let mut cols = vec![Vector6::zeros(); n];
    let mut dq0 = vec![0.0; n];
    let mut trial = q.to_vec();
    let polish = NumericOptions { max_iterations: 20, ..*opts };
    for _ in 0..steps {
        fk_jacobian(chain, q, &mut cols);
        let mut jj = Matrix6::<f64>::zeros();
        let mut jd = Vector6::zeros();
        for ((j, c), (d, &v)) in chain.joints.iter().zip(&cols).zip(dq0.iter_mut().zip(&*q)) {
            *d = if j.lower.is_finite() && j.upper > j.lower {
                let half = 0.5 * (j.upper - j.lower);
                -max_step * ((v - (j.lower + half)) / half).clamp(-1.0, 1.0)
            } else {
                0.0
            };
            jj += c * c.transpose();
            jd += c * *d;
        }
        for k in 0..6 {
            jj[(k, k)] += 1e-9;
        }
        let Some(ch) = jj.cholesky() else { return };
        let y = ch.solve(&jd);
        let mut moved = 0.0f64;
        for ((t, c), (&d, &v)) in trial.iter_mut().zip(&cols).zip(dq0.iter().zip(&*q)) {
            let step = d - c.dot(&y);
            moved = moved.max(step.abs());
            *t = v + step;
        }
        if moved < 1e-6 * max_step.max(1e-12) {
            return;
        }
        into_limits(chain, &mut trial);
        let (ep, er) = descend(chain, target, &mut trial, &polish, true);
        if ep > CHAIN_TOL || er > CHAIN_TOL {
            return;
        }
        q.copy_from_slice(&trial);
    }
}

/// Every distinct solution found for the tip pose `target` (base frame), up to
/// `opts.max_solutions`, each within [`CHAIN_TOL`] by FK.
pub fn solve(
    chain: &Chain,
    target: &Xform,
    seed: &[f64],
    opts: &NumericOptions,
) -> Result<Vec<ChainSolution>, ChainIkError> {
    check_seed(chain, seed)?;
    let distance = (target.p - chain.first_joint_origin()).norm();
    let reach = chain.reach_bound();
    if distance > reach + 1e-9 {
        return Err(ChainIkError::OutOfReach { distance, reach });
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    let mut out = Vec::new();
    let mut best = (f64::INFINITY, f64::INFINITY);
    let mut q = vec![0.0; chain.dof()];
    let mid = chain.mid_configuration();
    for i in 0..opts.max_seeds {
        if i == 1 && seed.iter().zip(&mid).all(|(a, b)| (a - b).abs() < 1e-9) {
            continue; // the middle of the limits was the given seed
        }
        let s = seed_config(chain, i, seed, &mut rng);
        q.copy_from_slice(&s);
        into_limits(chain, &mut q);
        let (ep, er) = descend(chain, target, &mut q, opts, false);
        if ep + er < best.0 + best.1 {
            best = (ep, er);
        }
        if ep <= CHAIN_TOL && er <= CHAIN_TOL {
            let sol = finish(chain, target, &q, seed);
            if sol.position_error <= CHAIN_TOL && sol.rotation_error <= CHAIN_TOL {
                push_distinct(&mut out, sol);
                if out.len() >= opts.max_solutions {
                    break;
                }
            }
        }
    }
    if out.is_empty() {
        return Err(ChainIkError::NotConverged {
            seeds: opts.max_seeds,
            position_error: best.0,
            rotation_error: best.1,
        });
    }
    Ok(out)
}
