//! Scene reconstruction (paper §2.1.2): colour segmentation of the objects, their contours,
//! a superellipse per object in table coordinates, and its mean colour.
//!
//! **What is an object pixel.** Inside the table polygon (the floor beyond is not the table),
//! away from the calibration markers, not skin and not sleeve (the teacher's arm), and unlike
//! the table: the table is a low-saturation mid-value grey, so a pixel is an object's when its
//! saturation is above the table's (95th percentile + 25, in 45–90 of 255), or its value above
//! (white objects: 95th percentile + 25, in 180–225) or below (black objects: 55 % of the 5th
//! percentile, in 40–90) the table's. The percentiles are measured on the frame itself, so the
//! lighting of the scene sets them. That is the simulator's marked table ([`Surface::Marked`]);
//! a photo without markers ([`Surface::Photo`]) learns its table from the image instead
//! ([`super::background`], [`super::photo`]).
//!
//! **Edges to a fraction of a pixel.** The contour from `findContours` runs through the
//! centres of the outermost object pixels; each point moves to its halfway crossing
//! ([`super::edge::halfway_crossings`]), the points are mapped to the table and a
//! superellipse is fitted there (Levenberg–Marquardt, [`super::fit`]). Around that first
//! outline the object's edge spread function is measured and fitted with the camera's step
//! response and a possibly shaded rim ([`super::edge`]); the points move out to the outer
//! edge it finds and are fitted again. Contour points next to the hand or the image border
//! are left out of the fits, and the hand's and other objects' pixels out of the edge
//! profile (occlusion).

use opencv::core::{self, Mat, Point, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::background::TableModel;
use super::calibrate::TableView;
use super::chroma::CHROMA_420_SIGMA;
use super::colour::mean_colour;
use super::contour::outward_normals;
use super::edge::{
    blur_shifts, fit_rim, halfway_crossings_of, luma_levels, luma_sees_rim, spread_profile_of,
    EdgeSignal, StepResponse,
};
use super::fit::{fit_contour_masked, Fit, FitError};
use super::hand::{arm_blobs, SkinThresholds};
use super::outline::outer_outlines;
use super::sleeve::SleeveColour;
use super::split::{split_at_necks, split_by_colour, split_off_at_rim};
use mimesis_core::scene::{Pose, SceneObject, Shape, TABLE_LENGTH, TABLE_WIDTH};

pub use super::colour::bgr_to_hsv;

/// Tunables of object detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectParams {
    /// Smallest object kept on the simulator's marked table, m² on the table (the smallest
    /// catalogue object is ~19 cm²).
    pub min_area: f64,
    /// Smallest object kept in a photo, pixels of segmented area: a photo's calibration is
    /// often a guess at its scale, so its limit is in pixels (a 2 cm coin 40 px across is
    /// 1250 px; noise specks that survive the 3×3 opening are a few tens).
    pub min_area_px: f64,
    /// Margin kept free around each calibration marker, metres (beyond its 12 mm radius).
    pub marker_margin: f64,
    /// Margin inside the table's edge ignored, metres.
    pub edge_margin: f64,
}

impl Default for ObjectParams {
    fn default() -> Self {
        ObjectParams {
            min_area: 4.0e-4,
            min_area_px: 80.0,
            marker_margin: 0.008,
            edge_margin: 0.008,
        }
    }
}

/// One object found in an image.
#[derive(Debug, Clone, PartialEq)]
pub struct Detected {
    /// The object (id empty until identities are assigned).
    pub object: SceneObject,
    /// RMS radial distance of the fitted contour points, metres.
    pub rms: f64,
    /// Whether part of its outline is hidden (by the hand, the sleeve or the image border).
    pub occluded: bool,
    /// Fraction of the contour that entered the fit.
    pub visible_fraction: f64,
    /// Area of the segmented region on the table, m².
    pub area: f64,
    /// Its edge points on the table (metres, table frame; the sub-pixel edge where every
    /// point maps, else the region's contour), those next to the arm or the border included.
    pub edge: Vec<[f64; 2]>,
    /// Per edge point, whether it is the object's own outline (not next to the arm or the
    /// image border).
    pub visible: Vec<bool>,
}

impl From<Detected> for super::occlusion::Sighting {
    /// What identities need of a detection: the fit, whether it is partly hidden, its edge.
    fn from(d: Detected) -> Self {
        super::occlusion::Sighting {
            object: d.object,
            occluded: d.occluded,
            edge: d.edge,
            visible: d.visible,
        }
    }
}

/// What the objects lie on, and so how they are told from it.
#[derive(Debug, Clone, PartialEq)]
pub enum Surface {
    /// The simulator's marked table (calibration markers found): a low-saturation grey,
    /// objects are pixels beyond its percentiles; a teacher's arm may be in view.
    Marked,
    /// A photo without markers: the table model learned from the image; no teacher's arm
    /// (the skin colour box is the simulator's, and would take wood or a pink object for
    /// skin).
    Photo(Box<TableModel>),
}

/// What stays the same for every frame of one camera: the table mask.
pub struct SceneContext {
    view: TableView,
    /// 255 where objects may be: inside the table, off the markers.
    table_mask: Mat,
    params: ObjectParams,
    /// How this camera spreads edges (see [`super::calibrate::step_response`]); the ideal
    /// camera's until measured.
    pub step: StepResponse,
    /// How it spreads the chroma part of edges when its chroma is stored at a lower
    /// resolution ([`super::chroma::chroma_response`]); `None`: as `step`.
    pub chroma_step: Option<StepResponse>,
    /// Whether this camera's frames come with their half-resolution chroma interpolated
    /// (libjpeg's decoding, [`super::chroma::chroma_interpolated`]): objects are then read
    /// from the frame with the chroma samples repeated ([`super::chroma::repeat_chroma`]), as
    /// the chroma edge model was measured.
    pub repeat_chroma: bool,
    /// What the objects lie on ([`Surface::Marked`] until set).
    pub surface: Surface,
}

impl SceneContext {
    /// The step response of an edge with this contrast (`luma_share`, see
    /// [`super::edge::Esf::luma_share`]).
    pub fn step_for(&self, luma_share: f64) -> std::borrow::Cow<'_, StepResponse> {
        match &self.chroma_step {
            Some(c) => std::borrow::Cow::Owned(self.step.mixed(c, luma_share)),
            None => std::borrow::Cow::Borrowed(&self.step),
        }
    }

    /// The variance (pixels²) of the blur that cuts the corners of an edge with this
    /// `luma_share`, beyond what pixels themselves do: the camera's (its step response's
    /// variance over the ideal camera's) and, where chroma is stored at a lower resolution,
    /// the chroma part's ([`super::chroma::CHROMA_420_SIGMA`]).
    pub fn corner_blur_variance(&self, luma_share: f64) -> f64 {
        let camera = (self.step.variance() - StepResponse::ideal().variance()).max(0.0);
        let chroma = match self.chroma_step {
            Some(_) => (1.0 - luma_share.clamp(0.0, 1.0)) * CHROMA_420_SIGMA.powi(2),
            None => 0.0,
        };
        camera + chroma
    }
}

impl SceneContext {
    /// Reads how this camera stores chroma from one of its frames, after [`Self::step`] is
    /// set: the chroma part of edges' step response ([`super::chroma::chroma_response`]) and
    /// whether its half-resolution chroma comes interpolated
    /// ([`super::chroma::chroma_interpolated`]).
    pub fn read_chroma(&mut self, frame: &Mat) -> opencv::Result<()> {
        self.chroma_step = super::chroma::chroma_response(frame, &self.step)?;
        self.repeat_chroma = super::chroma::chroma_interpolated(frame)?;
        Ok(())
    }

    /// The context for a camera `view`, image `size` (w, h), with the calibration markers'
    /// table positions.
    pub fn new(
        view: TableView,
        size: (i32, i32),
        markers: &[[f64; 2]],
        params: ObjectParams,
    ) -> opencv::Result<SceneContext> {
        let mut mask =
            Mat::new_rows_cols_with_default(size.1, size.0, core::CV_8UC1, Scalar::all(0.0))?;
        let e = params.edge_margin;
        let corners = [
            [e, e],
            [TABLE_LENGTH - e, e],
            [TABLE_LENGTH - e, TABLE_WIDTH - e],
            [e, TABLE_WIDTH - e],
        ];
        let table: Vector<Point> = table_polygon(&view, &corners, 40);
        let polys: Vector<Vector<Point>> = Vector::from_iter([table]);
        imgproc::fill_poly_def(&mut mask, &polys, Scalar::all(255.0))?;
        for m in markers {
            let r = super::calibrate::MARKER_RADIUS + params.marker_margin;
            let disc: Vector<Point> = (0..32)
                .filter_map(|i| {
                    let t = std::f64::consts::TAU * i as f64 / 32.0;
                    view.to_image([m[0] + r * t.cos(), m[1] + r * t.sin()])
                })
                .map(|p| Point::new(p[0].round() as i32, p[1].round() as i32))
                .collect();
            let polys: Vector<Vector<Point>> = Vector::from_iter([disc]);
            imgproc::fill_poly_def(&mut mask, &polys, Scalar::all(0.0))?;
        }
        Ok(SceneContext {
            view,
            table_mask: mask,
            params,
            step: StepResponse::ideal(),
            chroma_step: None,
            repeat_chroma: false,
            surface: Surface::Marked,
        })
    }

    /// The camera view.
    pub fn view(&self) -> &TableView {
        &self.view
    }

    /// 255 where objects may be (inside the table, off the markers), 8-bit, image size.
    pub fn table_mask(&self) -> &Mat {
        &self.table_mask
    }
}

/// The table outline (a polygon through `corners`, table frame) in the image, each side
/// sampled `n` times (straight in the image too, but sampling keeps it inside the frame).
fn table_polygon(view: &TableView, corners: &[[f64; 2]; 4], n: usize) -> Vector<Point> {
    let mut out = Vector::new();
    for k in 0..4 {
        let (p, q) = (corners[k], corners[(k + 1) % 4]);
        for i in 0..n {
            let t = i as f64 / n as f64;
            if let Some(px) = view.to_image([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]) {
                out.push(Point::new(px[0].round() as i32, px[1].round() as i32));
            }
        }
    }
    out
}

fn percentile(v: &mut [u8], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let k = ((v.len() - 1) as f64 * q).round() as usize;
    *v.select_nth_unstable(k).1 as f64
}

/// Finds and fits the objects in a BGR frame. `skin` and `sleeve` mask the teacher's arm (the
/// video's own sleeve colour, [`super::sleeve`]); the warnings name what was left out.
pub fn detect(
    frame: &Mat,
    ctx: &SceneContext,
    skin: &SkinThresholds,
    sleeve: &SleeveColour,
) -> opencv::Result<(Vec<Detected>, Vec<String>)> {
    detect_with_arm(frame, ctx, skin, sleeve).map(|f| (f.objects, f.warnings))
}

/// The objects of a frame, with the mask of the teacher's arm that may hide some of them.
pub struct FrameObjects {
    /// The objects found.
    pub objects: Vec<Detected>,
    /// What was left out.
    pub warnings: Vec<String>,
    /// 255 where the arm (skin or sleeve, grown by 3 px) is, 8-bit, image size.
    pub arm: Mat,
}

/// Whether the arm mask covers a table-frame shape: its centre or at least 3 of 8 outline
/// points.
pub fn covered_by(arm: &Mat, view: &TableView, s: &mimesis_core::geom::Superellipse) -> bool {
    let Ok(bytes) = arm.data_bytes() else { return false };
    let (w, h) = (arm.cols() as i64, arm.rows() as i64);
    let hit = |p: [f64; 2]| {
        view.to_image(p).is_some_and(|q| {
            let (x, y) = (q[0].round() as i64, q[1].round() as i64);
            x >= 0 && y >= 0 && x < w && y < h && bytes[(y * w + x) as usize] != 0
        })
    };
    if hit([s.x, s.y]) {
        return true;
    }
    s.outline(8).iter().filter(|p| hit(**p)).count() >= 3
}

/// An image's masks (8-bit, 255 = yes): what is not table (object candidates), the arm, the
/// objects.
struct Masks {
    /// Unlike the table (any object's pixels, and the arm's).
    candidates: Mat,
    /// The teacher's arm, grown by 3 px (none in a photo).
    arm: Mat,
    /// The objects: candidates off the arm, cleaned.
    objects: Mat,
    /// The pixels to tell touching objects' colours by (photos; the objects' otherwise).
    colour_sample: Option<Mat>,
    /// The objects' bodies, where touching ones are split at their necks (photos; the
    /// objects' otherwise).
    bodies: Option<Mat>,
}

/// The masks of the marked table: unlike its percentiles, the arm from the skin and sleeve
/// colours, the objects opened 3×3.
fn marked_masks(
    frame: &Mat,
    ctx: &SceneContext,
    skin: &SkinThresholds,
    sleeve_colour: &SleeveColour,
) -> opencv::Result<Masks> {
    let mut hsv = Mat::default();
    imgproc::cvt_color_def(frame, &mut hsv, imgproc::COLOR_BGR2HSV)?;
    // Table statistics inside the table mask (objects are a small part of it).
    let (mut ss, mut vs) = (Vec::new(), Vec::new());
    {
        let hb = hsv.data_bytes()?;
        let mb = ctx.table_mask.data_bytes()?;
        for i in (0..mb.len()).step_by(3) {
            if mb[i] != 0 {
                ss.push(hb[3 * i + 1]);
                vs.push(hb[3 * i + 2]);
            }
        }
    }
    let s_thr = (percentile(&mut ss, 0.90) + 25.0).clamp(45.0, 90.0);
    let v_hi = (percentile(&mut vs, 0.95) + 25.0).clamp(180.0, 225.0);
    let v_lo = (0.55 * percentile(&mut vs, 0.05)).clamp(40.0, 90.0);
    // Object candidates.
    let mut sat = Mat::default();
    core::in_range(
        &hsv,
        &Scalar::new(0.0, s_thr, 0.0, 0.0),
        &Scalar::new(180.0, 255.0, 255.0, 0.0),
        &mut sat,
    )?;
    let mut bright = Mat::default();
    core::in_range(
        &hsv,
        &Scalar::new(0.0, 0.0, v_hi, 0.0),
        &Scalar::new(180.0, 255.0, 255.0, 0.0),
        &mut bright,
    )?;
    let mut dark = Mat::default();
    core::in_range(
        &hsv,
        &Scalar::new(0.0, 0.0, 0.0, 0.0),
        &Scalar::new(180.0, 255.0, v_lo, 0.0),
        &mut dark,
    )?;
    let mut cand = Mat::default();
    core::bitwise_or_def(&sat, &bright, &mut cand)?;
    let mut cand2 = Mat::default();
    core::bitwise_or_def(&cand, &dark, &mut cand2)?;
    // The teacher's arm: skin and sleeve, grown by a few pixels for their rims.
    let mut skin_m = Mat::default();
    core::in_range(
        &hsv,
        &Scalar::new(skin.h_lo, skin.s_lo, skin.v_lo, 0.0),
        &Scalar::new(skin.h_hi, skin.s_hi, skin.v_hi, 0.0),
        &mut skin_m,
    )?;
    let mut sleeve = Mat::default();
    sleeve_colour.mask(&hsv, &mut sleeve)?;
    let mut arm = Mat::default();
    core::bitwise_or_def(&skin_m, &sleeve, &mut arm)?;
    // Only arm blobs of some size count (a few skin-like pixels on an object's rim do not).
    let mut arm_open = Mat::default();
    let k3 = imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(5, 5))?;
    imgproc::morphology_ex_def(&arm, &mut arm_open, imgproc::MORPH_OPEN, &k3)?;
    let mut value = Mat::default();
    core::extract_channel(&hsv, &mut value, 2)?;
    let arm_open = arm_blobs(&arm_open, &skin_m, &value)?;
    let mut arm_grown = Mat::default();
    let k7 = imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(7, 7))?;
    imgproc::dilate_def(&arm_open, &mut arm_grown, &k7)?;
    let mut not_arm = Mat::default();
    core::bitwise_not_def(&arm_grown, &mut not_arm)?;
    let mut obj = Mat::default();
    core::bitwise_and_def(&cand2, &not_arm, &mut obj)?;
    let mut obj2 = Mat::default();
    core::bitwise_and_def(&obj, &ctx.table_mask, &mut obj2)?;
    let mut clean = Mat::default();
    let k3b = imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(3, 3))?;
    imgproc::morphology_ex_def(&obj2, &mut clean, imgproc::MORPH_OPEN, &k3b)?;
    Ok(Masks {
        candidates: cand2,
        arm: arm_grown,
        objects: clean,
        colour_sample: None,
        bodies: None,
    })
}

/// The masks of a photo: the objects' ([`super::photo::objects_mask`]) are the candidates,
/// and there is no arm.
fn photo_masks(frame: &Mat, ctx: &SceneContext, model: &TableModel) -> opencv::Result<Masks> {
    let super::photo::PhotoMasks { objects, sure, bodies } =
        super::photo::objects_mask(frame, &ctx.table_mask, model, ctx.params.min_area_px)?;
    let arm = Mat::new_rows_cols_with_default(
        frame.rows(),
        frame.cols(),
        core::CV_8UC1,
        Scalar::all(0.0),
    )?;
    Ok(Masks {
        candidates: objects.clone(),
        arm,
        objects,
        colour_sample: Some(sure),
        bodies: Some(bodies),
    })
}

/// An object's edge located on one [`EdgeSignal`].
struct Located {
    /// The contour points moved to their halfway crossings, pixels.
    halfway: Vec<[f64; 2]>,
    /// The superellipse fitted to them, on the table.
    first: Fit,
    /// The share of the edge's contrast that is luma ([`super::edge::Esf::luma_share`]).
    luma: f64,
    /// Where the outer edge lies beyond the first outline, pixels; `None` when no edge model
    /// fits the edge's profile.
    outer: Option<f64>,
}

/// [`detect`], also returning the arm mask.
pub fn detect_with_arm(
    frame: &Mat,
    ctx: &SceneContext,
    skin: &SkinThresholds,
    sleeve: &SleeveColour,
) -> opencv::Result<FrameObjects> {
    // Objects are read from a frame whose chroma is repeated, as the chroma edge model was
    // measured (the hand is tracked on the frame as decoded).
    let repeated;
    let frame = if ctx.repeat_chroma {
        repeated = super::chroma::repeat_chroma(frame)?;
        &repeated
    } else {
        frame
    };
    let mut warnings = Vec::new();
    let (w, h) = (frame.cols(), frame.rows());
    let photo = matches!(ctx.surface, Surface::Photo(_));
    let Masks { candidates: cand2, arm: arm_grown, objects: clean, colour_sample, bodies } =
        match &ctx.surface {
            Surface::Marked => marked_masks(frame, ctx, skin, sleeve)?,
            Surface::Photo(model) => photo_masks(frame, ctx, model)?,
        };
    let contours = outer_outlines(&clean, Point::new(0, 0))?;
    let bgr = frame.data_bytes()?;
    let arm_b = arm_grown.data_bytes()?;
    // What is not table: object candidates (any object, this one too: its own pixels never
    // lie 1.5 px outside its outline) and the arm.
    let mut not_table_m = Mat::default();
    core::bitwise_or_def(&cand2, &arm_grown, &mut not_table_m)?;
    let not_table = not_table_m.data_bytes()?;
    let (wu, hu) = (w as usize, h as usize);
    // Objects of different colours that touch (one just placed next to another) make one
    // blob: split it by colour first.
    let mut parts: Vector<Vector<Point>> = Vector::new();
    for c in contours.iter() {
        if photo {
            // At the necks first, then each part by colour (a red and a brown sweet pressed
            // together meet along a wide contact).
            let pieces =
                split_at_necks(bodies.as_ref().unwrap_or(&clean), &c)?.unwrap_or_else(|| vec![c]);
            // Then what lies on or against a larger object of another colour, then by colour.
            for p in pieces {
                let sample = colour_sample.as_ref();
                let min_area = ctx.params.min_area_px;
                let rest = split_off_at_rim(frame, &clean, &p, sample, min_area)?;
                for q in rest.unwrap_or_else(|| vec![p]) {
                    match split_by_colour(frame, &clean, &q, photo, sample)? {
                        Some(split) => parts.extend(split),
                        None => parts.push(q),
                    }
                }
            }
            continue;
        }
        match split_by_colour(frame, &clean, &c, photo, None)? {
            Some(split) => parts.extend(split),
            None => parts.push(c),
        }
    }
    let mut out = Vec::new();
    for c in parts.iter() {
        let px: Vec<[f64; 2]> = c.iter().map(|p| [p.x as f64, p.y as f64]).collect();
        if px.len() < 8 {
            continue;
        }
        let table_pts: Vec<[f64; 2]> = px.iter().filter_map(|p| ctx.view.to_table(*p)).collect();
        let Some(mom) = super::moments::PolygonMoments::of(&table_pts) else { continue };
        // The area limit: in pixels in a photo (its scale is a guess), on the table otherwise.
        let small = if photo {
            imgproc::contour_area_def(&c)? < ctx.params.min_area_px
        } else {
            mom.area < ctx.params.min_area
        };
        if small {
            continue;
        }
        // Hidden contour points: next to the arm (within 3 px) or the image border.
        let hidden: Vec<bool> = c
            .iter()
            .map(|p| {
                if p.x <= 1 || p.y <= 1 || p.x >= w - 2 || p.y >= h - 2 {
                    return true;
                }
                let mut near = false;
                for dy in -3..=3 {
                    for dx in -3..=3 {
                        let (x, y) = (p.x + dx, p.y + dy);
                        if x >= 0 && y >= 0 && x < w && y < h && arm_b[(y * w + x) as usize] != 0 {
                            near = true;
                        }
                    }
                }
                near
            })
            .collect();
        let visible: Vec<bool> = hidden.iter().map(|h| !h).collect();
        let normals = outward_normals(&px, 2);
        let to_table = |pts: &[[f64; 2]]| -> Option<Vec<[f64; 2]>> {
            pts.iter().map(|p| ctx.view.to_table(*p)).collect()
        };
        let nvis = visible.iter().filter(|v| **v).count();
        let occluded = nvis < visible.len();
        let skip = |x: usize, y: usize, t: f64| {
            let i = y * wu + x;
            arm_b[i] != 0 || (t > 1.0 && not_table[i] != 0)
        };
        // The edge located on one signal: halfway points, a first fit to them, and around
        // that first outline the edge as this camera and the object's rim make it.
        let locate = |signal: EdgeSignal| -> Option<Result<Located, FitError>> {
            let halfway = halfway_crossings_of(signal, bgr, wu, hu, &px, &normals);
            let mapped = to_table(&halfway)?;
            let first = match fit_contour_masked(&mapped, Some(&visible)) {
                Ok(f) => f,
                Err(e) => return Some(Err(e)),
            };
            let around: Option<Vec<[f64; 2]>> =
                first.shape.outline(256).iter().map(|p| ctx.view.to_image(*p)).collect();
            // The edge's profile in its signal (a luma profile's contrast is all luma), and
            // where its outer edge lies.
            let esf = around.and_then(|o| spread_profile_of(signal, bgr, wu, hu, &o, skip));
            let luma = esf.as_ref().map_or(1.0, |e| e.luma_share());
            let outer = esf
                .and_then(|e| e.profile())
                .and_then(|p| fit_rim(&p, &ctx.step_for(luma)))
                .map(|r| r.outer);
            Some(Ok(Located { halfway, first, luma, outer }))
        };
        // Where chroma is interpolated from half resolution, an edge with brightness contrast
        // enough is located on luma, which keeps the camera's sharpness (its corners too),
        // when an edge model fits it; otherwise on its colour, as with full chroma.
        let on_luma = (ctx.chroma_step.is_some()
            && luma_sees_rim(luma_levels(bgr, wu, hu, &px, &normals)))
        .then(|| locate(EdgeSignal::Luma))
        .flatten()
        .and_then(Result::ok)
        .filter(|l| l.outer.is_some());
        let Located { halfway, first, luma, outer } = match on_luma {
            Some(l) => l,
            None => match locate(EdgeSignal::Colour) {
                None => continue,
                Some(Err(e)) => {
                    warnings.push(format!(
                        "object near ({:.3}, {:.3}) m not fitted: {e}",
                        mom.cx, mom.cy
                    ));
                    continue;
                }
                Some(Ok(l)) => l,
            },
        };
        // The halfway points move out by where the outer edge lies, and are fitted again.
        let shift = outer.unwrap_or(-ctx.step.half_point());
        let moved: Vec<[f64; 2]> = halfway
            .iter()
            .zip(&normals)
            .map(|(p, n)| [p[0] + shift * n[0], p[1] + shift * n[1]])
            .collect();
        let mut fit = match to_table(&moved).map(|m| fit_contour_masked(&m, Some(&visible))) {
            Some(Ok(f)) => f,
            _ => first,
        };
        // Blur — the optics', and chroma interpolated from half resolution — cuts the
        // corners of the halfway contour (a box's m comes out low): the points move back out
        // by the cut, and are fitted again.
        let sigma2 = ctx.corner_blur_variance(luma);
        if sigma2 > 0.0 {
            let outline: Option<Vec<[f64; 2]>> =
                fit.shape.outline(512).iter().map(|p| ctx.view.to_image(*p)).collect();
            if let Some(outline) = outline {
                let shifts = blur_shifts(&outline, &moved, sigma2);
                let out: Vec<[f64; 2]> = moved
                    .iter()
                    .zip(&normals)
                    .zip(&shifts)
                    .map(|((p, n), s)| [p[0] + s * n[0], p[1] + s * n[1]])
                    .collect();
                if let Some(Ok(f)) = to_table(&out).map(|m| fit_contour_masked(&m, Some(&visible)))
                {
                    fit = f;
                }
            }
        }
        // Cut by the image border in a photo: the simplest outline of what is visible.
        let cut = c.iter().any(|p| p.x <= 1 || p.y <= 1 || p.x >= w - 2 || p.y >= h - 2);
        let fit = match to_table(&moved) {
            Some(m) if photo && cut => {
                let seen: Vec<[f64; 2]> =
                    m.iter().zip(&visible).filter(|(_, v)| **v).map(|(p, _)| *p).collect();
                let px_m = ctx.view.metres_per_pixel([mom.cx, mom.cy]);
                super::partial::simplest(&seen, fit, px_m)
            }
            _ => fit,
        };
        let colour = mean_colour(frame, &c, w, h)?;
        let edge = to_table(&moved).unwrap_or_else(|| {
            px.iter().map(|p| ctx.view.to_table(*p).unwrap_or([f64::NAN; 2])).collect()
        });
        let s = fit.shape;
        out.push(Detected {
            object: SceneObject {
                id: String::new(),
                shape: Shape { a: s.a, b: s.b, m: s.m },
                pose: Pose { x: s.x, y: s.y, theta: s.theta },
                color: colour,
            },
            rms: fit.rms,
            occluded,
            visible_fraction: nvis as f64 / visible.len() as f64,
            area: mom.area,
            edge,
            visible,
        });
    }
    Ok(FrameObjects { objects: out, warnings, arm: arm_grown })
}
