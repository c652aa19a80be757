//! The execution as a ROS 2 bag (`mimesis imitate --bag`): `/joint_trajectory` (the
//! trajectory the arm ran, once, when the motion starts), `/joint_states` (the arm's joints
//! at every control period, and at the same rate through the still periods before and after
//! the motion) and `/camera/image_raw` (the world camera's frames, `bgr8`, at the video's
//! 30 fps). One time line for all three, as the execution video has it: the motion starts
//! [`HOLD`] seconds after the first frame.

use std::path::Path;

use mimesis_bag::msgs::{Header, Image, JointState, JointTrajectory, JointTrajectoryPoint, Time};
use mimesis_bag::{BagError, BagWriter, Qos, Topic, Written};

use super::{timeline, HOLD};
use crate::arm::SimArm;

/// The camera's frame id in the bag's image headers.
pub const CAMERA_FRAME: &str = "camera_optical_frame";

/// A run's bag being written.
#[derive(Debug)]
pub struct RunBag {
    writer: BagWriter,
    trajectory: Topic<JointTrajectory>,
    states: Topic<JointState>,
    images: Topic<Image>,
    start_ns: u64,
}

/// A time on the bag's time line: `t` seconds after `start_ns`.
fn at(start_ns: u64, t: f64) -> u64 {
    start_ns + (t.max(0.0) * 1e9).round() as u64
}

impl RunBag {
    /// Creates the bag `path` whose time line starts at `start_ns` (nanoseconds since the
    /// epoch: the wall clock when the run was recorded).
    pub fn create(path: &Path, start_ns: u64) -> Result<RunBag, BagError> {
        let mut writer = BagWriter::create(path)?;
        let trajectory = writer.add_topic("/joint_trajectory", Qos::default())?;
        let states = writer.add_topic("/joint_states", Qos::default())?;
        let images = writer.add_topic("/camera/image_raw", Qos::default())?;
        Ok(RunBag { writer, trajectory, states, images, start_ns })
    }

    /// Writes the trajectory the arm ran, stamped when the motion starts.
    pub fn trajectory(&mut self, t: &mimesis_motor::JointTrajectory) -> Result<(), BagError> {
        let time = at(self.start_ns, HOLD);
        let msg = JointTrajectory {
            header: Header { stamp: Time::from_nanos(time), frame_id: t.header.frame_id.clone() },
            joint_names: t.joint_names.clone(),
            points: t
                .points
                .iter()
                .map(|p| JointTrajectoryPoint {
                    positions: p.positions.clone(),
                    velocities: p.velocities.clone(),
                    accelerations: p.accelerations.clone(),
                    effort: p.effort.clone(),
                    time_from_start: Time {
                        sec: p.time_from_start.sec,
                        nanosec: p.time_from_start.nanosec,
                    },
                })
                .collect(),
        };
        self.writer.write(&self.trajectory, time, &msg)
    }

    /// Writes the arm's joint states: every executed sample ([`SimArm::samples`], at the
    /// control rate) with its velocity by central differences, and the rest configuration at
    /// the same rate through the [`HOLD`] seconds before and after.
    pub fn joint_states(
        &mut self,
        arm: &SimArm,
        names: &[String],
        rate_hz: u32,
    ) -> Result<(), BagError> {
        let samples = arm.samples();
        let (Some(first), Some(last)) = (samples.first(), samples.last()) else { return Ok(()) };
        let times = timeline(samples);
        let dt = 1.0 / rate_hz.max(1) as f64;
        let end = times.last().copied().unwrap_or(0.0);
        let zero = vec![0.0; names.len()];
        let mut rows: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
        let hold = (HOLD / dt).round() as usize;
        for k in 0..hold {
            rows.push((k as f64 * dt, first.q[..].to_vec(), zero.clone()));
        }
        for (i, (s, &t)) in samples.iter().zip(&times).enumerate() {
            let v = if i == 0 || i + 1 == samples.len() {
                zero.clone()
            } else {
                let span = times[i + 1] - times[i - 1];
                (0..names.len().min(s.q.len()))
                    .map(|j| {
                        if span > 1e-9 {
                            (samples[i + 1].q[j] - samples[i - 1].q[j]) / span
                        } else {
                            0.0
                        }
                    })
                    .collect()
            };
            rows.push((HOLD + t, s.q[..].to_vec(), v));
        }
        for k in 1..=hold {
            rows.push((HOLD + end + k as f64 * dt, last.q[..].to_vec(), zero.clone()));
        }
        for (t, position, velocity) in rows {
            let time = at(self.start_ns, t);
            let msg = JointState {
                header: Header { stamp: Time::from_nanos(time), frame_id: String::new() },
                name: names.to_vec(),
                position,
                velocity,
                effort: Vec::new(),
            };
            self.writer.write(&self.states, time, &msg)?;
        }
        Ok(())
    }

    /// Writes one camera frame taken `t` seconds after the first: `height × width × 3`
    /// bytes, blue-green-red, rows top to bottom.
    pub fn image(&mut self, t: f64, width: u32, height: u32, bgr: &[u8]) -> Result<(), BagError> {
        let time = at(self.start_ns, t);
        let msg = Image {
            header: Header { stamp: Time::from_nanos(time), frame_id: CAMERA_FRAME.into() },
            height,
            width,
            encoding: "bgr8".into(),
            is_bigendian: 0,
            step: width * 3,
            data: bgr.to_vec(),
        };
        self.writer.write(&self.images, time, &msg)
    }

    /// Finishes the bag (summary, metadata) and renames it into place.
    pub fn finish(self) -> Result<Written, BagError> {
        self.writer.finish()
    }
}

/// Nanoseconds since the epoch now (0 when the clock is before it).
pub fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}
