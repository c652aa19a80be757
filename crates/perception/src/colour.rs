//! Object colours: the exact HSV of a BGR colour and the mean colour of a region.

use opencv::core::{self, Mat, Point, Scalar, Vector};
use opencv::imgproc;

use mimesis_core::scene::Hsv;

/// Exact HSV of a BGR colour given as fractions in [0, 1]: hue in degrees, every component
/// in its range ([`Hsv::clamped`]).
pub fn bgr_to_hsv(b: f64, g: f64, r: f64) -> Hsv {
    Hsv::from_rgb([r, g, b])
}

/// Mean colour of the region inside a contour, eroded by two pixels (the rim blends with the
/// table), converted to HSV exactly.
pub fn mean_colour(frame: &Mat, contour: &Vector<Point>, w: i32, h: i32) -> opencv::Result<Hsv> {
    let r = imgproc::bounding_rect(contour)?;
    let pad = 2;
    let x0 = (r.x - pad).max(0);
    let y0 = (r.y - pad).max(0);
    let x1 = (r.x + r.width + pad).min(w);
    let y1 = (r.y + r.height + pad).min(h);
    let rect = core::Rect::new(x0, y0, x1 - x0, y1 - y0);
    let mut mask =
        Mat::new_rows_cols_with_default(rect.height, rect.width, core::CV_8UC1, Scalar::all(0.0))?;
    let shifted: Vector<Point> = contour.iter().map(|p| Point::new(p.x - x0, p.y - y0)).collect();
    let polys: Vector<Vector<Point>> = Vector::from_iter([shifted]);
    imgproc::fill_poly_def(&mut mask, &polys, Scalar::all(255.0))?;
    let mut inner = Mat::default();
    let k = imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(5, 5))?;
    imgproc::erode_def(&mask, &mut inner, &k)?;
    let use_mask = if core::count_non_zero(&inner)? >= 4 { inner } else { mask };
    let roi = Mat::roi(frame, rect)?;
    let m = core::mean(&roi, &use_mask)?;
    Ok(bgr_to_hsv(m[0] / 255.0, m[1] / 255.0, m[2] / 255.0))
}
