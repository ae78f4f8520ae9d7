//! The rosbag2 side of a bag: finding the MCAP files of a rosbag2 directory from its
//! `metadata.yaml`, writing that file (version 9, ROS 2 Jazzy) for a directory we record,
//! and the QoS profile text rosbag2 stores per topic (`offered_qos_profiles`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The `metadata.yaml` version written (rosbag2 in Jazzy writes 9).
pub const METADATA_VERSION: u32 = 9;

/// The MCAP files of a bag: the file itself, or the files of a rosbag2 directory in the order
/// its `metadata.yaml` lists them (all `*.mcap` in name order when it has none).
pub fn bag_files(input: &Path) -> Result<Vec<PathBuf>> {
    if !input.is_dir() {
        if !input.exists() {
            return Err(Error::input(input.display().to_string(), "does not exist"));
        }
        return Ok(vec![input.to_path_buf()]);
    }
    let meta = input.join("metadata.yaml");
    let files: Vec<PathBuf> = if meta.exists() {
        let text = std::fs::read_to_string(&meta).map_err(|e| Error::io(&meta, e))?;
        let doc: InputMetadataFile = serde_norway::from_str(&text)
            .map_err(|e| Error::input(meta.display().to_string(), e))?;
        let info = doc.rosbag2_bagfile_information;
        if info.storage_identifier != "mcap" {
            return Err(Error::input(
                meta.display().to_string(),
                format!(
                    "storage `{}` is not supported (only mcap)",
                    info.storage_identifier
                ),
            ));
        }
        if !info.compression_mode.is_empty() && info.compression_mode.to_lowercase() != "none" {
            return Err(Error::input(
                meta.display().to_string(),
                format!(
                    "compression mode `{}` is not supported (record with MCAP chunk compression instead)",
                    info.compression_mode
                ),
            ));
        }
        info.relative_file_paths
            .iter()
            .map(|p| input.join(Path::new(p).file_name().unwrap_or_default()))
            .collect()
    } else {
        let mut found: Vec<PathBuf> = std::fs::read_dir(input)
            .map_err(|e| Error::io(input, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
            .collect();
        found.sort();
        found
    };
    if files.is_empty() {
        return Err(Error::input(
            input.display().to_string(),
            "holds no .mcap file",
        ));
    }
    if let Some(missing) = files.iter().find(|f| !f.exists()) {
        return Err(Error::input(
            missing.display().to_string(),
            "is listed in metadata.yaml but missing",
        ));
    }
    Ok(files)
}

#[derive(Deserialize)]
struct InputMetadataFile {
    rosbag2_bagfile_information: InputMetadata,
}

/// The part of an input `metadata.yaml` the replay needs.
#[derive(Deserialize)]
struct InputMetadata {
    storage_identifier: String,
    relative_file_paths: Vec<String>,
    #[serde(default)]
    compression_mode: String,
}

/// A ROS 2 duration or time as rosbag2 writes it in QoS profiles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QosTime {
    pub sec: i64,
    pub nsec: i64,
}

/// `RMW_DURATION_INFINITE` as rosbag2 writes it.
pub const QOS_INFINITE: QosTime = QosTime {
    sec: 9_223_372_036,
    nsec: 854_775_807,
};

/// One offered QoS profile, in the version-9 spelling (names, not enum numbers).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QosProfile {
    pub history: String,
    pub depth: u32,
    pub reliability: String,
    pub durability: String,
    pub deadline: QosTime,
    pub lifespan: QosTime,
    pub liveliness: String,
    pub liveliness_lease_duration: QosTime,
    pub avoid_ros_namespace_conventions: bool,
}

impl QosProfile {
    /// Reliable, volatile, keep-last `depth`: the live node's publishers.
    pub fn reliable(depth: u32) -> Self {
        QosProfile {
            history: "keep_last".into(),
            depth,
            reliability: "reliable".into(),
            durability: "volatile".into(),
            deadline: QOS_INFINITE,
            lifespan: QOS_INFINITE,
            liveliness: "automatic".into(),
            liveliness_lease_duration: QOS_INFINITE,
            avoid_ros_namespace_conventions: false,
        }
    }
}

/// The YAML text of a list of profiles, as stored in an MCAP channel's
/// `offered_qos_profiles` metadata.
pub fn qos_yaml(profiles: &[QosProfile]) -> String {
    serde_norway::to_string(profiles).expect("QoS profiles serialize")
}

/// Parses `offered_qos_profiles` text back (an empty list for empty or unreadable text).
pub fn parse_qos(text: &str) -> Vec<QosProfile> {
    serde_norway::from_str(text).unwrap_or_default()
}

/// One topic of a recorded bag, for `metadata.yaml`.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicRecord {
    pub name: String,
    pub type_name: String,
    pub serialization_format: String,
    pub offered_qos_profiles: String,
    pub type_description_hash: String,
    pub message_count: u64,
}

/// What `metadata.yaml` says about a recorded MCAP file.
#[derive(Debug, Clone, PartialEq)]
pub struct BagSummary {
    /// File name of the MCAP file inside the bag directory.
    pub file: String,
    pub start_ns: u64,
    pub end_ns: u64,
    pub message_count: u64,
    pub topics: Vec<TopicRecord>,
}

/// The `rosbag2_bagfile_information` document (version 9) for `bag`.
pub fn metadata_yaml(bag: &BagSummary, ros_distro: &str) -> String {
    let duration = bag.end_ns.saturating_sub(bag.start_ns);
    let topics: Vec<serde_json::Value> = bag
        .topics
        .iter()
        .map(|t| {
            serde_json::json!({
                "topic_metadata": {
                    "name": t.name,
                    "type": t.type_name,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": parse_qos(&t.offered_qos_profiles),
                    "type_description_hash": t.type_description_hash,
                },
                "message_count": t.message_count,
            })
        })
        .collect();
    let doc = serde_json::json!({
        "rosbag2_bagfile_information": {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": { "nanoseconds": duration },
            "starting_time": { "nanoseconds_since_epoch": bag.start_ns },
            "message_count": bag.message_count,
            "topics_with_message_count": topics,
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [bag.file],
            "files": [{
                "path": bag.file,
                "starting_time": { "nanoseconds_since_epoch": bag.start_ns },
                "duration": { "nanoseconds": duration },
                "message_count": bag.message_count,
            }],
            "custom_data": null,
            "ros_distro": ros_distro,
        }
    });
    serde_norway::to_string(&doc).expect("metadata serializes")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qos_round_trips_through_yaml() {
        let q = vec![QosProfile::reliable(10)];
        let text = qos_yaml(&q);
        assert!(text.contains("reliability: reliable"), "{text}");
        assert_eq!(parse_qos(&text), q);
        assert!(parse_qos("").is_empty());
    }

    #[test]
    fn metadata_lists_the_file_and_topics() {
        let bag = BagSummary {
            file: "out_0.mcap".into(),
            start_ns: 10,
            end_ns: 35,
            message_count: 3,
            topics: vec![TopicRecord {
                name: "/camera/image".into(),
                type_name: "sensor_msgs/msg/Image".into(),
                serialization_format: "cdr".into(),
                offered_qos_profiles: qos_yaml(&[QosProfile::reliable(5)]),
                type_description_hash: String::new(),
                message_count: 3,
            }],
        };
        let text = metadata_yaml(&bag, "jazzy");
        let back: serde_json::Value = serde_norway::from_str(&text).unwrap();
        let info = &back["rosbag2_bagfile_information"];
        assert_eq!(info["version"], 9);
        assert_eq!(info["duration"]["nanoseconds"], 25);
        assert_eq!(info["relative_file_paths"][0], "out_0.mcap");
        let topic = &info["topics_with_message_count"][0];
        assert_eq!(
            topic["topic_metadata"]["offered_qos_profiles"][0]["depth"],
            5
        );
        assert_eq!(topic["message_count"], 3);
    }

    #[test]
    fn directory_files_come_from_metadata() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("b_0.mcap"), b"x").unwrap();
        std::fs::write(
            dir.path().join("metadata.yaml"),
            "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  relative_file_paths: [b_0.mcap]\n",
        )
        .unwrap();
        assert_eq!(
            bag_files(dir.path()).unwrap(),
            vec![dir.path().join("b_0.mcap")]
        );
        std::fs::write(
            dir.path().join("metadata.yaml"),
            "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths: [b_0.db3]\n",
        )
        .unwrap();
        let err = bag_files(dir.path()).unwrap_err().to_string();
        assert!(err.contains("sqlite3"), "{err}");
    }
}
