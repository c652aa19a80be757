//! Drawing polygons by their exact pixel coverage (signed-area accumulation), with clipping
//! to the image and the helpers for outlines and lines: OpenCV's anti-aliased `fillPoly`
//! anti-aliases along x only and snaps horizontal edges to scanlines (docs/internals.md).

use opencv::core::{Mat, Point, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::{cv, SHIFT};
use crate::WorldError;

pub(super) fn to_px(p: [f64; 2]) -> Point {
    Point::new((p[0] * 16.0).round() as i32, (p[1] * 16.0).round() as i32)
}

/// Fills a polygon (pixels, pixel centres at integers) with `color` weighted by the exact
/// share of each pixel it covers, as a camera integrates light over its pixels. OpenCV's own
/// LINE_AA fill anti-aliases along x only: it snaps horizontal edges to scanlines (up to
/// ±0.5 px off in y), widens shapes by ≈ 0.7 px a side and moves them 0.09 px down on average
/// — which no camera does, and which showed up as a 0.12 mm bias in perceived object
/// positions. The coverage comes from `ab_glyph_rasterizer` (signed-area accumulation, as
/// font renderers do), in the polygon's bounding box.
pub(super) fn fill(img: &mut Mat, pts: &[[f64; 2]], color: Scalar) -> Result<(), WorldError> {
    if pts.len() < 3 || pts.iter().any(|p| !p[0].is_finite() || !p[1].is_finite()) {
        return Ok(());
    }
    let (w, h) = (img.cols() as i64, img.rows() as i64);
    let lo = |k: usize| pts.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
    let hi = |k: usize| pts.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
    let x0 = ((lo(0) - 1.0).floor() as i64).clamp(0, w);
    let y0 = ((lo(1) - 1.0).floor() as i64).clamp(0, h);
    let x1 = ((hi(0) + 2.0).ceil() as i64).clamp(0, w);
    let y1 = ((hi(1) + 2.0).ceil() as i64).clamp(0, h);
    if x1 <= x0 || y1 <= y0 {
        return Ok(());
    }
    let (bw, bh) = ((x1 - x0) as usize, (y1 - y0) as usize);
    // The rasterizer's cell i spans [i, i + 1]; pixel k of the image spans [k − ½, k + ½].
    // It wraps lines beyond its width into the next row, so the polygon (which may reach out
    // of the image) is clipped to the box first.
    let local: Vec<[f64; 2]> =
        pts.iter().map(|p| [p[0] - x0 as f64 + 0.5, p[1] - y0 as f64 + 0.5]).collect();
    let clipped = clip_to_box(&local, bw as f64, bh as f64);
    if clipped.len() < 3 {
        return Ok(());
    }
    let mut r = ab_glyph_rasterizer::Rasterizer::new(bw, bh);
    let pt = |p: [f64; 2]| ab_glyph_rasterizer::point(p[0] as f32, p[1] as f32);
    for (i, p) in clipped.iter().enumerate() {
        r.draw_line(pt(*p), pt(clipped[(i + 1) % clipped.len()]));
    }
    let cn = img.channels() as usize;
    let data = img.data_bytes_mut().map_err(cv("drawing"))?;
    let stride = w as usize * cn;
    r.for_each_pixel_2d(|x, y, a| {
        let f = a.clamp(0.0, 1.0) as f64;
        if f <= 0.0 {
            return;
        }
        let at = (y0 as usize + y as usize) * stride + (x0 as usize + x as usize) * cn;
        for (k, v) in data[at..at + cn].iter_mut().enumerate() {
            *v = (*v as f64 + (color[k.min(3)] - *v as f64) * f).round().clamp(0.0, 255.0) as u8;
        }
    });
    Ok(())
}

/// A closed polygon clipped to the box [0, w] × [0, h] (Sutherland–Hodgman, one side at a
/// time; right for the covered area of any polygon, convex or not).
pub(super) fn clip_to_box(pts: &[[f64; 2]], w: f64, h: f64) -> Vec<[f64; 2]> {
    // Each side: (axis, bound, keep where coordinate ≥ bound?).
    let sides = [(0, 0.0, true), (0, w, false), (1, 0.0, true), (1, h, false)];
    let mut poly = pts.to_vec();
    for (k, b, above) in sides {
        let inside = |p: &[f64; 2]| if above { p[k] >= b } else { p[k] <= b };
        let mut out = Vec::with_capacity(poly.len() + 4);
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let (pi, qi) = (inside(&p), inside(&q));
            if pi {
                out.push(p);
            }
            if pi != qi {
                let t = (b - p[k]) / (q[k] - p[k]);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        poly = out;
        if poly.is_empty() {
            break;
        }
    }
    poly
}

/// `pts` (a closed polygon in pixels, either orientation) with every vertex moved `d` pixels
/// inwards along the bisector of its two edges' normals.
pub(super) fn shrink(pts: &[[f64; 2]], d: f64) -> Vec<[f64; 2]> {
    let n = pts.len();
    if n < 3 {
        return pts.to_vec();
    }
    let twice_area: f64 = (0..n)
        .map(|i| {
            let (p, q) = (pts[i], pts[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    // Inward normal of edge p→q: left of it for a counter-clockwise polygon (positive area in
    // these coordinates), right of it otherwise.
    let side = twice_area.signum();
    let normal = |p: [f64; 2], q: [f64; 2]| {
        let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
        let l = ex.hypot(ey).max(1e-12);
        [-ey / l * side, ex / l * side]
    };
    (0..n)
        .map(|i| {
            let (prev, p, next) = (pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
            let (n0, n1) = (normal(prev, p), normal(p, next));
            let (bx, by) = (n0[0] + n1[0], n0[1] + n1[1]);
            // Mitre: the bisector scaled so that both edges move by d (capped at sharp corners).
            let cos = ((bx * n0[0] + by * n0[1]) / bx.hypot(by).max(1e-12)).max(0.25);
            let l = bx.hypot(by).max(1e-12);
            [p[0] + bx / l * d / cos, p[1] + by / l * d / cos]
        })
        .collect()
}

pub(super) fn outline(
    img: &mut Mat,
    pts: &[[f64; 2]],
    color: Scalar,
    thickness: i32,
) -> Result<(), WorldError> {
    let poly: Vector<Point> = pts.iter().map(|p| to_px(*p)).collect();
    let polys: Vector<Vector<Point>> = Vector::from_iter([poly]);
    imgproc::polylines(img, &polys, true, color, thickness, imgproc::LINE_AA, SHIFT)
        .map_err(cv("drawing"))
}

pub(super) fn line(
    img: &mut Mat,
    a: [f64; 2],
    b: [f64; 2],
    color: Scalar,
    thickness: i32,
) -> Result<(), WorldError> {
    imgproc::line(img, to_px(a), to_px(b), color, thickness.max(1), imgproc::LINE_AA, SHIFT)
        .map_err(cv("drawing"))
}

#[cfg(test)]
#[cfg(test)]
mod tests {
    use super::{fill, shrink};
    use opencv::core::{Mat, Scalar, CV_8UC1};
    use opencv::prelude::*;

    /// Where `fill` puts each edge of an axis-aligned rectangle: the covered area summed
    /// across the edge, along the middle row and column.
    #[test]
    fn fill_puts_edges_where_the_polygon_is_in_x_and_y() {
        for off in [0.0, 0.125, 0.3, 0.5, 0.71, 0.9] {
            let mut img =
                Mat::new_rows_cols_with_default(120, 120, CV_8UC1, Scalar::all(0.0)).unwrap();
            let (x0, y0, x1, y1) = (20.0 + off, 30.0 + off * 0.7, 90.0 + off * 0.3, 80.0 + off);
            fill(&mut img, &[[x0, y0], [x1, y0], [x1, y1], [x0, y1]], Scalar::all(255.0)).unwrap();
            let at = |x: i32, y: i32| *img.at_2d::<u8>(y, x).unwrap() as f64 / 255.0;
            let left = 54.5 - (10..55).map(|x| at(x, 55)).sum::<f64>();
            let right = 54.5 + (55..100).map(|x| at(x, 55)).sum::<f64>();
            let top = 54.5 - (20..55).map(|y| at(55, y)).sum::<f64>();
            let bottom = 54.5 + (55..90).map(|y| at(55, y)).sum::<f64>();
            for (got, want) in [(left, x0), (right, x1), (top, y0), (bottom, y1)] {
                assert!((got - want).abs() < 0.01, "offset {off}: edge at {got:.3}, not {want:.3}");
            }
        }
    }

    /// A polygon reaching out of the image covers exactly its part inside, and nothing wraps
    /// into other rows.
    #[test]
    fn fill_clips_polygons_at_the_image_border() {
        let mut img = Mat::new_rows_cols_with_default(40, 50, CV_8UC1, Scalar::all(0.0)).unwrap();
        fill(
            &mut img,
            &[[-30.0, 10.0], [20.25, 10.0], [20.25, 80.0], [-30.0, 80.0]],
            Scalar::all(255.0),
        )
        .unwrap();
        for y in 0..40 {
            for x in 0..50 {
                let v = *img.at_2d::<u8>(y, x).unwrap();
                // Pixel (x, y) spans [x − ½, x + ½]: rows from y = 10 (half covered at 10),
                // columns up to x = 20 (three quarters covered at 20).
                let cx = if x < 20 {
                    1.0
                } else if x == 20 {
                    0.75
                } else {
                    0.0
                };
                let cy = if y > 10 {
                    1.0
                } else if y == 10 {
                    0.5
                } else {
                    0.0
                };
                let want = (255.0f64 * cx * cy).round();
                assert!((v as f64 - want).abs() <= 1.0, "pixel ({x}, {y}) = {v}, not {want}");
            }
        }
    }

    #[test]
    fn shrink_moves_edges_inwards_in_either_orientation() {
        let ccw = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        let cw: Vec<[f64; 2]> = ccw.iter().rev().copied().collect();
        for poly in [ccw.to_vec(), cw] {
            for p in shrink(&poly, 0.5) {
                for c in p {
                    assert!((c - 0.5).abs() < 1e-9 || (c - 9.5).abs() < 1e-9, "{p:?}");
                }
            }
        }
    }
}
