//! The watch loop: every frame, the hand; whenever the scene settles, the objects with stable
//! identities, handed to an [`OnSettled`] (the triggers).

use std::time::Instant;

use opencv::core::{self, Mat, Size};
use opencv::imgproc;
use opencv::prelude::*;

use super::event::{EndEvent, EndReason, Event, SettledEvent, WarningEvent};
use super::settle::{HandState, SettleDetector, Settled};
use super::source::{Frame, Next, Source};
use super::track::{SceneTracker, SnapshotObjects};
use super::{OnSettled, Reaction, Snapshot, WatchError, WatchOptions};
use mimesis_core::scene::{Calibration, Scene, SceneObject, SCHEMA_VERSION};
use mimesis_perception::calibrate::{step_response_or_ideal, view_from_frame, CalibrateError};
use mimesis_perception::hand::HandTracker;
use mimesis_perception::objects::{self, SceneContext};

/// Thumbnail scale: one cell per 8 × 8 pixels.
const THUMB_SCALE: f64 = 0.125;

/// The watcher's state for one camera: hand tracker, settle detector, object identities.
pub struct Watcher {
    calib: Calibration,
    fps: f64,
    params: WatchOptions,
    hand: HandTracker,
    ctx: SceneContext,
    settle: SettleDetector,
    tracker: SceneTracker,
    /// Grey thumbnail of the current still run's first frame.
    reference: Mat,
    gray: Mat,
    thumb: Mat,
    diff: Mat,
    snapshots: usize,
    /// Warnings from setting up (calibration check against the first frame).
    pub setup_warnings: Vec<String>,
}

impl Watcher {
    /// Sets up for a camera from its first frame (markers checked against the calibration,
    /// edge spread measured) at `fps` frames per second.
    pub fn new(
        first: &Mat,
        calib: &Calibration,
        opts: &WatchOptions,
        fps: f64,
    ) -> Result<Watcher, WatchError> {
        calib.check().map_err(CalibrateError::Degenerate)?;
        let (view, w) = view_from_frame(first, calib, opts.marker_tolerance_px)?;
        let mut setup_warnings: Vec<String> = w.into_iter().collect();
        let mut ctx = SceneContext::new(
            view,
            (first.cols(), first.rows()),
            &calib.table_points,
            opts.objects,
        )?;
        ctx.step = step_response_or_ideal(first, calib, &view, &mut setup_warnings)?;
        ctx.read_chroma(first)?;
        Ok(Watcher {
            calib: calib.clone(),
            fps,
            params: opts.clone(),
            hand: HandTracker::for_first_frame(first, calib, view)?,
            ctx,
            settle: SettleDetector::new(opts.settle, fps),
            tracker: SceneTracker::new(),
            reference: Mat::default(),
            gray: Mat::default(),
            thumb: Mat::default(),
            diff: Mat::default(),
            snapshots: 0,
            setup_warnings,
        })
    }

    /// Frames per second of the stream.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// Settled scenes so far.
    pub fn snapshots(&self) -> usize {
        self.snapshots
    }

    /// One frame: the hand, the image change, and the settled scene when it settles here.
    pub fn frame(&mut self, f: &Frame) -> Result<Option<Snapshot>, WatchError> {
        let hv = self.hand.track(&f.image)?;
        let hand = hv.map(|h| [h.estimate.x, h.estimate.y, h.estimate.theta]);
        imgproc::cvt_color_def(&f.image, &mut self.gray, imgproc::COLOR_BGR2GRAY)?;
        imgproc::resize(
            &self.gray,
            &mut self.thumb,
            Size::new(0, 0),
            THUMB_SCALE,
            THUMB_SCALE,
            imgproc::INTER_AREA,
        )?;
        let still = if self.reference.empty() {
            false
        } else {
            core::absdiff(&self.thumb, &self.reference, &mut self.diff)?;
            let mut over = Mat::default();
            imgproc::threshold(
                &self.diff,
                &mut over,
                self.params.settle.diff_level,
                255.0,
                imgproc::THRESH_BINARY,
            )?;
            core::count_non_zero(&over)? as usize <= self.params.settle.max_changed_cells
        };
        let settled = self.settle.push(f.index, hand, still);
        if self.settle.run_started() {
            self.thumb.copy_to(&mut self.reference)?;
        }
        match settled {
            Some(s) => self.snapshot(f, s, false).map(Some),
            None => Ok(None),
        }
    }

    /// At the end of the stream, `last` being its last frame: the final still run as a
    /// settled scene when it was not reported and lasted at least 3 frames.
    pub fn finish(&mut self, last: &Frame) -> Result<Option<Snapshot>, WatchError> {
        match self.settle.finish(last.index, 3) {
            Some(s) => self.snapshot(last, s, true).map(Some),
            None => Ok(None),
        }
    }

    fn snapshot(&mut self, f: &Frame, s: Settled, at_end: bool) -> Result<Snapshot, WatchError> {
        let found =
            objects::detect_with_arm(&f.image, &self.ctx, &self.hand.skin, &self.hand.sleeve)?;
        let mut warnings = found.warnings;
        let (whole, partial): (Vec<_>, Vec<_>) =
            found.objects.into_iter().partition(|d| !d.occluded);
        let snap = SnapshotObjects {
            whole: whole.into_iter().map(|d| d.object).collect(),
            partial: partial.into_iter().map(|d| d.object).collect(),
        };
        let view = *self.ctx.view();
        let arm = found.arm;
        // An object can hide under the hand only when the hand is there.
        let hand_seen = matches!(s.hand, HandState::AtRest { .. });
        let covered =
            |o: &SceneObject| hand_seen && objects::covered_by(&arm, &view, &o.superellipse());
        let objs = self.tracker.update(snap, &covered, &mut warnings);
        self.snapshots += 1;
        Ok(Snapshot {
            index: self.snapshots,
            frame: f.index,
            since: s.since,
            time: f.index as f64 / self.fps,
            file: f.file.clone(),
            at_end,
            hand: s.hand,
            scene: Scene {
                version: SCHEMA_VERSION,
                objects: objs,
                zones: self.calib.zones.clone(),
            },
            warnings,
        })
    }
}

/// Watches `source` to its end (or stall, or a stop from `handler`): logs every event through
/// `log` — settled scenes, what `handler` reports for them (firings), warnings, and the end
/// summary, always last, which is also returned. Errors only for what makes watching
/// impossible from the start: no frame at all, a frame size other than the calibration's, an
/// unusable calibration.
pub fn watch(
    source: &mut Source,
    calib: &Calibration,
    opts: &WatchOptions,
    handler: &mut dyn OnSettled,
    log: &mut dyn FnMut(&Event),
) -> Result<EndEvent, WatchError> {
    let t0 = Instant::now();
    let mut counts = Counts::default();
    let mut emit = |e: Event, counts: &mut Counts| {
        match &e {
            Event::Fired(_) => counts.firings += 1,
            Event::Warning(_) => counts.warnings += 1,
            _ => {}
        }
        log(&e);
    };
    let warn =
        |frame: Option<usize>, message: String| Event::Warning(WarningEvent { frame, message });
    // The first frame sets the camera up.
    let first = loop {
        match source.next_frame()? {
            Next::Frame(f) => break f,
            Next::Warning(w) => emit(warn(None, w), &mut counts),
            Next::End | Next::Idle(_) => {
                return Err(WatchError::NoFrames {
                    path: source.path().to_path_buf(),
                    waited: source.waited().as_secs_f64(),
                })
            }
        }
    };
    let size = [first.image.cols() as u32, first.image.rows() as u32];
    if size != calib.image_size {
        return Err(WatchError::SizeMismatch {
            path: source.path().to_path_buf(),
            file: first.file.clone(),
            got: size,
            want: calib.image_size,
        });
    }
    let fps = match opts.fps.or(source.declared_fps()) {
        Some(f) => f,
        None => {
            if let Source::Video(_) = source {
                emit(
                    warn(None, "the video does not say its frame rate: 30 fps assumed".into()),
                    &mut counts,
                );
            }
            30.0
        }
    };
    let mut w = Watcher::new(&first.image, calib, opts, fps)?;
    for m in std::mem::take(&mut w.setup_warnings) {
        emit(warn(Some(0), m), &mut counts);
    }
    let mut frames = 0usize;
    let mut last: Option<Frame> = None;
    let mut next = Some(first);
    let (reason, message) = 'stream: loop {
        let f = match next.take() {
            Some(f) => f,
            None => {
                if opts.max_frames.is_some_and(|m| frames >= m) {
                    break (EndReason::FrameLimit, format!("frame limit {frames} reached"));
                }
                match source.next_frame()? {
                    Next::Frame(f) => f,
                    Next::Warning(m) => {
                        emit(warn(None, m), &mut counts);
                        continue;
                    }
                    Next::End => break (EndReason::EndOfStream, "end of the stream".to_string()),
                    Next::Idle(s) => {
                        break (
                            EndReason::IdleTimeout,
                            format!(
                                "no new frame in {} for {s:.1} s (--idle-timeout {}): stopped",
                                source.path().display(),
                                opts.idle_timeout
                            ),
                        )
                    }
                }
            }
        };
        let fsize = [f.image.cols() as u32, f.image.rows() as u32];
        if fsize != calib.image_size || f.image.typ() != core::CV_8UC3 {
            emit(
                warn(
                    Some(f.index),
                    format!(
                        "{}: {}×{} pixels, the calibration is for {}×{}: skipped",
                        f.file.as_deref().unwrap_or("frame"),
                        fsize[0],
                        fsize[1],
                        calib.image_size[0],
                        calib.image_size[1]
                    ),
                ),
                &mut counts,
            );
            continue;
        }
        frames += 1;
        let snap = w.frame(&f)?;
        last = Some(f);
        if let Some(s) = snap {
            if let Reaction::Stop { reason, message } =
                settled(s, handler, &mut |e| emit(e, &mut counts))
            {
                break 'stream (reason, message);
            }
        }
    };
    if matches!(reason, EndReason::EndOfStream | EndReason::IdleTimeout) {
        if let Some(f) = &last {
            if let Some(s) = w.finish(f)? {
                // The end is near whatever the handler says.
                let _ = settled(s, handler, &mut |e| emit(e, &mut counts));
            }
        }
    }
    let seconds = t0.elapsed().as_secs_f64();
    let busy = (seconds - source.waited().as_secs_f64()).max(1e-9);
    let end = EndEvent {
        reason,
        message,
        frames,
        snapshots: w.snapshots(),
        firings: counts.firings,
        warnings: counts.warnings,
        seconds,
        frames_per_second: frames as f64 / busy,
    };
    log(&Event::End(end.clone()));
    Ok(end)
}

#[derive(Default)]
struct Counts {
    firings: usize,
    warnings: usize,
}

/// Logs a settled scene (its warnings, then the scene) and hands it to `handler`.
fn settled(s: Snapshot, handler: &mut dyn OnSettled, emit: &mut dyn FnMut(Event)) -> Reaction {
    for m in &s.warnings {
        emit(Event::Warning(WarningEvent { frame: Some(s.frame), message: m.clone() }));
    }
    emit(Event::Settled(SettledEvent {
        snapshot: s.index,
        frame: s.frame,
        since: s.since,
        time: s.time,
        file: s.file.clone(),
        at_end: s.at_end,
        hand: s.hand,
        objects: s.scene.objects.clone(),
        zones: s.scene.zones.clone(),
    }));
    handler.on_settled(&s, emit)
}
