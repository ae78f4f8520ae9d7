//! The reference shape model (Sects. 1, 6, 7): skeleton paths of a binary shape, each a
//! sequence of N equidistant points with the radius of the maximal disk at each point.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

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
    /// What was done to the input (gaps closed, parts chosen, ...).
    pub notes: Vec<String>,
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
}
