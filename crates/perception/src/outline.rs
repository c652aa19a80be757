//! The outer outlines of a binary mask: every blob's boundary, point by point (OpenCV's
//! `findContours` with `RETR_EXTERNAL` and no approximation), as every stage that turns a
//! mask into objects reads it.

use opencv::core::{Point, Vector};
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
