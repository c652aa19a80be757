//! Perception on images synthesised here with OpenCV (independent of the world's renderer):
//! a chessboard warped by a known homography, label images of known superellipses, and a
//! table scene drawn through a known camera homography.
#![cfg(feature = "vision")]

use mimesis::geom::{angle_diff_mod, Homography, Superellipse};
use mimesis::perception::synth::hsv_to_bgr;
use mimesis::perception::{calibrate, labels, perceive_scene_mat};
use mimesis::scene::Calibration;
use nalgebra::Matrix3;
use opencv::core::{self, Mat, Point, Scalar, Size, Vector};
use opencv::imgproc;
use opencv::prelude::*;

/// A table → image homography like the world camera's: oblique, far edge shorter.
fn camera() -> Homography {
    // Table corners → image corners (pixels), chosen by hand: near edge wide, far edge short.
    let table = [[0.0, 0.0], [1.2, 0.0], [1.2, 0.8], [0.0, 0.8]];
    let image = [[40.0, 440.0], [600.0, 440.0], [500.0, 90.0], [140.0, 90.0]];
    Homography::fit(&table, &image).unwrap()
}

/// Draws filled polygons (table frame) supersampled 4× and area-downsampled: anti-aliased.
struct Canvas {
    big: Mat,
    k: f64,
}

impl Canvas {
    fn new(w: i32, h: i32, bgr: [f64; 3]) -> Canvas {
        let k = 4.0;
        let big = Mat::new_rows_cols_with_default(
            h * 4,
            w * 4,
            core::CV_8UC3,
            Scalar::new(bgr[0], bgr[1], bgr[2], 0.0),
        )
        .unwrap();
        Canvas { big, k }
    }
    fn poly(&mut self, pts_px: &[[f64; 2]], bgr: [f64; 3]) {
        // Pixel centres at integer coordinates: the big image's pixel centre for (u, v) is at
        // k·u + (k − 1)/2.
        let off = (self.k - 1.0) / 2.0;
        let p: Vector<Point> = pts_px
            .iter()
            .map(|q| {
                Point::new(
                    (q[0] * self.k + off).round() as i32,
                    (q[1] * self.k + off).round() as i32,
                )
            })
            .collect();
        let polys: Vector<Vector<Point>> = Vector::from_iter([p]);
        imgproc::fill_poly_def(&mut self.big, &polys, Scalar::new(bgr[0], bgr[1], bgr[2], 0.0))
            .unwrap();
    }
    fn finish(&self) -> Mat {
        let mut out = Mat::default();
        let s = Size::new(self.big.cols() / 4, self.big.rows() / 4);
        imgproc::resize(&self.big, &mut out, s, 0.0, 0.0, imgproc::INTER_AREA).unwrap();
        out
    }
}

#[test]
fn chessboard_calibration_recovers_a_known_homography() {
    // A 9x6 inner-corner board (10x7 squares) of 25 mm squares, the first inner corner at the
    // table origin, rendered through a perspective homography.
    let (cols, rows, sq) = (9, 6, 0.025);
    // Table → image: the board seen obliquely, 1 mm ≈ 1.6–2.4 px.
    let table = [[-0.05, -0.05], [0.25, -0.05], [0.25, 0.175], [-0.05, 0.175]];
    let image = [[80.0, 420.0], [560.0, 430.0], [470.0, 90.0], [170.0, 80.0]];
    let truth = Homography::fit(&table, &image).unwrap();
    let inv = truth.inverse().unwrap();
    let (w, h) = (640, 480);
    let mut img = Mat::new_rows_cols_with_default(h, w, core::CV_8UC1, Scalar::all(200.0)).unwrap();
    // Render by inverse mapping with 4×4 supersampling per pixel.
    {
        let data = img.data_bytes_mut().unwrap();
        for v in 0..h {
            for u in 0..w {
                let mut acc = 0.0f64;
                for sy in 0..4 {
                    for sx in 0..4 {
                        let p = [
                            u as f64 + (sx as f64 - 1.5) / 4.0,
                            v as f64 + (sy as f64 - 1.5) / 4.0,
                        ];
                        let t = inv.apply(p).unwrap();
                        // Squares of the board cover [-sq, cols*sq] × [-sq, rows*sq].
                        let (i, j) = ((t[0] / sq + 1.0).floor(), (t[1] / sq + 1.0).floor());
                        let on_board =
                            i >= 0.0 && j >= 0.0 && i < (cols + 1) as f64 && j < (rows + 1) as f64;
                        acc += if on_board {
                            if (i as i64 + j as i64) % 2 == 0 {
                                20.0
                            } else {
                                235.0
                            }
                        } else {
                            200.0
                        };
                    }
                }
                data[(v * w + u) as usize] = (acc / 16.0).round() as u8;
            }
        }
    }
    let c = calibrate::chessboard(&img, cols, rows, sq, "synthetic").unwrap();
    assert_eq!(c.calibration.image_points.len(), 54);
    assert!(c.view.rms_px < 0.15, "rms {}", c.view.rms_px);
    // The recovered map agrees with the truth over the board (either corner order OpenCV
    // picks, the board's far corner is where the truth puts it, up to the board's symmetry).
    let mut worst: f64 = 0.0;
    for t in &c.calibration.table_points {
        let q = c.view.to_image(*t).unwrap();
        let d0 = truth.apply(*t).unwrap();
        let flipped =
            truth.apply([(cols - 1) as f64 * sq - t[0], (rows - 1) as f64 * sq - t[1]]).unwrap();
        let e =
            (q[0] - d0[0]).hypot(q[1] - d0[1]).min((q[0] - flipped[0]).hypot(q[1] - flipped[1]));
        worst = worst.max(e);
    }
    assert!(
        worst < 0.3,
        "worst corner error {worst} px; first corners {:?}, truth {:?} {:?}",
        &c.calibration.image_points[..3],
        truth.apply([0.0, 0.0]),
        truth.apply([sq, 0.0])
    );
    // No board: a clear error.
    let blank = Mat::new_rows_cols_with_default(h, w, core::CV_8UC1, Scalar::all(128.0)).unwrap();
    assert!(matches!(
        calibrate::chessboard(&blank, cols, rows, sq, "blank"),
        Err(calibrate::CalibrateError::NoChessboard { .. })
    ));
}

#[test]
fn label_image_fits_known_superellipses() {
    let (w, h) = (400, 300);
    let mut lab = Mat::new_rows_cols_with_default(h, w, core::CV_8UC1, Scalar::all(0.0)).unwrap();
    let shapes = [
        Superellipse { a: 60.0, b: 35.0, m: 2.0, x: 100.0, y: 90.0, theta: 0.4 },
        Superellipse { a: 45.0, b: 30.0, m: 4.0, x: 280.0, y: 100.0, theta: -0.7 },
        Superellipse { a: 40.0, b: 40.0, m: 1.3, x: 120.0, y: 220.0, theta: 0.2 },
        Superellipse { a: 50.0, b: 28.0, m: 3.0, x: 290.0, y: 225.0, theta: 1.2 },
    ];
    {
        let data = lab.data_bytes_mut().unwrap();
        for v in 0..h {
            for u in 0..w {
                for (k, s) in shapes.iter().enumerate() {
                    if s.contains(u as f64, v as f64) {
                        data[(v * w + u) as usize] = (k + 1) as u8;
                    }
                }
            }
        }
    }
    let mut lab32 = Mat::default();
    lab.convert_to(&mut lab32, core::CV_32S, 1.0, 0.0).unwrap();
    let fits = labels::fit_labels(&lab32).unwrap();
    assert_eq!(fits.regions.len(), 4);
    for (r, s) in fits.regions.iter().zip(&shapes) {
        assert!((r.a / s.a - 1.0).abs() < 0.015, "{r:?} vs {s:?}");
        assert!((r.b / s.b - 1.0).abs() < 0.015, "{r:?} vs {s:?}");
        assert!((r.m / s.m - 1.0).abs() < 0.08, "{r:?} vs {s:?}");
        assert!((r.x - s.x).hypot(r.y - s.y) < 0.3, "{r:?} vs {s:?}");
        if s.a / s.b > 1.2 {
            assert!(
                angle_diff_mod(r.theta, s.theta, std::f64::consts::PI) < 0.01,
                "{r:?} vs {s:?}"
            );
        }
    }
}

#[test]
fn synthetic_table_scene_is_reconstructed() {
    let cam = camera();
    let (w, h) = (640, 480);
    let mut canvas = Canvas::new(w, h, [30.0, 30.0, 35.0]); // dark floor
    let tab = |p: [f64; 2]| cam.apply(p).unwrap();
    let table_px: Vec<[f64; 2]> =
        [[0.0, 0.0], [1.2, 0.0], [1.2, 0.8], [0.0, 0.8]].iter().map(|p| tab(*p)).collect();
    canvas.poly(&table_px, hsv_to_bgr(200.0, 0.08, 0.6));
    let markers =
        [[0.05, 0.05], [1.15, 0.05], [1.15, 0.75], [0.05, 0.75], [0.6, 0.045], [0.6, 0.755]];
    for m in &markers {
        let disc = Superellipse { a: 0.012, b: 0.012, m: 2.0, x: m[0], y: m[1], theta: 0.0 };
        canvas.poly(
            &disc.outline(64).iter().map(|p| tab(*p)).collect::<Vec<_>>(),
            [15.0, 15.0, 15.0],
        );
    }
    let objects = [
        (
            Superellipse { a: 0.045, b: 0.03, m: 4.0, x: 0.35, y: 0.3, theta: 0.5 },
            (55.0, 0.85, 0.9),
        ),
        (
            Superellipse { a: 0.035, b: 0.035, m: 2.0, x: 0.7, y: 0.45, theta: 0.0 },
            (0.0, 0.85, 0.8),
        ),
        (
            Superellipse { a: 0.05, b: 0.028, m: 2.0, x: 0.9, y: 0.25, theta: -0.8 },
            (220.0, 0.8, 0.75),
        ),
        (
            Superellipse { a: 0.032, b: 0.032, m: 6.0, x: 0.5, y: 0.55, theta: 0.3 },
            (120.0, 0.75, 0.65),
        ),
        (
            Superellipse { a: 0.04, b: 0.025, m: 5.0, x: 0.25, y: 0.55, theta: 1.1 },
            (0.0, 0.03, 0.95),
        ),
    ];
    for (s, c) in &objects {
        canvas.poly(
            &s.outline(256).iter().map(|p| tab(*p)).collect::<Vec<_>>(),
            hsv_to_bgr(c.0, c.1, c.2),
        );
    }
    let img = canvas.finish();
    let calib = Calibration {
        version: 1,
        image_points: markers.iter().map(|m| tab(*m)).collect(),
        table_points: markers.to_vec(),
        image_size: [w as u32, h as u32],
        zones: Vec::new(),
    };
    let (scene, warnings) = perceive_scene_mat(&img, &calib).unwrap();
    assert_eq!(scene.objects.len(), objects.len(), "{:#?} {warnings:?}", scene.objects);
    for (s, c) in &objects {
        let o = scene
            .objects
            .iter()
            .min_by(|p, q| {
                let d = |o: &&mimesis::scene::SceneObject| (o.pose.x - s.x).hypot(o.pose.y - s.y);
                d(p).total_cmp(&d(q))
            })
            .unwrap();
        let msg = format!("truth {s:?} {c:?}\n found {o:?}");
        assert!((o.pose.x - s.x).hypot(o.pose.y - s.y) < 0.002, "centre: {msg}");
        assert!((o.shape.a / s.a - 1.0).abs() < 0.03, "a: {msg}");
        assert!((o.shape.b / s.b - 1.0).abs() < 0.03, "b: {msg}");
        if s.m <= 5.0 {
            assert!((o.shape.m / s.m - 1.0).abs() < 0.1, "m: {msg}");
        }
        if s.a / s.b >= 1.3 {
            assert!(
                angle_diff_mod(o.pose.theta, s.theta, std::f64::consts::PI) < 3f64.to_radians(),
                "θ: {msg}"
            );
        }
        if c.1 > 0.2 {
            let dh = (o.color.h - c.0).rem_euclid(360.0);
            assert!(dh.min(360.0 - dh) < 4.0, "hue: {msg}");
        }
        assert!((o.color.s - c.1).abs() < 0.05 && (o.color.v - c.2).abs() < 0.05, "sv: {msg}");
    }
}

#[test]
fn degenerate_calibration_is_an_error() {
    let r = calibrate::fit_view(
        &[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]],
        &[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]],
    );
    assert!(matches!(r, Err(calibrate::CalibrateError::Degenerate(_))));
    let r = calibrate::fit_view(&[[0.0, 0.0]; 3], &[[0.0, 0.0]; 3]);
    assert!(matches!(r, Err(calibrate::CalibrateError::TooFewPoints(3))));
    let _ = Matrix3::<f64>::identity();
}
