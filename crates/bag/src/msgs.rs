//! The standard ROS 2 messages mimesis writes and reads, field for field as their `.msg`
//! definitions (common_interfaces, rcl_interfaces) give them, with their CDR encoding.

use crate::cdr::{CdrError, CdrReader, CdrWriter};
use crate::definitions;

/// A ROS 2 message type: its name, its definition as rosbag2 embeds it, its CDR encoding.
pub trait Message: Sized {
    /// The type's name, `package/msg/Type` (the schema name of a rosbag2 MCAP file).
    const TYPE: &'static str;
    /// The `ros2msg` definition: the type's fields, then each type it uses after a line of
    /// 80 `=` and `MSG: package/Type` (the schema data of a rosbag2 MCAP file).
    fn definition() -> String;
    /// Writes the fields.
    fn encode(&self, w: &mut CdrWriter);
    /// Reads the fields.
    fn decode(r: &mut CdrReader<'_>) -> Result<Self, CdrError>;
    /// The message as CDR bytes, header included.
    fn to_cdr(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        self.encode(&mut w);
        w.finish()
    }
    /// A message from CDR bytes.
    fn from_cdr(bytes: &[u8]) -> Result<Self, CdrError> {
        Self::decode(&mut CdrReader::new(bytes)?)
    }
}

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the epoch (or since the
/// start of a simulation, in simulated time).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, `0..1_000_000_000`.
    pub nanosec: u32,
}

impl Time {
    /// From nanoseconds.
    pub fn from_nanos(ns: u64) -> Time {
        Time { sec: (ns / 1_000_000_000) as i32, nanosec: (ns % 1_000_000_000) as u32 }
    }
    /// In nanoseconds (negative seconds clamp to zero).
    pub fn as_nanos(&self) -> u64 {
        (self.sec.max(0) as u64) * 1_000_000_000 + self.nanosec as u64
    }
    fn encode(&self, w: &mut CdrWriter) {
        w.i32(self.sec);
        w.u32(self.nanosec);
    }
    /// Reads a time; `names` are its two fields' paths for errors.
    fn decode(r: &mut CdrReader<'_>, names: [&str; 2]) -> Result<Time, CdrError> {
        Ok(Time { sec: r.i32(names[0])?, nanosec: r.u32(names[1])? })
    }
}

/// `builtin_interfaces/msg/Duration`: a span of time (same layout as [`Time`]).
pub type Duration = Time;

/// `std_msgs/msg/Header`: when the data was taken and in which frame.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Header {
    /// Acquisition time.
    pub stamp: Time,
    /// Coordinate frame id.
    pub frame_id: String,
}

impl Header {
    fn encode(&self, w: &mut CdrWriter) {
        self.stamp.encode(w);
        w.string(&self.frame_id);
    }
    fn decode(r: &mut CdrReader<'_>) -> Result<Header, CdrError> {
        Ok(Header {
            stamp: Time::decode(r, ["header.stamp.sec", "header.stamp.nanosec"])?,
            frame_id: r.string("header.frame_id")?,
        })
    }
}

/// `sensor_msgs/msg/Image`: an uncompressed image, row after row.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Image {
    /// Acquisition time and the camera's optical frame.
    pub header: Header,
    /// Rows, pixels.
    pub height: u32,
    /// Columns, pixels.
    pub width: u32,
    /// Pixel encoding (`rgb8`, `bgr8`, `mono8`, `rgba8`, `bgra8`, …).
    pub encoding: String,
    /// 1 when multi-byte channels are big-endian.
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    /// `step × height` bytes.
    pub data: Vec<u8>,
}

impl Message for Image {
    const TYPE: &'static str = "sensor_msgs/msg/Image";
    fn definition() -> String {
        definitions::full(definitions::IMAGE, &[definitions::HEADER, definitions::TIME])
    }
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.u32(self.height);
        w.u32(self.width);
        w.string(&self.encoding);
        w.u8(self.is_bigendian);
        w.u32(self.step);
        w.bytes(&self.data);
    }
    fn decode(r: &mut CdrReader<'_>) -> Result<Image, CdrError> {
        Ok(Image {
            header: Header::decode(r)?,
            height: r.u32("height")?,
            width: r.u32("width")?,
            encoding: r.string("encoding")?,
            is_bigendian: r.u8("is_bigendian")?,
            step: r.u32("step")?,
            data: r.bytes("data")?,
        })
    }
}

/// `sensor_msgs/msg/CompressedImage`: an image in a file format (what cameras record).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CompressedImage {
    /// Acquisition time and the camera's optical frame.
    pub header: Header,
    /// `jpeg` or `png` (image_transport writes e.g. `bgr8; jpeg compressed bgr8`).
    pub format: String,
    /// The image file's bytes.
    pub data: Vec<u8>,
}

impl Message for CompressedImage {
    const TYPE: &'static str = "sensor_msgs/msg/CompressedImage";
    fn definition() -> String {
        definitions::full(definitions::COMPRESSED_IMAGE, &[definitions::HEADER, definitions::TIME])
    }
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.string(&self.format);
        w.bytes(&self.data);
    }
    fn decode(r: &mut CdrReader<'_>) -> Result<CompressedImage, CdrError> {
        Ok(CompressedImage {
            header: Header::decode(r)?,
            format: r.string("format")?,
            data: r.bytes("data")?,
        })
    }
}

/// `sensor_msgs/msg/JointState`: the joints' measured state, each array in `name` order
/// (radians and rad/s for revolute joints; an array may be empty).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointState {
    /// Time of the measurement.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions, radians (metres for prismatic joints).
    pub position: Vec<f64>,
    /// Velocities, rad/s (m/s).
    pub velocity: Vec<f64>,
    /// Efforts, N·m (N).
    pub effort: Vec<f64>,
}

impl Message for JointState {
    const TYPE: &'static str = "sensor_msgs/msg/JointState";
    fn definition() -> String {
        definitions::full(definitions::JOINT_STATE, &[definitions::HEADER, definitions::TIME])
    }
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.strings(&self.name);
        w.f64s(&self.position);
        w.f64s(&self.velocity);
        w.f64s(&self.effort);
    }
    fn decode(r: &mut CdrReader<'_>) -> Result<JointState, CdrError> {
        Ok(JointState {
            header: Header::decode(r)?,
            name: r.strings("name")?,
            position: r.f64s("position")?,
            velocity: r.f64s("velocity")?,
            effort: r.f64s("effort")?,
        })
    }
}

/// `trajectory_msgs/msg/JointTrajectoryPoint`: one point of a joint trajectory.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointTrajectoryPoint {
    /// Positions, radians (metres), in `joint_names` order.
    pub positions: Vec<f64>,
    /// Velocities, rad/s (m/s); may be empty.
    pub velocities: Vec<f64>,
    /// Accelerations, rad/s² (m/s²); may be empty.
    pub accelerations: Vec<f64>,
    /// Efforts; may be empty.
    pub effort: Vec<f64>,
    /// When the point is reached, from the trajectory's start.
    pub time_from_start: Duration,
}

impl JointTrajectoryPoint {
    fn encode(&self, w: &mut CdrWriter) {
        w.f64s(&self.positions);
        w.f64s(&self.velocities);
        w.f64s(&self.accelerations);
        w.f64s(&self.effort);
        self.time_from_start.encode(w);
    }
    fn decode(r: &mut CdrReader<'_>) -> Result<JointTrajectoryPoint, CdrError> {
        Ok(JointTrajectoryPoint {
            positions: r.f64s("positions")?,
            velocities: r.f64s("velocities")?,
            accelerations: r.f64s("accelerations")?,
            effort: r.f64s("effort")?,
            time_from_start: Time::decode(r, ["time_from_start.sec", "time_from_start.nanosec"])?,
        })
    }
}

/// `trajectory_msgs/msg/JointTrajectory`: joint positions over time for a controller.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointTrajectory {
    /// Start time (zero: "start now") and the frame (the robot's base).
    pub header: Header,
    /// The joints the points' arrays refer to.
    pub joint_names: Vec<String>,
    /// The points, in time order.
    pub points: Vec<JointTrajectoryPoint>,
}

impl Message for JointTrajectory {
    const TYPE: &'static str = "trajectory_msgs/msg/JointTrajectory";
    fn definition() -> String {
        definitions::full(
            definitions::JOINT_TRAJECTORY,
            &[
                definitions::HEADER,
                definitions::TIME,
                definitions::JOINT_TRAJECTORY_POINT,
                definitions::DURATION,
            ],
        )
    }
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.strings(&self.joint_names);
        w.count(self.points.len());
        for p in &self.points {
            p.encode(w);
        }
    }
    fn decode(r: &mut CdrReader<'_>) -> Result<JointTrajectory, CdrError> {
        let header = Header::decode(r)?;
        let joint_names = r.strings("joint_names")?;
        // The smallest point: four empty arrays and a duration.
        let n = r.count("points", 24)?;
        let points = (0..n)
            .map(|i| JointTrajectoryPoint::decode(r).map_err(|e| e.within(&format!("points[{i}]"))))
            .collect::<Result<_, _>>()?;
        Ok(JointTrajectory { header, joint_names, points })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn definitions_follow_rosbag2s_layout() {
        let d = JointTrajectory::definition();
        assert!(d.starts_with("std_msgs/Header header\n"));
        let parts: Vec<&str> = d.split(&format!("\n{}\n", "=".repeat(80))).collect();
        let names: Vec<&str> = parts[1..].iter().map(|p| p.lines().next().unwrap()).collect();
        assert_eq!(
            names,
            [
                "MSG: std_msgs/Header",
                "MSG: builtin_interfaces/Time",
                "MSG: trajectory_msgs/JointTrajectoryPoint",
                "MSG: builtin_interfaces/Duration",
            ]
        );
        assert!(Image::definition().contains("uint8[] data"));
    }

    fn arb_f64s() -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(-10.0f64..10.0, 0..7)
    }

    proptest! {
        #[test]
        fn joint_trajectories_round_trip(
            names in proptest::collection::vec("[a-z_0-9]{0,8}", 0..7),
            pts in proptest::collection::vec((arb_f64s(), arb_f64s(), 0i32..100, 0u32..1_000_000_000), 0..5),
            frame in "[a-z_]{0,10}",
        ) {
            let t = JointTrajectory {
                header: Header { stamp: Time { sec: 3, nanosec: 4 }, frame_id: frame },
                joint_names: names,
                points: pts.into_iter().map(|(p, v, s, ns)| JointTrajectoryPoint {
                    positions: p, velocities: v, accelerations: vec![], effort: vec![],
                    time_from_start: Time { sec: s, nanosec: ns },
                }).collect(),
            };
            prop_assert_eq!(JointTrajectory::from_cdr(&t.to_cdr()).unwrap(), t);
        }

        #[test]
        fn truncated_or_mangled_messages_fail_cleanly(cut in 0usize..200, flip in 0usize..200, bit in 0u8..8) {
            let s = JointState {
                header: Header { stamp: Time { sec: 1, nanosec: 2 }, frame_id: "base".into() },
                name: vec!["j1".into(), "j2".into()],
                position: vec![0.5, -0.25],
                velocity: vec![0.0, 1.0],
                effort: vec![],
            };
            let b = s.to_cdr();
            let cut = cut.min(b.len());
            let _ = JointState::from_cdr(&b[..cut]);
            let mut m = b.clone();
            let i = flip % m.len();
            m[i] ^= 1 << bit;
            let _ = JointState::from_cdr(&m);
            let _ = JointTrajectory::from_cdr(&m);
            let _ = Image::from_cdr(&m);
            let _ = CompressedImage::from_cdr(&m);
            if cut < b.len() {
                prop_assert!(JointState::from_cdr(&b[..cut]).is_err());
            }
        }
    }
}
