//! The object mask of a photo (no calibration markers): pixels unlike the table model
//! ([`super::background::TableModel::unlike`]), cleaned, kept only on the table, holes
//! filled.
//!
//! **On the table.** The table is the largest connected stretch of table-like pixels; its
//! convex hull is where objects lie. A region of the photo that is mostly outside it (the dark
//! room around a back-lit panel, the floor beyond the table) is not an object, whatever its
//! colour. An object cut by the image border is inside the hull when the table reaches the
//! border around it.
//!
//! **Whole objects.** A closing joins an object's parts of different contrast (a lighter's
//! metal top and its body, a coin's relief); filling holes brings back what looks like table
//! inside an object (specular highlights on a sweet, a table-coloured label).

use opencv::core::{self, Mat, Point, Scalar, Size, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::background::TableModel;
use super::outline::{fill_outlines, mask_where, outer_outlines};

fn ellipse(d: i32) -> opencv::Result<Mat> {
    imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, Size::new(d, d))
}

/// The masks of a photo's objects (8-bit, the frame's size, 255 on).
pub struct PhotoMasks {
    /// Where objects are: regions unlike the table, on it, outlined by an edge, holes filled.
    pub objects: Mat,
    /// The pixels that are surely an object's: unlike the table, 2 px or more inside a region.
    pub sure: Mat,
    /// The objects' bodies, where touching objects are split (see `bodies`).
    pub bodies: Mat,
}

/// 255 where objects are in a BGR photo: unlike the table `model`, inside `table_mask`, on the
/// table (see the module doc), each region at least `min_area_px` pixels and outlined by an
/// edge, holes filled; and the pixels that are surely an object's: unlike the table, 2 px
/// or more inside a region (off its rim, off highlights). Both 8-bit, the frame's size.
pub fn objects_mask(
    frame: &Mat,
    table_mask: &Mat,
    model: &TableModel,
    min_area_px: f64,
) -> opencv::Result<PhotoMasks> {
    let (unlike, contrast) = model.unlike(frame, table_mask)?;
    let edges = ContrastEdges::of(&contrast, table_mask)?;
    // The opening is for the unlike pixels' specks; edges are thin by nature and join after.
    let mut opened = Mat::default();
    imgproc::morphology_ex_def(&unlike, &mut opened, imgproc::MORPH_OPEN, &ellipse(3)?)?;
    let mut raw = Mat::default();
    core::bitwise_or_def(&opened, &edges.mask, &mut raw)?;
    let mut closed = Mat::default();
    imgproc::morphology_ex_def(&raw, &mut closed, imgproc::MORPH_CLOSE, &ellipse(5)?)?;
    let support = table_support(&closed, table_mask)?;
    let support_area = core::count_non_zero(&support)? as f64;
    let (mut labels, mut stats, mut centroids) = (Mat::default(), Mat::default(), Mat::default());
    let n = imgproc::connected_components_with_stats(
        &closed,
        &mut labels,
        &mut stats,
        &mut centroids,
        8,
        core::CV_32S,
    )?;
    let (w, h) = (frame.cols() as usize, frame.rows() as usize);
    let mut inside = vec![0usize; n as usize];
    {
        let sb = support.data_bytes()?;
        let lb = labels.data_typed::<i32>()?;
        for i in 0..w * h {
            if lb[i] > 0 && sb[i] != 0 {
                inside[lb[i] as usize] += 1;
            }
        }
    }
    let mut keep = vec![false; n as usize];
    for k in 1..n {
        let st = |c: i32| *stats.at_2d::<i32>(k, c).unwrap_or(&0);
        let area = st(imgproc::CC_STAT_AREA) as f64;
        let (x, y) = (st(imgproc::CC_STAT_LEFT), st(imgproc::CC_STAT_TOP));
        let (bw, bh) = (st(imgproc::CC_STAT_WIDTH), st(imgproc::CC_STAT_HEIGHT));
        let at_border = x == 0 || y == 0 || x + bw >= w as i32 || y + bh >= h as i32;
        // An object cut by the image border in a corner of the table lies partly outside
        // the table's hull; it is kept when it is small beside the table (what encloses the
        // table, like a dark room round a panel, is not).
        let on_table =
            inside[k as usize] as f64 >= 0.5 * area || (at_border && area < 0.1 * support_area);
        keep[k as usize] = area >= min_area_px && on_table;
    }
    let lb = labels.data_typed::<i32>()?;
    let kept = mask_where(h as i32, w as i32, |i| keep[lb[i] as usize])?;
    let contours = outer_outlines(&kept, Point::new(0, 0))?;
    // Objects have an edge; a patch of darker or bluer table (the far corner of a vignetted
    // photo, where the smooth model falls short) fades into it.
    let outlined: Vector<Vector<Point>> =
        contours.iter().filter(|c| edges.outlines(c, w as i32, h as i32)).collect();
    let mut out = mask_where(h as i32, w as i32, |_| false)?;
    fill_outlines(&mut out, &outlined)?;
    let mut inner = Mat::default();
    imgproc::erode_def(&unlike, &mut inner, &ellipse(5)?)?;
    let mut sure = Mat::default();
    core::bitwise_and_def(&inner, &out, &mut sure)?;
    let body = bodies(&out, &unlike)?;
    Ok(PhotoMasks { objects: out, sure, bodies: body })
}

/// Least area of a stretch of table-like pixels that is table seen between objects rather
/// than a highlight or a table-coloured spot on one, pixels: the gap between three touching
/// coins 47 px across is ≈ 85 px.
const TABLE_GAP_PX: i32 = 40;

/// The bodies of the objects in the regions `out`: the pixels unlike the table, with the
/// stretches of table-like pixels under [`TABLE_GAP_PX`] among them filled (highlights,
/// spots), inside `out`. Objects lie on the table and the table shows between them: where
/// several touch, their region in `out` is one (its rims' edges join them), while their bodies
/// are kept apart by the table seen between them, which is where they are split. An object
/// told from the table only by its rim (white on white) has almost no body, and is not split.
fn bodies(out: &Mat, unlike: &Mat) -> opencv::Result<Mat> {
    let mut like = Mat::default();
    core::bitwise_not_def(unlike, &mut like)?;
    let (mut labels, mut stats, mut centroids) = (Mat::default(), Mat::default(), Mat::default());
    let n = imgproc::connected_components_with_stats(
        &like,
        &mut labels,
        &mut stats,
        &mut centroids,
        4,
        core::CV_32S,
    )?;
    let small: Vec<bool> = (0..n)
        .map(|k| *stats.at_2d::<i32>(k, imgproc::CC_STAT_AREA).unwrap_or(&0) < TABLE_GAP_PX)
        .collect();
    let mut body = unlike.clone();
    {
        let lb = labels.data_typed::<i32>()?;
        let (bb, ob) = (body.data_bytes_mut()?, out.data_bytes()?);
        for ((b, l), o) in bb.iter_mut().zip(lb).zip(ob) {
            if *o == 0 {
                *b = 0;
            } else if *l > 0 && small[*l as usize] {
                *b = 255;
            }
        }
    }
    Ok(body)
}

/// The edges of the contrast with the table ([`TableModel::unlike`]): its gradient
/// magnitude per pixel (Sobel on a copy smoothed by σ = 1 px), and where that is beyond 6
/// robust σ of the gradients over the table and at least 0.05 (a twentieth of the table's
/// brightness per pixel). Edges outline what differs from the table only at its rim (a white
/// ball on a pale table, a lighter's metal head); shading and vignetting change slowly and
/// give none; the 6 σ keeps the table's grain out. The contrast is a difference, not a
/// ratio: in a dark corner a ratio would magnify the sensor's and JPEG's noise.
struct ContrastEdges {
    /// Gradient magnitude, per pixel (32-bit float).
    magnitude: Vec<f32>,
    /// The edge threshold.
    threshold: f32,
    /// 255 on edges (8-bit).
    mask: Mat,
}

impl ContrastEdges {
    fn of(contrast: &Mat, table_mask: &Mat) -> opencv::Result<ContrastEdges> {
        let mut smooth = Mat::default();
        imgproc::gaussian_blur_def(contrast, &mut smooth, Size::new(5, 5), 1.0)?;
        let (mut gx, mut gy) = (Mat::default(), Mat::default());
        imgproc::sobel_def(&smooth, &mut gx, core::CV_32F, 1, 0)?;
        imgproc::sobel_def(&smooth, &mut gy, core::CV_32F, 0, 1)?;
        let mut mag = Mat::default();
        core::magnitude(&gx, &gy, &mut mag)?;
        // Sobel's 3×3 kernel weighs a unit slope 8.
        let magnitude: Vec<f32> = mag.data_typed::<f32>()?.iter().map(|v| v / 8.0).collect();
        // Inside the table area only, off its rim (the mask's edge is no edge of the image).
        let mut inner = Mat::default();
        imgproc::erode_def(table_mask, &mut inner, &ellipse(7)?)?;
        let ib = inner.data_bytes()?;
        let mut g: Vec<f32> =
            magnitude.iter().zip(ib).filter(|(_, m)| **m != 0).map(|(v, _)| *v).collect();
        let mut mask = Mat::new_rows_cols_with_default(
            contrast.rows(),
            contrast.cols(),
            core::CV_8UC1,
            Scalar::all(0.0),
        )?;
        if g.is_empty() {
            return Ok(ContrastEdges { magnitude, threshold: f32::INFINITY, mask });
        }
        let k = g.len() / 2;
        // Most of the image is table: the median gradient magnitude is the table's scale.
        let med = *g.select_nth_unstable_by(k, f32::total_cmp).1;
        let threshold = (6.0 * 1.4826 * med).max(0.05);
        let ob = mask.data_bytes_mut()?;
        for (i, v) in magnitude.iter().enumerate() {
            if ib[i] != 0 && *v > threshold {
                ob[i] = 255;
            }
        }
        Ok(ContrastEdges { magnitude, threshold, mask })
    }

    /// Whether a region's outline (its points off the image border) runs along an edge: the
    /// median, over those points, of the strongest gradient within 1 px reaches half the edge
    /// threshold. An outline wholly on the border is not judged (true).
    fn outlines(&self, contour: &Vector<Point>, w: i32, h: i32) -> bool {
        let mut g: Vec<f32> = contour
            .iter()
            .filter(|p| p.x > 1 && p.y > 1 && p.x < w - 2 && p.y < h - 2)
            .map(|p| {
                let mut best = 0.0f32;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        best = best.max(self.magnitude[((p.y + dy) * w + p.x + dx) as usize]);
                    }
                }
                best
            })
            .collect();
        if g.len() < 8 {
            return true;
        }
        let k = g.len() / 2;
        *g.select_nth_unstable_by(k, f32::total_cmp).1 >= 0.5 * self.threshold
    }
}

/// The convex hull of the largest connected stretch of table pixels (inside `table_mask`, not
/// in `objects`), filled: where objects may lie.
fn table_support(objects: &Mat, table_mask: &Mat) -> opencv::Result<Mat> {
    let mut not_obj = Mat::default();
    core::bitwise_not_def(objects, &mut not_obj)?;
    let mut table = Mat::default();
    core::bitwise_and_def(&not_obj, table_mask, &mut table)?;
    let mut contours: Vector<Vector<Point>> = Vector::new();
    imgproc::find_contours_def(
        &table,
        &mut contours,
        imgproc::RETR_EXTERNAL,
        imgproc::CHAIN_APPROX_SIMPLE,
    )?;
    let mut support = Mat::new_rows_cols_with_default(
        objects.rows(),
        objects.cols(),
        core::CV_8UC1,
        Scalar::all(0.0),
    )?;
    let largest = contours.iter().max_by(|a, b| {
        let (ia, ib) = (imgproc::contour_area_def(a), imgproc::contour_area_def(b));
        ia.unwrap_or(0.0).total_cmp(&ib.unwrap_or(0.0))
    });
    if let Some(c) = largest {
        let mut hull: Vector<Point> = Vector::new();
        imgproc::convex_hull(&c, &mut hull, false, true)?;
        imgproc::fill_convex_poly_def(&mut support, &hull, Scalar::all(255.0))?;
    }
    Ok(support)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vignetted off-white table (a 20 % fall-off to the corners) with, on it, a white disc
    /// barely brighter than the table (by 6 %: no brightness or colour test takes it) whose
    /// rim is shaded, as a real ball's is, and a grey shadow beside it.
    fn white_on_white() -> Mat {
        let (w, h) = (240, 180);
        let mut m = Mat::new_rows_cols_with_default(h, w, core::CV_8UC3, Scalar::all(0.0)).unwrap();
        let b = m.data_bytes_mut().unwrap();
        for y in 0..h {
            for x in 0..w {
                let (dx, dy) = ((x - 120) as f64 / 120.0, (y - 90) as f64 / 120.0);
                let shade = 1.0 - 0.2 * (dx * dx + dy * dy);
                let r = ((x - 100) as f64).hypot((y - 80) as f64);
                // A soft shadow: its penumbra 8 px wide.
                let ds = ((x - 114) as f64).hypot((y - 94) as f64);
                let dark = 1.0 - 0.25 * ((34.0 - ds) / 8.0).clamp(0.0, 1.0);
                let v = if r < 25.0 {
                    // Face and a 4 px rim shaded down to 70 %.
                    245.0 * (1.0 - 0.3 * ((r - 21.0) / 4.0).clamp(0.0, 1.0))
                } else {
                    230.0 * shade * dark
                };
                let i = 3 * (y * w + x) as usize;
                b[i..i + 3].copy_from_slice(&[v as u8, v as u8, (v * 0.98) as u8]);
            }
        }
        m
    }

    #[test]
    fn a_white_ball_on_a_white_table_is_found_whole_by_its_rim_and_its_shadow_is_not() {
        let img = white_on_white();
        let full = Mat::new_rows_cols_with_default(
            img.rows(),
            img.cols(),
            core::CV_8UC1,
            Scalar::all(255.0),
        )
        .unwrap();
        let model = TableModel::fit(&img, &full).unwrap();
        let mask = objects_mask(&img, &full, &model, 80.0).unwrap().objects;
        let cs = outer_outlines(&mask, Point::new(0, 0)).unwrap();
        assert_eq!(cs.len(), 1, "one object");
        let r = imgproc::bounding_rect(&cs.get(0).unwrap()).unwrap();
        // The disc spans 75–125 × 55–105: found whole (its face filled, not just its rim),
        // the shadow (to x = 148, y = 128) left out. Within 4 px: where the rim's two slopes
        // differ the mask follows the steeper, here the inner one (the sub-pixel edge step
        // that follows in `objects` places the outline).
        assert!((r.x - 75).abs() <= 4 && (r.y - 55).abs() <= 4, "{r:?}");
        assert!((r.x + r.width - 125).abs() <= 4 && (r.y + r.height - 105).abs() <= 4, "{r:?}");
    }
}
