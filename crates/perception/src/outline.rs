//! Binary masks as the stages that turn pixels into objects use them: made from a per-pixel
//! test, outlined (every blob's outer boundary, point by point: OpenCV's `findContours` with
//! `RETR_EXTERNAL` and no approximation), and filled back from outlines.

use opencv::core::{self, Point, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

/// The outer outline of every blob of non-zero pixels of the 8-bit `mask`, each a closed
/// chain of neighbouring pixels (x right, y down), moved by `offset` (a region of interest's
/// top-left corner in the full image, or `(0, 0)`). Holes are not outlined.
pub fn outer_outlines(mask: &Mat, offset: Point) -> opencv::Result<Vector<Vector<Point>>> {
    let mut out = Vector::new();
    imgproc::find_contours(
        mask,
        &mut out,
        imgproc::RETR_EXTERNAL,
        imgproc::CHAIN_APPROX_NONE,
        offset,
    )?;
    Ok(out)
}

/// An 8-bit mask of `rows × cols` pixels: 255 where `inside(i)` holds for the pixel of
/// row-major index `i`, 0 elsewhere.
pub fn mask_where(rows: i32, cols: i32, inside: impl Fn(usize) -> bool) -> opencv::Result<Mat> {
    let mut m = Mat::new_rows_cols_with_default(rows, cols, core::CV_8UC1, Scalar::all(0.0))?;
    for (i, b) in m.data_bytes_mut()?.iter_mut().enumerate() {
        if inside(i) {
            *b = 255;
        }
    }
    Ok(m)
}

/// Sets to 255 every pixel of `mask` on or inside one of `outlines` (from
/// [`outer_outlines`]: a blob's holes filled).
pub fn fill_outlines(mask: &mut Mat, outlines: &Vector<Vector<Point>>) -> opencv::Result<()> {
    imgproc::draw_contours(
        mask,
        outlines,
        -1,
        Scalar::all(255.0),
        imgproc::FILLED,
        imgproc::LINE_8,
        &core::no_array(),
        i32::MAX,
        Point::new(0, 0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_is_outlined_once_and_filled_whole() {
        // A 5 × 5 ring in a 7 × 7 image: one outer outline; filled, its hole is closed.
        let ring = mask_where(7, 7, |i| {
            let (x, y) = (i % 7, i / 7);
            (1..=5).contains(&x) && (1..=5).contains(&y) && !(x == 3 && y == 3)
        })
        .unwrap();
        let outlines = outer_outlines(&ring, Point::new(10, 20)).unwrap();
        assert_eq!(outlines.len(), 1);
        let first = outlines.get(0).unwrap().get(0).unwrap();
        assert!(first.x >= 11 && first.y >= 21, "moved by the offset: {first:?}");
        let mut filled = mask_where(7, 7, |_| false).unwrap();
        fill_outlines(&mut filled, &outer_outlines(&ring, Point::new(0, 0)).unwrap()).unwrap();
        let b = filled.data_bytes().unwrap();
        assert_eq!(b.iter().filter(|&&v| v == 255).count(), 25);
        assert_eq!(b[3 * 7 + 3], 255);
    }
}
