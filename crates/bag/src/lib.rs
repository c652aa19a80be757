//! # mimesis-bag
//!
//! ROS 2 bags in and out: rosbag2's MCAP storage (the ROS 2 default since Iron) through the
//! `mcap` crate, and the CDR encoding of the few standard messages mimesis records and reads
//! ([`msgs`]: `sensor_msgs/msg/Image`, `CompressedImage`, `JointState`,
//! `trajectory_msgs/msg/JointTrajectory`), with their `ros2msg` definitions embedded as
//! rosbag2 embeds them, so `ros2 bag info`, `ros2 bag play` and any MCAP reader open the files.
//! No pixels here: images are bytes (see `mimesis-media` for turning them into frames).
//!
//! ```no_run
//! use mimesis_bag::{msgs::{JointState, Header, Time}, BagWriter, Bag, Qos};
//!
//! let mut bag = BagWriter::create("run.mcap".as_ref())?;
//! let states = bag.add_topic::<JointState>("/joint_states", Qos::default())?;
//! let msg = JointState { name: vec!["j1".into()], position: vec![0.5], ..Default::default() };
//! bag.write(&states, 1_000, &msg)?;
//! bag.finish()?;
//! for m in Bag::open("run.mcap".as_ref())?.messages::<JointState>("/joint_states")? {
//!     let (log_time_ns, state) = m?;
//! }
//! # Ok::<(), mimesis_bag::BagError>(())
//! ```

pub mod cdr;
pub mod definitions;
pub mod msgs;
pub mod read;
pub mod write;

use std::path::{Path, PathBuf};

pub use cdr::{CdrError, CdrErrorKind};
pub use read::{is_mcap, Bag, ImageMessage, Messages, TopicInfo};
pub use write::{BagWriter, ChunkCompression, Qos, Topic, Written};

/// What went wrong with a bag; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file does not start with the MCAP magic.
    #[error("{}: not an MCAP file (a ROS 2 bag in MCAP storage starts with \\x89MCAP0)", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// The file ends before its footer: the recording was cut.
    #[error("{}: truncated bag: {detail}", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Where it ends.
        detail: String,
    },
    /// The MCAP structure is broken.
    #[error("{}: corrupt bag, in {what}: {message}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// Which part (`its summary`, `after message 12 of /camera/image_raw`).
        what: String,
        /// The MCAP reader's message.
        message: String,
    },
    /// The bag's chunks are compressed in a format this build does not read (mimesis reads
    /// uncompressed, zstd and lz4 chunks: the formats MCAP defines).
    #[error("{}: the bag's chunks are {compression}-compressed; mimesis reads uncompressed, zstd and lz4 chunks", path.display())]
    Compressed {
        /// The file.
        path: PathBuf,
        /// The chunk compression.
        compression: String,
    },
    /// The topic is not in the bag.
    #[error("{}: no topic {topic}; the bag has {}", path.display(), list_topics(topics))]
    NoTopic {
        /// The file.
        path: PathBuf,
        /// The topic asked for.
        topic: String,
        /// The topics there are, with their types.
        topics: Vec<(String, String)>,
    },
    /// No topic was named and the bag has no single camera topic.
    #[error("{}: {}", path.display(), if topics.is_empty() { "the bag has no sensor_msgs/msg/Image or CompressedImage topic".to_string() } else { format!("several image topics ({}): name one with --topic", topics.join(", ")) })]
    WhichTopic {
        /// The file.
        path: PathBuf,
        /// Its image topics.
        topics: Vec<String>,
    },
    /// The topic carries another message type.
    #[error("{}: topic {topic} carries {found}, not {}", path.display(), expected.join(" or "))]
    WrongType {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its type.
        found: String,
        /// The types that were expected.
        expected: Vec<&'static str>,
    },
    /// The topic's messages are not CDR.
    #[error("{}: topic {topic} is encoded as {found:?}, not cdr", path.display())]
    WrongEncoding {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its encoding.
        found: String,
    },
    /// A message does not decode as its type.
    #[error("{}: message {index} of {topic} (log time {log_time} ns): {source}", path.display())]
    Message {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its index on the topic, from 0.
        index: u64,
        /// Its log time, nanoseconds.
        log_time: u64,
        /// The field at fault.
        source: Box<CdrError>,
    },
    /// The MCAP writer failed.
    #[error("cannot write {}: {message}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
}

fn list_topics(topics: &[(String, String)]) -> String {
    if topics.is_empty() {
        return "no topics".into();
    }
    let t: Vec<String> = topics.iter().map(|(n, ty)| format!("{n} ({ty})")).collect();
    t.join(", ")
}

impl BagError {
    fn write(path: &Path, e: mcap::McapError) -> BagError {
        match e {
            mcap::McapError::Io(source) => BagError::Io { path: path.to_path_buf(), source },
            e => BagError::Write { path: path.to_path_buf(), message: e.to_string() },
        }
    }

    fn corrupt(path: &Path, what: &str, e: mcap::McapError) -> BagError {
        match e {
            mcap::McapError::UnexpectedEof => BagError::Truncated {
                path: path.to_path_buf(),
                detail: format!("it ends inside a record, {what}"),
            },
            mcap::McapError::Io(source) => BagError::Io { path: path.to_path_buf(), source },
            mcap::McapError::UnsupportedCompression(compression) => {
                BagError::Compressed { path: path.to_path_buf(), compression }
            }
            e => BagError::Corrupt {
                path: path.to_path_buf(),
                what: what.to_string(),
                message: e.to_string(),
            },
        }
    }
}
