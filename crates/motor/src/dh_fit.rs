//! Standard Denavit–Hartenberg frames placed on a six-joint chain's axes, for a given pattern
//! of twists: what the closed-form solvers need to recognise a URDF arm's geometry.
//!
//! Frame i's z axis lies on joint i+1's axis (at q = 0, in the chain's base frame). For a
//! twist of 0 the two axes must be parallel and the common normal is taken through the
//! previous origin (so d = 0 there); for ±π/2 they must be perpendicular: the origin is where
//! they meet (or the foot of their common normal when they do not) and the x axis is signed so
//! the twist has the asked sign. Joint values map to DH angles as `θ_i = sign_i·q_i + offset_i`
//! (sign −1 where the DH z axis had to point against the URDF axis). The fit is compared with
//! the chain's own FK at a few configurations; anything short of 1e-12 agreement is no fit.

use nalgebra::{Matrix3, Vector3};

use super::chain::{Chain, Xform};
use super::fk::Frame;
use super::robot::Dh;

/// A chain written in standard DH.
#[derive(Debug, Clone, PartialEq)]
pub struct DhFit {
    /// Link lengths a_i, metres.
    pub a: [f64; 6],
    /// Link offsets d_i, metres.
    pub d: [f64; 6],
    /// Twists α_i, radians (the pattern asked for).
    pub alpha: [f64; 6],
    /// `θ_i = sign_i · q_i + offset_i`.
    pub sign: [f64; 6],
    /// Joint-angle offsets, radians.
    pub offset: [f64; 6],
    /// DH frame 0 in the chain's base frame.
    pub base: Xform,
    /// The chain's tip in DH frame 6.
    pub tip: Xform,
    /// The joints in the fast FK's form (twists as exact sines and cosines).
    pub(crate) dh: [Dh; 6],
}

fn to_frame(x: &Xform) -> Frame {
    Frame {
        r: std::array::from_fn(|i| std::array::from_fn(|j| x.r[(i, j)])),
        p: [x.p.x, x.p.y, x.p.z],
    }
}

fn from_frame(f: &Frame) -> Xform {
    Xform {
        r: Matrix3::new(
            f.r[0][0], f.r[0][1], f.r[0][2], f.r[1][0], f.r[1][1], f.r[1][2], f.r[2][0], f.r[2][1],
            f.r[2][2],
        ),
        p: Vector3::new(f.p[0], f.p[1], f.p[2]),
    }
}

const TOL: f64 = 1e-9;

/// `A = Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
pub fn dh_step(theta: f64, d: f64, a: f64, alpha: f64) -> Xform {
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

/// Closest points of lines (p, u) and (q, v) (unit directions): on the first, on the second.
fn closest(
    p: &Vector3<f64>,
    u: &Vector3<f64>,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let w = p - q;
    let b = u.dot(v);
    let (d, e) = (u.dot(&w), v.dot(&w));
    let den = 1.0 - b * b;
    if den.abs() < 1e-15 {
        return (*p, q + v * e);
    }
    let t = (b * e - d) / den;
    let s = (e - b * d) / den;
    (p + u * t, q + v * s)
}

fn angle_about(from: &Vector3<f64>, to: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    from.cross(to).dot(axis).atan2(from.dot(to))
}

impl DhFit {
    /// Fits the pattern `alpha` (each 0 or ±π/2) to a chain of six turning joints, or `None`.
    pub fn fit(chain: &Chain, alpha: [f64; 6]) -> Option<DhFit> {
        if chain.dof() != 6 || !chain.joints.iter().all(|j| j.turns()) {
            return None;
        }
        let mut t = Xform::identity();
        let (mut w, mut p) = ([Vector3::zeros(); 6], [Vector3::zeros(); 6]);
        for (i, j) in chain.joints.iter().enumerate() {
            t = t.then(&j.origin);
            w[i] = (t.r * j.axis).normalize();
            p[i] = t.p;
            t = j.then_motion(&t, 0.0);
        }
        let tip = t.then(&chain.tip);
        let (mut z, mut x, mut o) =
            ([Vector3::zeros(); 7], [Vector3::zeros(); 7], [Vector3::zeros(); 7]);
        let mut sign = [1.0; 6];
        z[0] = w[0];
        o[0] = p[0] + w[0] * w[0].dot(&(-p[0]));
        for i in 1..6 {
            // Frame i on axis i+1 (index i), from frame i-1 on axis i (index i-1).
            if alpha[i - 1] == 0.0 {
                if w[i].cross(&z[i - 1]).norm() > TOL {
                    return None;
                }
                sign[i] = w[i].dot(&z[i - 1]).signum();
                z[i] = w[i] * sign[i];
                o[i] = p[i] + w[i] * w[i].dot(&(o[i - 1] - p[i]));
                let n = o[i] - o[i - 1];
                x[i] = if n.norm() > TOL { n.normalize() } else { x[i - 1] };
                if i == 1 {
                    return None; // frame 0's x axis comes from frame 1's
                }
            } else {
                if w[i].dot(&z[i - 1]).abs() > TOL {
                    return None;
                }
                let (foot, on) = closest(&o[i - 1], &z[i - 1], &p[i], &w[i]);
                o[i] = on;
                let n = on - foot;
                z[i] = w[i];
                x[i] =
                    if n.norm() > TOL { n.normalize() } else { z[i - 1].cross(&z[i]).normalize() };
                // The twist's sign: flip z (and the joint's sign) when it comes out wrong.
                if angle_about(&z[i - 1], &z[i], &x[i]).signum() != alpha[i - 1].signum() {
                    if n.norm() > TOL {
                        z[i] = -z[i];
                        sign[i] = -1.0;
                    } else {
                        x[i] = -x[i];
                    }
                }
            }
            if i == 1 {
                x[0] = x[1];
            }
        }
        z[6] = z[5];
        o[6] = p[5] + w[5] * w[5].dot(&(tip.p - p[5]));
        let tx = tip.r.column(0).into_owned();
        let tx = tx - z[6] * tx.dot(&z[6]);
        x[6] = if tx.norm() > 1e-6 { tx.normalize() } else { x[5] };
        let mut fit = DhFit {
            a: [0.0; 6],
            d: [0.0; 6],
            alpha,
            sign,
            offset: [0.0; 6],
            base: Xform::identity(),
            tip: Xform::identity(),
            dh: [Dh { a: 0.0, d: 0.0, ca: 1.0, sa: 0.0, offset: 0.0 }; 6],
        };
        let frame = |i: usize| Xform {
            r: Matrix3::from_columns(&[x[i], z[i].cross(&x[i]), z[i]]),
            p: o[i],
        };
        for i in 1..=6 {
            let dv = o[i] - o[i - 1];
            let clean = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
            fit.a[i - 1] = clean(dv.dot(&x[i]));
            fit.d[i - 1] = clean(dv.dot(&z[i - 1]));
            fit.offset[i - 1] = angle_about(&x[i - 1], &x[i], &z[i - 1]);
            if (angle_about(&z[i - 1], &z[i], &x[i]) - alpha[i - 1]).abs() > TOL {
                return None;
            }
        }
        fit.base = frame(0);
        fit.tip = frame(6).inverse().then(&tip);
        for (i, al) in alpha.iter().enumerate() {
            let (sa, ca) = al.sin_cos();
            fit.dh[i] = Dh {
                a: fit.a[i],
                d: fit.d[i],
                ca: round_unit(ca),
                sa: round_unit(sa),
                offset: 0.0,
            };
        }
        for k in 0..4 {
            let q: Vec<f64> = (0..6).map(|i| ((i * 7 + k * 3) % 11) as f64 * 0.37 - 1.8).collect();
            let a = chain.fk_xform(&q);
            for b in [fit.fk(&q), fit.fk_fast(&q)] {
                if (a.p - b.p).norm() > 1e-12 || (a.r - b.r).abs().max() > 1e-12 {
                    return None;
                }
            }
        }
        Some(fit)
    }

    /// The DH angle of joint i for joint value q.
    pub fn theta(&self, i: usize, q: f64) -> f64 {
        self.sign[i] * q + self.offset[i]
    }

    /// The joint value of joint i for DH angle θ.
    pub fn joint(&self, i: usize, theta: f64) -> f64 {
        (theta - self.offset[i]) * self.sign[i]
    }

    /// [`DhFit::fk`] through the DH fast path (exact 0/±1 twists; what the closed forms check
    /// their solutions with).
    pub fn fk_fast(&self, q: &[f64]) -> Xform {
        let mut f = to_frame(&self.base);
        for (i, v) in q.iter().enumerate().take(6) {
            f = f.then_dh(&self.dh[i], self.theta(i, *v));
        }
        from_frame(&f).then(&self.tip)
    }

    /// The residuals (metres, radians) of DH angles `theta` against a target given as DH
    /// frame 6 in DH frame 0 (`t06`): the FK of the DH model through the fast path, the tip's
    /// position and orientation compared (the same residuals as in the chain's base frame:
    /// the base and tip transforms are rigid).
    pub fn residual(&self, theta: &[f64; 6], t06: &Xform) -> (f64, f64) {
        self.residual_sc(&theta.map(f64::sin_cos), t06)
    }

    /// [`DhFit::residual`] from the DH angles' (sine, cosine) pairs.
    pub fn residual_sc(&self, sc: &[(f64, f64); 6], t06: &Xform) -> (f64, f64) {
        let mut f = Frame::IDENTITY;
        for (dh, &(s, c)) in self.dh.iter().zip(sc) {
            f = f.then_dh_sc(dh, s, c);
        }
        let f = from_frame(&f);
        let pe = self.tip.p;
        let dp = (f.r * pe + f.p) - (t06.r * pe + t06.p);
        let m = t06.r * f.r.transpose();
        (dp.norm(), crate::ik::numeric::rotation_angle(&m))
    }

    /// The chain's tip in its base frame, through the DH model.
    pub fn fk(&self, q: &[f64]) -> Xform {
        let mut t = self.base;
        for (i, v) in q.iter().enumerate().take(6) {
            t = t.then(&dh_step(self.theta(i, *v), self.d[i], self.a[i], self.alpha[i]));
        }
        t.then(&self.tip)
    }
}
