//! Forward kinematics: joint angles → flange pose (base frame), tool pose (table frame), and the
//! 3-D points of the links for drawing the arm.

use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion};

use super::robot::{Config, Dh, Robot, JOINTS};

/// A rigid frame as a rotation matrix and a translation: what FK multiplies (faster than
/// quaternions for chaining, exact for the 0/±1 entries of the DH twists).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Rotation, row-major: `r[i][j]`.
    pub r: [[f64; 3]; 3],
    /// Translation, metres.
    pub p: [f64; 3],
}

impl Frame {
    /// The identity.
    pub const IDENTITY: Frame =
        Frame { r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], p: [0.0; 3] };

    /// `self · A_j(θ)` for one standard-DH joint, θ the DH angle.
    #[inline(always)]
    pub(crate) fn then_dh(&self, dh: &Dh, theta: f64) -> Frame {
        let (st, ct) = theta.sin_cos();
        self.then_dh_sc(dh, st, ct)
    }

    /// [`Frame::then_dh`] from the DH angle's sine and cosine (a closed form has them already).
    #[inline(always)]
    pub(crate) fn then_dh_sc(&self, dh: &Dh, st: f64, ct: f64) -> Frame {
        // A = [[ct, -st ca, st sa, a ct], [st, ct ca, -ct sa, a st], [0, sa, ca, d]]
        let m = &self.r;
        let mut r = [[0.0; 3]; 3];
        let mut p = [0.0; 3];
        for i in 0..3 {
            let (m0, m1, m2) = (m[i][0], m[i][1], m[i][2]);
            let x = m0 * ct + m1 * st; // column 0 of M·Rz
            let y = -m0 * st + m1 * ct; // column 1 of M·Rz
            r[i][0] = x;
            r[i][1] = y * dh.ca + m2 * dh.sa;
            r[i][2] = -y * dh.sa + m2 * dh.ca;
            p[i] = self.p[i] + m2 * dh.d + x * dh.a;
        }
        Frame { r, p }
    }

    /// The frame as a 4×4 homogeneous matrix.
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let r = &self.r;
        let p = &self.p;
        Matrix4::new(
            r[0][0], r[0][1], r[0][2], p[0], r[1][0], r[1][1], r[1][2], p[1], r[2][0], r[2][1],
            r[2][2], p[2], 0.0, 0.0, 0.0, 1.0,
        )
    }

    /// The frame as an isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let r = &self.r;
        let m = Matrix3::new(
            r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
        );
        Isometry3::from_parts(
            Translation3::new(self.p[0], self.p[1], self.p[2]),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m)),
        )
    }

    /// A frame from an isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Frame {
        let m = iso.rotation.to_rotation_matrix();
        let m = m.matrix();
        let t = &iso.translation.vector;
        Frame {
            r: [
                [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            ],
            p: [t.x, t.y, t.z],
        }
    }
}

impl Robot {
    /// Flange pose (frame 6) in the base frame as a [`Frame`] (the fast path).
    #[inline]
    pub fn fk_frame(&self, q: &Config) -> Frame {
        let mut f = Frame::IDENTITY;
        for (dh, qi) in self.dh.iter().zip(q) {
            f = f.then_dh(dh, qi + dh.offset);
        }
        f
    }

    /// Flange pose (frame 6) in the robot's base frame, without base pose or tool.
    pub fn fk(&self, q: &Config) -> Isometry3<f64> {
        self.fk_frame(q).to_isometry()
    }

    /// Tool centre point pose in the table frame: `base · fk(q) · tool`.
    pub fn fk_tool(&self, q: &Config) -> Isometry3<f64> {
        self.tool_in_table(&self.fk(q))
    }

    /// Origins of the base frame, of DH frames 1–6 and of the tool centre point, in the table
    /// frame (8 points, metres). Frames 4–6 share the wrist centre on the PUMA.
    pub fn joint_origins(&self, q: &Config) -> [Point3<f64>; JOINTS + 2] {
        let base = self.base();
        let mut out = [Point3::origin(); JOINTS + 2];
        out[0] = base * Point3::origin();
        let mut f = Frame::IDENTITY;
        for (i, (dh, qi)) in self.dh.iter().zip(q).enumerate() {
            f = f.then_dh(dh, qi + dh.offset);
            out[i + 1] = base * Point3::new(f.p[0], f.p[1], f.p[2]);
        }
        out[JOINTS + 1] = self.base() * f.to_isometry() * self.tool() * Point3::origin();
        out
    }

    /// A polyline through the arm's links for drawing, in the table frame (metres): base, then
    /// per joint the point after its offset d (along the previous z axis) and the frame origin
    /// after its length a, then the tool centre point; consecutive duplicates removed.
    pub fn link_points(&self, q: &Config) -> Vec<Point3<f64>> {
        let base = self.base();
        let mut pts = vec![base * Point3::origin()];
        let mut push = |p: Point3<f64>| {
            if pts.last().map_or(true, |l| (l - p).norm() > 1e-9) {
                pts.push(p);
            }
        };
        let mut f = Frame::IDENTITY;
        for (dh, qi) in self.dh.iter().zip(q) {
            let z = [f.r[0][2], f.r[1][2], f.r[2][2]];
            let mid = [f.p[0] + z[0] * dh.d, f.p[1] + z[1] * dh.d, f.p[2] + z[2] * dh.d];
            push(base * Point3::new(mid[0], mid[1], mid[2]));
            f = f.then_dh(dh, qi + dh.offset);
            push(base * Point3::new(f.p[0], f.p[1], f.p[2]));
        }
        push(base * f.to_isometry() * self.tool() * Point3::origin());
        pts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// The textbook product of 4×4 DH matrices, for checking the fast path.
    fn fk_reference(r: &Robot, q: &Config) -> Matrix4<f64> {
        let mut t = Matrix4::identity();
        for (j, qi) in r.model().joints.iter().zip(q) {
            let th = qi + j.offset;
            let a = Matrix4::new_rotation(Vector3::z() * th)
                * Matrix4::new_translation(&Vector3::new(0.0, 0.0, j.d))
                * Matrix4::new_translation(&Vector3::new(j.a, 0.0, 0.0))
                * Matrix4::new_rotation(Vector3::x() * j.alpha);
            t *= a;
        }
        t
    }

    #[test]
    fn fast_fk_matches_the_textbook_product() {
        let r = Robot::puma560();
        for q in [[0.0; 6], [0.3, -0.4, 0.5, 1.0, -0.7, 2.0], [-2.5, 3.0, -3.5, 2.5, 1.5, -4.0]] {
            let a = r.fk_frame(&q).to_matrix();
            let b = fk_reference(&r, &q);
            assert!((a - b).abs().max() < 1e-14, "{a} vs {b}");
            let c = r.fk(&q).to_homogeneous();
            assert!((c - b).abs().max() < 1e-14);
        }
    }

    #[test]
    fn zero_configuration_of_the_puma() {
        // At q = 0 (standard DH): wrist centre at (a2 + a3, -d3, d1 + d4).
        let r = Robot::puma560();
        let f = r.fk_frame(&[0.0; 6]);
        assert!((f.p[0] - (0.4318 + 0.0203)).abs() < 1e-15);
        assert!((f.p[1] + 0.15005).abs() < 1e-15);
        assert!((f.p[2] - (0.67183 + 0.4318)).abs() < 1e-15);
        let o = r.joint_origins(&[0.0; 6]);
        assert!((o[7] - o[6]).norm() - 0.12 < 1e-12);
        assert!(r.link_points(&[0.0; 6]).len() >= 6);
    }
}
