//! The hand of a bare arm in a real camera's video: which skin-coloured blob is the arm, and
//! where along it the hand is. The world's teacher wears a sleeve, so its skin blob is the
//! hand and wrist alone; a real one shows a bare forearm reaching the image border, and the
//! room holds other skin-coloured things (a tablecloth, wood, another person's knee) that do
//! not move.
//!
//! Per frame, in pixels (u = column, v = row):
//! - **Skin** ([`BARE_SKIN`]): a wider box than the world's, hue from 300° through 0° to 40°
//!   (a real camera's white balance puts pale skin in bright light on pink), saturation from
//!   0.07 (pale skin in sunlight), at most 0.47 (the object the hand moves is often a more
//!   saturated red or orange).
//! - **Still skin is background**: a pixel that stays skin and whose grey level changes by
//!   less than [`STILL_GREY`] from frame to frame for more than [`STATIC_FRAMES`] frames is
//!   taken out, except within [`PROTECT_PX`] of the hand's last place (the hand rests too).
//! - **Which blob**: while the hand is tracked, the largest blob reaching within the gating
//!   radius [`GATE_PX`] of its last place (growing by [`GATE_GROWTH_PX`] per frame it is lost);
//!   before the first lock, the only blob, or the one most changed since the first frame
//!   (at least [`MIN_CHANGED_PX`] pixels, counted twice for a blob that touches the image
//!   border, where an arm enters): the arm moves, the room does not.
//! - **The hand on the arm** (cut by shape, not by a sleeve's colour): the arm enters at the
//!   image border; the hand is its far end. The tip is the blob pixel farthest from the mean
//!   of its border pixels (the last such mean while the blob does not touch the border),
//!   looked for within [`REACH_PX`] of the hand's last place once tracked (so a skin-coloured
//!   region that joins the blob elsewhere cannot pull it away); the hand is the blob within
//!   [`HAND_WIDTHS`] widths of the tip, the width being twice the distance transform's
//!   maximum (the palm's or the forearm's, whichever is wider); its centre is the centroid.
//!
//! Measured on a real video (docs/perception.md, "A real camera's video of a bare-armed
//! hand").

use opencv::core::{self, Mat, Scalar};
use opencv::imgproc;
use opencv::prelude::*;

/// The bare-arm skin box in OpenCV's 8-bit HSV, as two boxes `(lo, hi)` (the hue wraps
/// through 0): hue 300–360° and 0–40°, saturation 18–120 (0.07–0.47), value 70–255.
pub const BARE_SKIN: [([f64; 3], [f64; 3]); 2] =
    [([0.0, 18.0, 70.0], [20.0, 120.0, 255.0]), ([150.0, 18.0, 70.0], [180.0, 120.0, 255.0])];
/// Largest frame-to-frame change of a pixel's (5 × 5 blurred) grey level that counts as still.
pub const STILL_GREY: i16 = 6;
/// Frames a skin pixel must stay still before it is background (1.5 s at 30 fps).
pub const STATIC_FRAMES: u16 = 45;
/// Still skin this close to the hand's last place (pixels) never becomes background.
pub const PROTECT_PX: f64 = 100.0;
/// Gating radius around the hand's last place, pixels.
pub const GATE_PX: f64 = 60.0;
/// Growth of the gate per frame the hand is lost, pixels.
pub const GATE_GROWTH_PX: f64 = 10.0;
/// Grey-level change since the first frame that marks a pixel as changed.
pub const CHANGED_GREY: i16 = 20;
/// Fewest changed pixels of the blob taken first when several are there.
pub const MIN_CHANGED_PX: usize = 500;
/// Smallest blob looked at, pixels.
pub const MIN_BLOB_PX: i32 = 300;
/// How far from the hand's last place the tip is looked for once tracked, pixels.
pub const REACH_PX: f64 = 60.0;
/// The hand: the blob within this many arm widths of the tip.
pub const HAND_WIDTHS: f64 = 1.6;

/// The hand found on a bare arm in one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BareHand {
    /// The hand's pixels `[u, v]` (the blob within [`HAND_WIDTHS`] widths of the tip).
    pub pixels: Vec<[i32; 2]>,
    /// The hand's centre, pixels.
    pub centre: [f64; 2],
    /// The tip (the end away from where the arm enters), pixels.
    pub tip: [f64; 2],
    /// Where the arm enters the image (the mean of its border pixels), pixels; `None` when
    /// the blob has never touched the border.
    pub entry: Option<[f64; 2]>,
}

/// The state of a bare-arm hand finder over the frames of one video.
#[derive(Default)]
pub struct BareArm {
    age: Vec<u16>,
    prev: Option<Mat>,
    first: Option<Mat>,
    last: Option<[f64; 2]>,
    lost: u32,
    entry: Option<[f64; 2]>,
}

/// Marks with 255 the pixels of an 8-bit HSV image in [`BARE_SKIN`].
pub fn bare_skin_mask(hsv: &Mat, out: &mut Mat) -> opencv::Result<()> {
    let mut parts = [Mat::default(), Mat::default()];
    for (p, (lo, hi)) in parts.iter_mut().zip(BARE_SKIN) {
        core::in_range(
            hsv,
            &Scalar::new(lo[0], lo[1], lo[2], 0.0),
            &Scalar::new(hi[0], hi[1], hi[2], 0.0),
            p,
        )?;
    }
    core::bitwise_or_def(&parts[0], &parts[1], out)
}

impl BareArm {
    /// Forgets the hand's place (the whole frame is searched again).
    pub fn reset(&mut self) {
        self.last = None;
        self.lost = 0;
    }

    /// Finds the hand in a BGR frame whose skin mask (8-bit, 255 = skin, opened) is `skin`.
    /// A mask of another size than the frame, or a frame that is not 8-bit BGR, is an error.
    pub fn find(&mut self, frame: &Mat, skin: &Mat) -> opencv::Result<Option<BareHand>> {
        let (w, h) = (frame.cols(), frame.rows());
        if (skin.cols(), skin.rows()) != (w, h)
            || skin.typ() != core::CV_8UC1
            || frame.typ() != core::CV_8UC3
        {
            return Err(opencv::Error::new(
                core::StsUnmatchedSizes,
                format!(
                    "bare-arm tracking needs an 8-bit BGR frame and an 8-bit mask of its size: frame {w}x{h}, mask {}x{}",
                    skin.cols(),
                    skin.rows()
                ),
            ));
        }
        let n = (w * h) as usize;
        let mut grey = Mat::default();
        imgproc::cvt_color_def(frame, &mut grey, imgproc::COLOR_BGR2GRAY)?;
        let mut blur = Mat::default();
        imgproc::gaussian_blur_def(&grey, &mut blur, core::Size::new(5, 5), 0.0)?;
        if self.age.len() != n {
            self.age = vec![0; n];
            self.prev = None;
            self.first = None;
        }
        let g = blur.data_bytes()?;
        let sk = skin.data_bytes()?;
        // Age the still skin; take out the old.
        let mut cand = skin.try_clone()?;
        {
            let prev = self.prev.as_ref().map(|p| p.data_bytes()).transpose()?;
            let c = cand.data_bytes_mut()?;
            for i in 0..n {
                let still = prev.map_or(true, |p| (g[i] as i16 - p[i] as i16).abs() < STILL_GREY);
                self.age[i] = if sk[i] != 0 && still { self.age[i].saturating_add(1) } else { 0 };
                if self.age[i] > STATIC_FRAMES {
                    c[i] = 0;
                }
            }
        }
        if self.first.is_none() {
            self.first = Some(blur.clone());
        }
        // What changed since the first frame picks the first lock only.
        let changed = match (&self.first, self.last) {
            (Some(first), None) => Some(
                g.iter()
                    .zip(first.data_bytes()?)
                    .map(|(a, b)| (*a as i16 - *b as i16).abs() > CHANGED_GREY)
                    .collect::<Vec<_>>(),
            ),
            _ => None,
        };
        self.prev = Some(blur);
        let kernel =
            imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(3, 3))?;
        let mut opened = Mat::default();
        imgproc::morphology_ex_def(&cand, &mut opened, imgproc::MORPH_OPEN, &kernel)?;
        let (mut labels, mut stats, mut cents) = (Mat::default(), Mat::default(), Mat::default());
        let nl = imgproc::connected_components_with_stats(
            &opened,
            &mut labels,
            &mut stats,
            &mut cents,
            8,
            core::CV_32S,
        )?;
        let lab: &[i32] = labels.data_typed()?;
        // Per blob: its pixels, changed count, and distance of its nearest pixel to the hand.
        let mut area = vec![0usize; nl as usize];
        let mut n_changed = vec![0usize; nl as usize];
        let mut nearest = vec![f64::INFINITY; nl as usize];
        let mut border = vec![false; nl as usize];
        for (i, l) in lab.iter().enumerate() {
            let l = *l as usize;
            if l == 0 {
                continue;
            }
            area[l] += 1;
            let (u, v) = (i as i32 % w, i as i32 / w);
            border[l] |= u <= 1 || v <= 1 || u >= w - 2 || v >= h - 2;
            if changed.as_ref().is_some_and(|c| c[i]) {
                n_changed[l] += 1;
            }
            if let Some(p) = self.last {
                nearest[l] = nearest[l].min((u as f64 - p[0]).hypot(v as f64 - p[1]));
            }
        }
        let big: Vec<usize> =
            (1..nl as usize).filter(|&l| area[l] >= MIN_BLOB_PX as usize).collect();
        let chosen = if self.last.is_some() {
            let gate = GATE_PX + GATE_GROWTH_PX * self.lost as f64;
            big.iter().copied().filter(|&l| nearest[l] <= gate).max_by_key(|&l| area[l])
        } else if big.len() == 1 {
            Some(big[0])
        } else {
            big.iter()
                .copied()
                .filter(|&l| n_changed[l] >= MIN_CHANGED_PX)
                .max_by_key(|&l| n_changed[l] * if border[l] { 2 } else { 1 })
        };
        let Some(l) = chosen else {
            self.lost += 1;
            return Ok(None);
        };
        self.lost = 0;
        // The blob's pixels and its border pixels.
        let mut px: Vec<[i32; 2]> = Vec::with_capacity(area[l]);
        let (mut bs, mut bn) = ([0.0f64; 2], 0usize);
        for (i, li) in lab.iter().enumerate() {
            if *li as usize != l {
                continue;
            }
            let (u, v) = (i as i32 % w, i as i32 / w);
            px.push([u, v]);
            if u <= 1 || v <= 1 || u >= w - 2 || v >= h - 2 {
                bs[0] += u as f64;
                bs[1] += v as f64;
                bn += 1;
            }
        }
        if bn >= 5 {
            self.entry = Some([bs[0] / bn as f64, bs[1] / bn as f64]);
        }
        let mut blob = Mat::zeros(h, w, core::CV_8U)?.to_mat()?;
        {
            let b = blob.data_bytes_mut()?;
            for p in &px {
                b[(p[1] * w + p[0]) as usize] = 255;
            }
        }
        let mut dist = Mat::default();
        imgproc::distance_transform_def(&blob, &mut dist, imgproc::DIST_L2, 5)?;
        let mut max_dt = 0.0;
        core::min_max_loc(&dist, None, Some(&mut max_dt), None, None, &core::no_array())?;
        let width = 2.0 * max_dt;
        let centre_of = |sel: &mut dyn Iterator<Item = &[i32; 2]>| {
            let (mut s, mut k) = ([0.0f64; 2], 0usize);
            for p in sel {
                s[0] += p[0] as f64;
                s[1] += p[1] as f64;
                k += 1;
            }
            (k > 0).then(|| [s[0] / k as f64, s[1] / k as f64])
        };
        let (tip, pixels) = match self.entry {
            Some(e) => {
                let reach = |p: &[i32; 2]| match self.last {
                    Some(q) => (p[0] as f64 - q[0]).hypot(p[1] as f64 - q[1]) <= REACH_PX,
                    None => true,
                };
                let far = |p: &[i32; 2]| (p[0] as f64 - e[0]).hypot(p[1] as f64 - e[1]);
                let tip = px
                    .iter()
                    .filter(|p| reach(p))
                    .max_by(|a, b| far(a).total_cmp(&far(b)))
                    .or_else(|| px.iter().max_by(|a, b| far(a).total_cmp(&far(b))))
                    .copied()
                    .expect("a blob has pixels");
                let t = [tip[0] as f64, tip[1] as f64];
                let hand: Vec<[i32; 2]> = px
                    .iter()
                    .copied()
                    .filter(|p| {
                        (p[0] as f64 - t[0]).hypot(p[1] as f64 - t[1]) <= HAND_WIDTHS * width
                    })
                    .collect();
                (t, hand)
            }
            None => {
                let c = centre_of(&mut px.iter()).expect("a blob has pixels");
                (c, px)
            }
        };
        let centre = centre_of(&mut pixels.iter()).expect("the tip is in the hand");
        // Keep the hand's surroundings from turning into background while it rests.
        for (i, a) in self.age.iter_mut().enumerate() {
            let (u, v) = ((i as i32 % w) as f64, (i as i32 / w) as f64);
            if lab[i] as usize == l && (u - centre[0]).hypot(v - centre[1]) <= PROTECT_PX {
                *a = 0;
            }
        }
        self.last = Some(centre);
        Ok(Some(BareHand { pixels, centre, tip, entry: self.entry }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use opencv::core::{Rect, CV_8UC3};

    /// A 200 × 160 grey frame with a still skin-coloured patch, and an arm entering at the
    /// left border whose hand (a 40 px square at its end) is at column `reach`.
    fn frame(reach: i32) -> Mat {
        let mut m = Mat::new_rows_cols_with_default(160, 200, CV_8UC3, Scalar::all(100.0)).unwrap();
        // Pale skin on pink (OpenCV HSV ≈ 172, 49, 210), as a real camera shows it.
        let skin = Scalar::new(180.0, 170.0, 210.0, 0.0);
        for r in [
            Rect::new(130, 110, 50, 40),
            Rect::new(0, 40, reach - 20, 24),
            Rect::new(reach - 20, 32, 40, 40),
        ] {
            Mat::roi_mut(&mut m, r).unwrap().set_to_def(&skin).unwrap();
        }
        m
    }

    #[test]
    fn the_hand_is_the_moving_arm_s_far_end_not_the_still_patch() {
        let mut arm = BareArm::default();
        let kernel =
            imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(3, 3))
                .unwrap();
        let mut last = None;
        for k in 0..40 {
            let reach = 60 + k;
            let f = frame(reach);
            let (mut hsv, mut skin, mut open) = (Mat::default(), Mat::default(), Mat::default());
            imgproc::cvt_color_def(&f, &mut hsv, imgproc::COLOR_BGR2HSV).unwrap();
            bare_skin_mask(&hsv, &mut skin).unwrap();
            imgproc::morphology_ex_def(&skin, &mut open, imgproc::MORPH_OPEN, &kernel).unwrap();
            last = arm.find(&f, &open).unwrap().map(|h| (reach, h));
        }
        let (reach, hand) = last.expect("the arm is found once it has moved");
        // The hand square's centre is (reach, 52); the arm enters at the left border.
        assert!(
            (hand.centre[0] - reach as f64).abs() < 20.0 && (hand.centre[1] - 52.0).abs() < 10.0,
            "{:?} for a hand at ({reach}, 52)",
            hand.centre
        );
        assert!(hand.tip[0] > reach as f64 + 10.0, "{:?}", hand.tip);
        assert!(hand.entry.is_some_and(|e| e[0] < 2.0), "{:?}", hand.entry);
    }
}
