//! Watching the table (paper §4: a task "triggered by a known stimulus in the external world"):
//! a video or a directory of frames is perceived whenever the scene settles — the hand out of
//! view or at rest for a short while — with object identities kept across the settled scenes,
//! and each settled scene is handed to an [`OnSettled`]: the DSL's triggers, which fire each
//! (trigger, binding) once, and optionally run the fired task in the simulated world.
//!
//! Pure Rust (builds without OpenCV): [`settle`] (when the scene has settled), [`track`]
//! (identities across settled scenes), [`event`] (the log) and [`triggers`] (the DSL's
//! triggers at each settled scene, once per binding). Behind `vision`: [`source`]
//! (video file or polled frames directory) and the loop [`watch`].

pub mod event;
pub mod settle;
pub mod track;
pub mod triggers;

#[cfg(feature = "vision")]
pub mod source;
#[cfg(feature = "vision")]
mod stream;

use std::path::PathBuf;

pub use event::{EndEvent, EndReason, Event};
pub use settle::{HandState, SettleParams};
#[cfg(feature = "vision")]
pub use stream::{watch, Watcher};

use mimesis_core::scene::Scene;

/// Options of [`watch`].
#[derive(Debug, Clone)]
pub struct WatchOptions {
    /// When the scene counts as settled.
    pub settle: SettleParams,
    /// Frames per second; `None`: the video's own rate, 30 for a frames directory.
    pub fps: Option<f64>,
    /// A frames directory stalls after this long without a new file, seconds (0: read what
    /// is there, then end).
    pub idle_timeout: f64,
    /// Stop after this many frames.
    pub max_frames: Option<usize>,
    /// Object detection.
    #[cfg(feature = "vision")]
    pub objects: mimesis_perception::objects::ObjectParams,
    /// The first frame's markers check the calibration within this many pixels.
    pub marker_tolerance_px: f64,
}

impl Default for WatchOptions {
    fn default() -> Self {
        WatchOptions {
            settle: SettleParams::default(),
            fps: None,
            idle_timeout: DEFAULT_IDLE_TIMEOUT,
            max_frames: None,
            #[cfg(feature = "vision")]
            objects: Default::default(),
            marker_tolerance_px: 4.0,
        }
    }
}

/// Default idle timeout of a frames directory, seconds.
pub const DEFAULT_IDLE_TIMEOUT: f64 = 10.0;

/// A settled scene, perceived.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// 1-based count of settled scenes.
    pub index: usize,
    /// The frame the objects were read from (0-based stream index).
    pub frame: usize,
    /// Where the still run began.
    pub since: usize,
    /// Stream time of `frame`, seconds.
    pub time: f64,
    /// The frame's file, for a frames directory.
    pub file: Option<String>,
    /// The final, shorter still run of the stream.
    pub at_end: bool,
    /// The hand.
    pub hand: HandState,
    /// The objects (ids stable across snapshots) and the calibration's zones.
    pub scene: Scene,
    /// What perception worked around in this frame.
    pub warnings: Vec<String>,
}

/// What the watch does next.
#[derive(Debug, Clone, PartialEq)]
pub enum Reaction {
    /// Go on watching.
    Continue,
    /// Stop: the end event carries the reason and message.
    Stop {
        /// Why.
        reason: EndReason,
        /// For people.
        message: String,
    },
}

/// What to do at a settled scene: log what happened through `log` (firings, warnings), and
/// say whether to go on.
pub trait OnSettled {
    /// Called once per settled scene, in stream order.
    fn on_settled(&mut self, snap: &Snapshot, log: &mut dyn FnMut(Event)) -> Reaction;
}

/// Records the settled scenes (perception only, no triggers).
impl OnSettled for Vec<Snapshot> {
    fn on_settled(&mut self, snap: &Snapshot, _: &mut dyn FnMut(Event)) -> Reaction {
        self.push(snap.clone());
        Reaction::Continue
    }
}

/// Why watching could not start.
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    /// The input is missing, not a video, or not a readable directory.
    #[error("{path}: {reason}")]
    Input {
        /// The video or directory.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// No frame could be read: an empty directory, or a video with no decodable frame.
    #[error("{}: no frame to watch{}", path.display(), if *waited > 0.0 { format!(" (waited {waited:.1} s for one)") } else { " (empty, or no frame decodes)".to_string() })]
    NoFrames {
        /// The video or directory.
        path: PathBuf,
        /// Seconds waited for a first frame (directories).
        waited: f64,
    },
    /// The frames are not the size the calibration is for.
    #[error("{}{}: frames are {got:?} pixels but the calibration is for {want:?}", path.display(), file.as_ref().map(|f| format!("/{f}")).unwrap_or_default())]
    SizeMismatch {
        /// The video or directory.
        path: PathBuf,
        /// The frame file, for a directory.
        file: Option<String>,
        /// Frame size found.
        got: [u32; 2],
        /// The calibration's image size.
        want: [u32; 2],
    },
    /// A bad option value.
    #[error("{option}: {reason}")]
    Option {
        /// The option.
        option: &'static str,
        /// Why.
        reason: String,
    },
    /// The calibration gives no usable homography.
    #[cfg(feature = "vision")]
    #[error("calibration: {0}")]
    Calibration(#[from] mimesis_perception::calibrate::CalibrateError),
    /// OpenCV failed.
    #[cfg(feature = "vision")]
    #[error("OpenCV: {0}")]
    OpenCv(#[from] opencv::Error),
    /// OpenCV's video and image-file modules could not be loaded.
    #[cfg(feature = "vision")]
    #[error("{0}")]
    Media(#[from] mimesis_media::MediaError),
}
