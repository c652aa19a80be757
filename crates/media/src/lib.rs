//! # mimesis-media
//!
//! Video and image files through OpenCV's `videoio` and `imgcodecs`, loaded on first use.
//!
//! Debian's OpenCV links its video module against GStreamer and FFmpeg and its image codecs
//! against GDAL: linking them into the `mimesis` binary would load about 240 shared libraries
//! before `main`, in every command — 130–270 ms for a `query` that needs one millisecond.
//! So this crate builds a small C++ shim (`shim/media.cpp`) against those two modules, embeds
//! it in the binary, and `dlopen`s it the first time a video or an image file is read or
//! written. Frames are ordinary [`opencv::core::Mat`]s: the shim and the `opencv` crate share
//! the one `libopencv_core` of the process.
//!
//! Frames read are 8-bit BGR (OpenCV's order); images are read as BGR or unchanged
//! ([`ImageMode`]). [`Frames`] reads a demonstration from a video file or from a ROS 2 bag's
//! camera topic alike.
//!
//! ```no_run
//! use mimesis_media::{VideoReader, VideoWriter};
//! use opencv::core::Mat;
//!
//! let mut video = VideoReader::open("demo.avi".as_ref())?;
//! let [w, h] = video.size();
//! let mut out = VideoWriter::create("copy.avi".as_ref(), *b"MJPG", video.fps(), [w, h])?;
//! let mut frame = Mat::default();
//! while video.read(&mut frame)? {
//!     out.write(&frame)?;
//! }
//! out.finish()?;
//! # Ok::<(), mimesis_media::MediaError>(())
//! ```

pub mod frames;
mod shim;

use std::ffi::{c_char, c_void, CString};
use std::path::{Path, PathBuf};
use std::ptr::NonNull;

use opencv::core::Mat;
use opencv::prelude::*;

pub use frames::{BagFrames, Frames};
pub use mimesis_bag::is_mcap as is_bag;
use shim::{api, ErrBuf};

/// What went wrong with a video or an image file.
#[derive(Debug, thiserror::Error)]
pub enum MediaError {
    /// The embedded shim could not be loaded (OpenCV's videoio or imgcodecs missing).
    #[error("cannot load OpenCV's video and image-file modules: {0} (install libopencv-dev: `make deps`)")]
    Load(String),
    /// A path that cannot be handed to OpenCV.
    #[error("{}: the path is not valid UTF-8 or contains a NUL byte", path.display())]
    BadPath {
        /// The path.
        path: PathBuf,
    },
    /// A video or image file could not be opened or read.
    #[error("{}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A video or image file could not be written.
    #[error("cannot write {}: {message}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A ROS 2 bag could not be read (not MCAP, truncated, no such topic, wrong type, …).
    #[error(transparent)]
    Bag(#[from] mimesis_bag::BagError),
    /// An image message of a bag's camera topic is not a frame mimesis can read.
    #[error("{}: image {index} of {topic}: {message}", path.display())]
    BagFrame {
        /// The bag.
        path: PathBuf,
        /// The camera topic.
        topic: String,
        /// The message's index on the topic, from 0.
        index: u64,
        /// What is wrong with it.
        message: String,
    },
    /// Encoding or decoding an image in memory failed.
    #[error("{context}: {message}")]
    Codec {
        /// What was being done.
        context: &'static str,
        /// Why.
        message: String,
    },
}

fn c_path(path: &Path) -> Result<CString, MediaError> {
    path.to_str()
        .and_then(|s| CString::new(s).ok())
        .ok_or_else(|| MediaError::BadPath { path: path.to_path_buf() })
}

/// A video file being read frame by frame.
#[derive(Debug)]
pub struct VideoReader {
    cap: NonNull<c_void>,
    path: PathBuf,
    fps: f64,
    frame_count: f64,
    size: [u32; 2],
}

// The capture is used by one thread at a time (`&mut self`); OpenCV's VideoCapture may move
// between threads.
unsafe impl Send for VideoReader {}

impl VideoReader {
    /// Opens `path` with FFmpeg, or any other backend OpenCV has when FFmpeg cannot.
    pub fn open(path: &Path) -> Result<VideoReader, MediaError> {
        let api = api()?;
        let cpath = c_path(path)?;
        let mut err = ErrBuf::new();
        let raw = unsafe { (api.capture_open)(cpath.as_ptr(), err.ptr()) };
        let cap = NonNull::new(raw)
            .ok_or_else(|| MediaError::Read { path: path.to_path_buf(), message: err.message() })?;
        let (mut fps, mut count, mut w, mut h) = (0.0, 0.0, 0.0, 0.0);
        let mut reader =
            VideoReader { cap, path: path.to_path_buf(), fps: 0.0, frame_count: 0.0, size: [0, 0] };
        let rc = unsafe {
            (api.capture_props)(cap.as_ptr(), &mut fps, &mut count, &mut w, &mut h, err.ptr())
        };
        if rc != 0 {
            return Err(MediaError::Read { path: path.to_path_buf(), message: err.message() });
        }
        reader.fps = fps;
        reader.frame_count = count;
        reader.size = [w.max(0.0) as u32, h.max(0.0) as u32];
        Ok(reader)
    }

    /// The frame rate the container states, frames per second (0 or NaN when it states none).
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The frame count the container states; `None` when it states none. Containers can be
    /// wrong: read until [`VideoReader::read`] returns `false`.
    pub fn frame_count(&self) -> Option<u64> {
        (self.frame_count.is_finite() && self.frame_count >= 1.0).then_some(self.frame_count as u64)
    }

    /// Frame size `[width, height]` in pixels.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// The file being read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Reads the next frame into `frame` (8-bit BGR): `true` a frame, `false` the end.
    pub fn read(&mut self, frame: &mut Mat) -> Result<bool, MediaError> {
        let api = api()?;
        let mut err = ErrBuf::new();
        match unsafe { (api.capture_read)(self.cap.as_ptr(), frame.as_raw_mut_Mat(), err.ptr()) } {
            1 => Ok(true),
            0 => Ok(false),
            _ => Err(MediaError::Read { path: self.path.clone(), message: err.message() }),
        }
    }
}

impl Drop for VideoReader {
    fn drop(&mut self) {
        if let Ok(api) = api() {
            unsafe { (api.capture_close)(self.cap.as_ptr()) }
        }
    }
}

/// A video file being written frame by frame through FFmpeg.
#[derive(Debug)]
pub struct VideoWriter {
    writer: Option<NonNull<c_void>>,
    path: PathBuf,
}

unsafe impl Send for VideoWriter {}

impl VideoWriter {
    /// Creates `path` for colour frames of `size` `[width, height]` pixels at `fps` frames
    /// per second, in the codec `fourcc` (e.g. `*b"avc1"` for H.264 — FFmpeg's libx264 at
    /// CRF 23, YUV 4:2:0 —, `*b"MJPG"`, `*b"FFV1"`, `*b"RGBA"` for raw), with the codec's
    /// default quality.
    pub fn create(
        path: &Path,
        fourcc: [u8; 4],
        fps: f64,
        size: [u32; 2],
    ) -> Result<VideoWriter, MediaError> {
        Self::create_with_quality(path, fourcc, fps, size, None)
    }

    /// [`VideoWriter::create`] with a JPEG `quality` (0–100) for `MJPG`; other codecs
    /// ignore it.
    pub fn create_with_quality(
        path: &Path,
        fourcc: [u8; 4],
        fps: f64,
        size: [u32; 2],
        quality: Option<u8>,
    ) -> Result<VideoWriter, MediaError> {
        let api = api()?;
        let cpath = c_path(path)?;
        let code: Vec<c_char> = fourcc.iter().map(|&b| b as c_char).collect();
        let mut err = ErrBuf::new();
        let raw = unsafe {
            (api.writer_open)(
                cpath.as_ptr(),
                code.as_ptr(),
                fps,
                size[0] as i32,
                size[1] as i32,
                1,
                quality.map_or(-1, |q| i32::from(q.min(100))),
                err.ptr(),
            )
        };
        let writer = NonNull::new(raw).ok_or_else(|| MediaError::Write {
            path: path.to_path_buf(),
            message: format!("{} ({})", err.message(), String::from_utf8_lossy(&fourcc)),
        })?;
        Ok(VideoWriter { writer: Some(writer), path: path.to_path_buf() })
    }

    /// Appends one frame (8-bit BGR, or BGRA for raw RGBA files, of the size given).
    pub fn write(&mut self, frame: &Mat) -> Result<(), MediaError> {
        let api = api()?;
        let w = self.writer.ok_or_else(|| MediaError::Write {
            path: self.path.clone(),
            message: "the writer is closed".into(),
        })?;
        let mut err = ErrBuf::new();
        if unsafe { (api.writer_write)(w.as_ptr(), frame.as_raw_Mat(), err.ptr()) } != 0 {
            return Err(MediaError::Write { path: self.path.clone(), message: err.message() });
        }
        Ok(())
    }

    /// Flushes and closes the file.
    pub fn finish(mut self) -> Result<(), MediaError> {
        self.close()
    }

    fn close(&mut self) -> Result<(), MediaError> {
        let Some(w) = self.writer.take() else { return Ok(()) };
        let api = api()?;
        let mut err = ErrBuf::new();
        if unsafe { (api.writer_close)(w.as_ptr(), err.ptr()) } != 0 {
            return Err(MediaError::Write { path: self.path.clone(), message: err.message() });
        }
        Ok(())
    }
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// How an image file is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageMode {
    /// 8-bit BGR, whatever the file holds (grey and alpha converted).
    Color,
    /// As stored: grey stays one channel, alpha stays, 16 bits stay 16 bits.
    Unchanged,
}

impl ImageMode {
    fn flags(self) -> i32 {
        match self {
            ImageMode::Color => 1,
            ImageMode::Unchanged => -1,
        }
    }
}

/// Reads an image file (PNG, JPEG, BMP, TIFF, … — whatever OpenCV's imgcodecs reads).
pub fn read_image(path: &Path, mode: ImageMode) -> Result<Mat, MediaError> {
    let api = api()?;
    let cpath = c_path(path)?;
    let mut err = ErrBuf::new();
    let mut m = Mat::default();
    match unsafe { (api.imread)(cpath.as_ptr(), mode.flags(), m.as_raw_mut_Mat(), err.ptr()) } {
        1 => Ok(m),
        0 => Err(MediaError::Read {
            path: path.to_path_buf(),
            message: if path.exists() {
                "not an image OpenCV can read".into()
            } else {
                "no such file".into()
            },
        }),
        _ => Err(MediaError::Read { path: path.to_path_buf(), message: err.message() }),
    }
}

/// Writes `image` in the format `path`'s extension names (`.png`, `.jpg`, …).
pub fn write_image(path: &Path, image: &Mat) -> Result<(), MediaError> {
    let api = api()?;
    let cpath = c_path(path)?;
    let mut err = ErrBuf::new();
    match unsafe { (api.imwrite)(cpath.as_ptr(), image.as_raw_Mat(), err.ptr()) } {
        1 => Ok(()),
        0 => Err(MediaError::Write {
            path: path.to_path_buf(),
            message: "OpenCV refused the image or the extension".into(),
        }),
        _ => Err(MediaError::Write { path: path.to_path_buf(), message: err.message() }),
    }
}

/// Encodes `image` as JPEG at `quality` (0–100).
pub fn encode_jpeg(image: &Mat, quality: i32) -> Result<Vec<u8>, MediaError> {
    let api = api()?;
    const IMWRITE_JPEG_QUALITY: i32 = 1;
    let params = [IMWRITE_JPEG_QUALITY, quality];
    let mut err = ErrBuf::new();
    let mut out: *mut u8 = std::ptr::null_mut();
    let mut len = 0usize;
    let rc = unsafe {
        (api.imencode)(
            c".jpg".as_ptr(),
            image.as_raw_Mat(),
            params.as_ptr(),
            params.len() as i32,
            &mut out,
            &mut len,
            err.ptr(),
        )
    };
    match rc {
        1 => {
            let bytes = unsafe { std::slice::from_raw_parts(out, len) }.to_vec();
            unsafe { (api.free)(out) };
            Ok(bytes)
        }
        0 => Err(MediaError::Codec { context: "JPEG encoding", message: "refused".into() }),
        _ => Err(MediaError::Codec { context: "JPEG encoding", message: err.message() }),
    }
}

/// Decodes an encoded image (JPEG, PNG, …) held in memory.
pub fn decode_image(bytes: &[u8], mode: ImageMode) -> Result<Mat, MediaError> {
    let api = api()?;
    let mut err = ErrBuf::new();
    let mut m = Mat::default();
    let rc = unsafe {
        (api.imdecode)(bytes.as_ptr(), bytes.len(), mode.flags(), m.as_raw_mut_Mat(), err.ptr())
    };
    match rc {
        1 => Ok(m),
        0 => Err(MediaError::Codec { context: "image decoding", message: "not an image".into() }),
        _ => Err(MediaError::Codec { context: "image decoding", message: err.message() }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use opencv::core::{Scalar, CV_8UC3};

    fn frame(level: f64) -> Mat {
        Mat::new_rows_cols_with_default(
            48,
            64,
            CV_8UC3,
            Scalar::new(level, 128.0, 255.0 - level, 0.0),
        )
        .unwrap()
    }

    fn same(a: &Mat, b: &Mat) -> bool {
        a.data_bytes().unwrap() == b.data_bytes().unwrap()
    }

    #[test]
    fn a_lossless_video_reads_back_frame_for_frame() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("v.avi");
        let frames: Vec<Mat> = (0..5).map(|i| frame(40.0 * i as f64)).collect();
        let mut w = VideoWriter::create(&path, *b"FFV1", 25.0, [64, 48]).unwrap();
        for f in &frames {
            w.write(f).unwrap();
        }
        w.finish().unwrap();
        let mut r = VideoReader::open(&path).unwrap();
        assert_eq!(r.size(), [64, 48]);
        assert_eq!(r.fps().round(), 25.0);
        assert_eq!(r.frame_count(), Some(5));
        let mut m = Mat::default();
        let mut n = 0;
        while r.read(&mut m).unwrap() {
            assert!(same(&m, &frames[n]), "frame {n} changed");
            n += 1;
        }
        assert_eq!(n, 5);
    }

    /// The largest per-channel difference between two frames.
    fn max_diff(a: &Mat, b: &Mat) -> u8 {
        let (a, b) = (a.data_bytes().unwrap(), b.data_bytes().unwrap());
        a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
    }

    #[test]
    fn camera_codecs_write_what_ffmpeg_reads_back_close_to_the_frames() {
        // H.264 in MP4 and in AVI (phones, dash-cams), and MJPG at a JPEG quality (webcams).
        let dir = tempfile::tempdir().unwrap();
        let frames: Vec<Mat> = (0..8).map(|i| frame(20.0 * i as f64)).collect();
        for (name, cc, q) in
            [("v.mp4", *b"avc1", None), ("v.avi", *b"H264", None), ("m.avi", *b"MJPG", Some(90))]
        {
            let path = dir.path().join(name);
            let mut w = VideoWriter::create_with_quality(&path, cc, 30.0, [64, 48], q).unwrap();
            for f in &frames {
                w.write(f).unwrap();
            }
            w.finish().unwrap();
            let mut r = VideoReader::open(&path).unwrap();
            assert_eq!(r.size(), [64, 48], "{name}");
            let mut m = Mat::default();
            let mut n = 0;
            while r.read(&mut m).unwrap() {
                // Flat colours survive lossy coding within a few levels.
                assert!(max_diff(&m, &frames[n]) <= 12, "{name} frame {n}");
                n += 1;
            }
            assert_eq!(n, frames.len(), "{name}");
        }
    }

    #[test]
    fn images_round_trip_through_png_and_jpeg_in_memory() {
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("f.png");
        let f = frame(90.0);
        write_image(&png, &f).unwrap();
        assert!(same(&read_image(&png, ImageMode::Color).unwrap(), &f));
        let jpeg = encode_jpeg(&f, 90).unwrap();
        assert!(jpeg.starts_with(&[0xFF, 0xD8]), "a JPEG starts with SOI");
        let back = decode_image(&jpeg, ImageMode::Color).unwrap();
        assert_eq!((back.cols(), back.rows()), (64, 48));
    }

    #[test]
    fn bad_files_are_errors_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let junk = dir.path().join("junk.avi");
        std::fs::write(&junk, b"RIFF not really a video").unwrap();
        let e = VideoReader::open(&junk).unwrap_err();
        assert!(matches!(e, MediaError::Read { ref path, .. } if path == &junk), "{e}");
        let missing = dir.path().join("missing.png");
        let e = read_image(&missing, ImageMode::Color).unwrap_err();
        assert!(e.to_string().contains("missing.png") && e.to_string().contains("no such file"));
        let e = read_image(&junk, ImageMode::Color).unwrap_err();
        assert!(e.to_string().contains("not an image"), "{e}");
        assert!(matches!(decode_image(b"nope", ImageMode::Color), Err(MediaError::Codec { .. })));
        let e =
            VideoWriter::create(&dir.path().join("no/such/dir/v.avi"), *b"FFV1", 30.0, [64, 48]);
        assert!(matches!(e, Err(MediaError::Write { .. })));
        let nul = Path::new("a\0b.png");
        assert!(matches!(read_image(nul, ImageMode::Color), Err(MediaError::BadPath { .. })));
    }

    #[test]
    fn a_reader_moves_to_another_thread() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("v.avi");
        let mut w = VideoWriter::create(&path, *b"MJPG", 30.0, [64, 48]).unwrap();
        w.write(&frame(10.0)).unwrap();
        w.finish().unwrap();
        let mut r = VideoReader::open(&path).unwrap();
        let n = std::thread::spawn(move || {
            let mut m = Mat::default();
            let mut n = 0;
            while r.read(&mut m).unwrap() {
                n += 1;
            }
            n
        })
        .join()
        .unwrap();
        assert_eq!(n, 1);
    }
}
