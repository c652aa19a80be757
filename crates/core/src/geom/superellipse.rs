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

/// `max(a, b) / min(a, b)` below which a superellipse's semi-axes count as equal for its
/// symmetry ([`Superellipse::symmetry_period`]): wide enough for perception's fits of a square
/// or a circle (a few per cent per axis), far below the catalogue's elongated classes
/// (aspect ≥ 1.5).
pub const EQUAL_AXES_RATIO: f64 = 1.15;

/// `|m − 2|` below which a superellipse with equal semi-axes counts as a circle
/// ([`Superellipse::symmetry_period`]): wide enough for perception's fits of a circle, far
/// from the catalogue's squares (m ≥ 4.5) and diamonds (m ≤ 1.4).
pub const CIRCLE_M_TOLERANCE: f64 = 0.3;

impl Superellipse {
    /// The period of the shape's rotational symmetry, radians: the smallest turn about its
    /// centre that maps the outline onto itself, so that orientations `θ` and `θ + period`
    /// are the same placement (compare them with [`super::angle_diff_mod`]).
    ///
    /// * `Some(π)` when the semi-axes differ, whatever `m` (ellipses, rectangles, elongated
    ///   diamonds: symmetric about both axes);
    /// * `Some(π/2)` when they are equal and `m ≠ 2` (squares, `m > 2`; diamonds, `m < 2`,
    ///   `m = 1` being the square turned by π/4);
    /// * `None` for a circle (equal semi-axes, `m = 2`): every turn, no orientation.
    ///
    /// "Equal" within [`EQUAL_AXES_RATIO`] and [`CIRCLE_M_TOLERANCE`], so that a perceived
    /// square or circle has the symmetry of the one it was fitted to; the world's exact
    /// shapes fall on the same side of both.
    pub fn symmetry_period(&self) -> Option<f64> {
        let (long, short) = (self.a.max(self.b), self.a.min(self.b));
        if long >= EQUAL_AXES_RATIO * short {
            Some(std::f64::consts::PI)
        } else if (self.m - 2.0).abs() < CIRCLE_M_TOLERANCE {
            None
        } else {
            Some(std::f64::consts::FRAC_PI_2)
        }
    }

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
        // `radius` and `to_frame` inlined, each angle's sine and cosine computed once: the
        // same arithmetic, so the same points.
        let (st, ct) = self.theta.sin_cos();
        (0..n)
            .map(|i| {
                let phi = std::f64::consts::TAU * i as f64 / n as f64;
                let (s, c) = phi.sin_cos();
                let t = (c / self.a).abs().powf(self.m) + (s / self.b).abs().powf(self.m);
                let r = t.powf(-1.0 / self.m);
                let (u, v) = (r * c, r * s);
                [self.x + ct * u - st * v, self.y + st * u + ct * v]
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
                best = best.min(super::point_segment_distance(*q, p0, p1));
            }
        }
        for i in 0..pb.len() {
            let (q0, q1) = (pb[i], pb[(i + 1) % pb.len()]);
            for p in &pa {
                best = best.min(super::point_segment_distance(*p, q0, q1));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn outline_is_the_radius_placed_in_the_frame() {
        let se = Superellipse { x: 0.4, y: 0.3, a: 0.05, b: 0.02, m: 3.5, theta: 0.7 };
        for (i, p) in se.outline(64).iter().enumerate() {
            let phi = std::f64::consts::TAU * i as f64 / 64.0;
            let r = se.radius(phi);
            let (x, y) = se.to_frame(r * phi.cos(), r * phi.sin());
            assert_eq!(*p, [x, y], "vertex {i}");
        }
    }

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

    /// For exact shapes the period is a symmetry of the outline (the same radius in every
    /// direction once turned by it) and a half turn's period has no quarter-turn symmetry;
    /// fitted shapes, a little off, take the period of the shape they were fitted to.
    #[test]
    fn symmetry_period_turns_the_outline_onto_itself() {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        let exact = [
            (0.04, 0.04, 2.0, None),              // circle
            (0.04, 0.04, 6.0, Some(FRAC_PI_2)),   // square
            (0.035, 0.035, 1.0, Some(FRAC_PI_2)), // diamond
            (0.035, 0.035, 1.4, Some(FRAC_PI_2)), // rounded diamond
            (0.05, 0.03, 2.0, Some(PI)),          // ellipse
            (0.05, 0.03, 6.0, Some(PI)),          // rectangle
            (0.03, 0.05, 6.0, Some(PI)),          // b > a: the same rectangle turned
            (0.05, 0.03, 1.0, Some(PI)),          // elongated diamond
        ];
        for (a, b, m, want) in exact {
            let s = se(a, b, m, 0.0, 0.0, 0.0);
            assert_eq!(s.symmetry_period(), want, "a={a} b={b} m={m}");
            let same = |turn: f64| {
                (0..90).all(|i| {
                    let phi = TAU * i as f64 / 90.0;
                    (s.radius(phi) - s.radius(phi - turn)).abs() < 1e-12
                })
            };
            match want {
                Some(p) if p > FRAC_PI_2 => assert!(same(p) && !same(FRAC_PI_2), "a={a} b={b}"),
                Some(p) => assert!(same(p), "a={a} b={b} m={m}"),
                None => assert!(same(0.3) && same(1.1)),
            }
        }
        let fitted = [
            (0.04, 0.04, 2.2, None),              // a circle
            (0.0405, 0.04, 1.85, None),           // a circle
            (0.041, 0.04, 6.0, Some(FRAC_PI_2)),  // a square
            (0.035, 0.036, 1.3, Some(FRAC_PI_2)), // a diamond
            (0.045, 0.03, 2.1, Some(PI)),         // an ellipse
        ];
        for (a, b, m, want) in fitted {
            assert_eq!(se(a, b, m, 0.0, 0.0, 0.0).symmetry_period(), want, "a={a} b={b} m={m}");
        }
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
