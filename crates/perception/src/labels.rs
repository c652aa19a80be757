//! `mimesis fit`: one superellipse per label of an integer-labelled image, for users who bring
//! their own segmentation. In pixels: x = column, y = row (the centre of the top-left pixel is
//! (0, 0)), θ from +x towards +y (clockwise on screen).

use std::path::Path;

use opencv::core::{self, Mat, Point, Vector};
use opencv::prelude::*;
use serde::Serialize;

use super::contour::offset_outward;
use super::fit::{fit_contour, FitError};
use super::outline::outer_outlines;

/// One fitted region.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Region {
    /// The label (pixel value).
    pub label: u32,
    /// Major semi-axis, pixels.
    pub a: f64,
    /// Minor semi-axis, pixels.
    pub b: f64,
    /// Exponent.
    pub m: f64,
    /// Centre column, pixels.
    pub x: f64,
    /// Centre row, pixels.
    pub y: f64,
    /// Major-axis direction, radians from +x (columns) towards +y (rows), in `(-π/2, π/2]`.
    pub theta: f64,
    /// RMS radial distance of the contour from the fitted curve, pixels.
    pub rms: f64,
}

/// Why a label image could not be fitted.
#[derive(Debug, thiserror::Error)]
pub enum LabelsError {
    /// Missing or not an image.
    #[error("cannot read {path} as an image (missing, or not a PNG/image OpenCV can decode)")]
    Unreadable {
        /// The file.
        path: String,
    },
    /// Colour image with differing channels.
    #[error("{path}: a label image must have one channel (or equal channels); found {channels} channels with differing values")]
    NotLabels {
        /// The file.
        path: String,
        /// Channels found.
        channels: i32,
    },
    /// OpenCV failed.
    #[error("OpenCV: {0}")]
    OpenCv(#[from] opencv::Error),
    /// OpenCV's image-file module could not be loaded.
    #[error("{0}")]
    Media(mimesis_media::MediaError),
}

/// The fits and the labels that could not be fitted (with the reason).
#[derive(Debug, Clone, PartialEq)]
pub struct LabelFits {
    /// Fitted regions, by increasing label.
    pub regions: Vec<Region>,
    /// Labels left out, e.g. too small to fit.
    pub warnings: Vec<String>,
}

/// Reads a label image (8- or 16-bit; colour images only when all channels are equal).
pub fn read_labels(path: &Path) -> Result<Mat, LabelsError> {
    let p = path.display().to_string();
    let img = match mimesis_media::read_image(path, mimesis_media::ImageMode::Unchanged) {
        Ok(img) => img,
        Err(e @ mimesis_media::MediaError::Load(_)) => return Err(LabelsError::Media(e)),
        Err(_) => return Err(LabelsError::Unreadable { path: p }),
    };
    let ch = img.channels();
    let single = if ch == 1 {
        img
    } else {
        let mut planes: Vector<Mat> = Vector::new();
        core::split(&img, &mut planes)?;
        let first = planes.get(0)?;
        for k in 1..ch.min(3) as usize {
            let mut diff = Mat::default();
            core::absdiff(&first, &planes.get(k)?, &mut diff)?;
            if core::count_non_zero(&diff)? > 0 {
                return Err(LabelsError::NotLabels { path: p, channels: ch });
            }
        }
        first
    };
    let mut out = Mat::default();
    single.convert_to(&mut out, core::CV_32S, 1.0, 0.0)?;
    Ok(out)
}

/// Fits every non-zero label of a CV_32S label image.
pub fn fit_labels(labels: &Mat) -> Result<LabelFits, LabelsError> {
    let mut values: Vec<i32> = Vec::new();
    {
        let data = labels.data_typed::<i32>()?;
        let mut seen = std::collections::BTreeSet::new();
        for &v in data {
            if v != 0 {
                seen.insert(v);
            }
        }
        values.extend(seen);
    }
    let mut regions = Vec::new();
    let mut warnings = Vec::new();
    for v in values {
        let mut mask = Mat::default();
        core::compare(labels, &core::Scalar::all(v as f64), &mut mask, core::CMP_EQ)?;
        let contours = outer_outlines(&mask, Point::new(0, 0))?;
        let Some(largest) = contours.iter().max_by_key(|c| c.len()) else { continue };
        if contours.len() > 1 {
            warnings
                .push(format!("label {v}: {} separate pieces; fitted the largest", contours.len()));
        }
        let pts: Vec<[f64; 2]> = largest.iter().map(|p| [p.x as f64, p.y as f64]).collect();
        let pts = if pts.len() >= 3 { offset_outward(&pts, 0.5) } else { pts };
        match fit_contour(&pts) {
            Ok(f) => regions.push(Region {
                label: v as u32,
                a: f.shape.a,
                b: f.shape.b,
                m: f.shape.m,
                x: f.shape.x,
                y: f.shape.y,
                theta: f.shape.theta,
                rms: f.rms,
            }),
            Err(
                e @ (FitError::TooFewPoints { .. }
                | FitError::NoArea { .. }
                | FitError::NotFinite { .. }),
            ) => warnings.push(format!("label {v}: not fitted: {e}")),
        }
    }
    Ok(LabelFits { regions, warnings })
}
