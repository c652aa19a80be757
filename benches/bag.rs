//! ROS 2 bag benchmarks (divan): a 10 s run written as a bag — 1000 joint states (the
//! control rate, six joints), one 1000-point joint trajectory and 300 camera frames
//! (640×480 `bgr8`, 276 MB) — and the same bag read back, every message decoded; and the
//! CDR encoding and decoding of one joint state. Run: `cargo bench --bench bag`; the
//! throughput is in bytes of bag per second.

use divan::counter::BytesCount;
use divan::{black_box, Bencher};
use mimesis::bag::msgs::*;
use mimesis::bag::{Bag, BagWriter, Qos};

fn main() {
    divan::main();
}

const STATES: usize = 1000;
const FRAMES: usize = 300;

fn names() -> Vec<String> {
    (1..=6).map(|i| format!("joint_{i}")).collect()
}

fn state(k: usize) -> JointState {
    JointState {
        header: Header { stamp: Time::from_nanos(k as u64 * 10_000_000), frame_id: String::new() },
        name: names(),
        position: (0..6).map(|j| (k * j) as f64 * 1e-3).collect(),
        velocity: vec![0.1; 6],
        effort: vec![],
    }
}

fn frame(k: usize) -> Image {
    Image {
        header: Header {
            stamp: Time::from_nanos(k as u64 * 33_333_333),
            frame_id: "camera_optical_frame".into(),
        },
        height: 480,
        width: 640,
        encoding: "bgr8".into(),
        is_bigendian: 0,
        step: 640 * 3,
        data: vec![(k % 251) as u8; 640 * 480 * 3],
    }
}

fn write(path: &std::path::Path, frames: &[Image]) -> u64 {
    let mut w = BagWriter::create(path).unwrap();
    let tt = w.add_topic::<JointTrajectory>("/joint_trajectory", Qos::default()).unwrap();
    let st = w.add_topic::<JointState>("/joint_states", Qos::default()).unwrap();
    let im = w.add_topic::<Image>("/camera/image_raw", Qos::default()).unwrap();
    let traj = JointTrajectory {
        header: Header::default(),
        joint_names: names(),
        points: (0..STATES)
            .map(|k| JointTrajectoryPoint {
                positions: state(k).position,
                velocities: vec![0.1; 6],
                time_from_start: Time::from_nanos(k as u64 * 10_000_000),
                ..Default::default()
            })
            .collect(),
    };
    w.write(&tt, 0, &traj).unwrap();
    for k in 0..STATES {
        w.write(&st, k as u64 * 10_000_000, &state(k)).unwrap();
    }
    for (k, f) in frames.iter().enumerate() {
        w.write(&im, k as u64 * 33_333_333, f).unwrap();
    }
    w.finish().unwrap().bytes
}

/// A 10 s run written as a bag (the frames already in memory, as the renderer hands them).
#[divan::bench(sample_count = 5)]
fn write_10s_run(b: Bencher) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let frames: Vec<Image> = (0..FRAMES).map(frame).collect();
    let size = write(&path, &frames);
    b.counter(BytesCount::new(size)).bench_local(|| black_box(write(&path, &frames)));
}

/// The same bag read back: its topics, then every message of each topic decoded.
#[divan::bench(sample_count = 5)]
fn read_10s_run(b: Bencher) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let frames: Vec<Image> = (0..FRAMES).map(frame).collect();
    let size = write(&path, &frames);
    drop(frames);
    b.counter(BytesCount::new(size)).bench_local(|| {
        let bag = Bag::open(&path).unwrap();
        // An error would count short and fail the assertion.
        let t = bag
            .messages::<JointTrajectory>("/joint_trajectory")
            .unwrap()
            .filter(Result::is_ok)
            .count();
        let s = bag.messages::<JointState>("/joint_states").unwrap().filter(Result::is_ok).count();
        let i = bag.images("/camera/image_raw").unwrap().filter(Result::is_ok).count();
        assert_eq!((t, s, i), (1, STATES, FRAMES));
    });
}

/// One joint state (six joints) to CDR.
#[divan::bench]
fn encode_joint_state(b: Bencher) {
    let s = state(7);
    b.bench_local(|| black_box(black_box(&s).to_cdr()));
}

/// One joint state from CDR.
#[divan::bench]
fn decode_joint_state(b: Bencher) {
    let cdr = state(7).to_cdr();
    b.bench_local(|| black_box(JointState::from_cdr(black_box(&cdr)).unwrap()));
}
