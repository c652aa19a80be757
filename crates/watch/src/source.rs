//! Where the frames come from: a video file (OpenCV `VideoCapture`), or a directory of frames
//! (PNG or JPEG, read in file-name order, polled for new files so that a camera process can
//! drop frames into it while the watcher runs).
//!
//! A frames directory is read in the byte order of the names (zero-pad the numbers:
//! `frame_000123.png`). Names starting with `.` and other extensions are ignored, so a
//! camera writing `.frame_000123.png.tmp` and renaming it into place is never read half
//! written. A file that does not decode is retried on the next polls (it may still be being
//! written), then skipped with a warning; a new file whose name sorts before one already read
//! is skipped with a warning (out of order).

use std::collections::{BTreeSet, VecDeque};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mimesis_media::{ImageMode, MediaError, VideoReader};
use opencv::core::Mat;
use opencv::prelude::*;

use super::WatchError;

/// How often a frames directory is listed while no new frame is there.
pub const POLL_INTERVAL: Duration = Duration::from_millis(50);

/// Decode attempts of a frame file before it is skipped.
pub const DECODE_ATTEMPTS: usize = 4;

/// One frame of the stream.
pub struct Frame {
    /// 0-based index in the stream (frames skipped with a warning get no index).
    pub index: usize,
    /// The image, 8-bit BGR.
    pub image: Mat,
    /// The file name, for a frames directory.
    pub file: Option<String>,
}

/// What the source gives next.
pub enum Next {
    /// A frame.
    Frame(Frame),
    /// A problem worked around (a frame skipped).
    Warning(String),
    /// The video ended; or the directory had no new file with an idle timeout of 0.
    End,
    /// No new file in the directory for the idle timeout, seconds.
    Idle(f64),
}

/// A stream of frames.
pub enum Source {
    /// A video file.
    Video(VideoSource),
    /// A directory of frames.
    Dir(DirSource),
}

/// A video file.
pub struct VideoSource {
    path: PathBuf,
    cap: VideoReader,
    fps: Option<f64>,
    next: usize,
}

/// A directory of frames, polled.
pub struct DirSource {
    dir: PathBuf,
    idle_timeout: f64,
    /// Files listed but not read yet, in name order.
    queue: VecDeque<String>,
    /// The last file read (or skipped); later files must sort after it.
    last: Option<String>,
    /// Failed decode attempts of the queue's head.
    attempts: usize,
    /// When the last frame was read (or the source opened).
    last_frame_at: Instant,
    /// Time spent waiting for new files, seconds.
    pub waited: Duration,
    next: usize,
    /// Every file read or skipped.
    read: BTreeSet<String>,
}

impl Source {
    /// Opens a video file or a frames directory. `idle_timeout` (seconds) applies to
    /// directories: the stream stalls after that long without a new file (0: read what is
    /// there and end).
    pub fn open(path: &Path, idle_timeout: f64) -> Result<Source, WatchError> {
        if path.is_dir() {
            if !(idle_timeout.is_finite() && idle_timeout >= 0.0) {
                return Err(WatchError::Option {
                    option: "--idle-timeout",
                    reason: format!("{idle_timeout} is not a duration in seconds ≥ 0"),
                });
            }
            let mut d = DirSource {
                dir: path.to_path_buf(),
                idle_timeout,
                queue: VecDeque::new(),
                last: None,
                attempts: 0,
                last_frame_at: Instant::now(),
                waited: Duration::ZERO,
                next: 0,
                read: BTreeSet::new(),
            };
            // Files already there sort among themselves: none is out of order.
            d.rescan()?;
            return Ok(Source::Dir(d));
        }
        if !path.is_file() {
            return Err(WatchError::Input {
                path: path.to_path_buf(),
                reason: "no such file or directory".into(),
            });
        }
        // FFmpeg first (it reads the FFV1 demos), then whatever else OpenCV has.
        let cap = match VideoReader::open(path) {
            Ok(cap) => cap,
            Err(e @ MediaError::Load(_)) => return Err(e.into()),
            Err(_) => {
                return Err(WatchError::Input {
                    path: path.to_path_buf(),
                    reason: "cannot open it as a video (corrupt, or a codec OpenCV lacks)".into(),
                })
            }
        };
        let fps = cap.fps();
        let fps = (fps.is_finite() && fps > 0.0).then_some(fps);
        Ok(Source::Video(VideoSource { path: path.to_path_buf(), cap, fps, next: 0 }))
    }

    /// The frame rate the video declares (`None` for directories and videos that do not say).
    pub fn declared_fps(&self) -> Option<f64> {
        match self {
            Source::Video(v) => v.fps,
            Source::Dir(_) => None,
        }
    }

    /// The path watched.
    pub fn path(&self) -> &Path {
        match self {
            Source::Video(v) => &v.path,
            Source::Dir(d) => &d.dir,
        }
    }

    /// Time spent waiting for new files of a frames directory.
    pub fn waited(&self) -> Duration {
        match self {
            Source::Video(_) => Duration::ZERO,
            Source::Dir(d) => d.waited,
        }
    }

    /// The next frame, warning, or the end. Blocks while a directory has no new file, up to
    /// the idle timeout.
    pub fn next_frame(&mut self) -> Result<Next, WatchError> {
        match self {
            Source::Video(v) => v.next_frame(),
            Source::Dir(d) => d.next_frame(),
        }
    }
}

impl VideoSource {
    fn next_frame(&mut self) -> Result<Next, WatchError> {
        let mut m = Mat::default();
        let ok = self.cap.read(&mut m).unwrap_or(false);
        if !ok || m.empty() {
            return Ok(Next::End);
        }
        let index = self.next;
        self.next += 1;
        Ok(Next::Frame(Frame { index, image: m, file: None }))
    }
}

fn is_frame_name(name: &str) -> bool {
    if name.starts_with('.') {
        return false;
    }
    let lower = name.to_ascii_lowercase();
    [".png", ".jpg", ".jpeg"].iter().any(|e| lower.ends_with(e))
}

impl DirSource {
    /// Lists the directory and queues the new frame files that sort after the last one read;
    /// returns a warning for each new file sorting before it (skipped).
    fn rescan(&mut self) -> Result<Vec<String>, WatchError> {
        let rd = std::fs::read_dir(&self.dir).map_err(|e| WatchError::Input {
            path: self.dir.clone(),
            reason: format!("cannot list the directory: {e}"),
        })?;
        let mut names: Vec<String> = rd
            .filter_map(|e| e.ok())
            .filter(|e| e.file_type().map(|t| t.is_file()).unwrap_or(false))
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| is_frame_name(n) && !self.read.contains(n) && !self.queue.contains(n))
            .collect();
        names.sort();
        let mut warnings = Vec::new();
        for n in names {
            let tail = self.queue.back().or(self.last.as_ref());
            match tail {
                Some(l) if n < *l => {
                    warnings.push(format!(
                        "{n}: appeared after {l}, which sorts after it: skipped (frames are read in name order)"
                    ));
                    self.read.insert(n);
                }
                _ => self.queue.push_back(n),
            }
        }
        Ok(warnings)
    }

    fn next_frame(&mut self) -> Result<Next, WatchError> {
        loop {
            if let Some(name) = self.queue.front().cloned() {
                let path = self.dir.join(&name);
                let m = match mimesis_media::read_image(&path, ImageMode::Color) {
                    Ok(m) => m,
                    Err(e @ MediaError::Load(_)) => return Err(e.into()),
                    Err(_) => Mat::default(),
                };
                if m.empty() {
                    self.attempts += 1;
                    if self.attempts < DECODE_ATTEMPTS {
                        self.wait();
                        continue;
                    }
                    self.attempts = 0;
                    self.queue.pop_front();
                    self.mark_read(name.clone());
                    return Ok(Next::Warning(format!(
                        "{}: cannot decode it as an image after {DECODE_ATTEMPTS} attempts: skipped",
                        path.display()
                    )));
                }
                self.attempts = 0;
                self.queue.pop_front();
                self.mark_read(name.clone());
                self.last_frame_at = Instant::now();
                let index = self.next;
                self.next += 1;
                return Ok(Next::Frame(Frame { index, image: m, file: Some(name) }));
            }
            let w = self.rescan()?;
            if let Some(w) = w.into_iter().next() {
                return Ok(Next::Warning(w));
            }
            if !self.queue.is_empty() {
                continue;
            }
            let idle = self.last_frame_at.elapsed().as_secs_f64();
            if self.idle_timeout == 0.0 {
                return Ok(Next::End);
            }
            if idle >= self.idle_timeout {
                return Ok(Next::Idle(idle));
            }
            self.wait();
        }
    }

    fn mark_read(&mut self, name: String) {
        self.read.insert(name.clone());
        self.last = Some(name);
    }

    fn wait(&mut self) {
        std::thread::sleep(POLL_INTERVAL);
        self.waited += POLL_INTERVAL;
    }
}
