//! The observation JSON of docs/formats.md (`mimesis observe VIDEO --calib CALIB --json`): the
//! keys of `truth.json` (fps, frames, hand, keyframes, objects_at_keyframes) plus motions,
//! zones (when the calibration has any), timing and warnings. Metres and radians in the table frame.

use serde::{Deserialize, Serialize};

use mimesis_core::scene::{SceneObject, Zone, SCHEMA_VERSION};

fn default_version() -> u32 {
    SCHEMA_VERSION
}

/// The hand in one frame: palm centre and the direction palm → fingers. An entry of an
/// observation's `hand`, and of the world's `truth.json` (the same keys).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandSample {
    /// Frame index, from 0.
    pub frame: usize,
    /// Palm centre, metres, table frame.
    pub x: f64,
    /// Palm centre, metres, table frame.
    pub y: f64,
    /// Direction palm → fingers, radians from +x towards +y, in `(-π, π]`.
    pub theta: f64,
    /// Whether the hand is in view in this frame. Perceived: it was seen; `false`: the values
    /// are bridged (interpolated between the nearest frames where it was seen). In truth.json:
    /// the palm centre is inside the image.
    pub visible: bool,
}

/// The objects at one key-frame: an entry of `objects_at_keyframes`, in an observation and in
/// the world's `truth.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyframeObjects {
    /// The key-frame.
    pub frame: usize,
    /// Every object with its pose at that frame. Perceived: `ps<N>` ids, stable across
    /// key-frames; in truth.json the scene's own ids.
    pub objects: Vec<SceneObject>,
}

/// A simple motion: the hand's movement between two consecutive key-frames (paper §2.2.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// Key-frame where it starts.
    pub from: usize,
    /// Key-frame where it ends.
    pub to: usize,
    /// The Action Space's class of this motion. Perception leaves it out: it is filled only
    /// when a classifier has labelled the motion (never a made-up value).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub primitive: Option<String>,
    /// Typicality of `primitive` in its class, present with it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub typicality: Option<f64>,
}

/// How fast the observation ran.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Video frames processed per second of wall time, end to end.
    pub frames_per_second: f64,
    /// Wall time of the whole observation, seconds.
    #[serde(default)]
    pub seconds: f64,
    /// Time spent decoding the video, seconds — on a second thread, overlapped with the
    /// perception (so `seconds` is less than the sum of the two).
    #[serde(default)]
    pub decode_seconds: f64,
    /// Frames per second of perception's own work (the wall time less its waits for decoded
    /// frames).
    #[serde(default)]
    pub processing_frames_per_second: f64,
}

/// What perception saw in a demonstration video (docs/formats.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Schema version (1).
    #[serde(default = "default_version")]
    pub version: u32,
    /// Frames per second of the video.
    pub fps: f64,
    /// Number of frames read.
    pub frames: usize,
    /// The hand in every frame.
    pub hand: Vec<HandSample>,
    /// Key-frames (middle frames of the hand's rests), increasing.
    pub keyframes: Vec<usize>,
    /// The scene at each key-frame.
    pub objects_at_keyframes: Vec<KeyframeObjects>,
    /// The simple motions between consecutive key-frames.
    pub motions: Vec<Motion>,
    /// The table's named zones (bins taped on the table), copied from the calibration's
    /// `zones`: they belong to the setup, like the camera, and hold at every key-frame.
    /// Omitted from the JSON when there are none (an extension of docs/formats.md).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<Zone>,
    /// Speed of the run.
    pub timing: Timing,
    /// Problems met on the way; the rest of the observation is kept.
    #[serde(default)]
    pub warnings: Vec<String>,
}

impl Observation {
    /// The motions between consecutive key-frames, unclassified.
    pub fn motions_between(keyframes: &[usize]) -> Vec<Motion> {
        keyframes
            .windows(2)
            .map(|w| Motion { from: w[0], to: w[1], primitive: None, typicality: None })
            .collect()
    }

    /// The hand trajectory of a motion as `(t, x, y, θ)` rows (seconds from its start), θ
    /// unwrapped so it has no 2π jumps: the input of the Action Space.
    pub fn motion_trajectory(&self, m: &Motion) -> Vec<[f64; 4]> {
        let mut out: Vec<[f64; 4]> = Vec::new();
        for h in self.hand.iter().filter(|h| h.frame >= m.from && h.frame <= m.to) {
            let mut th = h.theta;
            if let Some(prev) = out.last() {
                th = prev[3] + mimesis_core::geom::wrap_angle(th - prev[3]);
            }
            out.push([(h.frame - m.from) as f64 / self.fps, h.x, h.y, th]);
        }
        out
    }

    /// The observation as pretty JSON.
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("an observation always serialises")
    }
}
