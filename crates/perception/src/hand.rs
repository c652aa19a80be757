//! Hand tracking, every frame (paper §2.1.1): skin segmentation in HSV, morphology, the hand
//! blob, its moments in the table plane and the pose through the hand model.
//!
//! **Skin** (OpenCV 8-bit HSV: H in 0–180 = degrees / 2, S and V in 0–255 = fraction × 255):
//! by default H 0–18 (0–36°), S 40–190 (0.16–0.75), V 70–255 (0.27–1). The contract's skin is
//! hue 5–25°, saturation 0.3–0.6, value 0.45–0.95; the margins take the anti-aliased rim of the
//! hand and shading. The trained object colours stay out: red and orange are more saturated
//! (≥ 0.75), the rest far in hue; the sleeve (≈ 220°) is not skin. [`SkinThresholds::estimate`]
//! narrows the box to the skin actually seen in the video (mean ± 3.5 σ of the blob's core),
//! which keeps near-skin clutter out.
//!
//! **Speed**: after the first detection only a window around the last position is processed
//! (the hand moves at most a few centimetres a frame); the full frame only when it is lost.
//!
//! **Table frame**: every blob pixel is mapped through the homography with its area element
//! (the Jacobian of the image → table map), so the centroid and second moments are those of
//! the hand on the table, and the orientation goes through the homography, not the pixels.

use opencv::core::{self, Mat, Rect, Scalar};
use opencv::imgproc;
use opencv::prelude::*;

use super::bare_arm::{bare_skin_mask, BareArm};
use super::calibrate::TableView;
use super::hand_model::{standard_template, HandEstimate, HandTemplate};
use super::moments::PolygonMoments;
use super::sleeve::{ArmPatches, SleeveColour, SleeveLearner};

/// Skin thresholds in OpenCV's 8-bit HSV (H 0–180, S and V 0–255).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkinThresholds {
    /// Lowest hue, OpenCV units (degrees / 2).
    pub h_lo: f64,
    /// Highest hue.
    pub h_hi: f64,
    /// Lowest saturation, 0–255.
    pub s_lo: f64,
    /// Highest saturation.
    pub s_hi: f64,
    /// Lowest value, 0–255.
    pub v_lo: f64,
    /// Highest value.
    pub v_hi: f64,
}

impl Default for SkinThresholds {
    fn default() -> Self {
        SkinThresholds { h_lo: 0.0, h_hi: 18.0, s_lo: 40.0, s_hi: 190.0, v_lo: 70.0, v_hi: 255.0 }
    }
}

impl SkinThresholds {
    fn lower(&self) -> Scalar {
        Scalar::new(self.h_lo, self.s_lo, self.v_lo, 0.0)
    }
    fn upper(&self) -> Scalar {
        Scalar::new(self.h_hi, self.s_hi, self.v_hi, 0.0)
    }

    /// Thresholds fitted to skin samples `[h, s, v]` (OpenCV units): mean ± 3.5 σ per channel,
    /// widened to at least ±4 (H) and ±25 (S, V) for the rim, and kept inside the default box.
    pub fn estimate(samples: &[[f64; 3]]) -> Option<SkinThresholds> {
        if samples.len() < 50 {
            return None;
        }
        let n = samples.len() as f64;
        let mut out = SkinThresholds::default();
        let d = SkinThresholds::default();
        for k in 0..3 {
            let mean = samples.iter().map(|s| s[k]).sum::<f64>() / n;
            let sd = (samples.iter().map(|s| (s[k] - mean).powi(2)).sum::<f64>() / n).sqrt();
            let half = (3.5 * sd).max(if k == 0 { 4.0 } else { 25.0 });
            let (lo, hi) = (mean - half, mean + half);
            match k {
                0 => (out.h_lo, out.h_hi) = (lo.max(d.h_lo), hi.min(d.h_hi)),
                // Low side of S and V: the rim blends with the table; keep the default floor.
                1 => {
                    (out.s_lo, out.s_hi) = (
                        d.s_lo.max(lo - 30.0).min(d.s_lo + 20.0),
                        hi.min(255.0).max(d.s_hi.min(hi)),
                    )
                }
                _ => (out.v_lo, out.v_hi) = ((lo - 30.0).max(d.v_lo), 255.0),
            }
        }
        Some(out)
    }
}

/// Below this mean value (OpenCV's 0–255) a blob of sleeve colour without skin is no sleeve.
/// On 19 tuning demos in H.264, MJPG and JPEG bags and 8 hard ones, sleeve blobs measured
/// 70–87 (a piece in a hard demo's shade 48–49), the blobs tinted into the sleeve's box on
/// black and dark grey objects' faces 30–36 (docs/perception.md).
pub const SLEEVE_MIN_MEAN_V: f64 = 42.0;

/// The blobs of the arm mask `arm` (8-bit, 255 = skin or sleeve) that can be the teacher's
/// arm: those that hold skin (`skin`, 255 = skin) or are as bright as a sleeve on average
/// (`value`: the frame's HSV value channel). A lossy codec (H.264, or JPEG's blocks with the
/// chroma samples repeated) tints blocks of a black or dark grey object's face into the
/// sleeve's colour box, whose value reaches down to 0.1 for a sleeve in shade; as arm they hid
/// part of that object's outline at every key-frame (docs/perception.md).
pub fn arm_blobs(arm: &Mat, skin: &Mat, value: &Mat) -> opencv::Result<Mat> {
    let mut labels = Mat::default();
    let mut stats = Mat::default();
    let mut centroids = Mat::default();
    let n =
        imgproc::connected_components_with_stats_def(arm, &mut labels, &mut stats, &mut centroids)?;
    if n <= 1 {
        return Ok(arm.clone());
    }
    let n = n as usize;
    let (mut has_skin, mut v_sum, mut count) = (vec![false; n], vec![0.0f64; n], vec![0usize; n]);
    let lab: &[i32] = labels.data_typed()?;
    let (sk, val) = (skin.data_bytes()?, value.data_bytes()?);
    for ((l, s), v) in lab.iter().zip(sk).zip(val) {
        let l = *l as usize;
        has_skin[l] |= *s != 0;
        v_sum[l] += *v as f64;
        count[l] += 1;
    }
    let keep: Vec<bool> = (0..n)
        .map(|l| l > 0 && (has_skin[l] || v_sum[l] >= SLEEVE_MIN_MEAN_V * count[l] as f64))
        .collect();
    if keep.iter().skip(1).all(|k| *k) {
        return Ok(arm.clone());
    }
    let mut out = Mat::zeros(arm.rows(), arm.cols(), core::CV_8U)?.to_mat()?;
    let o = out.data_bytes_mut()?;
    for (px, l) in o.iter_mut().zip(lab) {
        if keep[*l as usize] {
            *px = 255;
        }
    }
    Ok(out)
}

/// The hand as seen in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandView {
    /// Moments of the blob (palm, fingers, thumb; wrist cut off) in the table frame.
    pub moments: PolygonMoments,
    /// Principal axis of the blob, signed towards the fingers, radians (table frame).
    pub axis: f64,
    /// The pose through the hand model, with the size measured in this frame.
    pub estimate: HandEstimate,
    /// Blob size, pixels.
    pub pixels: usize,
    /// Bounding box of the blob in the image (x, y, w, h), pixels.
    pub bbox: [i32; 4],
    /// Mean HSV of the blob's pixels (OpenCV units), for threshold estimation.
    pub mean_hsv: [f64; 3],
}

/// Pixel (`u` column, `v` row) mapped by the image → table homography `hm` (of determinant
/// `det`): the table point (metres) and the table area the pixel covers (m²), the weight of a
/// blob's moments.
#[inline]
fn table_element(hm: &nalgebra::Matrix3<f64>, det: f64, u: f64, v: f64) -> [f64; 3] {
    let wq = hm[(2, 0)] * u + hm[(2, 1)] * v + hm[(2, 2)];
    let x = (hm[(0, 0)] * u + hm[(0, 1)] * v + hm[(0, 2)]) / wq;
    let y = (hm[(1, 0)] * u + hm[(1, 1)] * v + hm[(1, 2)]) / wq;
    [x, y, det / wq.abs().powi(3)]
}

/// A frame-to-frame hand tracker.
pub struct HandTracker {
    view: TableView,
    template: HandTemplate,
    /// The skin thresholds in use.
    pub skin: SkinThresholds,
    /// The sleeve's colour box: the world's until the video's own is learned
    /// ([`super::sleeve`]).
    pub sleeve: SleeveColour,
    /// Whether [`HandTracker::sleeve`] was learned from this video.
    pub sleeve_learned: bool,
    learner: SleeveLearner,
    last_px: Option<[f64; 2]>,
    last_axis: Option<f64>,
    /// Half-size of the search window around the last position, pixels.
    pub window: i32,
    /// Smallest blob taken as the hand, pixels.
    pub min_pixels: usize,
    /// Smallest blob taken as the hand, as a fraction of the model hand's area on the table.
    pub min_area_fraction: f64,
    hsv: Mat,
    mask: Mat,
    tmp: Mat,
    kernel: Mat,
    labels: Mat,
    stats: Mat,
    cents: Mat,
    pts: Vec<[f64; 3]>,
    /// Samples of skin colour collected from tracked blobs (OpenCV HSV), for re-estimation.
    pub samples: Vec<[f64; 3]>,
    /// The bare-arm finder ([`super::bare_arm`]) when the video is a real camera's, not the
    /// world's ([`HandTracker::for_bare_arm`]).
    bare: Option<BareArm>,
}

impl HandTracker {
    /// A tracker for images seen through `view`.
    pub fn new(view: TableView) -> opencv::Result<HandTracker> {
        Ok(HandTracker {
            view,
            template: *standard_template(),
            skin: SkinThresholds::default(),
            sleeve: SleeveColour::default(),
            sleeve_learned: false,
            learner: SleeveLearner::default(),
            last_px: None,
            last_axis: None,
            window: 130,
            min_pixels: 300,
            min_area_fraction: 0.45,
            hsv: Mat::default(),
            mask: Mat::default(),
            tmp: Mat::default(),
            kernel: imgproc::get_structuring_element_def(
                imgproc::MORPH_ELLIPSE,
                core::Size::new(3, 3),
            )?,
            labels: Mat::default(),
            stats: Mat::default(),
            cents: Mat::default(),
            pts: Vec::new(),
            samples: Vec::new(),
            bare: None,
        })
    }

    /// A tracker for a real camera's video of a bare arm ([`super::bare_arm`]): the arm may
    /// reach the image border and skin-coloured things that do not move may be in view.
    pub fn for_bare_arm(view: TableView) -> opencv::Result<HandTracker> {
        let mut t = HandTracker::new(view)?;
        t.bare = Some(BareArm::default());
        Ok(t)
    }

    /// The tracker for a video whose first frame is `frame`: the world's (a sleeved teacher
    /// at a table with calibration markers) where at least 4 of `calib`'s markers are seen in
    /// it, else one for a real camera's bare arm ([`HandTracker::for_bare_arm`]): no markers
    /// means not the world's table, so not its sleeved teacher either.
    pub fn for_first_frame(
        frame: &Mat,
        calib: &mimesis_core::scene::Calibration,
        view: TableView,
    ) -> Result<HandTracker, super::calibrate::CalibrateError> {
        let markers = super::calibrate::find_markers(frame, calib, &view)?;
        Ok(if markers.found.iter().flatten().count() < 4 {
            HandTracker::for_bare_arm(view)?
        } else {
            HandTracker::new(view)?
        })
    }

    /// Forgets the last position (the next frame is searched whole).
    pub fn reset(&mut self) {
        self.last_px = None;
        self.last_axis = None;
        if let Some(b) = &mut self.bare {
            b.reset();
        }
    }

    /// Finds the hand in a BGR frame; `None` when no skin blob of hand size is there.
    pub fn track(&mut self, frame: &Mat) -> opencv::Result<Option<HandView>> {
        if self.bare.is_some() {
            return self.track_bare(frame);
        }
        let (w, h) = (frame.cols(), frame.rows());
        if let Some(p) = self.last_px {
            let r = self.window;
            let x0 = (p[0] as i32 - r).clamp(0, w - 1);
            let y0 = (p[1] as i32 - r).clamp(0, h - 1);
            let x1 = (p[0] as i32 + r).clamp(0, w);
            let y1 = (p[1] as i32 + r).clamp(0, h);
            if x1 - x0 > 8 && y1 - y0 > 8 {
                let rect = Rect::new(x0, y0, x1 - x0, y1 - y0);
                if let Some(v) = self.track_in(frame, rect)? {
                    // A blob cut by the window's edge (not the image's) may be incomplete.
                    let b = v.bbox;
                    let cut = (b[0] <= x0 && x0 > 0)
                        || (b[1] <= y0 && y0 > 0)
                        || (b[0] + b[2] >= x1 && x1 < w)
                        || (b[1] + b[3] >= y1 && y1 < h);
                    if !cut {
                        return Ok(Some(v));
                    }
                }
            }
        }
        let full = Rect::new(0, 0, w, h);
        let v = self.track_in(frame, full)?;
        if v.is_none() {
            self.reset();
        }
        Ok(v)
    }

    /// [`HandTracker::track`] on a bare arm: the hand cut off the arm in pixels
    /// ([`BareArm::find`]), its pixels mapped to the table; the direction from where the arm
    /// enters to its tip is the hand's.
    fn track_bare(&mut self, frame: &Mat) -> opencv::Result<Option<HandView>> {
        imgproc::cvt_color_def(frame, &mut self.hsv, imgproc::COLOR_BGR2HSV)?;
        bare_skin_mask(&self.hsv, &mut self.tmp)?;
        imgproc::morphology_ex_def(&self.tmp, &mut self.mask, imgproc::MORPH_OPEN, &self.kernel)?;
        let Some(bare) = self.bare.as_mut() else { return Ok(None) };
        let Some(found) = bare.find(frame, &self.mask)? else { return Ok(None) };
        let hm = self.view.image_to_table.h;
        let det = hm.determinant().abs();
        self.pts.clear();
        let hsv = self.hsv.data_bytes()?;
        let cols = self.hsv.cols() as usize;
        let mut hsv_sum = [0.0f64; 3];
        let (mut lo, mut hi) = ([i32::MAX; 2], [i32::MIN; 2]);
        for p in &found.pixels {
            self.pts.push(table_element(&hm, det, p[0] as f64, p[1] as f64));
            let idx = p[1] as usize * cols + p[0] as usize;
            for k in 0..3 {
                hsv_sum[k] += hsv[3 * idx + k] as f64;
            }
            for k in 0..2 {
                (lo[k], hi[k]) = (lo[k].min(p[k]), hi[k].max(p[k]));
            }
        }
        let npx = self.pts.len();
        let Some(mom) = weighted_moments(&self.pts, |_| true) else { return Ok(None) };
        let (Some(c), Some(tip)) =
            (self.view.to_table(found.centre), self.view.to_table(found.tip))
        else {
            return Ok(None);
        };
        let from = found.entry.and_then(|e| self.view.to_table(e)).unwrap_or([mom.cx, mom.cy]);
        let axis = if (tip[0] - from[0]).hypot(tip[1] - from[1]) > 1e-9 {
            (tip[1] - from[1]).atan2(tip[0] - from[0])
        } else {
            mom.orientation()
        };
        let scale = (mom.area / self.template.area).sqrt();
        self.last_px = Some(found.centre);
        self.last_axis = Some(axis);
        Ok(Some(HandView {
            moments: mom,
            axis,
            estimate: HandEstimate { x: c[0], y: c[1], theta: axis, scale },
            pixels: npx,
            bbox: [lo[0], lo[1], hi[0] - lo[0] + 1, hi[1] - lo[1] + 1],
            mean_hsv: [0, 1, 2].map(|k| hsv_sum[k] / npx.max(1) as f64),
        }))
    }

    fn track_in(&mut self, frame: &Mat, rect: Rect) -> opencv::Result<Option<HandView>> {
        let roi = Mat::roi(frame, rect)?;
        imgproc::cvt_color_def(&roi, &mut self.hsv, imgproc::COLOR_BGR2HSV)?;
        core::in_range(&self.hsv, &self.skin.lower(), &self.skin.upper(), &mut self.tmp)?;
        if self.sleeve_learned {
            // A red or brown sleeve can reach into the skin's box where its value is high.
            let mut sl = Mat::default();
            self.sleeve.mask(&self.hsv, &mut sl)?;
            let mut not_sl = Mat::default();
            core::bitwise_not_def(&sl, &mut not_sl)?;
            let skin = self.tmp.clone();
            core::bitwise_and_def(&skin, &not_sl, &mut self.tmp)?;
        }
        imgproc::morphology_ex_def(&self.tmp, &mut self.mask, imgproc::MORPH_OPEN, &self.kernel)?;
        let n = imgproc::connected_components_with_stats(
            &self.mask,
            &mut self.labels,
            &mut self.stats,
            &mut self.cents,
            8,
            core::CV_32S,
        )?;
        let mut best = (0, 0);
        for l in 1..n {
            let a = *self.stats.at_2d::<i32>(l, imgproc::CC_STAT_AREA)?;
            if a > best.1 {
                best = (l, a);
            }
        }
        if (best.1 as usize) < self.min_pixels {
            return Ok(None);
        }
        let l = best.0;
        let bx = *self.stats.at_2d::<i32>(l, imgproc::CC_STAT_LEFT)?;
        let by = *self.stats.at_2d::<i32>(l, imgproc::CC_STAT_TOP)?;
        let bw = *self.stats.at_2d::<i32>(l, imgproc::CC_STAT_WIDTH)?;
        let bh = *self.stats.at_2d::<i32>(l, imgproc::CC_STAT_HEIGHT)?;
        // Blob pixels on the table, with their area elements; mean colour on the way.
        let hm = self.view.image_to_table.h;
        let det = hm.determinant().abs();
        self.pts.clear();
        let labels = self.labels.data_typed::<i32>()?;
        let hsv = self.hsv.data_bytes()?;
        let cols = self.labels.cols() as usize;
        let mut hsv_sum = [0.0f64; 3];
        for r in by..by + bh {
            let row = r as usize * cols;
            let v = (r + rect.y) as f64;
            for c in bx..bx + bw {
                let idx = row + c as usize;
                if labels[idx] != l {
                    continue;
                }
                self.pts.push(table_element(&hm, det, (c + rect.x) as f64, v));
                for k in 0..3 {
                    hsv_sum[k] += hsv[3 * idx + k] as f64;
                }
            }
        }
        let npx = self.pts.len();
        let mean_hsv = [hsv_sum[0] / npx as f64, hsv_sum[1] / npx as f64, hsv_sum[2] / npx as f64];
        let all = weighted_moments(&self.pts, |_| true)
            .ok_or_else(|| opencv::Error::new(core::StsError, "hand blob with no area"))?;
        // A skin-coloured blob much smaller than a hand (a fragment of it at the image's
        // edge, or skin-coloured clutter on the table) is not the hand.
        if all.area < self.min_area_fraction * self.template.area {
            return Ok(None);
        }
        let mut axis = all.orientation();
        // The sleeve near the blob (on the table): the fingers point away from it. While its
        // colour is being learned and the box in use sees none, the end of the blob the arm
        // leaves from says where it is.
        let mut sleeve = None;
        if !self.learner.done() {
            let patches = self.arm_patches(frame, rect, &all, axis)?;
            // The sleeve's box in use sees the sleeve first; else a point 10 cm from the
            // centroid towards the arm's end.
            sleeve = self.sleeve_centroid(rect, [bx, by, bw, bh])?;
            let (side, learned) = self.learner.add(&patches, mean_hsv, sleeve.is_some());
            let toward = side.map(|s| if s == 0 { 1.0 } else { -1.0 });
            if let (None, Some(t)) = (sleeve, toward) {
                sleeve = Some([all.cx + t * 0.1 * axis.cos(), all.cy + t * 0.1 * axis.sin()]);
            }
            // The box must not hold the table's colour: where the blob's axis misleads, the
            // patches beside it can lie on the arm and the "arm" patch on the table.
            if let (Some(Some(box_)), Some(_)) = (learned, toward) {
                if !box_.contains(super::sleeve::table_colour(frame, &self.view)?) {
                    self.sleeve = box_;
                    self.sleeve_learned = true;
                }
            }
        }
        if sleeve.is_none() {
            sleeve = self.sleeve_centroid(rect, [bx, by, bw, bh])?;
        }
        axis = signed_axis(axis, &all, sleeve, self.last_axis);
        let mut est = self.template.pose(&all, axis, None);
        let mut mom = all;
        // Cut the bare wrist (skin behind the palm) and re-measure, a few times.
        for _ in 0..3 {
            let (s, c) = est.theta.sin_cos();
            let back = self.template.back * est.scale;
            let (px, py) = (est.x, est.y);
            let Some(m) =
                weighted_moments(&self.pts, |p| (p[0] - px) * c + (p[1] - py) * s >= -back)
            else {
                break;
            };
            mom = m;
            let ax = m.orientation();
            // Keep the sign next to the current estimate.
            let ax =
                if mimesis_core::geom::wrap_angle(ax - axis).abs() > std::f64::consts::FRAC_PI_2 {
                    mimesis_core::geom::wrap_angle(ax + std::f64::consts::PI)
                } else {
                    ax
                };
            axis = ax;
            est = self.template.pose(&mom, axis, None);
        }
        // The palm: the centroid of the skin inside the palm's box, re-centred a few times
        // (mean shift). The palm is symmetric, so this leans little on the fingers, whose
        // rendered width (rims, blur) would bias the whole blob's centroid.
        let k = est.scale;
        let pb = self.template.palm_box;
        let (ulo, uhi, hw) = (pb[0] * k, pb[1] * k, pb[2] * k);
        for _ in 0..5 {
            let (s, c) = est.theta.sin_cos();
            let (px, py) = (est.x, est.y);
            let inside = |p: &[f64; 3]| {
                let (dx, dy) = (p[0] - px, p[1] - py);
                let u = dx * c + dy * s;
                u >= ulo && u <= uhi && (-dx * s + dy * c).abs() <= hw
            };
            let Some(m) = weighted_moments(&self.pts, inside) else { break };
            let (du, dv) = (self.template.box_offset[0] * k, self.template.box_offset[1] * k);
            est.x = m.cx - (c * du - s * dv);
            est.y = m.cy - (s * du + c * dv);
        }
        if let Some(p) = self.view.to_image([mom.cx, mom.cy]) {
            self.last_px = Some(p);
        }
        self.last_axis = Some(axis);
        Ok(Some(HandView {
            moments: mom,
            axis,
            estimate: est,
            pixels: npx,
            bbox: [bx + rect.x, by + rect.y, bw, bh],
            mean_hsv,
        }))
    }

    /// The pixels beyond the blob's two ends along `axis` (table frame, radians) and beside
    /// it, where they lie in `rect` ([`ArmPatches`]): the ends' patches from 0.8 to 2.8 cm
    /// beyond the blob (clear of the skin's rim), 2.4 cm wide; the sides' from 1.5 to 2.5 cm.
    fn arm_patches(
        &self,
        frame: &Mat,
        rect: Rect,
        c: &PolygonMoments,
        axis: f64,
    ) -> opencv::Result<ArmPatches> {
        let (sn, cs) = axis.sin_cos();
        let (u, n) = ([cs, sn], [-sn, cs]);
        let (mut t_hi, mut t_lo, mut l_hi, mut l_lo) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for p in &self.pts {
            let (dx, dy) = (p[0] - c.cx, p[1] - c.cy);
            let (t, l) = (dx * u[0] + dy * u[1], dx * n[0] + dy * n[1]);
            (t_hi, t_lo, l_hi, l_lo) = (t_hi.max(t), t_lo.min(t), l_hi.max(l), l_lo.min(l));
        }
        let mut out = ArmPatches::default();
        let take = |t: f64, l: f64| -> opencv::Result<Option<([f64; 3], [f64; 3])>> {
            let q = [c.cx + t * u[0] + l * n[0], c.cy + t * u[1] + l * n[1]];
            let Some(px) = self.view.to_image(q) else { return Ok(None) };
            let (x, y) = (px[0].round() as i32, px[1].round() as i32);
            if x < rect.x || y < rect.y || x >= rect.x + rect.width || y >= rect.y + rect.height {
                return Ok(None);
            }
            let b = frame.at_2d::<core::Vec3b>(y, x)?;
            let h = self.hsv.at_2d::<core::Vec3b>(y - rect.y, x - rect.x)?;
            let f = |v: &core::Vec3b| [v[0] as f64, v[1] as f64, v[2] as f64];
            Ok(Some((f(b), f(h))))
        };
        for i in 0..6 {
            let d = 0.008 + 0.004 * i as f64;
            for j in -3..=3 {
                let l = 0.004 * j as f64;
                out.ends[0].extend(take(t_hi + d, l)?);
                out.ends[1].extend(take(t_lo - d, l)?);
            }
        }
        for i in 0..3 {
            let d = 0.015 + 0.005 * i as f64;
            for j in -2..=2 {
                let t = 0.01 * j as f64;
                out.sides.extend(take(t, l_hi + d)?);
                out.sides.extend(take(t, l_lo - d)?);
            }
        }
        Ok(out)
    }

    /// Centroid (table frame) of the sleeve pixels in a band around the blob's box.
    fn sleeve_centroid(&mut self, rect: Rect, b: [i32; 4]) -> opencv::Result<Option<[f64; 2]>> {
        let pad = 25;
        let (x0, y0) = ((b[0] - pad).max(0), (b[1] - pad).max(0));
        let x1 = (b[0] + b[2] + pad).min(rect.width);
        let y1 = (b[1] + b[3] + pad).min(rect.height);
        let sub = Mat::roi(&self.hsv, Rect::new(x0, y0, x1 - x0, y1 - y0))?;
        let mut m = Mat::default();
        self.sleeve.mask(&sub, &mut m)?;
        let mo = imgproc::moments(&m, true)?;
        if mo.m00 < 40.0 {
            return Ok(None);
        }
        let u = mo.m10 / mo.m00 + (x0 + rect.x) as f64;
        let v = mo.m01 / mo.m00 + (y0 + rect.y) as f64;
        Ok(self.view.to_table([u, v]))
    }
}

/// The principal axis `axis` (defined modulo π) signed towards the fingers: away from the
/// sleeve when it is seen, else next to the previous frame's direction.
fn signed_axis(axis: f64, c: &PolygonMoments, sleeve: Option<[f64; 2]>, prev: Option<f64>) -> f64 {
    let (s, co) = axis.sin_cos();
    let forward = match sleeve {
        Some(sv) if (sv[0] - c.cx).hypot(sv[1] - c.cy) > 0.02 => {
            (c.cx - sv[0]) * co + (c.cy - sv[1]) * s >= 0.0
        }
        _ => !prev.is_some_and(|p| {
            mimesis_core::geom::wrap_angle(axis - p).abs() > std::f64::consts::FRAC_PI_2
        }),
    };
    if forward {
        axis
    } else {
        mimesis_core::geom::wrap_angle(axis + std::f64::consts::PI)
    }
}

/// Area-weighted moments of table points `[x, y, dA]` passing `keep`.
fn weighted_moments(pts: &[[f64; 3]], keep: impl Fn(&[f64; 3]) -> bool) -> Option<PolygonMoments> {
    let first = pts.first()?;
    let (ox, oy) = (first[0], first[1]);
    let (mut s, mut sx, mut sy, mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in pts.iter().filter(|p| keep(p)) {
        let (x, y, w) = (p[0] - ox, p[1] - oy, p[2]);
        s += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
        syy += w * y * y;
    }
    if s <= 0.0 {
        return None;
    }
    let (cx, cy) = (sx / s, sy / s);
    Some(PolygonMoments {
        area: s,
        cx: cx + ox,
        cy: cy + oy,
        mu20: sxx / s - cx * cx,
        mu11: sxy / s - cx * cy,
        mu02: syy / s - cy * cy,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use opencv::core::CV_8U;

    fn rect(m: &mut Mat, x: i32, y: i32, w: i32, h: i32, v: f64) {
        let mut roi = Mat::roi_mut(m, Rect::new(x, y, w, h)).unwrap();
        roi.set_to_def(&Scalar::all(v)).unwrap();
    }

    #[test]
    fn a_dark_blob_of_sleeve_colour_without_skin_is_no_arm() {
        let zeros = || Mat::zeros(60, 80, CV_8U).unwrap().to_mat().unwrap();
        let (mut arm, mut skin, mut value) = (zeros(), zeros(), zeros());
        // A sleeve (value 75), a dark object's tinted face (32), and a dark blob holding skin.
        rect(&mut arm, 0, 0, 30, 20, 255.0);
        rect(&mut value, 0, 0, 30, 20, 75.0);
        rect(&mut arm, 40, 30, 8, 8, 255.0);
        rect(&mut value, 40, 30, 8, 8, 32.0);
        rect(&mut arm, 60, 40, 10, 10, 255.0);
        rect(&mut value, 60, 40, 10, 10, 30.0);
        rect(&mut skin, 62, 42, 3, 3, 255.0);
        let kept = arm_blobs(&arm, &skin, &value).unwrap();
        let at = |x: i32, y: i32| *kept.at_2d::<u8>(y, x).unwrap();
        assert_eq!(at(10, 10), 255, "the sleeve stays");
        assert_eq!(at(44, 34), 0, "the dark face goes");
        assert_eq!(at(65, 45), 255, "a blob with skin stays");
        // Nothing to drop: the mask itself.
        let (mut only, mut v) = (zeros(), zeros());
        rect(&mut only, 0, 0, 30, 20, 255.0);
        rect(&mut v, 0, 0, 30, 20, 75.0);
        let same = arm_blobs(&only, &zeros(), &v).unwrap();
        assert_eq!(same.data_bytes().unwrap(), only.data_bytes().unwrap());
    }
}
