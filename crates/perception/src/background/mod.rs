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

mod shade;
mod surface;

use std::collections::HashMap;

use opencv::core::{self, Mat, Scalar, Size};
use opencv::imgproc;
use opencv::prelude::*;

use shade::{ShadeMap, SHADE_BAND};
use surface::{
    border_share, colour_drift, lies_under, refine, two_surfaces, SurfaceFit, START_BINS,
};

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
