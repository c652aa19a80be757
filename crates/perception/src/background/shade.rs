//! The light the table's cubic misses (`ShadeMap`): the table's brightness about the cubic,
//! grown from the surface's start colour over the table's pixels only, so a lamp's pool of
//! light is table and an object's edge stops it.

use opencv::core::{self, Mat, Scalar, Size};
use opencv::imgproc;
use opencv::prelude::*;

/// What the cubic misses of the light on the table: ln(brightness ratio) of the table's
/// pixels to the cubic, smoothed over [`SHADE_SIGMA`] of the reduced image by normalised
/// convolution (a Gaussian average over the table's pixels only, so objects, which are not
/// table, do not pull it), on the reduced image's grid. A lamp's pool of light on one side of
/// a table bends faster than a cubic across the image can.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct ShadeMap {
    /// ln factor per cell of the reduced grid, row by row.
    pub(super) grid: Vec<f32>,
    /// Share of the samples the grown table holds at the last round, in [0, 1].
    pub(super) grown: f64,
    /// Grid width and height, cells.
    pub(super) sw: usize,
    pub(super) sh: usize,
}

/// Standard deviation of the light's smoothing, cells of the reduced image (of
/// [`FIT_SIDE`](super::FIT_SIDE) = 160 on the long side): 1/32 of the image, about a gap between objects,
/// narrower than a pool of light.
pub(super) const SHADE_SIGMA: f64 = 5.0;

/// How far from the table's light around it a pixel may be and still be table: |ln ratio|
/// within 4 σ of the table's own spread about the cubic, bounded as the surface fit's bands
/// are (a coin's face is 0.4–0.7 above its background; a white ball 0.31 above pale wood,
/// whose spread, 0.04, keeps the band at 0.16).
pub(super) const SHADE_BAND: (f64, f64) = (0.08, 0.25);

/// Rounds of growth: each reaches about 2 [`SHADE_SIGMA`] farther, so 24 cross the image.
pub(super) const SHADE_ROUNDS: usize = 24;

/// Weight of the wider view in the normalised convolution, in table cells' worth of a
/// Gaussian window's density: where few table pixels are near (under an object, past the
/// table's edge) the correction fades to that of the table 4× farther around.
pub(super) const SHADE_PRIOR: f64 = 0.05;

/// Least share of the table among a cell's neighbours for the cell to join it: the table
/// grows from the pixels it has, never jumps to a far patch of the same brightness (an
/// object's face where the cubic passes through it).
pub(super) const NEAR_TABLE: f32 = 0.05;

impl ShadeMap {
    pub(super) fn none(sw: usize, sh: usize) -> ShadeMap {
        ShadeMap { grid: vec![0.0; sw * sh], grown: 0.0, sw, sh }
    }

    /// Fitted from the samples' ln ratios to the cubic `dq` at grid cells `cell`, starting
    /// from the pixels of the surface's start colour `seed`: then the table's pixels are those
    /// of its chromaticity (`chroma_ok`) within `band` of the corrected model next to the
    /// table so far, re-chosen [`SHADE_ROUNDS`] times, so the table grows from its own colour
    /// along the light (a pool of light joins it from its edges) and stops at an object's
    /// edge, where the brightness jumps.
    pub(super) fn fit(
        (dq, chroma_ok): (&[f64], &[bool]),
        cell: &[usize],
        seed: &[bool],
        (sw, sh): (usize, usize),
        band: f64,
    ) -> opencv::Result<Self> {
        let mut map = ShadeMap::none(sw, sh);
        // The share of the table among each cell's neighbours (the Gaussian window's).
        let mut near = vec![0f32; sw * sh];
        let mut taken = 0usize;
        for it in 0..SHADE_ROUNDS {
            taken = 0;
            let mut num = Mat::new_rows_cols_with_default(
                sh as i32,
                sw as i32,
                core::CV_32FC1,
                Scalar::all(0.0),
            )?;
            let mut den = num.clone();
            {
                let (nb, db) = (num.data_typed_mut::<f32>()?, den.data_typed_mut::<f32>()?);
                for (((q, &c), &s), &chroma) in dq.iter().zip(cell).zip(seed).zip(chroma_ok) {
                    let on = if it == 0 {
                        s
                    } else {
                        chroma && near[c] >= NEAR_TABLE && (q - f64::from(map.grid[c])).abs() < band
                    };
                    if on {
                        taken += 1;
                        nb[c] += *q as f32;
                        db[c] += 1.0;
                    }
                }
            }
            let blur = |src: &Mat, sigma: f64| -> opencv::Result<Mat> {
                let mut dst = Mat::default();
                let k = Size::new(0, 0);
                imgproc::gaussian_blur(src, &mut dst, k, sigma, sigma, core::BORDER_REFLECT)?;
                Ok(dst)
            };
            let (ns, ds) = (blur(&num, SHADE_SIGMA)?, blur(&den, SHADE_SIGMA)?);
            // Where few of the table's pixels are near, the table's light farther off.
            let (nw, dw) = (blur(&num, 4.0 * SHADE_SIGMA)?, blur(&den, 4.0 * SHADE_SIGMA)?);
            let (nb, db) = (ns.data_typed::<f32>()?, ds.data_typed::<f32>()?);
            let (nwb, dwb) = (nw.data_typed::<f32>()?, dw.data_typed::<f32>()?);
            let p = SHADE_PRIOR as f32;
            near.copy_from_slice(db);
            for (i, g) in map.grid.iter_mut().enumerate() {
                let wide = nwb[i] / (dwb[i] + 1e-3 * p);
                *g = (nb[i] + p * wide) / (db[i] + p);
            }
        }
        map.grown = taken as f64 / dq.len().max(1) as f64;
        Ok(map)
    }

    /// The factor (not its ln) at every pixel of an image `w × h`, row by row: the grid
    /// resized once, bilinear between cells as [`ShadeMap::at`] is (OpenCV's `resize` maps
    /// pixel centres and clamps at the border alike), then exponentiated.
    pub(super) fn factors(&self, w: usize, h: usize) -> opencv::Result<Vec<f32>> {
        let mut grid = Mat::new_rows_cols_with_default(
            self.sh as i32,
            self.sw as i32,
            core::CV_32FC1,
            Scalar::all(0.0),
        )?;
        grid.data_typed_mut::<f32>()?.copy_from_slice(&self.grid);
        let mut full = Mat::default();
        let size = Size::new(w as i32, h as i32);
        imgproc::resize(&grid, &mut full, size, 0.0, 0.0, imgproc::INTER_LINEAR)?;
        Ok(full.data_typed::<f32>()?.iter().map(|g| g.exp()).collect())
    }

    /// The ln factor at pixel (u, v) of an image `w × h`, bilinear between cells.
    pub(super) fn at(&self, u: f64, v: f64, w: f64, h: f64) -> f64 {
        let gx = ((u + 0.5) * self.sw as f64 / w - 0.5).clamp(0.0, (self.sw - 1) as f64);
        let gy = ((v + 0.5) * self.sh as f64 / h - 0.5).clamp(0.0, (self.sh - 1) as f64);
        let (x0, y0) = (gx.floor() as usize, gy.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(self.sw - 1), (y0 + 1).min(self.sh - 1));
        let (fx, fy) = (gx - x0 as f64, gy - y0 as f64);
        let g = |x: usize, y: usize| f64::from(self.grid[y * self.sw + x]);
        (1.0 - fy) * ((1.0 - fx) * g(x0, y0) + fx * g(x1, y0))
            + fy * ((1.0 - fx) * g(x0, y1) + fx * g(x1, y1))
    }
}
