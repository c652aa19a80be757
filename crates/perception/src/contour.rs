//! Contour geometry in pixels: orientation, outward normals, and the half-pixel offset that
//! turns a contour traced through boundary pixel centres into an unbiased estimate of the
//! edge (a pixel belongs to a region when its centre does, so the edge lies on average half a
//! pixel beyond the centres of the last pixels inside). Pure Rust.

/// Twice the signed area of the closed polygon (positive counter-clockwise in a y-up frame,
/// i.e. clockwise on screen).
pub fn signed_area2(pts: &[[f64; 2]]) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (p, q) = (pts[i], pts[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum()
}

/// Unit outward normals of a closed polygon, from the chord between the neighbours `k`
/// steps before and after each point (k = 2 smooths the 8-connected staircase).
pub fn outward_normals(pts: &[[f64; 2]], k: usize) -> Vec<[f64; 2]> {
    let n = pts.len();
    if n < 3 {
        return vec![[0.0, 0.0]; n];
    }
    let sign = if signed_area2(pts) >= 0.0 { 1.0 } else { -1.0 };
    let k = k.min((n - 1) / 2).max(1);
    (0..n)
        .map(|i| {
            let p = pts[(i + n - k) % n];
            let q = pts[(i + k) % n];
            let (tx, ty) = (q[0] - p[0], q[1] - p[1]);
            let l = tx.hypot(ty);
            if l == 0.0 {
                [0.0, 0.0]
            } else {
                // For a counter-clockwise polygon the outward normal is the tangent turned
                // clockwise: (ty, −tx).
                [sign * ty / l, -sign * tx / l]
            }
        })
        .collect()
}

/// The polygon moved outwards by `d` along its normals.
pub fn offset_outward(pts: &[[f64; 2]], d: f64) -> Vec<[f64; 2]> {
    outward_normals(pts, 2)
        .iter()
        .zip(pts)
        .map(|(nm, p)| [p[0] + d * nm[0], p[1] + d * nm[1]])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_grows_a_square_either_orientation() {
        let sq: Vec<[f64; 2]> = (0..40)
            .map(|i| {
                let t = i as f64 / 10.0;
                match i / 10 {
                    0 => [t, 0.0],
                    1 => [1.0, t - 1.0],
                    2 => [3.0 - t, 1.0],
                    _ => [0.0, 4.0 - t],
                }
            })
            .collect();
        for pts in [sq.clone(), sq.iter().rev().copied().collect()] {
            let a0 = signed_area2(&pts).abs();
            let a1 = signed_area2(&offset_outward(&pts, 0.1)).abs();
            assert!(a1 > a0 * 1.3, "{a0} → {a1}");
        }
    }
}
