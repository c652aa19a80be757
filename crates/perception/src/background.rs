//! The table learned from the image itself (photo mode): a photo has no calibration markers and
//! no known table colour, so the table is the image's dominant smooth surface. Its colour is a
//! cubic polynomial of the pixel position per BGR channel, fitted robustly on a reduced copy of
//! the image, so uneven light and vignetting are part of the table and not objects.
//!
//! **Comparison where shading divides out.** A pixel is compared with the table's colour at its
//! place by two numbers: the ratio of its brightness (B + G + R) to the table's there, and the
//! distance of its chromaticity (b, g over the sum) from the table's. A shadow or a vignetted
//! corner darkens all channels alike, so its ratio falls but its chromaticity stays; wood grain
//! and JPEG noise move both a little. An object pixel is much darker (a black cap: ratio
//! ≈ 0.3, a shadow ≈ 0.7), much brighter (a white ball on pale wood ≈ 1.4) or of another
//! chromaticity (a pink lighter) — thresholds scaled by the spread measured on the table.
//!
//! **Which surface.** The fit starts from the most common colour of the image (coarse bins of
//! brightness and chromaticity) and is refitted on the pixels that agree with it, so it locks
//! on the dominant surface, not on an average of table and background (a back-lit panel in a
//! dark room). When too little of the image agrees with any smooth surface (a close-up of
//! fruit), there is no table and perception stops with [`NoTable`].
//!
//! **The surface the others lie on.** The widest smooth surface need not be the table: heaped
//! coins cover more of a scan than the ground does, and a white sheet more of a photo than
//! the grey table it lies on. Each start is fitted with wide and with narrow first bands; a
//! fit that two disjoint others share between them is their blend (`two_surfaces`), and of
//! the rest the table is the one that surrounds the others, so meets the image's border
//! around them (`border_share`, `lies_under`).
//!
//! **One table.** A table is one material under one light: the light changes its brightness
//! across the image (shading, vignetting, a lamp's pool), a cast its colour only a little. A
//! smooth surface whose colour changes more across the part of the image it explains is the
//! blend of several surfaces — a fruit and the cloth behind it, a façade and the sky — and no
//! table ([`MAX_COLOUR_DRIFT`], [`NoTable::MixedSurface`]).
//!
//! **The light the cubic misses.** A lamp's pool of light bends faster than a cubic across
//! the image; where the objects are dense the cubic then passes through them. So the table's
//! brightness about the cubic is mapped too (`ShadeMap`): grown from the pixels of the
//! surface's start colour, a Gaussian average of the table's pixels only, each round taking
//! in the pixels next to the table that agree with the average around them; it follows the
//! light and stops where an object's edge makes the colour jump.

use std::collections::HashMap;

use opencv::core::{self, Mat, Scalar, Size};
use opencv::imgproc;
use opencv::prelude::*;

/// Smallest image side perception accepts, pixels: below it there is no telling a table from
/// the objects on it.
pub const MIN_IMAGE_SIDE: i32 = 16;

/// Longest side of the reduced image the table model is fitted on, pixels (more only costs
/// time: the model is smooth).
const FIT_SIDE: f64 = 160.0;

/// Terms of the cubic polynomial in (x, y): 1, y, y², y³, x, xy, xy², x², x²y, x³.
const TERMS: usize = 10;

/// Least share of the table area whose colour must lie within [`SURFACE_LUMA`] and
/// [`SURFACE_CHROMA`] of the model for there to be a table at all. Photos of a table are
/// 40–90 % table; a close-up of fruit or a textured scene 10–15 %.
pub const MIN_SURFACE_FRACTION: f64 = 0.3;

/// Tolerance of "on the table surface" for [`MIN_SURFACE_FRACTION`]: |ln(brightness ratio)|.
const SURFACE_LUMA: f64 = 0.15;
/// Tolerance of "on the table surface": chromaticity distance.
const SURFACE_CHROMA: f64 = 0.03;

/// Most a table's own colour may change across it: the 95th percentile, over the table's
/// samples, of the distance of the model's chromaticity there from its median. One material
/// under one light keeps its colour while the light changes its brightness (stuff.jpg's
/// window-side cyan cast: 0.02; a back-lit panel 0.028); a smooth surface that blends several
/// (a fruit's red into the cloth behind it, a façade's white into the sky) changes by more
/// (0.05–0.17). The widest band within which a pixel still has the table's colour in the
/// surface fit.
pub const MAX_COLOUR_DRIFT: f64 = 0.04;

/// A pixel darker than this fraction of the table's brightness is an object's (shadows and
/// vignetting keep 0.5–0.9 of it; black and brown objects 0.1–0.35).
const DARK_RATIO: f64 = 0.45;

/// Why an image has no table to find objects on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoTable {
    /// The image is too small to tell a table from objects.
    #[error("the image is {w}×{h} pixels: at least {min}×{min} are needed")]
    TooSmall {
        /// Width, pixels.
        w: i32,
        /// Height, pixels.
        h: i32,
        /// Smallest side accepted, pixels.
        min: i32,
    },
    /// The image is black: nothing in it is lit (a table may be black, but then the objects
    /// on it are not).
    #[error(
        "the image is black (its brightest pixels reach {brightest} of 255): nothing in it is lit"
    )]
    Black {
        /// The 99.5th percentile of the brightest channel over the table area, 0–255.
        brightest: u8,
    },
    /// No smooth surface dominates the image.
    #[error(
        "no table in the image: only {:.0} % of it agrees with a smooth surface (at least {:.0} % needed)",
        100.0 * fraction, 100.0 * needed
    )]
    NoSurface {
        /// Share of the table area within tolerance of the best smooth surface, in [0, 1].
        fraction: f64,
        /// Least share accepted ([`MIN_SURFACE_FRACTION`]).
        needed: f64,
    },
    /// The smooth surface that fits most of the image changes colour across it more than one
    /// table does: it is the blend of several surfaces (a close-up of a fruit before a cloth,
    /// a building before the sky), not a table.
    #[error(
        "no table in the image: the smooth surface that fits most of it changes colour by {drift:.3} across it (one table's stays within {limit}), so it blends several surfaces"
    )]
    MixedSurface {
        /// The model's colour drift over the table ([`TableModel::colour_drift`]).
        drift: f64,
        /// Most a table's colour may drift ([`MAX_COLOUR_DRIFT`]).
        limit: f64,
    },
    /// The image is not 8-bit BGR.
    #[error("the image has {channels} channels of type {depth}: 8-bit BGR expected")]
    Format {
        /// Number of channels.
        channels: i32,
        /// OpenCV depth code.
        depth: i32,
    },
}

/// Why the table model could not be fitted: no table, or OpenCV failed.
#[derive(Debug, thiserror::Error)]
pub enum BackgroundError {
    /// The image has no table.
    #[error(transparent)]
    NoTable(#[from] NoTable),
    /// OpenCV failed.
    #[error("OpenCV: {0}")]
    OpenCv(#[from] opencv::Error),
}

/// The table's colour over the image: per BGR channel (0–255) a cubic in the pixel position
/// normalised to [−1, 1] across the image, and how much the table itself varies about it.
#[derive(Debug, Clone, PartialEq)]
pub struct TableModel {
    /// Polynomial coefficients, `[term][channel]`, channels B, G, R.
    coef: [[f64; 3]; TERMS],
    /// Image width, pixels.
    w: f64,
    /// Image height, pixels.
    h: f64,
    /// Robust spread (σ from the median absolute deviation) of ln(brightness ratio) on the
    /// table: grain, texture and what the cubic does not follow.
    pub luma_sigma: f64,
    /// Robust spread of the chromaticity distance on the table.
    pub chroma_sigma: f64,
    /// Share of the table area within tolerance of the model, in [0, 1].
    pub surface_fraction: f64,
    /// Share of the table area the table grown along the light holds, in [0, 1].
    pub grown_fraction: f64,
    /// Share of the table area within [`SURFACE_LUMA`] and [`SURFACE_CHROMA`] of the cubic
    /// times the light map, in [0, 1].
    pub explained_fraction: f64,
    /// The table's median brightness (B + G + R, 0–765): the unit of contrast.
    pub luma: f64,
    /// How much the model's own colour changes across the table: the 95th percentile of the
    /// distance of its (b, g) chromaticity at the table's samples from their median
    /// ([`MAX_COLOUR_DRIFT`]).
    pub colour_drift: f64,
    /// The light the cubic does not follow ([`ShadeMap`]).
    shade: ShadeMap,
}

/// What the cubic misses of the light on the table: ln(brightness ratio) of the table's
/// pixels to the cubic, smoothed over [`SHADE_SIGMA`] of the reduced image by normalised
/// convolution (a Gaussian average over the table's pixels only, so objects, which are not
/// table, do not pull it), on the reduced image's grid. A lamp's pool of light on one side of
/// a table bends faster than a cubic across the image can.
#[derive(Debug, Clone, PartialEq)]
struct ShadeMap {
    /// ln factor per cell of the reduced grid, row by row.
    grid: Vec<f32>,
    /// Share of the samples the grown table holds at the last round, in [0, 1].
    grown: f64,
    /// Grid width and height, cells.
    sw: usize,
    sh: usize,
}

/// Standard deviation of the light's smoothing, cells of the reduced image (of
/// [`FIT_SIDE`] = 160 on the long side): 1/32 of the image, about a gap between objects,
/// narrower than a pool of light.
const SHADE_SIGMA: f64 = 5.0;

/// How far from the table's light around it a pixel may be and still be table: |ln ratio|
/// within 4 σ of the table's own spread about the cubic, bounded as the surface fit's bands
/// are (a coin's face is 0.4–0.7 above its background; a white ball 0.31 above pale wood,
/// whose spread, 0.04, keeps the band at 0.16).
const SHADE_BAND: (f64, f64) = (0.08, 0.25);

/// Rounds of growth: each reaches about 2 [`SHADE_SIGMA`] farther, so 24 cross the image.
const SHADE_ROUNDS: usize = 24;

/// Weight of the wider view in the normalised convolution, in table cells' worth of a
/// Gaussian window's density: where few table pixels are near (under an object, past the
/// table's edge) the correction fades to that of the table 4× farther around.
const SHADE_PRIOR: f64 = 0.05;

/// Least share of the table among a cell's neighbours for the cell to join it: the table
/// grows from the pixels it has, never jumps to a far patch of the same brightness (an
/// object's face where the cubic passes through it).
const NEAR_TABLE: f32 = 0.05;

impl ShadeMap {
    fn none(sw: usize, sh: usize) -> ShadeMap {
        ShadeMap { grid: vec![0.0; sw * sh], grown: 0.0, sw, sh }
    }

    /// Fitted from the samples' ln ratios to the cubic `dq` at grid cells `cell`, starting
    /// from the pixels of the surface's start colour `seed`: then the table's pixels are those
    /// of its chromaticity (`chroma_ok`) within `band` of the corrected model next to the
    /// table so far, re-chosen [`SHADE_ROUNDS`] times, so the table grows from its own colour
    /// along the light (a pool of light joins it from its edges) and stops at an object's
    /// edge, where the brightness jumps.
    fn fit(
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
    fn factors(&self, w: usize, h: usize) -> opencv::Result<Vec<f32>> {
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
    fn at(&self, u: f64, v: f64, w: f64, h: f64) -> f64 {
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

fn terms(x: f64, y: f64) -> [f64; TERMS] {
    [1.0, y, y * y, y * y * y, x, x * y, x * y * y, x * x, x * x * y, x * x * x]
}

/// Brightness (B + G + R, +1 so black stays finite) and the (b, g) chromaticity of a colour.
fn luma_chroma(c: [f64; 3]) -> (f64, [f64; 2]) {
    let l = c[0] + c[1] + c[2] + 1.0;
    (l, [c[0] / l, c[1] / l])
}

fn robust_sigma(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let k = v.len() / 2;
    1.4826 * *v.select_nth_unstable_by(k, f64::total_cmp).1
}

impl TableModel {
    /// Fits the table model to a BGR frame, using only the pixels where `mask` (8-bit, the
    /// frame's size) is non-zero: the table polygon of the calibration.
    pub fn fit(frame: &Mat, mask: &Mat) -> Result<TableModel, BackgroundError> {
        let (w, h) = (frame.cols(), frame.rows());
        if w < MIN_IMAGE_SIDE || h < MIN_IMAGE_SIDE {
            return Err(NoTable::TooSmall { w, h, min: MIN_IMAGE_SIDE }.into());
        }
        if frame.typ() != core::CV_8UC3 {
            return Err(NoTable::Format { channels: frame.channels(), depth: frame.depth() }.into());
        }
        let f = (w.max(h) as f64 / FIT_SIDE).round().max(1.0);
        let size = Size::new(((w as f64 / f) as i32).max(4), ((h as f64 / f) as i32).max(4));
        let (mut small, mut small_mask) = (Mat::default(), Mat::default());
        imgproc::resize(frame, &mut small, size, 0.0, 0.0, imgproc::INTER_AREA)?;
        imgproc::resize(mask, &mut small_mask, size, 0.0, 0.0, imgproc::INTER_AREA)?;
        let (sb, mb) = (small.data_bytes()?, small_mask.data_bytes()?);
        let (sw, sh) = (size.width as usize, size.height as usize);
        let mut pos = Vec::new();
        let mut col = Vec::new();
        let mut cell = Vec::new();
        for y in 0..sh {
            for x in 0..sw {
                let i = y * sw + x;
                // Only cells wholly inside the table area.
                if mb[i] < 250 {
                    continue;
                }
                let u = ((x as f64 + 0.5) * w as f64 / sw as f64) / w as f64 * 2.0 - 1.0;
                let v = ((y as f64 + 0.5) * h as f64 / sh as f64) / h as f64 * 2.0 - 1.0;
                pos.push(terms(u, v));
                cell.push(i);
                col.push([sb[3 * i] as f64, sb[3 * i + 1] as f64, sb[3 * i + 2] as f64]);
            }
        }
        if col.len() < 4 * TERMS {
            return Err(NoTable::NoSurface { fraction: 0.0, needed: MIN_SURFACE_FRACTION }.into());
        }
        let mut brightest: Vec<u8> =
            col.iter().map(|c| c[0].max(c[1]).max(c[2]).round() as u8).collect();
        let top = (brightest.len() - 1) * 995 / 1000;
        let lit = *brightest.select_nth_unstable(top).1;
        if lit < 16 {
            return Err(NoTable::Black { brightest: lit }.into());
        }
        // Start from the most common colour: coarse bins of ln brightness and chromaticity.
        let lc: Vec<(f64, [f64; 2])> = col.iter().map(|c| luma_chroma(*c)).collect();
        let bin = |(l, c): &(f64, [f64; 2])| {
            (
                (l.ln() / 0.1).round() as i32,
                (c[0] / 0.02).round() as i32,
                (c[1] / 0.02).round() as i32,
            )
        };
        let mut counts: HashMap<(i32, i32, i32), usize> = HashMap::new();
        for p in &lc {
            *counts.entry(bin(p)).or_default() += 1;
        }
        // Several starts, the most common colours first: under uneven light a dark table's
        // colour spreads over more bins than the objects' (coins brighter than their
        // background), so the single most common bin can be an object's. Each start is
        // fitted twice, with wide and with narrow first bands. A fit that is two others'
        // blend is no surface; of the rest the table is the one the others lie on
        // ([`lies_under`]); ties go to the more common start.
        let mut bins: Vec<((i32, i32, i32), usize)> = counts.into_iter().collect();
        bins.sort_by(|a, b| b.1.cmp(&a.1).then(b.0.cmp(&a.0)));
        let mut fits: Vec<(SurfaceFit, f64, Vec<bool>)> = Vec::new();
        let starts = bins.iter().take(START_BINS).flat_map(|b| [(b, false), (b, true)]);
        for ((start, _), narrow) in starts {
            let seed: Vec<bool> = lc.iter().map(|p| bin(p) == *start).collect();
            if let Some(f) = refine(&pos, &col, &lc, seed, narrow) {
                let (dq, dcs) = residuals(&f.coef, &pos, &lc);
                let on: Vec<bool> = dq
                    .iter()
                    .zip(&dcs)
                    .map(|(q, c)| q.abs() < SURFACE_LUMA && *c < SURFACE_CHROMA)
                    .collect();
                let border = border_share(&on, &cell, (sw, sh));
                fits.push((f, border, on));
            }
        }
        let one: Vec<bool> = (0..fits.len()).map(|i| !two_surfaces(&fits, i)).collect();
        let mut best: Option<(SurfaceFit, f64)> = None;
        for ((f, border, _), keep) in fits.into_iter().zip(one) {
            let f = (f, border);
            if keep && best.as_ref().map_or(true, |b| lies_under(&f, b)) {
                best = Some(f);
            }
        }
        let Some((SurfaceFit { coef, sq, sc, inlier, fraction, seed }, _)) = best else {
            return Err(NoTable::NoSurface { fraction: 0.0, needed: MIN_SURFACE_FRACTION }.into());
        };
        if fraction < MIN_SURFACE_FRACTION {
            return Err(NoTable::NoSurface { fraction, needed: MIN_SURFACE_FRACTION }.into());
        }
        let mut on_luma: Vec<f64> =
            lc.iter().zip(&inlier).filter(|x| *x.1).map(|x| x.0 .0).collect();
        let luma = if on_luma.is_empty() {
            1.0
        } else {
            let k = on_luma.len() / 2;
            *on_luma.select_nth_unstable_by(k, f64::total_cmp).1
        };
        // The light the cubic misses, from the pixels near the cubic's table.
        let (dq, dcs) = residuals(&coef, &pos, &lc);
        let band = (4.0 * sq).clamp(SHADE_BAND.0, SHADE_BAND.1);
        // The light changes brightness, not the table's colour: as in the surface fit's bands.
        let chroma_band = (4.0 * sc).clamp(0.012, 0.04);
        let chroma_ok: Vec<bool> = dcs.iter().map(|c| *c < chroma_band).collect();
        let shade = ShadeMap::fit((&dq, &chroma_ok), &cell, &seed, (sw, sh), band)?;
        let explained = dq
            .iter()
            .zip(&dcs)
            .zip(&cell)
            .filter(|((q, c), &i)| {
                (**q - f64::from(shade.grid[i])).abs() < SURFACE_LUMA && **c < SURFACE_CHROMA
            })
            .count() as f64
            / dq.len() as f64;
        // One table keeps its colour across the image; the light map changes brightness only,
        // so the cubic's chromaticity at the table's samples is the model's.
        let colour_drift = colour_drift(&coef, &pos, &dq, &dcs, &cell, &shade);
        if colour_drift > MAX_COLOUR_DRIFT {
            return Err(
                NoTable::MixedSurface { drift: colour_drift, limit: MAX_COLOUR_DRIFT }.into()
            );
        }
        Ok(TableModel {
            colour_drift,
            grown_fraction: shade.grown,
            explained_fraction: explained,
            shade,
            luma,
            coef,
            w: w as f64,
            h: h as f64,
            luma_sigma: sq,
            chroma_sigma: sc,
            surface_fraction: fraction,
        })
    }

    /// The table's BGR colour (0–255) at pixel (u = column, v = row): the cubic times the
    /// light it misses there.
    pub fn at(&self, u: f64, v: f64) -> [f64; 3] {
        let t = terms((u + 0.5) / self.w * 2.0 - 1.0, (v + 0.5) / self.h * 2.0 - 1.0);
        let mut c = [0.0; 3];
        for (tk, ck) in t.iter().zip(&self.coef) {
            for k in 0..3 {
                c[k] += tk * ck[k];
            }
        }
        let f = self.shade.at(u, v, self.w, self.h).exp();
        c.map(|x| x * f)
    }

    /// The cubic along row `v` as a cubic in the column's normalised x, per channel: the
    /// coefficients of 1, x, x², x³ (the terms of [`terms`] grouped by powers of x).
    fn cubic_row(&self, v: f64) -> [[f64; 4]; 3] {
        let y = (v + 0.5) / self.h * 2.0 - 1.0;
        let c = &self.coef;
        [0, 1, 2].map(|k| {
            [
                c[0][k] + y * (c[1][k] + y * (c[2][k] + y * c[3][k])),
                c[4][k] + y * (c[5][k] + y * c[6][k]),
                c[7][k] + y * c[8][k],
                c[9][k],
            ]
        })
    }

    /// The pixels unlike the table, and each pixel's contrast with the table. The mask
    /// is 255 where a pixel of `frame` inside `mask` is much darker ([`DARK_RATIO`]), much
    /// brighter (beyond 4 σ of the table's own spread, at least 16 %) or of another
    /// chromaticity (beyond 8 σ, at least 0.03; not judged on near-black pixels, whose
    /// chromaticity is noise) than the table at its place (8-bit); the ratio image is
    /// ln(brightness / the table's brightness there) (32-bit float, 0 outside `mask`). Both
    /// the frame's size.
    pub fn unlike(&self, frame: &Mat, mask: &Mat) -> opencv::Result<(Mat, Mat)> {
        let (w, h) = (frame.cols() as usize, frame.rows() as usize);
        let mut out =
            Mat::new_rows_cols_with_default(h as i32, w as i32, core::CV_8UC1, Scalar::all(0.0))?;
        let mut contrast =
            Mat::new_rows_cols_with_default(h as i32, w as i32, core::CV_32FC1, Scalar::all(0.0))?;
        let bright = (4.0 * self.luma_sigma).max(0.15).exp();
        let chroma = (8.0 * self.chroma_sigma).max(0.03);
        let (fb, mb) = (frame.data_bytes()?, mask.data_bytes()?);
        let ob = out.data_bytes_mut()?;
        let rb = contrast.data_typed_mut::<f32>()?;
        // The table's colour as [`TableModel::at`] gives it, without its per-pixel costs: the
        // light map resized once, the cubic by rows (Horner in x).
        let shade = self.shade.factors(w, h)?;
        for y in 0..h {
            let row = self.cubic_row(y as f64);
            for x in 0..w {
                let i = y * w + x;
                if mb[i] == 0 {
                    continue;
                }
                let p = [fb[3 * i] as f64, fb[3 * i + 1] as f64, fb[3 * i + 2] as f64];
                let (l, c) = luma_chroma(p);
                let xn = (x as f64 + 0.5) / self.w * 2.0 - 1.0;
                let f = f64::from(shade[i]);
                let table = [0, 1, 2].map(|k| {
                    let a = &row[k];
                    (f * (a[0] + xn * (a[1] + xn * (a[2] + xn * a[3])))).max(0.0)
                });
                let (lt, ct) = luma_chroma(table);
                let q = l / lt;
                rb[i] = ((l - lt) / self.luma) as f32;
                let dc = (c[0] - ct[0]).hypot(c[1] - ct[1]);
                // In shade the table's chromaticity drifts (light bounced off a coloured
                // object, noise over less light): the darker, the more drift allowed.
                let drift = 1.0 + 2.0 * (1.0 - q).max(0.0);
                if q < DARK_RATIO || q > bright || (q > 0.3 && dc > chroma * drift) {
                    ob[i] = 255;
                }
            }
        }
        Ok((out, contrast))
    }
}

/// How many of the most common colours the surface fit is started from.
const START_BINS: usize = 6;

/// A smooth surface fitted from one start.
struct SurfaceFit {
    coef: [[f64; 3]; TERMS],
    /// Robust spread of ln(brightness ratio) and of chromaticity distance on the inliers.
    sq: f64,
    sc: f64,
    inlier: Vec<bool>,
    /// Share of the samples within [`SURFACE_LUMA`] and [`SURFACE_CHROMA`] of the fit.
    fraction: f64,
    /// The samples of the start colour.
    seed: Vec<bool>,
}

/// The cubic fitted robustly from the samples `inlier` marks (the start): 8 refits on the
/// samples that agree with the last fit, within wide bands first (`narrow`: the narrowest
/// bands the surface's own spread may set, so that it does not bend into an alike surface
/// next to it), then bands set by the surface's own spread. `None` when too few samples determine it.
fn refine(
    pos: &[[f64; TERMS]],
    col: &[[f64; 3]],
    lc: &[(f64, [f64; 2])],
    seed: Vec<bool>,
    narrow: bool,
) -> Option<SurfaceFit> {
    let mut inlier = seed.clone();
    let mut coef = [[0.0; 3]; TERMS];
    {
        let n = inlier.iter().filter(|b| **b).count().max(1) as f64;
        for (c, _) in col.iter().zip(&inlier).filter(|(_, b)| **b) {
            for k in 0..3 {
                coef[0][k] += c[k] / n;
            }
        }
    }
    let (mut sq, mut sc): (f64, f64) = (0.1, 0.02);
    for it in 0..8 {
        // Wide bands first, then bands set by the table's own spread (bounded, so a
        // textured image cannot widen them into accepting everything).
        let (bq, bc) = if it < 3 && !narrow {
            (0.25, 0.04)
        } else if it < 3 {
            (0.08, 0.012)
        } else {
            ((4.0 * sq).clamp(0.08, 0.25), (4.0 * sc).clamp(0.012, 0.04))
        };
        let (dq, dcs) = residuals(&coef, pos, lc);
        for i in 0..col.len() {
            inlier[i] = dq[i].abs() < bq && dcs[i] < bc;
        }
        let mut aq: Vec<f64> = dq.iter().zip(&inlier).filter(|x| *x.1).map(|x| *x.0).collect();
        let med = {
            let mut t = aq.clone();
            let k = t.len() / 2;
            if t.is_empty() {
                0.0
            } else {
                *t.select_nth_unstable_by(k, f64::total_cmp).1
            }
        };
        for v in aq.iter_mut() {
            *v = (*v - med).abs();
        }
        let mut ac: Vec<f64> = dcs.iter().zip(&inlier).filter(|x| *x.1).map(|x| *x.0).collect();
        sq = robust_sigma(&mut aq).max(0.005);
        sc = robust_sigma(&mut ac).max(0.001);
        coef = solve(pos, col, &inlier)?;
    }
    let (dq, dcs) = residuals(&coef, pos, lc);
    let on = dq.iter().zip(&dcs).filter(|(q, c)| q.abs() < SURFACE_LUMA && **c < SURFACE_CHROMA);
    let fraction = on.count() as f64 / col.len() as f64;
    Some(SurfaceFit { coef, sq, sc, inlier, fraction, seed })
}

/// The model's colour drift over the table ([`TableModel::colour_drift`]): over the samples
/// within [`SURFACE_LUMA`] and [`SURFACE_CHROMA`] of the cubic times the light map (`dq`, `dcs`
/// their residuals, `cell` their cells), the 95th percentile of the distance of the cubic's
/// chromaticity from its median. 0 when no sample is on the table.
fn colour_drift(
    coef: &[[f64; 3]; TERMS],
    pos: &[[f64; TERMS]],
    dq: &[f64],
    dcs: &[f64],
    cell: &[usize],
    shade: &ShadeMap,
) -> f64 {
    let chroma: Vec<[f64; 2]> = pos
        .iter()
        .zip(dq.iter().zip(dcs))
        .zip(cell)
        .filter(|((_, (q, c)), &i)| {
            (**q - f64::from(shade.grid[i])).abs() < SURFACE_LUMA && **c < SURFACE_CHROMA
        })
        .map(|((t, _), _)| {
            let mut m = [0.0; 3];
            for (tk, ck) in t.iter().zip(coef) {
                for k in 0..3 {
                    m[k] += tk * ck[k];
                }
            }
            luma_chroma(m.map(|v| v.max(0.0))).1
        })
        .collect();
    if chroma.is_empty() {
        return 0.0;
    }
    let median = |k: usize| {
        let mut v: Vec<f64> = chroma.iter().map(|c| c[k]).collect();
        let n = v.len() / 2;
        *v.select_nth_unstable_by(n, f64::total_cmp).1
    };
    let (b, g) = (median(0), median(1));
    let mut d: Vec<f64> = chroma.iter().map(|c| (c[0] - b).hypot(c[1] - g)).collect();
    let k = (d.len() - 1) * 95 / 100;
    *d.select_nth_unstable_by(k, f64::total_cmp).1
}

/// The share of the table area's rim (its samples next to the image border or to a cell
/// outside the table area) that a surface holds, on the reduced grid (`on` per sample,
/// `cell` its cell of the `sw × sh` grid). The table is what the objects lie on: it
/// surrounds them and so meets the border around them, while objects meet it only where
/// they are cut by it (water_coins.jpg: the white ground holds 93 % of the rim, the
/// coins, which cover more of the image, 2.5 %).
fn border_share(on: &[bool], cell: &[usize], (sw, sh): (usize, usize)) -> f64 {
    // -1 outside the table area, 0 off the surface, 1 on it.
    let mut g = vec![-1i8; sw * sh];
    for (&o, &c) in on.iter().zip(cell) {
        g[c] = i8::from(o);
    }
    let at = |x: i64, y: i64| -> i8 {
        if x < 0 || y < 0 || x >= sw as i64 || y >= sh as i64 {
            -1
        } else {
            g[y as usize * sw + x as usize]
        }
    };
    let (mut rim, mut held) = (0usize, 0usize);
    for (i, &v) in g.iter().enumerate() {
        let (x, y) = ((i % sw) as i64, (i / sw) as i64);
        let at_rim =
            [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|(dx, dy)| at(x + dx, y + dy) < 0);
        if v >= 0 && at_rim {
            rim += 1;
            held += usize::from(v == 1);
        }
    }
    held as f64 / rim.max(1) as f64
}

/// Whether surface `a` (a fit and its [`border_share`]) is the table rather than `b`: a
/// surface that can be a table ([`MIN_SURFACE_FRACTION`]) before one that cannot; of two
/// that can, the one that meets the border around the other ([`BORDER_MARGIN`] more of the
/// rim); otherwise the one that explains more of the image.
fn lies_under(a: &(SurfaceFit, f64), b: &(SurfaceFit, f64)) -> bool {
    let (ta, tb) = (a.0.fraction >= MIN_SURFACE_FRACTION, b.0.fraction >= MIN_SURFACE_FRACTION);
    if ta != tb {
        return ta;
    }
    if ta && (a.1 - b.1).abs() > BORDER_MARGIN {
        return a.1 > b.1;
    }
    a.0.fraction > b.0.fraction
}

/// Whether fit `i` of `fits` (each with its samples on it) is two surfaces, one beside or on
/// the other: two other fits, disjoint (sharing under [`DISJOINT`] of the smaller's samples),
/// each hold at least [`PART_OF`] of its samples, together all but [`PART_OF`] of them. A
/// cubic with wide bands bends from one surface to the next when they are alike (a white
/// sheet on a pale grey table, seen at a slant, the far table as bright as the near sheet);
/// fits with narrow bands keep them apart, and the one below is then chosen by its rim.
fn two_surfaces(fits: &[(SurfaceFit, f64, Vec<bool>)], i: usize) -> bool {
    let count = |a: &[bool], b: &[bool]| a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let on = |a: &[bool]| a.iter().filter(|x| **x).count();
    let a = &fits[i].2;
    let na = on(a);
    if na == 0 {
        return false;
    }
    let share = |n: usize| n as f64 / na as f64;
    let others: Vec<&Vec<bool>> =
        fits.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, f)| &f.2).collect();
    for (j, b) in others.iter().enumerate() {
        for c in &others[j + 1..] {
            if (count(b, c) as f64) >= DISJOINT * on(b).min(on(c)).max(1) as f64 {
                continue;
            }
            let (ab, ac) = (count(a, b), count(a, c));
            if share(ab) >= PART_OF && share(ac) >= PART_OF && share(ab + ac) >= 1.0 - PART_OF {
                return true;
            }
        }
    }
    false
}

/// Most of the smaller surface's samples two fits may share and still be two surfaces.
const DISJOINT: f64 = 0.1;

/// Least share of a fit's samples each of two surfaces must hold for the fit to be their
/// blend, and most the two may leave of it.
const PART_OF: f64 = 0.2;

/// How much more of the rim one surface must hold than another to be the one the other lies
/// on: well beyond what the same surface fitted from neighbouring starts varies by (stuff.jpg:
/// 0.89–0.91), well under what a table and its objects differ by (water_coins.jpg: 0.93
/// against 0.03).
const BORDER_MARGIN: f64 = 0.2;

/// ln(brightness ratio) and chromaticity distance of each sample from the model.
fn residuals(
    coef: &[[f64; 3]; TERMS],
    pos: &[[f64; TERMS]],
    lc: &[(f64, [f64; 2])],
) -> (Vec<f64>, Vec<f64>) {
    pos.iter()
        .zip(lc)
        .map(|(t, (l, c))| {
            let mut m = [0.0; 3];
            for (tk, ck) in t.iter().zip(coef) {
                for k in 0..3 {
                    m[k] += tk * ck[k];
                }
            }
            let (lm, cm) = luma_chroma(m.map(|v| v.max(0.0)));
            ((l / lm).ln(), (c[0] - cm[0]).hypot(c[1] - cm[1]))
        })
        .unzip()
}

/// Least squares of the cubic on the inlier samples, all three channels at once; `None` when
/// too few inliers determine it.
fn solve(pos: &[[f64; TERMS]], col: &[[f64; 3]], inlier: &[bool]) -> Option<[[f64; 3]; TERMS]> {
    let mut ata = nalgebra::SMatrix::<f64, TERMS, TERMS>::zeros();
    let mut atb = nalgebra::SMatrix::<f64, TERMS, 3>::zeros();
    let mut n = 0usize;
    for ((t, c), _) in pos.iter().zip(col).zip(inlier).filter(|x| *x.1) {
        n += 1;
        for i in 0..TERMS {
            for j in 0..TERMS {
                ata[(i, j)] += t[i] * t[j];
            }
            for k in 0..3 {
                atb[(i, k)] += t[i] * c[k];
            }
        }
    }
    if n < 3 * TERMS {
        return None;
    }
    // A little ridge: a surface seen only in part of the image leaves high-order terms
    // unconstrained there.
    for i in 1..TERMS {
        ata[(i, i)] += 1e-3 * n as f64;
    }
    let x = ata.cholesky()?.solve(&atb);
    let mut out = [[0.0; 3]; TERMS];
    for (i, row) in out.iter_mut().enumerate() {
        for (k, v) in row.iter_mut().enumerate() {
            *v = x[(i, k)];
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(w: i32, h: i32, px: impl Fn(i32, i32) -> [u8; 3]) -> Mat {
        let mut m = Mat::new_rows_cols_with_default(h, w, core::CV_8UC3, Scalar::all(0.0)).unwrap();
        let b = m.data_bytes_mut().unwrap();
        for y in 0..h {
            for x in 0..w {
                let i = 3 * (y * w + x) as usize;
                b[i..i + 3].copy_from_slice(&px(x, y));
            }
        }
        m
    }

    fn full(w: i32, h: i32) -> Mat {
        Mat::new_rows_cols_with_default(h, w, core::CV_8UC1, Scalar::all(255.0)).unwrap()
    }

    #[test]
    fn a_vignetted_table_is_table_and_a_dark_disc_on_it_is_not() {
        let (w, h) = (200, 150);
        let img = frame(w, h, |x, y| {
            let (dx, dy) = ((x - 100) as f64 / 100.0, (y - 75) as f64 / 100.0);
            let shade = 1.0 - 0.45 * (dx * dx + dy * dy); // dark corners
            if (x - 60).pow(2) + (y - 60).pow(2) < 15 * 15 {
                [30, 30, 35]
            } else {
                [(150.0 * shade) as u8, (160.0 * shade) as u8, (175.0 * shade) as u8]
            }
        });
        let mask = full(w, h);
        let m = TableModel::fit(&img, &mask).unwrap();
        let (u, _) = m.unlike(&img, &mask).unwrap();
        let b = u.data_bytes().unwrap();
        assert_eq!(b[(60 * w + 60) as usize], 255, "the disc");
        for (x, y) in [(1, 1), (198, 148), (100, 75), (198, 2)] {
            assert_eq!(b[(y * w + x) as usize], 0, "table at ({x}, {y})");
        }
    }

    #[test]
    fn a_pool_of_light_among_bright_discs_is_table_and_the_discs_are_not() {
        // A dark table lit more in one corner, under a grid of discs brighter than the table
        // everywhere, 1.6× its lit corner: the light map must keep both apart. (A cubic alone
        // passes here too; what it does not follow is coins.png's light, which
        // tests/perception/photos.rs checks; a sharper pool than this one is beyond both.)
        let (w, h) = (240, 180);
        let centres: Vec<(i32, i32)> =
            (0..5).flat_map(|i| (0..4).map(move |j| (26 + 47 * i, 24 + 44 * j))).collect();
        let img = frame(w, h, |x, y| {
            let (dx, dy) = ((x - 230) as f64 / 45.0, (y - 170) as f64 / 45.0);
            let table = 45.0 + 100.0 * (-(dx * dx + dy * dy) / 2.0).exp();
            let disc = centres.iter().any(|(cx, cy)| (x - cx).pow(2) + (y - cy).pow(2) < 16 * 16);
            let v = if disc { 230.0 } else { table } as u8;
            [v, v, v]
        });
        let mask = full(w, h);
        let m = TableModel::fit(&img, &mask).unwrap();
        let (u, _) = m.unlike(&img, &mask).unwrap();
        let b = u.data_bytes().unwrap();
        for (cx, cy) in &centres {
            assert_eq!(b[(cy * w + cx) as usize], 255, "the disc at ({cx}, {cy})");
        }
        // The table between the discs, in the dark and in the pool of light.
        for (x, y) in [(49, 46), (193, 156), (237, 178), (214, 134), (2, 2)] {
            assert_eq!(b[(y * w + x) as usize], 0, "table at ({x}, {y})");
        }
    }

    #[test]
    fn the_table_is_the_surface_round_the_objects_even_when_they_cover_more() {
        // Brown discs over 57 % of a white ground, touching, none at the border: the discs'
        // colour is the image's most common and explains more of it, but the ground holds its
        // rim, so it is the table (a scan of heaped coins).
        let (w, h) = (240, 200);
        let r = 21;
        let centres: Vec<(i32, i32)> =
            (0..5).flat_map(|i| (0..4).map(move |j| (36 + 42 * i, 37 + 42 * j))).collect();
        let img = frame(w, h, |x, y| {
            let disc = centres.iter().any(|(cx, cy)| (x - cx).pow(2) + (y - cy).pow(2) < r * r);
            if disc {
                [40, 90, 130]
            } else {
                [235, 238, 240]
            }
        });
        let mask = full(w, h);
        let m = TableModel::fit(&img, &mask).unwrap();
        let (u, _) = m.unlike(&img, &mask).unwrap();
        let b = u.data_bytes().unwrap();
        for (cx, cy) in &centres {
            assert_eq!(b[(cy * w + cx) as usize], 255, "the disc at ({cx}, {cy})");
        }
        // The ground at the border and between four discs.
        for (x, y) in [(2, 2), (237, 197), (57, 58), (141, 100)] {
            assert_eq!(b[(y * w + x) as usize], 0, "table at ({x}, {y})");
        }
    }

    #[test]
    fn the_hot_loop_compares_with_the_table_at_every_pixel() {
        // `unlike` evaluates the model by rows and a resized light map: the same table as
        // `at`, to float precision, on coins-like uneven light (which the light map follows).
        let (w, h) = (203, 151);
        let img = frame(w, h, |x, y| {
            let (dx, dy) = ((x - 190) as f64 / 40.0, (y - 140) as f64 / 40.0);
            let v = (50.0 + 90.0 * (-(dx * dx + dy * dy) / 2.0).exp()) as u8;
            if (x - 60).pow(2) + (y - 50).pow(2) < 20 * 20 {
                [220, 220, 225]
            } else {
                [v, v.saturating_add(6), v.saturating_add(12)]
            }
        });
        let mask = full(w, h);
        let m = TableModel::fit(&img, &mask).unwrap();
        let shade = m.shade.factors(w as usize, h as usize).unwrap();
        for (x, y) in [(0usize, 0usize), (202, 150), (101, 75), (37, 140), (180, 3)] {
            let row = m.cubic_row(y as f64);
            let xn = (x as f64 + 0.5) / m.w * 2.0 - 1.0;
            let f = f64::from(shade[y * w as usize + x]);
            let want = m.at(x as f64, y as f64);
            for k in 0..3 {
                let a = &row[k];
                let got = f * (a[0] + xn * (a[1] + xn * (a[2] + xn * a[3])));
                assert!((got - want[k]).abs() < 1e-3 * want[k].abs().max(1.0), "{got} {want:?}");
            }
        }
    }

    #[test]
    fn bad_images_say_why() {
        let mask = full(8, 8);
        assert!(matches!(
            TableModel::fit(&frame(8, 8, |_, _| [100; 3]), &mask),
            Err(BackgroundError::NoTable(NoTable::TooSmall { w: 8, h: 8, .. }))
        ));
        let mask = full(64, 64);
        assert!(matches!(
            TableModel::fit(&frame(64, 64, |_, _| [0; 3]), &mask),
            Err(BackgroundError::NoTable(NoTable::Black { brightest: 0 }))
        ));
        // Random colours everywhere: no smooth surface.
        let noise = frame(64, 64, |x, y| {
            let v = ((x * 7919 + y * 104729) % 251) as u8;
            [v, v.wrapping_mul(3), v.wrapping_mul(7)]
        });
        assert!(matches!(
            TableModel::fit(&noise, &mask),
            Err(BackgroundError::NoTable(NoTable::NoSurface { .. }))
        ));
    }
}
