//! A small concept knowledge built from explicit regions — axis-aligned ellipsoids around a
//! prototype in each domain's coordinates — for tests, benchmarks and examples, until (and
//! beside) the conceptual-spaces knowledge base.

use super::situation::{Anchoring, Concepts, MotionPoint};
use mimesis_core::scene::SceneObject;

/// One concept: a prototype and the half-widths of its region along each coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct EllipsoidRegion {
    /// The concept's name.
    pub name: String,
    /// `shape`, `color` or `action`.
    pub domain: String,
    /// The prototype's coordinates.
    pub prototype: Vec<f64>,
    /// Half-widths of the region, same units as the coordinates.
    pub radii: Vec<f64>,
}

/// Concepts as ellipsoidal regions. Coordinates: color = (hue °, saturation, value) with hue
/// circular; shape = (a/b, ln m, a in metres); action = the motion's net displacement
/// (dx, dy in metres), or its perception label when it has one.
#[derive(Debug, Clone, Default)]
pub struct EllipsoidConcepts {
    /// The regions.
    pub regions: Vec<EllipsoidRegion>,
}

impl EllipsoidConcepts {
    /// Adds a region.
    pub fn with(mut self, domain: &str, name: &str, prototype: &[f64], radii: &[f64]) -> Self {
        self.regions.push(EllipsoidRegion {
            name: name.into(),
            domain: domain.into(),
            prototype: prototype.to_vec(),
            radii: radii.to_vec(),
        });
        self
    }

    fn region(&self, domain: &str, name: &str) -> Option<&EllipsoidRegion> {
        self.regions.iter().find(|r| r.domain == domain && r.name == name)
    }

    /// The point's normalised distance from the prototype (1 on the region's border).
    fn distance(r: &EllipsoidRegion, p: &[f64], circular_first: bool) -> f64 {
        let mut d2 = 0.0;
        for (i, (x, c)) in p.iter().zip(&r.prototype).enumerate() {
            let mut d = x - c;
            if circular_first && i == 0 {
                d = (d + 180.0).rem_euclid(360.0) - 180.0;
            }
            let rad = r.radii.get(i).copied().unwrap_or(1.0).max(1e-12);
            d2 += (d / rad).powi(2);
        }
        d2.sqrt()
    }

    fn typicality(r: &EllipsoidRegion, p: &[f64], circular_first: bool) -> Option<f64> {
        let d = Self::distance(r, p, circular_first);
        (d < 1.0).then_some(1.0 - 0.9 * d)
    }

    /// An object's coordinates in a domain.
    pub fn coords(domain: &str, o: &SceneObject) -> Option<Vec<f64>> {
        Self::point(domain, o).map(|p| p.to_vec())
    }

    /// [`EllipsoidConcepts::coords`] without allocating.
    fn point(domain: &str, o: &SceneObject) -> Option<[f64; 3]> {
        match domain {
            "color" => Some([o.color.h, o.color.s, o.color.v]),
            "shape" => Some([o.shape.a / o.shape.b, o.shape.m.ln(), o.shape.a]),
            _ => None,
        }
    }
}

impl Concepts for EllipsoidConcepts {
    fn has(&self, domain: &str, name: &str) -> bool {
        self.region(domain, name).is_some()
    }

    fn membership(&self, domain: &str, name: &str, obj: &SceneObject) -> Option<f64> {
        let r = self.region(domain, name)?;
        Self::typicality(r, &Self::point(domain, obj)?, domain == "color")
    }

    fn graded(&self, domain: &str, name: &str, obj: &SceneObject) -> Option<f64> {
        // Outside the region: 0.1 at the border, falling as 0.1 / d with the normalised distance.
        let r = self.region(domain, name)?;
        let d = Self::distance(r, &Self::point(domain, obj)?, domain == "color");
        (d >= 1.0).then(|| 0.1 / d)
    }

    fn anchoring(&self, domain: &str, name: &str, obj: &SceneObject) -> Anchoring {
        let (Some(r), Some(p)) = (self.region(domain, name), Self::point(domain, obj)) else {
            return Anchoring::Outside(None);
        };
        let d = Self::distance(r, &p, domain == "color");
        if d < 1.0 {
            Anchoring::Member(1.0 - 0.9 * d)
        } else {
            Anchoring::Outside(Some(0.1 / d))
        }
    }

    fn motion_membership(&self, name: &str, m: &MotionPoint) -> Option<f64> {
        if let Some((label, t)) = &m.label {
            return (label == name).then_some(*t);
        }
        let r = self.region("action", name)?;
        let (first, last) = (m.samples.first()?, m.samples.last()?);
        Self::typicality(r, &[last[1] - first[1], last[2] - first[2]], false)
    }

    fn describe(&self, domain: &str, name: &str) -> Option<serde_json::Value> {
        let r = self.region(domain, name)?;
        Some(
            serde_json::json!({"prototype": r.prototype, "region": {"kind": "ellipsoid", "radii": r.radii}}),
        )
    }

    fn names(&self, domain: &str) -> Vec<String> {
        self.regions.iter().filter(|r| r.domain == domain).map(|r| r.name.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::situation::Anchoring;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    #[test]
    fn anchoring_answers_as_membership_then_graded() {
        let c = EllipsoidConcepts::default()
            .with("color", "red", &[0.0, 0.8, 0.8], &[25.0, 0.5, 0.5])
            .with("shape", "square", &[1.0, f64::ln(10.0), 0.03], &[0.4, 0.5, 0.03]);
        for (h, a) in [(5.0, 0.03), (40.0, 0.03), (350.0, 0.08), (180.0, 0.02)] {
            let o = SceneObject {
                id: "o1".into(),
                shape: Shape { a, b: a, m: 10.0 },
                pose: Pose { x: 0.3, y: 0.2, theta: 0.0 },
                color: Hsv { h, s: 0.8, v: 0.8 },
            };
            for (d, n) in [("color", "red"), ("shape", "square"), ("color", "blue")] {
                let want = match c.membership(d, n, &o) {
                    Some(t) => Anchoring::Member(t),
                    None => Anchoring::Outside(c.graded(d, n, &o)),
                };
                assert_eq!(c.anchoring(d, n, &o), want, "{d} {n} at hue {h}, a {a}");
            }
        }
    }
}
