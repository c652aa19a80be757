//! The calibration file: correspondences between image pixels and table points
//! (docs/formats.md), read and checked.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use super::{default_version, Zone, MAX_EXTENT, MAX_IMAGE_COORD, MIN_TABLE_SPREAD, SCHEMA_VERSION};
use crate::json::JsonError;

/// Calibration correspondences between image pixels and table points (docs/formats.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Schema version; absent in input means 1.
    #[serde(default = "default_version")]
    pub version: u32,
    /// Pixel coordinates `[u, v]` (u = column, v = row, origin top-left).
    pub image_points: Vec<[f64; 2]>,
    /// The same points on the table, metres, table frame.
    pub table_points: Vec<[f64; 2]>,
    /// Image size `[width, height]` in pixels.
    pub image_size: [u32; 2],
    /// Named zones marked on the table (an extension: bins, an inbox), metres, table frame.
    /// They belong to the setup, like the camera, so perception copies them into every scene
    /// it reconstructs; absent means none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<Zone>,
}

/// What is wrong with a calibration file.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// Unreadable file.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not a calibration document.
    #[error(transparent)]
    Parse(#[from] JsonError),
    /// Unsupported version.
    #[error("{path}: unsupported version {found} (this program reads version {SCHEMA_VERSION})")]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        found: u32,
    },
    /// Too few or mismatched pairs, or points that do not determine a homography.
    #[error("{path}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: CalibrationProblem,
    },
}

/// Why a calibration's pairs (or zones) are unusable ([`Calibration::check`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationProblem {
    /// Not as many image points as table points.
    #[error("{image} image_points but {table} table_points: they must pair up")]
    Unpaired {
        /// Image points given.
        image: usize,
        /// Table points given.
        table: usize,
    },
    /// Fewer than four pairs.
    #[error("{0} point pairs: a homography needs at least 4")]
    TooFewPairs(usize),
    /// A coordinate that is NaN or infinite.
    #[error("a point coordinate is not a finite number")]
    NotFinite,
    /// An image size with a zero side.
    #[error("image_size [{}, {}]: an image is at least 1 pixel wide and high", size[0], size[1])]
    EmptyImage {
        /// The size given, pixels.
        size: [u32; 2],
    },
    /// A table point beyond ±1000 m (likely millimetres or pixels).
    #[error("table_points[{index}] = [{}, {}]: beyond ±1000 m (table points are in metres)", point[0], point[1])]
    TablePointFar {
        /// Its index.
        index: usize,
        /// The point, as given.
        point: [f64; 2],
    },
    /// An image point beyond ±[`MAX_IMAGE_COORD`] pixels.
    #[error("image_points[{index}] = [{}, {}]: beyond ±{MAX_IMAGE_COORD} px (image points are pixels)", point[0], point[1])]
    ImagePointFar {
        /// Its index.
        index: usize,
        /// The point, as given.
        point: [f64; 2],
    },
    /// Table points spanning less than [`MIN_TABLE_SPREAD`] metres (likely kilometres).
    #[error("the table points span {span:e} m: they are in metres and must span at least {MIN_TABLE_SPREAD} m of the table")]
    TableSpan {
        /// Their span (bounding box diagonal), metres.
        span: f64,
    },
    /// A zone coordinate that is NaN or infinite.
    #[error("zones[{index}] (`{id}`): a coordinate is not a finite number")]
    ZoneNotFinite {
        /// The zone's index.
        index: usize,
        /// Its id.
        id: String,
    },
    /// A zone coordinate beyond ±1000 m.
    #[error("zones[{index}] (`{id}`): a coordinate is beyond ±1000 m")]
    ZoneFar {
        /// The zone's index.
        index: usize,
        /// Its id.
        id: String,
    },
    /// A zone with a side that is not positive.
    #[error("zones[{index}] (`{id}`): sides must be > 0")]
    ZoneSide {
        /// The zone's index.
        index: usize,
        /// Its id.
        id: String,
    },
    /// A zone id the rule language cannot write.
    #[error("zones[{index}].id {id:?}: not a zone id: {problem}")]
    ZoneId {
        /// The zone's index.
        index: usize,
        /// Its id.
        id: String,
        /// What is wrong with it.
        problem: crate::name::NameProblem,
    },
    /// Two zones with one id.
    #[error("zones[{index}]: the id `{id}` is used twice")]
    ZoneIdTwice {
        /// The second zone's index.
        index: usize,
        /// The id.
        id: String,
    },
    /// A table point the homography maps to infinity (behind the camera's horizon).
    #[error("a table point maps to infinity")]
    AtInfinity,
    /// The pairs do not determine a homography.
    #[error(transparent)]
    Homography(#[from] crate::geom::HomographyError),
}

impl Calibration {
    /// Reads and checks a calibration file: at least 4 pairs, as many image as table points,
    /// finite values, and a non-degenerate homography.
    pub fn load(path: &Path) -> Result<Calibration, CalibrationError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| CalibrationError::Io { path: path.to_path_buf(), source })?;
        let c: Calibration = crate::json::from_str(&text, path)?;
        if c.version != SCHEMA_VERSION {
            return Err(CalibrationError::Version { path: path.to_path_buf(), found: c.version });
        }
        c.check()
            .map_err(|reason| CalibrationError::Invalid { path: path.to_path_buf(), reason })?;
        Ok(c)
    }

    /// Checks the pairs and zones; why they are unusable, as a value.
    pub fn check(&self) -> Result<(), CalibrationProblem> {
        use CalibrationProblem as P;
        if self.image_points.len() != self.table_points.len() {
            return Err(P::Unpaired {
                image: self.image_points.len(),
                table: self.table_points.len(),
            });
        }
        if self.image_points.len() < 4 {
            return Err(P::TooFewPairs(self.image_points.len()));
        }
        if self.image_points.iter().chain(&self.table_points).flatten().any(|v| !v.is_finite()) {
            return Err(P::NotFinite);
        }
        if self.image_size.contains(&0) {
            return Err(P::EmptyImage { size: self.image_size });
        }
        let far = |pts: &[[f64; 2]], limit: f64| {
            pts.iter()
                .enumerate()
                .find(|(_, p)| p.iter().any(|v| v.abs() > limit))
                .map(|(i, p)| (i, *p))
        };
        if let Some((index, point)) = far(&self.table_points, MAX_EXTENT) {
            return Err(P::TablePointFar { index, point });
        }
        if let Some((index, point)) = far(&self.image_points, MAX_IMAGE_COORD) {
            return Err(P::ImagePointFar { index, point });
        }
        let spread = |pts: &[[f64; 2]]| {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in pts {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            (hi[0] - lo[0]).hypot(hi[1] - lo[1])
        };
        let span = spread(&self.table_points);
        if span < MIN_TABLE_SPREAD {
            return Err(P::TableSpan { span });
        }
        for (index, z) in self.zones.iter().enumerate() {
            let id = || z.id.clone();
            if [z.x, z.y, z.w, z.h, z.theta].iter().any(|v| !v.is_finite()) {
                return Err(P::ZoneNotFinite { index, id: id() });
            }
            if [z.x, z.y, z.w, z.h].iter().any(|v| v.abs() > MAX_EXTENT) {
                return Err(P::ZoneFar { index, id: id() });
            }
            if z.w <= 0.0 || z.h <= 0.0 {
                return Err(P::ZoneSide { index, id: id() });
            }
            if let Err(problem) = crate::name::check_name(&z.id) {
                return Err(P::ZoneId { index, id: id(), problem });
            }
            if self.zones[..index].iter().any(|o| o.id == z.id) {
                return Err(P::ZoneIdTwice { index, id: id() });
            }
        }
        crate::geom::Homography::fit(&self.table_points, &self.image_points)?;
        Ok(())
    }

    /// The table → image homography fitted to the pairs (least squares, DLT).
    pub fn table_to_image(&self) -> Result<crate::geom::Homography, crate::geom::HomographyError> {
        crate::geom::Homography::fit(&self.table_points, &self.image_points)
    }

    /// Writes the calibration as JSON atomically.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).expect("a calibration always serialises");
        crate::kb::write_atomic(path, text.as_bytes())
    }
}
