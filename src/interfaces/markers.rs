//! What RViz shows of a frame: a [`FrameResult`] as a `MarkerArray` (skeleton walk, its disks,
//! the grouped segments, a label), the particle cloud as a `PoseArray` (as AMCL publishes
//! its particles) and the best walk as a `nav_msgs/Path`.
//!
//! Image pixel `(u, v)` is placed at `(u * s, v * s, 0)` in the image's `frame_id`, `s` the
//! metres-per-pixel scale: x right and y down, as in a camera optical frame.

use super::msg::{
    ColorRGBA, Header, Marker, MarkerArray, Path, Point, Pose, PoseArray, PoseStamped, Quaternion,
    Vector3,
};
use crate::grouping::{Detection, FrameResult, ParticleView};

/// Drawing parameters of the markers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerStyle {
    /// Metres per image pixel.
    pub metres_per_pixel: f64,
    /// Width of skeleton and segment lines, pixels.
    pub line_width_px: f64,
    /// Height of the label text, pixels.
    pub text_height_px: f64,
}

/// Marker namespaces, one per kind of drawing.
pub const NS_SKELETON: &str = "skeleton";
pub const NS_DISKS: &str = "disks";
pub const NS_SEGMENTS: &str = "segments";
pub const NS_LABEL: &str = "label";

const SKELETON_COLOR: ColorRGBA = ColorRGBA {
    r: 0.1,
    g: 0.9,
    b: 0.2,
    a: 1.0,
};
const DISK_COLOR: ColorRGBA = ColorRGBA {
    r: 0.1,
    g: 0.6,
    b: 1.0,
    a: 0.25,
};
const SEGMENT_COLOR: ColorRGBA = ColorRGBA {
    r: 1.0,
    g: 0.3,
    b: 0.1,
    a: 1.0,
};
const LABEL_COLOR: ColorRGBA = ColorRGBA {
    r: 1.0,
    g: 1.0,
    b: 1.0,
    a: 1.0,
};

fn point(s: f64, x: f64, y: f64) -> Point {
    Point {
        x: x * s,
        y: y * s,
        z: 0.0,
    }
}

fn marker(header: &Header, ns: &str, id: i32, type_: i32) -> Marker {
    Marker {
        header: header.clone(),
        ns: ns.to_string(),
        id,
        type_,
        action: Marker::ADD,
        ..Marker::default()
    }
}

/// The markers of one frame: first a `DELETEALL` (so the previous frame's vanish), then per
/// detection `k` (id `k`): the skeleton walk as a line strip, the grouped segments as a line
/// list (two points each, contour order), a `model score` label above the box, and one flat
/// cylinder per walk point with the disk's diameter (ids `k * 10000 + j`).
pub fn frame_markers(header: &Header, result: &FrameResult, style: &MarkerStyle) -> MarkerArray {
    let mut markers = vec![Marker {
        header: header.clone(),
        action: Marker::DELETEALL,
        ..Marker::default()
    }];
    for (k, d) in result.detections.iter().enumerate() {
        detection_markers(header, k as i32, d, style, &mut markers);
    }
    MarkerArray { markers }
}

fn detection_markers(
    header: &Header,
    k: i32,
    d: &Detection,
    style: &MarkerStyle,
    out: &mut Vec<Marker>,
) {
    let s = style.metres_per_pixel;
    let width = Vector3 {
        x: style.line_width_px * s,
        ..Vector3::default()
    };
    let mut walk = marker(header, NS_SKELETON, k, Marker::LINE_STRIP);
    walk.scale = width;
    walk.color = SKELETON_COLOR;
    walk.points = d.skeleton.iter().map(|p| point(s, p[0], p[1])).collect();
    out.push(walk);

    let mut segs = marker(header, NS_SEGMENTS, k, Marker::LINE_LIST);
    segs.scale = width;
    segs.color = SEGMENT_COLOR;
    segs.points = d
        .segments
        .iter()
        .flat_map(|g| [point(s, g.a[0], g.a[1]), point(s, g.b[0], g.b[1])])
        .collect();
    out.push(segs);

    let mut label = marker(header, NS_LABEL, k, Marker::TEXT_VIEW_FACING);
    label.pose.position = point(
        s,
        (d.bbox[0] + d.bbox[2]) / 2.0,
        d.bbox[1] - style.text_height_px,
    );
    label.scale.z = style.text_height_px * s;
    label.color = LABEL_COLOR;
    label.text = format!("{} {:.2}", d.model, d.score);
    out.push(label);

    for (j, p) in d.skeleton.iter().enumerate() {
        let mut disk = marker(header, NS_DISKS, k * 10000 + j as i32, Marker::CYLINDER);
        disk.pose.position = point(s, p[0], p[1]);
        disk.scale = Vector3 {
            x: 2.0 * p[2] * s,
            y: 2.0 * p[2] * s,
            z: style.line_width_px * s,
        };
        disk.color = DISK_COLOR;
        out.push(disk);
    }
}

/// The pose of the head of a walk: its last center point, heading from the point before it
/// (0 for a one-point walk); `None` for an empty walk.
pub fn head_pose(walk: &[[f64; 3]], s: f64) -> Option<Pose> {
    let last = walk.last()?;
    let yaw = match walk.len() {
        0 | 1 => 0.0,
        n => (last[1] - walk[n - 2][1]).atan2(last[0] - walk[n - 2][0]),
    };
    Some(Pose {
        position: point(s, last[0], last[1]),
        orientation: Quaternion::from_yaw(yaw),
    })
}

/// Every particle's current center point and heading (the AMCL particle-cloud convention).
pub fn particle_poses(header: &Header, particles: &[ParticleView], s: f64) -> PoseArray {
    PoseArray {
        header: header.clone(),
        poses: particles
            .iter()
            .filter_map(|p| head_pose(&p.walk, s))
            .collect(),
    }
}

/// A walk `[x, y, r]...` as a path: each point with the heading towards it from the previous.
pub fn walk_path(header: &Header, walk: &[[f64; 3]], s: f64) -> Path {
    Path {
        header: header.clone(),
        poses: (1..=walk.len())
            .filter_map(|n| head_pose(&walk[..n], s))
            .map(|pose| PoseStamped {
                header: header.clone(),
                pose,
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grouping::FrameStats;
    use crate::segments::Segment;

    const STYLE: MarkerStyle = MarkerStyle {
        metres_per_pixel: 0.01,
        line_width_px: 2.0,
        text_height_px: 12.0,
    };

    #[test]
    fn markers_start_with_deleteall_and_scale_pixels() {
        let header = Header {
            frame_id: "camera".into(),
            ..Header::default()
        };
        let result = FrameResult {
            width: 100,
            height: 100,
            detections: vec![Detection {
                model: "mug".into(),
                score: 0.5,
                bbox: [10.0, 20.0, 50.0, 80.0],
                segments: vec![Segment::new([10.0, 20.0], [10.0, 80.0])],
                skeleton: vec![[30.0, 25.0, 5.0], [30.0, 75.0, 6.0]],
                evidence: Default::default(),
            }],
            stats: FrameStats::default(),
        };
        let m = frame_markers(&header, &result, &STYLE).markers;
        assert_eq!(m[0].action, Marker::DELETEALL);
        assert_eq!(m.len(), 1 + 3 + 2);
        assert!(m.iter().all(|m| m.header.frame_id == "camera"));
        let walk = m.iter().find(|m| m.ns == NS_SKELETON).unwrap();
        assert_eq!(
            walk.points[1],
            Point {
                x: 0.3,
                y: 0.75,
                z: 0.0
            }
        );
        let segs = m.iter().find(|m| m.ns == NS_SEGMENTS).unwrap();
        assert_eq!(segs.points.len(), 2);
        assert!((segs.points[1].y - 0.8).abs() < 1e-12);
        let label = m.iter().find(|m| m.ns == NS_LABEL).unwrap();
        assert_eq!(label.text, "mug 0.50");
        let disk = m.iter().rfind(|m| m.ns == NS_DISKS).unwrap();
        assert!((disk.scale.x - 0.12).abs() < 1e-12);
        let empty = FrameResult {
            detections: vec![],
            ..result
        };
        assert_eq!(frame_markers(&header, &empty, &STYLE).markers.len(), 1);
    }

    #[test]
    fn particles_and_path_head_along_the_walk() {
        let h = Header::default();
        let walk = vec![[0.0, 0.0, 1.0], [0.0, 10.0, 1.0]];
        let p = particle_poses(
            &h,
            &[ParticleView {
                walk: walk.clone(),
                weight: 1.0,
            }],
            1.0,
        );
        assert_eq!(p.poses.len(), 1);
        assert!((p.poses[0].orientation.yaw() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(p.poses[0].position.y, 10.0);
        let path = walk_path(&h, &walk, 0.5);
        assert_eq!(path.poses.len(), 2);
        assert_eq!(path.poses[1].pose.position.y, 5.0);
    }
}
