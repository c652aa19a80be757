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
