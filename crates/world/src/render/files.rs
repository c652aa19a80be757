//! The world's files: a demonstration's `demo.avi` (H.264 as a camera writes it, MJPG, or
//! lossless; read back and checked),
//! its JSON files, a scene's `scene.png`, and PNG stills.

use std::path::{Path, PathBuf};

use mimesis_media::{VideoReader, VideoWriter};
use opencv::core::{self, Mat};
use opencv::prelude::*;

use super::{cv, render_demo_frame, Actor, Renderer};
use crate::camera::Camera;
use crate::demo::{write_scene_json_files, Demo};
use crate::generate::GeneratedScene;
use crate::{Difficulty, VideoCodec, WorldError, FPS};

/// The files written by [`write_demo`].
#[derive(Debug, Clone, PartialEq)]
pub struct DemoFiles {
    /// `demo.avi` (in the codec asked for; see [`VideoCodec`]).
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

/// Writes a demonstration to `dir` (created if missing) with its pixels exact: `demo.avi`
/// (raw RGBA, 30 fps, 640×480), `calibration.json`, `scene.json`, `truth.json`. Shows a
/// progress bar on stderr when `progress` is set. Checks that the video opens again through
/// OpenCV's VideoCapture with the right frame count and the first frame bit-exact. As a
/// camera gives it (`mimesis world demo`'s default, [`VideoCodec::default`]): see
/// [`write_demo_with`].
pub fn write_demo(demo: &Demo, dir: &Path, progress: bool) -> Result<DemoFiles, WorldError> {
    write_demo_with(demo, dir, progress, VideoCodec::Raw)
}

/// [`write_demo`] with `demo.avi` stored in `codec`; the read-back check takes the first frame
/// within [`LOSSY_MIN_PSNR`] of the one written for a lossy codec.
pub fn write_demo_with(
    demo: &Demo,
    dir: &Path,
    progress: bool,
    codec: VideoCodec,
) -> Result<DemoFiles, WorldError> {
    let [calibration, scene, truth] = demo.write_json_files(dir)?;
    let video = dir.join("demo.avi");
    let mut writer = open_video_with(&video, demo.camera.image_size, codec)?;
    let mut first = Mat::default();
    render_demo_frames(demo, progress, &mut |k, frame| {
        writer.write(&frame)?;
        if k == 0 {
            first = frame;
        }
        Ok(())
    })?;
    writer.finish()?;
    check_video_with(&video, &first, demo.frames(), codec)?;
    Ok(DemoFiles { video, calibration, scene, truth })
}

/// Renders every frame of `demo` on a second thread and hands them, in order, to `sink` on
/// this one (with a progress bar on stderr when `progress`).
pub(crate) fn render_demo_frames(
    demo: &Demo,
    progress: bool,
    sink: &mut dyn FnMut(usize, Mat) -> Result<(), WorldError>,
) -> Result<(), WorldError> {
    let bar = if progress {
        indicatif::ProgressBar::new(demo.frames() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("rendering {bar:40} {pos}/{len} frames {elapsed}")
            .expect("a valid template"),
    );
    let (tx, rx) = std::sync::mpsc::sync_channel::<Result<Mat, WorldError>>(4);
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
            sink(k, frame)?;
            bar.inc(1);
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    Ok(())
}

/// Opens a lossless AVI video writer at [`FPS`] for colour frames of `size`
/// (`[width, height]`, pixels), for any video of the world that must keep its pixels exact.
/// Write BGR `CV_8UC3` frames of that size, then `finish()` it.
///
/// The frames are stored uncompressed (raw RGBA, 4 bytes a pixel, 1.2 MB a 640×480 frame):
/// the world's sensor noise makes lossless codecs slow to decode — FFV1 ≈ 40 ms a frame,
/// HuffYUV ≈ 11 ms, against ≈ 2 ms for raw.
pub fn open_video(path: &Path, size: [u32; 2]) -> Result<VideoWriter, WorldError> {
    open_video_with(path, size, VideoCodec::Raw)
}

/// An AVI video writer at [`FPS`] for colour frames of `size` storing them in `codec`.
pub fn open_video_with(
    path: &Path,
    size: [u32; 2],
    codec: VideoCodec,
) -> Result<VideoWriter, WorldError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let (fourcc, quality) = codec.fourcc();
    Ok(VideoWriter::create_with_quality(path, fourcc, FPS as f64, size, quality)?)
}

/// The least peak signal-to-noise ratio, dB, of a lossy video's first frame against the frame
/// written (CRF 23 H.264 and quality-90 MJPG give 35–45 dB on the world's frames).
pub const LOSSY_MIN_PSNR: f64 = 30.0;

/// Reads a lossless video back: the frame count in the container, the first frame equal to
/// `first`.
pub fn check_video(video: &Path, first: &Mat, frames: usize) -> Result<(), WorldError> {
    check_video_with(video, first, frames, VideoCodec::Raw)
}

/// Reads a video written in `codec` back: the frame count in the container, the first frame
/// equal to `first` (lossless) or within [`LOSSY_MIN_PSNR`] of it.
pub fn check_video_with(
    video: &Path,
    first: &Mat,
    frames: usize,
    codec: VideoCodec,
) -> Result<(), WorldError> {
    let bad = |m: String| WorldError::Vision {
        context: format!("reading back {}", video.display()),
        message: m,
    };
    let mut cap = VideoReader::open(video)?;
    let mut m = Mat::default();
    if !cap.read(&mut m)? {
        return Err(bad("no frame can be read".into()));
    }
    if codec.lossless() {
        let diff = max_abs_diff(&m, first)?;
        if diff != 0.0 {
            return Err(bad(format!("first frame differs by up to {diff} after the round trip")));
        }
    } else {
        let psnr = opencv::core::psnr(&m, first, 255.0).map_err(cv("comparing images"))?;
        if psnr < LOSSY_MIN_PSNR {
            return Err(bad(format!(
                "first frame at {psnr:.1} dB after {} coding (at least {LOSSY_MIN_PSNR} dB expected)",
                codec.name()
            )));
        }
    }
    let n = cap.frame_count().unwrap_or(0);
    if n as usize != frames {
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
    Ok(mimesis_media::write_image(path, img)?)
}
