//! The teacher's sleeve: its colour, learned from the video itself. The world's teachers wear
//! a blue sleeve (≈ 220°), a real one any colour; a sleeve the tracker does not know cannot
//! tell which way the fingers point, and the object stage takes it for objects.
//!
//! **Where the sleeve is**: the skin blob runs from the fingertips to the bare wrist, and the
//! forearm continues beyond the wrist. In the first frames the hand is seen, the tracker
//! samples a patch just beyond each end of the blob along its principal axis and one on each
//! side of it (the table, or whatever the hand lies on): the end whose patch differs clearly
//! from the sides, while the other does not, is the arm ([`ArmPatches::arm_side`]). Its
//! pixels over a few frames give the sleeve's colour box ([`SleeveColour::estimate`]: median
//! ± 3.5 robust σ per channel, with floors), kept only when neither the table's colour nor
//! the skin's nor the table's over its whole area ([`table_colour`]) lies in it; once learned, the box is also taken out of the skin mask (a red or
//! brown sleeve reaches into the skin's box where it is bright). Until then, and when no box can be learned (a bare arm, a sleeve of the table's
//! colour), the world's box [`SLEEVE_HSV`] stays; it also stays when it sees the sleeve in at
//! least half the learning frames (a sleeve of about the world's colour).

use opencv::core::{self, Mat, Scalar};

use super::calibrate::TableView;

/// The world's sleeve colour box in OpenCV's 8-bit HSV (H 0–180 = degrees / 2, S and V
/// 0–255), lower and upper corners `[h, s, v]`, inclusive: hue 190–250°, saturation 0.2–0.6,
/// value 0.1–0.5 (the world's sleeves are ≈ 220°, 0.31–0.39, 0.27–0.33): the box used until
/// the video's own sleeve is learned. Saturation from 0.2, not 0.15: on the hard world demos
/// 0.15 lost an object and found a phantom, and the hand tracks the same with either.
pub const SLEEVE_HSV: ([f64; 3], [f64; 3]) = ([95.0, 50.0, 25.0], [125.0, 153.0, 128.0]);

/// A sleeve's colour box in OpenCV's 8-bit HSV (H 0–180, S and V 0–255), corners inclusive.
/// When `lo[0] > hi[0]` the hue range wraps through 0 (a red sleeve).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SleeveColour {
    /// Lower corner `[h, s, v]`.
    pub lo: [f64; 3],
    /// Upper corner `[h, s, v]`.
    pub hi: [f64; 3],
}

impl Default for SleeveColour {
    fn default() -> Self {
        let (lo, hi) = SLEEVE_HSV;
        SleeveColour { lo, hi }
    }
}

/// Fewest sleeve pixels a box is learned from.
const MIN_SAMPLES: usize = 150;
/// Below this median saturation (0–255) a sleeve is grey: any hue.
const GREY_S: f64 = 40.0;
/// The narrowest half-widths of a learned box, H (OpenCV units), S, V: the sleeve's folds,
/// shade and rims.
const MIN_HALF: [f64; 3] = [8.0, 30.0, 30.0];

impl SleeveColour {
    /// Marks with 255 (else 0) the pixels of an 8-bit HSV image inside the box.
    pub fn mask(&self, hsv: &impl core::ToInputArray, mask: &mut Mat) -> opencv::Result<()> {
        let ([h0, s0, v0], [h1, s1, v1]) = (self.lo, self.hi);
        if h0 <= h1 {
            return core::in_range(
                hsv,
                &Scalar::new(h0, s0, v0, 0.0),
                &Scalar::new(h1, s1, v1, 0.0),
                mask,
            );
        }
        let (mut a, mut b) = (Mat::default(), Mat::default());
        core::in_range(
            hsv,
            &Scalar::new(h0, s0, v0, 0.0),
            &Scalar::new(180.0, s1, v1, 0.0),
            &mut a,
        )?;
        core::in_range(hsv, &Scalar::new(0.0, s0, v0, 0.0), &Scalar::new(h1, s1, v1, 0.0), &mut b)?;
        core::bitwise_or_def(&a, &b, mask)
    }

    /// Whether an OpenCV HSV colour lies in the box.
    pub fn contains(&self, c: [f64; 3]) -> bool {
        let hue = if self.lo[0] <= self.hi[0] {
            c[0] >= self.lo[0] && c[0] <= self.hi[0]
        } else {
            c[0] >= self.lo[0] || c[0] <= self.hi[0]
        };
        hue && (1..3).all(|k| c[k] >= self.lo[k] && c[k] <= self.hi[k])
    }

    /// The box of sleeve pixels `samples` (OpenCV HSV): per channel the median ± 3.5 robust σ
    /// (1.4826 × the median absolute deviation), at least [`MIN_HALF`]; any hue when the
    /// median saturation is under [`GREY_S`] (a grey sleeve's hue is noise). `None` with fewer
    /// than [`MIN_SAMPLES`] samples, or when the box would hold one of `unlike` (the colour
    /// beside the hand, the skin's): such a box would take the table or the hand for the sleeve.
    pub fn estimate(samples: &[[f64; 3]], unlike: &[[f64; 3]]) -> Option<SleeveColour> {
        if samples.len() < MIN_SAMPLES {
            return None;
        }
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for k in 1..3 {
            let (m, sd) = median_sd(samples.iter().map(|s| s[k]).collect());
            let half = (3.5 * sd).max(MIN_HALF[k]);
            (lo[k], hi[k]) = ((m - half).max(0.0), (m + half).min(255.0));
        }
        let s_med = median_sd(samples.iter().map(|s| s[1]).collect()).0;
        (lo[0], hi[0]) = if s_med < GREY_S {
            (0.0, 180.0)
        } else {
            // Hue is circular (0 and 180 are one red): deviations from a circular mean.
            let (sx, sy) = samples.iter().fold((0.0, 0.0), |(x, y), s| {
                let a = s[0].to_radians() * 2.0;
                (x + a.cos(), y + a.sin())
            });
            let centre = (sy.atan2(sx).to_degrees() / 2.0).rem_euclid(180.0);
            let dev: Vec<f64> =
                samples.iter().map(|s| (s[0] - centre + 90.0).rem_euclid(180.0) - 90.0).collect();
            let (m, sd) = median_sd(dev);
            let half = (3.5 * sd).max(MIN_HALF[0]);
            if half >= 90.0 {
                (0.0, 180.0)
            } else {
                ((centre + m - half).rem_euclid(180.0), (centre + m + half).rem_euclid(180.0))
            }
        };
        let out = SleeveColour { lo, hi };
        (!unlike.iter().any(|c| out.contains(*c))).then_some(out)
    }
}

/// The table's colour in a BGR `frame` seen through `view`: the per-channel median OpenCV HSV
/// at the nodes of a 2 cm grid over the table (5 cm in from its sides).
pub fn table_colour(frame: &Mat, view: &TableView) -> opencv::Result<[f64; 3]> {
    use mimesis_core::scene::{TABLE_LENGTH, TABLE_WIDTH};
    use opencv::prelude::*;
    let (w, h) = (frame.cols(), frame.rows());
    let mut px = Vec::new();
    let (nx, ny) = ((TABLE_LENGTH / 0.02) as usize, (TABLE_WIDTH / 0.02) as usize);
    for i in 0..=nx {
        for j in 0..=ny {
            let q = [
                (0.02 * i as f64).clamp(0.05, TABLE_LENGTH - 0.05),
                (0.02 * j as f64).clamp(0.05, TABLE_WIDTH - 0.05),
            ];
            let Some(p) = view.to_image(q) else { continue };
            let (x, y) = (p[0].round() as i32, p[1].round() as i32);
            if x >= 0 && y >= 0 && x < w && y < h {
                let b = *frame.at_2d::<core::Vec3b>(y, x)?;
                px.push(b);
            }
        }
    }
    if px.is_empty() {
        return Ok([0.0; 3]);
    }
    // One conversion for all the samples: a 1-row image of them.
    let row = Mat::from_slice(&px)?;
    let mut hsv = Mat::default();
    opencv::imgproc::cvt_color_def(&row, &mut hsv, opencv::imgproc::COLOR_BGR2HSV)?;
    let v: &[core::Vec3b] = hsv.data_typed()?;
    Ok(median_colour(v.iter().map(|c| [c[0] as f64, c[1] as f64, c[2] as f64])))
}

/// The median of `v` and its robust σ (1.4826 × the median absolute deviation).
fn median_sd(mut v: Vec<f64>) -> (f64, f64) {
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let m = med(&mut v);
    let mut d: Vec<f64> = v.iter().map(|x| (x - m).abs()).collect();
    (m, 1.4826 * med(&mut d))
}

/// The pixels sampled around a skin blob in one frame, BGR and OpenCV HSV: beyond each end of
/// its principal axis (`ends[0]` along the axis, `ends[1]` against it), and beside it.
#[derive(Debug, Clone, Default)]
pub struct ArmPatches {
    /// Beyond the blob's ends: `(bgr, hsv)` per pixel.
    pub ends: [Vec<([f64; 3], [f64; 3])>; 2],
    /// Beside the blob (left and right of the axis), `(bgr, hsv)`.
    pub sides: Vec<([f64; 3], [f64; 3])>,
}

/// Fewest pixels of a patch beyond an end that can decide.
const MIN_END_PIXELS: usize = 20;
/// Fewest pixels beside the blob that can decide.
const MIN_SIDE_PIXELS: usize = 10;
/// The arm's end must differ from the sides by this much (BGR distance of the medians, 0–255
/// per channel) and the other end by under [`OTHER_END_SHARE`] of it.
const MIN_ARM_CONTRAST: f64 = 30.0;
/// See [`MIN_ARM_CONTRAST`].
const OTHER_END_SHARE: f64 = 0.4;

impl ArmPatches {
    /// Which end (0: along the axis, 1: against it) is the arm: the one whose patch differs
    /// from the sides by [`MIN_ARM_CONTRAST`] while the other differs by under
    /// [`OTHER_END_SHARE`] of that; `None` when the patches do not tell.
    pub fn arm_side(&self) -> Option<usize> {
        if self.sides.len() < MIN_SIDE_PIXELS || self.ends.iter().any(|e| e.len() < MIN_END_PIXELS)
        {
            return None;
        }
        let side = median_colour(self.sides.iter().map(|p| p.0));
        let d: Vec<f64> = self
            .ends
            .iter()
            .map(|e| {
                let c = median_colour(e.iter().map(|p| p.0));
                (0..3).map(|k| (c[k] - side[k]).powi(2)).sum::<f64>().sqrt()
            })
            .collect();
        let (arm, other) = if d[0] >= d[1] { (0, 1) } else { (1, 0) };
        (d[arm] >= MIN_ARM_CONTRAST && d[other] < OTHER_END_SHARE * d[arm]).then_some(arm)
    }

    /// The median HSV of the pixels beside the blob.
    pub fn side_hsv(&self) -> [f64; 3] {
        median_colour(self.sides.iter().map(|p| p.1))
    }
}

/// Per-channel median of colours.
fn median_colour(c: impl Iterator<Item = [f64; 3]>) -> [f64; 3] {
    let all: Vec<[f64; 3]> = c.collect();
    if all.is_empty() {
        return [0.0; 3];
    }
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        *o = median_sd(all.iter().map(|p| p[k]).collect()).0;
    }
    out
}

/// A sleeve colour learned over the first frames the hand is seen in.
#[derive(Debug, Clone, Default)]
pub struct SleeveLearner {
    samples: Vec<[f64; 3]>,
    table: Vec<[f64; 3]>,
    skin: Vec<[f64; 3]>,
    decided: usize,
    looked: usize,
    /// Frames in which the box in use already saw a sleeve beside the blob.
    seen: usize,
    done: bool,
}

/// Frames with a decided arm side the box is learned from.
const LEARN_FRAMES: usize = 10;
/// Frames with a hand after which learning gives up.
const GIVE_UP_FRAMES: usize = 90;

impl SleeveLearner {
    /// Whether learning is over (learned or given up).
    pub fn done(&self) -> bool {
        self.done
    }

    /// Takes one frame's patches around a skin blob of mean colour `skin` (OpenCV HSV), and
    /// whether the box in use saw a sleeve beside it (`seen`); returns the arm's side when the
    /// patches tell it, and the learned box once enough frames have told it (`Some(None)`:
    /// learning ended without a box, or the box in use saw the sleeve in at least half the
    /// frames, which keeps it: on hard world demos a learned box took a blue object the hand
    /// rested by for the sleeve).
    pub fn add(
        &mut self,
        p: &ArmPatches,
        skin: [f64; 3],
        seen: bool,
    ) -> (Option<usize>, Option<Option<SleeveColour>>) {
        if self.done {
            return (None, None);
        }
        self.looked += 1;
        self.seen += usize::from(seen);
        let side = p.arm_side();
        if let Some(s) = side {
            self.decided += 1;
            self.samples.extend(p.ends[s].iter().map(|q| q.1));
            self.table.push(p.side_hsv());
            self.skin.push(skin);
        }
        if self.decided >= LEARN_FRAMES || self.looked >= GIVE_UP_FRAMES {
            self.done = true;
            let unlike = [
                median_colour(self.table.iter().copied()),
                median_colour(self.skin.iter().copied()),
            ];
            if 2 * self.seen >= self.looked {
                return (side, Some(None));
            }
            return (side, Some(SleeveColour::estimate(&self.samples, &unlike)));
        }
        (side, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use opencv::prelude::*;

    fn spread(c: [f64; 3], n: usize) -> Vec<[f64; 3]> {
        (0..n)
            .map(|i| {
                let d = (i % 7) as f64 - 3.0;
                [(c[0] + d).rem_euclid(180.0), c[1] + 2.0 * d, c[2] + 2.0 * d]
            })
            .collect()
    }

    #[test]
    fn a_red_sleeve_box_wraps_through_zero_and_a_grey_one_takes_any_hue() {
        let table = [100.0, 20.0, 153.0];
        let red = SleeveColour::estimate(&spread([1.0, 190.0, 90.0], 300), &[table]).unwrap();
        assert!(red.lo[0] > red.hi[0], "{red:?}");
        assert!(red.contains([178.0, 190.0, 90.0]) && red.contains([4.0, 185.0, 95.0]));
        assert!(!red.contains([60.0, 190.0, 90.0]) && !red.contains(table));
        let grey = SleeveColour::estimate(&spread([30.0, 10.0, 77.0], 300), &[table]).unwrap();
        assert_eq!((grey.lo[0], grey.hi[0]), (0.0, 180.0));
        assert!(grey.contains([150.0, 12.0, 70.0]) && !grey.contains(table));
        // The world's dark blue object face (v 0.15 ≈ 38) is no sleeve of value 0.3.
        let blue = SleeveColour::estimate(&spread([110.0, 89.0, 77.0], 300), &[table]).unwrap();
        assert!(!blue.contains([112.0, 150.0, 38.0]), "{blue:?}");
        // A sleeve of the table's colour or the skin's, or too few pixels: no box.
        let skin = [8.0, 115.0, 190.0];
        assert!(SleeveColour::estimate(&spread(skin, 300), &[table, skin]).is_none());
        assert!(SleeveColour::estimate(&spread(table, 300), &[table]).is_none());
        assert!(SleeveColour::estimate(&spread([1.0, 190.0, 90.0], 50), &[table]).is_none());
    }

    #[test]
    fn the_arm_is_the_end_unlike_the_sides() {
        let px = |b: [f64; 3], n: usize| vec![(b, [0.0, 0.0, b[2]]); n];
        let table = [150.0, 150.0, 150.0];
        let mut p =
            ArmPatches { ends: [px(table, 30), px([40.0, 40.0, 120.0], 30)], sides: px(table, 20) };
        assert_eq!(p.arm_side(), Some(1));
        p.ends[0] = px([40.0, 40.0, 120.0], 30);
        assert_eq!(p.arm_side(), None, "both ends unlike the table");
        p.ends = [px([40.0, 40.0, 120.0], 30), px(table, 5)];
        assert_eq!(p.arm_side(), None, "an end cut by the image");
    }

    #[test]
    fn a_wrapping_mask_marks_both_ends_of_the_hue_circle() {
        let hsv = Mat::from_slice_2d(&[[
            core::Vec3b::from([178, 190, 90]),
            core::Vec3b::from([3, 190, 90]),
            core::Vec3b::from([60, 190, 90]),
        ]])
        .unwrap();
        let red = SleeveColour { lo: [170.0, 150.0, 60.0], hi: [8.0, 230.0, 120.0] };
        let mut m = Mat::default();
        red.mask(&hsv, &mut m).unwrap();
        assert_eq!(m.data_bytes().unwrap(), &[255, 255, 0]);
    }
}
