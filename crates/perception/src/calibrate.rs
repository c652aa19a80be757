//! Calibration (paper §2.1.1, "computed during an off-line calibration phase"): the homography
//! between the image and the table plane, from the fiducial correspondences of
//! `calibration.json` (refined on the markers found in the first frame) or from a photo of a
//! printed chessboard lying on the table. OpenCV's `findHomography` (least squares with
//! Levenberg–Marquardt refinement), `findChessboardCorners` and `cornerSubPix`.

use opencv::core::{self, Mat, Point2d, Point2f, Size, TermCriteria, Vector};
use opencv::prelude::*;
use opencv::{calib3d, imgproc};

use super::edge::{self, StepResponse};
use mimesis_core::geom::Homography;
use mimesis_core::geom::HomographyError;
use mimesis_core::scene::{Calibration, CalibrationProblem, SCHEMA_VERSION};

/// Radius of a calibration marker (a black filled disc on the table), metres.
pub const MARKER_RADIUS: f64 = 0.012;

/// Why a calibration failed.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// Fewer than four correspondences.
    #[error("{0} point pairs: a homography needs at least 4")]
    TooFewPoints(usize),
    /// The points do not determine a homography, or the calibration's fields are unusable.
    #[error("degenerate calibration: {0}")]
    Degenerate(CalibrationProblem),
    /// No chessboard of that size in the image.
    #[error("no {cols}x{rows} chessboard (inner corners) found in {path}")]
    NoChessboard {
        /// Inner corners per row.
        cols: i32,
        /// Inner corners per column.
        rows: i32,
        /// The image.
        path: String,
    },
    /// OpenCV failed.
    #[error("OpenCV: {0}")]
    OpenCv(#[from] opencv::Error),
}

/// The camera's view of the table: both homographies and how well they fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableView {
    /// Pixels (u = column, v = row) → table (metres).
    pub image_to_table: Homography,
    /// Table (metres) → pixels.
    pub table_to_image: Homography,
    /// Root mean square reprojection error of the correspondences, pixels.
    pub rms_px: f64,
    /// Largest reprojection error, pixels.
    pub max_px: f64,
    /// Number of correspondences used.
    pub pairs: usize,
}

impl TableView {
    /// Maps a pixel to the table; `None` at the horizon.
    pub fn to_table(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        self.image_to_table.apply(p)
    }

    /// Maps a table point to the image.
    pub fn to_image(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        self.table_to_image.apply(p)
    }

    /// Metres per pixel at a table point: the square root of the local area scale.
    pub fn metres_per_pixel(&self, p: [f64; 2]) -> f64 {
        let (Some(q), Some(qx), Some(qy)) = (
            self.to_image(p),
            self.to_image([p[0] + 1e-3, p[1]]),
            self.to_image([p[0], p[1] + 1e-3]),
        ) else {
            return f64::NAN;
        };
        let (ax, ay) = (qx[0] - q[0], qx[1] - q[1]);
        let (bx, by) = (qy[0] - q[0], qy[1] - q[1]);
        let px2_per_mm2 = (ax * by - ay * bx).abs();
        1e-3 / px2_per_mm2.sqrt()
    }
}

fn homography_from_mat(m: &Mat) -> Result<Homography, CalibrateError> {
    if m.empty() || m.rows() != 3 || m.cols() != 3 {
        return Err(CalibrateError::Degenerate(HomographyError::Degenerate.into()));
    }
    let mut h = nalgebra::Matrix3::zeros();
    for r in 0..3 {
        for c in 0..3 {
            h[(r, c)] = *m.at_2d::<f64>(r as i32, c as i32)?;
        }
    }
    let hom = Homography { h };
    if !h.iter().all(|v| v.is_finite()) || h.determinant().abs() < 1e-12 * h.norm().powi(3) {
        return Err(CalibrateError::Degenerate(HomographyError::Singular.into()));
    }
    Ok(hom)
}

/// Fits the view from table points (metres) and their pixels with OpenCV's `findHomography`
/// (all points, least squares), reporting the reprojection error in pixels.
pub fn fit_view(table: &[[f64; 2]], image: &[[f64; 2]]) -> Result<TableView, CalibrateError> {
    if table.len() != image.len() {
        return Err(CalibrateError::Degenerate(CalibrationProblem::Unpaired {
            image: image.len(),
            table: table.len(),
        }));
    }
    if table.len() < 4 {
        return Err(CalibrateError::TooFewPoints(table.len()));
    }
    // The pure DLT first: it rejects collinear and repeated points with a clear reason,
    // which OpenCV would answer with an empty matrix or garbage.
    Homography::fit(table, image).map_err(|e| CalibrateError::Degenerate(e.into()))?;
    let src: Vector<Point2d> = table.iter().map(|p| Point2d::new(p[0], p[1])).collect();
    let dst: Vector<Point2d> = image.iter().map(|p| Point2d::new(p[0], p[1])).collect();
    let mut mask = Mat::default();
    let m = calib3d::find_homography(&src, &dst, &mut mask, 0, 3.0)?;
    let table_to_image = homography_from_mat(&m)?;
    let image_to_table =
        table_to_image.inverse().map_err(|e| CalibrateError::Degenerate(e.into()))?;
    let (mut sq, mut max) = (0.0, 0.0f64);
    for (t, i) in table.iter().zip(image) {
        let q = table_to_image
            .apply(*t)
            .ok_or(CalibrateError::Degenerate(CalibrationProblem::AtInfinity))?;
        let e = (q[0] - i[0]).hypot(q[1] - i[1]);
        sq += e * e;
        max = max.max(e);
    }
    Ok(TableView {
        image_to_table,
        table_to_image,
        rms_px: (sq / table.len() as f64).sqrt(),
        max_px: max,
        pairs: table.len(),
    })
}

/// The view from a calibration file's correspondences.
pub fn view_from_calibration(c: &Calibration) -> Result<TableView, CalibrateError> {
    fit_view(&c.table_points, &c.image_points)
}

/// The markers found in a frame: for each table point of the calibration, the centroid of
/// the dark disc nearest its calibrated pixel position (within a few marker radii), if any.
#[derive(Debug, Clone, PartialEq)]
pub struct Markers {
    /// Per calibration pair: the refined pixel centre, or `None` where no marker was found.
    pub found: Vec<Option<[f64; 2]>>,
}

/// Finds the black calibration discs in a BGR frame near their calibrated positions and
/// measures their centres to sub-pixel accuracy (centroid of the dark blob; the perspective
/// shift of a 12 mm disc's centroid is far below a pixel).
pub fn find_markers(
    frame: &Mat,
    c: &Calibration,
    view: &TableView,
) -> Result<Markers, CalibrateError> {
    let mut gray = Mat::default();
    imgproc::cvt_color_def(frame, &mut gray, imgproc::COLOR_BGR2GRAY)?;
    let (w, h) = (gray.cols(), gray.rows());
    let mut found = Vec::with_capacity(c.table_points.len());
    for (t, guess) in c.table_points.iter().zip(&c.image_points) {
        // Search window: three marker radii around the guess, in pixels at that place.
        let r_px = MARKER_RADIUS / view.metres_per_pixel(*t).max(1e-6);
        let half = (3.0 * r_px).clamp(6.0, 60.0);
        let x0 = ((guess[0] - half).floor() as i32).clamp(0, w - 1);
        let y0 = ((guess[1] - half).floor() as i32).clamp(0, h - 1);
        let x1 = ((guess[0] + half).ceil() as i32).clamp(0, w - 1);
        let y1 = ((guess[1] + half).ceil() as i32).clamp(0, h - 1);
        if x1 - x0 < 3 || y1 - y0 < 3 {
            found.push(None);
            continue;
        }
        let roi = Mat::roi(&gray, core::Rect::new(x0, y0, x1 - x0 + 1, y1 - y0 + 1))?;
        // Dark against the table: threshold halfway between the darkest and the median.
        // Only pixels within 1.7 marker radii of the guess: the floor beyond the table's
        // edge is dark too and must not pull the centroid.
        let reach = 1.7 * r_px;
        let mut vals: Vec<u8> = Vec::new();
        let mut idx: Vec<(f64, f64)> = Vec::new();
        for r in 0..roi.rows() {
            for col in 0..roi.cols() {
                let (u, v) = (x0 as f64 + col as f64, y0 as f64 + r as f64);
                if (u - guess[0]).hypot(v - guess[1]) <= reach {
                    vals.push(*roi.at_2d::<u8>(r, col)?);
                    idx.push((u, v));
                }
            }
        }
        if vals.len() < 16 {
            found.push(None);
            continue;
        }
        let mut sorted = vals.clone();
        sorted.sort_unstable();
        let dark = sorted[sorted.len() / 50] as f64;
        let med = sorted[sorted.len() / 2] as f64;
        if med - dark < 30.0 {
            found.push(None);
            continue;
        }
        let thr = 0.5 * (dark + med);
        // Weighted centroid of the dark pixels (weights = darkness below the threshold,
        // so that anti-aliased rims count in proportion).
        let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
        for (&v, &(u, vv)) in vals.iter().zip(&idx) {
            let d = ((med - v as f64) / (med - dark)).clamp(0.0, 1.0);
            if (v as f64) < thr + 0.5 * (med - thr) && d > 0.0 {
                sw += d;
                sx += d * u;
                sy += d * vv;
            }
        }
        let expected_area = std::f64::consts::PI * r_px * r_px;
        if sw < 0.3 * expected_area || sw > 3.0 * expected_area {
            found.push(None);
            continue;
        }
        found.push(Some([sx / sw, sy / sw]));
    }
    Ok(Markers { found })
}

/// The camera's step response ([`super::edge::StepResponse`]), measured on the calibration
/// markers (black discs of known radius, placed by the homography): the edge spread function
/// of their pixels, pooled ([`super::edge::spread_profile`] around each projected rim).
/// Optics and renderers spread edges (OpenCV's anti-aliased `fillPoly` widens shapes by about
/// 0.7 px); object outlines are corrected by this response. `None` when fewer
/// than two markers give a profile or their mean is not a plausible step.
pub fn step_response(
    frame: &Mat,
    c: &Calibration,
    view: &TableView,
) -> Result<Option<StepResponse>, CalibrateError> {
    let (w, h) = (frame.cols() as usize, frame.rows() as usize);
    let bgr = frame.data_bytes()?;
    // The markers are small (a few hundred pixels near their rims each): their pixels are
    // pooled, each marker's normalised by its own disc and table colours.
    let mut pooled = edge::Esf::new();
    let mut markers = 0usize;
    for t in &c.table_points {
        let rim: Option<Vec<[f64; 2]>> = (0..256)
            .map(|k| {
                let phi = std::f64::consts::TAU * k as f64 / 256.0;
                view.to_image([t[0] + MARKER_RADIUS * phi.cos(), t[1] + MARKER_RADIUS * phi.sin()])
            })
            .collect();
        let Some(rim) = rim else { continue };
        if let Some(esf) = edge::spread_profile(bgr, w, h, &rim, |_, _, _| false) {
            pooled.add(&esf);
            markers += 1;
        }
    }
    if markers < 2 {
        return Ok(None);
    }
    Ok(pooled.profile().and_then(StepResponse::from_values))
}

/// [`step_response`], or the ideal camera's with a warning in `warnings` when the markers
/// give none.
pub fn step_response_or_ideal(
    frame: &Mat,
    c: &Calibration,
    view: &TableView,
    warnings: &mut Vec<String>,
) -> Result<StepResponse, CalibrateError> {
    Ok(match step_response(frame, c, view)? {
        Some(g) => g,
        None => {
            warnings.push(
                "no clean marker edge to measure how the camera spreads edges: outlines assume an ideal camera"
                    .into(),
            );
            StepResponse::ideal()
        }
    })
}

/// The view from a calibration file's correspondences, checked against the markers found in
/// the first frame: the file is the calibration (its points are exact where they were
/// measured off-line; a marker's centroid in a compressed, shadowed frame is not better), the
/// markers tell whether the camera has moved since. A warning comes back when fewer than four
/// markers are found or one lies more than `tolerance_px` from the file's point.
pub fn view_from_frame(
    frame: &Mat,
    c: &Calibration,
    tolerance_px: f64,
) -> Result<(TableView, Option<String>), CalibrateError> {
    let base = view_from_calibration(c)?;
    let markers = find_markers(frame, c, &base)?;
    let pairs: Vec<([f64; 2], [f64; 2])> =
        c.table_points.iter().zip(&markers.found).filter_map(|(t, m)| m.map(|m| (*t, m))).collect();
    let found = pairs.len();
    if found < 4 {
        return Ok((
            base,
            Some(format!(
                "only {found} of {} calibration markers found in the first frame: calibration.json not checked against the video",
                c.table_points.len()
            )),
        ));
    }
    let worst = pairs
        .iter()
        .map(|(t, m)| {
            base.to_image(*t).map(|q| (q[0] - m[0]).hypot(q[1] - m[1])).unwrap_or(f64::INFINITY)
        })
        .fold(0.0, f64::max);
    if worst > tolerance_px {
        return Ok((
            base,
            Some(format!(
                "markers in the first frame are up to {worst:.1} px from calibration.json: the camera may have moved since the calibration"
            )),
        ));
    }
    Ok((base, None))
}

/// A chessboard calibration: the correspondences and the fitted view.
#[derive(Debug, Clone, PartialEq)]
pub struct ChessboardCalibration {
    /// The correspondences (image points = the inner corners found).
    pub calibration: Calibration,
    /// The fitted view.
    pub view: TableView,
}

/// Calibrates from a photo of a chessboard lying on the table: `cols × rows` inner corners,
/// squares of `square` metres, the first corner OpenCV reports at the table origin, its rows
/// (of `cols` corners) along +x; +y is then chosen so that the table frame is right-handed
/// with z up towards the camera (the row order is flipped if OpenCV listed it mirrored).
/// `path` names the image in errors.
pub fn chessboard(
    image: &Mat,
    cols: i32,
    rows: i32,
    square: f64,
    path: &str,
) -> Result<ChessboardCalibration, CalibrateError> {
    let mut gray = Mat::default();
    if image.channels() == 1 {
        gray = image.clone();
    } else {
        imgproc::cvt_color_def(image, &mut gray, imgproc::COLOR_BGR2GRAY)?;
    }
    let mut corners: Vector<Point2f> = Vector::new();
    let flags = calib3d::CALIB_CB_ADAPTIVE_THRESH | calib3d::CALIB_CB_NORMALIZE_IMAGE;
    let ok = calib3d::find_chessboard_corners(&gray, Size::new(cols, rows), &mut corners, flags)?;
    if !ok || corners.len() != (cols * rows) as usize {
        return Err(CalibrateError::NoChessboard { cols, rows, path: path.to_string() });
    }
    let criteria = TermCriteria::new(
        core::TermCriteria_Type::COUNT as i32 | core::TermCriteria_Type::EPS as i32,
        60,
        1e-4,
    )?;
    imgproc::corner_sub_pix(&gray, &mut corners, Size::new(5, 5), Size::new(-1, -1), criteria)?;
    let mut image_points: Vec<[f64; 2]> =
        corners.iter().map(|p| [p.x as f64, p.y as f64]).collect();
    // A board with an odd number of square rows looks the same mirrored, so OpenCV may list
    // the rows either way. The table frame is right-handed with z up, towards a camera above
    // it; seen from above in image coordinates (v down) such a frame turns clockwise, so the
    // row order is flipped when the corners turn the other way.
    let (cu, ru) = (cols as usize, rows as usize);
    let p00 = image_points[0];
    let p10 = image_points[1];
    let p01 = image_points[cu];
    let cross = (p10[0] - p00[0]) * (p01[1] - p00[1]) - (p10[1] - p00[1]) * (p01[0] - p00[0]);
    if cross > 0.0 {
        let flipped: Vec<[f64; 2]> =
            (0..ru).rev().flat_map(|r| image_points[r * cu..(r + 1) * cu].to_vec()).collect();
        image_points = flipped;
    }
    let table_points: Vec<[f64; 2]> = (0..rows)
        .flat_map(|r| (0..cols).map(move |c| [c as f64 * square, r as f64 * square]))
        .collect();
    let view = fit_view(&table_points, &image_points)?;
    let calibration = Calibration {
        version: SCHEMA_VERSION,
        image_points,
        table_points,
        image_size: [gray.cols() as u32, gray.rows() as u32],
        zones: Vec::new(),
    };
    Ok(ChessboardCalibration { calibration, view })
}
