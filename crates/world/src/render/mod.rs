//! The renderer: realistic 640×480 BGR frames drawn with OpenCV, and the files of
//! `mimesis world demo` and `mimesis world scene`.
//!
//! A frame is composed as a real camera would see it: an albedo image (floor, table, fiducials,
//! objects, the hand or the robot arm, each filled with anti-aliased polygons projected from
//! the table plane through the camera), multiplied by a fixed illumination field (a lamp's
//! gradient times a fine per-pixel colour grain), then sensor noise. The hard difficulty adds
//! soft shadows, motion blur (the exposure averages three instants), slow lighting and
//! skin-tone drift, JPEG compression noise and a near-skin-coloured static distractor. The
//! colours follow the rendering contract of docs/world.md.

use std::path::{Path, PathBuf};

use opencv::core::{self, Mat, Point, Scalar, Size, Vector, CV_32FC3, CV_8UC3};
use opencv::prelude::*;
use opencv::{imgcodecs, imgproc, videoio};

use crate::camera::{Camera, FIDUCIALS, FIDUCIAL_RADIUS};
use crate::demo::{hard_distractor, write_scene_json_files, Demo};
use crate::generate::GeneratedScene;
use crate::hand::{hand_polygons, HandLook, HandPose, Part};
use crate::{Difficulty, VideoCodec, WorldError, FPS};
use mimesis_core::geom::Homography;
use mimesis_core::scene::{Hsv, SceneObject, Zone, TABLE_LENGTH, TABLE_WIDTH};

/// Sub-pixel bits of every drawing call (coordinates in 1/16 pixel).
const SHIFT: i32 = 4;

/// Table surface colour (a cool light grey).
pub const TABLE_COLOR: Hsv = Hsv { h: 200.0, s: 0.08, v: 0.60 };
/// Table edge (the front face seen below the near edge).
pub const TABLE_EDGE_COLOR: Hsv = Hsv { h: 200.0, s: 0.08, v: 0.36 };
/// Floor colour (dark).
pub const FLOOR_COLOR: Hsv = Hsv { h: 30.0, s: 0.12, v: 0.16 };
/// Fiducial colour (black discs).
pub const FIDUCIAL_COLOR: Hsv = Hsv { h: 0.0, s: 0.0, v: 0.06 };
/// The tape marking a zone's outline: a grey a little darker than the table, of its hue and
/// about its saturation, so that it is seen but never taken for an object (perception's
/// thresholds are far: saturation ≥ 45/255 above the table's, value ≤ 55 % of the table's).
pub const TAPE_COLOR: Hsv = Hsv { h: 200.0, s: 0.06, v: 0.55 };
/// Width of the tape, metres (its outer edge is the zone's outline).
pub const TAPE_WIDTH: f64 = 0.008;
/// The robot arm's links (light warm grey, like the PUMA's casing).
pub const ARM_COLOR: Hsv = Hsv { h: 40.0, s: 0.10, v: 0.80 };
/// The robot arm's joints and gripper.
pub const ARM_JOINT_COLOR: Hsv = Hsv { h: 220.0, s: 0.05, v: 0.22 };

fn cv(context: &'static str) -> impl Fn(opencv::Error) -> WorldError {
    move |e| WorldError::Vision { context: context.to_string(), message: e.message }
}

/// An HSV colour (hue in degrees) as BGR in 0–255.
pub fn hsv_to_bgr(c: Hsv) -> [f64; 3] {
    let [r, g, b] = Hsv { h: c.h, s: c.s.clamp(0.0, 1.0), v: c.v.clamp(0.0, 1.0) }.to_rgb();
    [b * 255.0, g * 255.0, r * 255.0]
}

fn scalar(c: Hsv, gain: f64) -> Scalar {
    let b = hsv_to_bgr(c);
    Scalar::new(b[0] * gain, b[1] * gain, b[2] * gain, 0.0)
}

/// What stands over the table in a frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Actor {
    /// Nothing (an empty scene).
    None,
    /// The teacher's hand and forearm.
    Hand {
        /// The hand pose.
        pose: HandPose,
        /// How it looks.
        look: HandLook,
    },
    /// The robot arm.
    Arm(ArmPose),
}

/// The robot arm as the camera sees it: a polyline of thick links through 3-D points.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmPose {
    /// Joint positions from the base to the flange, metres, table frame (z up).
    pub points: Vec<[f64; 3]>,
    /// Link radius, metres.
    pub radius: f64,
    /// The gripper at the last point, if any.
    pub gripper: Option<Gripper>,
}

/// A two-jaw gripper hanging down (−z) from the arm's last point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gripper {
    /// Direction of the jaw opening in the table plane, radians.
    pub yaw: f64,
    /// Distance between the jaws, metres.
    pub opening: f64,
    /// Jaw length, metres.
    pub length: f64,
}

/// Draws frames of the world.
pub struct Renderer {
    camera: Camera,
    h: Homography,
    difficulty: Difficulty,
    /// The floor, the table and the fiducials.
    table: Mat,
    /// `table` with the zones' tape.
    background: Mat,
    field: Mat,
    rng: core::RNG,
    distractor: Option<SceneObject>,
    drift_phase: [f64; 4],
    noise: Mat,
}

fn to_px(p: [f64; 2]) -> Point {
    Point::new((p[0] * 16.0).round() as i32, (p[1] * 16.0).round() as i32)
}

impl Renderer {
    /// A renderer for `camera` at `difficulty`; `seed` fixes the grain, the noise and the
    /// hard-mode drifts and distractor, so the same seed gives the same pixels.
    pub fn new(camera: &Camera, difficulty: Difficulty, seed: u64) -> Result<Renderer, WorldError> {
        let [w, hgt] = camera.image_size;
        let (w, hgt) = (w as i32, hgt as i32);
        let h = camera.table_to_image();
        let mut bg = Mat::new_rows_cols_with_default(hgt, w, CV_8UC3, scalar(FLOOR_COLOR, 1.0))
            .map_err(cv("allocating the background"))?;
        // The table's front face, then its top, then the fiducials.
        let face: Vec<[f64; 3]> = vec![
            [0.0, 0.0, 0.0],
            [TABLE_LENGTH, 0.0, 0.0],
            [TABLE_LENGTH, 0.0, -0.03],
            [0.0, 0.0, -0.03],
        ];
        let face: Vec<[f64; 2]> = face.iter().filter_map(|p| camera.project(*p)).collect();
        fill(&mut bg, &face, scalar(TABLE_EDGE_COLOR, 1.0))?;
        let top =
            [[0.0, 0.0], [TABLE_LENGTH, 0.0], [TABLE_LENGTH, TABLE_WIDTH], [0.0, TABLE_WIDTH]];
        fill(&mut bg, &project_all(&h, &top), scalar(TABLE_COLOR, 1.0))?;
        for c in FIDUCIALS {
            let disc: Vec<[f64; 2]> = (0..48)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 48.0;
                    [c[0] + FIDUCIAL_RADIUS * a.cos(), c[1] + FIDUCIAL_RADIUS * a.sin()]
                })
                .collect();
            fill(&mut bg, &project_all(&h, &disc), scalar(FIDUCIAL_COLOR, 1.0))?;
        }
        let mut rng =
            core::RNG::new(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1).map_err(cv("seeding"))?;
        // Illumination: a lamp above the far-left part of the table; stronger gradients at
        // harder levels. Times a fine colour grain (surface texture, pixel response).
        let amp = match difficulty {
            Difficulty::Easy => 0.05,
            Difficulty::Normal => 0.18,
            Difficulty::Hard => 0.28,
        };
        let mut field = Mat::new_rows_cols_with_default(hgt, w, CV_32FC3, Scalar::all(1.0))
            .map_err(cv("allocating the lighting"))?;
        {
            let (lu, lv) = (0.32 * w as f64, 0.18 * hgt as f64);
            let norm = (w as f64).powi(2) + (hgt as f64).powi(2);
            let data = field.data_typed_mut::<core::Vec3f>().map_err(cv("lighting"))?;
            for (i, px) in data.iter_mut().enumerate() {
                let (u, v) = ((i as i32 % w) as f64, (i as i32 / w) as f64);
                let d2 = ((u - lu).powi(2) + (v - lv).powi(2)) / norm;
                let l = (1.0 + amp * (0.6 - 1.5 * d2)) as f32;
                *px = core::Vec3f::from([l, l, l]);
            }
        }
        let mut grain = Mat::new_rows_cols_with_default(hgt, w, CV_32FC3, Scalar::all(0.0))
            .map_err(cv("allocating the grain"))?;
        rng.fill(&mut grain, core::RNG_NORMAL, &Scalar::all(1.0), &Scalar::all(0.03), false)
            .map_err(cv("grain"))?;
        let mut soft = Mat::default();
        imgproc::gaussian_blur(&grain, &mut soft, Size::new(3, 3), 0.8, 0.8, core::BORDER_REFLECT)
            .map_err(cv("grain"))?;
        let mut lit = Mat::default();
        core::multiply(&field, &soft, &mut lit, 1.0, -1).map_err(cv("lighting"))?;
        let distractor = (difficulty == Difficulty::Hard).then(|| hard_distractor(seed));
        let mut ph = [0.0; 4];
        for (k, p) in ph.iter_mut().enumerate() {
            *p = ((seed.wrapping_mul(2654435761).wrapping_add(k as u64 * 97)) % 628) as f64 / 100.0;
        }
        Ok(Renderer {
            camera: *camera,
            h,
            difficulty,
            background: bg.try_clone().map_err(cv("copying the background"))?,
            table: bg,
            field: lit,
            rng,
            distractor,
            drift_phase: ph,
            noise: Mat::default(),
        })
    }

    /// The renderer of a demonstration: its camera, difficulty and seed, its scene's zones
    /// marked on the table.
    pub fn for_demo(demo: &Demo) -> Result<Renderer, WorldError> {
        let mut r = Renderer::new(&demo.camera, demo.difficulty, demo.seed)?;
        r.set_zones(&demo.scene().zones)?;
        Ok(r)
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Marks these zones on the table from now on (replacing any marked before): each
    /// outline a strip of tape [`TAPE_WIDTH`] wide inside the zone's edge, in [`TAPE_COLOR`].
    pub fn set_zones(&mut self, zones: &[Zone]) -> Result<(), WorldError> {
        let mut bg = self.table.try_clone().map_err(cv("copying the background"))?;
        for z in zones {
            for strip in tape_strips(z) {
                fill(&mut bg, &project_all(&self.h, &strip), scalar(TAPE_COLOR, 1.0))?;
            }
        }
        self.background = bg;
        Ok(())
    }

    /// The static distractors drawn on the table (hard difficulty only).
    pub fn distractors(&self) -> Vec<SceneObject> {
        self.distractor.iter().cloned().collect()
    }

    fn hard(&self) -> bool {
        self.difficulty == Difficulty::Hard
    }

    /// Skin tone drift (hard): the look at frame `frame`.
    fn drifted(&self, look: &HandLook, frame: usize) -> HandLook {
        if !self.hard() {
            return *look;
        }
        let t = frame as f64 / FPS as f64;
        let p = self.drift_phase;
        let mut l = *look;
        l.skin.h =
            (l.skin.h + 3.0 * (std::f64::consts::TAU * t / 6.0 + p[2]).sin()).clamp(6.0, 24.0);
        l.skin.s =
            (l.skin.s + 0.05 * (std::f64::consts::TAU * t / 8.0 + p[3]).sin()).clamp(0.32, 0.58);
        l
    }

    /// The albedo image of one instant: background, objects, actor.
    fn albedo(
        &self,
        frame: usize,
        objects: &[SceneObject],
        actor: &Actor,
    ) -> Result<Mat, WorldError> {
        let mut img = self.background.try_clone().map_err(cv("copying the background"))?;
        if let Some(d) = &self.distractor {
            self.draw_object(&mut img, d)?;
        }
        for o in objects {
            self.draw_object(&mut img, o)?;
        }
        match actor {
            Actor::None => {}
            Actor::Hand { pose, look } => {
                self.draw_hand(&mut img, pose, &self.drifted(look, frame))?
            }
            Actor::Arm(arm) => draw_arm(&mut img, &self.camera, arm)?,
        }
        Ok(img)
    }

    fn draw_object(&self, img: &mut Mat, o: &SceneObject) -> Result<(), WorldError> {
        let pts = project_all(&self.h, &o.superellipse().outline(128));
        // A slightly darker rim, 1 px wide: the object's edge turns away from the light. It
        // lies inside the outline, so that the object covers what truth.json says and no more.
        fill(img, &pts, scalar(o.color, 0.82))?;
        fill(img, &shrink(&pts, 1.0), scalar(o.color, 1.0))
    }

    fn draw_hand(&self, img: &mut Mat, pose: &HandPose, look: &HandLook) -> Result<(), WorldError> {
        for poly in hand_polygons(pose, look) {
            let pts = project_all(&self.h, &poly.points);
            match poly.part {
                Part::Sleeve => {
                    fill(img, &pts, scalar(look.sleeve, 1.0))?;
                    // Folds of the sleeve.
                    let n = poly.points.len();
                    let (a, b) = (poly.points[0], poly.points[n - 1]);
                    let (c, d) = (poly.points[2], poly.points[3]);
                    for f in [0.3, 0.65] {
                        let p0 = [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f];
                        let p1 = [c[0] + (d[0] - c[0]) * f, c[1] + (d[1] - c[1]) * f];
                        let seg = project_all(&self.h, &[p0, p1]);
                        line(img, seg[0], seg[1], scalar(look.sleeve, 0.78), 2)?;
                    }
                }
                Part::Wrist | Part::Palm => fill(img, &pts, scalar(look.skin, 1.0))?,
                Part::Finger => {
                    fill(img, &pts, scalar(look.skin, 0.97))?;
                    outline(img, &pts, scalar(look.skin, 0.86), 1)?;
                }
            }
        }
        Ok(())
    }

    /// Renders one frame: `objects` as they are at `frame`, the actor over them.
    pub fn render(
        &mut self,
        frame: usize,
        objects: &[SceneObject],
        actor: &Actor,
    ) -> Result<Mat, WorldError> {
        self.render_exposure(frame, &[(objects.to_vec(), actor.clone())])
    }

    /// Renders one frame whose exposure averages several instants (motion blur): each
    /// `(objects, actor)` is one instant.
    pub fn render_exposure(
        &mut self,
        frame: usize,
        instants: &[(Vec<SceneObject>, Actor)],
    ) -> Result<Mat, WorldError> {
        let mut acc = Mat::default();
        for (i, (objects, actor)) in instants.iter().enumerate() {
            let a = self.albedo(frame, objects, actor)?;
            let mut f = Mat::default();
            a.convert_to(&mut f, CV_32FC3, 1.0 / instants.len() as f64, 0.0)
                .map_err(cv("converting"))?;
            if i == 0 {
                acc = f;
            } else {
                let mut s = Mat::default();
                core::add(&acc, &f, &mut s, &core::no_array(), -1).map_err(cv("blur"))?;
                acc = s;
            }
        }
        let mut lit = Mat::default();
        core::multiply(&acc, &self.field, &mut lit, 1.0, -1).map_err(cv("lighting"))?;
        if self.hard() {
            if let Some((objects, actor)) = instants.get(instants.len() / 2) {
                lit = self.shade(&lit, objects, actor)?;
            }
            let t = frame as f64 / FPS as f64;
            let p = self.drift_phase;
            let g = 1.0 + 0.06 * (std::f64::consts::TAU * t / 7.0 + p[0]).sin();
            let warm = 0.03 * (std::f64::consts::TAU * t / 9.0 + p[1]).sin();
            let mut d = Mat::default();
            core::multiply(
                &lit,
                &Scalar::new(g * (1.0 - warm), g, g * (1.0 + warm), 0.0),
                &mut d,
                1.0,
                -1,
            )
            .map_err(cv("lighting drift"))?;
            lit = d;
        }
        let sigma = match self.difficulty {
            Difficulty::Easy => 1.5,
            Difficulty::Normal => 3.0,
            Difficulty::Hard => 5.0,
        };
        if self.noise.rows() != lit.rows() || self.noise.cols() != lit.cols() {
            self.noise =
                Mat::new_rows_cols_with_default(lit.rows(), lit.cols(), CV_32FC3, Scalar::all(0.0))
                    .map_err(cv("noise"))?;
        }
        self.rng
            .fill(&mut self.noise, core::RNG_NORMAL, &Scalar::all(0.0), &Scalar::all(sigma), false)
            .map_err(cv("noise"))?;
        // Add the noise and round back to 8 bits (saturating) in one pass.
        let mut out = Mat::default();
        core::add(&lit, &self.noise, &mut out, &core::no_array(), core::CV_8U)
            .map_err(cv("noise"))?;
        if self.hard() {
            let mut buf = Vector::<u8>::new();
            let params = Vector::from_slice(&[imgcodecs::IMWRITE_JPEG_QUALITY, 62]);
            imgcodecs::imencode(".jpg", &out, &mut buf, &params).map_err(cv("JPEG encoding"))?;
            out =
                imgcodecs::imdecode(&buf, imgcodecs::IMREAD_COLOR).map_err(cv("JPEG decoding"))?;
        }
        Ok(out)
    }

    /// Soft shadows (hard): objects cast short ones, the hand (held above the table) longer.
    fn shade(&self, lit: &Mat, objects: &[SceneObject], actor: &Actor) -> Result<Mat, WorldError> {
        let mut mask =
            Mat::new_rows_cols_with_default(lit.rows(), lit.cols(), CV_8UC3, Scalar::all(0.0))
                .map_err(cv("shadow"))?;
        let light = [0.35, -0.6];
        let shifted = |pts: &[[f64; 2]], d: f64| -> Vec<[f64; 2]> {
            pts.iter().map(|p| [p[0] + light[0] * d, p[1] + light[1] * d]).collect()
        };
        let all: Vec<&SceneObject> = objects.iter().chain(self.distractor.iter()).collect();
        for o in &all {
            let pts = o.superellipse().outline(64);
            fill(&mut mask, &project_all(&self.h, &shifted(&pts, 0.025)), Scalar::all(255.0))?;
        }
        let hand = match actor {
            Actor::Hand { pose, look } => hand_polygons(pose, look),
            _ => Vec::new(),
        };
        for p in &hand {
            fill(&mut mask, &project_all(&self.h, &shifted(&p.points, 0.07)), Scalar::all(255.0))?;
        }
        let mut soft = Mat::default();
        imgproc::gaussian_blur(&mask, &mut soft, Size::new(0, 0), 3.0, 3.0, core::BORDER_REPLICATE)
            .map_err(cv("shadow"))?;
        // Nothing is shadowed by itself: clear the casters' own footprints.
        for o in &all {
            fill(
                &mut soft,
                &project_all(&self.h, &o.superellipse().outline(64)),
                Scalar::all(0.0),
            )?;
        }
        for p in &hand {
            fill(&mut soft, &project_all(&self.h, &p.points), Scalar::all(0.0))?;
        }
        let mut factor = Mat::default();
        soft.convert_to(&mut factor, CV_32FC3, -0.42 / 255.0, 1.0).map_err(cv("shadow"))?;
        let mut out = Mat::default();
        core::multiply(lit, &factor, &mut out, 1.0, -1).map_err(cv("shadow"))?;
        Ok(out)
    }
}

/// The four strips of tape of a zone's outline (table frame, metres): quadrilaterals between
/// the zone's edge and the edge moved [`TAPE_WIDTH`] inwards.
fn tape_strips(z: &Zone) -> Vec<Vec<[f64; 2]>> {
    let (s, c) = z.theta.sin_cos();
    let at = |u: f64, v: f64| [z.x + c * u - s * v, z.y + s * u + c * v];
    let (hw, hh) = (z.w / 2.0, z.h / 2.0);
    let (iw, ih) = ((hw - TAPE_WIDTH).max(0.0), (hh - TAPE_WIDTH).max(0.0));
    let outer = [at(-hw, -hh), at(hw, -hh), at(hw, hh), at(-hw, hh)];
    let inner = [at(-iw, -ih), at(iw, -ih), at(iw, ih), at(-iw, ih)];
    (0..4).map(|i| vec![outer[i], outer[(i + 1) % 4], inner[(i + 1) % 4], inner[i]]).collect()
}

fn project_all(h: &Homography, pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    pts.iter().filter_map(|p| h.apply(*p)).collect()
}

/// Fills a polygon (pixels, pixel centres at integers) with `color` weighted by the exact
/// share of each pixel it covers, as a camera integrates light over its pixels. OpenCV's own
/// LINE_AA fill anti-aliases along x only: it snaps horizontal edges to scanlines (up to
/// ±0.5 px off in y), widens shapes by ≈ 0.7 px a side and moves them 0.09 px down on average
/// — which no camera does, and which showed up as a 0.12 mm bias in perceived object
/// positions. The coverage comes from `ab_glyph_rasterizer` (signed-area accumulation, as
/// font renderers do), in the polygon's bounding box.
fn fill(img: &mut Mat, pts: &[[f64; 2]], color: Scalar) -> Result<(), WorldError> {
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
fn clip_to_box(pts: &[[f64; 2]], w: f64, h: f64) -> Vec<[f64; 2]> {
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
fn shrink(pts: &[[f64; 2]], d: f64) -> Vec<[f64; 2]> {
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

fn outline(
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

fn line(
    img: &mut Mat,
    a: [f64; 2],
    b: [f64; 2],
    color: Scalar,
    thickness: i32,
) -> Result<(), WorldError> {
    imgproc::line(img, to_px(a), to_px(b), color, thickness.max(1), imgproc::LINE_AA, SHIFT)
        .map_err(cv("drawing"))
}

/// Draws the robot arm into `img`: thick links through `arm.points` (table frame, metres,
/// projected by the camera), dark joints, and the gripper's two jaws hanging from the last
/// point. Link thickness follows the perspective (2·radius·f/depth pixels).
pub fn draw_arm(img: &mut Mat, camera: &Camera, arm: &ArmPose) -> Result<(), WorldError> {
    let px_of = |p: [f64; 3], r: f64| -> i32 {
        let d = camera.depth(p).max(0.05);
        ((2.0 * r * camera.fx / d).round() as i32).max(2)
    };
    let col = scalar(ARM_COLOR, 1.0);
    let dark = scalar(ARM_JOINT_COLOR, 1.0);
    for w in arm.points.windows(2) {
        let (Some(a), Some(b)) = (camera.project(w[0]), camera.project(w[1])) else { continue };
        let mid = [(w[0][0] + w[1][0]) / 2.0, (w[0][1] + w[1][1]) / 2.0, (w[0][2] + w[1][2]) / 2.0];
        let t = px_of(mid, arm.radius);
        line(img, a, b, dark, t + 2)?;
        line(img, a, b, col, t)?;
    }
    for p in &arm.points {
        if let Some(q) = camera.project(*p) {
            let r = px_of(*p, arm.radius * 0.6) / 2;
            imgproc::circle(img, to_px(q), (r.max(1)) * 16, dark, -1, imgproc::LINE_AA, SHIFT)
                .map_err(cv("drawing"))?;
        }
    }
    if let (Some(g), Some(&last)) = (arm.gripper, arm.points.last()) {
        let (s, c) = g.yaw.sin_cos();
        for side in [-0.5, 0.5] {
            let base = [last[0] + side * g.opening * c, last[1] + side * g.opening * s, last[2]];
            let tip = [base[0], base[1], base[2] - g.length];
            if let (Some(a), Some(b)) = (camera.project(base), camera.project(tip)) {
                line(img, a, b, dark, px_of(base, 0.008))?;
            }
        }
        let a = [last[0] - 0.5 * g.opening * c, last[1] - 0.5 * g.opening * s, last[2]];
        let b = [last[0] + 0.5 * g.opening * c, last[1] + 0.5 * g.opening * s, last[2]];
        if let (Some(pa), Some(pb)) = (camera.project(a), camera.project(b)) {
            line(img, pa, pb, dark, px_of(last, 0.01))?;
        }
    }
    Ok(())
}

/// Exposure instants of a frame, in frames relative to the frame time: one at easy and
/// normal, three spread over 60 % of the frame interval at hard (motion blur; one when the
/// hand is nearly still).
fn exposure(difficulty: Difficulty) -> &'static [f64] {
    match difficulty {
        Difficulty::Hard => &[-0.3, 0.0, 0.3],
        _ => &[0.0],
    }
}

/// Renders frame `k` of a demonstration with `renderer` (hand included).
pub fn render_demo_frame(
    demo: &Demo,
    renderer: &mut Renderer,
    k: usize,
) -> Result<Mat, WorldError> {
    let look = demo.look();
    // A hand at rest or barely moving (under 5 cm/s: < 1 mm in the exposure) shows no blur:
    // one instant is enough.
    let still = demo.plan().planned_speed(k) < 0.05;
    let instants: Vec<(Vec<SceneObject>, Actor)> = exposure(demo.difficulty)
        .iter()
        .filter(|dt| !still || **dt == 0.0)
        .map(|dt| {
            let f = k as f64 + dt;
            (demo.objects_at(f), Actor::Hand { pose: demo.hand_at(f), look })
        })
        .collect();
    renderer.render_exposure(k, &instants)
}

/// Renders every frame of a demonstration (in memory: ~0.9 MB a frame; `write_demo` streams
/// instead).
pub fn render_frames(demo: &Demo) -> Result<Vec<Mat>, WorldError> {
    let mut r = Renderer::for_demo(demo)?;
    (0..demo.frames()).map(|k| render_demo_frame(demo, &mut r, k)).collect()
}

/// The files written by [`write_demo`].
#[derive(Debug, Clone, PartialEq)]
pub struct DemoFiles {
    /// `demo.avi` (uncompressed RGBA, lossless; see [`open_video`]).
    pub video: PathBuf,
    /// `calibration.json`.
    pub calibration: PathBuf,
    /// `scene.json` (the initial scene).
    pub scene: PathBuf,
    /// `truth.json`.
    pub truth: PathBuf,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> WorldError + '_ {
    move |source| WorldError::Io { path: path.to_path_buf(), source }
}

/// Writes a demonstration to `dir` (created if missing): `demo.avi` (raw RGBA, 30 fps, 640×480),
/// `calibration.json`, `scene.json`, `truth.json`. Shows a progress bar on stderr when
/// `progress` is set. Checks that the video opens again through OpenCV's VideoCapture with
/// the first frame bit-exact and the right frame count.
pub fn write_demo(demo: &Demo, dir: &Path, progress: bool) -> Result<DemoFiles, WorldError> {
    write_demo_with(demo, dir, progress, VideoCodec::Raw)
}

/// [`write_demo`] with `demo.avi` stored in `codec` (both lossless).
pub fn write_demo_with(
    demo: &Demo,
    dir: &Path,
    progress: bool,
    codec: VideoCodec,
) -> Result<DemoFiles, WorldError> {
    let [calibration, scene, truth] = demo.write_json_files(dir)?;
    let video = dir.join("demo.avi");
    let mut writer = open_video_with(&video, demo.camera.image_size, codec)?;
    let bar = if progress {
        indicatif::ProgressBar::new(demo.frames() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("rendering {bar:40} {pos}/{len} frames {elapsed}")
            .expect("a valid template"),
    );
    // Render on a second thread while this one converts and writes the frames.
    let (tx, rx) = std::sync::mpsc::sync_channel::<Result<Mat, WorldError>>(4);
    let mut first = Mat::default();
    std::thread::scope(|scope| -> Result<(), WorldError> {
        scope.spawn(move || {
            let mut r = match Renderer::for_demo(demo) {
                Ok(r) => r,
                Err(e) => {
                    let _ = tx.send(Err(e));
                    return;
                }
            };
            for k in 0..demo.frames() {
                let f = render_demo_frame(demo, &mut r, k);
                let failed = f.is_err();
                if tx.send(f).is_err() || failed {
                    return;
                }
            }
        });
        for k in 0..demo.frames() {
            let frame = rx.recv().map_err(|_| WorldError::Vision {
                context: "rendering".into(),
                message: "the rendering thread stopped".into(),
            })??;
            writer.write(&frame).map_err(cv("writing a video frame"))?;
            if k == 0 {
                first = frame;
            }
            bar.inc(1);
        }
        Ok(())
    })?;
    writer.release().map_err(cv("closing the video"))?;
    bar.finish_and_clear();
    check_video(&video, &first, demo.frames())?;
    Ok(DemoFiles { video, calibration, scene, truth })
}

/// Opens a lossless AVI video writer at [`FPS`] for colour frames of `size`
/// (`[width, height]`, pixels) — the format of `demo.avi`, for any video of the world (the
/// simulated arm's imitation video too). Write BGR `CV_8UC3` frames of that size, then
/// `release()` it.
///
/// The frames are stored uncompressed (raw RGBA, 4 bytes a pixel, 1.2 MB a 640×480 frame):
/// the world's sensor noise makes lossless codecs slow to decode — FFV1 ≈ 40 ms a frame,
/// HuffYUV ≈ 11 ms, against ≈ 2 ms for raw — and perception must observe a 10 s demo in
/// under a second; MJPG (≈ 4 ms) blurs colour edges and costs perception its accuracy
/// targets (see docs/perception.md).
pub fn open_video(path: &Path, size: [u32; 2]) -> Result<videoio::VideoWriter, WorldError> {
    open_video_with(path, size, VideoCodec::Raw)
}

/// [`open_video`] storing the frames in `codec` (raw RGBA or FFV1, both lossless).
pub fn open_video_with(
    path: &Path,
    size: [u32; 2],
    codec: VideoCodec,
) -> Result<videoio::VideoWriter, WorldError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    // FFmpeg's writer: with fourcc RGBA it is the only one that stores RGB frames raw (any
    // other raw fourcc is converted to YUV 4:2:0, which is lossy).
    let fourcc = match codec {
        VideoCodec::Raw => videoio::VideoWriter::fourcc('R', 'G', 'B', 'A'),
        VideoCodec::Ffv1 => videoio::VideoWriter::fourcc('F', 'F', 'V', '1'),
    }
    .map_err(cv("video codec"))?;
    let writer = videoio::VideoWriter::new_with_backend(
        path,
        videoio::CAP_FFMPEG,
        fourcc,
        FPS as f64,
        Size::new(size[0] as i32, size[1] as i32),
        true,
    )
    .map_err(cv("opening the video writer"))?;
    if !writer.is_opened().map_err(cv("opening the video writer"))? {
        return Err(WorldError::Vision {
            context: format!("writing {}", path.display()),
            message: format!(
                "OpenCV cannot open a {} AVI writer (is FFmpeg support built in?)",
                match codec {
                    VideoCodec::Raw => "raw RGBA",
                    VideoCodec::Ffv1 => "FFV1",
                }
            ),
        });
    }
    Ok(writer)
}

/// Reads a video back: the frame count in the container, the first frame equal to `first`.
pub fn check_video(video: &Path, first: &Mat, frames: usize) -> Result<(), WorldError> {
    let bad = |m: String| WorldError::Vision {
        context: format!("reading back {}", video.display()),
        message: m,
    };
    let mut cap = videoio::VideoCapture::from_file(video, videoio::CAP_ANY)
        .map_err(cv("reading the video back"))?;
    if !cap.is_opened().map_err(cv("reading the video back"))? {
        return Err(bad("VideoCapture cannot open it".into()));
    }
    let mut m = Mat::default();
    if !cap.read(&mut m).map_err(cv("reading the video back"))? {
        return Err(bad("no frame can be read".into()));
    }
    let diff = max_abs_diff(&m, first)?;
    if diff != 0.0 {
        return Err(bad(format!("first frame differs by up to {diff} after the round trip")));
    }
    let n = cap.get(videoio::CAP_PROP_FRAME_COUNT).map_err(cv("reading the video back"))?;
    if n.round() as usize != frames {
        return Err(bad(format!("{n} frames in the file, {frames} written")));
    }
    Ok(())
}

/// The largest absolute difference between two images of the same size and type.
pub fn max_abs_diff(a: &Mat, b: &Mat) -> Result<f64, WorldError> {
    let mut d = Mat::default();
    core::absdiff(a, b, &mut d).map_err(cv("comparing images"))?;
    let flat = d.reshape(1, 0).map_err(cv("comparing images"))?;
    let mut max = 0.0;
    core::min_max_loc(&flat, None, Some(&mut max), None, None, &core::no_array())
        .map_err(cv("comparing images"))?;
    Ok(max)
}

/// Writes `DIR/scene.png` (the scene rendered without a hand, its zones taped on the table),
/// `DIR/scene.json` and `DIR/calibration.json` (both with the zones).
pub fn write_scene(
    generated: &GeneratedScene,
    dir: &Path,
    difficulty: Difficulty,
    seed: u64,
) -> Result<PathBuf, WorldError> {
    let camera = Camera::standard();
    write_scene_json_files(dir, &camera, &generated.scene)?;
    let mut r = Renderer::new(&camera, difficulty, seed)?;
    r.set_zones(&generated.scene.zones)?;
    let img = r.render(0, &generated.scene.objects, &Actor::None)?;
    let png = dir.join("scene.png");
    write_png(&png, &img)?;
    Ok(png)
}

/// Writes an image as PNG.
pub fn write_png(path: &Path, img: &Mat) -> Result<(), WorldError> {
    let ok = imgcodecs::imwrite(path, img, &Vector::new()).map_err(cv("writing a PNG"))?;
    if !ok {
        return Err(WorldError::Vision {
            context: format!("writing {}", path.display()),
            message: "imwrite failed".into(),
        });
    }
    Ok(())
}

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
