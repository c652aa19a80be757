//! Frames of a demonstration from either source a camera leaves: a video file, or a ROS 2 bag
//! holding the camera's topic (`sensor_msgs/msg/Image` in `bgr8`, `rgb8`, `mono8`, `bgra8`
//! or `rgba8`, or `sensor_msgs/msg/CompressedImage` in JPEG or PNG), read as 8-bit BGR
//! frames either way.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use mimesis_bag::msgs::{CompressedImage, Image};
use mimesis_bag::{Bag, ImageMessage, Messages};
use opencv::core::{Mat, Scalar, CV_8UC3};
use opencv::prelude::*;

use crate::{decode_image, ImageMode, MediaError, VideoReader};

/// Image messages read ahead to find a bag's frame rate.
const LOOKAHEAD: usize = 8;

/// The frames of a bag's camera topic, in file order.
#[derive(Debug)]
pub struct BagFrames {
    path: PathBuf,
    topic: String,
    messages: Messages<ImageMessage>,
    ahead: VecDeque<ImageMessage>,
    index: u64,
    count: u64,
    fps: f64,
    size: [u32; 2],
}

impl BagFrames {
    /// Opens the camera topic `topic` of the bag `path` (by default `/camera/image_raw`, or
    /// the bag's only image topic), and reads its first messages for the frame size and rate.
    pub fn open(path: &Path, topic: Option<&str>) -> Result<BagFrames, MediaError> {
        let bag = Bag::open(path)?;
        let info = match topic {
            Some(t) => bag.topic(t)?.clone(),
            None => bag.default_image_topic()?.clone(),
        };
        let mut messages = bag.images(&info.name)?;
        let mut ahead = VecDeque::new();
        let mut stamps = Vec::new();
        for m in messages.by_ref().take(LOOKAHEAD) {
            let (log_time, msg) = m?;
            let stamp = msg.header().stamp.as_nanos();
            stamps.push(if stamp > 0 { stamp } else { log_time });
            ahead.push_back(msg);
        }
        let mut frames = BagFrames {
            path: path.to_path_buf(),
            topic: info.name.clone(),
            messages,
            ahead,
            index: 0,
            count: info.messages,
            fps: frame_rate(&stamps),
            size: [0, 0],
        };
        if let Some(first) = frames.ahead.front() {
            let m = frames.convert(first, 0)?;
            frames.size = [m.cols() as u32, m.rows() as u32];
        }
        Ok(frames)
    }

    /// The topic read.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    fn bad(&self, index: u64, message: String) -> MediaError {
        MediaError::BagFrame { path: self.path.clone(), topic: self.topic.clone(), index, message }
    }

    fn convert(&self, msg: &ImageMessage, index: u64) -> Result<Mat, MediaError> {
        match msg {
            ImageMessage::Raw(im) => raw_to_bgr(im).map_err(|m| self.bad(index, m)),
            ImageMessage::Compressed(c) => compressed_to_bgr(c).map_err(|m| self.bad(index, m)),
        }
    }

    /// Reads the next frame into `frame` (8-bit BGR): `true` a frame, `false` the end.
    pub fn read(&mut self, frame: &mut Mat) -> Result<bool, MediaError> {
        let msg = match self.ahead.pop_front() {
            Some(m) => m,
            None => match self.messages.next() {
                Some(m) => m?.1,
                None => return Ok(false),
            },
        };
        let m = self.convert(&msg, self.index)?;
        let size = [m.cols() as u32, m.rows() as u32];
        if size != self.size {
            return Err(self.bad(
                self.index,
                format!(
                    "{}×{} pixels, but the first frame is {}×{}",
                    size[0], size[1], self.size[0], self.size[1]
                ),
            ));
        }
        self.index += 1;
        *frame = m;
        Ok(true)
    }
}

/// Frames per second from message stamps (nanoseconds): the median interval, 0 when there
/// are fewer than two stamps or they do not increase.
fn frame_rate(stamps: &[u64]) -> f64 {
    let mut dt: Vec<u64> =
        stamps.windows(2).filter_map(|w| w[1].checked_sub(w[0])).filter(|&d| d > 0).collect();
    if dt.is_empty() {
        return 0.0;
    }
    dt.sort_unstable();
    1e9 / dt[dt.len() / 2] as f64
}

/// An uncompressed image as 8-bit BGR.
fn raw_to_bgr(im: &Image) -> Result<Mat, String> {
    let channels: usize = match im.encoding.as_str() {
        "bgr8" | "rgb8" => 3,
        "mono8" | "8UC1" => 1,
        "bgra8" | "rgba8" => 4,
        other => {
            return Err(format!(
                "encoding {other:?} is not one mimesis reads (bgr8, rgb8, mono8, bgra8, rgba8)"
            ))
        }
    };
    let (w, h, step) = (im.width as usize, im.height as usize, im.step as usize);
    if w == 0 || h == 0 {
        return Err(format!("an empty image ({w}×{h})"));
    }
    if step < w * channels || im.data.len() < step * h {
        return Err(format!(
            "{w}×{h} {} needs a step of at least {} bytes and {} bytes of data; it has step {step} and {} bytes",
            im.encoding,
            w * channels,
            step.max(w * channels) * h,
            im.data.len()
        ));
    }
    let mut m = Mat::new_rows_cols_with_default(h as i32, w as i32, CV_8UC3, Scalar::all(0.0))
        .map_err(|e| e.to_string())?;
    let out = m.data_bytes_mut().map_err(|e| e.to_string())?;
    let (r, b) = if im.encoding.starts_with("rgb") { (0, 2) } else { (2, 0) };
    for y in 0..h {
        let row = &im.data[y * step..y * step + w * channels];
        let dst = &mut out[y * w * 3..(y + 1) * w * 3];
        match channels {
            1 => {
                for (d, &g) in dst.chunks_exact_mut(3).zip(row) {
                    d.fill(g);
                }
            }
            3 if b == 0 => dst.copy_from_slice(row),
            _ => {
                for (d, s) in dst.chunks_exact_mut(3).zip(row.chunks_exact(channels)) {
                    d[0] = s[b];
                    d[1] = s[1];
                    d[2] = s[r];
                }
            }
        }
    }
    Ok(m)
}

/// A JPEG or PNG image as 8-bit BGR.
fn compressed_to_bgr(c: &CompressedImage) -> Result<Mat, String> {
    let f = c.format.to_ascii_lowercase();
    if !(f.is_empty() || f.contains("jpeg") || f.contains("jpg") || f.contains("png")) {
        return Err(format!("format {:?} is not JPEG or PNG", c.format));
    }
    decode_image(&c.data, ImageMode::Color).map_err(|e| format!("{:?} data: {e}", c.format))
}

/// A demonstration's frames: a video file or a bag's camera topic.
#[derive(Debug)]
pub enum Frames {
    /// A video file.
    Video(VideoReader),
    /// A ROS 2 bag.
    Bag(Box<BagFrames>),
}

impl Frames {
    /// Opens `path`: a ROS 2 bag (an MCAP file, recognised by its first bytes) at camera
    /// topic `topic` (default: [`BagFrames::open`]'s), or else a video file (where a topic is
    /// an error: only bags have topics).
    pub fn open(path: &Path, topic: Option<&str>) -> Result<Frames, MediaError> {
        if mimesis_bag::is_mcap(path) {
            return Ok(Frames::Bag(Box::new(BagFrames::open(path, topic)?)));
        }
        if let Some(t) = topic {
            return Err(MediaError::Read {
                path: path.to_path_buf(),
                message: format!("topic {t} given, but the file is not a ROS 2 bag (MCAP)"),
            });
        }
        VideoReader::open(path).map(Frames::Video)
    }

    /// Frames per second: the container's, or a bag's from its message stamps (0 when
    /// unknown).
    pub fn fps(&self) -> f64 {
        match self {
            Frames::Video(v) => v.fps(),
            Frames::Bag(b) => b.fps,
        }
    }

    /// The frame count the container states (a bag's message count on the topic).
    pub fn frame_count(&self) -> Option<u64> {
        match self {
            Frames::Video(v) => v.frame_count(),
            Frames::Bag(b) => (b.count > 0).then_some(b.count),
        }
    }

    /// Frame size `[width, height]`, pixels.
    pub fn size(&self) -> [u32; 2] {
        match self {
            Frames::Video(v) => v.size(),
            Frames::Bag(b) => b.size,
        }
    }

    /// Reads the next frame into `frame` (8-bit BGR): `true` a frame, `false` the end.
    pub fn read(&mut self, frame: &mut Mat) -> Result<bool, MediaError> {
        match self {
            Frames::Video(v) => v.read(frame),
            Frames::Bag(b) => b.read(frame),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_bag::msgs::{Header, Time};
    use mimesis_bag::{BagWriter, Qos};

    fn image(encoding: &str, channels: usize, k: u8) -> Image {
        let (w, h) = (4u32, 2u32);
        let step = w * channels as u32 + 2;
        let mut data = vec![0u8; (step * h) as usize];
        for y in 0..h as usize {
            for x in 0..w as usize {
                for c in 0..channels {
                    data[y * step as usize + x * channels + c] = (10 * c + x + 40 * y) as u8 + k;
                }
            }
        }
        Image {
            header: Header {
                stamp: Time::from_nanos(1_000 + k as u64 * 33_333_333),
                frame_id: "cam".into(),
            },
            height: h,
            width: w,
            encoding: encoding.into(),
            is_bigendian: 0,
            step,
            data,
        }
    }

    #[test]
    fn raw_encodings_become_bgr() {
        let px = |m: &Mat, x: usize, y: usize| {
            let d = m.data_bytes().unwrap();
            let i = (y * 4 + x) * 3;
            [d[i], d[i + 1], d[i + 2]]
        };
        let bgr = raw_to_bgr(&image("bgr8", 3, 0)).unwrap();
        assert_eq!(px(&bgr, 1, 1), [41, 51, 61]);
        let rgb = raw_to_bgr(&image("rgb8", 3, 0)).unwrap();
        assert_eq!(px(&rgb, 1, 1), [61, 51, 41]);
        let rgba = raw_to_bgr(&image("rgba8", 4, 0)).unwrap();
        assert_eq!(px(&rgba, 2, 0), [22, 12, 2]);
        let mono = raw_to_bgr(&image("mono8", 1, 0)).unwrap();
        assert_eq!(px(&mono, 3, 1), [43, 43, 43]);
        let e = raw_to_bgr(&image("bayer_rggb8", 1, 0)).unwrap_err();
        assert!(e.contains("bayer_rggb8"), "{e}");
        let mut short = image("bgr8", 3, 0);
        short.data.truncate(10);
        assert!(raw_to_bgr(&short).unwrap_err().contains("10 bytes"));
    }

    #[test]
    fn a_bag_reads_frame_for_frame_at_its_stamps_rate() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("demo.mcap");
        let mut w = BagWriter::create(&path).unwrap();
        let t = w.add_topic::<Image>("/cam/image", Qos::default()).unwrap();
        let c = w.add_topic::<CompressedImage>("/cam/image/compressed", Qos::default()).unwrap();
        let frames: Vec<Image> = (0..12).map(|k| image("rgb8", 3, k)).collect();
        for (k, f) in frames.iter().enumerate() {
            w.write(&t, k as u64, f).unwrap();
            let bgr = raw_to_bgr(f).unwrap();
            let png = {
                let p = dir.path().join("f.png");
                crate::write_image(&p, &bgr).unwrap();
                std::fs::read(&p).unwrap()
            };
            let msg = CompressedImage {
                header: f.header.clone(),
                format: "rgb8; png compressed bgr8".into(),
                data: png,
            };
            w.write(&c, k as u64, &msg).unwrap();
        }
        w.finish().unwrap();
        // Two image topics, none named /camera/image_raw: one must be named.
        let e = Frames::open(&path, None).unwrap_err();
        assert!(e.to_string().contains("name one with --topic"), "{e}");
        for topic in ["/cam/image", "/cam/image/compressed"] {
            let mut f = Frames::open(&path, Some(topic)).unwrap();
            assert_eq!(f.size(), [4, 2]);
            assert_eq!(f.frame_count(), Some(12));
            assert!((f.fps() - 30.0).abs() < 0.01, "{}", f.fps());
            let mut m = Mat::default();
            let mut n = 0;
            while f.read(&mut m).unwrap() {
                let want = raw_to_bgr(&frames[n]).unwrap();
                assert_eq!(
                    m.data_bytes().unwrap(),
                    want.data_bytes().unwrap(),
                    "{topic} frame {n}"
                );
                n += 1;
            }
            assert_eq!(n, 12);
        }
        let e = Frames::open(&path, Some("/nope")).unwrap_err();
        assert!(e.to_string().contains("/cam/image (sensor_msgs/msg/Image)"), "{e}");
    }
}
