//! When the scene has settled: the hand out of view or at rest, and the image still, for a
//! short while. Pure Rust: the frame loop feeds it the hand position and whether the image
//! changed; it says when to read the objects.
//!
//! A *still run* is a stretch of consecutive frames in which the image does not change (see
//! [`SettleParams::diff_level`]) and the hand is either unseen in every frame of it or seen in
//! every frame within [`SettleParams::hand_radius`] of where it was at the run's start. A run
//! that lasts [`SettleParams::still_seconds`] is a settled scene, reported once; any change
//! ends the run and re-arms the detector. The image check matters as much as the hand: a hand
//! lost by the tracker while it moves (motion blur) must not read as "out of view", and a
//! scene that changes with no hand at all (a frames directory fed by another camera process)
//! must settle again.

use serde::{Deserialize, Serialize};

/// Thresholds of the settle detector (documented in docs/watch.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SettleParams {
    /// How long the scene must stay still to count as settled, seconds (0.3 s = 9 frames at
    /// 30 fps: longer than the teacher's stops between the legs of a motion, ≤ 0.25 s, and
    /// shorter than the rests at the start and the end of a demonstration, ≥ 0.4 s).
    pub still_seconds: f64,
    /// The hand is at rest while its palm centre stays within this distance of where it was at
    /// the start of the run, metres (the teacher's tremor is ≤ 1.2 mm, tracking noise a few
    /// millimetres; a moving hand covers this in one or two frames).
    pub hand_radius: f64,
    /// A cell of the 1/8-scale grey thumbnail has changed when it differs from the run's
    /// first frame by more than this, grey levels 0–255 (sensor noise averages to < 1 level
    /// over a cell; a hand or an object passing changes cells by tens of levels).
    pub diff_level: f64,
    /// The image is still while at most this many thumbnail cells have changed (a few cells
    /// flicker at the hand's outline with its tremor).
    pub max_changed_cells: usize,
}

impl Default for SettleParams {
    fn default() -> Self {
        SettleParams {
            still_seconds: 0.3,
            hand_radius: 0.006,
            diff_level: 10.0,
            max_changed_cells: 4,
        }
    }
}

impl SettleParams {
    /// The still run's length in frames at `fps` frames per second (at least 2).
    pub fn still_frames(&self, fps: f64) -> usize {
        ((self.still_seconds * fps).round() as usize).max(2)
    }
}

/// Where the hand was when the scene settled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum HandState {
    /// No hand in any frame of the still run.
    OutOfView,
    /// The hand rests: its palm centre at the run's last frame, metres and radians, table frame.
    AtRest {
        /// Palm centre x, metres.
        x: f64,
        /// Palm centre y, metres.
        y: f64,
        /// Direction palm → fingers, radians.
        theta: f64,
    },
}

/// A settled scene: the frame to read the objects from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settled {
    /// The frame (stream index, 0-based) at which the run became long enough.
    pub frame: usize,
    /// The frame where the still run began.
    pub since: usize,
    /// The hand.
    pub hand: HandState,
}

/// The settle detector: feed it every frame with [`SettleDetector::push`].
#[derive(Debug, Clone)]
pub struct SettleDetector {
    params: SettleParams,
    still_frames: usize,
    /// First frame of the current run, and the hand there (None: unseen).
    start: Option<(usize, Option<[f64; 3]>)>,
    last_hand: Option<[f64; 3]>,
    len: usize,
    reported: bool,
}

impl SettleDetector {
    /// A detector for a stream of `fps` frames per second.
    pub fn new(params: SettleParams, fps: f64) -> SettleDetector {
        SettleDetector {
            params,
            still_frames: params.still_frames(fps),
            start: None,
            last_hand: None,
            len: 0,
            reported: false,
        }
    }

    /// The run length that counts as settled, frames.
    pub fn still_frames(&self) -> usize {
        self.still_frames
    }

    /// Frame `frame` with the hand at `hand` (`[x, y, θ]`, metres and radians; `None` when not
    /// seen) and `image_still` (no change against the run's first frame). Returns the settled
    /// scene the first time the current run reaches its length.
    pub fn push(
        &mut self,
        frame: usize,
        hand: Option<[f64; 3]>,
        image_still: bool,
    ) -> Option<Settled> {
        let continues = image_still
            && match self.start {
                None => false,
                Some((_, None)) => hand.is_none(),
                Some((_, Some(h0))) => hand
                    .is_some_and(|h| (h[0] - h0[0]).hypot(h[1] - h0[1]) <= self.params.hand_radius),
            };
        if continues {
            self.len += 1;
        } else {
            self.start = Some((frame, hand));
            self.len = 1;
            self.reported = false;
        }
        self.last_hand = hand;
        if !self.reported && self.len >= self.still_frames {
            self.reported = true;
            return Some(self.settled(frame));
        }
        None
    }

    /// Whether the image comparison must restart from this frame: true when the last
    /// [`push`](Self::push) began a new run.
    pub fn run_started(&self) -> bool {
        self.len == 1
    }

    /// At the end of the stream: the current run as a settled scene if it was not reported
    /// yet and lasted at least `min_frames` (the last frames of a video are the final scene
    /// even when the video stops short of a full still run).
    pub fn finish(&mut self, frame: usize, min_frames: usize) -> Option<Settled> {
        if self.reported || self.start.is_none() || self.len < min_frames.max(1) {
            return None;
        }
        self.reported = true;
        Some(self.settled(frame))
    }

    fn settled(&self, frame: usize) -> Settled {
        let since = self.start.map_or(frame, |s| s.0);
        let hand = match self.last_hand {
            None => HandState::OutOfView,
            Some(h) => HandState::AtRest { x: h[0], y: h[1], theta: h[2] },
        };
        Settled { frame, since, hand }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn det() -> SettleDetector {
        SettleDetector::new(SettleParams::default(), 30.0)
    }

    #[test]
    fn a_resting_hand_settles_once_after_the_still_time() {
        let mut d = det();
        assert_eq!(d.still_frames(), 9);
        let mut got = Vec::new();
        for f in 0..40 {
            // Tremor of 1 mm around (0.5, 0.6).
            let h = [0.5 + 0.001 * (f as f64).sin(), 0.6, 0.3];
            if let Some(s) = d.push(f, Some(h), true) {
                got.push(s);
            }
        }
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].frame, 8);
        assert_eq!(got[0].since, 0);
        assert!(matches!(got[0].hand, HandState::AtRest { .. }));
    }

    #[test]
    fn a_moving_hand_never_settles_and_a_stop_does() {
        let mut d = det();
        let mut got = Vec::new();
        // 2 cm per frame for 30 frames, then still.
        for f in 0..60usize {
            let x = 0.2 + 0.02 * f.min(30) as f64;
            if let Some(s) = d.push(f, Some([x, 0.5, 0.0]), f > 30) {
                got.push(s);
            }
        }
        assert_eq!(got.len(), 1);
        assert!(got[0].since >= 30, "{got:?}");
    }

    #[test]
    fn a_short_stop_is_not_a_settled_scene() {
        let mut d = det();
        for f in 0..100usize {
            // Moves, stops for 6 frames (0.2 s) every 20 frames.
            let moving = f % 20 >= 6;
            let x = 0.01 * (f - f % 20) as f64 + if moving { 0.01 * (f % 20) as f64 } else { 0.0 };
            assert!(d.push(f, Some([x, 0.5, 0.0]), !moving).is_none(), "frame {f}");
        }
    }

    #[test]
    fn image_change_without_hand_rearms() {
        let mut d = det();
        let mut got = Vec::new();
        for f in 0..50usize {
            // No hand; the image changes at frame 20.
            if let Some(s) = d.push(f, None, f != 20 && f != 0) {
                got.push(s);
            }
        }
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].hand, HandState::OutOfView);
        assert_eq!(got[1].since, 20);
    }

    #[test]
    fn the_hand_appearing_ends_a_run() {
        let mut d = det();
        for f in 0..5 {
            assert!(d.push(f, None, true).is_none());
        }
        assert!(d.push(5, Some([0.5, 0.5, 0.0]), true).is_none());
        assert!(d.run_started());
    }

    #[test]
    fn finish_reports_a_short_final_run_once() {
        let mut d = det();
        for f in 0..4 {
            d.push(f, None, true);
        }
        assert!(d.finish(3, 5).is_none());
        let s = d.finish(3, 2).unwrap();
        assert_eq!((s.since, s.frame), (0, 3));
        assert!(d.finish(3, 2).is_none());
    }
}
