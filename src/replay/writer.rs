//! Recording the replay's output: a `ros2`-profile MCAP (chunked, zstd, with message indexes,
//! statistics and the summary section) that rosbag2 reads, either as a single file or as a
//! rosbag2 directory with `metadata.yaml`.
//!
//! The file is written under a `.part` name and renamed only once finished, so the output
//! path never holds an unfinished MCAP.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::{MessageHeader, Metadata};

use super::reader::ChannelInfo;
use super::rosbag2::{BagSummary, TopicRecord, metadata_yaml};
use crate::error::{Error, Result};

/// The distribution named in the recorded metadata.
pub const ROS_DISTRO: &str = "jazzy";

/// How the output is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// One `.mcap` file at the output path.
    File,
    /// A rosbag2 directory at the output path: `<name>_0.mcap` and `metadata.yaml`.
    Rosbag2Dir,
}

/// Where a finished recording is.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded {
    /// The MCAP file.
    pub mcap: PathBuf,
    /// The rosbag2 directory, for [`Layout::Rosbag2Dir`].
    pub directory: Option<PathBuf>,
    pub message_count: u64,
}

/// A streaming MCAP recorder.
pub struct BagWriter {
    writer: mcap::Writer<BufWriter<File>>,
    part: PathBuf,
    target: PathBuf,
    directory: Option<PathBuf>,
    /// Output channel per input channel, keyed by the `Arc`'s address (kept alive here).
    by_input: HashMap<usize, (Arc<ChannelInfo>, u16)>,
    topics: BTreeMap<u16, TopicRecord>,
    sequence: HashMap<u16, u32>,
    start_ns: u64,
    end_ns: u64,
    count: u64,
}

impl BagWriter {
    /// Starts a recording at `output`. A rosbag2 directory must not exist yet or be empty.
    pub fn create(output: &Path, layout: Layout) -> Result<Self> {
        let (target, directory) = match layout {
            Layout::File => {
                if let Some(parent) = output.parent().filter(|p| !p.as_os_str().is_empty()) {
                    std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
                }
                (output.to_path_buf(), None)
            }
            Layout::Rosbag2Dir => {
                if output.exists()
                    && std::fs::read_dir(output)
                        .map_err(|e| Error::io(output, e))?
                        .next()
                        .is_some()
                {
                    return Err(Error::input(
                        output.display().to_string(),
                        "already exists and is not empty; remove it or choose another output",
                    ));
                }
                std::fs::create_dir_all(output).map_err(|e| Error::io(output, e))?;
                let name = output
                    .file_name()
                    .map_or("bag".to_string(), |n| n.to_string_lossy().into_owned());
                (
                    output.join(format!("{name}_0.mcap")),
                    Some(output.to_path_buf()),
                )
            }
        };
        let mut part = target.clone().into_os_string();
        part.push(".part");
        let part = PathBuf::from(part);
        let file = File::create(&part).map_err(|e| Error::io(&part, e))?;
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("contour_grouping ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .create(BufWriter::with_capacity(1 << 20, file))
            .map_err(|e| mcap_error(&part, e))?;
        Ok(BagWriter {
            writer,
            part,
            target,
            directory,
            by_input: HashMap::new(),
            topics: BTreeMap::new(),
            sequence: HashMap::new(),
            start_ns: u64::MAX,
            end_ns: 0,
            count: 0,
        })
    }

    /// The output channel for `info` (schema and channel records added on first use).
    pub fn channel(&mut self, info: &Arc<ChannelInfo>) -> Result<u16> {
        let key = Arc::as_ptr(info) as usize;
        if let Some((_, id)) = self.by_input.get(&key) {
            return Ok(*id);
        }
        let schema_id = match &info.schema {
            Some(s) => self
                .writer
                .add_schema(&s.name, &s.encoding, &s.data)
                .map_err(|e| mcap_error(&self.part, e))?,
            None => 0,
        };
        let id = self
            .writer
            .add_channel(
                schema_id,
                &info.topic,
                &info.message_encoding,
                &info.metadata,
            )
            .map_err(|e| mcap_error(&self.part, e))?;
        self.by_input.insert(key, (info.clone(), id));
        self.topics.entry(id).or_insert_with(|| TopicRecord {
            name: info.topic.clone(),
            type_name: info.type_name().to_string(),
            serialization_format: info.message_encoding.clone(),
            offered_qos_profiles: info
                .metadata
                .get("offered_qos_profiles")
                .cloned()
                .unwrap_or_default(),
            type_description_hash: info
                .metadata
                .get("topic_type_hash")
                .cloned()
                .unwrap_or_default(),
            message_count: 0,
        });
        Ok(id)
    }

    /// Writes one message; `sequence` `None` numbers the channel's messages 1, 2, ...
    pub fn write(
        &mut self,
        channel: u16,
        sequence: Option<u32>,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<()> {
        let counter = self.sequence.entry(channel).or_insert(0);
        *counter = counter.wrapping_add(1);
        let header = MessageHeader {
            channel_id: channel,
            sequence: sequence.unwrap_or(*counter),
            log_time,
            publish_time,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| mcap_error(&self.part, e))?;
        if let Some(t) = self.topics.get_mut(&channel) {
            t.message_count += 1;
        }
        self.start_ns = self.start_ns.min(log_time);
        self.end_ns = self.end_ns.max(log_time);
        self.count += 1;
        Ok(())
    }

    /// Writes the `rosbag2` metadata record and the summary, closes the file, moves it to its
    /// name and, for a directory, writes `metadata.yaml`.
    pub fn finish(mut self) -> Result<Recorded> {
        let file_name = self
            .target
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let summary = BagSummary {
            file: file_name,
            start_ns: if self.count == 0 { 0 } else { self.start_ns },
            end_ns: self.end_ns,
            message_count: self.count,
            topics: self.topics.values().cloned().collect(),
        };
        let yaml = metadata_yaml(&summary, ROS_DISTRO);
        // rosbag2's MCAP storage keeps the bag information (without the top-level key) here.
        let info = yaml
            .split_once('\n')
            .map(|(_, rest)| dedent(rest))
            .unwrap_or_default();
        self.writer
            .write_metadata(&Metadata {
                name: "rosbag2".into(),
                metadata: BTreeMap::from([
                    ("serialized_metadata".to_string(), info),
                    ("ROS_DISTRO".to_string(), ROS_DISTRO.to_string()),
                ]),
            })
            .map_err(|e| mcap_error(&self.part, e))?;
        self.writer
            .finish()
            .map_err(|e| mcap_error(&self.part, e))?;
        let buffered = self.writer.into_inner();
        let file = buffered
            .into_inner()
            .map_err(|e| Error::io(&self.part, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(&self.part, e))?;
        drop(file);
        std::fs::rename(&self.part, &self.target).map_err(|e| Error::io(&self.target, e))?;
        if let Some(dir) = &self.directory {
            let meta = dir.join("metadata.yaml");
            std::fs::write(&meta, yaml).map_err(|e| Error::io(&meta, e))?;
        }
        Ok(Recorded {
            mcap: self.target,
            directory: self.directory,
            message_count: self.count,
        })
    }
}

/// Removes two leading spaces from every line (one YAML nesting level).
fn dedent(text: &str) -> String {
    text.lines()
        .map(|l| l.strip_prefix("  ").unwrap_or(l))
        .collect::<Vec<_>>()
        .join("\n")
}

fn mcap_error(path: &Path, e: mcap::McapError) -> Error {
    Error::input(path.display().to_string(), format!("writing MCAP: {e}"))
}
