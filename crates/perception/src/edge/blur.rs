//! What a blur does to a shape's outline: corners cut by mean curvature flow, undone point by
//! point ([`blur_shifts`]).

use super::*;

/// Largest correction [`blur_shifts`] makes, pixels: near a corner sharper than the blur the
/// first-order law no longer holds, and a larger move would overshoot.
pub(super) const MAX_BLUR_SHIFT: f64 = 0.6;

/// How far a blur of variance `sigma2` (pixels²) pulls the halfway contour of a shape in
/// from its outline, at each of `points`: κσ²/2 where the outline (a closed polygon in
/// pixels, e.g. a fitted superellipse's, vertices ≈ 1 px apart) is convex with curvature κ
/// (px⁻¹) nearest the point, 0 on straight or concave stretches, at most
/// [`MAX_BLUR_SHIFT`]. A Gaussian blur moves the level sets of a shape's indicator by mean
/// curvature flow to first order: corners are cut, straight edges stay. Moving measured
/// edge points out by this much undoes the cut, so that a box's squareness (its exponent m)
/// survives chroma blur.
pub fn blur_shifts(outline: &[[f64; 2]], points: &[[f64; 2]], sigma2: f64) -> Vec<f64> {
    let n = outline.len();
    if n < 8 || sigma2.is_nan() || sigma2 <= 0.0 {
        return vec![0.0; points.len()];
    }
    // Signed curvature at each vertex from its neighbours 2 apart (the circle through three
    // points), positive where the polygon turns the way it runs overall (convex).
    let area2: f64 = (0..n)
        .map(|i| {
            let (p, q) = (outline[i], outline[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    let orient = if area2 >= 0.0 { 1.0 } else { -1.0 };
    let kappa: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b, c) = (outline[(i + n - 2) % n], outline[i], outline[(i + 2) % n]);
            let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            let den = dist(a, b) * dist(b, c) * dist(a, c);
            if den > 1e-12 {
                orient * 2.0 * cross / den
            } else {
                0.0
            }
        })
        .collect();
    points
        .iter()
        .map(|p| {
            let (_, i) = nearest(outline, *p);
            (0.5 * kappa[i].max(0.0) * sigma2).min(MAX_BLUR_SHIFT)
        })
        .collect()
}
