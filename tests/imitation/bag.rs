//! `mimesis imitate --bag`: the execution as a ROS 2 bag — the trajectory the arm ran, its
//! joint states at the control rate and the camera's frames, on one time line, each message
//! decoding as its standard type.

use std::path::Path;
use std::process::{Command, Stdio};

use mimesis::bag::msgs::{Image, JointState, JointTrajectory};
use mimesis::bag::Bag;
use mimesis::motor::JointTrajectory as Trajectory;
use mimesis::world::{generate_scene, task};

fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn imitate_writes_the_execution_as_a_bag() {
    let tmp = tempfile::tempdir().unwrap();
    let g = generate_scene(21, 3, Some(task("place_next_to").unwrap())).unwrap();
    let scene = tmp.path().join("scene.json");
    g.scene.save(&scene).unwrap();
    let out = tmp.path().join("run");
    let bag_path = tmp.path().join("bags/run.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_mimesis"))
        .args(["imitate", "place_next_to", "--scene", &s(&scene), "--out", &s(&out)])
        .args(["--no-video", "--no-prompt", "--bag", &s(&bag_path)])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}\n{stdout}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains(&format!("bag: {}", bag_path.display())), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("outcome.json")).unwrap()).unwrap();
    assert_eq!(json["bag"], bag_path.display().to_string());
    assert!(!out.join("imitation.avi").exists(), "--no-video still means no video");

    let ran = Trajectory::load(&out.join("trajectory.json")).unwrap();
    let bag = Bag::open(&bag_path).unwrap();
    let types: Vec<(&str, &str)> =
        bag.topics().iter().map(|t| (t.name.as_str(), t.message_type.as_str())).collect();
    assert_eq!(
        types,
        [
            ("/joint_trajectory", "trajectory_msgs/msg/JointTrajectory"),
            ("/joint_states", "sensor_msgs/msg/JointState"),
            ("/camera/image_raw", "sensor_msgs/msg/Image"),
        ]
    );

    let t: Vec<_> = bag.messages::<JointTrajectory>("/joint_trajectory").unwrap().collect();
    assert_eq!(t.len(), 1);
    let (t0, traj) = t.into_iter().next().unwrap().unwrap();
    assert_eq!(traj.joint_names, ran.joint_names);
    assert_eq!(traj.header.frame_id, ran.header.frame_id);
    assert_eq!(traj.points.len(), ran.points.len());
    // trajectory.json went through decimal text; the bag keeps the bits.
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    };
    for (a, b) in traj.points.iter().zip(&ran.points) {
        assert!(close(&a.positions, &b.positions));
        assert_eq!(
            (a.time_from_start.sec, a.time_from_start.nanosec),
            (b.time_from_start.sec, b.time_from_start.nanosec)
        );
    }

    let states: Vec<(u64, JointState)> =
        bag.messages::<JointState>("/joint_states").unwrap().map(|m| m.unwrap()).collect();
    // Every executed point, plus the still half-seconds before and after at the same rate.
    let rate = ran.control_rate_hz as usize;
    assert_eq!(states.len(), ran.points.len() + rate);
    let dt: Vec<u64> = states.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let period = 1_000_000_000 / rate as u64;
    assert!(dt.iter().all(|&d| d.abs_diff(period) <= 1), "joint states at the control rate");
    for (time, s) in &states {
        assert_eq!(s.name, ran.joint_names);
        assert_eq!(s.header.stamp.as_nanos(), *time);
        assert_eq!(s.position.len(), s.name.len());
    }
    // The motion starts with the trajectory message, half a second in.
    let first_moving = states.iter().position(|(t, _)| *t >= t0).unwrap();
    assert!(close(&states[first_moving].1.position, &ran.points[0].positions));
    assert_eq!(first_moving, rate / 2);

    let images: Vec<(u64, Image)> =
        bag.messages::<Image>("/camera/image_raw").unwrap().map(|m| m.unwrap()).collect();
    let secs = (states.last().unwrap().0 - states[0].0) as f64 * 1e-9;
    assert!(
        (images.len() as f64 - secs * 30.0).abs() <= 2.0,
        "{} frames for {secs} s",
        images.len()
    );
    let (_, im) = &images[0];
    assert_eq!((im.width, im.height, im.encoding.as_str(), im.step), (640, 480, "bgr8", 640 * 3));
    assert_eq!(im.data.len(), 640 * 480 * 3);
    assert_eq!(im.header.frame_id, "camera_optical_frame");
    assert!(images.windows(2).all(|w| w[0].0 < w[1].0));
    assert!(images.windows(2).any(|w| w[0].1.data != w[1].1.data), "the arm moves in the frames");
}
