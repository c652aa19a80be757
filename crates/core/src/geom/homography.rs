//! Plane-to-plane homographies (the camera's view of the table plane).

use nalgebra::{DMatrix, Matrix3, Vector3};

/// A 3×3 homography mapping points `p` of one plane to `H·[p, 1]` of another.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homography {
    /// The matrix, normalised so that `h[(2, 2)] = 1` where possible.
    pub h: Matrix3<f64>,
}

/// Why a homography could not be fitted or inverted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HomographyError {
    /// Fewer than four point pairs.
    #[error("{0} point pairs: a homography needs at least 4")]
    TooFewPoints(usize),
    /// The two point lists differ in length.
    #[error("{0} source points but {1} destination points")]
    Mismatch(usize, usize),
    /// Points collinear or coincident: the homography is not determined.
    #[error("degenerate point configuration (collinear or repeated points): the homography is not determined")]
    Degenerate,
    /// The matrix is singular.
    #[error("the homography is singular and cannot be inverted")]
    Singular,
}

impl Homography {
    /// The identity.
    pub fn identity() -> Self {
        Homography { h: Matrix3::identity() }
    }

    /// Fits `dst ≈ H(src)` by the normalised DLT (Hartley): exact for four points in general
    /// position, least squares for more.
    pub fn fit(src: &[[f64; 2]], dst: &[[f64; 2]]) -> Result<Homography, HomographyError> {
        if src.len() != dst.len() {
            return Err(HomographyError::Mismatch(src.len(), dst.len()));
        }
        let n = src.len();
        if n < 4 {
            return Err(HomographyError::TooFewPoints(n));
        }
        let ts = normaliser(src).ok_or(HomographyError::Degenerate)?;
        let td = normaliser(dst).ok_or(HomographyError::Degenerate)?;
        let mut a = DMatrix::<f64>::zeros(2 * n, 9);
        for i in 0..n {
            let p = ts * Vector3::new(src[i][0], src[i][1], 1.0);
            let q = td * Vector3::new(dst[i][0], dst[i][1], 1.0);
            let (x, y, u, v) = (p[0], p[1], q[0], q[1]);
            let r1 = [-x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u];
            let r2 = [0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v];
            for k in 0..9 {
                a[(2 * i, k)] = r1[k];
                a[(2 * i + 1, k)] = r2[k];
            }
        }
        // The null vector of A: the eigenvector of AᵀA with the smallest eigenvalue.
        let ata = a.transpose() * &a;
        let eig = nalgebra::SymmetricEigen::new(ata);
        let mut idx = 0;
        for k in 1..9 {
            if eig.eigenvalues[k] < eig.eigenvalues[idx] {
                idx = k;
            }
        }
        let mut sorted: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        sorted.sort_by(|x, y| x.total_cmp(y));
        // A second (near) null vector means the points do not determine H.
        if sorted[1] <= 1e-10 * sorted[8].max(1e-300) {
            return Err(HomographyError::Degenerate);
        }
        let v = eig.eigenvectors.column(idx);
        let hn = Matrix3::from_row_slice(v.as_slice());
        let td_inv = td.try_inverse().ok_or(HomographyError::Degenerate)?;
        let h = td_inv * hn * ts;
        let hom = Homography { h }.normalised();
        if hom.h.determinant().abs() < 1e-14 * hom.h.norm().powi(3) {
            return Err(HomographyError::Degenerate);
        }
        Ok(hom)
    }

    fn normalised(self) -> Self {
        let s = self.h[(2, 2)];
        if s.abs() > 1e-12 {
            Homography { h: self.h / s }
        } else {
            Homography { h: self.h / self.h.norm() }
        }
    }

    /// Maps a point; `None` where it goes to infinity (the horizon).
    pub fn apply(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let q = self.h * Vector3::new(p[0], p[1], 1.0);
        if q[2].abs() < 1e-15 {
            None
        } else {
            Some([q[0] / q[2], q[1] / q[2]])
        }
    }

    /// The inverse homography.
    pub fn inverse(&self) -> Result<Homography, HomographyError> {
        self.h.try_inverse().map(|h| Homography { h }.normalised()).ok_or(HomographyError::Singular)
    }

    /// The matrix as rows (for JSON).
    pub fn rows(&self) -> [[f64; 3]; 3] {
        let h = &self.h;
        [
            [h[(0, 0)], h[(0, 1)], h[(0, 2)]],
            [h[(1, 0)], h[(1, 1)], h[(1, 2)]],
            [h[(2, 0)], h[(2, 1)], h[(2, 2)]],
        ]
    }

    /// Maps a direction `theta` (radians) at point `p` through the homography: the angle of
    /// the image of a short step from `p` along `theta`. Orientation must go through the
    /// homography, not be read in pixels, because perspective bends angles.
    pub fn map_angle(&self, p: [f64; 2], theta: f64, step: f64) -> Option<f64> {
        let q0 = self.apply(p)?;
        let q1 = self.apply([p[0] + step * theta.cos(), p[1] + step * theta.sin()])?;
        Some((q1[1] - q0[1]).atan2(q1[0] - q0[0]))
    }
}

/// Hartley's normalisation: translate to the centroid, scale to mean distance √2.
fn normaliser(pts: &[[f64; 2]]) -> Option<Matrix3<f64>> {
    let n = pts.len() as f64;
    let cx = pts.iter().map(|p| p[0]).sum::<f64>() / n;
    let cy = pts.iter().map(|p| p[1]).sum::<f64>() / n;
    let d = pts.iter().map(|p| (p[0] - cx).hypot(p[1] - cy)).sum::<f64>() / n;
    if !(d.is_finite() && d > 1e-12) {
        return None;
    }
    let s = std::f64::consts::SQRT_2 / d;
    Some(Matrix3::new(s, 0.0, -s * cx, 0.0, s, -s * cy, 0.0, 0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_a_perspective_map_exactly() {
        let truth = Homography {
            h: Matrix3::new(520.0, -80.0, 40.0, 30.0, -310.0, 420.0, 0.05, 0.35, 1.0),
        };
        let src = [[0.0, 0.0], [1.2, 0.0], [1.2, 0.8], [0.0, 0.8], [0.6, 0.4], [0.3, 0.7]];
        let dst: Vec<[f64; 2]> = src.iter().map(|p| truth.apply(*p).unwrap()).collect();
        let h = Homography::fit(&src, &dst).unwrap();
        for p in &src {
            let q = h.apply(*p).unwrap();
            let back = h.inverse().unwrap().apply(q).unwrap();
            assert!((back[0] - p[0]).abs() < 1e-9 && (back[1] - p[1]).abs() < 1e-9);
        }
    }

    #[test]
    fn rejects_collinear_points() {
        let src = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]];
        let dst = [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]];
        assert_eq!(Homography::fit(&src, &dst), Err(HomographyError::Degenerate));
        assert_eq!(Homography::fit(&src[..3], &dst[..3]), Err(HomographyError::TooFewPoints(3)));
    }
}
