//! Bags as ROS 2 tools read them: the MCAP records read with the `mcap` crate's own reader
//! (not ours), the rosbag2 conventions checked, and every message decoded by an independent
//! CDR reader driven only by the `ros2msg` definition text embedded in the bag — so the
//! definitions, the field layout and the alignment agree with each other as a ROS 2 reader
//! (which has only the definitions) needs them to.

use std::collections::BTreeMap;

use mimesis_bag::msgs::*;
use mimesis_bag::{Bag, BagError, BagWriter, ChunkCompression, Qos};

/// A decoded value of the independent reader.
#[derive(Debug, Clone, PartialEq)]
enum V {
    I(i64),
    F(f64),
    S(String),
    Bytes(Vec<u8>),
    List(Vec<V>),
    Struct(Vec<(String, V)>),
}

impl V {
    fn get(&self, name: &str) -> &V {
        match self {
            V::Struct(f) => {
                &f.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no {name}")).1
            }
            _ => panic!("not a struct"),
        }
    }
    fn f64s(&self) -> Vec<f64> {
        match self {
            V::List(v) => v.iter().map(|x| if let V::F(f) = x { *f } else { panic!() }).collect(),
            _ => panic!("not a list"),
        }
    }
    fn int(&self) -> i64 {
        if let V::I(i) = self {
            *i
        } else {
            panic!("not an int: {self:?}")
        }
    }
    fn str(&self) -> &str {
        if let V::S(s) = self {
            s
        } else {
            panic!("not a string")
        }
    }
}

/// The definitions of a schema: type name → [(field type, field name)].
fn parse_definitions(root: &str, text: &str) -> BTreeMap<String, Vec<(String, String)>> {
    let sep = "=".repeat(80);
    let mut out = BTreeMap::new();
    for (i, part) in text.split(&sep).enumerate() {
        let mut lines =
            part.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#'));
        let name = if i == 0 {
            // `pkg/msg/Type` as `pkg/Type`.
            root.replace("/msg/", "/")
        } else {
            lines.next().unwrap().strip_prefix("MSG: ").unwrap().to_string()
        };
        let fields = lines
            .filter(|l| !l.contains('='))
            .map(|l| {
                let mut w = l.split_whitespace();
                (w.next().unwrap().to_string(), w.next().unwrap().to_string())
            })
            .collect();
        out.insert(name, fields);
    }
    out
}

struct Dec<'a> {
    b: &'a [u8],
    pos: usize,
}

impl Dec<'_> {
    fn align(&mut self, n: usize) {
        while (self.pos - 4) % n != 0 {
            self.pos += 1;
        }
    }
    fn raw(&mut self, n: usize) -> &[u8] {
        let s = &self.b[self.pos..self.pos + n];
        self.pos += n;
        s
    }
    fn prim(&mut self, ty: &str) -> V {
        let size = match ty {
            "uint8" | "int8" | "byte" | "char" | "bool" => 1,
            "int32" | "uint32" | "float32" | "string" => 4,
            "float64" | "int64" | "uint64" => 8,
            other => panic!("unexpected primitive {other}"),
        };
        self.align(size);
        let r = self.raw(size).to_vec();
        match ty {
            "uint8" | "byte" | "char" | "bool" => V::I(r[0] as i64),
            "int8" => V::I(r[0] as i8 as i64),
            "int32" => V::I(i32::from_le_bytes(r.try_into().unwrap()) as i64),
            "uint32" => V::I(u32::from_le_bytes(r.try_into().unwrap()) as i64),
            "float64" => V::F(f64::from_le_bytes(r.try_into().unwrap())),
            "string" => {
                let n = u32::from_le_bytes(r.try_into().unwrap()) as usize;
                let s = self.raw(n);
                assert_eq!(s.last(), Some(&0), "strings end with NUL");
                V::S(String::from_utf8(s[..n - 1].to_vec()).unwrap())
            }
            _ => unreachable!(),
        }
    }
    fn value(&mut self, defs: &BTreeMap<String, Vec<(String, String)>>, pkg: &str, ty: &str) -> V {
        if let Some(elem) = ty.strip_suffix("[]") {
            let n = self.prim("uint32").int() as usize;
            if elem == "uint8" {
                return V::Bytes(self.raw(n).to_vec());
            }
            return V::List((0..n).map(|_| self.value(defs, pkg, elem)).collect());
        }
        let full = if ty.contains('/') { ty.to_string() } else { format!("{pkg}/{ty}") };
        match defs.get(&full) {
            Some(fields) => {
                let pkg = full.split('/').next().unwrap().to_string();
                V::Struct(
                    fields.iter().map(|(t, n)| (n.clone(), self.value(defs, &pkg, t))).collect(),
                )
            }
            None => self.prim(ty),
        }
    }
}

/// Decodes `data` by the definition text alone.
fn decode(root: &str, definition: &str, data: &[u8]) -> V {
    assert_eq!(&data[..4], &[0, 1, 0, 0], "little-endian plain CDR");
    let defs = parse_definitions(root, definition);
    let mut d = Dec { b: data, pos: 4 };
    let pkg = root.split('/').next().unwrap();
    let v = d.value(&defs, pkg, &root.replace("/msg/", "/"));
    assert!(data.len() - d.pos < 8, "the definition accounts for every byte");
    v
}

fn header(sec: i32, frame: &str) -> Header {
    Header { stamp: Time { sec, nanosec: 250_000_000 }, frame_id: frame.into() }
}

fn sample_bag(
    path: &std::path::Path,
) -> (JointTrajectory, Vec<JointState>, Image, CompressedImage) {
    sample_bag_with(path, ChunkCompression::None)
}

fn sample_bag_with(
    path: &std::path::Path,
    compression: ChunkCompression,
) -> (JointTrajectory, Vec<JointState>, Image, CompressedImage) {
    let names: Vec<String> = (1..=6).map(|i| format!("joint_{i}")).collect();
    let traj = JointTrajectory {
        header: header(10, "base_link"),
        joint_names: names.clone(),
        points: (0..3)
            .map(|k| JointTrajectoryPoint {
                positions: (0..6).map(|j| 0.1 * (j + k) as f64).collect(),
                velocities: vec![0.5; 6],
                accelerations: vec![],
                effort: vec![],
                time_from_start: Time { sec: 0, nanosec: 10_000_000 * k as u32 },
            })
            .collect(),
    };
    let states: Vec<JointState> = (0..4)
        .map(|k| JointState {
            header: header(10 + k, ""),
            name: names.clone(),
            position: (0..6).map(|j| -0.2 * j as f64 + k as f64).collect(),
            velocity: vec![0.0; 6],
            effort: vec![],
        })
        .collect();
    let image = Image {
        header: header(11, "camera_optical_frame"),
        height: 2,
        width: 3,
        encoding: "bgr8".into(),
        is_bigendian: 0,
        step: 9,
        data: (0..18).collect(),
    };
    let jpeg = CompressedImage {
        header: header(12, "camera_optical_frame"),
        format: "jpeg".into(),
        data: vec![0xFF, 0xD8, 0xFF, 0xD9],
    };
    let mut w = BagWriter::create_with(path, compression).unwrap();
    let tt = w.add_topic::<JointTrajectory>("/joint_trajectory", Qos::default()).unwrap();
    let st = w.add_topic::<JointState>("/joint_states", Qos::default()).unwrap();
    let im = w.add_topic::<Image>("/camera/image_raw", Qos::default()).unwrap();
    let cm =
        w.add_topic::<CompressedImage>("/camera/image_raw/compressed", Qos::default()).unwrap();
    w.write(&tt, 10_000_000_000, &traj).unwrap();
    for (k, s) in states.iter().enumerate() {
        w.write(&st, 10_000_000_000 + k as u64 * 10_000_000, s).unwrap();
    }
    w.write(&im, 11_000_000_000, &image).unwrap();
    w.write(&cm, 12_000_000_000, &jpeg).unwrap();
    let written = w.finish().unwrap();
    assert_eq!(written.messages[1], ("/joint_states".to_string(), 4));
    (traj, states, image, jpeg)
}

#[test]
fn a_bag_follows_rosbag2s_mcap_conventions_and_decodes_by_its_definitions() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let (traj, states, image, jpeg) = sample_bag(&path);
    let bytes = std::fs::read(&path).unwrap();
    // The mcap crate's own reader, not ours.
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let mut topics = BTreeMap::new();
    for c in summary.channels.values() {
        let s = c.schema.as_ref().expect("every channel has a schema");
        assert_eq!(s.encoding, "ros2msg");
        assert_eq!(c.message_encoding, "cdr");
        let qos = &c.metadata["offered_qos_profiles"];
        assert!(qos.starts_with("- history: 1\n  depth: 10\n  reliability: 1\n"), "{qos}");
        topics.insert(c.topic.clone(), s.name.clone());
    }
    assert_eq!(topics["/joint_trajectory"], "trajectory_msgs/msg/JointTrajectory");
    assert_eq!(topics["/joint_states"], "sensor_msgs/msg/JointState");
    assert_eq!(topics["/camera/image_raw"], "sensor_msgs/msg/Image");
    assert_eq!(topics["/camera/image_raw/compressed"], "sensor_msgs/msg/CompressedImage");
    assert_eq!(summary.stats.as_ref().unwrap().message_count, 7);
    // The header's profile, and the rosbag2 metadata record.
    let mut profile = None;
    let mut distro = None;
    for r in mcap::read::LinearReader::new(&bytes).unwrap() {
        match r.unwrap() {
            mcap::records::Record::Header(h) => profile = Some(h.profile),
            mcap::records::Record::Metadata(m) if m.name == "rosbag2" => {
                distro = m.metadata.get("ROS_DISTRO").cloned()
            }
            _ => {}
        }
    }
    assert_eq!(profile.as_deref(), Some("ros2"));
    assert_eq!(distro.as_deref(), Some("humble"));

    let mut seen = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let s = m.channel.schema.as_ref().unwrap();
        let def = std::str::from_utf8(&s.data).unwrap();
        let v = decode(&s.name, def, &m.data);
        let stamp = v.get("header").get("stamp");
        assert_eq!(stamp.get("nanosec").int(), 250_000_000);
        match m.channel.topic.as_str() {
            "/joint_trajectory" => {
                assert_eq!(v.get("header").get("frame_id").str(), "base_link");
                let V::List(names) = v.get("joint_names") else { panic!() };
                assert_eq!(names.len(), 6);
                let V::List(points) = v.get("points") else { panic!() };
                assert_eq!(points.len(), traj.points.len());
                for (p, q) in points.iter().zip(&traj.points) {
                    assert_eq!(p.get("positions").f64s(), q.positions);
                    assert_eq!(p.get("velocities").f64s(), q.velocities);
                    assert_eq!(
                        p.get("time_from_start").get("nanosec").int(),
                        q.time_from_start.nanosec as i64
                    );
                }
            }
            "/joint_states" => {
                let k = (m.log_time - 10_000_000_000) / 10_000_000;
                let want = &states[k as usize];
                assert_eq!(stamp.get("sec").int(), want.header.stamp.sec as i64);
                assert_eq!(v.get("position").f64s(), want.position);
                assert_eq!(v.get("velocity").f64s(), want.velocity);
                assert!(v.get("effort").f64s().is_empty());
            }
            "/camera/image_raw" => {
                assert_eq!(v.get("height").int(), 2);
                assert_eq!(v.get("width").int(), 3);
                assert_eq!(v.get("encoding").str(), "bgr8");
                assert_eq!(v.get("step").int(), 9);
                assert_eq!(v.get("data"), &V::Bytes(image.data.clone()));
            }
            "/camera/image_raw/compressed" => {
                assert_eq!(v.get("format").str(), "jpeg");
                assert_eq!(v.get("data"), &V::Bytes(jpeg.data.clone()));
            }
            t => panic!("unexpected topic {t}"),
        }
        seen += 1;
    }
    assert_eq!(seen, 7);
}

#[test]
fn our_reader_gives_back_every_message() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let (traj, states, image, jpeg) = sample_bag(&path);
    let bag = Bag::open(&path).unwrap();
    assert_eq!(bag.topics().len(), 4);
    assert_eq!(bag.topic("/joint_states").unwrap().messages, 4);
    let back: Vec<_> = bag.messages::<JointTrajectory>("/joint_trajectory").unwrap().collect();
    assert_eq!(back.len(), 1);
    assert_eq!(back[0].as_ref().unwrap(), &(10_000_000_000, traj));
    let s: Vec<JointState> =
        bag.messages::<JointState>("/joint_states").unwrap().map(|m| m.unwrap().1).collect();
    assert_eq!(s, states);
    let imgs: Vec<_> = bag.images("/camera/image_raw").unwrap().map(|m| m.unwrap().1).collect();
    assert_eq!(imgs, [mimesis_bag::ImageMessage::Raw(image)]);
    let c: Vec<_> =
        bag.images("/camera/image_raw/compressed").unwrap().map(|m| m.unwrap().1).collect();
    assert_eq!(c, [mimesis_bag::ImageMessage::Compressed(jpeg)]);
    assert_eq!(bag.default_image_topic().unwrap().name, "/camera/image_raw");
}

/// Bags written by other tools (`tests/data/bags/SOURCES.md`): the `mcap` Python package's
/// writer with zstd and lz4 chunks, every message serialized by the `rosbags` package's CDR
/// serializer under its own ROS 2 Humble definitions. Read by ours, the chunks' compression as
/// the mcap crate's summary says, each message decoded by our reader and, independently, by
/// the definitions embedded (rosbags' texts, not ours); both bags hold the same messages.
#[test]
fn compressed_bags_written_by_outside_tools_are_read() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/bags");
    let topic = "/camera/image_raw/compressed";
    let mut all = Vec::new();
    for name in ["zstd", "lz4"] {
        let path = dir.join(format!("outside_{name}.mcap"));
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
        assert!(summary.chunk_indexes.len() >= 2, "{name}: several chunks");
        assert!(summary.chunk_indexes.iter().all(|c| c.compression == name), "{name}");
        let bag = Bag::open(&path).unwrap();
        let t = bag.topic(topic).unwrap();
        assert_eq!((t.messages, t.message_type.as_str()), (3, "sensor_msgs/msg/CompressedImage"));
        let ours: Vec<_> = bag.images(topic).unwrap().map(|m| m.unwrap()).collect();
        let mut k = 0;
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            let s = m.channel.schema.as_ref().unwrap();
            assert_eq!(
                (s.name.as_str(), s.encoding.as_str()),
                (t.message_type.as_str(), "ros2msg")
            );
            let v = decode(&s.name, std::str::from_utf8(&s.data).unwrap(), &m.data);
            let (log_time, mimesis_bag::ImageMessage::Compressed(img)) = &ours[k] else {
                panic!("{name}: message {k} is not a compressed image")
            };
            assert_eq!(*log_time, m.log_time);
            assert_eq!(v.get("format").str(), img.format);
            assert_eq!(v.get("data"), &V::Bytes(img.data.clone()));
            assert_eq!(v.get("header").get("frame_id").str(), img.header.frame_id);
            assert_eq!(&img.data[..2], &[0xff, 0xd8], "a JPEG");
            k += 1;
        }
        assert_eq!(k, 3);
        all.push(ours);
    }
    assert_eq!(all[0], all[1], "the zstd and the lz4 bag hold the same messages");
}

#[test]
fn zstd_and_lz4_compressed_bags_read_back_the_same() {
    let dir = tempfile::tempdir().unwrap();
    for (compression, name) in [(ChunkCompression::Zstd, "zstd"), (ChunkCompression::Lz4, "lz4")] {
        let path = dir.path().join(format!("run-{name}.mcap"));
        let (traj, states, image, _) = sample_bag_with(&path, compression);
        // The chunks really are compressed, as the mcap crate's own summary says.
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert!(!summary.chunk_indexes.is_empty());
        assert!(summary.chunk_indexes.iter().all(|c| c.compression == name), "{name}");
        let bag = Bag::open(&path).unwrap();
        let back: Vec<_> = bag.messages::<JointTrajectory>("/joint_trajectory").unwrap().collect();
        assert_eq!(back[0].as_ref().unwrap(), &(10_000_000_000, traj.clone()));
        let s: Vec<JointState> =
            bag.messages::<JointState>("/joint_states").unwrap().map(|m| m.unwrap().1).collect();
        assert_eq!(s, states);
        let imgs: Vec<_> = bag.images("/camera/image_raw").unwrap().map(|m| m.unwrap().1).collect();
        assert_eq!(imgs, [mimesis_bag::ImageMessage::Raw(image.clone())]);
        // Damage inside a compressed chunk is an error naming the file, never a panic.
        for cut in [bytes.len() / 3, bytes.len() / 2, bytes.len() - 20] {
            let bad = dir.path().join(format!("cut-{name}-{cut}.mcap"));
            let mut b = bytes.clone();
            b.truncate(cut);
            std::fs::write(&bad, &b).unwrap();
            let r = Bag::open(&bad).and_then(|bag| {
                bag.messages::<JointState>("/joint_states")?.try_for_each(|m| m.map(|_| ()))
            });
            let e = r.unwrap_err().to_string();
            assert!(e.contains(&bad.display().to_string()), "{e}");
        }
    }
}

#[test]
fn bad_bags_are_errors_naming_the_file_and_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    sample_bag(&path);
    let bag = Bag::open(&path).unwrap();
    let e = bag.images("/camera/missing").unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, BagError::NoTopic { .. }));
    assert!(text.contains("run.mcap") && text.contains("/camera/missing"), "{text}");
    assert!(text.contains("/joint_states (sensor_msgs/msg/JointState)"), "{text}");
    let e = bag.images("/joint_states").unwrap_err();
    assert!(matches!(e, BagError::WrongType { .. }), "{e}");
    assert!(e.to_string().contains("carries sensor_msgs/msg/JointState"), "{e}");
    let e = bag.messages::<JointState>("/camera/image_raw").unwrap_err();
    assert!(e.to_string().contains("not sensor_msgs/msg/JointState"), "{e}");

    let avi = dir.path().join("demo.avi");
    std::fs::write(&avi, b"RIFF....AVI LIST").unwrap();
    assert!(matches!(Bag::open(&avi), Err(BagError::NotMcap { .. })));
    let e = Bag::open(&dir.path().join("none.mcap")).unwrap_err();
    assert!(matches!(e, BagError::Io { .. }) && e.to_string().contains("none.mcap"));

    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.mcap");
    for len in [8, 20, bytes.len() / 3, bytes.len() / 2, bytes.len() - 9, bytes.len() - 1] {
        std::fs::write(&cut, &bytes[..len]).unwrap();
        let e = Bag::open(&cut).unwrap_err();
        assert!(matches!(e, BagError::Truncated { .. }), "{len}: {e}");
        assert!(e.to_string().contains("cut.mcap") && e.to_string().contains("truncated"));
    }
}

#[test]
fn a_message_of_the_wrong_layout_names_its_index_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.mcap");
    let mut w = BagWriter::create(&path).unwrap();
    let t = w.add_topic::<JointState>("/joint_states", Qos::default()).unwrap();
    w.write(&t, 1, &JointState::default()).unwrap();
    // A message cut inside its name array.
    let mut cdr = JointState { name: vec!["shoulder".into()], ..Default::default() }.to_cdr();
    cdr.truncate(cdr.len() - 30);
    w.write_cdr(&t, 2, &cdr).unwrap();
    w.finish().unwrap();
    let mut m = Bag::open(&path).unwrap().messages::<JointState>("/joint_states").unwrap();
    assert!(m.next().unwrap().is_ok());
    let e = m.next().unwrap().unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, BagError::Message { index: 1, log_time: 2, .. }), "{text}");
    assert!(text.contains("bad.mcap") && text.contains("`name"), "{text}");
    assert!(m.next().is_none());
}

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
        #[test]
        fn mangled_bags_give_errors_never_panics(flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..6), cut in any::<usize>()) {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("run.mcap");
            sample_bag(&path);
            let mut bytes = std::fs::read(&path).unwrap();
            for (i, x) in &flips {
                let n = bytes.len();
                bytes[i % n] ^= x | 1;
            }
            if cut % 3 == 0 {
                bytes.truncate(cut % bytes.len());
            }
            std::fs::write(&path, &bytes).unwrap();
            if let Ok(bag) = Bag::open(&path) {
                for t in bag.topics().to_vec() {
                    if let Ok(m) = bag.images(&t.name) {
                        m.for_each(drop);
                    }
                    if let Ok(m) = bag.messages::<JointState>(&t.name) {
                        m.for_each(drop);
                    }
                    if let Ok(m) = bag.messages::<JointTrajectory>(&t.name) {
                        m.for_each(drop);
                    }
                }
            }
        }
    }
}
