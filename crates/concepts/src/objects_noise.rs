//! A model of perception's measurement noise on objects, used to make training and held-out
//! samples from the world's class distributions look like perceived objects.

use rand::Rng;

use mimesis_core::scene::{Hsv, Shape};

/// Uniform measurement errors of the given half-widths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionNoise {
    /// Hue error, degrees (± this).
    pub hue_deg: f64,
    /// Saturation and value error (± this, then clamped to [0, 1]).
    pub sv: f64,
    /// Relative error of each semi-axis (± this fraction).
    pub axis_rel: f64,
    /// Relative error of the exponent (± this fraction).
    pub m_rel: f64,
}

impl Default for PerceptionNoise {
    /// Comparable to perception on rendered frames: hue ±3°, s/v ±0.03, a/b ±3 %, m ±10 %.
    fn default() -> Self {
        PerceptionNoise { hue_deg: 3.0, sv: 0.03, axis_rel: 0.03, m_rel: 0.10 }
    }
}

impl PerceptionNoise {
    /// No noise.
    pub fn none() -> Self {
        PerceptionNoise { hue_deg: 0.0, sv: 0.0, axis_rel: 0.0, m_rel: 0.0 }
    }

    fn u(rng: &mut impl Rng, half: f64) -> f64 {
        if half > 0.0 {
            rng.gen_range(-half..=half)
        } else {
            0.0
        }
    }

    /// A colour as perception might measure it.
    pub fn color(&self, c: Hsv, rng: &mut impl Rng) -> Hsv {
        Hsv {
            h: (c.h + Self::u(rng, self.hue_deg)).rem_euclid(360.0) % 360.0,
            s: (c.s + Self::u(rng, self.sv)).clamp(0.0, 1.0),
            v: (c.v + Self::u(rng, self.sv)).clamp(0.0, 1.0),
        }
    }

    /// A shape as perception might measure it (semi-axes re-ordered so that a ≥ b).
    pub fn shape(&self, s: Shape, rng: &mut impl Rng) -> Shape {
        let a = s.a * (1.0 + Self::u(rng, self.axis_rel));
        let b = s.b * (1.0 + Self::u(rng, self.axis_rel));
        let m = s.m * (1.0 + Self::u(rng, self.m_rel));
        Shape { a: a.max(b), b: a.min(b), m }
    }
}
