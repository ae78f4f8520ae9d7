//! Recordings made from synthetic frame sequences ([`crate::synth::sequence`]): an object
//! moving through clutter, recorded like a camera driver would (raw `sensor_msgs/Image` or
//! `CompressedImage`), with the true object pose on a second topic. The bags in `bags/` and
//! the large benchmark bags are made with this.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use image::{GrayImage, ImageFormat};

use super::reader::{ChannelInfo, SchemaInfo};
use super::rosbag2::{QosProfile, qos_yaml};
use super::writer::{BagWriter, Layout, Recorded};
use crate::error::{Error, Result};
use crate::interfaces::{
    self, CompressedImage, Header, Image, Point, Pose, PoseStamped, Quaternion, RosMessage, Time,
};
use crate::synth::{self, SceneSpec};

/// How frames are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameFormat {
    /// Raw `sensor_msgs/Image`, `mono8`.
    Mono8,
    /// Raw `sensor_msgs/Image`, `rgb8` (the gray value in all three channels).
    Rgb8,
    /// `sensor_msgs/CompressedImage`, PNG.
    Png,
    /// `sensor_msgs/CompressedImage`, JPEG.
    Jpeg,
}

impl std::str::FromStr for FrameFormat {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "mono8" => FrameFormat::Mono8,
            "rgb8" => FrameFormat::Rgb8,
            "png" => FrameFormat::Png,
            "jpeg" => FrameFormat::Jpeg,
            _ => {
                return Err(Error::input(
                    format!("frame format `{s}`"),
                    "is not one of mono8, rgb8, png, jpeg",
                ));
            }
        })
    }
}

/// A recording to make.
#[derive(Debug, Clone)]
pub struct BagSpec {
    /// The first frame's scene; its objects move by `velocity` pixels per frame.
    pub scene: SceneSpec,
    pub velocity: [f64; 2],
    /// Frames recorded.
    pub frames: usize,
    /// Distinct frames rendered; the sequence repeats after this many (the object starts
    /// over), so long bags cost `period` frames of memory. `0` = `frames`.
    pub period: usize,
    pub fps: f64,
    pub format: FrameFormat,
    /// Image topic, e.g. `/camera/image_raw`.
    pub topic: String,
    /// Topic of the true object pose (`geometry_msgs/PoseStamped`, pixels); empty = none.
    pub truth_topic: String,
    pub frame_id: String,
    /// Header stamp of the first frame (nanoseconds since the epoch).
    pub start_ns: u64,
    /// Recorder delay: log time = stamp + this (nanoseconds).
    pub latency_ns: u64,
}

impl Default for BagSpec {
    fn default() -> Self {
        BagSpec {
            scene: SceneSpec::default(),
            velocity: [2.0, 0.0],
            frames: 30,
            period: 0,
            fps: 10.0,
            format: FrameFormat::Mono8,
            topic: "/camera/image_raw".into(),
            truth_topic: "/synth/truth".into(),
            frame_id: "camera".into(),
            start_ns: 1_700_000_000_000_000_000,
            latency_ns: 2_000_000,
        }
    }
}

fn channel<M: RosMessage>(topic: &str, qos: QosProfile) -> Arc<ChannelInfo> {
    Arc::new(ChannelInfo {
        topic: topic.to_string(),
        message_encoding: "cdr".into(),
        metadata: BTreeMap::from([("offered_qos_profiles".to_string(), qos_yaml(&[qos]))]),
        schema: Some(Arc::new(SchemaInfo {
            name: M::type_name(),
            encoding: "ros2msg".into(),
            data: M::schema().into_bytes(),
        })),
    })
}

/// One frame as the message its format names, in CDR.
pub fn encode_frame(gray: &GrayImage, header: &Header, format: FrameFormat) -> Result<Vec<u8>> {
    match format {
        FrameFormat::Mono8 => interfaces::to_cdr(&interfaces::gray_to_image(header, gray)),
        FrameFormat::Rgb8 => {
            let data = gray.as_raw().iter().flat_map(|&v| [v, v, v]).collect();
            interfaces::to_cdr(&Image {
                header: header.clone(),
                height: gray.height(),
                width: gray.width(),
                encoding: "rgb8".into(),
                is_bigendian: 0,
                step: gray.width() * 3,
                data,
            })
        }
        FrameFormat::Png | FrameFormat::Jpeg => {
            let (f, name) = if format == FrameFormat::Png {
                (ImageFormat::Png, "png")
            } else {
                (ImageFormat::Jpeg, "jpeg")
            };
            let mut data = Vec::new();
            gray.write_to(&mut std::io::Cursor::new(&mut data), f)
                .map_err(|e| Error::image("synthetic frame", e))?;
            interfaces::to_cdr(&CompressedImage {
                header: header.clone(),
                format: format!("mono8; {name} compressed"),
                data,
            })
        }
    }
}

/// Renders the sequence and records it to `output`.
pub fn make_bag(spec: &BagSpec, output: &Path, layout: Layout) -> Result<Recorded> {
    if spec.frames == 0 || spec.fps <= 0.0 || !spec.fps.is_finite() {
        return Err(Error::input(
            "bag spec",
            "needs at least one frame and a positive frame rate",
        ));
    }
    let period = if spec.period == 0 {
        spec.frames
    } else {
        spec.period.min(spec.frames)
    };
    let scenes = synth::sequence(&spec.scene, period, spec.velocity)?;
    let mut writer = BagWriter::create(output, layout)?;
    let image_channel = match spec.format {
        FrameFormat::Mono8 | FrameFormat::Rgb8 => {
            channel::<Image>(&spec.topic, QosProfile::reliable(5))
        }
        FrameFormat::Png | FrameFormat::Jpeg => {
            channel::<CompressedImage>(&spec.topic, QosProfile::reliable(5))
        }
    };
    let image_id = writer.channel(&image_channel)?;
    let truth_id = if spec.truth_topic.is_empty() {
        None
    } else {
        let c = channel::<PoseStamped>(&spec.truth_topic, QosProfile::reliable(10));
        Some(writer.channel(&c)?)
    };
    let step_ns = (1e9 / spec.fps).round() as u64;
    for i in 0..spec.frames {
        let scene = &scenes[i % period];
        let stamp_ns = spec.start_ns + i as u64 * step_ns;
        let header = Header {
            stamp: Time::from_nanos(stamp_ns as i64),
            frame_id: spec.frame_id.clone(),
        };
        let log = stamp_ns + spec.latency_ns;
        let data = encode_frame(&scene.image, &header, spec.format)?;
        writer.write(image_id, None, log, stamp_ns, &data)?;
        if let (Some(id), Some(object)) = (truth_id, scene.truth.objects.first()) {
            let pose = PoseStamped {
                header: header.clone(),
                pose: Pose {
                    position: Point {
                        x: object.center[0],
                        y: object.center[1],
                        z: 0.0,
                    },
                    orientation: Quaternion::from_yaw(object.rotation),
                },
            };
            writer.write(id, None, log, stamp_ns, &interfaces::to_cdr(&pose)?)?;
        }
    }
    writer.finish()
}
