//! A serial kinematic chain of any length, as a URDF describes it: per movable joint a fixed
//! origin (the placement of the joint frame in the previous joint's frame, fixed joints folded
//! in), a unit axis in the joint frame, a kind (revolute, continuous, prismatic) and limits;
//! after the last joint a fixed transform to the tip link.
//!
//! Joint values are radians (revolute, continuous) or metres (prismatic); poses are of the tip
//! link in the base link's frame, metres. [`crate::urdf`] builds a chain from a URDF file; the
//! inverse kinematics for chains are in [`crate::ik`].

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Turns about its axis within `[lower, upper]`, radians.
    Revolute,
    /// Turns about its axis without limits, radians.
    Continuous,
    /// Slides along its axis within `[lower, upper]`, metres.
    Prismatic,
}

/// A rigid transform as a rotation matrix and a translation (what FK multiplies: cheaper than
/// quaternions for chaining).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Xform {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation, metres.
    pub p: Vector3<f64>,
}

impl Xform {
    /// The identity.
    pub fn identity() -> Xform {
        Xform { r: Matrix3::identity(), p: Vector3::zeros() }
    }
    /// From an isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Xform {
        Xform { r: *iso.rotation.to_rotation_matrix().matrix(), p: iso.translation.vector }
    }
    /// As an isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.p),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.r)),
        )
    }
    /// As a 4×4 homogeneous matrix.
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.r);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.p);
        m
    }
    /// `self · other`.
    #[inline]
    pub fn then(&self, other: &Xform) -> Xform {
        Xform { r: self.r * other.r, p: self.p + self.r * other.p }
    }
    /// `self · Rz(angle)` with `(s, c) = angle.sin_cos()`: a turn about the frame's own z
    /// axis, the common case of URDF joints (9 multiplications instead of 27).
    #[inline]
    pub fn then_rot_z(&self, s: f64, c: f64) -> Xform {
        let x = self.r.column(0) * c + self.r.column(1) * s;
        let y = self.r.column(1) * c - self.r.column(0) * s;
        Xform { r: Matrix3::from_columns(&[x, y, self.r.column(2).into_owned()]), p: self.p }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Xform {
        let rt = self.r.transpose();
        Xform { r: rt, p: -(rt * self.p) }
    }
}

/// One movable joint of a chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    /// The URDF joint name (as in a trajectory's `joint_names`).
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Placement of this joint's frame in the previous movable joint's frame (the base link
    /// for the first), with every fixed joint in between folded in.
    pub origin: Xform,
    /// Unit axis in this joint's frame.
    pub axis: Vector3<f64>,
    /// Lower limit, radians or metres (−∞ for a continuous joint).
    pub lower: f64,
    /// Upper limit, radians or metres (+∞ for a continuous joint).
    pub upper: f64,
    /// Largest speed, rad/s or m/s (> 0).
    pub max_velocity: f64,
}

impl ChainJoint {
    /// The joint's motion at value `q`: a rotation about the axis or a slide along it.
    #[inline]
    pub fn motion(&self, q: f64) -> Xform {
        match self.kind {
            JointKind::Prismatic => Xform { r: Matrix3::identity(), p: self.axis * q },
            _ => Xform { r: axis_rotation(&self.axis, q), p: Vector3::zeros() },
        }
    }
    /// `t · origin · motion(q)`: the frame after this joint, from the frame before it (a fast
    /// path for turning joints about ±z).
    #[inline]
    pub fn apply(&self, t: &Xform, q: f64) -> Xform {
        self.then_motion(&t.then(&self.origin), q)
    }

    /// `t · motion(q)`, `t` being this joint's frame before its motion.
    #[inline]
    pub fn then_motion(&self, t: &Xform, q: f64) -> Xform {
        if self.turns() && self.axis.x == 0.0 && self.axis.y == 0.0 {
            let (s, c) = (q * self.axis.z).sin_cos();
            t.then_rot_z(s, c)
        } else {
            t.then(&self.motion(q))
        }
    }

    /// Whether the joint turns (revolute or continuous).
    pub fn turns(&self) -> bool {
        self.kind != JointKind::Prismatic
    }
}

/// Rodrigues' rotation about unit `axis` by `angle` radians.
#[inline]
pub fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let v = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        c + x * x * v,
        x * y * v - z * s,
        x * z * v + y * s,
        y * x * v + z * s,
        c + y * y * v,
        y * z * v - x * s,
        z * x * v - y * s,
        z * y * v + x * s,
        c + z * z * v,
    )
}

/// A serial chain from a base link to a tip link.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// The robot's name (the URDF `<robot name>`).
    pub robot: String,
    /// The base link: poses are in its frame.
    pub base_link: String,
    /// The tip link: the pose FK computes.
    pub tip_link: String,
    /// The movable joints, base to tip.
    pub joints: Vec<ChainJoint>,
    /// The tip link in the last movable joint's frame (fixed joints after it folded in); the
    /// whole chain when there is no movable joint.
    pub tip: Xform,
    /// The links from base to tip, in order.
    pub links: Vec<String>,
}

impl Chain {
    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joint names, base to tip.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Tip pose in the base frame at joint values `q` (one per movable joint; extra values are
    /// ignored, missing ones count as 0).
    pub fn fk_xform(&self, q: &[f64]) -> Xform {
        let mut t = Xform::identity();
        for (i, j) in self.joints.iter().enumerate() {
            t = j.apply(&t, q.get(i).copied().unwrap_or(0.0));
        }
        t.then(&self.tip)
    }

    /// Tip pose in the base frame as an isometry.
    pub fn fk(&self, q: &[f64]) -> Isometry3<f64> {
        self.fk_xform(q).to_isometry()
    }

    /// Every joint's frame (after its motion) in the base frame, then the tip: `dof + 1`
    /// frames, for drawing and for the Jacobian.
    pub fn frames(&self, q: &[f64]) -> Vec<Xform> {
        let mut out = Vec::with_capacity(self.joints.len() + 1);
        let mut t = Xform::identity();
        for (i, j) in self.joints.iter().enumerate() {
            t = j.apply(&t, q.get(i).copied().unwrap_or(0.0));
            out.push(t);
        }
        out.push(t.then(&self.tip));
        out
    }

    /// Whether every joint value lies within its limits (with `slack` of tolerance) and `q`
    /// has one value per joint.
    pub fn within_limits(&self, q: &[f64], slack: f64) -> bool {
        q.len() == self.joints.len()
            && self
                .joints
                .iter()
                .zip(q)
                .all(|(j, v)| *v >= j.lower - slack && *v <= j.upper + slack)
    }

    /// An upper bound of the distance the tip can be from the first joint's origin, metres:
    /// the sum of the origin lengths after the first joint, the tip offset and the prismatic
    /// strokes.
    pub fn reach_bound(&self) -> f64 {
        let mut r = self.tip.p.norm();
        for (i, j) in self.joints.iter().enumerate() {
            if i > 0 {
                r += j.origin.p.norm();
            }
            if j.kind == JointKind::Prismatic {
                r += j.lower.abs().max(j.upper.abs());
            }
        }
        r
    }

    /// Where the first joint sits in the base frame, metres.
    pub fn first_joint_origin(&self) -> Vector3<f64> {
        self.joints.first().map_or(Vector3::zeros(), |j| j.origin.p)
    }

    /// The joint values halfway between the limits (0 for a continuous joint).
    pub fn mid_configuration(&self) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| if j.lower.is_finite() { 0.5 * (j.lower + j.upper) } else { 0.0 })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rodrigues_is_the_axis_angle_rotation() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        for a in [0.0, 0.4, -2.0, 3.1] {
            let r = axis_rotation(&axis, a);
            let n = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), a);
            assert!((r - n.matrix()).abs().max() < 1e-15);
        }
        let x = Xform { r: axis_rotation(&axis, 0.7), p: Vector3::new(1.0, 2.0, 3.0) };
        let back = x.then(&x.inverse());
        assert!((back.r - Matrix3::identity()).abs().max() < 1e-15 && back.p.norm() < 1e-15);
        let iso = x.to_isometry();
        assert!((Xform::from_isometry(&iso).r - x.r).abs().max() < 1e-15);
        assert!((x.to_matrix() - iso.to_homogeneous()).abs().max() < 1e-15);
    }
}
