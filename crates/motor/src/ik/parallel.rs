//! Closed-form IK of arms with three parallel axes (the UR family), after Hawkins, *Analytic
//! Inverse Kinematics for the Universal Robots UR-5/UR-10 Arms* (2013): eight solutions
//! (shoulder × wrist × elbow).
//!
//! **Detection from geometry, not names.** A chain qualifies when it has six turning joints
//! whose axes (at q = 0, in the base frame) satisfy: 1 ⟂ 2 and intersecting; 2 ∥ 3 ∥ 4, not
//! coincident; 4 ⟂ 5 intersecting; 5 ⟂ 6 intersecting; the tool point off the wrist (d6 ≠ 0).
//! Standard DH frames are then placed on the axes (common normals through the previous
//! origin for the parallel ones, so d2 = d3 = 0, and the x axes signed so that the twists are
//! π/2, 0, 0, π/2, −π/2, 0), giving d1, a2, a3, d4, d5, d6, per-joint sign and offset
//! (`θ_i = s_i·q_i + o_i`), and fixed transforms from the chain base to DH frame 0 and from
//! frame 6 to the tip. The DH model is checked against the chain's FK at a few
//! configurations before it is used; a chain that does not match exactly is left to the
//! numerical solver.
//!
//! With `p5 = p6 − d6·z6` (the wrist point on axis 5) and DH angles θ:
//! * θ1: the wrist point lies d4 off the plane of the arm, `p5x·s1 − p5y·c1 = d4`;
//! * θ5: `p6x·s1 − p6y·c1 = d4 + d6·c5`;
//! * θ6 from the base's joint-2 axis seen in frame 6, `(s5·c6, −s5·s6, c5)` (free at the wrist
//!   singularity s5 = 0: the seed's);
//! * θ2, θ3 from the planar two-link arm to frame 4's origin, θ4 from the remaining rotation.

use nalgebra::{Matrix3, Vector3};
use std::f64::consts::FRAC_PI_2;

use super::numeric::{finish, push_distinct};
use super::{ChainIkError, ChainSolution, CHAIN_TOL};
use crate::chain::{Chain, Xform};

const GEOM_TOL: f64 = 1e-9;
/// `|sin θ5|` below which the wrist is singular (θ6 taken from the seed).
const WRIST_SINGULAR: f64 = 1e-10;

/// A chain recognised as a three-parallel-axes arm, with its DH description.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelArm {
    /// d1, a2, a3, d4, d5, d6 (metres).
    pub d1: f64,
    /// Upper-arm length (signed).
    pub a2: f64,
    /// Forearm length (signed).
    pub a3: f64,
    /// Shoulder offset along the parallel axes.
    pub d4: f64,
    /// Wrist offset along axis 5... from axis 4.
    pub d5: f64,
    /// Tool-flange offset along axis 6.
    pub d6: f64,
    /// `θ_i = sign_i · q_i + offset_i`.
    pub sign: [f64; 6],
    /// Joint-angle offsets, radians.
    pub offset: [f64; 6],
    base: Xform,
    base_inv: Xform,
    tip_inv: Xform,
}

fn dh(theta: f64, d: f64, a: f64, alpha: f64) -> Xform {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    let (sa, ca) = (round_unit(sa), round_unit(ca));
    Xform {
        r: Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca),
        p: Vector3::new(a * ct, a * st, d),
    }
}

fn round_unit(v: f64) -> f64 {
    let r = v.round();
    if (v - r).abs() < 1e-15 {
        r
    } else {
        v
    }
}

const ALPHA: [f64; 6] = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];

/// Closest point on line (q, v) to line (p, u), and the distance between the lines.
fn closest_on_second(
    p: &Vector3<f64>,
    u: &Vector3<f64>,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
) -> (Vector3<f64>, f64) {
    let w = p - q;
    let b = u.dot(v);
    let d = u.dot(&w);
    let e = v.dot(&w);
    let den = 1.0 - b * b;
    let s = if den.abs() < 1e-15 { e } else { (e - b * d) / den };
    let t = if den.abs() < 1e-15 { 0.0 } else { (b * e - d) / den };
    let on_q = q + v * s;
    let on_p = p + u * t;
    (on_q, (on_q - on_p).norm())
}

fn angle_about(from: &Vector3<f64>, to: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    from.cross(to).dot(axis).atan2(from.dot(to))
}

impl ParallelArm {
    /// Recognises the geometry, or `None` (the numerical solver then applies).
    pub fn detect(chain: &Chain) -> Option<ParallelArm> {
        if chain.dof() != 6 || !chain.joints.iter().all(|j| j.turns()) {
            return None;
        }
        let mut t = Xform::identity();
        let mut w = [Vector3::zeros(); 6];
        let mut p = [Vector3::zeros(); 6];
        for (i, j) in chain.joints.iter().enumerate() {
            t = t.then(&j.origin);
            w[i] = (t.r * j.axis).normalize();
            p[i] = t.p;
        }
        let tip = t.then(&chain.tip);
        let perp = |a: usize, b: usize| w[a].dot(&w[b]).abs() < GEOM_TOL;
        let par = |a: usize, b: usize| w[a].cross(&w[b]).norm() < GEOM_TOL;
        if !(perp(0, 1) && par(1, 2) && par(2, 3) && perp(3, 4) && perp(4, 5)) {
            return None;
        }
        // DH frames: z_{i} along axis i+1.
        let mut z = [Vector3::zeros(); 7];
        let mut x = [Vector3::zeros(); 7];
        let mut o = [Vector3::zeros(); 7];
        let mut sign = [1.0; 6];
        z[0] = w[0];
        o[0] = p[0] + w[0] * w[0].dot(&(-p[0]));
        let meet = |a: usize, b: usize| {
            let (pt, dist) = closest_on_second(&p[a], &w[a], &p[b], &w[b]);
            (dist < GEOM_TOL).then_some(pt)
        };
        o[1] = meet(0, 1)?;
        z[1] = w[1];
        x[1] = z[0].cross(&z[1]).normalize();
        x[0] = x[1];
        for i in [2, 3] {
            sign[i] = w[i].dot(&z[i - 1]).signum();
            z[i] = w[i] * sign[i];
            o[i] = p[i] + w[i] * w[i].dot(&(o[i - 1] - p[i]));
            let d = o[i] - o[i - 1];
            if d.norm() < 1e-6 {
                return None;
            }
            x[i] = d.normalize();
        }
        o[4] = meet(3, 4)?;
        z[4] = w[4];
        x[4] = z[3].cross(&z[4]).normalize();
        o[5] = meet(4, 5)?;
        z[5] = w[5];
        x[5] = -z[4].cross(&z[5]).normalize();
        z[6] = z[5];
        o[6] = p[5] + w[5] * w[5].dot(&(tip.p - p[5]));
        let tx = tip.r.column(0).into_owned();
        let tx = tx - z[6] * tx.dot(&z[6]);
        x[6] = if tx.norm() > 1e-6 { tx.normalize() } else { x[5] };
        let d = |i: usize| (o[i] - o[i - 1]).dot(&z[i - 1]);
        let a = |i: usize| (o[i] - o[i - 1]).dot(&x[i]);
        let mut offset = [0.0; 6];
        for i in 1..=6 {
            offset[i - 1] = angle_about(&x[i - 1], &x[i], &z[i - 1]);
        }
        let frame = |i: usize| Xform {
            r: Matrix3::from_columns(&[x[i], z[i].cross(&x[i]), z[i]]),
            p: o[i],
        };
        let base = frame(0);
        let arm = ParallelArm {
            d1: d(1),
            a2: a(2),
            a3: a(3),
            d4: d(4),
            d5: d(5),
            d6: d(6),
            sign,
            offset,
            base,
            base_inv: base.inverse(),
            tip_inv: frame(6).inverse().then(&tip).inverse(),
        };
        if arm.d6.abs() < 1e-6 || arm.a2.abs() < 1e-6 || arm.a3.abs() < 1e-6 {
            return None;
        }
        // The DH model must be the chain, exactly, before the closed form is trusted.
        for k in 0..4 {
            let q: Vec<f64> = (0..6).map(|i| ((i * 7 + k * 3) % 11) as f64 * 0.37 - 1.8).collect();
            let a = chain.fk_xform(&q);
            let b = arm.fk(&q);
            if (a.p - b.p).norm() > 1e-12 || (a.r - b.r).abs().max() > 1e-12 {
                return None;
            }
        }
        Some(arm)
    }

    fn dh_params(&self) -> [(f64, f64, f64); 6] {
        [
            (self.d1, 0.0, ALPHA[0]),
            (0.0, self.a2, ALPHA[1]),
            (0.0, self.a3, ALPHA[2]),
            (self.d4, 0.0, ALPHA[3]),
            (self.d5, 0.0, ALPHA[4]),
            (self.d6, 0.0, ALPHA[5]),
        ]
    }

    /// FK through the DH model (the chain's tip in its base frame).
    pub fn fk(&self, q: &[f64]) -> Xform {
        let mut t = self.base;
        for (i, (d, a, al)) in self.dh_params().into_iter().enumerate() {
            t = t.then(&dh(self.sign[i] * q[i] + self.offset[i], d, a, al));
        }
        t.then(&self.tip_inv.inverse())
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
        let (d1, a2, a3, d4, d5, d6) = (self.d1, self.a2, self.a3, self.d4, self.d5, self.d6);
        let p5 = p - r.column(2) * d6;
        let rho = p5.x.hypot(p5.y);
        if rho < d4.abs() - 1e-12 {
            return Err(ChainIkError::Unreachable {
                reason: format!(
                    "the wrist point is {rho:.6} m from the joint-1 axis, nearer than the shoulder offset d4 = {:.6} m",
                    d4.abs()
                ),
            });
        }
        let psi = p5.y.atan2(p5.x);
        let acos1 = (d4 / rho.max(1e-300)).clamp(-1.0, 1.0).acos();
        let seed_dh = |i: usize| self.sign[i] * seed[i] + self.offset[i];
        let mut out = Vec::new();
        let mut reason = String::new();
        for t1 in [psi + FRAC_PI_2 + acos1, psi + FRAC_PI_2 - acos1] {
            let (s1, c1) = t1.sin_cos();
            let c5 = (p.x * s1 - p.y * c1 - d4) / d6;
            if c5.abs() > 1.0 + 1e-12 {
                reason =
                    format!("the tool axis cannot be reached for θ1 = {t1:.4} (cos θ5 = {c5:.6})");
                continue;
            }
            let t5a = c5.clamp(-1.0, 1.0).acos();
            for t5 in [t5a, -t5a] {
                let s5 = t5.sin();
                let t6 = if s5.abs() < WRIST_SINGULAR {
                    seed_dh(5)
                } else {
                    ((-r[(0, 1)] * s1 + r[(1, 1)] * c1) / s5)
                        .atan2((r[(0, 0)] * s1 - r[(1, 0)] * c1) / s5)
                };
                let a1 = dh(t1, d1, 0.0, ALPHA[0]);
                let a5 = dh(t5, d5, 0.0, ALPHA[4]);
                let a6 = dh(t6, d6, 0.0, ALPHA[5]);
                let t14 = a1.inverse().then(&t06).then(&a5.then(&a6).inverse());
                let (px, py) = (t14.p.x, t14.p.y);
                let c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
                if c3.abs() > 1.0 + 1e-12 {
                    reason = format!(
                        "the wrist is {:.6} m from the shoulder, outside the arm's {:.6}…{:.6} m",
                        px.hypot(py),
                        (a2.abs() - a3.abs()).abs(),
                        a2.abs() + a3.abs()
                    );
                    continue;
                }
                let t3a = c3.clamp(-1.0, 1.0).acos();
                for t3 in [t3a, -t3a] {
                    let (s3, c3) = t3.sin_cos();
                    let t2 = py.atan2(px) - (a3 * s3).atan2(a2 + a3 * c3);
                    let t234 = t14.r[(1, 0)].atan2(t14.r[(0, 0)]);
                    let t4 = t234 - t2 - t3;
                    let th = [t1, t2, t3, t4, t5, t6];
                    let q: Vec<f64> =
                        (0..6).map(|i| (th[i] - self.offset[i]) * self.sign[i]).collect();
                    let s = finish(chain, target, &q, seed);
                    if s.position_error <= CHAIN_TOL && s.rotation_error <= CHAIN_TOL {
                        push_distinct(&mut out, s);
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
