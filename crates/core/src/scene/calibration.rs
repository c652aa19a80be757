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
        reason: String,
    },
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

    /// Checks the pairs; the reason as text when they are unusable.
    pub fn check(&self) -> Result<(), String> {
        if self.image_points.len() != self.table_points.len() {
            return Err(format!(
                "{} image_points but {} table_points: they must pair up",
                self.image_points.len(),
                self.table_points.len()
            ));
        }
        if self.image_points.len() < 4 {
            return Err(format!(
                "{} point pairs: a homography needs at least 4",
                self.image_points.len()
            ));
        }
        if self.image_points.iter().chain(&self.table_points).flatten().any(|v| !v.is_finite()) {
            return Err("a point coordinate is not a finite number".into());
        }
        if self.image_size.contains(&0) {
            return Err(format!(
                "image_size [{}, {}]: an image is at least 1 pixel wide and high",
                self.image_size[0], self.image_size[1]
            ));
        }
        if let Some((i, p)) = self
            .table_points
            .iter()
            .enumerate()
            .find(|(_, p)| p.iter().any(|v| v.abs() > MAX_EXTENT))
        {
            return Err(format!(
                "table_points[{i}] = [{}, {}]: beyond ±1000 m (table points are in metres)",
                p[0], p[1]
            ));
        }
        if let Some((i, p)) = self
            .image_points
            .iter()
            .enumerate()
            .find(|(_, p)| p.iter().any(|v| v.abs() > MAX_IMAGE_COORD))
        {
            return Err(format!(
                "image_points[{i}] = [{}, {}]: beyond ±{MAX_IMAGE_COORD} px (image points are pixels)",
                p[0], p[1]
            ));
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
        let table_spread = spread(&self.table_points);
        if table_spread < MIN_TABLE_SPREAD {
            return Err(format!(
                "the table points span {table_spread:e} m: they are in metres and must span at \
                 least {MIN_TABLE_SPREAD} m of the table"
            ));
        }
        for (i, z) in self.zones.iter().enumerate() {
            if [z.x, z.y, z.w, z.h, z.theta].iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "zones[{i}] (`{}`): a coordinate is not a finite number",
                    z.id
                ));
            }
            if [z.x, z.y, z.w, z.h].iter().any(|v| v.abs() > MAX_EXTENT) {
                return Err(format!("zones[{i}] (`{}`): a coordinate is beyond ±1000 m", z.id));
            }
            if z.w <= 0.0 || z.h <= 0.0 {
                return Err(format!("zones[{i}] (`{}`): sides must be > 0", z.id));
            }
            if let Err(problem) = crate::name::check_name(&z.id) {
                return Err(format!("zones[{i}].id {:?}: not a zone id: {problem}", z.id));
            }
            if self.zones[..i].iter().any(|o| o.id == z.id) {
                return Err(format!("zones[{i}]: the id `{}` is used twice", z.id));
            }
        }
        crate::geom::Homography::fit(&self.table_points, &self.image_points)
            .map(|_| ())
            .map_err(|e| e.to_string())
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
