//! The node's parameters: its own ([`NodeParams`]: topics, models, outputs, rate, QoS) and
//! the engine's [`Params`] tree flattened to ROS names (`filter.particles`), declared on the
//! node so that `ros2 param list/get/set` and rclpy parameter clients see them.
//!
//! A set is checked by building the whole configuration with the new value and validating
//! it; a refused value comes back to the client with the reason. Engine values take effect
//! from the next frame; the start-up parameters (topics, models, QoS) refuse any change.

use ros2_client::ParameterValue;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{Error, Result};
use crate::params::Params;

/// The node's own parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NodeParams {
    /// Raw image topic (sensor_msgs/Image), resolved like any ROS name.
    pub image_topic: String,
    /// Compressed image topic (sensor_msgs/CompressedImage, png or jpeg).
    pub compressed_topic: String,
    /// Subscribe to `compressed_topic` as well.
    pub use_compressed: bool,
    /// The image topics carry edge-strength maps (mono8, 0..255: another node's edge
    /// detector, e.g. a learned one), not photographs: the front end thresholds them
    /// (`edges.edge_map_*`) rather than running Canny.
    pub input_is_edge_map: bool,
    /// Shape models: built-in silhouette names (`bottle`, `mug`, `swan`, `apple`) or model
    /// JSON files (`contour_grouping model` writes them).
    pub models: Vec<String>,
    /// Publish the gray input with the grouped segments drawn on `~/debug_image`.
    pub enable_debug_image: bool,
    /// Publish `~/particles` (every particle's head at each filter step).
    pub publish_particles: bool,
    /// Publish `~/path` (the best detection's walk).
    pub publish_path: bool,
    /// Metres per image pixel of the markers, particles and path.
    pub marker_scale: f64,
    /// Width of the skeleton and segment marker lines, pixels.
    pub marker_line_width_px: f64,
    /// Height of the marker label text, pixels.
    pub marker_text_height_px: f64,
    /// Process at most this many frames per second (0 = as fast as frames come).
    pub max_rate_hz: f64,
    /// Image subscription reliability: `best_effort` (default, keep last 1) or `reliable`.
    pub image_reliability: String,
    /// History depth of the (reliable) outputs.
    pub output_depth: i64,
    /// Images larger than this many pixels are refused before decoding.
    pub max_image_pixels: i64,
    /// Seconds between two counter reports in the log.
    pub stats_period_s: f64,
}

impl Default for NodeParams {
    fn default() -> Self {
        NodeParams {
            image_topic: "image".into(),
            compressed_topic: "image/compressed".into(),
            use_compressed: false,
            input_is_edge_map: false,
            models: vec!["bottle".into()],
            enable_debug_image: false,
            publish_particles: true,
            publish_path: true,
            marker_scale: 0.001,
            marker_line_width_px: 2.0,
            marker_text_height_px: 14.0,
            max_rate_hz: 0.0,
            image_reliability: "best_effort".into(),
            output_depth: 5,
            max_image_pixels: 16 * 1024 * 1024,
            stats_period_s: 5.0,
        }
    }
}

/// Parameters fixed at start-up: a set of any of these is refused.
pub const STARTUP_ONLY: &[&str] = &[
    "image_topic",
    "compressed_topic",
    "use_compressed",
    "models",
    "image_reliability",
    "output_depth",
];

impl NodeParams {
    /// Range and value checks; the error names the parameter.
    pub fn validate(&self) -> Result<()> {
        let checks = [
            (
                "models",
                !self.models.is_empty(),
                "needs at least one model",
            ),
            ("marker_scale", self.marker_scale > 0.0, "must be > 0"),
            (
                "marker_line_width_px",
                self.marker_line_width_px > 0.0,
                "must be > 0",
            ),
            (
                "marker_text_height_px",
                self.marker_text_height_px > 0.0,
                "must be > 0",
            ),
            (
                "max_rate_hz",
                self.max_rate_hz >= 0.0,
                "must be >= 0 (0 = unlimited)",
            ),
            (
                "image_reliability",
                matches!(self.image_reliability.as_str(), "best_effort" | "reliable"),
                "must be `best_effort` or `reliable`",
            ),
            ("output_depth", self.output_depth >= 1, "must be >= 1"),
            (
                "max_image_pixels",
                self.max_image_pixels >= 1,
                "must be >= 1",
            ),
            ("stats_period_s", self.stats_period_s > 0.0, "must be > 0"),
        ];
        match checks.into_iter().find(|(_, ok, _)| !ok) {
            Some((key, _, why)) => Err(Error::param(key, why)),
            None => Ok(()),
        }
    }
}

/// Everything the node is configured with.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NodeConfig {
    pub node: NodeParams,
    pub engine: Params,
}

impl NodeConfig {
    /// Both trees as one flat list of ROS parameter names and JSON values.
    pub fn flat(&self) -> Result<Vec<(String, Value)>> {
        let mut out = Vec::new();
        for tree in [to_json(&self.node)?, to_json(&self.engine)?] {
            flatten("", &tree, &mut out);
        }
        Ok(out)
    }

    /// The configuration with parameter `name` set to `value` (a JSON value), validated;
    /// an unknown name, a wrong type or an out-of-range value is an error naming `name`.
    pub fn with(&self, name: &str, value: Value) -> Result<NodeConfig> {
        let mut node = to_json(&self.node)?;
        let mut engine = to_json(&self.engine)?;
        let in_node = node.get(name).is_some();
        let tree = if in_node { &mut node } else { &mut engine };
        let slot = name
            .split('.')
            .try_fold(tree, |v, key| v.get_mut(key))
            .filter(|v| !v.is_object())
            .ok_or_else(|| Error::param(name, "no such parameter"))?;
        *slot = value;
        let out = NodeConfig {
            node: from_json(node, name)?,
            engine: from_json(engine, name)?,
        };
        out.node.validate()?;
        out.engine.validate()?;
        Ok(out)
    }

    /// Applies `-p` / `--params-file` values in order.
    pub fn with_overrides(&self, overrides: &[(String, serde_norway::Value)]) -> Result<Self> {
        overrides.iter().try_fold(self.clone(), |c, (name, v)| {
            let json = serde_json::to_value(v).map_err(|e| Error::param(name, e.to_string()))?;
            c.with(name, json)
        })
    }

    /// The configuration after a parameter client set `name` to `value`; refused with the
    /// reason (sent back to the client) if the value is unusable or the parameter is fixed.
    pub fn with_ros(
        &self,
        name: &str,
        value: &ParameterValue,
    ) -> std::result::Result<Self, String> {
        if STARTUP_ONLY.contains(&name) {
            return Err(format!(
                "{name} is read only: it takes effect only at start-up"
            ));
        }
        let json = ros_to_json(value).map_err(|e| format!("{name}: {e}"))?;
        self.with(name, json).map_err(|e| e.to_string())
    }
}

fn to_json<T: Serialize>(v: &T) -> Result<Value> {
    serde_json::to_value(v).map_err(|e| Error::input("parameters", e))
}

fn from_json<T: serde::de::DeserializeOwned>(v: Value, name: &str) -> Result<T> {
    serde_json::from_value(v).map_err(|e| Error::param(name, e.to_string()))
}

fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(m) => {
            for (k, v) in m {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, v, out);
            }
        }
        other => out.push((prefix.to_string(), other.clone())),
    }
}

/// A JSON leaf as a ROS parameter value (`null`, for an automatic value, is NOT_SET).
pub fn json_to_ros(v: &Value) -> std::result::Result<ParameterValue, String> {
    Ok(match v {
        Value::Null => ParameterValue::NotSet,
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::Number(n) if n.is_f64() => ParameterValue::Double(n.as_f64().unwrap_or(f64::NAN)),
        Value::Number(n) => ParameterValue::Integer(
            n.as_i64()
                .ok_or_else(|| format!("{n} does not fit a ROS integer"))?,
        ),
        Value::String(s) => ParameterValue::String(s.clone()),
        Value::Array(a) if a.iter().all(Value::is_string) || a.is_empty() => {
            ParameterValue::StringArray(
                a.iter()
                    .filter_map(|s| s.as_str().map(String::from))
                    .collect(),
            )
        }
        Value::Array(a) if a.iter().all(Value::is_boolean) => {
            ParameterValue::BooleanArray(a.iter().filter_map(Value::as_bool).collect())
        }
        Value::Array(a) if a.iter().all(|x| x.is_i64()) => {
            ParameterValue::IntegerArray(a.iter().filter_map(Value::as_i64).collect())
        }
        Value::Array(a) if a.iter().all(Value::is_number) => {
            ParameterValue::DoubleArray(a.iter().filter_map(Value::as_f64).collect())
        }
        other => return Err(format!("{other} has no ROS parameter type")),
    })
}

/// A ROS parameter value as JSON; NOT_SET and byte arrays are refused.
pub fn ros_to_json(v: &ParameterValue) -> std::result::Result<Value, String> {
    let num = |x: f64| {
        serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| format!("{x} is not a finite number"))
    };
    Ok(match v {
        ParameterValue::NotSet => return Err("cannot be unset".into()),
        ParameterValue::Boolean(b) => Value::Bool(*b),
        ParameterValue::Integer(i) => Value::from(*i),
        ParameterValue::Double(x) => num(*x)?,
        ParameterValue::String(s) => Value::from(s.clone()),
        ParameterValue::ByteArray(_) => return Err("byte arrays are not used".into()),
        ParameterValue::BooleanArray(a) => Value::from(a.clone()),
        ParameterValue::IntegerArray(a) => Value::from(a.clone()),
        ParameterValue::DoubleArray(a) => Value::Array(
            a.iter()
                .map(|&x| num(x))
                .collect::<std::result::Result<_, _>>()?,
        ),
        ParameterValue::StringArray(a) => Value::from(a.clone()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_node_yaml_lists_every_node_parameter_at_its_default() {
        let text = include_str!("../../config/node.yaml");
        let fqn = "/contour_grouping";
        let values = crate::ros::names::params_from_file(text, "config/node.yaml", fqn).unwrap();
        let d = NodeConfig::default();
        assert_eq!(d.with_overrides(&values).unwrap(), d);
        let mut names: Vec<String> = values.into_iter().map(|(n, _)| n).collect();
        names.sort();
        let mut want: Vec<String> = match to_json(&d.node).unwrap() {
            Value::Object(m) => m.keys().cloned().collect(),
            _ => unreachable!(),
        };
        want.sort();
        assert_eq!(names, want);
    }

    #[test]
    fn every_parameter_is_declared_and_round_trips() {
        let c = NodeConfig::default();
        let flat = c.flat().unwrap();
        assert!(flat.iter().any(|(n, _)| n == "filter.particles"));
        assert!(flat.iter().any(|(n, _)| n == "marker_scale"));
        for (name, v) in &flat {
            let ros = json_to_ros(v).unwrap();
            if ros == ParameterValue::NotSet {
                continue;
            }
            let back = ros_to_json(&ros).unwrap();
            assert_eq!(c.with(name, back).unwrap(), c, "{name}");
        }
    }

    #[test]
    fn sets_change_the_right_tree_and_bad_values_are_refused() {
        let c = NodeConfig::default();
        let d = c
            .with_ros("marker_scale", &ParameterValue::Double(0.5))
            .unwrap();
        assert_eq!(d.node.marker_scale, 0.5);
        let p = c.engine.filter.particles as i64 + 1;
        let e = c
            .with_ros("filter.particles", &ParameterValue::Integer(p))
            .unwrap();
        assert_eq!(e.engine.filter.particles as i64, p);
        let err = c
            .with_ros("marker_scale", &ParameterValue::Double(-1.0))
            .unwrap_err();
        assert!(err.contains("marker_scale"), "{err}");
        let err = c
            .with_ros("filter.particles", &ParameterValue::String("x".into()))
            .unwrap_err();
        assert!(err.contains("filter.particles"), "{err}");
        assert!(
            c.with_ros("nope", &ParameterValue::Integer(1))
                .unwrap_err()
                .contains("no such")
        );
        assert!(c.with_ros("filter", &ParameterValue::Integer(1)).is_err());
        assert!(
            c.with_ros("models", &ParameterValue::StringArray(vec!["mug".into()]))
                .unwrap_err()
                .contains("read only")
        );
        let y = vec![(
            "image_reliability".to_string(),
            serde_norway::Value::from("reliable"),
        )];
        assert_eq!(
            c.with_overrides(&y).unwrap().node.image_reliability,
            "reliable"
        );
        let bad = vec![(
            "image_reliability".to_string(),
            serde_norway::Value::from("fast"),
        )];
        assert!(c.with_overrides(&bad).is_err());
    }
}
