//! Reading a bag: its topics from the MCAP summary, then one topic's messages in file order,
//! streamed (memory holds one chunk, not the file), each decoded from CDR as the type the
//! caller asks for after the channel's schema name and encoding are checked.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use mcap::sans_io::summary_reader::{SummaryReadEvent, SummaryReader};

use crate::msgs::{CompressedImage, Image, Message};
use crate::BagError;

/// The 8 bytes that open (and close) every MCAP file.
pub const MCAP_MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Whether the file at `path` starts like an MCAP file.
pub fn is_mcap(path: &Path) -> bool {
    let mut head = [0u8; 8];
    File::open(path).and_then(|mut f| f.read_exact(&mut head)).is_ok() && &head == MCAP_MAGIC
}

/// A topic of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    /// The topic's name (`/camera/image_raw`).
    pub name: String,
    /// Its message type (`sensor_msgs/msg/Image`; empty when the channel has no schema).
    pub message_type: String,
    /// Its message encoding (`cdr`).
    pub encoding: String,
    /// Messages on it, as the summary's statistics count them.
    pub messages: u64,
}

/// A bag opened for reading.
#[derive(Debug, Clone)]
pub struct Bag {
    path: PathBuf,
    topics: Vec<TopicInfo>,
}

fn summary(path: &Path, file: &mut File) -> Result<Option<mcap::Summary>, BagError> {
    let io = |source| BagError::Io { path: path.to_path_buf(), source };
    let size = file.seek(SeekFrom::End(0)).map_err(io)?;
    let mut tail = [0u8; 8];
    if size >= 16 {
        file.seek(SeekFrom::End(-8)).map_err(io)?;
        file.read_exact(&mut tail).map_err(io)?;
    }
    if size < 16 || &tail != MCAP_MAGIC {
        return Err(BagError::Truncated {
            path: path.to_path_buf(),
            detail: format!(
                "it does not end with the MCAP magic (the recording was cut after {size} bytes)"
            ),
        });
    }
    let mut reader = SummaryReader::new_with_options(
        mcap::sans_io::summary_reader::SummaryReaderOptions::default()
            .with_file_size(size)
            .with_record_length_limit(size as usize),
    );
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| BagError::corrupt(path, "its summary", e))? {
            SummaryReadEvent::ReadRequest(n) => {
                let buf = reader.insert(n);
                let read = file.read(buf).map_err(io)?;
                reader.notify_read(read);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let pos = file.seek(to).map_err(io)?;
                reader.notify_seeked(pos);
            }
        }
    }
    Ok(reader.finish())
}

impl Bag {
    /// Opens `path`: checks that it is an MCAP file, complete (it ends with the footer and
    /// the magic), and reads its topics from the summary (or, for a file written without one,
    /// from a pass over its records).
    pub fn open(path: &Path) -> Result<Bag, BagError> {
        let io = |source| BagError::Io { path: path.to_path_buf(), source };
        let mut file = File::open(path).map_err(io)?;
        let mut head = [0u8; 8];
        let n = file.read(&mut head).map_err(io)?;
        if &head[..n] != MCAP_MAGIC {
            return Err(BagError::NotMcap { path: path.to_path_buf() });
        }
        let topics = match summary(path, &mut file)? {
            Some(s) if !s.channels.is_empty() => {
                let counts = s.stats.as_ref().map(|st| st.channel_message_counts.clone());
                let mut channels: Vec<_> = s.channels.values().collect();
                channels.sort_by_key(|c| c.id);
                channels
                    .into_iter()
                    .map(|c| TopicInfo {
                        name: c.topic.clone(),
                        message_type: c.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default(),
                        encoding: c.message_encoding.clone(),
                        messages: counts
                            .as_ref()
                            .and_then(|m| m.get(&c.id).copied())
                            .unwrap_or_default(),
                    })
                    .collect()
            }
            _ => scan_topics(path)?,
        };
        Ok(Bag { path: path.to_path_buf(), topics })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The topics, in channel order.
    pub fn topics(&self) -> &[TopicInfo] {
        &self.topics
    }

    /// The topic `name`, or [`BagError::NoTopic`] listing the topics there are.
    pub fn topic(&self, name: &str) -> Result<&TopicInfo, BagError> {
        self.topics.iter().find(|t| t.name == name).ok_or_else(|| BagError::NoTopic {
            path: self.path.clone(),
            topic: name.to_string(),
            topics: self.topics.iter().map(|t| (t.name.clone(), t.message_type.clone())).collect(),
        })
    }

    fn check(&self, name: &str, types: &[&'static str]) -> Result<&TopicInfo, BagError> {
        let t = self.topic(name)?;
        if !types.contains(&t.message_type.as_str()) {
            return Err(BagError::WrongType {
                path: self.path.clone(),
                topic: name.to_string(),
                found: t.message_type.clone(),
                expected: types.to_vec(),
            });
        }
        if t.encoding != "cdr" {
            return Err(BagError::WrongEncoding {
                path: self.path.clone(),
                topic: name.to_string(),
                found: t.encoding.clone(),
            });
        }
        Ok(t)
    }

    /// The messages of topic `name` as type `M`, in file order, with their log times
    /// (nanoseconds). An error when the topic is missing or carries another type.
    pub fn messages<M: Message>(&self, name: &str) -> Result<Messages<M>, BagError> {
        self.check(name, &[M::TYPE])?;
        Messages::open(&self.path, name, |_, data| M::from_cdr(data))
    }

    /// The images of topic `name`: `sensor_msgs/msg/Image` or `sensor_msgs/msg/CompressedImage`.
    pub fn images(&self, name: &str) -> Result<Messages<ImageMessage>, BagError> {
        self.check(name, &[Image::TYPE, CompressedImage::TYPE])?;
        Messages::open(&self.path, name, |ty, data| {
            if ty == Image::TYPE {
                Image::from_cdr(data).map(ImageMessage::Raw)
            } else {
                CompressedImage::from_cdr(data).map(ImageMessage::Compressed)
            }
        })
    }

    /// The camera topic to read when none is named: `/camera/image_raw` when the bag has
    /// it (whatever its type), else its only image topic; an error naming the image topics
    /// otherwise.
    pub fn default_image_topic(&self) -> Result<&TopicInfo, BagError> {
        // The conventional name first, whatever it carries (reading it then says if it is
        // not images).
        if let Some(t) = self.topics.iter().find(|t| t.name == "/camera/image_raw") {
            return Ok(t);
        }
        let images: Vec<&TopicInfo> = self
            .topics
            .iter()
            .filter(|t| t.message_type == Image::TYPE || t.message_type == CompressedImage::TYPE)
            .collect();
        match images.as_slice() {
            [one] => Ok(one),
            _ => Err(BagError::WhichTopic {
                path: self.path.clone(),
                topics: images.iter().map(|t| t.name.clone()).collect(),
            }),
        }
    }
}

/// Lists the topics of a bag without a summary, by reading its records.
fn scan_topics(path: &Path) -> Result<Vec<TopicInfo>, BagError> {
    let file =
        File::open(path).map_err(|source| BagError::Io { path: path.to_path_buf(), source })?;
    let mut topics: Vec<(u16, TopicInfo)> = Vec::new();
    for m in mcap::io::MessageReader::new_with_options(BufReader::new(file), limited(path)) {
        let m = m.map_err(|e| BagError::corrupt(path, "its records", e))?;
        match topics.iter_mut().find(|(id, _)| *id == m.channel.id) {
            Some((_, t)) => t.messages += 1,
            None => topics.push((
                m.channel.id,
                TopicInfo {
                    name: m.channel.topic.clone(),
                    message_type: m
                        .channel
                        .schema
                        .as_ref()
                        .map(|s| s.name.clone())
                        .unwrap_or_default(),
                    encoding: m.channel.message_encoding.clone(),
                    messages: 1,
                },
            )),
        }
    }
    Ok(topics.into_iter().map(|(_, t)| t).collect())
}

/// Reader options for `path`: no record longer than the file (so a corrupt length cannot make
/// the reader allocate more than the file holds).
fn limited(path: &Path) -> mcap::sans_io::LinearReaderOptions {
    let size = std::fs::metadata(path).map_or(u64::MAX, |m| m.len());
    mcap::sans_io::LinearReaderOptions::default()
        .with_record_length_limit(usize::try_from(size).unwrap_or(usize::MAX))
}

/// An image message of either kind.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImageMessage {
    /// `sensor_msgs/msg/Image`.
    Raw(Image),
    /// `sensor_msgs/msg/CompressedImage`.
    Compressed(CompressedImage),
}

impl ImageMessage {
    /// The header.
    pub fn header(&self) -> &crate::msgs::Header {
        match self {
            ImageMessage::Raw(i) => &i.header,
            ImageMessage::Compressed(c) => &c.header,
        }
    }
}

type Decode<M> = fn(&str, &[u8]) -> Result<M, crate::cdr::CdrError>;

/// The messages of one topic, streamed in file order: `(log time in ns, message)`.
pub struct Messages<M> {
    path: PathBuf,
    topic: String,
    reader: mcap::io::MessageReader<BufReader<File>>,
    decode: Decode<M>,
    index: u64,
    done: bool,
    _m: PhantomData<fn() -> M>,
}

impl<M> std::fmt::Debug for Messages<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Messages").field("path", &self.path).field("topic", &self.topic).finish()
    }
}

impl<M> Messages<M> {
    fn open(path: &Path, topic: &str, decode: Decode<M>) -> Result<Messages<M>, BagError> {
        let file =
            File::open(path).map_err(|source| BagError::Io { path: path.to_path_buf(), source })?;
        Ok(Messages {
            path: path.to_path_buf(),
            topic: topic.to_string(),
            reader: mcap::io::MessageReader::new_with_options(
                BufReader::with_capacity(1 << 20, file),
                limited(path),
            ),
            decode,
            index: 0,
            done: false,
            _m: PhantomData,
        })
    }
}

impl<M> Iterator for Messages<M> {
    type Item = Result<(u64, M), BagError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        for m in self.reader.by_ref() {
            let m = match m {
                Ok(m) => m,
                Err(e) => {
                    self.done = true;
                    let what = format!("after message {} of {}", self.index, self.topic);
                    return Some(Err(BagError::corrupt(&self.path, &what, e)));
                }
            };
            if m.channel.topic != self.topic {
                continue;
            }
            let ty = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
            let index = self.index;
            self.index += 1;
            return Some(match (self.decode)(ty, &m.data) {
                Ok(msg) => Ok((m.log_time, msg)),
                Err(source) => {
                    self.done = true;
                    Err(BagError::Message {
                        path: self.path.clone(),
                        topic: self.topic.clone(),
                        index,
                        log_time: m.log_time,
                        source: Box::new(source),
                    })
                }
            });
        }
        self.done = true;
        None
    }
}
