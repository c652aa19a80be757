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

mod bag;
mod files;
mod raster;

use raster::{fill, line, outline, shrink, to_px};

pub use bag::{write_demo_bag, JPEG_QUALITY};
pub use files::{
    check_video, check_video_with, max_abs_diff, open_video, open_video_with, write_demo,
    write_demo_with, write_png, write_scene, DemoFiles, LOSSY_MIN_PSNR,
};

use opencv::core::{self, Mat, Scalar, Size, CV_32FC3, CV_8UC3};
use opencv::imgproc;
use opencv::prelude::*;

use crate::camera::{Camera, FIDUCIALS, FIDUCIAL_RADIUS};
use crate::demo::{hard_distractor, Demo};
use crate::hand::{hand_polygons, HandLook, HandPose, Part};
use crate::{Difficulty, WorldError, FPS};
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
            let jpeg = mimesis_media::encode_jpeg(&out, 62)?;
            out = mimesis_media::decode_image(&jpeg, mimesis_media::ImageMode::Color)?;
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
