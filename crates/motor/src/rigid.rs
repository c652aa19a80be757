//! Checking that a 4×4 matrix is a rigid transform before anything solves for it.

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion};

/// Largest `‖RᵀR − I‖` (max entry) accepted: loose enough for matrices printed with ~7
/// significant digits, tight enough to refuse anything that is not a rotation.
pub const ORTHONORMAL_TOL: f64 = 1e-6;

/// Why a 4×4 matrix is not a rigid transform.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PoseError {
    /// An entry is NaN or infinite.
    #[error("T[{row}][{col}] = {value} is not a finite number")]
    NonFinite {
        /// 0-based row.
        row: usize,
        /// 0-based column.
        col: usize,
        /// The value.
        value: f64,
    },
    /// The last row is not `[0, 0, 0, 1]`.
    #[error("the last row is {row:?}, not [0, 0, 0, 1]")]
    NotHomogeneous {
        /// The last row as given.
        row: [f64; 4],
    },
    /// The rotation block is not orthonormal.
    #[error("the rotation block is not orthonormal: max |RᵀR − I| = {error:.3e} (tolerance {ORTHONORMAL_TOL:e})")]
    NotOrthonormal {
        /// Max entry of `RᵀR − I`.
        error: f64,
    },
    /// The rotation block is a reflection (determinant −1).
    #[error("the rotation block has determinant {det:.6}: a reflection, not a rotation")]
    Reflection {
        /// The determinant.
        det: f64,
    },
}

/// Validates a homogeneous 4×4 matrix as a rigid transform and returns it as an isometry; the
/// rotation block, orthonormal within [`ORTHONORMAL_TOL`], is projected onto the nearest
/// rotation so that round-off in the input does not leak into the solution.
pub fn rigid_from_matrix(t: &Matrix4<f64>) -> Result<Isometry3<f64>, PoseError> {
    for row in 0..4 {
        for col in 0..4 {
            let value = t[(row, col)];
            if !value.is_finite() {
                return Err(PoseError::NonFinite { row, col, value });
            }
        }
    }
    let last = [t[(3, 0)], t[(3, 1)], t[(3, 2)], t[(3, 3)]];
    if last[0].abs() > 1e-9
        || last[1].abs() > 1e-9
        || last[2].abs() > 1e-9
        || (last[3] - 1.0).abs() > 1e-9
    {
        return Err(PoseError::NotHomogeneous { row: last });
    }
    let r: Matrix3<f64> = t.fixed_view::<3, 3>(0, 0).into_owned();
    let error = (r.transpose() * r - Matrix3::identity()).abs().max();
    if error > ORTHONORMAL_TOL {
        return Err(PoseError::NotOrthonormal { error });
    }
    let det = r.determinant();
    if det < 0.0 {
        return Err(PoseError::Reflection { det });
    }
    let guess = UnitQuaternion::new_normalize(
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)).into_inner(),
    );
    // Nearest rotation (iterative, from the quaternion guess), renormalised against drift.
    let q = UnitQuaternion::from_matrix_eps(&r, 1e-14, 50, guess);
    let q = UnitQuaternion::new_normalize(q.into_inner());
    Ok(Isometry3::from_parts(Translation3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]), q))
}

/// The same from a row-major array of rows (the JSON shape `[[r11, r12, r13, px], …]`).
pub fn rigid_from_rows(rows: &[[f64; 4]; 4]) -> Result<Isometry3<f64>, PoseError> {
    rigid_from_matrix(&Matrix4::from_fn(|i, j| rows[i][j]))
}

/// A pose from position (metres) and roll–pitch–yaw (radians, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Result<Isometry3<f64>, PoseError> {
    for (k, v) in xyz.iter().chain(rpy.iter()).enumerate() {
        if !v.is_finite() {
            return Err(PoseError::NonFinite { row: k, col: 0, value: *v });
        }
    }
    Ok(Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_what_is_not_rigid() {
        let mut t = Matrix4::identity();
        assert!(rigid_from_matrix(&t).is_ok());
        t[(1, 2)] = f64::NAN;
        assert!(matches!(rigid_from_matrix(&t), Err(PoseError::NonFinite { row: 1, col: 2, .. })));
        let mut t = Matrix4::identity();
        t[(0, 0)] = 2.0;
        assert!(matches!(rigid_from_matrix(&t), Err(PoseError::NotOrthonormal { .. })));
        let mut t = Matrix4::identity();
        t[(2, 2)] = -1.0;
        assert!(matches!(rigid_from_matrix(&t), Err(PoseError::Reflection { .. })));
        let mut t = Matrix4::identity();
        t[(3, 0)] = 0.5;
        assert!(matches!(rigid_from_matrix(&t), Err(PoseError::NotHomogeneous { .. })));
    }

    #[test]
    fn slightly_rounded_rotations_are_projected() {
        let iso = pose_from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -0.2, 1.1]).unwrap();
        let m = iso.to_homogeneous().map(|v| (v * 1e7).round() / 1e7);
        let back = rigid_from_matrix(&m).unwrap();
        let r = back.rotation.to_rotation_matrix();
        assert!((r.matrix().transpose() * r.matrix() - Matrix3::identity()).abs().max() < 1e-14);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
    }
}
