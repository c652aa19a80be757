//! Shared geometry: superellipses (the shape of every object) and plane homographies (the
//! camera's view of the table). Pure Rust, used by the world, perception, logic and imitation.

mod homography;
mod superellipse;

pub use homography::{Homography, HomographyError};
pub use superellipse::Superellipse;

/// Wraps an angle in radians to `(-π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r -= t;
    }
    r
}

/// Smallest difference between two orientations of period `period` radians (e.g. π for an
/// ellipse, π/2 for a square), in `[0, period/2]`.
pub fn angle_diff_mod(a: f64, b: f64, period: f64) -> f64 {
    let d = (a - b).rem_euclid(period);
    d.min(period - d)
}

/// Distance from the point `p` to the segment `a`–`b` (any plane frame, in its units); the
/// distance to `a` when the segment has no length.
///
/// ```
/// use mimesis_core::geom::point_segment_distance;
/// assert_eq!(point_segment_distance([1.0, 2.0], [0.0, 0.0], [3.0, 0.0]), 2.0);
/// assert_eq!(point_segment_distance([5.0, 4.0], [0.0, 0.0], [2.0, 0.0]), 5.0);
/// ```
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 == 0.0 {
        0.0
    } else {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}
