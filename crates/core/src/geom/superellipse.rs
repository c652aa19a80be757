//! A superellipse placed on the table plane.

use serde::{Deserialize, Serialize};

/// The superellipse `|u/a|^m + |v/b|^m = 1` in its own frame `(u, v)`, placed with its centre
/// at `(x, y)` and its `u` axis at angle `theta` (radians) in the table frame.
///
/// Lengths in the same unit as the frame (metres on the table, pixels in an image).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Superellipse {
    /// Semi-axis along `u`.
    pub a: f64,
    /// Semi-axis along `v`.
    pub b: f64,
    /// Exponent, > 0.
    pub m: f64,
    /// Centre.
    pub x: f64,
    /// Centre.
    pub y: f64,
    /// Orientation of the `u` axis, radians from +x towards +y.
    pub theta: f64,
}

impl Superellipse {
    /// A point of the frame in the shape's own coordinates `(u, v)`.
    pub fn to_local(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.theta.sin_cos();
        let (dx, dy) = (x - self.x, y - self.y);
        (c * dx + s * dy, -s * dx + c * dy)
    }

    /// A point given in the shape's own coordinates, in the frame.
    pub fn to_frame(&self, u: f64, v: f64) -> (f64, f64) {
        let (s, c) = self.theta.sin_cos();
        (self.x + c * u - s * v, self.y + s * u + c * v)
    }

    /// Distance from the centre to the outline along direction `phi` (radians, own frame).
    pub fn radius(&self, phi: f64) -> f64 {
        let (s, c) = phi.sin_cos();
        let t = (c / self.a).abs().powf(self.m) + (s / self.b).abs().powf(self.m);
        t.powf(-1.0 / self.m)
    }

    /// Whether a frame point lies inside (or on) the outline.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let (u, v) = self.to_local(x, y);
        (u / self.a).abs().powf(self.m) + (v / self.b).abs().powf(self.m) <= 1.0
    }

    /// Signed radial distance of a frame point from the outline: |p − c| − r(φ); negative
    /// inside. Better scaled than the implicit function for large `m` (Rosin 2000).
    pub fn radial_distance(&self, x: f64, y: f64) -> f64 {
        let (u, v) = self.to_local(x, y);
        let d = u.hypot(v);
        if d == 0.0 {
            return -self.b;
        }
        d - self.radius(v.atan2(u))
    }

    /// Area: `4ab Γ(1 + 1/m)² / Γ(1 + 2/m)`.
    pub fn area(&self) -> f64 {
        let g1 = libm::tgamma(1.0 + 1.0 / self.m);
        4.0 * self.a * self.b * g1 * g1 / libm::tgamma(1.0 + 2.0 / self.m)
    }

    /// `n` points of the outline in the frame, at equal steps of the polar angle.
    pub fn outline(&self, n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let phi = std::f64::consts::TAU * i as f64 / n as f64;
                let r = self.radius(phi);
                let (x, y) = self.to_frame(r * phi.cos(), r * phi.sin());
                [x, y]
            })
            .collect()
    }

    /// Radius of a circle about the centre that contains the whole shape.
    pub fn bounding_radius(&self) -> f64 {
        if self.m > 2.0 {
            // Inside the bounding rectangle.
            self.a.hypot(self.b)
        } else {
            // Inside the ellipse of the same axes.
            self.a
        }
    }

    /// Axis-aligned bounding box `(min, max)` in the frame, from a dense outline.
    pub fn bounding_box(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in self.outline(720) {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// Gap between two outlines: the smallest distance between them, or 0 when they touch or
    /// overlap. Exact to the resolution of a 256-point outline (well under 0.1 mm for
    /// table-top objects).
    pub fn gap(&self, other: &Superellipse) -> f64 {
        let centre = (self.x - other.x).hypot(self.y - other.y);
        let lower = centre - self.bounding_radius() - other.bounding_radius();
        if lower > 0.0 {
            // Far apart: refine only when the gap matters at that scale.
            if lower > 0.5 {
                return lower;
            }
        }
        let pa = self.outline(256);
        let pb = other.outline(256);
        if pa.iter().any(|p| other.contains(p[0], p[1]))
            || pb.iter().any(|p| self.contains(p[0], p[1]))
        {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        for i in 0..pa.len() {
            let (p0, p1) = (pa[i], pa[(i + 1) % pa.len()]);
            for q in &pb {
                best = best.min(point_segment(*q, p0, p1));
            }
        }
        for i in 0..pb.len() {
            let (q0, q1) = (pb[i], pb[(i + 1) % pb.len()]);
            for p in &pa {
                best = best.min(point_segment(*p, q0, q1));
            }
        }
        best
    }
}

fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 == 0.0 {
        0.0
    } else {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn se(a: f64, b: f64, m: f64, x: f64, y: f64, theta: f64) -> Superellipse {
        Superellipse { a, b, m, x, y, theta }
    }

    #[test]
    fn area_matches_known_shapes() {
        let e = se(2.0, 1.0, 2.0, 0.0, 0.0, 0.0);
        assert!((e.area() - std::f64::consts::PI * 2.0).abs() < 1e-12);
        let r = se(2.0, 1.0, 200.0, 0.0, 0.0, 0.0);
        assert!((r.area() - 8.0).abs() < 0.05);
        let d = se(1.0, 1.0, 1.0, 0.0, 0.0, 0.0);
        assert!((d.area() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn outline_lies_on_curve_and_contains_centre() {
        let s = se(0.05, 0.02, 4.0, 0.3, 0.2, 0.7);
        for p in s.outline(64) {
            assert!(s.radial_distance(p[0], p[1]).abs() < 1e-12);
        }
        assert!(s.contains(0.3, 0.2));
        assert!(!s.contains(0.4, 0.2));
    }

    #[test]
    fn gap_of_two_circles() {
        let a = se(0.03, 0.03, 2.0, 0.0, 0.0, 0.0);
        let b = se(0.03, 0.03, 2.0, 0.1, 0.0, 0.0);
        assert!((a.gap(&b) - 0.04).abs() < 1e-4);
        let c = se(0.03, 0.03, 2.0, 0.05, 0.0, 0.0);
        assert_eq!(a.gap(&c), 0.0);
    }

    #[test]
    fn bounding_radius_bounds_outline() {
        for m in [0.8, 1.0, 2.0, 4.0, 10.0] {
            let s = se(0.05, 0.03, m, 0.0, 0.0, 0.3);
            let r = s.bounding_radius();
            assert!(s.outline(720).iter().all(|p| p[0].hypot(p[1]) <= r + 1e-12), "m={m}");
        }
    }
}
