//! The observation mode's perception, end to end: video + calibration → [`Observation`]
//! (hand trajectory, key-frames, objects at key-frames with stable `ps` ids, motions), and a
//! single image + calibration → [`Scene`].

use std::path::{Path, PathBuf};
use std::time::Instant;

use mimesis_media::{Frames, ImageMode, MediaError};
use opencv::core::Mat;
use opencv::prelude::*;

use super::background::{BackgroundError, NoTable, TableModel, MIN_IMAGE_SIDE};
use super::bridge::bridge;
use super::calibrate::{
    find_markers, step_response, step_response_or_ideal, view_from_frame, CalibrateError, TableView,
};
use super::hand::{HandTracker, HandView, SkinThresholds};
use super::identity::assign_ids;
use super::keyframes::{self, KeyframeParams};
use super::objects::{self, ObjectParams, SceneContext, Surface};
use super::observation::{HandSample, Observation, Timing};
use super::occlusion::{resolve_identities, Sighting};
use super::sleeve::SleeveColour;
use mimesis_core::scene::{Calibration, Scene, SceneObject, SCHEMA_VERSION};

/// Why perception could not run at all (problems it can work around are warnings instead).
#[derive(Debug, thiserror::Error)]
pub enum PerceptionError {
    /// The video is missing, unreadable or has no frames.
    #[error("{path}: {reason}")]
    Video {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The video ends before the frames its container states: a truncated file (an observation
    /// of its first frames would be a different demonstration).
    #[error("{path}: truncated video: its container states {stated} frames, only {decoded} could be decoded")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Frames decoded.
        decoded: u64,
        /// Frames the container states.
        stated: u64,
    },
    /// The file is an image, not a video (e.g. a PNG renamed `.avi`).
    #[error("{path}: not a video but {format} image")]
    NotAVideo {
        /// The file.
        path: PathBuf,
        /// The image format its first bytes name, with its article ("a PNG").
        format: &'static str,
    },
    /// The image is missing or unreadable.
    #[error("{path}: cannot read it as an image (missing, or a format OpenCV cannot decode)")]
    Image {
        /// The file.
        path: PathBuf,
    },
    /// The calibration does not give a usable homography.
    #[error("calibration: {0}")]
    Calibration(#[from] CalibrateError),
    /// The frame size differs from the calibration's image size.
    #[error("{path}: frames are {got:?} pixels but the calibration is for {want:?}")]
    SizeMismatch {
        /// The video or image.
        path: PathBuf,
        /// Frame size found.
        got: [u32; 2],
        /// Calibration's image size.
        want: [u32; 2],
    },
    /// The image holds no table to find objects on (too small, black, or no dominant smooth
    /// surface: a photo of something else).
    #[error("{}: {reason}", .path.as_ref().map_or("the image".to_string(), |p| p.display().to_string()))]
    NoTable {
        /// The file, when the image came from one.
        path: Option<PathBuf>,
        /// Why.
        reason: NoTable,
    },
    /// OpenCV failed.
    #[error("OpenCV: {0}")]
    OpenCv(#[from] opencv::Error),
    /// OpenCV's video and image-file modules could not be loaded, or a frame not decoded.
    #[error("{0}")]
    Media(#[from] MediaError),
}

/// Options of [`observe_with`].
#[derive(Debug, Clone)]
pub struct ObserveOptions {
    /// Key-frame detection.
    pub keyframes: KeyframeParams,
    /// Object detection.
    pub objects: ObjectParams,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Markers found in the first frame refine the calibration only when within this many
    /// pixels of the calibration's image points.
    pub marker_tolerance_px: f64,
    /// The camera topic when the demonstration is a ROS 2 bag (default: `/camera/image_raw`,
    /// or the bag's only image topic); must be `None` for a video file.
    pub topic: Option<String>,
}

impl Default for ObserveOptions {
    fn default() -> Self {
        ObserveOptions {
            keyframes: KeyframeParams::default(),
            objects: ObjectParams::default(),
            progress: false,
            marker_tolerance_px: 4.0,
            topic: None,
        }
    }
}

/// Observes a demonstration video with default options. Reads only the video and the
/// calibration.
pub fn observe(video: &Path, calib: &Calibration) -> Result<Observation, PerceptionError> {
    observe_with(video, calib, &ObserveOptions::default())
}

/// Frames a video may fall short of its container's count without being called truncated
/// (at least; 5 % of the count on long videos).
const TRUNCATION_SLACK: u64 = 2;

/// The image format whose signature starts the file, if one does.
fn image_signature(path: &Path) -> Option<&'static str> {
    use std::io::Read;
    let mut head = [0u8; 8];
    let mut f = std::fs::File::open(path).ok()?;
    let n = f.read(&mut head).ok()?;
    let head = &head[..n];
    [
        (&b"\x89PNG\r\n\x1a\n"[..], "a PNG"),
        (&b"\xff\xd8\xff"[..], "a JPEG"),
        (&b"GIF8"[..], "a GIF"),
        (&b"BM"[..], "a BMP"),
    ]
    .into_iter()
    .find(|(sig, _)| head.starts_with(sig))
    .map(|(_, f)| f)
}

fn video_err(path: &Path, reason: impl Into<String>) -> PerceptionError {
    PerceptionError::Video { path: path.to_path_buf(), reason: reason.into() }
}

/// Observes a demonstration: a video file, or a ROS 2 bag's camera topic ([`ObserveOptions::topic`];
/// the file is known for a bag by its first bytes), frame for frame the same way.
pub fn observe_with(
    video: &Path,
    calib: &Calibration,
    opts: &ObserveOptions,
) -> Result<Observation, PerceptionError> {
    let t0 = Instant::now();
    if !video.is_file() {
        return Err(video_err(video, "no such file"));
    }
    calib.check().map_err(CalibrateError::Degenerate)?;
    // FFmpeg reads a still image as a one-frame video: refuse one by its signature.
    if let Some(format) = image_signature(video) {
        return Err(PerceptionError::NotAVideo { path: video.to_path_buf(), format });
    }
    // FFmpeg first (it reads the world's raw RGBA demos and any FFV1 or MJPG video; other
    // back-ends only add noise on stderr when a file is corrupt), then whatever else OpenCV
    // has.
    let mut cap = match Frames::open(video, opts.topic.as_deref()) {
        Ok(cap) => cap,
        Err(e @ MediaError::Load(_)) => return Err(e.into()),
        // A bag's errors name the topic and the message at fault.
        Err(e) if mimesis_media::is_bag(video) || opts.topic.is_some() => return Err(e.into()),
        Err(_) => {
            return Err(video_err(
                video,
                "cannot open it as a video (corrupt, or a codec OpenCV lacks)",
            ))
        }
    };
    let mut warnings = Vec::new();
    let mut fps = cap.fps();
    if !(fps.is_finite() && fps > 0.0) {
        warnings.push(
            "the video does not say its frame rate (nor a bag's stamps): 30 fps assumed"
                .to_string(),
        );
        fps = 30.0;
    }
    let expected = cap.frame_count().unwrap_or(0);
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(expected.max(1));
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{bar:40}] {pos}/{len} frames {per_sec}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        b.set_prefix("observe");
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut frame = Mat::default();
    let mut decode = std::time::Duration::ZERO;
    let td = Instant::now();
    let ok = cap.read(&mut frame)?;
    decode += td.elapsed();
    let first_decode = decode;
    if !ok || frame.empty() {
        return Err(video_err(video, "no frame could be decoded (empty or corrupt video)"));
    }
    let size = [frame.cols() as u32, frame.rows() as u32];
    if size != calib.image_size {
        return Err(PerceptionError::SizeMismatch {
            path: video.to_path_buf(),
            got: size,
            want: calib.image_size,
        });
    }
    let (view, w) = view_from_frame(&frame, calib, opts.marker_tolerance_px)?;
    let first = frame.clone();
    warnings.extend(w);
    if view.max_px > 2.0 {
        warnings.push(format!(
            "calibration reprojection error up to {:.2} px (rms {:.2}): positions may be off",
            view.max_px, view.rms_px
        ));
    }
    let mut tracker = HandTracker::for_first_frame(&frame, calib, view)?;
    let mut views: Vec<Option<HandView>> = Vec::new();
    let mut kept: Vec<Option<Mat>> = Vec::new();
    let mut last: Option<(usize, [f64; 2])> = None;
    // Decode on a second thread while this one perceives: even a raw demo costs ≈ 2 ms a
    // frame (reading 1.2 MB, RGBA → BGR), about as much as the tracking, so overlapping them
    // nearly halves the wall time.
    let (tx, rx) = std::sync::mpsc::sync_channel::<Result<Mat, MediaError>>(8);
    let mut waited = std::time::Duration::ZERO;
    std::thread::scope(|scope| -> Result<(), PerceptionError> {
        let decoder = scope.spawn(move || {
            let mut spent = std::time::Duration::ZERO;
            loop {
                let mut m = Mat::default();
                let td = Instant::now();
                let r = cap.read(&mut m);
                spent += td.elapsed();
                let more = match r {
                    Ok(true) if !m.empty() => tx.send(Ok(m)).is_ok(),
                    Ok(_) => false,
                    Err(e) => {
                        let _ = tx.send(Err(e));
                        false
                    }
                };
                if !more {
                    return spent;
                }
            }
        });
        let mut next = Some(frame);
        while let Some(frame) = next.take() {
            let i = views.len();
            let v = tracker.track(&frame)?;
            // Keep the frames where the hand is slow or unseen: key-frames are rests.
            let slow = match (&v, last) {
                (Some(hv), Some((j, p))) => {
                    let dt = (i - j) as f64 / fps;
                    (hv.estimate.x - p[0]).hypot(hv.estimate.y - p[1]) / dt < 0.25
                }
                _ => true,
            };
            if let Some(hv) = &v {
                last = Some((i, [hv.estimate.x, hv.estimate.y]));
                if tracker.samples.len() < 4000 {
                    tracker.samples.push(hv.mean_hsv);
                }
            }
            kept.push(slow.then_some(frame));
            views.push(v);
            bar.inc(1);
            let tw = Instant::now();
            next = rx.recv().ok().transpose()?;
            waited += tw.elapsed();
        }
        drop(rx);
        decode += decoder.join().unwrap_or_default();
        Ok(())
    })?;
    bar.finish_and_clear();
    let n = views.len();
    // Containers may miscount by a frame or two; far fewer frames is a cut file.
    if expected > 0 && (n as u64) + TRUNCATION_SLACK.max(expected / 20) < expected {
        return Err(PerceptionError::Truncated {
            path: video.to_path_buf(),
            decoded: n as u64,
            stated: expected,
        });
    }
    let mut hand: Vec<HandSample> = views
        .iter()
        .enumerate()
        .map(|(i, v)| match v {
            Some(hv) => {
                let e = hv.estimate;
                HandSample { frame: i, x: e.x, y: e.y, theta: e.theta, visible: true }
            }
            None => HandSample { frame: i, x: 0.0, y: 0.0, theta: 0.0, visible: false },
        })
        .collect();
    let seen = bridge(&mut hand);
    let unseen = n - seen;
    let keyframes: Vec<usize> = if seen == 0 {
        warnings.push(
            "no hand was seen in the video: no motion, the scene is read at the middle frame"
                .into(),
        );
        hand.clear();
        vec![n / 2]
    } else {
        if unseen > 0 {
            warnings.push(format!(
                "the hand was not seen in {unseen} of {n} frames: bridged by interpolation"
            ));
        }
        let xy: Vec<[f64; 2]> = hand.iter().map(|h| [h.x, h.y]).collect();
        keyframes::detect(&xy, fps, &opts.keyframes).frames
    };
    let mut ctx = SceneContext::new(
        view,
        (size[0] as i32, size[1] as i32),
        &calib.table_points,
        opts.objects,
    )?;
    ctx.step = step_response_or_ideal(&first, calib, &view, &mut warnings)?;
    ctx.read_chroma(&first)?;
    let mut per_kf: Vec<Vec<Sighting>> = Vec::new();
    let mut arms: Vec<Option<Mat>> = Vec::new();
    for &k in &keyframes {
        match nearest_kept(&kept, k) {
            Some(m) => {
                let f = objects::detect_with_arm(m, &ctx, &tracker.skin, &tracker.sleeve)?;
                warnings.extend(f.warnings.into_iter().map(|s| format!("key-frame {k}: {s}")));
                per_kf.push(f.objects.into_iter().map(Sighting::from).collect());
                arms.push(Some(f.arm));
            }
            None => {
                warnings.push(format!("key-frame {k}: frame not kept, objects not read"));
                per_kf.push(Vec::new());
                arms.push(None);
            }
        }
    }
    let covered = |k: usize, o: &SceneObject| {
        arms[k].as_ref().is_some_and(|a| objects::covered_by(a, &view, &o.superellipse()))
    };
    // The hand's pose at each key-frame (bridged where unseen; none without a hand).
    let hand_at = |k: usize| hand.get(keyframes[k]).map(|h| [h.x, h.y, h.theta]);
    let objects_at_keyframes =
        resolve_identities(&keyframes, per_kf, &covered, &hand_at, &mut warnings);
    let seconds = t0.elapsed().as_secs_f64();
    Ok(Observation {
        version: SCHEMA_VERSION,
        fps,
        frames: n,
        motions: Observation::motions_between(&keyframes),
        keyframes,
        objects_at_keyframes,
        hand,
        zones: calib.zones.clone(),
        timing: Timing {
            frames_per_second: n as f64 / seconds.max(1e-9),
            seconds,
            decode_seconds: decode.as_secs_f64(),
            // This thread's own work: the wall time less its waits for the decoder (and the
            // first frame's decoding, done before the decoder thread starts).
            processing_frames_per_second: n as f64
                / (seconds - waited.as_secs_f64() - first_decode.as_secs_f64()).max(1e-9),
        },
        warnings,
    })
}

fn nearest_kept(kept: &[Option<Mat>], k: usize) -> Option<&Mat> {
    (0..=5).find_map(|d| {
        kept.get(k + d)
            .and_then(|m| m.as_ref())
            .or_else(|| k.checked_sub(d).and_then(|j| kept[j].as_ref()))
    })
}

/// The objects of a single image (a scene is an image too): no hand, objects with `ps` ids.
pub fn perceive_scene(image: &Path, calib: &Calibration) -> Result<Scene, PerceptionError> {
    perceive_scene_report(image, calib).map(|(s, _)| s)
}

/// [`perceive_scene`] with the warnings (objects that could not be fitted, calibration, a
/// photo without markers).
pub fn perceive_scene_report(
    image: &Path,
    calib: &Calibration,
) -> Result<(Scene, Vec<String>), PerceptionError> {
    let m = match mimesis_media::read_image(image, ImageMode::Color) {
        Ok(m) => m,
        Err(e @ MediaError::Load(_)) => return Err(e.into()),
        Err(_) => return Err(PerceptionError::Image { path: image.to_path_buf() }),
    };
    let named = |e: PerceptionError| match e {
        PerceptionError::NoTable { path: None, reason } => {
            PerceptionError::NoTable { path: Some(image.to_path_buf()), reason }
        }
        e => e,
    };
    // Too small to be a photo of a table says more than "not the calibration's size".
    check_size(&m).map_err(named)?;
    let size = [m.cols() as u32, m.rows() as u32];
    if size != calib.image_size {
        return Err(PerceptionError::SizeMismatch {
            path: image.to_path_buf(),
            got: size,
            want: calib.image_size,
        });
    }
    perceive_scene_mat(&m, calib).map_err(named)
}

fn check_size(m: &Mat) -> Result<(), PerceptionError> {
    let (w, h) = (m.cols(), m.rows());
    if w < MIN_IMAGE_SIDE || h < MIN_IMAGE_SIDE {
        return Err(PerceptionError::NoTable {
            path: None,
            reason: NoTable::TooSmall { w, h, min: MIN_IMAGE_SIDE },
        });
    }
    Ok(())
}

/// How far from where the calibration puts it a marker may be found, pixels: farther, the
/// camera has moved (a warning) or the dark blob is no marker.
const MARKER_TOLERANCE_PX: f64 = 4.0;

/// The objects of a BGR image. Which table they lie on is chosen by evidence: where the
/// calibration's markers are found where it puts them (at least 4 within
/// [`MARKER_TOLERANCE_PX`], or 2 with clean edges), the simulator's marked table; otherwise a photo, whose table is learned from the image ([`Surface::Photo`]), with
/// a warning. A photo with no table in it is a [`PerceptionError::NoTable`].
pub fn perceive_scene_mat(
    m: &Mat,
    calib: &Calibration,
) -> Result<(Scene, Vec<String>), PerceptionError> {
    check_size(m)?;
    calib.check().map_err(CalibrateError::Degenerate)?;
    let (view, w): (TableView, Option<String>) = view_from_frame(m, calib, MARKER_TOLERANCE_PX)?;
    // A marker is the calibration's where the calibration puts it: a dark blob farther off
    // is the image's own (a baboon's fur, a building's windows at the guessed points).
    let markers = find_markers(m, calib, &view)?;
    let found = calib
        .table_points
        .iter()
        .zip(&markers.found)
        .filter(|&(t, f)| {
            f.zip(view.to_image(*t))
                .is_some_and(|(f, q)| (f[0] - q[0]).hypot(f[1] - q[1]) <= MARKER_TOLERANCE_PX)
        })
        .count();
    let step = step_response(m, calib, &view)?;
    let mut warnings: Vec<String> = Vec::new();
    let params = ObjectParams::default();
    let size = (m.cols(), m.rows());
    // Clean edges count as markers' only at markers found where the calibration puts them:
    // dark things at a guessed calibration's points give edges too (a photo's toys).
    let marked = found >= 4 || (step.is_some() && found >= 2);
    let mut ctx = if !marked {
        warnings.push(format!(
            "no calibration markers in the image ({found} of {} found): read as a photo, the table learned from the image; positions rest on the calibration's points alone",
            calib.table_points.len()
        ));
        // The calibration's points are not markers here: nothing is cut out around them.
        let mut ctx = SceneContext::new(view, size, &[], params)?;
        let model = TableModel::fit(m, ctx.table_mask()).map_err(|e| match e {
            BackgroundError::NoTable(reason) => PerceptionError::NoTable { path: None, reason },
            BackgroundError::OpenCv(e) => PerceptionError::OpenCv(e),
        })?;
        ctx.surface = Surface::Photo(Box::new(model));
        ctx
    } else {
        warnings.extend(w);
        let mut ctx = SceneContext::new(view, size, &calib.table_points, params)?;
        ctx.step = match step {
            Some(g) => g,
            None => step_response_or_ideal(m, calib, &view, &mut warnings)?,
        };
        ctx
    };
    ctx.read_chroma(m)?;
    let (dets, w) = objects::detect(m, &ctx, &SkinThresholds::default(), &SleeveColour::default())?;
    warnings.extend(w);
    let mut objs = vec![dets.into_iter().map(|d| d.object).collect::<Vec<_>>()];
    assign_ids(&mut objs);
    Ok((
        Scene {
            version: SCHEMA_VERSION,
            objects: objs.pop().unwrap_or_default(),
            zones: calib.zones.clone(),
        },
        warnings,
    ))
}
