//! Objects seen in part (cut by the image border): the simplest outline that explains what is
//! visible. A short arc leaves a superellipse's six parameters free to explain it with a huge
//! or stretched shape whose centre lies far outside the image; a circle explains a round
//! object's arc with three, and is taken when it fits about as well.

use super::fit::Fit;
use mimesis_core::geom::Superellipse;

/// A circle through points (Kåsa's algebraic fit: least squares of
/// x² + y² + D x + E y + F = 0): the centre, the radius and the RMS radial distance of the
/// points, in the points' units. `None` for fewer than 3 points or collinear ones.
pub fn fit_circle(pts: &[[f64; 2]]) -> Option<([f64; 2], f64, f64)> {
    if pts.len() < 3 {
        return None;
    }
    // Centred on the mean, for conditioning.
    let n = pts.len() as f64;
    let (mx, my) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p[0] / n, b + p[1] / n));
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for p in pts {
        let (x, y) = (p[0] - mx, p[1] - my);
        let row = nalgebra::Vector3::new(x, y, 1.0);
        ata += row * row.transpose();
        atb += row * -(x * x + y * y);
    }
    let s = ata.lu().solve(&atb)?;
    let (cx, cy) = (-s[0] / 2.0, -s[1] / 2.0);
    let r2 = cx * cx + cy * cy - s[2];
    if !(r2.is_finite() && r2 > 0.0) {
        return None;
    }
    let r = r2.sqrt();
    let sq = pts.iter().map(|p| ((p[0] - mx - cx).hypot(p[1] - my - cy) - r).powi(2)).sum::<f64>();
    Some(([cx + mx, cy + my], r, (sq / n).sqrt()))
}

/// For an object cut by the image border: the circle through its `visible` outline points
/// when its RMS is within 1.5 × the superellipse `fit`'s plus `tolerance` (the points' units;
/// about a pixel), else `fit`. A cut rectangle's straight sides are no circle's, so it keeps
/// its superellipse.
pub fn simplest(visible: &[[f64; 2]], fit: Fit, tolerance: f64) -> Fit {
    match fit_circle(visible) {
        Some((c, r, rms)) if rms <= 1.5 * fit.rms + tolerance => Fit {
            shape: Superellipse { a: r, b: r, m: 2.0, x: c[0], y: c[1], theta: 0.0 },
            rms,
            points: visible.len(),
            iterations: 0,
        },
        _ => fit,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_arc_gives_its_circle() {
        let pts: Vec<[f64; 2]> = (0..30)
            .map(|k| {
                let t = std::f64::consts::FRAC_PI_2 * k as f64 / 29.0;
                [3.0 + 2.0 * t.cos(), -1.0 + 2.0 * t.sin()]
            })
            .collect();
        let (c, r, rms) = fit_circle(&pts).unwrap();
        assert!((c[0] - 3.0).abs() < 1e-9 && (c[1] + 1.0).abs() < 1e-9, "{c:?}");
        assert!((r - 2.0).abs() < 1e-9 && rms < 1e-9);
        assert!(fit_circle(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).is_none());
    }
}
