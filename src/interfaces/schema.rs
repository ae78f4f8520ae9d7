//! The `.msg` definitions embedded in the binary, a parser for their field lines, and the
//! `ros2msg` schema text (a type's definition followed by each dependency's, separated by
//! `=====...` and `MSG: pkg/Type` lines) that MCAP and rosbag2 store with every channel.

use crate::error::{Error, Result};

/// Every embedded definition: `pkg/Type` and the `.msg` text (Jazzy's copied verbatim from the
/// Jazzy packages' `share/` folders, ours from `msgs/msg/`).
pub const DEFINITIONS: &[(&str, &str)] = &[
    (
        "builtin_interfaces/Time",
        include_str!("defs/builtin_interfaces/Time.msg"),
    ),
    (
        "builtin_interfaces/Duration",
        include_str!("defs/builtin_interfaces/Duration.msg"),
    ),
    ("std_msgs/Header", include_str!("defs/std_msgs/Header.msg")),
    (
        "std_msgs/ColorRGBA",
        include_str!("defs/std_msgs/ColorRGBA.msg"),
    ),
    (
        "sensor_msgs/Image",
        include_str!("defs/sensor_msgs/Image.msg"),
    ),
    (
        "sensor_msgs/CompressedImage",
        include_str!("defs/sensor_msgs/CompressedImage.msg"),
    ),
    (
        "geometry_msgs/Point",
        include_str!("defs/geometry_msgs/Point.msg"),
    ),
    (
        "geometry_msgs/Vector3",
        include_str!("defs/geometry_msgs/Vector3.msg"),
    ),
    (
        "geometry_msgs/Quaternion",
        include_str!("defs/geometry_msgs/Quaternion.msg"),
    ),
    (
        "geometry_msgs/Pose",
        include_str!("defs/geometry_msgs/Pose.msg"),
    ),
    (
        "geometry_msgs/PoseArray",
        include_str!("defs/geometry_msgs/PoseArray.msg"),
    ),
    (
        "geometry_msgs/PoseStamped",
        include_str!("defs/geometry_msgs/PoseStamped.msg"),
    ),
    ("nav_msgs/Path", include_str!("defs/nav_msgs/Path.msg")),
    (
        "visualization_msgs/UVCoordinate",
        include_str!("defs/visualization_msgs/UVCoordinate.msg"),
    ),
    (
        "visualization_msgs/MeshFile",
        include_str!("defs/visualization_msgs/MeshFile.msg"),
    ),
    (
        "visualization_msgs/Marker",
        include_str!("defs/visualization_msgs/Marker.msg"),
    ),
    (
        "visualization_msgs/MarkerArray",
        include_str!("defs/visualization_msgs/MarkerArray.msg"),
    ),
    (
        "contour_grouping_msgs/ContourSegment",
        include_str!("../../msgs/msg/ContourSegment.msg"),
    ),
    (
        "contour_grouping_msgs/SkeletonPoint",
        include_str!("../../msgs/msg/SkeletonPoint.msg"),
    ),
    (
        "contour_grouping_msgs/ContourDetection",
        include_str!("../../msgs/msg/ContourDetection.msg"),
    ),
    (
        "contour_grouping_msgs/ContourArray",
        include_str!("../../msgs/msg/ContourArray.msg"),
    ),
];

/// The separator rosbag2 writes between concatenated definitions.
const SEPARATOR: &str =
    "================================================================================";

/// The IDL primitive types a `.msg` field may have.
const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
    "uint64", "float32", "float64", "string", "wstring",
];

/// One field line of a `.msg` file (constants are not fields).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MsgField {
    /// The element type: a primitive (`float64`, `string`) or a resolved `pkg/Type`.
    pub base: String,
    /// `None` for a scalar, `Some(None)` for `T[]`, `Some(Some(n))` for `T[n]`.
    pub array: Option<Option<usize>>,
    pub name: String,
}

/// The `.msg` text of `pkg/Type`, if embedded.
pub fn definition(full_name: &str) -> Option<&'static str> {
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == full_name)
        .map(|(_, text)| *text)
}

/// The fields of a `.msg` text of package `package`, in order; type names resolved to
/// `pkg/Type` (a bare name is of the same package, `Header` is `std_msgs/Header`).
pub fn parse_fields(package: &str, text: &str) -> Result<Vec<MsgField>> {
    let mut fields = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut words = line.split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else {
            return Err(Error::input(
                format!("{package} .msg line {}", n + 1),
                format!("`{line}` is not `type name`"),
            ));
        };
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue; // a constant
        }
        let (base, array) = match ty.split_once('[') {
            None => (ty, None),
            Some((b, rest)) => {
                let inner = rest.trim_end_matches(']');
                let size = if inner.is_empty() || inner.starts_with("<=") {
                    None
                } else {
                    Some(inner.parse::<usize>().map_err(|_| {
                        Error::input(format!("{package} .msg line {}", n + 1), "bad array size")
                    })?)
                };
                (b, Some(size))
            }
        };
        let base = base.split("<=").next().unwrap_or(base);
        fields.push(MsgField {
            base: resolve(package, base),
            array,
            name: name.to_string(),
        });
    }
    Ok(fields)
}

fn resolve(package: &str, base: &str) -> String {
    if PRIMITIVES.contains(&base) {
        base.to_string()
    } else if base == "Header" {
        "std_msgs/Header".to_string()
    } else if let Some((pkg, name)) = base.split_once('/') {
        format!("{pkg}/{}", name.trim_start_matches("msg/"))
    } else {
        format!("{package}/{base}")
    }
}

/// The `ros2msg` schema of `pkg/Type`: its text, then each dependency once (first use first),
/// each after a separator line and `MSG: pkg/Type`.
pub fn schema_text(full_name: &str) -> Result<String> {
    let mut order = vec![full_name.to_string()];
    let mut i = 0;
    while i < order.len() {
        let name = order[i].clone();
        let text = definition(&name)
            .ok_or_else(|| Error::input(format!("message type {name}"), "no embedded .msg"))?;
        let package = name.split('/').next().unwrap_or("");
        for f in parse_fields(package, text)? {
            if !PRIMITIVES.contains(&f.base.as_str()) && !order.contains(&f.base) {
                order.push(f.base);
            }
        }
        i += 1;
    }
    let mut out = String::new();
    for (k, name) in order.iter().enumerate() {
        let text = definition(name).unwrap_or_default();
        if k > 0 {
            out.push_str(&format!("\n{SEPARATOR}\nMSG: {name}\n"));
        }
        out.push_str(text.trim_end_matches('\n'));
    }
    out.push('\n');
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_parse_with_arrays_defaults_and_constants() {
        let f = parse_fields(
            "visualization_msgs",
            definition("visualization_msgs/Marker").unwrap(),
        )
        .unwrap();
        assert_eq!(f[0].name, "header");
        assert_eq!(f[0].base, "std_msgs/Header");
        assert_eq!(f[2].name, "id"); // ARROW=0 ... DELETEALL=3 skipped
        let uv = f.iter().find(|f| f.name == "uv_coordinates").unwrap();
        assert_eq!(uv.base, "visualization_msgs/UVCoordinate");
        assert_eq!(uv.array, Some(None));
        let q = parse_fields(
            "geometry_msgs",
            definition("geometry_msgs/Quaternion").unwrap(),
        )
        .unwrap();
        assert_eq!(
            q.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(),
            ["x", "y", "z", "w"]
        );
        let d = parse_fields(
            "contour_grouping_msgs",
            definition("contour_grouping_msgs/ContourDetection").unwrap(),
        )
        .unwrap();
        assert_eq!(d[2].array, Some(Some(4)));
        assert_eq!(d[3].base, "contour_grouping_msgs/ContourSegment");
    }

    #[test]
    fn schema_lists_each_dependency_once() {
        let s = schema_text("visualization_msgs/MarkerArray").unwrap();
        assert!(s.starts_with("Marker[] markers") || s.contains("\nMarker[] markers"));
        for dep in [
            "visualization_msgs/Marker",
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "builtin_interfaces/Duration",
            "geometry_msgs/Pose",
            "sensor_msgs/CompressedImage",
            "visualization_msgs/MeshFile",
        ] {
            let tag = format!("{SEPARATOR}\nMSG: {dep}\n");
            assert_eq!(s.matches(&tag).count(), 1, "{dep} in\n{s}");
        }
        let c = schema_text("contour_grouping_msgs/ContourArray").unwrap();
        assert!(c.contains("MSG: contour_grouping_msgs/SkeletonPoint\n"));
        assert!(schema_text("nope/Nope").is_err());
    }
}
