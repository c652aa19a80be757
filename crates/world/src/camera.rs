//! The world's camera: a pinhole camera on the robot's side of the table (y < 0), looking
//! obliquely across the table towards +y, and the calibration fiducials lying on the table.
//!
//! The camera has no lens distortion, so the table plane z = 0 maps to the image by an exact
//! perspective homography `H = K [r1 r2 t]`; perception recovers it from the fiducials.

use nalgebra::{Matrix3, Vector3};

use mimesis_core::geom::Homography;
use mimesis_core::scene::{Calibration, SCHEMA_VERSION, TABLE_LENGTH, TABLE_WIDTH};

/// Image width, pixels.
pub const IMAGE_WIDTH: u32 = 640;
/// Image height, pixels.
pub const IMAGE_HEIGHT: u32 = 480;

/// Radius of a calibration fiducial (a black filled disc on the table), metres.
pub const FIDUCIAL_RADIUS: f64 = 0.012;

/// Centres of the calibration fiducials, metres, table frame: one near each table corner and
/// one in the middle of each long edge, all outside the area where objects are placed
/// (x ∈ [0.15, 1.05], y ∈ [0.12, 0.68]).
pub const FIDUCIALS: [[f64; 2]; 6] = [
    [0.05, 0.05],
    [TABLE_LENGTH - 0.05, 0.05],
    [TABLE_LENGTH - 0.05, TABLE_WIDTH - 0.05],
    [0.05, TABLE_WIDTH - 0.05],
    [TABLE_LENGTH / 2.0, 0.045],
    [TABLE_LENGTH / 2.0, TABLE_WIDTH - 0.045],
];

/// A pinhole camera: intrinsics in pixels, extrinsics as the table → camera rigid motion.
///
/// Camera frame: x to the image's right, y down the image, z along the optical axis.
/// Pixels: u = column, v = row; (0, 0) is the centre of the top-left pixel (OpenCV's
/// convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Focal length along u, pixels.
    pub fx: f64,
    /// Focal length along v, pixels.
    pub fy: f64,
    /// Principal point, column, pixels.
    pub cx: f64,
    /// Principal point, row, pixels.
    pub cy: f64,
    /// Rotation table frame → camera frame (rows: camera x, y, z axes in table coordinates).
    pub rotation: Matrix3<f64>,
    /// Camera centre in the table frame, metres.
    pub centre: Vector3<f64>,
    /// Image size `[width, height]`, pixels.
    pub image_size: [u32; 2],
}

impl Default for Camera {
    fn default() -> Self {
        Camera::standard()
    }
}

impl Camera {
    /// The world's camera: centre at (0.60, −0.30, 1.00) m, i.e. 0.30 m in front of the robot's
    /// edge of the table and 1 m above it, aimed at (0.60, 0.40, 0) on the table, with a
    /// 470 px focal length (a 68.5° horizontal field of view) on a 640×480 image. The whole
    /// table and a strip of floor around it are in view: the near edge spans columns 35–604 at
    /// row 395, the far edge columns 125–514 at row 133 (it looks 68 % as long: a clear
    /// perspective).
    pub fn standard() -> Camera {
        Camera::look_at([0.60, -0.30, 1.00], [0.60, 0.40, 0.0], 470.0)
    }

    /// A camera at `centre` (metres, table frame) looking at `target`, with the image's x axis
    /// horizontal (no roll), square pixels of focal length `f` pixels, principal point at the
    /// image centre of a 640×480 image.
    pub fn look_at(centre: [f64; 3], target: [f64; 3], f: f64) -> Camera {
        let c = Vector3::from(centre);
        let forward = (Vector3::from(target) - c).normalize();
        let right = forward.cross(&Vector3::z()).normalize();
        let down = forward.cross(&right);
        let rotation =
            Matrix3::from_rows(&[right.transpose(), down.transpose(), forward.transpose()]);
        Camera {
            fx: f,
            fy: f,
            cx: (IMAGE_WIDTH as f64 - 1.0) / 2.0,
            cy: (IMAGE_HEIGHT as f64 - 1.0) / 2.0,
            rotation,
            centre: c,
            image_size: [IMAGE_WIDTH, IMAGE_HEIGHT],
        }
    }

    /// The intrinsic matrix K (pixels).
    pub fn intrinsics(&self) -> Matrix3<f64> {
        Matrix3::new(self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0)
    }

    /// The translation t of the table → camera motion `X_cam = R X + t`, metres.
    pub fn translation(&self) -> Vector3<f64> {
        -(self.rotation * self.centre)
    }

    /// A table-frame point (metres) in camera coordinates (metres).
    pub fn to_camera(&self, p: [f64; 3]) -> Vector3<f64> {
        self.rotation * (Vector3::from(p) - self.centre)
    }

    /// Projects a table-frame point (metres, z up) to a pixel `[u, v]`; `None` when the point
    /// is not in front of the camera.
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 2]> {
        let q = self.to_camera(p);
        if q[2] <= 1e-9 {
            return None;
        }
        Some([self.fx * q[0] / q[2] + self.cx, self.fy * q[1] / q[2] + self.cy])
    }

    /// Distance of a table-frame point along the optical axis, metres (for pixel scales).
    pub fn depth(&self, p: [f64; 3]) -> f64 {
        self.to_camera(p)[2]
    }

    /// The homography table plane (z = 0, metres) → image (pixels): `K [r1 r2 t]`.
    pub fn table_to_image(&self) -> Homography {
        let r = self.rotation;
        let t = self.translation();
        let m = Matrix3::from_columns(&[r.column(0).into_owned(), r.column(1).into_owned(), t]);
        let h = self.intrinsics() * m;
        Homography { h: h / h[(2, 2)] }
    }

    /// The homography image (pixels) → table plane (metres).
    pub fn image_to_table(&self) -> Homography {
        self.table_to_image().inverse().expect("the table plane does not pass through the camera")
    }

    /// Whether a pixel lies inside the image.
    pub fn in_image(&self, p: [f64; 2]) -> bool {
        p[0] >= 0.0
            && p[1] >= 0.0
            && p[0] <= self.image_size[0] as f64 - 1.0
            && p[1] <= self.image_size[1] as f64 - 1.0
    }

    /// The calibration of docs/formats.md: the fiducial centres and their exact projections.
    pub fn calibration(&self) -> Calibration {
        let h = self.table_to_image();
        Calibration {
            version: SCHEMA_VERSION,
            image_points: FIDUCIALS
                .iter()
                .map(|p| h.apply(*p).expect("fiducials are in front of the camera"))
                .collect(),
            table_points: FIDUCIALS.to_vec(),
            image_size: self.image_size,
            zones: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_table_in_view_with_perspective() {
        let cam = Camera::standard();
        let corners =
            [[0.0, 0.0], [TABLE_LENGTH, 0.0], [TABLE_LENGTH, TABLE_WIDTH], [0.0, TABLE_WIDTH]];
        let px: Vec<[f64; 2]> =
            corners.iter().map(|c| cam.project([c[0], c[1], 0.0]).unwrap()).collect();
        for p in &px {
            assert!(p[0] > 5.0 && p[0] < 634.0 && p[1] > 5.0 && p[1] < 474.0, "{px:?}");
        }
        // Near edge (y = 0) at the bottom of the image, x to the right.
        assert!(px[0][1] > px[3][1] && px[1][0] > px[0][0], "{px:?}");
        let near = px[1][0] - px[0][0];
        let far = px[2][0] - px[3][0];
        assert!(far < 0.8 * near, "perspective: near {near} far {far}");
        // A projected tall point beyond the far edge (the sleeve) is still in front.
        assert!(cam.project([0.6, 1.6, 0.0]).is_some());
    }

    #[test]
    fn homography_matches_projection_and_round_trips() {
        let cam = Camera::standard();
        let h = cam.table_to_image();
        let inv = cam.image_to_table();
        let mut worst: f64 = 0.0;
        for i in 0..=24 {
            for j in 0..=16 {
                let p = [i as f64 * 0.05, j as f64 * 0.05];
                let q = h.apply(p).unwrap();
                let r = cam.project([p[0], p[1], 0.0]).unwrap();
                assert!((q[0] - r[0]).abs() < 1e-9 && (q[1] - r[1]).abs() < 1e-9);
                let back = inv.apply(q).unwrap();
                worst = worst.max((back[0] - p[0]).hypot(back[1] - p[1]));
            }
        }
        assert!(worst < 0.5e-3, "round trip error {worst} m");
        // Genuinely perspective: the last row is not (0, 0, 1).
        assert!(h.h[(2, 1)].abs() > 1e-3, "{:?}", h.h);
    }

    #[test]
    fn calibration_is_valid_and_fiducials_are_clear_of_objects() {
        let c = Camera::standard().calibration();
        c.check().unwrap();
        assert!(c.image_points.len() >= 4);
        for p in FIDUCIALS {
            let inside_objects = (0.15..=1.05).contains(&p[0]) && (0.12..=0.68).contains(&p[1]);
            assert!(!inside_objects, "{p:?}");
            assert!(p[0] - FIDUCIAL_RADIUS > 0.0 && p[1] - FIDUCIAL_RADIUS > 0.0);
        }
    }
}
