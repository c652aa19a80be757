//! Closed-form inverse kinematics of the PUMA geometry: all eight solutions (shoulder
//! left/right × elbow up/down × wrist flip/no-flip), after Paul, Shimano & Mayer (1981) and
//! Craig, *Introduction to Robotics*, ch. 4, written for standard DH.
//!
//! With the wrist centre `p_w = p − d6·z6` in the base frame, the arm's three joints solve the
//! position and the wrist's three the orientation:
//!
//! * θ1 from `(p_x, p_y) = Rz(θ1)·(X, −d3)`, `X = ±√(p_x² + p_y² − d3²)` (shoulder right: X ≥ 0);
//! * θ3 from the law of cosines in the arm plane, `(X, p_z − d1)` at distance ρ from the
//!   shoulder: `cos(θ3 + β) = (ρ² − a2² − L3²) / (2·a2·L3)`, `L3 = √(a3² + d4²)`,
//!   `β = atan2(d4, a3)` (two elbows);
//! * θ2 from `(X, Y) = R(θ2)·(a2 + a3c3 − d4s3, a3s3 + d4c3)`;
//! * θ4, θ5, θ6 from `R36 = R03ᵀ·R = Rz(θ4)·Ry(−θ5)·Rz(θ6)` (ZYZ Euler, two wrists).
//!
//! **Singularities.** Wrist (`sin θ5 = 0`, axes 4 and 6 aligned): only θ4 + θ6 (θ5 = 0) or
//! θ6 − θ4 (θ5 = π) is determined; θ4 is fixed to the seed's θ4 (the current configuration) and
//! one wrist solution is returned per arm branch (the "flip" is the same family). Shoulder:
//! with a shoulder offset d3 ≠ 0 the wrist centre cannot come nearer than |d3| to the joint-1
//! axis (that is refused as [`IkError::WristNearJointAxis`]); on the cylinder of radius |d3|
//! X = 0 and the two shoulder branches coincide (returned once). With d3 = 0 and the wrist
//! centre on the joint-1 axis θ1 is free and fixed to the seed's θ1.

use nalgebra::{Isometry3, Matrix4};
use std::f64::consts::{PI, TAU};

use crate::fk::Frame;
use crate::rigid::{rigid_from_matrix, PoseError};
use crate::robot::{Config, Robot, JOINTS};

/// Distance beyond the workspace boundary (metres) still solved, as on the boundary.
pub const REACH_TOL: f64 = 1e-10;
/// `|sin θ5|` below which the wrist is treated as singular.
pub const WRIST_SINGULAR: f64 = 1e-10;
/// Joint-limit tolerance, radians (round-off at a limit is not a violation).
pub const LIMIT_SLACK: f64 = 1e-10;
/// Two solutions closer than this in every joint (radians) are the same solution.
pub const DISTINCT_TOL: f64 = 1e-9;

/// Shoulder branch: where the wrist centre lies relative to the shoulder in the arm plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shoulder {
    /// X ≥ 0: the wrist centre in front of the shoulder (the arm reaches forward).
    Right,
    /// X < 0: the arm reaches backwards over the shoulder (θ1 turned by about π).
    Left,
}

/// Elbow branch, seen in the arm plane with the joint-1 axis (base z) pointing "up".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Elbow {
    /// The elbow on the +z0 side ("above", along the joint-1 axis) of the shoulder–wrist line.
    Up,
    /// The elbow below the shoulder–wrist line.
    Down,
}

/// Wrist branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Wrist {
    /// θ5 (DH) in `[0, π]`.
    NoFlip,
    /// θ5 (DH) in `(−π, 0)`: θ4 and θ6 turned by π.
    Flip,
}

/// Which of the eight solutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Branch {
    /// Shoulder left/right.
    pub shoulder: Shoulder,
    /// Elbow up/down.
    pub elbow: Elbow,
    /// Wrist flip/no-flip.
    pub wrist: Wrist,
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Joint angles, radians, each shifted by a multiple of 2π into its limits where possible
    /// (the representative nearest the seed).
    pub q: Config,
    /// Whether every joint lies within its limits.
    pub within_limits: bool,
    /// The branch it belongs to.
    pub branch: Branch,
}

const NO_SOLUTION: IkSolution = IkSolution {
    q: [0.0; JOINTS],
    within_limits: false,
    branch: Branch { shoulder: Shoulder::Right, elbow: Elbow::Up, wrist: Wrist::NoFlip },
};

/// Up to eight distinct solutions, without allocating.
#[derive(Debug, Clone, Copy)]
pub struct Solutions {
    items: [IkSolution; 8],
    len: usize,
}

impl Solutions {
    /// The solutions as a slice.
    pub fn as_slice(&self) -> &[IkSolution] {
        &self.items[..self.len]
    }
    /// Iterates over the solutions.
    pub fn iter(&self) -> std::slice::Iter<'_, IkSolution> {
        self.as_slice().iter()
    }
    /// Number of distinct solutions (1 to 8).
    pub fn len(&self) -> usize {
        self.len
    }
    /// Never true for a value returned by the solver (an unreachable pose is an error).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// The solution within limits nearest `q` (Euclidean in joint space), if any.
    pub fn nearest_to(&self, q: &Config) -> Option<&IkSolution> {
        self.iter()
            .filter(|s| s.within_limits)
            .min_by(|a, b| distance2(&a.q, q).total_cmp(&distance2(&b.q, q)))
    }
    fn push(&mut self, s: IkSolution) {
        let dup = self
            .as_slice()
            .iter()
            .any(|o| (0..JOINTS).all(|i| (o.q[i] - s.q[i]).abs() < DISTINCT_TOL));
        if !dup {
            self.items[self.len] = s;
            self.len += 1;
        }
    }
}

impl<'a> IntoIterator for &'a Solutions {
    type Item = &'a IkSolution;
    type IntoIter = std::slice::Iter<'a, IkSolution>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// Squared Euclidean distance between two configurations, rad².
pub fn distance2(a: &Config, b: &Config) -> f64 {
    (0..JOINTS).map(|i| (a[i] - b[i]) * (a[i] - b[i])).sum()
}

/// A margin in metres for a message: to the micrometre, or in exponent form when smaller (a
/// pose just out of reach read "by 0.000000 m").
fn short_m(v: f64) -> String {
    if v.abs() >= 1e-6 || v == 0.0 {
        format!("{v:.6}")
    } else {
        format!("{v:.1e}")
    }
}

/// Why a pose has no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The input is not a rigid transform.
    #[error("not a rigid transform: {0}")]
    Pose(#[from] PoseError),
    /// The wrist centre lies beyond the arm's reach.
    #[error("out of reach: the wrist centre is {distance:.6} m from the shoulder, beyond the arm's reach of {reach:.6} m by {} m", short_m(*excess))]
    WristTooFar {
        /// Distance from the shoulder (joint-2 axis) to the wrist centre in the arm plane, m.
        distance: f64,
        /// Reach a2 + √(a3² + d4²), m.
        reach: f64,
        /// How far beyond, m.
        excess: f64,
    },
    /// The wrist centre is closer to the shoulder than the folded arm allows.
    #[error("out of reach: the wrist centre is {distance:.6} m from the shoulder, nearer than the folded arm's {min:.6} m by {} m", short_m(*deficit))]
    WristTooNear {
        /// Distance from the shoulder to the wrist centre in the arm plane, m.
        distance: f64,
        /// |a2 − √(a3² + d4²)|, m.
        min: f64,
        /// How much nearer, m.
        deficit: f64,
    },
    /// The wrist centre is nearer to the joint-1 axis than the shoulder offset d3.
    #[error("out of reach: the wrist centre is {radius:.6} m from the joint-1 axis, nearer than the shoulder offset d3 = {min:.6} m by {} m", short_m(*deficit))]
    WristNearJointAxis {
        /// Distance of the wrist centre from the joint-1 axis, m.
        radius: f64,
        /// |d3|, m.
        min: f64,
        /// How much nearer, m.
        deficit: f64,
    },
    /// The seed configuration holds a non-finite angle.
    #[error("seed configuration: joint {joint} = {value} is not a finite number")]
    BadSeed {
        /// 1-based joint number.
        joint: usize,
        /// The value.
        value: f64,
    },
    /// Solutions exist but none lies within the joint limits.
    #[error("reachable, but none of the {solutions} solutions lies within the joint limits")]
    NoneWithinLimits {
        /// How many solutions there are.
        solutions: usize,
    },
}

/// The representative of angle `q` (mod 2π) within `[lo, hi]` nearest `target`, or the
/// wrapped value `(−π, π]` when no representative lies within the limits.
#[inline]
pub(crate) fn shift_into(q: f64, lo: f64, hi: f64, target: f64) -> (f64, bool) {
    // The representative nearest the target; when it is within the limits it is the answer.
    // Within half a turn of the target the nearest representative is q itself (the common
    // case, skipping `round`, a library call on baseline x86-64).
    let base = if (target - q).abs() < PI { q } else { q + TAU * ((target - q) / TAU).round() };
    if base >= lo - LIMIT_SLACK && base <= hi + LIMIT_SLACK {
        return (base, true);
    }
    let mut best = f64::NAN;
    let mut best_d = f64::INFINITY;
    // Ranges are at most 4π wide (checked on loading), so k ∈ −2..=2 around target suffices.
    for k in -2..=2 {
        let c = base + TAU * k as f64;
        if c >= lo - LIMIT_SLACK && c <= hi + LIMIT_SLACK {
            let d = (c - target).abs();
            if d < best_d {
                best_d = d;
                best = c;
            }
        }
    }
    if best_d.is_finite() {
        (best, true)
    } else {
        let mut w = q.rem_euclid(TAU);
        if w > PI {
            w -= TAU;
        }
        (w, false)
    }
}

impl Robot {
    /// All distinct solutions for a flange pose (frame 6 in the base frame, no base or tool).
    ///
    /// `seed` (radians) is the current configuration: it chooses the 2π representative of each
    /// joint (the one within limits nearest the seed) and the free joint at a singularity.
    pub fn ik(&self, flange: &Isometry3<f64>, seed: &Config) -> Result<Solutions, IkError> {
        self.ik_frame(&Frame::from_isometry(flange), seed)
    }

    /// [`Robot::ik`] for a 4×4 matrix, validated as a rigid transform first.
    pub fn ik_matrix(&self, t: &Matrix4<f64>, seed: &Config) -> Result<Solutions, IkError> {
        let iso = rigid_from_matrix(t)?;
        self.ik(&iso, seed)
    }

    /// The solution within limits nearest `current` (Euclidean in joint space).
    pub fn ik_nearest(
        &self,
        flange: &Isometry3<f64>,
        current: &Config,
    ) -> Result<IkSolution, IkError> {
        let sols = self.ik(flange, current)?;
        sols.nearest_to(current).copied().ok_or(IkError::NoneWithinLimits { solutions: sols.len() })
    }

    /// All distinct solutions for a flange pose given as a [`Frame`] (the fast path; the
    /// rotation is trusted to be orthonormal).
    pub fn ik_frame(&self, f: &Frame, seed: &Config) -> Result<Solutions, IkError> {
        for (row, vals) in f.r.iter().enumerate() {
            for (col, &value) in vals.iter().chain(std::iter::once(&f.p[row])).enumerate() {
                if !value.is_finite() {
                    return Err(IkError::Pose(PoseError::NonFinite { row, col, value }));
                }
            }
        }
        if let Some(j) = (0..JOINTS).find(|&j| !seed[j].is_finite()) {
            return Err(IkError::BadSeed { joint: j + 1, value: seed[j] });
        }
        let dh = &self.dh;
        let (d1, a2, a3, d3, d4, d6) = (dh[0].d, dh[1].a, dh[2].a, dh[2].d, dh[3].d, dh[5].d);
        let r = &f.r;
        let px = f.p[0] - d6 * r[0][2];
        let py = f.p[1] - d6 * r[1][2];
        let pz = f.p[2] - d6 * r[2][2];
        let sd = |i: usize| seed[i] + dh[i].offset; // seed as a DH angle

        // θ1 and the in-plane coordinate X.
        let rho1 = (px * px + py * py).sqrt();
        let d3a = d3.abs();
        if rho1 < d3a - REACH_TOL {
            return Err(IkError::WristNearJointAxis {
                radius: rho1,
                min: d3a,
                deficit: d3a - rho1,
            });
        }
        let x0 = (rho1 * rho1 - d3 * d3).max(0.0).sqrt();
        let y = pz - d1;
        // Reach in the arm plane: the distance is the same for both shoulders.
        let l3 = (a3 * a3 + d4 * d4).sqrt();
        let beta = d4.atan2(a3);
        let dist = (x0 * x0 + y * y).sqrt();
        let reach = a2 + l3;
        if dist > reach + REACH_TOL {
            return Err(IkError::WristTooFar { distance: dist, reach, excess: dist - reach });
        }
        let min = (a2 - l3).abs();
        if dist < min - REACH_TOL {
            return Err(IkError::WristTooNear { distance: dist, min, deficit: min - dist });
        }
        let k = ((dist * dist - a2 * a2 - l3 * l3) / (2.0 * a2 * l3)).clamp(-1.0, 1.0);
        let phi = k.acos();
        let free_theta1 = rho1 < 1e-12 && d3a < 1e-12;
        let phi_xy = py.atan2(px);

        let mut out = Solutions { items: [NO_SOLUTION; 8], len: 0 };
        for shoulder in [Shoulder::Right, Shoulder::Left] {
            let x = if shoulder == Shoulder::Right { x0 } else { -x0 };
            let t1 = if free_theta1 { sd(0) } else { phi_xy - (-d3).atan2(x) };
            let (s1, c1) = t1.sin_cos();
            for elbow in [Elbow::Up, Elbow::Down] {
                // Up: θ3 + β ≤ 0 for the right shoulder, ≥ 0 for the left (mirror image).
                let sign =
                    if (elbow == Elbow::Up) == (shoulder == Shoulder::Right) { -1.0 } else { 1.0 };
                let t3 = sign * phi - beta;
                let (s3, c3) = t3.sin_cos();
                let aa = a2 + a3 * c3 - d4 * s3;
                let bb = a3 * s3 + d4 * c3;
                let t2 = y.atan2(x) - bb.atan2(aa);
                let (s23, c23) = (t2 + t3).sin_cos();
                // Columns of R03 and R36 = R03ᵀ R.
                let x3 = [c1 * c23, s1 * c23, s23];
                let y3 = [-s1, c1, 0.0];
                let z3 = [-c1 * s23, -s1 * s23, c23];
                let dot = |u: &[f64; 3], j: usize| u[0] * r[0][j] + u[1] * r[1][j] + u[2] * r[2][j];
                let m02 = dot(&x3, 2);
                let m12 = dot(&y3, 2);
                let m22 = dot(&z3, 2);
                let s5 = (m02 * m02 + m12 * m12).sqrt();
                let arm = [t1, t2, t3];
                if s5 > WRIST_SINGULAR {
                    let m20 = dot(&z3, 0);
                    let m21 = dot(&z3, 1);
                    let t5 = s5.atan2(m22);
                    let t4 = (-m12).atan2(-m02);
                    let t6 = (-m21).atan2(m20);
                    let flip4 = if t4 > 0.0 { t4 - PI } else { t4 + PI };
                    let flip6 = if t6 > 0.0 { t6 - PI } else { t6 + PI };
                    self.push_solution(
                        &mut out,
                        arm,
                        [t4, t5, t6],
                        seed,
                        shoulder,
                        elbow,
                        Wrist::NoFlip,
                    );
                    self.push_solution(
                        &mut out,
                        arm,
                        [flip4, -t5, flip6],
                        seed,
                        shoulder,
                        elbow,
                        Wrist::Flip,
                    );
                } else {
                    let m00 = dot(&x3, 0);
                    let m10 = dot(&y3, 0);
                    let t4 = sd(3);
                    let (t5, t6) = if m22 > 0.0 {
                        (0.0, m10.atan2(m00) - t4)
                    } else {
                        let m11 = dot(&y3, 1);
                        (PI, m10.atan2(m11) + t4)
                    };
                    self.push_solution(
                        &mut out,
                        arm,
                        [t4, t5, t6],
                        seed,
                        shoulder,
                        elbow,
                        Wrist::NoFlip,
                    );
                }
            }
        }
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn push_solution(
        &self,
        out: &mut Solutions,
        arm: [f64; 3],
        wrist: [f64; 3],
        seed: &Config,
        shoulder: Shoulder,
        elbow: Elbow,
        w: Wrist,
    ) {
        let dh_angles = [arm[0], arm[1], arm[2], wrist[0], wrist[1], wrist[2]];
        let mut q = [0.0; JOINTS];
        let mut within = true;
        for i in 0..JOINTS {
            let (v, ok) =
                shift_into(dh_angles[i] - self.dh[i].offset, self.lower[i], self.upper[i], seed[i]);
            q[i] = v;
            within &= ok;
        }
        out.push(IkSolution {
            q,
            within_limits: within,
            branch: Branch { shoulder, elbow, wrist: w },
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::geom::wrap_angle;

    #[test]
    fn margins_just_out_of_reach_are_not_printed_as_zero() {
        assert_eq!(short_m(0.05), "0.050000");
        assert_eq!(short_m(3e-9), "3.0e-9");
        assert_eq!(short_m(0.0), "0.000000");
    }

    fn same_angles(a: &Config, b: &Config, tol: f64) -> bool {
        (0..JOINTS).all(|i| wrap_angle(a[i] - b[i]).abs() < tol)
    }

    #[test]
    fn eight_solutions_all_reproduce_the_pose() {
        let r = Robot::puma560();
        let q = [0.4, 0.3, -0.6, 0.8, 0.9, -1.2];
        let t = r.fk_frame(&q);
        let sols = r.ik_frame(&t, &[0.0; 6]).unwrap();
        assert_eq!(sols.len(), 8);
        let mut branches: Vec<Branch> = sols.iter().map(|s| s.branch).collect();
        branches.dedup();
        assert_eq!(branches.len(), 8);
        for s in &sols {
            let f = r.fk_frame(&s.q);
            for i in 0..3 {
                assert!((f.p[i] - t.p[i]).abs() < 1e-12);
                for j in 0..3 {
                    assert!((f.r[i][j] - t.r[i][j]).abs() < 1e-12);
                }
            }
        }
        assert!(sols.iter().any(|s| same_angles(&s.q, &q, 1e-10)));
        let near = r.ik_nearest(&r.fk(&q), &q).unwrap();
        assert!((0..6).all(|i| (near.q[i] - q[i]).abs() < 1e-9));
    }

    #[test]
    fn branch_labels_mean_what_they_say() {
        let r = Robot::puma560();
        let d1 = 0.67183;
        for q in [[0.4, 0.3, -0.6, 0.8, 0.9, -1.2], [-1.0, 2.0, -2.5, 0.1, -0.4, 2.0]] {
            for s in &r.ik_frame(&r.fk_frame(&q), &[0.0; 6]).unwrap() {
                // Elbow = frame-2 origin, wrist centre = frame-6 origin (d6 = 0), shoulder at d1.
                let mut f = Frame::IDENTITY;
                let mut pts = vec![];
                for (dh, qi) in r.dh.iter().zip(&s.q) {
                    f = f.then_dh(dh, *qi);
                    pts.push(f.p);
                }
                let (e, w) = (pts[1], pts[5]);
                // Arm-plane coordinates: height along base z from the shoulder, and X, the
                // signed reach along the direction the arm points (frame 1's x axis).
                let f1 = Frame::IDENTITY.then_dh(&r.dh[0], s.q[0]);
                let x1 = [f1.r[0][0], f1.r[1][0], f1.r[2][0]];
                let along = |p: [f64; 3]| p[0] * x1[0] + p[1] * x1[1];
                let (ex, ey, wx, wy) = (along(e), e[2] - d1, along(w), w[2] - d1);
                let above = (wx * ey - wy * ex) * wx.signum() > 0.0;
                assert_eq!(above, s.branch.elbow == Elbow::Up, "{s:?}");
                assert_eq!(wx >= 0.0, s.branch.shoulder == Shoulder::Right, "{s:?}");
                assert_eq!(s.q[4] >= 0.0, s.branch.wrist == Wrist::NoFlip);
            }
        }
    }

    #[test]
    fn offsets_and_a_flange_offset_are_handled() {
        use rand::{Rng, SeedableRng};
        let mut m = Robot::puma560().model().clone();
        m.joints[1].offset = -std::f64::consts::FRAC_PI_2;
        m.joints[3].offset = 0.3;
        m.joints[5].d = 0.056;
        let r = Robot::new(m, std::path::Path::new("offset.json")).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let q: Config = std::array::from_fn(|i| rng.gen_range(r.lower[i]..r.upper[i]));
            let t = r.fk_frame(&q);
            let sols = r.ik_frame(&t, &[0.0; 6]).unwrap();
            assert!(sols.iter().any(|s| same_angles(&s.q, &q, 1e-7)), "{q:?}");
            for s in &sols {
                let f = r.fk_frame(&s.q);
                assert!((0..3).all(|i| (f.p[i] - t.p[i]).abs() < 1e-9));
            }
        }
    }

    #[test]
    fn wrist_singularity_keeps_theta4() {
        let r = Robot::puma560();
        let q = [0.4, 0.3, -0.6, 0.8, 0.0, -1.2];
        let t = r.fk_frame(&q);
        let seed = [0.0, 0.0, 0.0, 0.5, 0.0, 0.0];
        let sols = r.ik_frame(&t, &seed).unwrap();
        // Singular on the generating arm branch only: one wrist solution there, two elsewhere.
        assert_eq!(sols.len(), 7);
        let singular: Vec<_> = sols.iter().filter(|s| s.q[4] == 0.0).collect();
        assert_eq!(singular.len(), 1);
        assert!((singular[0].q[3] - 0.5).abs() < 1e-15);
        assert!(same_angles(&singular[0].q, &[0.4, 0.3, -0.6, 0.5, 0.0, -0.9], 1e-12));
        for s in &sols {
            let f = r.fk_frame(&s.q);
            assert!((0..3).all(|i| (0..3).all(|j| (f.r[i][j] - t.r[i][j]).abs() < 1e-12)));
        }
    }

    #[test]
    fn unreachable_poses_say_why() {
        let r = Robot::puma560();
        let mut t = r.fk_frame(&[0.0; 6]);
        t.p = [2.0, 0.0, 0.67183];
        match r.ik_frame(&t, &[0.0; 6]) {
            Err(IkError::WristTooFar { excess, .. }) => assert!(excess > 1.0),
            other => panic!("{other:?}"),
        }
        t.p = [0.05, 0.0, 1.0];
        assert!(matches!(r.ik_frame(&t, &[0.0; 6]), Err(IkError::WristNearJointAxis { .. })));
        let e = r.ik_frame(&Frame { p: [2.0, 0.0, 0.67183], ..t }, &[0.0; 6]).unwrap_err();
        assert!(e.to_string().contains("beyond the arm's reach"), "{e}");
    }

    #[test]
    fn nan_is_refused_not_propagated() {
        let r = Robot::puma560();
        let mut t = r.fk_frame(&[0.1; 6]);
        t.p[1] = f64::NAN;
        let e = r.ik_frame(&t, &[0.0; 6]).unwrap_err();
        assert!(matches!(e, IkError::Pose(PoseError::NonFinite { row: 1, col: 3, .. })), "{e}");
        let t = r.fk_frame(&[0.1; 6]);
        let e = r.ik_frame(&t, &[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0]).unwrap_err();
        assert!(matches!(e, IkError::BadSeed { joint: 3, .. }), "{e}");
        let iso = nalgebra::Isometry3::translation(f64::NAN, 0.0, 0.0);
        assert!(r.ik(&iso, &[0.0; 6]).is_err());
    }

    #[test]
    fn shoulder_cylinder_gives_one_shoulder() {
        // Wrist centre exactly at distance d3 from the axis: X = 0, the shoulders coincide.
        let r = Robot::puma560();
        let mut t = r.fk_frame(&[0.0, 0.0, 0.0, 0.0, 0.5, 0.0]);
        t.p = [0.0, -0.15005, 0.67183 + 0.5];
        let sols = r.ik_frame(&t, &[0.0; 6]).unwrap();
        assert!(sols.len() <= 4);
        for s in &sols {
            let f = r.fk_frame(&s.q);
            assert!((0..3).all(|i| (f.p[i] - t.p[i]).abs() < 1e-9));
        }
    }

    #[test]
    fn shifting_into_limits() {
        assert_eq!(shift_into(0.5, -1.0, 1.0, 0.0), (0.5, true));
        let (v, ok) = shift_into(0.5 + TAU, -1.0, 1.0, 0.0);
        assert!(ok && (v - 0.5).abs() < 1e-12);
        let (v, ok) = shift_into(3.0, -4.6, 4.6, 0.0);
        assert!(ok && (v - 3.0).abs() < 1e-12);
        let (v, ok) = shift_into(3.0, -4.6, 4.6, -3.0);
        assert!(ok && (v - (3.0 - TAU)).abs() < 1e-12);
        let (_, ok) = shift_into(2.0, -1.0, 1.0, 0.0);
        assert!(!ok);
    }
}
