//! A streaming MCAP reader that survives damage: it frames the file's records itself (opcode,
//! length, body), hands each body to the `mcap` crate's record parser, and reads one chunk at a
//! time. A truncated file, a chunk with a bad CRC or an undecodable body, and channels whose
//! schema was never defined become [`Problem`]s in the stream instead of ending it, so the
//! replay can report them and go on with the rest.
//!
//! Memory is bounded by the largest record (one chunk, decompressed), not by the file.

use std::collections::{BTreeMap, HashMap, HashSet, VecDeque};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::{Record, op};

use crate::error::{Error, Result};

/// The schema of a channel, as stored in the bag.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct SchemaInfo {
    /// Message type, e.g. `sensor_msgs/msg/Image`.
    pub name: String,
    /// Schema encoding, e.g. `ros2msg`.
    pub encoding: String,
    /// The schema text (for `ros2msg`: the concatenated message definitions).
    pub data: Vec<u8>,
}

/// A channel (topic) of the bag.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ChannelInfo {
    pub topic: String,
    /// Message encoding, e.g. `cdr`.
    pub message_encoding: String,
    /// Channel metadata (`offered_qos_profiles`, `topic_type_hash`, ...).
    pub metadata: BTreeMap<String, String>,
    /// `None` for a channel stored without a schema (schema id 0).
    pub schema: Option<Arc<SchemaInfo>>,
}

impl ChannelInfo {
    /// The message type (schema name), or `""` without a schema.
    pub fn type_name(&self) -> &str {
        self.schema.as_ref().map_or("", |s| s.name.as_str())
    }
}

/// One message read from the bag.
#[derive(Debug, Clone)]
pub struct RawMessage {
    pub channel: Arc<ChannelInfo>,
    pub sequence: u32,
    /// Nanoseconds (the recorder's receive time in rosbag2).
    pub log_time: u64,
    /// Nanoseconds (the publisher's send time when known).
    pub publish_time: u64,
    /// The serialized message (CDR for ROS 2 bags).
    pub data: Vec<u8>,
}

/// Damage found while reading; the reader goes on after each (except where it cannot).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Problem {
    /// The file ends inside a record or before its footer; nothing after `offset` is read.
    Truncated {
        file: PathBuf,
        offset: u64,
        reason: String,
    },
    /// A chunk whose CRC does not match, or that cannot be decompressed or parsed; its
    /// records (messages and any schema or channel in it) are skipped.
    BadChunk {
        file: PathBuf,
        offset: u64,
        reason: String,
    },
    /// A top-level record whose body cannot be parsed; skipped.
    BadRecord {
        file: PathBuf,
        offset: u64,
        opcode: u8,
        reason: String,
    },
    /// A channel refers to a schema id that the bag never defines; its messages are skipped.
    UnknownSchema { topic: String, schema_id: u16 },
    /// Messages on a channel id that was never defined (e.g. defined in a skipped chunk);
    /// reported once per channel id, the messages are skipped.
    UnknownChannel { file: PathBuf, channel_id: u16 },
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Problem::Truncated {
                file,
                offset,
                reason,
            } => write!(
                f,
                "{}: truncated at byte {offset}: {reason}; the rest of the file is lost",
                file.display()
            ),
            Problem::BadChunk {
                file,
                offset,
                reason,
            } => write!(
                f,
                "{}: chunk at byte {offset} skipped: {reason}",
                file.display()
            ),
            Problem::BadRecord {
                file,
                offset,
                opcode,
                reason,
            } => write!(
                f,
                "{}: record (opcode {opcode:#04x}) at byte {offset} skipped: {reason}",
                file.display()
            ),
            Problem::UnknownSchema { topic, schema_id } => write!(
                f,
                "channel {topic}: refers to schema {schema_id}, which the bag does not define; its messages are skipped"
            ),
            Problem::UnknownChannel { file, channel_id } => write!(
                f,
                "{}: messages on undefined channel id {channel_id} skipped",
                file.display()
            ),
        }
    }
}

/// What the reader yields, in file order.
#[derive(Debug, Clone)]
pub enum Event {
    Message(RawMessage),
    Problem(Problem),
}

/// Record framing over one MCAP file: `opcode:u8 length:u64 body`.
struct Framer {
    path: PathBuf,
    input: BufReader<File>,
    offset: u64,
    len: u64,
}

/// One framed record, or the reason framing stopped.
enum Framed {
    Record {
        opcode: u8,
        offset: u64,
        body: Vec<u8>,
    },
    End,
    Truncated {
        offset: u64,
        reason: String,
    },
}

impl Framer {
    fn open(path: &Path) -> Result<Self> {
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        let mut framer = Framer {
            path: path.to_path_buf(),
            input: BufReader::with_capacity(1 << 20, file),
            offset: 0,
            len,
        };
        let mut magic = [0u8; 8];
        if len < 8 || framer.input.read_exact(&mut magic).is_err() || magic != mcap::MAGIC {
            return Err(Error::input(
                path.display().to_string(),
                "is not an MCAP file (no MCAP magic at its start)",
            ));
        }
        framer.offset = 8;
        Ok(framer)
    }

    fn seek(&mut self, offset: u64) -> Result<()> {
        self.input
            .seek(SeekFrom::Start(offset))
            .map_err(|e| Error::io(&self.path, e))?;
        self.offset = offset;
        Ok(())
    }

    fn next(&mut self) -> Result<Framed> {
        let start = self.offset;
        let remaining = self.len.saturating_sub(start);
        if remaining == 0 {
            return Ok(Framed::Truncated {
                offset: start,
                reason: "the file ends without a footer".into(),
            });
        }
        if remaining < 9 {
            return Ok(Framed::Truncated {
                offset: start,
                reason: format!("{remaining} stray bytes where a record should start"),
            });
        }
        let mut head = [0u8; 9];
        self.input
            .read_exact(&mut head)
            .map_err(|e| Error::io(&self.path, e))?;
        let opcode = head[0];
        let body_len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        if body_len > remaining - 9 {
            return Ok(Framed::Truncated {
                offset: start,
                reason: format!(
                    "record (opcode {opcode:#04x}) needs {body_len} bytes, only {} remain",
                    remaining - 9
                ),
            });
        }
        let mut body = vec![0u8; body_len as usize];
        self.input
            .read_exact(&mut body)
            .map_err(|e| Error::io(&self.path, e))?;
        self.offset = start + 9 + body_len;
        if opcode == op::FOOTER {
            return Ok(Framed::End);
        }
        Ok(Framed::Record {
            opcode,
            offset: start,
            body,
        })
    }
}

/// Channel and schema records seen so far in one file (ids are per file).
#[derive(Default)]
struct Linker {
    schemas: HashMap<u16, Arc<SchemaInfo>>,
    channels: HashMap<u16, Arc<ChannelInfo>>,
    /// Channels whose schema is missing, and unknown ids already reported.
    dead_channels: HashSet<u16>,
    reported_unknown: HashSet<u16>,
}

impl Linker {
    /// Links one non-chunk record; messages and problems go to `out`.
    fn take(&mut self, path: &Path, record: Record<'_>, out: &mut VecDeque<Event>) {
        match record {
            Record::Schema { header, data } => {
                self.schemas.insert(
                    header.id,
                    Arc::new(SchemaInfo {
                        name: header.name,
                        encoding: header.encoding,
                        data: data.into_owned(),
                    }),
                );
            }
            Record::Channel(ch) => {
                let schema = match ch.schema_id {
                    0 => None,
                    id => match self.schemas.get(&id) {
                        Some(s) => Some(s.clone()),
                        None => {
                            if self.dead_channels.insert(ch.id) {
                                out.push_back(Event::Problem(Problem::UnknownSchema {
                                    topic: ch.topic,
                                    schema_id: id,
                                }));
                            }
                            return;
                        }
                    },
                };
                let info = ChannelInfo {
                    topic: ch.topic,
                    message_encoding: ch.message_encoding,
                    metadata: ch.metadata,
                    schema,
                };
                match self.channels.get(&ch.id) {
                    Some(old) if **old == info => {}
                    _ => {
                        self.channels.insert(ch.id, Arc::new(info));
                    }
                }
            }
            Record::Message { header, data } => match self.channels.get(&header.channel_id) {
                Some(channel) => out.push_back(Event::Message(RawMessage {
                    channel: channel.clone(),
                    sequence: header.sequence,
                    log_time: header.log_time,
                    publish_time: header.publish_time,
                    data: data.into_owned(),
                })),
                None => {
                    let id = header.channel_id;
                    if !self.dead_channels.contains(&id) && self.reported_unknown.insert(id) {
                        out.push_back(Event::Problem(Problem::UnknownChannel {
                            file: path.to_path_buf(),
                            channel_id: id,
                        }));
                    }
                }
            },
            _ => {}
        }
    }
}

/// Streams the messages of one or more MCAP files (a rosbag2 split bag) in file order.
pub struct BagReader {
    files: VecDeque<PathBuf>,
    current: Option<(Framer, Linker)>,
    pending: VecDeque<Event>,
    /// Bytes of all files, and bytes of finished files plus the current offset.
    total_bytes: u64,
    done_bytes: u64,
}

impl BagReader {
    /// Reads `files` one after the other.
    pub fn new(files: Vec<PathBuf>) -> Result<Self> {
        let mut total_bytes = 0;
        for f in &files {
            total_bytes += std::fs::metadata(f).map_err(|e| Error::io(f, e))?.len();
        }
        Ok(BagReader {
            files: files.into(),
            current: None,
            pending: VecDeque::new(),
            total_bytes,
            done_bytes: 0,
        })
    }

    /// Total size of the input files (bytes).
    pub fn total_bytes(&self) -> u64 {
        self.total_bytes
    }

    /// Bytes read so far.
    pub fn position(&self) -> u64 {
        self.done_bytes + self.current.as_ref().map_or(0, |(f, _)| f.offset)
    }

    /// The next event; `Err` only for I/O failures and files that are not MCAP at all.
    pub fn next_event(&mut self) -> Option<Result<Event>> {
        loop {
            if let Some(ev) = self.pending.pop_front() {
                return Some(Ok(ev));
            }
            if self.current.is_none() {
                let path = self.files.pop_front()?;
                // The summary's schemas and channels (when the file has them) link messages
                // whose channel record was in a chunk lost to damage.
                let linker = match summary_linker(&path) {
                    Ok(l) => l.unwrap_or_default(),
                    Err(e) => return Some(Err(e)),
                };
                match Framer::open(&path) {
                    Ok(framer) => self.current = Some((framer, linker)),
                    Err(e) => return Some(Err(e)),
                }
            }
            let (framer, linker) = self.current.as_mut().expect("a current file");
            let framed = match framer.next() {
                Ok(f) => f,
                Err(e) => {
                    self.finish_file();
                    return Some(Err(e));
                }
            };
            match framed {
                Framed::End => self.finish_file(),
                Framed::Truncated { offset, reason } => {
                    let file = framer.path.clone();
                    self.finish_file();
                    self.pending.push_back(Event::Problem(Problem::Truncated {
                        file,
                        offset,
                        reason,
                    }));
                }
                Framed::Record {
                    opcode,
                    offset,
                    body,
                } => {
                    let path = framer.path.clone();
                    let stop = read_record(&path, opcode, offset, &body, linker, &mut self.pending);
                    if stop {
                        self.finish_file();
                    }
                }
            }
        }
    }

    fn finish_file(&mut self) {
        if let Some((framer, _)) = self.current.take() {
            self.done_bytes += framer.len;
        }
    }
}

impl Iterator for BagReader {
    type Item = Result<Event>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_event()
    }
}

/// Handles one framed record; returns true at the end of the data section.
fn read_record(
    path: &Path,
    opcode: u8,
    offset: u64,
    body: &[u8],
    linker: &mut Linker,
    out: &mut VecDeque<Event>,
) -> bool {
    match opcode {
        op::DATA_END => return true,
        op::SCHEMA | op::CHANNEL | op::MESSAGE | op::CHUNK => {}
        _ => return false, // indexes, statistics, attachments, metadata: not needed to replay
    }
    let record = match mcap::parse_record(opcode, body) {
        Ok(r) => r,
        Err(e) => {
            let reason = e.to_string();
            out.push_back(Event::Problem(if opcode == op::CHUNK {
                Problem::BadChunk {
                    file: path.to_path_buf(),
                    offset,
                    reason,
                }
            } else {
                Problem::BadRecord {
                    file: path.to_path_buf(),
                    offset,
                    opcode,
                    reason,
                }
            }));
            return false;
        }
    };
    let Record::Chunk { header, data } = record else {
        linker.take(path, record, out);
        return false;
    };
    // The whole chunk is decoded (and its CRC checked) before any of its records is used.
    let records: std::result::Result<Vec<_>, _> = match mcap::read::ChunkReader::new(header, &data)
    {
        Ok(reader) => reader.collect(),
        Err(e) => Err(e),
    };
    match records {
        Ok(records) => {
            for r in records {
                linker.take(path, r, out);
            }
        }
        Err(e) => out.push_back(Event::Problem(Problem::BadChunk {
            file: path.to_path_buf(),
            offset,
            reason: e.to_string(),
        })),
    }
    false
}

/// A topic of the bag, as listed by its summary (or a scan when it has none).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct TopicInfo {
    pub topic: String,
    /// Schema name (message type); `""` without a schema.
    pub type_name: String,
    pub message_encoding: String,
}

/// The topics of `files`: from each file's summary section when it has one, else by reading
/// the file through (a damaged or unfinished file).
pub fn survey(files: &[PathBuf]) -> Result<Vec<TopicInfo>> {
    let mut topics = std::collections::BTreeSet::new();
    for path in files {
        let infos = match summary_linker(path)? {
            Some(linker) => linker.channels.into_values().collect(),
            None => scan_channels(path)?,
        };
        for c in infos {
            topics.insert(TopicInfo {
                topic: c.topic.clone(),
                type_name: c.type_name().to_string(),
                message_encoding: c.message_encoding.clone(),
            });
        }
    }
    Ok(topics.into_iter().collect())
}

/// The schemas and channels of the summary section, or `None` without a usable one.
fn summary_linker(path: &Path) -> Result<Option<Linker>> {
    let mut framer = Framer::open(path)?;
    // Footer record (1 + 8 + 20 bytes) and the closing magic (8 bytes).
    const TAIL: u64 = 9 + 20 + 8;
    if framer.len < 8 + TAIL {
        return Ok(None);
    }
    framer.seek(framer.len - TAIL)?;
    let mut tail = [0u8; TAIL as usize];
    framer
        .input
        .read_exact(&mut tail)
        .map_err(|e| Error::io(path, e))?;
    if tail[0] != op::FOOTER || &tail[29..] != mcap::MAGIC {
        return Ok(None);
    }
    let summary_start = u64::from_le_bytes(tail[9..17].try_into().expect("8 bytes"));
    if summary_start < 8 || summary_start >= framer.len - TAIL {
        return Ok(None);
    }
    framer.seek(summary_start)?;
    let mut linker = Linker::default();
    let mut sink = VecDeque::new();
    loop {
        match framer.next()? {
            Framed::Record { opcode, body, .. } if matches!(opcode, op::SCHEMA | op::CHANNEL) => {
                match mcap::parse_record(opcode, &body) {
                    Ok(r) => linker.take(path, r, &mut sink),
                    Err(_) => return Ok(None),
                }
            }
            Framed::Record { .. } => {}
            Framed::End => break,
            Framed::Truncated { .. } => return Ok(None),
        }
    }
    if linker.channels.is_empty() {
        return Ok(None);
    }
    // Problems found in the summary are found again in the data section and reported there.
    linker.dead_channels.clear();
    Ok(Some(linker))
}

/// Every channel defined anywhere in the readable part of the file.
fn scan_channels(path: &Path) -> Result<Vec<Arc<ChannelInfo>>> {
    let mut framer = Framer::open(path)?;
    let mut linker = Linker::default();
    let mut sink = VecDeque::new();
    while let Framed::Record {
        opcode,
        offset,
        body,
    } = framer.next()?
    {
        if read_record(path, opcode, offset, &body, &mut linker, &mut sink) {
            break;
        }
        sink.clear();
    }
    Ok(linker.channels.into_values().collect())
}
