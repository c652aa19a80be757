//! The world's vocabulary: the colour and shape classes objects are drawn from.
//!
//! This is the world's ground truth about what an object *is*: the world samples an object's
//! HSV colour and superellipse shape from one colour class and one shape class, and reports
//! the class names to tests and to the training of the default concepts. Perception never
//! reads it. Two extra colour classes ([`UNTRAINED_COLORS`]) are never used for training, so
//! tests can check that objects of a colour never seen come out "unknown".
//!
//! Every class keeps clear of the table (low saturation, mid value) and of skin
//! (hue 0–30°, saturation 0.25–0.65), so that segmentation has a fair chance.

use rand::Rng;

use crate::scene::{Hsv, Shape};

/// A colour class: ranges of hue (degrees; `lo > hi` wraps through 0), saturation and value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorClass {
    /// Name, also the concept's name (`red`, …).
    pub name: &'static str,
    /// Hue range in degrees; `None` for achromatic classes (any hue).
    pub hue: Option<(f64, f64)>,
    /// Saturation range.
    pub s: (f64, f64),
    /// Value range.
    pub v: (f64, f64),
}

/// The trained colour classes.
pub const COLORS: &[ColorClass] = &[
    ColorClass { name: "red", hue: Some((352.0, 6.0)), s: (0.75, 0.95), v: (0.70, 0.95) },
    ColorClass { name: "orange", hue: Some((22.0, 32.0)), s: (0.85, 1.0), v: (0.85, 1.0) },
    ColorClass { name: "yellow", hue: Some((50.0, 60.0)), s: (0.75, 0.95), v: (0.85, 1.0) },
    ColorClass { name: "green", hue: Some((110.0, 135.0)), s: (0.60, 0.90), v: (0.50, 0.80) },
    ColorClass { name: "blue", hue: Some((210.0, 230.0)), s: (0.70, 0.95), v: (0.60, 0.90) },
    ColorClass { name: "purple", hue: Some((275.0, 295.0)), s: (0.50, 0.80), v: (0.50, 0.80) },
    ColorClass { name: "white", hue: None, s: (0.0, 0.08), v: (0.90, 1.0) },
    ColorClass { name: "black", hue: None, s: (0.0, 0.15), v: (0.08, 0.18) },
];

/// Colour classes never used for training: objects of these colours must come out unknown.
pub const UNTRAINED_COLORS: &[ColorClass] = &[
    ColorClass { name: "cyan", hue: Some((178.0, 190.0)), s: (0.70, 0.90), v: (0.70, 0.90) },
    ColorClass { name: "magenta", hue: Some((315.0, 328.0)), s: (0.70, 0.90), v: (0.70, 0.90) },
];

/// A shape class: ranges of the minor semi-axis `b` (metres), the aspect ratio `a/b` and the
/// exponent `m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeClass {
    /// Name, also the concept's name (`square`, …).
    pub name: &'static str,
    /// Minor semi-axis range, metres.
    pub b: (f64, f64),
    /// Aspect ratio `a/b` range (1 for round or square classes).
    pub aspect: (f64, f64),
    /// Exponent range.
    pub m: (f64, f64),
}

/// The shape classes. Sponge-like objects are `square` and `rectangle`.
pub const SHAPES: &[ShapeClass] = &[
    ShapeClass { name: "circle", b: (0.025, 0.042), aspect: (1.0, 1.0), m: (2.0, 2.0) },
    ShapeClass { name: "ellipse", b: (0.020, 0.032), aspect: (1.5, 2.0), m: (2.0, 2.0) },
    ShapeClass { name: "square", b: (0.025, 0.038), aspect: (1.0, 1.0), m: (4.5, 8.0) },
    ShapeClass { name: "rectangle", b: (0.020, 0.030), aspect: (1.5, 2.2), m: (4.5, 8.0) },
    ShapeClass { name: "diamond", b: (0.028, 0.040), aspect: (1.0, 1.0), m: (1.0, 1.4) },
];

fn uniform(rng: &mut impl Rng, (lo, hi): (f64, f64)) -> f64 {
    if hi > lo {
        rng.gen_range(lo..=hi)
    } else {
        lo
    }
}

impl ColorClass {
    /// Samples a colour of this class.
    pub fn sample(&self, rng: &mut impl Rng) -> Hsv {
        let h = match self.hue {
            None => rng.gen_range(0.0..360.0),
            Some((lo, hi)) if lo > hi => (rng.gen_range(lo..hi + 360.0)) % 360.0,
            Some(r) => uniform(rng, r),
        };
        Hsv { h, s: uniform(rng, self.s), v: uniform(rng, self.v) }
    }

    /// Whether a colour lies inside this class's ranges.
    pub fn contains(&self, c: Hsv) -> bool {
        let hue_ok = match self.hue {
            None => true,
            Some((lo, hi)) if lo > hi => c.h >= lo || c.h <= hi,
            Some((lo, hi)) => (lo..=hi).contains(&c.h),
        };
        hue_ok && (self.s.0..=self.s.1).contains(&c.s) && (self.v.0..=self.v.1).contains(&c.v)
    }
}

impl ShapeClass {
    /// Samples a shape of this class.
    pub fn sample(&self, rng: &mut impl Rng) -> Shape {
        let b = uniform(rng, self.b);
        Shape { a: b * uniform(rng, self.aspect), b, m: uniform(rng, self.m) }
    }

    /// Whether a shape lies inside this class's ranges (with a 1e-9 tolerance).
    pub fn contains(&self, s: Shape) -> bool {
        let within = |v: f64, (lo, hi): (f64, f64)| v >= lo - 1e-9 && v <= hi + 1e-9;
        within(s.b, self.b) && within(s.a / s.b, self.aspect) && within(s.m, self.m)
    }
}

/// The trained colour class of this name.
pub fn color(name: &str) -> Option<&'static ColorClass> {
    COLORS.iter().chain(UNTRAINED_COLORS).find(|c| c.name == name)
}

/// The shape class of this name.
pub fn shape(name: &str) -> Option<&'static ShapeClass> {
    SHAPES.iter().find(|c| c.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn samples_fall_in_their_class_and_no_other() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for c in COLORS.iter().chain(UNTRAINED_COLORS) {
            for _ in 0..200 {
                let x = c.sample(&mut rng);
                assert!(c.contains(x), "{} {x:?}", c.name);
                let others = COLORS.iter().chain(UNTRAINED_COLORS).filter(|o| o.contains(x));
                assert_eq!(others.count(), 1, "{} {x:?}", c.name);
            }
        }
        for s in SHAPES {
            for _ in 0..200 {
                let x = s.sample(&mut rng);
                assert!(x.a >= x.b && s.contains(x), "{} {x:?}", s.name);
                assert_eq!(SHAPES.iter().filter(|o| o.contains(x)).count(), 1, "{} {x:?}", s.name);
            }
        }
    }
}
