//! Closed-form IK of arms with three parallel axes (the UR family), after Hawkins, *Analytic
//! Inverse Kinematics for the Universal Robots UR-5/UR-10 Arms* (2013): eight solutions
//! (shoulder × wrist × elbow).
//!
//! **Detection from geometry, not names.** A chain qualifies when it has six turning joints
//! whose axes (at q = 0, in the base frame) satisfy: 1 ⟂ 2 and intersecting; 2 ∥ 3 ∥ 4, not
//! coincident; 4 ⟂ 5 intersecting; 5 ⟂ 6 intersecting; the tool point off the wrist (d6 ≠ 0).
//! Standard DH frames are then placed on the axes ([`crate::dh_fit`], twists π/2, 0, 0, π/2,
//! −π/2, 0), giving d1, a2, a3, d4, d5, d6, per-joint sign and offset, and fixed transforms
//! from the chain base to DH frame 0 and from frame 6 to the tip; a chain that does not match
//! exactly is left to the numerical solver.
//!
//! With `p5 = p6 − d6·z6` (the wrist point on axis 5) and DH angles θ:
//! * θ1: the wrist point lies d4 off the plane of the arm, `p5x·s1 − p5y·c1 = d4`;
//! * θ5: `p6x·s1 − p6y·c1 = d4 + d6·c5`;
//! * θ6 from the base's joint-2 axis seen in frame 6, `(s5·c6, −s5·s6, c5)` (free at the wrist
//!   singularity s5 = 0: the seed's);
//! * θ2, θ3 from the planar two-link arm to frame 4's origin, θ4 from the remaining rotation.

use std::f64::consts::FRAC_PI_2;

use super::numeric::{finish_measured, push_distinct};
use super::{ChainIkError, ChainSolution, Unreachable, CHAIN_TOL};
use crate::chain::{Chain, Xform};
use crate::dh_fit::DhFit;

/// `|sin θ5|` below which the wrist is singular (θ6 taken from the seed).
const WRIST_SINGULAR: f64 = 1e-10;

const ALPHA: [f64; 6] = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];

/// `A = Rz(θ)·Tz(d)·Rx(α)` (a = 0) from sin θ, cos θ, for the twists ±π/2 (`sa` = ±1) and 0
/// of joints 1, 5 and 6: no trigonometry beyond what the closed form computed.
#[inline(always)]
fn dh_sc(st: f64, ct: f64, d: f64, sa: f64) -> Xform {
    let ca = if sa == 0.0 { 1.0 } else { 0.0 };
    Xform {
        r: nalgebra::Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca),
        p: nalgebra::Vector3::new(0.0, 0.0, d),
    }
}

/// The residuals (metres at the chain's tip, radians) of a solution against `t06` (DH frame 6
/// in frame 0) by the DH model's FK `A1 · (A2 A3 A4) · (A5 A6)`, the outer factors as the
/// closed form built them; the three parallel joints' product is a turn by θ2 + θ3 + θ4 about
/// z then the twist α4 = π/2, at (a2 c2 + a3 c23, a2 s2 + a3 s23, d4) (d2 = d3 = a4 = 0), from
/// the sines and cosines of θ2, θ2 + θ3 and θ4.
#[inline(always)]
fn check(f: &DhFit, a1: &Xform, sc: [(f64, f64); 3], a56: &Xform, t06: &Xform) -> (f64, f64) {
    let [(s2, c2), (s23, c23), (s4, c4)] = sc;
    let (s, c) = (s23 * c4 + c23 * s4, c23 * c4 - s23 * s4);
    let (a2, a3) = (f.a[1], f.a[2]);
    let a24 = Xform {
        r: nalgebra::Matrix3::new(c, 0.0, s, s, 0.0, -c, 0.0, 1.0, 0.0),
        p: nalgebra::Vector3::new(a2 * c2 + a3 * c23, a2 * s2 + a3 * s23, f.d[3]),
    };
    let t = a1.then(&a24).then(a56);
    let pe = f.tip.p;
    let dp = (t.r * pe + t.p) - (t06.r * pe + t06.p);
    (dp.norm(), super::numeric::rotation_angle(&(t06.r * t.r.transpose())))
}

/// A chain recognised as a three-parallel-axes arm, with its DH description.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelArm {
    /// The DH model (a1 = d2 = d3 = a4 = a5 = a6 = 0).
    pub fit: DhFit,
    base_inv: Xform,
    tip_inv: Xform,
}

impl ParallelArm {
    /// Recognises the geometry, or `None` (the numerical solver then applies).
    pub fn detect(chain: &Chain) -> Option<ParallelArm> {
        let fit = DhFit::fit(chain, ALPHA)?;
        let zero = fit.a[0] == 0.0 && fit.a[3] == 0.0 && fit.a[4] == 0.0 && fit.a[5] == 0.0;
        let nonzero = fit.a[1].abs() > 1e-6 && fit.a[2].abs() > 1e-6 && fit.d[5].abs() > 1e-6;
        if !(zero && nonzero && fit.d[1] == 0.0 && fit.d[2] == 0.0) {
            return None;
        }
        Some(ParallelArm { base_inv: fit.base.inverse(), tip_inv: fit.tip.inverse(), fit })
    }

    /// Every distinct solution (up to eight) for the tip pose `target` in the base frame.
    pub fn solve(
        &self,
        chain: &Chain,
        target: &Xform,
        seed: &[f64],
    ) -> Result<Vec<ChainSolution>, ChainIkError> {
        let t06 = self.base_inv.then(target).then(&self.tip_inv);
        let (r, p) = (&t06.r, &t06.p);
        let f = &self.fit;
        let (d1, a2, a3, d4, d5, d6) = (f.d[0], f.a[1], f.a[2], f.d[3], f.d[4], f.d[5]);
        let p5 = p - r.column(2) * d6;
        let rho = p5.x.hypot(p5.y);
        if rho < d4.abs() - 1e-12 {
            return Err(ChainIkError::Unreachable {
                reason: Unreachable::InsideShoulderOffset { distance: rho, offset: d4.abs() },
            });
        }
        let psi = p5.y.atan2(p5.x);
        let acos1 = (d4 / rho.max(1e-300)).clamp(-1.0, 1.0).acos();
        let seed_dh = |i: usize| f.theta(i, seed[i]);
        let mut out = Vec::with_capacity(8);
        let mut reason = Unreachable::NoBranchMatches { tolerance: CHAIN_TOL };
        for t1 in [psi + FRAC_PI_2 + acos1, psi + FRAC_PI_2 - acos1] {
            let (s1, c1) = t1.sin_cos();
            // Frame 1 seen from frame 0's side once per shoulder branch.
            let a1 = dh_sc(s1, c1, d1, 1.0);
            let a1_t06 = a1.inverse().then(&t06);
            let c5 = (p.x * s1 - p.y * c1 - d4) / d6;
            if c5.abs() > 1.0 + 1e-12 {
                reason = Unreachable::ToolAxis { theta1: t1, cos_theta5: c5 };
                continue;
            }
            // Sines and cosines come from the quantities the angles are taken of (sin acos c
            // = √(1 − c²); θ6's from its atan2 arguments, normalised), not from sin_cos of the
            // angles: the same numbers to rounding, and most of this solver's time otherwise.
            let c5a = c5.clamp(-1.0, 1.0);
            let (t5a, s5a) = (c5a.acos(), ((1.0 - c5a) * (1.0 + c5a)).sqrt());
            for (t5, s5, c5) in [(t5a, s5a, c5a), (-t5a, -s5a, c5a)] {
                let (t6, s6, c6) = if s5.abs() < WRIST_SINGULAR {
                    let t6 = seed_dh(5);
                    let (s6, c6) = t6.sin_cos();
                    (t6, s6, c6)
                } else {
                    let y = (-r[(0, 1)] * s1 + r[(1, 1)] * c1) / s5;
                    let x = (r[(0, 0)] * s1 - r[(1, 0)] * c1) / s5;
                    let h = (x * x + y * y).sqrt();
                    (y.atan2(x), y / h, x / h)
                };
                let a5 = dh_sc(s5, c5, d5, -1.0);
                let a6 = dh_sc(s6, c6, d6, 0.0);
                let a56 = a5.then(&a6);
                let t14 = a1_t06.then(&a56.inverse());
                let (px, py) = (t14.p.x, t14.p.y);
                let r2 = px * px + py * py;
                let c3 = (r2 - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
                if c3.abs() > 1.0 + 1e-12 {
                    reason = Unreachable::WristDistance {
                        distance: r2.sqrt(),
                        min: (a2.abs() - a3.abs()).abs(),
                        max: a2.abs() + a3.abs(),
                    };
                    continue;
                }
                let c3a = c3.clamp(-1.0, 1.0);
                let (t3a, s3a) = (c3a.acos(), ((1.0 - c3a) * (1.0 + c3a)).sqrt());
                let t234 = t14.r[(1, 0)].atan2(t14.r[(0, 0)]);
                let h = (t14.r[(1, 0)] * t14.r[(1, 0)] + t14.r[(0, 0)] * t14.r[(0, 0)]).sqrt();
                let (s234, c234) = (t14.r[(1, 0)] / h, t14.r[(0, 0)] / h);
                for (t3, s3, c3) in [(t3a, s3a, c3a), (-t3a, -s3a, c3a)] {
                    // θ2 = atan2(py, px) − atan2(v, u), with |(u, v)| = |(px, py)| (the law of
                    // cosines): its sine and cosine by the angle-difference rule, θ2 their
                    // atan2; θ4 = θ234 − θ2 − θ3, its sine and cosine by the angle-sum rules,
                    // so the check by the DH model's FK costs no more trigonometry.
                    let (u, v) = (a2 + a3 * c3, a3 * s3);
                    let k = u * u + v * v;
                    let (s2, c2) = ((py * u - px * v) / k, (px * u + py * v) / k);
                    let t2 = s2.atan2(c2);
                    let t4 = t234 - t2 - t3;
                    let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
                    let (s4, c4) = (s234 * c23 - c234 * s23, c234 * c23 + s234 * s23);
                    let res = check(f, &a1, [(s2, c2), (s23, c23), (s4, c4)], &a56, &t06);
                    if res.0 <= CHAIN_TOL && res.1 <= CHAIN_TOL {
                        let th = [t1, t2, t3, t4, t5, t6];
                        let q: [f64; 6] = std::array::from_fn(|i| f.joint(i, th[i]));
                        push_distinct(&mut out, finish_measured(chain, &q, seed, res));
                    }
                }
            }
        }
        if out.is_empty() {
            return Err(ChainIkError::Unreachable { reason });
        }
        Ok(out)
    }
}
