//! How sharp a frame's colour is next to its brightness. Cameras, phones and their codecs
//! (H.264, HEVC, VP9, MJPG, JPEG photos) store chroma at half the resolution of luma (YUV
//! 4:2:0) and interpolate it back: across an object's edge the change of brightness stays as
//! sharp as the optics made it, the change of hue and saturation is spread over about two
//! more pixels. An edge of a saturated object on a grey table is mostly chroma, so its
//! profile is wider than the camera's step response measured on the black calibration
//! markers (pure luma); fitted with that response it would pass for a shaded rim and move
//! the outline by a fraction of a pixel — 1–2 % of an object's size.
//!
//! Whether a frame's chroma is subsampled is measured, not taken from the codec's name: the
//! mean absolute difference of neighbouring pixels of Cr and Cb against that of Y. With
//! chroma at full resolution the ratio is near the ratio of their noise (0.8–0.9 on the
//! world's lossless frames); interpolated chroma has almost no pixel-to-pixel variation
//! (0.12–0.26 on the world's frames through H.264 and MJPG, below 0.1 on camera JPEGs).

use opencv::core::Mat;
use opencv::imgproc;
use opencv::prelude::*;

use super::edge::StepResponse;

/// Below this ratio of chroma to luma pixel-to-pixel variation, a frame's chroma is taken to
/// be interpolated from half resolution (between the 0.26 of 4:2:0 video and the 0.84 of
/// full-resolution frames, see the module's documentation).
pub const SUBSAMPLED_BELOW: f64 = 0.5;

/// The spread that interpolating chroma from half resolution adds to an edge, as a Gaussian's
/// standard deviation, pixels. Averaging 2 × 2 pixels (σ² = 1/3) and interpolating back
/// (σ² ≈ 2/3 for bilinear) give about 1; FFmpeg's and the JPEG encoders' filters spread
/// more, and 1.3 fitted the world's H.264, MJPG and 4:2:0 demos of the tuning seeds best
/// (docs/perception.md).
pub const CHROMA_420_SIGMA: f64 = 1.3;

/// The ratio of the mean absolute neighbour difference of chroma (Cr and Cb) to luma's in a
/// BGR frame; `None` for a frame without luma variation (a flat or 1-pixel image).
pub fn chroma_detail(frame: &Mat) -> opencv::Result<Option<f64>> {
    let mut ycc = Mat::default();
    imgproc::cvt_color_def(frame, &mut ycc, imgproc::COLOR_BGR2YCrCb)?;
    let (w, h) = (ycc.cols() as usize, ycc.rows() as usize);
    let px = ycc.data_bytes()?;
    let mut sum = [0u64; 3];
    for y in 0..h {
        for x in 0..w {
            let i = 3 * (y * w + x);
            for (c, s) in sum.iter_mut().enumerate() {
                let v = px[i + c] as i32;
                if x + 1 < w {
                    *s += (v - px[i + 3 + c] as i32).unsigned_abs() as u64;
                }
                if y + 1 < h {
                    *s += (v - px[i + 3 * w + c] as i32).unsigned_abs() as u64;
                }
            }
        }
    }
    if sum[0] == 0 {
        return Ok(None);
    }
    Ok(Some((sum[1] + sum[2]) as f64 / (2.0 * sum[0] as f64)))
}

/// The step response of the chroma part of edges in frames like `frame`, given the camera's
/// (luma) step response `luma`: `luma` blurred by [`CHROMA_420_SIGMA`] when the frame's
/// chroma is subsampled, `None` when chroma is as sharp as luma.
pub fn chroma_response(frame: &Mat, luma: &StepResponse) -> opencv::Result<Option<StepResponse>> {
    Ok(match chroma_detail(frame)? {
        Some(r) if r < SUBSAMPLED_BELOW => Some(luma.blurred(CHROMA_420_SIGMA)),
        _ => None,
    })
}

/// How a frame's chroma was brought back to full resolution, told from its pixels: the mean
/// absolute difference of horizontally neighbouring Cr and Cb within 2-pixel pairs (columns
/// 2i, 2i + 1) over that across pairs (2i + 1, 2i + 2). FFmpeg's decoders hand 4:2:0 video to
/// OpenCV through swscale, which repeats each chroma sample over its 2 × 2 pixels: within a
/// pair chroma changes only by the colour conversion's rounding (0.001–0.003 on the world's
/// H.264 and MJPG videos). libjpeg, which decodes JPEG images (`imdecode`: JPEG frames in ROS 2
/// bags, photos), interpolates ("fancy upsampling"), and neighbours within a pair change too
/// (0.39–0.49 at JPEG quality 90; 1.0 for full-resolution chroma). `None` for a frame without
/// chroma variation.
pub fn chroma_pairing(frame: &Mat) -> opencv::Result<Option<f64>> {
    let mut ycc = Mat::default();
    imgproc::cvt_color_def(frame, &mut ycc, imgproc::COLOR_BGR2YCrCb)?;
    let (w, h) = (ycc.cols() as usize, ycc.rows() as usize);
    let px = ycc.data_bytes()?;
    let (mut within, mut across) = (0u64, 0u64);
    for y in 0..h {
        let row = &px[3 * y * w..3 * (y + 1) * w];
        for x in 0..w.saturating_sub(1) {
            let d: u64 = (1..3)
                .map(|c| {
                    (row[3 * x + c] as i32 - row[3 * (x + 1) + c] as i32).unsigned_abs() as u64
                })
                .sum();
            if x % 2 == 0 {
                within += d;
            } else {
                across += d;
            }
        }
    }
    Ok((across > 0).then(|| within as f64 / across as f64))
}

/// Above this [`chroma_pairing`] ratio a subsampled frame's chroma was interpolated, below it
/// repeated: between the ≤ 0.003 of FFmpeg's decoding and the ≥ 0.39 of libjpeg's.
pub const INTERPOLATED_ABOVE: f64 = 0.15;

/// Whether `frame`'s chroma is stored at half resolution ([`chroma_detail`]) and was brought
/// back by interpolation ([`chroma_pairing`]): then [`repeat_chroma`] gives the frame as FFmpeg
/// would have decoded it.
pub fn chroma_interpolated(frame: &Mat) -> opencv::Result<bool> {
    Ok(matches!(chroma_detail(frame)?, Some(r) if r < SUBSAMPLED_BELOW)
        && matches!(chroma_pairing(frame)?, Some(p) if p > INTERPOLATED_ABOVE))
}

/// Iterations of the solve in [`repeat_chroma`]: each cuts the error by 3 (the filter's
/// off-diagonal weights are 1/3 of its diagonal), so 5 leave under 0.5 %.
const UNFILTER_ITERATIONS: usize = 5;

/// `frame` (8-bit BGR) with its interpolated 4:2:0 chroma put back as the samples it was
/// interpolated from, each repeated over its 2 × 2 pixels — the frame as FFmpeg's decoders give
/// it, which the chroma edge model ([`CHROMA_420_SIGMA`]) was measured on. Luma is kept.
///
/// libjpeg's upsampling makes each pixel 3/4 of its block's sample and 1/4 of the next one
/// towards it, per axis; a block's mean is then the samples filtered by [1/8, 3/4, 1/8] per
/// axis (edges repeated), which is solved for the samples by Jacobi iterations. Measured on
/// the world's frames: decoding a bag's JPEG frames this way instead of with `imdecode` made
/// their objects' short axes as accurate as an MJPG video's, but moved the hand (its skin mask
/// follows the 2 × 2 blocks) and with it 3 of 87 key-frames, so only objects are read from
/// the frame re-sampled (docs/perception.md).
pub fn repeat_chroma(frame: &Mat) -> opencv::Result<Mat> {
    let mut ycc = Mat::default();
    imgproc::cvt_color_def(frame, &mut ycc, imgproc::COLOR_BGR2YCrCb)?;
    let (w, h) = (ycc.cols() as usize, ycc.rows() as usize);
    let (bw, bh) = (w / 2, h / 2);
    if bw < 2 || bh < 2 {
        return Ok(frame.clone());
    }
    let mut out = ycc.clone();
    let src = ycc.data_bytes()?;
    let dst = out.data_bytes_mut()?;
    for c in 1..3 {
        // Block means.
        let mut m = vec![0f32; bw * bh];
        for by in 0..bh {
            for bx in 0..bw {
                let at = |x: usize, y: usize| src[3 * (y * w + x) + c] as f32;
                let (x, y) = (2 * bx, 2 * by);
                m[by * bw + bx] =
                    0.25 * (at(x, y) + at(x + 1, y) + at(x, y + 1) + at(x + 1, y + 1));
            }
        }
        // The samples, axis by axis: s_i = (m_i − (s_{i−1} + s_{i+1}) / 8) / (3/4).
        let sx = unfilter(&m, bw, bh, true);
        let s = unfilter(&sx, bw, bh, false);
        for y in 0..2 * bh {
            for x in 0..2 * bw {
                dst[3 * (y * w + x) + c] = s[(y / 2) * bw + x / 2].round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    let mut bgr = Mat::default();
    imgproc::cvt_color_def(&out, &mut bgr, imgproc::COLOR_YCrCb2BGR)?;
    Ok(bgr)
}

/// Solves `m = K s` for `s` along rows (`along_x`) or columns of a `bw` × `bh` grid, K the
/// [1/8, 3/4, 1/8] filter with the edges repeated, by Jacobi iterations
/// (s_i = (m_i − (s_{i−1} + s_{i+1}) / 8) / (3/4)). Memory is walked row by row either way.
fn unfilter(m: &[f32], bw: usize, bh: usize, along_x: bool) -> Vec<f32> {
    let mut s = m.to_vec();
    let mut prev = m.to_vec();
    for _ in 0..UNFILTER_ITERATIONS {
        std::mem::swap(&mut s, &mut prev);
        for y in 0..bh {
            let (up, down) = (y.saturating_sub(1), (y + 1).min(bh - 1));
            for x in 0..bw {
                let (lo, hi) = if along_x {
                    (prev[y * bw + x.saturating_sub(1)], prev[y * bw + (x + 1).min(bw - 1)])
                } else {
                    (prev[up * bw + x], prev[down * bw + x])
                };
                s[y * bw + x] = (m[y * bw + x] - (lo + hi) * 0.125) * (4.0 / 3.0);
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use opencv::core::{Vec3b, CV_8UC3};
    use rand::{Rng, SeedableRng};

    const W: usize = 64;
    const H: usize = 48;

    /// Chroma samples at half resolution: two coloured discs on a grey ground (Cr, Cb levels).
    fn samples() -> Vec<[f64; 2]> {
        (0..(W / 2) * (H / 2))
            .map(|i| {
                let (x, y) = ((i % (W / 2)) as f64, (i / (W / 2)) as f64);
                if (x - 9.0).hypot(y - 10.0) < 6.0 {
                    [190.0, 70.0]
                } else if (x - 22.0).hypot(y - 12.0) < 5.0 {
                    [90.0, 170.0]
                } else {
                    [128.0, 128.0]
                }
            })
            .collect()
    }

    /// A BGR frame of noisy luma and the samples brought to full resolution by `up`.
    fn frame(up: impl Fn(&[[f64; 2]], usize, usize) -> [f64; 2]) -> Mat {
        let s = samples();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut ycc =
            Mat::new_rows_cols_with_default(H as i32, W as i32, CV_8UC3, 0.into()).unwrap();
        for y in 0..H {
            for x in 0..W {
                let c = up(&s, x, y);
                let luma = 120.0 + rng.gen_range(-12.0..12.0);
                *ycc.at_2d_mut::<Vec3b>(y as i32, x as i32).unwrap() =
                    Vec3b::from([luma as u8, c[0].round() as u8, c[1].round() as u8]);
            }
        }
        let mut bgr = Mat::default();
        imgproc::cvt_color_def(&ycc, &mut bgr, imgproc::COLOR_YCrCb2BGR).unwrap();
        bgr
    }

    fn repeated(s: &[[f64; 2]], x: usize, y: usize) -> [f64; 2] {
        s[(y / 2) * (W / 2) + x / 2]
    }

    /// libjpeg's "fancy" upsampling: per axis 3/4 of the pixel's own sample and 1/4 of the
    /// next one towards it, the edges repeated.
    fn fancy(s: &[[f64; 2]], x: usize, y: usize) -> [f64; 2] {
        let near = |i: usize, n: usize| {
            let own = i / 2;
            let next = if i % 2 == 0 { own.saturating_sub(1) } else { (own + 1).min(n - 1) };
            (own, next)
        };
        let (x0, x1) = near(x, W / 2);
        let (y0, y1) = near(y, H / 2);
        let at = |bx: usize, by: usize, c: usize| s[by * (W / 2) + bx][c];
        let mut out = [0.0; 2];
        for (c, o) in out.iter_mut().enumerate() {
            *o = 0.5625 * at(x0, y0, c)
                + 0.1875 * (at(x1, y0, c) + at(x0, y1, c))
                + 0.0625 * at(x1, y1, c);
        }
        out
    }

    fn chroma_of(m: &Mat) -> Vec<[i32; 2]> {
        let mut ycc = Mat::default();
        imgproc::cvt_color_def(m, &mut ycc, imgproc::COLOR_BGR2YCrCb).unwrap();
        ycc.data_bytes().unwrap().chunks_exact(3).map(|p| [p[1] as i32, p[2] as i32]).collect()
    }

    #[test]
    fn repeated_and_interpolated_chroma_are_told_apart() {
        let rep = frame(repeated);
        let int = frame(fancy);
        assert!(chroma_pairing(&rep).unwrap().unwrap() < 0.05);
        assert!(chroma_pairing(&int).unwrap().unwrap() > 0.3);
        assert!(chroma_interpolated(&int).unwrap());
        assert!(!chroma_interpolated(&rep).unwrap());
        // Full-resolution chroma is not subsampled at all.
        let full = frame(|s, x, y| {
            let c = repeated(s, x, y);
            [c[0] + if (x + y) % 2 == 0 { 9.0 } else { -9.0 }, c[1]]
        });
        assert!(!chroma_interpolated(&full).unwrap());
    }

    #[test]
    fn repeating_interpolated_chroma_gives_back_the_samples() {
        let want = chroma_of(&frame(repeated));
        let got = chroma_of(&repeat_chroma(&frame(fancy)).unwrap());
        // Within the colour conversions' rounding.
        let worst = want
            .iter()
            .zip(&got)
            .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
            .max()
            .unwrap();
        assert!(worst <= 3, "chroma off by {worst} levels");
        // Blocks pair up again: no change within a pair.
        assert!(chroma_pairing(&repeat_chroma(&frame(fancy)).unwrap()).unwrap().unwrap() < 0.05);
    }
}
