//! The simulated world: table, camera, scenes, teacher, renderer (our stand-in for the lab).
//!
//! No area depends on this module; the demo, the CLI and the tests use it. Perception never
//! reads the world's ground truth.
//!
//! * [`arm`] — the simulated arm: executes joint trajectories by FK, carries objects;
//! * [`camera`] — the pinhole camera, the table → image homography, the fiducials;
//! * [`task`] — the tasks the teacher knows (`place_next_to`, `place_at`, `line_up`,
//!   `sort_by_color`), their roles, steps and the sorting zones;
//! * [`generate`] — deterministic scenes from a seed;
//! * [`hand`] — the hand and forearm as polygons in the table plane;
//! * [`teacher`] — human-like demonstrations of one or more pick-and-place steps:
//!   minimum-jerk moves, rests, labels, key-frames;
//! * [`demo`] — a whole demonstration with its ground truth (`truth.json`);
//! * [`sim`] — the simulated runner: a task imitated on the simulated arm, perceived again
//!   through the world's camera, with its files and video;
//! * `render` (feature `vision`) — realistic 640×480 frames with OpenCV drawing, and the
//!   files of `mimesis world demo` / `scene`.
//!
//! Everything but the pixels builds without OpenCV (`--no-default-features`).

pub mod arm;
pub mod camera;
pub mod demo;
pub mod generate;
pub mod hand;
pub mod motions;
#[cfg(feature = "vision")]
pub mod render;
pub mod score;
pub mod sim;
pub mod task;
pub mod teacher;

pub use camera::Camera;
pub use demo::{Demo, PlannedStep, StepTruth, Truth};
pub use generate::{generate_scene, generate_task_scene, GeneratedScene, ObjectClass};
pub use hand::{HandLook, HandPose};
pub use task::{task, zone_for_color, StepSpec, TaskSpec, TASKS, ZONE_SIDE};
pub use teacher::{CarryStep, Plan, Style};

#[cfg(feature = "vision")]
pub use render::{
    check_video, check_video_with, draw_arm, hsv_to_bgr, max_abs_diff, open_video, open_video_with,
    render_demo_frame, render_frames, write_demo, write_demo_bag, write_demo_with, write_png,
    write_scene, Actor, ArmPose, DemoFiles, Gripper, Renderer, LOSSY_MIN_PSNR,
};

use std::path::PathBuf;

/// Frames per second of every demonstration video.
pub const FPS: u32 = 30;

/// How `demo.avi` is stored: as a camera gives it (H.264 or MJPG, lossy) or lossless for
/// exact pixels. Sizes and decoding times are measured on noisy 640×480 frames
/// (docs/perception.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum VideoCodec {
    /// H.264 (FFmpeg's libx264 at CRF 23, YUV 4:2:0), what phones and most cameras write
    /// (the default: tens of KB a second of video).
    #[default]
    H264,
    /// Motion JPEG at JPEG quality 90, what webcams write.
    Mjpg,
    /// Uncompressed RGBA, lossless: 1.2 MB a frame, ≈ 2 ms to decode.
    Raw,
    /// FFV1, lossless: 0.48 MB a frame (2.5× smaller than raw), ≈ 40 ms to decode.
    Ffv1,
}

impl VideoCodec {
    /// Whether perception sees exactly the rendered pixels.
    pub fn lossless(self) -> bool {
        matches!(self, VideoCodec::Raw | VideoCodec::Ffv1)
    }

    /// The FourCC code and the JPEG quality handed to the video writer.
    pub fn fourcc(self) -> ([u8; 4], Option<u8>) {
        match self {
            // FFmpeg's writer: with fourcc RGBA it is the only one that stores RGB frames raw
            // (any other raw fourcc is converted to YUV 4:2:0, which is lossy).
            VideoCodec::Raw => (*b"RGBA", None),
            VideoCodec::Ffv1 => (*b"FFV1", None),
            VideoCodec::H264 => (*b"H264", None),
            VideoCodec::Mjpg => (*b"MJPG", Some(90)),
        }
    }

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            VideoCodec::H264 => "h264",
            VideoCodec::Mjpg => "mjpg",
            VideoCodec::Raw => "raw",
            VideoCodec::Ffv1 => "ffv1",
        }
    }
}

/// How hard the world makes perception's job.
/// How `mimesis world demo --bag` stores the camera's frames in `demo.mcap`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum BagImages {
    /// `sensor_msgs/msg/Image`, `bgr8`, on `/camera/image_raw` (lossless, 0.9 MB a frame).
    #[default]
    Raw,
    /// `sensor_msgs/msg/CompressedImage`, JPEG at quality 90, on
    /// `/camera/image_raw/compressed` (as a camera's compressed image transport records).
    Jpeg,
}

impl BagImages {
    /// The topic the frames go to.
    pub fn topic(self) -> &'static str {
        match self {
            BagImages::Raw => "/camera/image_raw",
            BagImages::Jpeg => "/camera/image_raw/compressed",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Difficulty {
    /// Even lighting, little sensor noise.
    Easy,
    /// A lighting gradient, sensor noise, slight colour variation (the default).
    #[default]
    Normal,
    /// Also shadows, motion blur, lighting and skin-tone drift, JPEG compression noise and a
    /// near-skin-coloured static distractor on the table.
    Hard,
}

impl Difficulty {
    /// The name used on the command line and in `truth.json`.
    pub fn name(self) -> &'static str {
        match self {
            Difficulty::Easy => "easy",
            Difficulty::Normal => "normal",
            Difficulty::Hard => "hard",
        }
    }
}

impl std::fmt::Display for Difficulty {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What went wrong in the world.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// A task name the teacher does not know.
    #[error("unknown task {name:?}; known tasks: {}", known.join(", "))]
    UnknownTask {
        /// The name asked for.
        name: String,
        /// The tasks the world knows.
        known: Vec<&'static str>,
    },
    /// A step count the task cannot have.
    #[error("task {task} cannot be demonstrated in {steps} steps: it takes {}", if allowed.0 == allowed.1 { format!("exactly {}", allowed.0) } else { format!("{} to {}", allowed.0, allowed.1) })]
    BadSteps {
        /// The task.
        task: &'static str,
        /// The count asked for.
        steps: usize,
        /// The counts it can have (inclusive).
        allowed: (usize, usize),
    },
    /// Too many objects to place on the table with the required gaps.
    #[error("cannot place {requested} objects in the arm's reach (x in [{}, {}] m, y in [{}, {}] m) with {} m gaps: {reason}",
        generate::REACH_X.0, generate::REACH_X.1, generate::REACH_Y.0, generate::REACH_Y.1, generate::MIN_GAP)]
    CannotPlace {
        /// Objects asked for (role fillers included).
        requested: usize,
        /// Why.
        reason: PlaceProblem,
    },
    /// A malformed seed range.
    #[error("malformed seed range {text:?}: {reason} (expected A..B with A <= B, inclusive)")]
    SeedRange {
        /// The text given.
        text: String,
        /// Why it is malformed.
        reason: SeedRangeProblem,
    },
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A video or image file could not be read or written.
    #[cfg(feature = "vision")]
    #[error("{0}")]
    Media(#[from] mimesis_media::MediaError),
    /// OpenCV failed (drawing, encoding or video).
    #[error("{context}: {message}")]
    Vision {
        /// What was being done.
        context: String,
        /// OpenCV's message.
        message: String,
    },
}

/// Why objects cannot be placed ([`WorldError::CannotPlace`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlaceProblem {
    /// More objects than the table holds with the gaps.
    #[error("at most {0} objects fit")]
    TooMany(usize),
    /// Random arrangements all overlapped.
    #[error("no free arrangement found in {0} attempts; ask for fewer objects")]
    NoArrangement(usize),
    /// The teacher finds no free spot next to the reference object.
    #[error("no free spot next to the reference object")]
    NextTo,
    /// The teacher finds no spot next to A from which a row continues.
    #[error("no free spot next to A from which the row continues")]
    RowStart,
    /// The teacher finds no spot to continue a row.
    #[error("no free spot to continue the row")]
    RowNext,
    /// An object that does not fit in its zone.
    #[error("object {object} does not fit in zone {zone}")]
    Zone {
        /// The object.
        object: String,
        /// The zone.
        zone: String,
    },
}

/// Why a seed range is malformed ([`WorldError::SeedRange`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SeedRangeProblem {
    /// A bound that is not a non-negative integer.
    #[error("{0:?} is not a non-negative integer")]
    NotAnInteger(String),
    /// A start after the end.
    #[error("start {start} is after end {end}")]
    Reversed {
        /// The start.
        start: u64,
        /// The end.
        end: u64,
    },
    /// More than 100000 seeds.
    #[error("more than 100000 seeds")]
    TooMany,
}

/// Parses an inclusive seed range `A..B` (or a single seed `A`).
pub fn parse_seed_range(text: &str) -> Result<std::ops::RangeInclusive<u64>, WorldError> {
    let bad = |reason| WorldError::SeedRange { text: text.to_string(), reason };
    let num = |s: &str| -> Result<u64, WorldError> {
        s.trim()
            .parse::<u64>()
            .map_err(|_| bad(SeedRangeProblem::NotAnInteger(s.trim().to_string())))
    };
    let (a, b) = match text.split_once("..") {
        Some((a, b)) => (num(a)?, num(b.strip_prefix('=').unwrap_or(b))?),
        None => {
            let a = num(text)?;
            (a, a)
        }
    };
    if a > b {
        return Err(bad(SeedRangeProblem::Reversed { start: a, end: b }));
    }
    if b - a >= 100_000 {
        return Err(bad(SeedRangeProblem::TooMany));
    }
    Ok(a..=b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn seed_ranges() {
        assert_eq!(parse_seed_range("1..5").unwrap(), 1..=5);
        assert_eq!(parse_seed_range("7").unwrap(), 7..=7);
        assert_eq!(parse_seed_range("3..=4").unwrap(), 3..=4);
        for bad in ["5..1", "a..3", "1..", "..2", "-1..3", ""] {
            assert!(parse_seed_range(bad).is_err(), "{bad}");
        }
    }

    proptest! {
        #[test]
        fn seed_range_parser_never_panics(s in ".{0,20}") {
            let _ = parse_seed_range(&s);
        }

        #[test]
        fn seed_range_accepts_ordered_pairs(a in 0u64..1_000_000, d in 0u64..1000) {
            let r = parse_seed_range(&format!("{a}..{}", a + d)).unwrap();
            prop_assert_eq!(r, a..=a + d);
        }
    }
}
