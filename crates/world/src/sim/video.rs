//! The execution video: the world camera's view of the table, the objects and the arm.

use std::path::Path;

use mimesis_media::VideoWriter;
use opencv::core::Mat;

use super::{timeline, HOLD};
use crate::arm::SimArm;
use crate::render::{Actor, ArmPose, Gripper, Renderer};
use crate::{Camera, Difficulty, WorldError, FPS};
use mimesis_core::scene::Scene;

/// Radius of the arm's links as drawn, metres.
const LINK_RADIUS: f64 = 0.02;
/// Jaw length as drawn, metres (the jaws hang from this far above the tool centre point).
const JAW_LENGTH: f64 = 0.05;

/// Number of stills written beside the video.
pub const STILLS: usize = 6;

/// What receives the frames besides the video: each frame's time (seconds from the first
/// frame) and its image (8-bit BGR).
pub type FrameSink<'a> = dyn FnMut(f64, &Mat) -> Result<(), WorldError> + 'a;

/// Renders `arm`'s executed samples over `initial` at 30 fps into `path` (MJPG: the video
/// is for people, and is encoded several times faster than H.264, while the sensor noise of
/// the world's frames makes lossless FFV1 files ~0.5 MB a frame), through a temporary file
/// renamed into place; writes [`STILLS`]
/// evenly spaced frames as PNGs into `stills` and returns their paths; hands every frame and
/// its time (seconds from the first frame) to `also` too, when given (the run's bag).
pub fn write(
    path: &Path,
    stills: &Path,
    initial: &Scene,
    arm: &SimArm,
    mut also: Option<&mut FrameSink<'_>>,
) -> Result<Vec<std::path::PathBuf>, WorldError> {
    let camera = Camera::standard();
    let tmp = path.with_file_name(format!(
        ".{}.partial.avi",
        path.file_stem().and_then(|s| s.to_str()).unwrap_or("imitation")
    ));
    let [w, h] = camera.image_size;
    let mut writer = VideoWriter::create(&tmp, *b"MJPG", FPS as f64, [w, h])?;
    let duration = timeline(arm.samples()).last().copied().unwrap_or(0.0);
    let still_at: Vec<usize> = (0..STILLS)
        .map(|k| {
            let t = duration * k as f64 / (STILLS - 1) as f64;
            (HOLD * FPS as f64).round() as usize + (t * FPS as f64).round() as usize
        })
        .collect();
    std::fs::create_dir_all(stills)
        .map_err(|source| WorldError::Io { path: stills.to_path_buf(), source })?;
    let mut written = Vec::new();
    render(initial, arm, &mut |frame, img| {
        writer.write(img)?;
        if let Some(k) = still_at.iter().position(|&f| f == frame) {
            let p = stills.join(format!("still_{k}.png"));
            crate::render::write_png(&p, img)?;
            written.push(p);
        }
        if let Some(f) = also.as_mut() {
            f(frame as f64 / FPS as f64, img)?;
        }
        Ok(())
    })?;
    writer.finish()?;
    std::fs::rename(&tmp, path)
        .map_err(|source| WorldError::Io { path: path.to_path_buf(), source })?;
    Ok(written)
}

/// Renders the execution at [`FPS`]: [`HOLD`] seconds still before the motion, the motion,
/// [`HOLD`] seconds still after; calls `sink` with each frame's index (frame `k` is at
/// `k / FPS` seconds) and its image (8-bit BGR).
pub fn render(
    initial: &Scene,
    arm: &SimArm,
    sink: &mut dyn FnMut(usize, &Mat) -> Result<(), WorldError>,
) -> Result<(), WorldError> {
    let camera = Camera::standard();
    let mut r = Renderer::new(&camera, Difficulty::Normal, 1)?;
    let samples = arm.samples();
    let times = timeline(samples);
    let mut objects = initial.objects.clone();
    let mut frame = 0usize;
    let mut write_frame = |objects: &[mimesis_core::scene::SceneObject],
                           s: Option<&crate::arm::SimSample>|
     -> Result<(), WorldError> {
        let actor = match s {
            Some(s) => {
                let mut points = s.links.clone();
                if let Some(tcp) = points.pop() {
                    points.push([tcp[0], tcp[1], tcp[2] + JAW_LENGTH]);
                }
                Actor::Arm(ArmPose {
                    points,
                    radius: LINK_RADIUS,
                    gripper: Some(Gripper {
                        yaw: s.tool.theta - std::f64::consts::FRAC_PI_2,
                        opening: s.gripper_width.max(0.01),
                        length: JAW_LENGTH,
                    }),
                })
            }
            None => Actor::None,
        };
        let img = r.render(frame, objects, &actor)?;
        sink(frame, &img)?;
        frame += 1;
        Ok(())
    };
    let hold = (HOLD * FPS as f64).round() as usize;
    for _ in 0..hold {
        write_frame(&objects, samples.first())?;
    }
    let mut next = 0.0;
    for (s, &t) in samples.iter().zip(&times) {
        if let Some((id, pose)) = &s.held {
            for o in objects.iter_mut().filter(|o| o.id == *id) {
                o.pose = *pose;
            }
        }
        if t + 1e-9 >= next {
            write_frame(&objects, Some(s))?;
            next += 1.0 / FPS as f64;
        }
    }
    for _ in 0..hold {
        write_frame(&objects, samples.last())?;
    }
    Ok(())
}
