//! Offline replay of ROS 2 recordings: a rosbag2 MCAP bag (a `.mcap` file or a rosbag2
//! directory) is read as a stream, every image (`sensor_msgs/Image` or `CompressedImage` in
//! CDR) goes through the same [`crate::Pipeline`] the live node runs, and the results are
//! recorded, with the input, into a new rosbag2 MCAP on the node's topics
//! (`<node>/contours`, `<node>/markers`) at the image's log time.
//!
//! Damage in the input (a truncated file, a chunk with a bad CRC, a channel with an undefined
//! schema, a message whose CDR is cut short) is reported and skipped; the output is always a
//! finished MCAP, also when the replay is interrupted.

pub mod bagmaker;
pub mod messages;
pub mod reader;
pub mod rosbag2;
pub mod run;
pub mod writer;

pub use messages::{DEFAULT_FRAME_SETTINGS, FrameOutput, FrameSettings, ResultTopics, Skip};
pub use reader::{BagReader, ChannelInfo, Event, Problem, RawMessage, SchemaInfo, TopicInfo};
pub use run::{Progress, ReplayOptions, ReplaySummary, replay, replay_observed};
pub use writer::{BagWriter, Layout, Recorded};
