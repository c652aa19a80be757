//! The `ros2msg` definitions of the messages mimesis writes: each type's fields as its `.msg`
//! file declares them (comments left out), and the full text a rosbag2 MCAP schema holds —
//! the type, then every type it uses, depth first and in name order as rosbag2 resolves them, each
//! after a line of 80 `=` and `MSG: package/Type`.

/// `builtin_interfaces/Time`.
pub const TIME: (&str, &str) = ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n");
/// `builtin_interfaces/Duration`.
pub const DURATION: (&str, &str) = ("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n");
/// `std_msgs/Header`.
pub const HEADER: (&str, &str) =
    ("std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n");
/// `sensor_msgs/Image`.
pub const IMAGE: (&str, &str) = (
    "sensor_msgs/Image",
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n",
);
/// `sensor_msgs/CompressedImage`.
pub const COMPRESSED_IMAGE: (&str, &str) =
    ("sensor_msgs/CompressedImage", "std_msgs/Header header\nstring format\nuint8[] data\n");
/// `sensor_msgs/JointState`.
pub const JOINT_STATE: (&str, &str) = (
    "sensor_msgs/JointState",
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
);
/// `trajectory_msgs/JointTrajectory`.
pub const JOINT_TRAJECTORY: (&str, &str) = (
    "trajectory_msgs/JointTrajectory",
    "std_msgs/Header header\nstring[] joint_names\nJointTrajectoryPoint[] points\n",
);
/// `trajectory_msgs/JointTrajectoryPoint`.
pub const JOINT_TRAJECTORY_POINT: (&str, &str) = (
    "trajectory_msgs/JointTrajectoryPoint",
    "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\nbuiltin_interfaces/Duration time_from_start\n",
);

/// The full `ros2msg` text of a type whose `.msg` is `root` and which uses `deps` (in the
/// order they are to be listed).
pub fn full(root: (&str, &str), deps: &[(&str, &str)]) -> String {
    let mut s = root.1.to_string();
    for (name, text) in deps {
        s.push('\n');
        s.push_str(&"=".repeat(80));
        s.push_str("\nMSG: ");
        s.push_str(name);
        s.push('\n');
        s.push_str(text);
    }
    s
}
