//! The Perceptual Space (paper eq. 4): `PS = [a, b, m, h, s, v]` of each object, and the
//! `shape` and `color` domains whose regions mean `square`, `red`, ….
//!
//! Quality dimensions:
//! * **shape** = `[ln(a/b), ln m]` with `a ≥ b` (the larger semi-axis over the smaller): the
//!   aspect ratio and the exponent, so a shape concept is independent of the object's size
//!   (a, b scale together) and of its orientation and position (not in the point at all). Logs
//!   make the multiplicative spread of aspect and m (and of their measurement errors) uniform.
//! * **color** = `[s·cos h, s·sin h, v]`: hue as an angle on a circle whose radius is the
//!   saturation (the HSV cylinder unrolled into Euclidean coordinates). The metric then wraps
//!   at 360° with no special case (359° and 1° are neighbours), hue stops mattering as
//!   saturation goes to 0 (white, black and greys have an arbitrary hue), and a region of hues
//!   across 0° (red) is an ordinary convex set. A wrapped hue coordinate would make "convex"
//!   ill-defined at the wrap and keep greys of different hues far apart.

use serde::{Deserialize, Serialize};

use super::{ConceptError, ConceptSet, Domain, Judgement, COLOR, SHAPE};
use mimesis_core::scene::{Hsv, Pose, SceneObject, Shape};

/// A point of the Perceptual Space: one object at one key-frame (paper eq. 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptualPoint {
    /// Stable identifier (`ps<N>` from perception, the scene's id otherwise).
    pub id: String,
    /// Major semi-axis, metres.
    pub a: f64,
    /// Minor semi-axis, metres.
    pub b: f64,
    /// Superellipse exponent.
    pub m: f64,
    /// Hue, degrees in `[0, 360)`.
    pub h: f64,
    /// Saturation in `[0, 1]`.
    pub s: f64,
    /// Value in `[0, 1]`.
    pub v: f64,
    /// Where the object was, table frame (metres, radians).
    pub pose: Pose,
    /// The key-frame at which it was recorded, if known.
    pub keyframe: Option<usize>,
}

impl PerceptualPoint {
    /// The point of a scene object, recorded at `keyframe`.
    pub fn from_object(o: &SceneObject, keyframe: Option<usize>) -> PerceptualPoint {
        PerceptualPoint {
            id: o.id.clone(),
            a: o.shape.a,
            b: o.shape.b,
            m: o.shape.m,
            h: o.color.h,
            s: o.color.s,
            v: o.color.v,
            pose: o.pose,
            keyframe,
        }
    }

    /// `[a, b, m, h, s, v]`.
    pub fn ps(&self) -> [f64; 6] {
        [self.a, self.b, self.m, self.h, self.s, self.v]
    }

    /// Coordinates in the shape domain.
    pub fn shape_coords(&self) -> Vec<f64> {
        shape_coords(&Shape { a: self.a, b: self.b, m: self.m })
    }

    /// Coordinates in the colour domain.
    pub fn color_coords(&self) -> Vec<f64> {
        color_coords(&Hsv { h: self.h, s: self.s, v: self.v })
    }
}

/// Shape-domain coordinates `[ln(max/min of a, b), ln m]` (dimensionless).
pub fn shape_coords(s: &Shape) -> Vec<f64> {
    let (hi, lo) = if s.a >= s.b { (s.a, s.b) } else { (s.b, s.a) };
    vec![(hi / lo).ln(), s.m.ln()]
}

/// Colour-domain coordinates `[s·cos h, s·sin h, v]` (h in degrees).
pub fn color_coords(c: &Hsv) -> Vec<f64> {
    let h = c.h.to_radians();
    vec![c.s * h.cos(), c.s * h.sin(), c.v]
}

/// The shape domain (`log_aspect`, `log_m`, equal weights; similarity sensitivity 5 per unit
/// of log).
pub fn shape_domain() -> Domain {
    Domain::new(SHAPE, &["log_aspect", "log_m"], 5.0)
}

/// The colour domain (`chroma_x`, `chroma_y`, `value`, equal weights; similarity sensitivity
/// 10 per unit).
pub fn color_domain() -> Domain {
    Domain::new(COLOR, &["chroma_x", "chroma_y", "value"], 10.0)
}

/// How an object falls in the colour and shape domains.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectJudgement {
    /// The colour concept.
    pub color: Judgement,
    /// The shape concept.
    pub shape: Judgement,
}

/// The Perceptual Space's concepts: colour and shape, as stored in `kb/concepts/`.
///
/// An object is a point `[a, b, m, h, s, v]` (semi-axes in metres, squareness, HSV with hue
/// in degrees); each domain's concepts are convex regions with a prototype, and an object
/// outside every region is `unknown`.
///
/// ```
/// use mimesis_concepts::PerceptualSpace;
/// use mimesis_core::scene::{Hsv, Pose, SceneObject, Shape};
///
/// let ps = PerceptualSpace::load("../../kb".as_ref())?;
/// let sponge = SceneObject {
///     id: "o1".into(),
///     shape: Shape { a: 0.04, b: 0.025, m: 4.0 },
///     pose: Pose { x: 0.5, y: 0.6, theta: 0.3 },
///     color: Hsv { h: 2.0, s: 0.85, v: 0.8 },
/// };
/// let j = ps.classify(&sponge);
/// assert_eq!(j.color.concept.as_deref(), Some("red"));
/// assert!(j.color.typicality > 0.0 && j.color.typicality <= 1.0);
/// # Ok::<(), mimesis_concepts::ConceptError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PerceptualSpace {
    /// The `color` domain's concepts.
    pub color: ConceptSet,
    /// The `shape` domain's concepts.
    pub shape: ConceptSet,
}

impl PerceptualSpace {
    /// The concepts of a domain by name (`color` or `shape`).
    pub fn domain(&self, name: &str) -> Result<&ConceptSet, ConceptError> {
        match name {
            COLOR => Ok(&self.color),
            SHAPE => Ok(&self.shape),
            _ => Err(ConceptError::UnknownDomain(name.to_string())),
        }
    }

    /// A point's coordinates in a domain (`color` or `shape`).
    pub fn coords(domain: &str, p: &PerceptualPoint) -> Result<Vec<f64>, ConceptError> {
        match domain {
            COLOR => Ok(p.color_coords()),
            SHAPE => Ok(p.shape_coords()),
            _ => Err(ConceptError::UnknownDomain(domain.to_string())),
        }
    }

    /// Classifies an object in both domains.
    pub fn classify(&self, o: &SceneObject) -> ObjectJudgement {
        ObjectJudgement {
            color: self
                .color
                .classify(&color_coords(&o.color))
                .expect("colour points have 3 coordinates"),
            shape: self
                .shape
                .classify(&shape_coords(&o.shape))
                .expect("shape points have 2 coordinates"),
        }
    }

    /// Classifies a Perceptual Space point in both domains.
    pub fn classify_point(&self, p: &PerceptualPoint) -> ObjectJudgement {
        ObjectJudgement {
            color: self
                .color
                .classify(&p.color_coords())
                .expect("colour points have 3 coordinates"),
            shape: self.shape.classify(&p.shape_coords()).expect("shape points have 2 coordinates"),
        }
    }

    /// Path of a domain's file under a kb directory: `KB/concepts/<domain>.json`.
    pub fn file(kb: &std::path::Path, domain: &str) -> std::path::PathBuf {
        kb.join("concepts").join(format!("{domain}.json"))
    }

    /// Reads `KB/concepts/color.json` and `KB/concepts/shape.json`.
    pub fn load(kb: &std::path::Path) -> Result<PerceptualSpace, ConceptError> {
        let color = ConceptSet::load(&Self::file(kb, COLOR))?;
        let shape = ConceptSet::load(&Self::file(kb, SHAPE))?;
        for (set, want) in [(&color, COLOR), (&shape, SHAPE)] {
            if set.domain.name != want {
                return Err(ConceptError::UnknownDomain(format!(
                    "{} (in {})",
                    set.domain.name,
                    Self::file(kb, want).display()
                )));
            }
        }
        Ok(PerceptualSpace { color, shape })
    }

    /// Writes both files atomically, holding the kb's write lock ([`mimesis_core::kb::lock`]),
    /// so a reader never sees one new and one old file from two writers.
    pub fn save(&self, kb: &std::path::Path) -> Result<(), ConceptError> {
        let _lock = mimesis_core::kb::lock(kb)?;
        self.color.save(&Self::file(kb, COLOR))?;
        self.shape.save(&Self::file(kb, SHAPE))
    }
}
