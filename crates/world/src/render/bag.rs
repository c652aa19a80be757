//! A demonstration as a ROS 2 bag (`mimesis world demo --bag`): the camera's frames on
//! `/camera/image_raw` as `sensor_msgs/msg/Image` (`bgr8`, lossless), or on
//! `/camera/image_raw/compressed` as `sensor_msgs/msg/CompressedImage` (JPEG, as
//! image_transport's `compressed` plugin records a camera), stamped in simulated time from
//! zero at 30 fps — so the same seed gives the same bag. Read back and checked as the video is.

use std::path::Path;

use mimesis_bag::msgs::{CompressedImage, Header, Image, Time};
use mimesis_bag::{Bag, BagWriter, Qos, Topic};
use mimesis_media::Frames;
use opencv::core::Mat;
use opencv::prelude::*;

use super::cv;
use super::files::{max_abs_diff, render_demo_frames, DemoFiles, LOSSY_MIN_PSNR};
use crate::demo::Demo;
use crate::sim::bag::CAMERA_FRAME;
use crate::{BagImages, WorldError, FPS};

/// JPEG quality of compressed frames (a webcam's, as the MJPG demo videos).
pub const JPEG_QUALITY: i32 = 90;

/// The camera topic, of the one type the frames are stored as.
enum Camera {
    Raw(Topic<Image>),
    Jpeg(Topic<CompressedImage>),
}

fn bag_err(e: mimesis_bag::BagError) -> WorldError {
    WorldError::Media(e.into())
}

/// Writes a demonstration to `dir` as `demo.mcap` (frames as `images` says) with
/// `calibration.json`, `scene.json` and `truth.json`; reads the bag back: the frame count on
/// its topic and the first frame (equal for raw images, within [`LOSSY_MIN_PSNR`] for JPEG).
pub fn write_demo_bag(
    demo: &Demo,
    dir: &Path,
    progress: bool,
    images: BagImages,
) -> Result<DemoFiles, WorldError> {
    let [calibration, scene, truth] = demo.write_json_files(dir)?;
    let path = dir.join("demo.mcap");
    let mut w = BagWriter::create(&path).map_err(bag_err)?;
    let topic = images.topic();
    let topic_of = match images {
        BagImages::Raw => Camera::Raw(w.add_topic(topic, Qos::default()).map_err(bag_err)?),
        BagImages::Jpeg => Camera::Jpeg(w.add_topic(topic, Qos::default()).map_err(bag_err)?),
    };
    let mut first = Mat::default();
    render_demo_frames(demo, progress, &mut |k, frame| {
        let t = k as u64 * 1_000_000_000 / FPS as u64;
        let header = Header { stamp: Time::from_nanos(t), frame_id: CAMERA_FRAME.into() };
        match &topic_of {
            Camera::Raw(raw) => {
                let msg = Image {
                    header,
                    height: frame.rows() as u32,
                    width: frame.cols() as u32,
                    encoding: "bgr8".into(),
                    is_bigendian: 0,
                    step: frame.cols() as u32 * 3,
                    data: frame.data_bytes().map_err(cv("a frame's bytes"))?.to_vec(),
                };
                w.write(raw, t, &msg).map_err(bag_err)?;
            }
            Camera::Jpeg(jpeg) => {
                let data = mimesis_media::encode_jpeg(&frame, JPEG_QUALITY)?;
                let msg =
                    CompressedImage { header, format: "bgr8; jpeg compressed bgr8".into(), data };
                w.write(jpeg, t, &msg).map_err(bag_err)?;
            }
        }
        if k == 0 {
            first = frame;
        }
        Ok(())
    })?;
    w.finish().map_err(bag_err)?;
    check_bag(&path, topic, &first, demo.frames(), images)?;
    Ok(DemoFiles { video: path, calibration, scene, truth })
}

/// Reads a demonstration bag back: `frames` messages on `topic`, the first frame as written.
fn check_bag(
    path: &Path,
    topic: &str,
    first: &Mat,
    frames: usize,
    images: BagImages,
) -> Result<(), WorldError> {
    let bad = |m: String| WorldError::Vision {
        context: format!("reading back {}", path.display()),
        message: m,
    };
    let n = Bag::open(path).map_err(bag_err)?.topic(topic).map_err(bag_err)?.messages;
    if n as usize != frames {
        return Err(bad(format!("{n} frames on {topic}, {frames} written")));
    }
    let mut f = Frames::open(path, Some(topic))?;
    let mut m = Mat::default();
    if !f.read(&mut m)? {
        return Err(bad("no frame can be read".into()));
    }
    match images {
        BagImages::Raw => {
            let diff = max_abs_diff(&m, first)?;
            if diff != 0.0 {
                return Err(bad(format!(
                    "first frame differs by up to {diff} after the round trip"
                )));
            }
        }
        BagImages::Jpeg => {
            let psnr = opencv::core::psnr(&m, first, 255.0).map_err(cv("comparing images"))?;
            if psnr < LOSSY_MIN_PSNR {
                return Err(bad(format!("first frame at {psnr:.1} dB after JPEG coding")));
            }
        }
    }
    Ok(())
}
