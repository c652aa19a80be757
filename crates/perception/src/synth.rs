//! Synthetic camera frames for tests and benchmarks, independent of the world's renderer: the
//! table, its markers, objects and the model hand, drawn through a table → image homography
//! with 4× supersampling (area-averaged, so edges are anti-aliased without widening shapes).

use opencv::core::{self, Mat, Point, Scalar, Size, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::hand_model::HandModel;
use mimesis_core::geom::{Homography, Superellipse};

/// An HSV colour (hue in degrees, s and v in [0, 1]) as BGR 0–255.
pub fn hsv_to_bgr(h: f64, s: f64, v: f64) -> [f64; 3] {
    let [r, g, b] = mimesis_core::scene::Hsv { h, s, v }.to_rgb();
    [255.0 * b, 255.0 * g, 255.0 * r]
}

/// A supersampled canvas in image pixels.
pub struct Canvas {
    big: Mat,
    h: Homography,
}

const K: f64 = 4.0;

impl Canvas {
    /// A `w × h` canvas filled with `bgr`, drawing table-frame shapes through `table_to_image`.
    pub fn new(
        w: i32,
        h: i32,
        bgr: [f64; 3],
        table_to_image: Homography,
    ) -> opencv::Result<Canvas> {
        let big = Mat::new_rows_cols_with_default(
            h * 4,
            w * 4,
            core::CV_8UC3,
            Scalar::new(bgr[0], bgr[1], bgr[2], 0.0),
        )?;
        Ok(Canvas { big, h: table_to_image })
    }

    /// Fills a polygon given in image pixels (pixel centres at integer coordinates).
    pub fn poly_px(&mut self, pts: &[[f64; 2]], bgr: [f64; 3]) -> opencv::Result<()> {
        let off = (K - 1.0) / 2.0;
        let p: Vector<Point> = pts
            .iter()
            .map(|q| Point::new((q[0] * K + off).round() as i32, (q[1] * K + off).round() as i32))
            .collect();
        let polys: Vector<Vector<Point>> = Vector::from_iter([p]);
        imgproc::fill_poly_def(&mut self.big, &polys, Scalar::new(bgr[0], bgr[1], bgr[2], 0.0))
    }

    /// Fills a polygon given in the table frame (metres).
    pub fn poly(&mut self, pts: &[[f64; 2]], bgr: [f64; 3]) -> opencv::Result<()> {
        let px: Vec<[f64; 2]> = pts.iter().filter_map(|p| self.h.apply(*p)).collect();
        self.poly_px(&px, bgr)
    }

    /// Draws the table (1.2 × 0.8 m, the contract's grey) and black marker discs.
    pub fn table(&mut self, markers: &[[f64; 2]]) -> opencv::Result<()> {
        self.poly(&[[0.0, 0.0], [1.2, 0.0], [1.2, 0.8], [0.0, 0.8]], hsv_to_bgr(200.0, 0.08, 0.6))?;
        for m in markers {
            let disc = Superellipse { a: 0.012, b: 0.012, m: 2.0, x: m[0], y: m[1], theta: 0.0 };
            self.poly(&disc.outline(64), [15.0, 15.0, 15.0])?;
        }
        Ok(())
    }

    /// Draws a superellipse object.
    pub fn object(&mut self, s: &Superellipse, hsv: (f64, f64, f64)) -> opencv::Result<()> {
        self.poly(&s.outline(256), hsv_to_bgr(hsv.0, hsv.1, hsv.2))
    }

    /// Draws the model hand at palm centre `(x, y)`, direction `theta`, with a sleeve running
    /// back towards `shoulder` (table frame).
    pub fn hand(
        &mut self,
        model: &HandModel,
        x: f64,
        y: f64,
        theta: f64,
        shoulder: [f64; 2],
    ) -> opencv::Result<()> {
        let (s, c) = theta.sin_cos();
        let at = |u: f64, v: f64| [x + c * u - s * v, y + s * u + c * v];
        let skin = hsv_to_bgr(15.0, 0.45, 0.75);
        // Sleeve from just behind the palm towards the shoulder.
        let wrist = at(-model.palm_half_length - 0.03, 0.0);
        let (dx, dy) = (shoulder[0] - wrist[0], shoulder[1] - wrist[1]);
        let l = dx.hypot(dy).max(1e-6);
        let (bx, by) = (dx / l, dy / l);
        let side = |d: f64, w: f64| [wrist[0] + bx * d - by * w, wrist[1] + by * d + bx * w];
        self.poly(
            &[side(0.0, 0.04), side(l + 0.3, 0.06), side(l + 0.3, -0.06), side(0.0, -0.04)],
            hsv_to_bgr(220.0, 0.35, 0.3),
        )?;
        // Bare wrist between sleeve and palm.
        self.poly(
            &[
                at(-model.palm_half_length - 0.035, 0.03),
                at(-0.02, 0.031),
                at(-0.02, -0.031),
                at(-model.palm_half_length - 0.035, -0.03),
            ],
            skin,
        )?;
        let palm = Superellipse {
            a: model.palm_half_length,
            b: model.palm_half_width,
            m: model.palm_m,
            x,
            y,
            theta,
        };
        self.poly(&palm.outline(96), skin)?;
        let capsule = |a: [f64; 2], b: [f64; 2], r: f64| -> Vec<[f64; 2]> {
            let ang = (b[1] - a[1]).atan2(b[0] - a[0]);
            let mut pts = Vec::new();
            for i in 0..=16 {
                let t = ang - std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / 16.0;
                pts.push([b[0] + r * t.cos(), b[1] + r * t.sin()]);
            }
            for i in 0..=16 {
                let t = ang + std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / 16.0;
                pts.push([a[0] + r * t.cos(), a[1] + r * t.sin()]);
            }
            pts
        };
        let base_u = model.palm_half_length - 0.008;
        for &(fv, l, w, spread) in &model.fingers {
            let a = at(base_u, fv);
            let b = at(base_u + l * spread.cos(), fv + l * spread.sin());
            self.poly(&capsule(a, b, w), skin)?;
        }
        let (tb, tt, tw) = model.thumb;
        self.poly(&capsule(at(tb[0], tb[1]), at(tt[0], tt[1]), tw), skin)
    }

    /// The frame: area-averaged to the final size.
    pub fn finish(&self) -> opencv::Result<Mat> {
        let mut out = Mat::default();
        let s = Size::new(self.big.cols() / 4, self.big.rows() / 4);
        imgproc::resize(&self.big, &mut out, s, 0.0, 0.0, imgproc::INTER_AREA)?;
        Ok(out)
    }
}

/// A table → image homography like an oblique camera on the robot's side: near edge wide at
/// the bottom of a 640×480 image, far edge shorter near the top.
pub fn oblique_camera() -> Homography {
    let table = [[0.0, 0.0], [1.2, 0.0], [1.2, 0.8], [0.0, 0.8]];
    let image = [[40.0, 440.0], [600.0, 440.0], [500.0, 90.0], [140.0, 90.0]];
    Homography::fit(&table, &image).expect("four points in general position")
}

/// The contract's six marker positions (near the corners and the long edges' middles).
pub const MARKERS: [[f64; 2]; 6] =
    [[0.05, 0.05], [1.15, 0.05], [1.15, 0.75], [0.05, 0.75], [0.6, 0.045], [0.6, 0.755]];
