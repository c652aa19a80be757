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
