//! The project's own messages (`contour_grouping_msgs`, defined in `msgs/msg/*.msg`) and their
//! construction from a [`FrameResult`].

use serde::{Deserialize, Serialize};

use super::msg::{Header, ros_message};
use crate::grouping::{Detection, FrameResult};
use crate::segments::Segment;

/// `contour_grouping_msgs/ContourSegment`: a grouped segment, `a` before `b` along the contour.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ContourSegment {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub support: u32,
    pub strength: f64,
}

/// `contour_grouping_msgs/SkeletonPoint`: a center point and its disk radius (pixels).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SkeletonPoint {
    pub x: f64,
    pub y: f64,
    pub r: f64,
}

/// `contour_grouping_msgs/ContourDetection`: one found object.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ContourDetection {
    pub model: String,
    pub score: f64,
    pub bbox: [f64; 4],
    pub segments: Vec<ContourSegment>,
    pub skeleton: Vec<SkeletonPoint>,
}

/// `contour_grouping_msgs/ContourArray`: all detections of one image.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ContourArray {
    pub header: Header,
    pub width: u32,
    pub height: u32,
    pub processing_ms: f64,
    pub detections: Vec<ContourDetection>,
}

ros_message! {
    ContourSegment => "contour_grouping_msgs",
    SkeletonPoint => "contour_grouping_msgs",
    ContourDetection => "contour_grouping_msgs",
    ContourArray => "contour_grouping_msgs",
}

impl From<&Segment> for ContourSegment {
    fn from(s: &Segment) -> Self {
        ContourSegment {
            a: s.a,
            b: s.b,
            support: u32::try_from(s.support).unwrap_or(u32::MAX),
            strength: s.strength,
        }
    }
}

impl From<&ContourSegment> for Segment {
    fn from(s: &ContourSegment) -> Self {
        Segment {
            a: s.a,
            b: s.b,
            support: s.support as usize,
            strength: s.strength,
        }
    }
}

impl From<&Detection> for ContourDetection {
    fn from(d: &Detection) -> Self {
        ContourDetection {
            model: d.model.clone(),
            score: d.score,
            bbox: d.bbox,
            segments: d.segments.iter().map(ContourSegment::from).collect(),
            skeleton: d
                .skeleton
                .iter()
                .map(|&[x, y, r]| SkeletonPoint { x, y, r })
                .collect(),
        }
    }
}

impl From<&ContourDetection> for Detection {
    fn from(d: &ContourDetection) -> Self {
        Detection {
            model: d.model.clone(),
            score: d.score,
            bbox: d.bbox,
            segments: d.segments.iter().map(Segment::from).collect(),
            skeleton: d.skeleton.iter().map(|p| [p.x, p.y, p.r]).collect(),
            evidence: Default::default(),
        }
    }
}

impl ContourArray {
    /// The message of one frame's result; `header` is the image's (stamp and frame_id).
    pub fn from_result(header: &Header, result: &FrameResult) -> Self {
        ContourArray {
            header: header.clone(),
            width: result.width,
            height: result.height,
            processing_ms: result.stats.elapsed_ms,
            detections: result
                .detections
                .iter()
                .map(ContourDetection::from)
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grouping::FrameStats;
    use crate::interfaces::{from_cdr, to_cdr};

    fn result() -> FrameResult {
        FrameResult {
            width: 64,
            height: 48,
            detections: vec![Detection {
                model: "bottle".into(),
                score: 0.75,
                bbox: [1.0, 2.0, 30.0, 40.0],
                segments: vec![Segment {
                    a: [1.0, 2.0],
                    b: [3.5, 4.0],
                    support: 9,
                    strength: 0.5,
                }],
                skeleton: vec![[10.0, 11.0, 3.0], [12.0, 13.0, 2.5]],
                evidence: Default::default(),
            }],
            stats: FrameStats {
                elapsed_ms: 4.5,
                ..FrameStats::default()
            },
        }
    }

    #[test]
    fn detections_round_trip_through_cdr() {
        let header = Header {
            frame_id: "cam".into(),
            ..Header::default()
        };
        let r = result();
        let msg = ContourArray::from_result(&header, &r);
        let back: ContourArray = from_cdr(&to_cdr(&msg).unwrap()).unwrap();
        assert_eq!(back, msg);
        let d = Detection::from(&back.detections[0]);
        assert_eq!(d, r.detections[0]);
        assert_eq!(back.header.frame_id, "cam");
        assert_eq!((back.width, back.height, back.processing_ms), (64, 48, 4.5));
    }
}
