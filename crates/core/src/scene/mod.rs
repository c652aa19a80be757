//! The scene: objects on the table, as the scene JSON of docs/formats.md (a contract other
//! programs rely on).
//!
//! Units and frame: metres and radians in the table frame (origin at a table corner, x along
//! the long side, y across, θ from +x towards +y); hue in degrees `[0, 360)`, saturation and
//! value in `[0, 1]`.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::geom::Superellipse;
use crate::json::JsonError;

pub use crate::kb::SCHEMA_VERSION;

mod calibration;

pub use calibration::{Calibration, CalibrationError, CalibrationProblem};

/// Length of the table along x, in metres.
pub const TABLE_LENGTH: f64 = 1.2;
/// Width of the table along y, in metres.
pub const TABLE_WIDTH: f64 = 0.8;

fn default_version() -> u32 {
    SCHEMA_VERSION
}

/// Shape of an object: the superellipse `(x/a)^m + (y/b)^m = 1` in the object's own frame.
///
/// `a ≥ b > 0` are the semi-axes in metres, `m > 0` the exponent (2: ellipse, → ∞: rectangle,
/// < 2: pinched, 1: rhombus).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shape {
    /// Major semi-axis, metres, along the object's own x axis.
    pub a: f64,
    /// Minor semi-axis, metres.
    pub b: f64,
    /// Superellipse exponent (dimensionless).
    pub m: f64,
}

/// Pose of an object on the table: its centre and the direction of its major axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Centre, metres, table frame.
    pub x: f64,
    /// Centre, metres, table frame.
    pub y: f64,
    /// Direction of the major axis, radians from +x towards +y.
    pub theta: f64,
}

/// A colour in HSV.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hsv {
    /// Hue, degrees in `[0, 360)`.
    pub h: f64,
    /// Saturation in `[0, 1]`.
    pub s: f64,
    /// Value in `[0, 1]`.
    pub v: f64,
}

impl Hsv {
    /// The colour as RGB, each channel in `[0, 1]` (hue taken modulo 360°).
    pub fn to_rgb(&self) -> [f64; 3] {
        let c = self.v * self.s;
        let hp = (self.h / 60.0).rem_euclid(6.0);
        let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
        let (r, g, b) = match hp as u32 {
            0 => (c, x, 0.0),
            1 => (x, c, 0.0),
            2 => (0.0, c, x),
            3 => (0.0, x, c),
            4 => (x, 0.0, c),
            _ => (c, 0.0, x),
        };
        let m = self.v - c;
        [r + m, g + m, b + m]
    }

    /// The exact HSV of an RGB colour, each channel in `[0, 1]`: hue in degrees (0 for a
    /// grey), every component in its range ([`Hsv::clamped`]). The inverse of [`Hsv::to_rgb`].
    pub fn from_rgb([r, g, b]: [f64; 3]) -> Hsv {
        let max = r.max(g).max(b);
        let min = r.min(g).min(b);
        let d = max - min;
        let h = if d <= 1e-12 {
            0.0
        } else if max == r {
            60.0 * ((g - b) / d).rem_euclid(6.0)
        } else if max == g {
            60.0 * ((b - r) / d + 2.0)
        } else {
            60.0 * ((r - g) / d + 4.0)
        };
        // Clamped: the mean of a saturated region may round to just above 1.
        Hsv { h, s: if max > 0.0 { d / max } else { 0.0 }, v: max }.clamped()
    }

    /// The colour with its components in their ranges: hue wrapped into `[0, 360)`,
    /// saturation and value clamped to `[0, 1]` (a non-finite component becomes 0). What a
    /// producer writes, so that rounding (a mean of 255s is 1.0000000000000002 of 255; a hue
    /// of −1e-17° wraps to 360.0) never yields a file the readers refuse.
    pub fn clamped(self) -> Hsv {
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        let h = finite(self.h).rem_euclid(360.0);
        Hsv {
            // rem_euclid of a tiny negative hue rounds to 360.0 itself.
            h: if h >= 360.0 { 0.0 } else { h },
            s: finite(self.s).clamp(0.0, 1.0),
            v: finite(self.v).clamp(0.0, 1.0),
        }
    }
}

/// The largest distance from the table origin, and the largest semi-axis, a scene may give
/// (metres): beyond any lab, and far enough from overflow that planning and geometry stay
/// finite (a pose at 1e308 m made the trajectory planner overflow).
pub const MAX_EXTENT: f64 = 1e3;

/// The largest image coordinate a calibration may give, in pixels (far beyond any sensor; a
/// larger one is a unit mistake).
pub const MAX_IMAGE_COORD: f64 = 1e6;

/// The least extent (bounding-box diagonal) of a calibration's table points, in metres: less is
/// a unit mistake (millimetres given as metres the other way round, or a scaled file), not a
/// table.
pub const MIN_TABLE_SPREAD: f64 = 0.01;

/// How far a colour component read from a file may lie outside its range and still be
/// accepted (then clamped): floating-point rounding by another program, not a wrong value.
pub const COLOR_SLACK: f64 = 1e-9;

/// One object of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneObject {
    /// Identifier, unique in its scene (`o<N>` from the world, `ps<N>` from perception).
    pub id: String,
    /// Superellipse shape.
    pub shape: Shape,
    /// Pose on the table.
    pub pose: Pose,
    /// Mean colour.
    pub color: Hsv,
}

impl SceneObject {
    /// The object's outline as a placed superellipse.
    pub fn superellipse(&self) -> Superellipse {
        Superellipse {
            a: self.shape.a,
            b: self.shape.b,
            m: self.shape.m,
            x: self.pose.x,
            y: self.pose.y,
            theta: self.pose.theta,
        }
    }
}

/// A named rectangular zone of the table (an extension used by triggers and sorting tasks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Zone {
    /// Identifier, e.g. `inbox`.
    pub id: String,
    /// Centre, metres, table frame.
    pub x: f64,
    /// Centre, metres, table frame.
    pub y: f64,
    /// Extent along the zone's own x axis, metres.
    pub w: f64,
    /// Extent along the zone's own y axis, metres.
    pub h: f64,
    /// Orientation of the zone's x axis, radians.
    #[serde(default)]
    pub theta: f64,
}

impl Zone {
    /// Whether a table point (metres) lies inside the zone.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let (s, c) = self.theta.sin_cos();
        let (dx, dy) = (x - self.x, y - self.y);
        let u = c * dx + s * dy;
        let v = -s * dx + c * dy;
        u.abs() <= self.w / 2.0 && v.abs() <= self.h / 2.0
    }
}

/// A scene: the objects on the table (and optional zones).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Schema version; absent in input means 1.
    #[serde(default = "default_version")]
    pub version: u32,
    /// The objects, in no particular order.
    pub objects: Vec<SceneObject>,
    /// Named zones, if any.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<Zone>,
}

impl Default for Scene {
    fn default() -> Self {
        Scene { version: SCHEMA_VERSION, objects: Vec::new(), zones: Vec::new() }
    }
}

/// What is wrong with a scene, naming the file, field and value at fault.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The text is not a scene document.
    #[error(transparent)]
    Parse(#[from] JsonError),
    /// The document's version is not one this program reads.
    #[error("{path}: unsupported version {found} (this program reads version {SCHEMA_VERSION})")]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        found: u32,
    },
    /// A field holds a value out of its range.
    #[error("{path}: {field} = {value}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field, e.g. `objects[2].shape.a`.
        field: String,
        /// The offending value, as text.
        value: String,
        /// The rule it breaks.
        reason: SceneProblem,
    },
}

/// The rule a scene's field breaks ([`SceneError::Invalid`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneProblem {
    /// NaN or infinite.
    #[error("must be a finite number")]
    NotFinite,
    /// A position or size beyond [`MAX_EXTENT`].
    #[error("must be within ±1000 m (MAX_EXTENT)")]
    BeyondExtent,
    /// A superellipse's semi-axis `b` that is not positive.
    #[error("semi-axis b must be > 0")]
    SemiAxisNotPositive,
    /// Semi-axis `a` below `b` (the major axis is `a`).
    #[error("semi-axis a must be >= b")]
    MajorBelowMinor,
    /// A superellipse exponent that is not positive.
    #[error("exponent m must be > 0")]
    ExponentNotPositive,
    /// A hue outside [0, 360) degrees.
    #[error("hue must be in [0, 360) degrees")]
    Hue,
    /// A saturation outside [0, 1].
    #[error("saturation must be in [0, 1]")]
    Saturation,
    /// A value (brightness) outside [0, 1].
    #[error("value must be in [0, 1]")]
    Brightness,
    /// A zone's width or height that is not positive.
    #[error("zone sides must be > 0")]
    ZoneSide,
    /// An id the rule language cannot write.
    #[error("not an {} id: {problem}", if *zone { "zone" } else { "object" })]
    Id {
        /// Whether it is a zone's id (else an object's).
        zone: bool,
        /// What is wrong with it.
        problem: crate::name::NameProblem,
    },
    /// An id another object (or zone) of the scene has.
    #[error("ids must be unique in a scene{}", if *zone { " (objects and zones)" } else { "" })]
    DuplicateId {
        /// Whether it is a zone's id (else an object's).
        zone: bool,
    },
    /// An object not wholly on the table ([`Strictness::Physical`]).
    #[error("object {object} is not wholly on the {TABLE_LENGTH} m x {TABLE_WIDTH} m table")]
    OffTable {
        /// The object.
        object: String,
    },
    /// Two objects overlapping ([`Strictness::Physical`]).
    #[error("object {object} overlaps object {other}")]
    Overlap {
        /// The object.
        object: String,
        /// The one it overlaps (listed before it).
        other: String,
    },
}

/// How strictly [`Scene::validate`] checks a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strictness {
    /// Ranges of every field and unique ids (any scene, e.g. perceived from a photo).
    Fields,
    /// Also: every object inside the table, no two objects overlapping (a physical scene, as
    /// the world generates and the arm can act in).
    Physical,
}

impl Scene {
    /// Parses a scene from JSON text; `path` only names the source in errors.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Scene, SceneError> {
        let scene: Scene = crate::json::from_str(text, path)?;
        if scene.version != SCHEMA_VERSION {
            return Err(SceneError::Version { path: path.to_path_buf(), found: scene.version });
        }
        scene.validate(path, Strictness::Fields)?;
        let mut scene = scene;
        scene.clamp_colors();
        Ok(scene)
    }

    /// Clamps every object's colour into its ranges ([`Hsv::clamped`]): after validation,
    /// so the rounding slack validation accepts never reaches the rest of the program.
    pub fn clamp_colors(&mut self) {
        for o in &mut self.objects {
            o.color = o.color.clamped();
        }
    }

    /// Reads and validates (field ranges) a scene JSON file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SceneError::Io { path: path.to_path_buf(), source })?;
        Self::from_json_str(&text, path)
    }

    /// The scene as pretty JSON.
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("a scene always serialises")
    }

    /// Writes the scene as JSON atomically (temp file + rename).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        crate::kb::write_atomic(path, self.to_json_pretty().as_bytes())
    }

    /// The object with this id.
    pub fn object(&self, id: &str) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.id == id)
    }

    /// Checks every field's range and the ids; with [`Strictness::Physical`] also that every
    /// object lies on the table and no two overlap. `path` names the source in errors.
    pub fn validate(&self, path: &Path, strictness: Strictness) -> Result<(), SceneError> {
        let bad = |field: String, value: f64, reason: SceneProblem| SceneError::Invalid {
            path: path.to_path_buf(),
            field,
            value: crate::number::Readable(value).to_string(),
            reason,
        };
        for (i, o) in self.objects.iter().enumerate() {
            let f = |name: &str| format!("objects[{i}].{name}");
            if let Err(problem) = crate::name::check_name(&o.id) {
                return Err(SceneError::Invalid {
                    path: path.to_path_buf(),
                    field: f("id"),
                    value: format!("{:?}", o.id),
                    reason: SceneProblem::Id { zone: false, problem },
                });
            }
            if self.objects[..i].iter().any(|p| p.id == o.id) {
                return Err(SceneError::Invalid {
                    path: path.to_path_buf(),
                    field: f("id"),
                    value: format!("{:?}", o.id),
                    reason: SceneProblem::DuplicateId { zone: false },
                });
            }
            let s = o.shape;
            for (name, v) in [
                ("shape.a", s.a),
                ("shape.b", s.b),
                ("shape.m", s.m),
                ("pose.x", o.pose.x),
                ("pose.y", o.pose.y),
                ("pose.theta", o.pose.theta),
                ("color.h", o.color.h),
                ("color.s", o.color.s),
                ("color.v", o.color.v),
            ] {
                if !v.is_finite() {
                    return Err(bad(f(name), v, SceneProblem::NotFinite));
                }
            }
            for (name, v) in
                [("pose.x", o.pose.x), ("pose.y", o.pose.y), ("shape.a", s.a), ("shape.b", s.b)]
            {
                if v.abs() > MAX_EXTENT {
                    return Err(bad(f(name), v, SceneProblem::BeyondExtent));
                }
            }
            if s.b <= 0.0 {
                return Err(bad(f("shape.b"), s.b, SceneProblem::SemiAxisNotPositive));
            }
            if s.a < s.b {
                return Err(bad(f("shape.a"), s.a, SceneProblem::MajorBelowMinor));
            }
            if s.m <= 0.0 {
                return Err(bad(f("shape.m"), s.m, SceneProblem::ExponentNotPositive));
            }
            // Rounding slack (COLOR_SLACK) is accepted; readers clamp it away (clamp_colors).
            if !(-COLOR_SLACK..360.0 + COLOR_SLACK).contains(&o.color.h) {
                return Err(bad(f("color.h"), o.color.h, SceneProblem::Hue));
            }
            if !(-COLOR_SLACK..=1.0 + COLOR_SLACK).contains(&o.color.s) {
                return Err(bad(f("color.s"), o.color.s, SceneProblem::Saturation));
            }
            if !(-COLOR_SLACK..=1.0 + COLOR_SLACK).contains(&o.color.v) {
                return Err(bad(f("color.v"), o.color.v, SceneProblem::Brightness));
            }
        }
        for (i, z) in self.zones.iter().enumerate() {
            let id_error = |reason: SceneProblem| SceneError::Invalid {
                path: path.to_path_buf(),
                field: format!("zones[{i}].id"),
                value: format!("{:?}", z.id),
                reason,
            };
            if let Err(problem) = crate::name::check_name(&z.id) {
                return Err(id_error(SceneProblem::Id { zone: true, problem }));
            }
            if self.objects.iter().any(|o| o.id == z.id)
                || self.zones[..i].iter().any(|p| p.id == z.id)
            {
                return Err(id_error(SceneProblem::DuplicateId { zone: true }));
            }
            for (name, v) in [("x", z.x), ("y", z.y), ("w", z.w), ("h", z.h), ("theta", z.theta)] {
                if !v.is_finite() {
                    return Err(bad(format!("zones[{i}].{name}"), v, SceneProblem::NotFinite));
                }
            }
            for (name, v) in [("x", z.x), ("y", z.y), ("w", z.w), ("h", z.h)] {
                if v.abs() > MAX_EXTENT {
                    return Err(bad(format!("zones[{i}].{name}"), v, SceneProblem::BeyondExtent));
                }
            }
            for (name, v) in [("w", z.w), ("h", z.h)] {
                if v <= 0.0 {
                    return Err(bad(format!("zones[{i}].{name}"), v, SceneProblem::ZoneSide));
                }
            }
        }
        if strictness == Strictness::Physical {
            for (i, o) in self.objects.iter().enumerate() {
                let (lo, hi) = o.superellipse().bounding_box();
                if lo[0] < 0.0 || lo[1] < 0.0 || hi[0] > TABLE_LENGTH || hi[1] > TABLE_WIDTH {
                    return Err(SceneError::Invalid {
                        path: path.to_path_buf(),
                        field: format!("objects[{i}].pose"),
                        value: format!("({:.3}, {:.3})", o.pose.x, o.pose.y),
                        reason: SceneProblem::OffTable { object: o.id.clone() },
                    });
                }
            }
            for (i, o) in self.objects.iter().enumerate() {
                for p in &self.objects[..i] {
                    if o.superellipse().gap(&p.superellipse()) <= 0.0 {
                        return Err(SceneError::Invalid {
                            path: path.to_path_buf(),
                            field: format!("objects[{i}]"),
                            value: format!("{:?}", o.id),
                            reason: SceneProblem::Overlap {
                                object: o.id.clone(),
                                other: p.id.clone(),
                            },
                        });
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_physical_positions_are_refused_naming_the_field() {
        for (x, y, field) in [(1e308, 0.2, "objects[0].pose.x"), (0.3, -1e308, "objects[0].pose.y")]
        {
            let mut s = sample();
            s.objects[0].pose.x = x;
            s.objects[0].pose.y = y;
            let e = s.validate(Path::new("x"), Strictness::Fields).unwrap_err();
            assert!(e.to_string().contains(field), "{e}");
            assert!(
                matches!(e, SceneError::Invalid { reason: SceneProblem::BeyondExtent, .. }),
                "{e:?}"
            );
        }
        let mut s = sample();
        s.objects[0].pose.x = 999.0;
        s.validate(Path::new("x"), Strictness::Fields).unwrap();
    }

    #[test]
    fn ids_the_rules_cannot_write_are_refused_naming_the_field() {
        for (id, hint) in [("my cup", "' '"), ("tasse_café", "'é'"), ("42", "'4'"), ("", "empty")]
        {
            let mut s = sample();
            s.objects[0].id = id.into();
            let e = s.validate(Path::new("x"), Strictness::Fields).unwrap_err().to_string();
            assert!(e.contains("objects[0].id") && e.contains(hint), "{id:?}: {e}");
        }
        let mut s = sample();
        s.zones.push(Zone { id: "o1".into(), x: 0.5, y: 0.5, w: 0.1, h: 0.1, theta: 0.0 });
        let e = s.validate(Path::new("x"), Strictness::Fields).unwrap_err().to_string();
        assert!(e.contains("zones[0].id") && e.contains("unique"), "{e}");
        assert!(matches!(
            s.validate(Path::new("x"), Strictness::Fields),
            Err(SceneError::Invalid { reason: SceneProblem::DuplicateId { zone: true }, .. })
        ));
        s.zones[0].id = "bin one".into();
        let e = s.validate(Path::new("x"), Strictness::Fields).unwrap_err().to_string();
        assert!(e.contains("zones[0].id"), "{e}");
        s.zones[0].id = "bin".into();
        s.validate(Path::new("x"), Strictness::Fields).unwrap();
    }

    #[test]
    fn calibrations_in_the_wrong_units_are_refused() {
        let good = Calibration {
            version: 1,
            image_points: vec![[10.0, 10.0], [600.0, 12.0], [590.0, 400.0], [20.0, 410.0]],
            table_points: vec![[0.0, 0.0], [1.2, 0.0], [1.2, 0.8], [0.0, 0.8]],
            image_size: [640, 480],
            zones: vec![],
        };
        good.check().unwrap();
        let mut tiny = good.clone();
        tiny.table_points.iter_mut().flatten().for_each(|v| *v *= 1e-9);
        assert!(matches!(tiny.check(), Err(CalibrationProblem::TableSpan { span }) if span < 1e-8));
        let mut huge = good.clone();
        huge.table_points[2] = [1e308, 0.8];
        assert!(huge.check().unwrap_err().to_string().contains("table_points[2]"));
        assert!(matches!(huge.check(), Err(CalibrationProblem::TablePointFar { index: 2, .. })));
        let mut far = good.clone();
        far.image_points[1] = [1e9, 0.0];
        assert!(far.check().unwrap_err().to_string().contains("image_points[1]"));
    }

    #[test]
    fn colours_with_rounding_slack_are_read_and_clamped() {
        let mut s = sample();
        s.objects[0].color = Hsv { h: 360.0, s: -1e-17, v: 1.0000000000000002 };
        let read = Scene::from_json_str(&s.to_json_pretty(), Path::new("x")).unwrap();
        assert_eq!(read.objects[0].color, Hsv { h: 0.0, s: 0.0, v: 1.0 });
        s.objects[0].color.v = 1.01;
        let e = Scene::from_json_str(&s.to_json_pretty(), Path::new("x")).unwrap_err();
        assert!(e.to_string().contains("color.v"), "{e}");
    }

    #[test]
    fn clamped_colours_are_in_range() {
        let c = Hsv { h: -1e-17, s: 1.5, v: f64::NAN }.clamped();
        assert_eq!(c, Hsv { h: 0.0, s: 1.0, v: 0.0 });
        assert_eq!(Hsv { h: 725.0, s: 0.5, v: 0.5 }.clamped().h, 5.0);
    }

    fn sample() -> Scene {
        Scene {
            version: 1,
            objects: vec![SceneObject {
                id: "o1".into(),
                shape: Shape { a: 0.04, b: 0.03, m: 4.0 },
                pose: Pose { x: 0.3, y: 0.2, theta: 0.5 },
                color: Hsv { h: 55.0, s: 0.85, v: 0.9 },
            }],
            zones: vec![],
        }
    }

    #[test]
    fn rgb_to_hsv_inverts_hsv_to_rgb() {
        for (h, s, v) in [(0.0, 1.0, 1.0), (33.0, 0.4, 0.7), (200.0, 0.9, 0.2), (359.0, 0.1, 1.0)] {
            let back = Hsv::from_rgb(Hsv { h, s, v }.to_rgb());
            assert!((back.h - h).abs() < 1e-9 && (back.s - s).abs() < 1e-12, "{back:?}");
            assert!((back.v - v).abs() < 1e-12, "{back:?}");
        }
        assert_eq!(Hsv::from_rgb([0.5, 0.5, 0.5]), Hsv { h: 0.0, s: 0.0, v: 0.5 });
        assert_eq!(Hsv::from_rgb([0.0, 0.0, 0.0]), Hsv { h: 0.0, s: 0.0, v: 0.0 });
    }

    #[test]
    fn hsv_to_rgb_primaries() {
        let rgb = |h, s, v| Hsv { h, s, v }.to_rgb();
        assert_eq!(rgb(0.0, 1.0, 1.0), [1.0, 0.0, 0.0]);
        assert_eq!(rgb(120.0, 1.0, 1.0), [0.0, 1.0, 0.0]);
        assert_eq!(rgb(240.0, 1.0, 0.5), [0.0, 0.0, 0.5]);
        assert_eq!(rgb(360.0, 1.0, 1.0), [1.0, 0.0, 0.0]);
        assert_eq!(rgb(77.0, 0.0, 0.3), [0.3, 0.3, 0.3]);
    }

    #[test]
    fn round_trip() {
        let s = sample();
        let back = Scene::from_json_str(&s.to_json_pretty(), Path::new("x")).unwrap();
        assert_eq!(s, back);
    }

    #[test]
    fn version_may_be_omitted() {
        let t = r#"{"objects": []}"#;
        assert_eq!(Scene::from_json_str(t, Path::new("x")).unwrap().version, 1);
    }

    #[test]
    fn errors_name_field_and_value() {
        let mut s = sample();
        s.objects[0].color.h = 400.0;
        let e = Scene::from_json_str(&s.to_json_pretty(), Path::new("s.json")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("objects[0].color.h") && msg.contains("400"), "{msg}");
        let e = Scene::from_json_str(r#"{"objects": [], "colour": 1}"#, Path::new("s.json"))
            .unwrap_err();
        assert!(e.to_string().contains("colour"), "{e}");
    }

    #[test]
    fn physical_checks_table_and_overlap() {
        let mut s = sample();
        s.validate(Path::new("x"), Strictness::Physical).unwrap();
        s.objects[0].pose.x = 1.19;
        let e = s.validate(Path::new("x"), Strictness::Physical).unwrap_err();
        assert!(e.to_string().contains("table"), "{e}");
        let mut s = sample();
        let mut o2 = s.objects[0].clone();
        o2.id = "o2".into();
        o2.pose.x += 0.03;
        s.objects.push(o2);
        let e = s.validate(Path::new("x"), Strictness::Physical).unwrap_err();
        assert!(e.to_string().contains("overlaps"), "{e}");
    }
}
