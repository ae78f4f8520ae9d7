//! The reference shape model (Sects. 1, 6, 7): skeleton paths of a binary shape, each a
//! sequence of N equidistant points with the radius of the maximal disk at each point.

use image::{DynamicImage, GrayImage};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::params::ModelParams;
use crate::skeleton::{self, Skeleton};
use crate::synth::Shape;

/// Version of the model file format this build reads and writes.
pub const MODEL_FORMAT_VERSION: u32 = 1;

/// One sample point of a skeleton path: position and maximal-disk radius (model pixels).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathPoint {
    pub x: f64,
    pub y: f64,
    pub r: f64,
}

/// A skeleton path between two endpoints; the order of `points` is the direction of
/// traversal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelPath {
    pub points: Vec<PathPoint>,
}

/// A shape model: its skeleton paths and the outline it came from, in model coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapeModel {
    /// Must equal [`MODEL_FORMAT_VERSION`].
    pub format_version: u32,
    /// Class name (`bottle`), used as the detection label.
    pub name: String,
    /// Where the shape came from (file name or built-in silhouette).
    pub source: String,
    /// The model's own scale: width and height of the shape's bounding box (pixels).
    pub width: f64,
    pub height: f64,
    /// Skeleton paths; the first is the main one.
    pub paths: Vec<ModelPath>,
    /// Outer contour of the shape (closed polygon), in model coordinates.
    pub outline: Vec<[f64; 2]>,
    /// A line drawing's own lines (open polylines, model coordinates): every drawn part (an
    /// apple's leaf, the side of a mug behind its handle), without the joins that closed the
    /// shape (a giraffe's legs cut by the drawing's border). When present, they — not
    /// `outline` — are the contour a placement is verified against. Empty for a mask.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lines: Vec<Vec<[f64; 2]>>,
    /// Where the drawing stops short of closing the object: its free line ends, each as
    /// `[point, outward unit direction]` (model coordinates). The grouped contour may follow
    /// the image's segments on from there (a giraffe's legs below the drawing).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub open_ends: Vec<[[f64; 2]; 2]>,
    /// Borders of a mask's holes (closed polygons, model coordinates): the rest of the
    /// object's contour (a mug handle's inner side). Placements are verified against the
    /// outer border alone; the grouped contour also takes the segments along these (Sect. 3,
    /// step 4). Empty for a line drawing, whose `lines` hold every drawn part.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub holes: Vec<Vec<[f64; 2]>>,
    /// What was done to the input (gaps closed, parts chosen, ...).
    pub notes: Vec<String>,
}

/// Builds a model from a filled mask (nonzero = inside): the DCE-pruned skeleton's kept paths
/// (main path first), each resampled to `params.samples` points with maximal-disk radii, and
/// the outer border as a polygon. Coordinates: pixels, origin at the top-left corner of the
/// shape's bounding box. A disk-like shape (its skeleton collapses to a point) is an
/// [`Error::Shape`] saying "degenerate".
pub fn build_from_mask(
    mask: &GrayImage,
    name: &str,
    source: &str,
    params: &ModelParams,
) -> Result<ShapeModel> {
    Ok(build_with_skeleton(mask, name, source, params)?.0)
}

/// Like [`build_from_mask`], also returning the skeleton (for previews and inspection).
pub fn build_with_skeleton(
    mask: &GrayImage,
    name: &str,
    source: &str,
    params: &ModelParams,
) -> Result<(ShapeModel, Skeleton)> {
    let what = if source.is_empty() { name } else { source };
    let skel = skeleton::skeletonize(mask, what, params)?;
    let paths = skel
        .routes
        .iter()
        .map(|route| {
            let chain = skeleton::paths::chain(&skel.graph, route);
            let pts = skeleton::paths::resample(&chain, params.samples, params.path_smoothing);
            let points = pts
                .iter()
                .map(|&q| {
                    let r = skeleton::paths::radius_at(&skel.ft, &skel.inside, q[0], q[1]);
                    let m = skel.to_model(q);
                    PathPoint {
                        x: m[0],
                        y: m[1],
                        r,
                    }
                })
                .collect();
            ModelPath { points }
        })
        .collect();
    let outline =
        skeleton::contour::simplify_outline(&skel.borders.outer, params.outline_tolerance, 0.5)
            .into_iter()
            .map(|q| skel.to_model(q))
            .collect();
    let holes = skel
        .borders
        .holes
        .iter()
        .map(|h| {
            skeleton::contour::simplify_outline(h, params.outline_tolerance, 0.0)
                .into_iter()
                .map(|q| skel.to_model(q))
                .collect()
        })
        .collect();
    let (width, height) = skel.bbox_size();
    let mut notes = skel.notes.clone();
    notes.push(format!(
        "skeleton: {} end points, {} junctions, {} paths kept",
        skel.graph.ends().len(),
        skel.graph
            .nodes
            .iter()
            .filter(|n| n.kind == skeleton::graph::NodeKind::Junction)
            .count(),
        skel.routes.len()
    ));
    let model = ShapeModel {
        format_version: MODEL_FORMAT_VERSION,
        name: name.to_string(),
        source: source.to_string(),
        width,
        height,
        paths,
        outline,
        lines: Vec::new(),
        open_ends: Vec::new(),
        holes,
        notes,
    };
    Ok((model, skel))
}

/// Builds a model from an image: a filled mask, or a line drawing (thin dark outlines on a
/// light ground, like the ETHZ hand-drawn models) whose open ends are joined and whose
/// enclosed regions are filled. `notes` say which it was and what was done.
pub fn build_from_image(
    img: &DynamicImage,
    name: &str,
    source: &str,
    params: &ModelParams,
) -> Result<ShapeModel> {
    Ok(build_image_with_skeleton(img, name, source, params)?.0)
}

/// Like [`build_from_image`], also returning the skeleton.
pub fn build_image_with_skeleton(
    img: &DynamicImage,
    name: &str,
    source: &str,
    params: &ModelParams,
) -> Result<(ShapeModel, Skeleton)> {
    let what = if source.is_empty() { name } else { source };
    let drawing = skeleton::drawing::read(&img.to_luma8(), params, what)?;
    let mut notes = drawing.notes;
    let (mut model, skel) = build_with_skeleton(&drawing.mask, name, source, params)?;
    notes.append(&mut model.notes);
    model.notes = notes;
    let (ox, oy) = (skel.offset.0 as f64, skel.offset.1 as f64);
    model.lines = drawing
        .lines
        .iter()
        .map(|l| {
            l.iter()
                .map(|q| skel.to_model([q[0] - ox, q[1] - oy]))
                .collect()
        })
        .collect();
    model.open_ends = drawing
        .open_ends
        .iter()
        .map(|[q, d]| [skel.to_model([q[0] - ox, q[1] - oy]), *d])
        .collect();
    if !model.lines.is_empty() {
        // The drawn lines already hold the holes' sides.
        model.holes.clear();
    }
    Ok((model, skel))
}

/// The mask of a built-in silhouette ([`Shape::builtin`]), `params.builtin_height` pixels
/// per unit of shape height (the silhouettes are about one unit tall).
pub fn builtin_mask(name: &str, params: &ModelParams) -> Result<GrayImage> {
    let shape = Shape::builtin(name).ok_or_else(|| {
        Error::input(
            format!("built-in shape `{name}`"),
            format!("unknown; built-in shapes: {}", Shape::BUILTIN.join(", ")),
        )
    })?;
    Ok(rasterize(&shape, params.builtin_height))
}

/// Rasterises a shape (unit coordinates, about `[-0.5, 0.5]` tall) at `height` pixels per
/// unit into a square mask of side `2 * height`, the unit origin at its center.
pub fn rasterize(shape: &Shape, height: u32) -> GrayImage {
    let h = height as f64;
    let side = 2 * height;
    GrayImage::from_fn(side, side, |x, y| {
        let u = [(x as f64 + 0.5) / h - 1.0, (y as f64 + 0.5) / h - 1.0];
        image::Luma([if shape.contains(u) { 255 } else { 0 }])
    })
}

/// Builds the model of a built-in silhouette (the project's own drawings, never ETHZ data).
pub fn build_builtin(name: &str, params: &ModelParams) -> Result<ShapeModel> {
    let mask = builtin_mask(name, params)?;
    build_from_mask(&mask, name, &format!("builtin:{name}"), params)
}

impl ShapeModel {
    /// Reads a model file, checking its format version.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// Parses a model from JSON; `what` names it in errors.
    pub fn from_json(text: &str, what: &str) -> Result<Self> {
        let probe: serde_json::Value = serde_json::from_str(text).map_err(|e| Error::Model {
            what: what.to_string(),
            reason: format!("not JSON: {e}"),
        })?;
        let version = probe.get("format_version").and_then(|v| v.as_u64());
        if version != Some(MODEL_FORMAT_VERSION as u64) {
            return Err(Error::Model {
                what: what.to_string(),
                reason: format!(
                    "format_version {} is not supported (this build reads {MODEL_FORMAT_VERSION})",
                    version.map_or("missing".to_string(), |v| v.to_string())
                ),
            });
        }
        let model: ShapeModel = serde_json::from_value(probe).map_err(|e| Error::Model {
            what: what.to_string(),
            reason: e.to_string(),
        })?;
        if model.paths.is_empty() || model.paths.iter().any(|p| p.points.len() < 2) {
            return Err(Error::Model {
                what: what.to_string(),
                reason: "needs at least one path of at least two points".into(),
            });
        }
        Ok(model)
    }

    /// The shape seen from its other side: every coordinate mirrored about the vertical
    /// axis through the middle of its box (`x -> width - x`), paths in the same order. A
    /// mug whose handle points left, a swan swimming the other way.
    pub fn mirrored(&self) -> ShapeModel {
        let w = self.width;
        let flip = |q: [f64; 2]| [w - q[0], q[1]];
        let flip_all = |v: &[[f64; 2]]| v.iter().map(|&q| flip(q)).collect::<Vec<_>>();
        ShapeModel {
            paths: self
                .paths
                .iter()
                .map(|p| ModelPath {
                    points: p
                        .points
                        .iter()
                        .map(|q| PathPoint { x: w - q.x, ..*q })
                        .collect(),
                })
                .collect(),
            outline: flip_all(&self.outline),
            lines: self.lines.iter().map(|l| flip_all(l)).collect(),
            open_ends: self
                .open_ends
                .iter()
                .map(|[q, d]| [flip(*q), [-d[0], d[1]]])
                .collect(),
            holes: self.holes.iter().map(|h| flip_all(h)).collect(),
            ..self.clone()
        }
    }

    /// Writes the model as pretty JSON.
    pub fn save(&self, path: &std::path::Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::Model {
            what: self.name.clone(),
            reason: e.to_string(),
        })?;
        std::fs::write(path, text).map_err(|e| Error::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> ShapeModel {
        ShapeModel {
            format_version: MODEL_FORMAT_VERSION,
            name: "bar".into(),
            source: "test".into(),
            width: 10.0,
            height: 40.0,
            paths: vec![ModelPath {
                points: vec![
                    PathPoint {
                        x: 5.0,
                        y: 5.0,
                        r: 5.0,
                    },
                    PathPoint {
                        x: 5.0,
                        y: 35.0,
                        r: 5.0,
                    },
                ],
            }],
            outline: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 40.0], [0.0, 40.0]],
            lines: Vec::new(),
            open_ends: Vec::new(),
            holes: Vec::new(),
            notes: vec![],
        }
    }

    #[test]
    fn round_trip_and_version_check() {
        let m = tiny();
        let text = serde_json::to_string(&m).unwrap();
        assert_eq!(ShapeModel::from_json(&text, "t").unwrap(), m);
        let wrong = text.replace("\"format_version\":1", "\"format_version\":99");
        let err = ShapeModel::from_json(&wrong, "t").unwrap_err().to_string();
        assert!(err.contains("format_version 99"), "{err}");
        assert!(ShapeModel::from_json("{", "t").is_err());
    }

    #[test]
    fn the_mirrored_shape_has_its_handle_on_the_other_side() {
        let m = build_builtin("mug", &ModelParams::default()).unwrap();
        let f = m.mirrored();
        // Mirrored twice is the shape itself (up to rounding).
        let ff = f.mirrored();
        let close = |a: &[[f64; 2]], b: &[[f64; 2]]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(p, q)| (p[0] - q[0]).abs() < 1e-9 && p[1] == q[1])
        };
        assert!(close(&ff.outline, &m.outline) && close(&ff.holes[0], &m.holes[0]));
        let mean_x = |p: &[[f64; 2]]| p.iter().map(|q| q[0]).sum::<f64>() / p.len() as f64;
        // The hole (in the handle) moves from the right half to the left.
        assert!(mean_x(&m.holes[0]) > m.width / 2.0 && mean_x(&f.holes[0]) < f.width / 2.0);
        assert!((mean_x(&m.holes[0]) + mean_x(&f.holes[0]) - m.width).abs() < 1e-9);
        // Radii and the paths' order stay.
        assert_eq!(f.paths[0].points[3].r, m.paths[0].points[3].r);
        assert_eq!(f.paths[0].points[3].x, m.width - m.paths[0].points[3].x);
    }

    #[test]
    fn a_mask_keeps_its_hole_borders_inside_the_outline() {
        let m = build_builtin("mug", &ModelParams::default()).unwrap();
        assert_eq!(m.holes.len(), 1, "the handle's hole");
        let hole = &m.holes[0];
        assert!(hole.len() >= 3);
        let xs = |p: &[[f64; 2]]| {
            p.iter()
                .map(|q| q[0])
                .fold([f64::MAX, f64::MIN], |b, x| [b[0].min(x), b[1].max(x)])
        };
        let (h, o) = (xs(hole), xs(&m.outline));
        // On the handle's side, within the outline, and a small part of the width.
        assert!(
            h[0] > o[0] + 0.5 * (o[1] - o[0]) && h[1] < o[1],
            "{h:?} in {o:?}"
        );
        assert!(h[1] - h[0] < 0.3 * (o[1] - o[0]));
        // A bottle has none.
        assert!(
            build_builtin("bottle", &ModelParams::default())
                .unwrap()
                .holes
                .is_empty()
        );
    }
}
