//! Area moments of a closed polygon (Green's theorem): area, centroid, central second moments,
//! principal axes. Pure Rust; the same code serves pixel contours and contours mapped to the
//! table, so a blob's pose can be measured in the table plane, perspective-correct.

/// Area moments of a simple closed polygon, in the polygon's own units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolygonMoments {
    /// Unsigned area.
    pub area: f64,
    /// Centroid.
    pub cx: f64,
    /// Centroid.
    pub cy: f64,
    /// Central second moment ∫(x − cx)² dA / A.
    pub mu20: f64,
    /// Central second moment ∫(x − cx)(y − cy) dA / A.
    pub mu11: f64,
    /// Central second moment ∫(y − cy)² dA / A.
    pub mu02: f64,
}

impl PolygonMoments {
    /// Moments of the polygon through `pts` (closed implicitly, either orientation); `None`
    /// when it has fewer than 3 vertices or no area.
    pub fn of(pts: &[[f64; 2]]) -> Option<PolygonMoments> {
        let n = pts.len();
        if n < 3 {
            return None;
        }
        // About the vertex mean, to keep the sums well conditioned far from the origin.
        let ox = pts.iter().map(|p| p[0]).sum::<f64>() / n as f64;
        let oy = pts.iter().map(|p| p[1]).sum::<f64>() / n as f64;
        let (mut a, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            let (x0, y0) = (pts[i][0] - ox, pts[i][1] - oy);
            let j = (i + 1) % n;
            let (x1, y1) = (pts[j][0] - ox, pts[j][1] - oy);
            let c = x0 * y1 - x1 * y0;
            a += c;
            sx += (x0 + x1) * c;
            sy += (y0 + y1) * c;
            sxx += (x0 * x0 + x0 * x1 + x1 * x1) * c;
            syy += (y0 * y0 + y0 * y1 + y1 * y1) * c;
            sxy += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * c;
        }
        a *= 0.5;
        if a.abs() <= 1e-300 || !a.is_finite() {
            return None;
        }
        let cx = sx / (6.0 * a);
        let cy = sy / (6.0 * a);
        let mu20 = sxx / (12.0 * a) - cx * cx;
        let mu02 = syy / (12.0 * a) - cy * cy;
        let mu11 = sxy / (24.0 * a) - cx * cy;
        Some(PolygonMoments { area: a.abs(), cx: cx + ox, cy: cy + oy, mu20, mu11, mu02 })
    }

    /// Direction of the major principal axis, radians in `(-π/2, π/2]`.
    pub fn orientation(&self) -> f64 {
        0.5 * (2.0 * self.mu11).atan2(self.mu20 - self.mu02)
    }

    /// Principal second moments `(λ_major, λ_minor)`.
    pub fn principal(&self) -> (f64, f64) {
        let tr = 0.5 * (self.mu20 + self.mu02);
        let d = (0.25 * (self.mu20 - self.mu02).powi(2) + self.mu11 * self.mu11).sqrt();
        (tr + d, (tr - d).max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_moments() {
        // 4 × 2 rectangle centred at (10, 5), rotated by 0.3 rad.
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let pts: Vec<[f64; 2]> = [[-2.0, -1.0], [2.0, -1.0], [2.0, 1.0], [-2.0, 1.0]]
            .iter()
            .map(|p| [10.0 + c * p[0] - s * p[1], 5.0 + s * p[0] + c * p[1]])
            .collect();
        let m = PolygonMoments::of(&pts).unwrap();
        assert!((m.area - 8.0).abs() < 1e-12);
        assert!((m.cx - 10.0).abs() < 1e-12 && (m.cy - 5.0).abs() < 1e-12);
        assert!((m.orientation() - 0.3).abs() < 1e-12);
        let (l1, l2) = m.principal();
        assert!((l1 - 16.0 / 12.0).abs() < 1e-12 && (l2 - 4.0 / 12.0).abs() < 1e-12);
        let rev: Vec<[f64; 2]> = pts.iter().rev().copied().collect();
        assert_eq!(PolygonMoments::of(&rev).unwrap().area, m.area);
    }

    #[test]
    fn degenerate_polygons() {
        assert!(PolygonMoments::of(&[[0.0, 0.0], [1.0, 1.0]]).is_none());
        assert!(PolygonMoments::of(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).is_none());
    }
}
