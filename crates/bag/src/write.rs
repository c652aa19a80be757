//! Writing a bag as rosbag2's MCAP storage plugin does: profile `ros2`, one schema per
//! message type (encoding `ros2msg`, the full definition), one channel per topic (message
//! encoding `cdr`, the `offered_qos_profiles` metadata), log and publish times in
//! nanoseconds, and a `rosbag2` metadata record naming the ROS distribution.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use crate::msgs::Message;
use crate::BagError;

/// The ROS 2 distribution the bag says its definitions are from (the definitions mimesis
/// embeds are the same from Humble to Rolling).
pub const ROS_DISTRO: &str = "humble";

/// The QoS profile a topic's publisher offered, as rosbag2 records it for playback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// History depth (keep-last).
    pub depth: u32,
    /// Reliable (`true`) or best effort.
    pub reliable: bool,
    /// Transient local (late subscribers get the last messages) or volatile.
    pub transient_local: bool,
}

impl Default for Qos {
    /// Keep last 10, reliable, volatile: `rclcpp::QoS(10)`, what `robot_state_publisher`'s
    /// inputs and most drivers use; a reliable publisher serves best-effort subscribers too.
    fn default() -> Self {
        Qos { depth: 10, reliable: true, transient_local: false }
    }
}

impl Qos {
    /// The `offered_qos_profiles` YAML of rosbag2 (numeric enums, which every rosbag2 from
    /// Humble on reads; durations "infinite").
    pub fn yaml(&self) -> String {
        let inf = "\n    sec: 2147483647\n    nsec: 4294967295";
        format!(
            "- history: 1\n  depth: {}\n  reliability: {}\n  durability: {}\n  deadline:{inf}\n  lifespan:{inf}\n  liveliness: 1\n  liveliness_lease_duration:{inf}\n  avoid_ros_namespace_conventions: false",
            self.depth,
            if self.reliable { 1 } else { 2 },
            if self.transient_local { 1 } else { 2 },
        )
    }
}

/// How the bag's chunks are compressed (rosbag2's `--compression-format` for the MCAP
/// storage plugin's chunk compression: none by default, zstd or lz4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ChunkCompression {
    /// Uncompressed chunks (rosbag2's default).
    #[default]
    None,
    /// Zstandard (rosbag2's `zstd`).
    Zstd,
    /// LZ4 frames.
    Lz4,
}

impl ChunkCompression {
    fn mcap(self) -> Option<mcap::Compression> {
        match self {
            ChunkCompression::None => None,
            ChunkCompression::Zstd => Some(mcap::Compression::Zstd),
            ChunkCompression::Lz4 => Some(mcap::Compression::Lz4),
        }
    }
}

/// A topic added to a [`BagWriter`], carrying messages of type `M`.
#[derive(Debug, Clone)]
pub struct Topic<M> {
    channel: u16,
    name: String,
    _m: PhantomData<fn(&M)>,
}

impl<M> Topic<M> {
    /// The topic's name.
    pub fn name(&self) -> &str {
        &self.name
    }
}

/// What a finished bag holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    /// The file.
    pub path: PathBuf,
    /// Its size, bytes.
    pub bytes: u64,
    /// Messages per topic, in the order the topics were added.
    pub messages: Vec<(String, u64)>,
}

/// A rosbag2 MCAP file being written. It is written under a temporary name and renamed into
/// place by [`BagWriter::finish`], so a bag is complete or absent.
pub struct BagWriter {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    tmp: PathBuf,
    counts: Vec<(String, u64)>,
    schemas: BTreeMap<&'static str, u16>,
}

impl std::fmt::Debug for BagWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BagWriter").field("path", &self.path).field("counts", &self.counts).finish()
    }
}

impl BagWriter {
    /// Creates the bag `path` (its directory too), chunks uncompressed.
    pub fn create(path: &Path) -> Result<BagWriter, BagError> {
        BagWriter::create_with(path, ChunkCompression::None)
    }

    /// Creates the bag `path` (its directory too), its chunks compressed with `compression`.
    pub fn create_with(path: &Path, compression: ChunkCompression) -> Result<BagWriter, BagError> {
        let io = |source| BagError::Io { path: path.to_path_buf(), source };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.partial"));
        let file = File::create(&tmp).map_err(io)?;
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("mimesis ", env!("CARGO_PKG_VERSION"), " (mcap-rs)"))
            .compression(compression.mcap())
            .create(BufWriter::with_capacity(1 << 20, file))
            .map_err(|e| BagError::write(path, e))?;
        Ok(BagWriter {
            writer,
            path: path.to_path_buf(),
            tmp,
            counts: Vec::new(),
            schemas: BTreeMap::new(),
        })
    }

    /// Adds topic `name` for messages of type `M`, offered with `qos`.
    pub fn add_topic<M: Message>(&mut self, name: &str, qos: Qos) -> Result<Topic<M>, BagError> {
        let schema = match self.schemas.get(M::TYPE) {
            Some(&id) => id,
            None => {
                let id = self
                    .writer
                    .add_schema(M::TYPE, "ros2msg", M::definition().as_bytes())
                    .map_err(|e| BagError::write(&self.path, e))?;
                self.schemas.insert(M::TYPE, id);
                id
            }
        };
        let metadata = BTreeMap::from([("offered_qos_profiles".to_string(), qos.yaml())]);
        let channel = self
            .writer
            .add_channel(schema, name, "cdr", &metadata)
            .map_err(|e| BagError::write(&self.path, e))?;
        self.counts.push((name.to_string(), 0));
        Ok(Topic { channel, name: name.to_string(), _m: PhantomData })
    }

    /// Writes `msg` on `topic`, received at `log_time` (nanoseconds; the epoch, or the start
    /// of a simulation).
    pub fn write<M: Message>(
        &mut self,
        topic: &Topic<M>,
        log_time: u64,
        msg: &M,
    ) -> Result<(), BagError> {
        self.write_cdr(topic, log_time, &msg.to_cdr())
    }

    /// Writes a message already encoded as CDR.
    pub fn write_cdr<M>(
        &mut self,
        topic: &Topic<M>,
        log_time: u64,
        cdr: &[u8],
    ) -> Result<(), BagError> {
        let count = self.counts.iter_mut().find(|(n, _)| *n == topic.name).map(|c| &mut c.1);
        let sequence = count.as_ref().map_or(0, |c| **c as u32);
        let header = mcap::records::MessageHeader {
            channel_id: topic.channel,
            sequence,
            log_time,
            publish_time: log_time,
        };
        self.writer
            .write_to_known_channel(&header, cdr)
            .map_err(|e| BagError::write(&self.path, e))?;
        if let Some(c) = count {
            *c += 1;
        }
        Ok(())
    }

    /// Writes the summary and the `rosbag2` metadata record, and renames the file into place.
    pub fn finish(mut self) -> Result<Written, BagError> {
        let metadata = mcap::records::Metadata {
            name: "rosbag2".into(),
            metadata: BTreeMap::from([("ROS_DISTRO".to_string(), ROS_DISTRO.to_string())]),
        };
        let path = self.path.clone();
        self.writer.write_metadata(&metadata).map_err(|e| BagError::write(&path, e))?;
        self.writer.finish().map_err(|e| BagError::write(&path, e))?;
        let io = |source| BagError::Io { path: path.clone(), source };
        let file = self.writer.into_inner().into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        std::fs::rename(&self.tmp, &path).map_err(io)?;
        let bytes = std::fs::metadata(&path).map_err(io)?.len();
        Ok(Written { path, bytes, messages: std::mem::take(&mut self.counts) })
    }
}
