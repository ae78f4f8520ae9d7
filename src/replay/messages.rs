//! What the replay reads and writes, in ROS 2 message terms: which channels are images, how
//! a frame becomes a gray image for the [`Pipeline`], and how its result becomes the node's
//! two outputs (`contour_grouping_msgs/ContourArray` and `visualization_msgs/MarkerArray`).
//! The messages themselves, their CDR and their schema texts are [`crate::interfaces`]'.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use super::reader::{ChannelInfo, RawMessage, SchemaInfo, TopicInfo};
use super::rosbag2::{QosProfile, qos_yaml};
use crate::error::{Error, Result};
use crate::grouping::{NoObserver, Observer, Pipeline};
use crate::interfaces::{
    self, CompressedImage, ContourArray, DecodedImage, Header, Image, ImageLimits, MarkerArray,
    MarkerStyle, RosMessage,
};

/// Schema name of raw images.
pub const IMAGE_TYPE: &str = "sensor_msgs/msg/Image";
/// Schema name of compressed images.
pub const COMPRESSED_TYPE: &str = "sensor_msgs/msg/CompressedImage";
/// Depth of the result publishers' QoS (as recorded in `offered_qos_profiles`).
pub const RESULT_QOS_DEPTH: u32 = 5;

/// Whether a channel carries CDR images the replay can process.
pub fn is_image_channel(channel: &ChannelInfo) -> bool {
    channel.message_encoding == "cdr" && is_image_type(channel.type_name())
}

fn is_image_type(name: &str) -> bool {
    name == IMAGE_TYPE || name == COMPRESSED_TYPE
}

/// The image topics to process: `wanted` (each must be an image topic of the bag), or every
/// image topic when `wanted` is empty. An error names the topics the bag has.
pub fn select_image_topics(
    found: &[TopicInfo],
    wanted: &[String],
    input: &Path,
) -> Result<Vec<String>> {
    let is_image = |t: &TopicInfo| t.message_encoding == "cdr" && is_image_type(&t.type_name);
    let listing = || {
        if found.is_empty() {
            "none".to_string()
        } else {
            found
                .iter()
                .map(|t| format!("{} ({})", t.topic, t.type_name))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let mut images: Vec<String> = found
        .iter()
        .filter(|t| is_image(t))
        .map(|t| t.topic.clone())
        .collect();
    images.dedup();
    if wanted.is_empty() {
        if images.is_empty() {
            return Err(Error::input(
                input.display().to_string(),
                format!(
                    "has no image topic (sensor_msgs/msg/Image or CompressedImage in CDR); topics found: {}",
                    listing()
                ),
            ));
        }
        return Ok(images);
    }
    for w in wanted {
        if !images.contains(w) {
            return Err(Error::input(
                format!("--topic {w}"),
                format!(
                    "is not an image topic of {}; topics found: {}",
                    input.display(),
                    listing()
                ),
            ));
        }
    }
    let mut out = wanted.to_vec();
    out.dedup();
    Ok(out)
}

/// An image topic and the two topics its results go to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResultTopics {
    pub image: String,
    /// `contour_grouping_msgs/msg/ContourArray`.
    pub contours: String,
    /// `visualization_msgs/msg/MarkerArray`.
    pub markers: String,
}

/// Result topics: `<node>/contours` and `<node>/markers` like the live node for one image
/// topic; with several, each gets its image topic as a sub-namespace
/// (`<node>/camera/left/image/contours`).
pub fn result_topics(images: &[String], node: &str) -> Vec<ResultTopics> {
    let node = format!("/{}", node.trim_matches('/'));
    images
        .iter()
        .map(|image| {
            let base = if images.len() == 1 {
                node.clone()
            } else {
                format!("{node}/{}", image.trim_matches('/'))
            };
            ResultTopics {
                image: image.clone(),
                contours: format!("{base}/contours"),
                markers: format!("{base}/markers"),
            }
        })
        .collect()
}

fn result_channel<M: RosMessage>(topic: &str) -> Arc<ChannelInfo> {
    Arc::new(ChannelInfo {
        topic: topic.to_string(),
        message_encoding: "cdr".into(),
        metadata: BTreeMap::from([(
            "offered_qos_profiles".to_string(),
            qos_yaml(&[QosProfile::reliable(RESULT_QOS_DEPTH)]),
        )]),
        schema: Some(Arc::new(SchemaInfo {
            name: M::type_name(),
            encoding: "ros2msg".into(),
            data: M::schema().into_bytes(),
        })),
    })
}

/// The contours and markers channels of one image topic.
pub fn result_channels(topics: &ResultTopics) -> [Arc<ChannelInfo>; 2] {
    [
        result_channel::<ContourArray>(&topics.contours),
        result_channel::<MarkerArray>(&topics.markers),
    ]
}

/// How frames are decoded and drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSettings {
    pub limits: ImageLimits,
    pub style: MarkerStyle,
    /// The images are edge-strength maps, not photographs (the node's `input_is_edge_map`).
    pub edge_map_input: bool,
}

/// The live node's defaults (`config/node.yaml`): 1 mm per pixel, 2 px lines, 14 px labels,
/// images up to 16 Mpixel.
pub const DEFAULT_FRAME_SETTINGS: FrameSettings = FrameSettings {
    limits: ImageLimits {
        max_pixels: 16 << 20,
    },
    style: MarkerStyle {
        metres_per_pixel: 0.001,
        line_width_px: 2.0,
        text_height_px: 14.0,
    },
    edge_map_input: false,
};

impl Default for FrameSettings {
    fn default() -> Self {
        DEFAULT_FRAME_SETTINGS
    }
}

/// The serialized results of one frame.
#[derive(Debug, Clone)]
pub struct FrameOutput {
    /// `ContourArray` in CDR.
    pub contours: Vec<u8>,
    /// `MarkerArray` in CDR.
    pub markers: Vec<u8>,
    pub detections: usize,
}

/// Why a frame was not processed: a short category (counted in the summary) and the detail.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Skip {
    pub reason: String,
    pub detail: String,
}

impl Skip {
    fn new(reason: &str, detail: impl std::fmt::Display) -> Self {
        Skip {
            reason: reason.to_string(),
            detail: detail.to_string(),
        }
    }

    /// A frame whose processing panicked (the panic's message as detail).
    pub fn panic(payload: &(dyn std::any::Any + Send)) -> Self {
        let detail = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        Skip::new("pipeline panic", detail)
    }
}

/// Decodes an image message (raw or compressed, by its schema) to its header and its gray
/// (and, with colour, RGB) image.
pub fn decode_frame(
    message: &RawMessage,
    limits: ImageLimits,
) -> std::result::Result<(Header, DecodedImage), Skip> {
    let name = message.channel.type_name();
    if name == IMAGE_TYPE {
        let img: Image =
            interfaces::from_cdr(&message.data).map_err(|e| Skip::new("undecodable CDR", e))?;
        let decoded =
            interfaces::decode_image(&img, limits).map_err(|e| Skip::new("unusable image", e))?;
        Ok((img.header, decoded))
    } else if name == COMPRESSED_TYPE {
        let img: CompressedImage =
            interfaces::from_cdr(&message.data).map_err(|e| Skip::new("undecodable CDR", e))?;
        let decoded = interfaces::decode_compressed(&img, limits)
            .map_err(|e| Skip::new("unusable image", e))?;
        Ok((img.header, decoded))
    } else {
        Err(Skip::new("not an image", name))
    }
}

/// Decodes one image, runs the pipeline on it, and serializes the two result messages with
/// the image's header (stamp and frame_id copied).
pub fn process_frame(
    pipeline: &Pipeline,
    message: &RawMessage,
    settings: &FrameSettings,
) -> std::result::Result<FrameOutput, Skip> {
    process_frame_observed(pipeline, message, settings, &mut NoObserver)
}

/// [`process_frame`] with an observer (e.g. the Rerun timeline), given the header stamp.
pub fn process_frame_observed(
    pipeline: &Pipeline,
    message: &RawMessage,
    settings: &FrameSettings,
    observer: &mut dyn Observer,
) -> std::result::Result<FrameOutput, Skip> {
    let (header, decoded) = decode_frame(message, settings.limits)?;
    observer.set_stamp(header.stamp.as_nanos());
    let (input, colour) = decoded.input(settings.edge_map_input);
    let result = pipeline
        .run_coloured(input, colour, observer)
        .map_err(|e| Skip::new("pipeline error", e))?;
    let contours = ContourArray::from_result(&header, &result);
    let markers = interfaces::frame_markers(&header, &result, &settings.style);
    let encode = |e: Error| Skip::new("encoding error", e);
    Ok(FrameOutput {
        contours: interfaces::to_cdr(&contours).map_err(encode)?,
        markers: interfaces::to_cdr(&markers).map_err(encode)?,
        detections: result.detections.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grouping::FrameInput;

    fn topic(name: &str, ty: &str) -> TopicInfo {
        TopicInfo {
            topic: name.into(),
            type_name: ty.into(),
            message_encoding: "cdr".into(),
        }
    }

    #[test]
    fn image_topics_are_chosen_or_refused_by_name() {
        let found = [
            topic("/cam/image", IMAGE_TYPE),
            topic("/cam/compressed", COMPRESSED_TYPE),
            topic("/tf", "tf2_msgs/msg/TFMessage"),
        ];
        let p = Path::new("b.mcap");
        assert_eq!(
            select_image_topics(&found, &[], p).unwrap(),
            ["/cam/image", "/cam/compressed"]
        );
        let err = select_image_topics(&found, &["/tf".into()], p)
            .unwrap_err()
            .to_string();
        assert!(err.contains("/tf (tf2_msgs/msg/TFMessage)"), "{err}");
        let err = select_image_topics(&found[2..], &[], p)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("has no image topic") && err.contains("/tf"),
            "{err}"
        );
    }

    #[test]
    fn result_topics_follow_the_node() {
        let one = result_topics(&["/cam/image".into()], "contour_grouping");
        assert_eq!(one[0].contours, "/contour_grouping/contours");
        assert_eq!(one[0].markers, "/contour_grouping/markers");
        let two = result_topics(&["/a/image".into(), "/b/image".into()], "/cg/");
        assert_eq!(two[1].contours, "/cg/b/image/contours");
    }

    /// A 240x200 scene with one upright bottle.
    fn bottle_scene() -> crate::synth::Scene {
        use crate::synth::{Placement, SceneSpec, render};
        render(&SceneSpec {
            width: 240,
            height: 200,
            objects: vec![Placement::upright("bottle", [120.0, 100.0], 150.0)],
            seed: 5,
            ..SceneSpec::default()
        })
        .unwrap()
    }

    /// A frame that is an edge map (the object's outline, one pixel wide) is thresholded
    /// with `edge_map_input`: the results are the pipeline's on that edge map, not on Canny's
    /// edges of it as a photograph.
    #[test]
    fn edge_map_frames_are_thresholded_not_cannied() {
        let scene = bottle_scene();
        let edges = &scene.outlines[0];
        let header = Header {
            frame_id: "camera".into(),
            ..Header::default()
        };
        let message = RawMessage {
            channel: result_channel::<Image>("/camera/edges"),
            sequence: 0,
            log_time: 0,
            publish_time: 0,
            data: interfaces::to_cdr(&interfaces::gray_to_image(&header, edges)).unwrap(),
        };
        let params = crate::Params::default();
        let model = crate::model::build_builtin("bottle", &params.model).unwrap();
        let pipeline = Pipeline::new(params, vec![model]).unwrap();
        let settings = FrameSettings {
            edge_map_input: true,
            ..FrameSettings::default()
        };
        let as_map = process_frame(&pipeline, &message, &settings).unwrap();
        let want = pipeline
            .run(FrameInput::EdgeMap(edges), &mut NoObserver)
            .unwrap();
        assert!(!want.detections.is_empty(), "the outline is found");
        // The detections as recorded (the processing time aside).
        let recorded = |cdr: &[u8]| {
            interfaces::from_cdr::<ContourArray>(cdr)
                .unwrap()
                .detections
        };
        let want_msg = ContourArray::from_result(&header, &want);
        assert_eq!(recorded(&as_map.contours), want_msg.detections);
        assert_eq!(as_map.detections, want.detections.len());
        let as_photo = process_frame(&pipeline, &message, &FrameSettings::default()).unwrap();
        assert_ne!(
            recorded(&as_photo.contours),
            want_msg.detections,
            "Canny on the edge map groups the same"
        );
    }

    /// A colour frame (rgb8) gives the engine its colour image too: the recorded detections
    /// are those of [`Pipeline::run_coloured`], region contrast included, not those of the
    /// gray image alone.
    #[test]
    fn colour_frames_are_scored_with_their_colours() {
        let scene = bottle_scene();
        let gray = &scene.image;
        let header = Header::default();
        let message = RawMessage {
            channel: result_channel::<Image>("/camera/image_raw"),
            sequence: 0,
            log_time: 0,
            publish_time: 0,
            data: crate::replay::bagmaker::encode_frame(
                gray,
                &header,
                crate::replay::bagmaker::FrameFormat::Rgb8,
            )
            .unwrap(),
        };
        let params = crate::Params::default();
        let model = crate::model::build_builtin("bottle", &params.model).unwrap();
        let pipeline = Pipeline::new(params, vec![model]).unwrap();
        let got = process_frame(&pipeline, &message, &FrameSettings::default()).unwrap();
        let recorded = interfaces::from_cdr::<ContourArray>(&got.contours)
            .unwrap()
            .detections;
        let colour = image::DynamicImage::ImageLuma8(gray.clone()).to_rgb8();
        let coloured = pipeline
            .run_coloured(FrameInput::Image(gray), Some(&colour), &mut NoObserver)
            .unwrap();
        let gray_only = pipeline
            .run(FrameInput::Image(gray), &mut NoObserver)
            .unwrap();
        assert!(!coloured.detections.is_empty(), "the bottle is found");
        let msg =
            |r: &crate::grouping::FrameResult| ContourArray::from_result(&header, r).detections;
        assert_eq!(recorded, msg(&coloured));
        assert_ne!(
            recorded,
            msg(&gray_only),
            "the region contrast changed nothing"
        );
    }

    #[test]
    fn result_channels_carry_full_schemas_and_qos() {
        let [c, m] = result_channels(&result_topics(&["/i".into()], "n")[0]);
        let cs = c.schema.as_ref().unwrap();
        assert_eq!(cs.name, "contour_grouping_msgs/msg/ContourArray");
        let text = String::from_utf8(cs.data.clone()).unwrap();
        assert!(text.contains("MSG: std_msgs/Header"), "{text}");
        assert!(
            text.contains("MSG: contour_grouping_msgs/ContourDetection"),
            "{text}"
        );
        assert_eq!(m.type_name(), "visualization_msgs/msg/MarkerArray");
        assert!(c.metadata["offered_qos_profiles"].contains("reliable"));
    }
}
