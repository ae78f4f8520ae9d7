//! The `.msg` files are the single source of truth: every Rust message struct must have the
//! same fields, in the same order, of the same types. Traced with serde-reflection.

use serde_reflection::{ContainerFormat, Format, Registry, Tracer, TracerConfig};

use super::schema::{DEFINITIONS, MsgField, parse_fields};
use super::*;

fn trace<M: RosMessage>(tracer: &mut Tracer, names: &mut Vec<(String, String)>) {
    tracer
        .trace_simple_type::<M>()
        .unwrap_or_else(|e| panic!("tracing {}: {e}", M::NAME));
    names.push((format!("{}/{}", M::PACKAGE, M::NAME), M::NAME.to_string()));
}

/// The `.msg` spelling of a traced serde format; `rust_to_ros` maps struct names.
fn ros_type(f: &Format, rust_to_ros: &dyn Fn(&str) -> String) -> String {
    match f {
        Format::Bool => "bool".into(),
        Format::I8 => "int8".into(),
        Format::U8 => "uint8".into(),
        Format::I16 => "int16".into(),
        Format::U16 => "uint16".into(),
        Format::I32 => "int32".into(),
        Format::U32 => "uint32".into(),
        Format::I64 => "int64".into(),
        Format::U64 => "uint64".into(),
        Format::F32 => "float32".into(),
        Format::F64 => "float64".into(),
        Format::Str => "string".into(),
        Format::Bytes => "uint8[]".into(),
        Format::Seq(inner) => format!("{}[]", ros_type(inner, rust_to_ros)),
        Format::TupleArray { content, size } => {
            format!("{}[{size}]", ros_type(content, rust_to_ros))
        }
        Format::TypeName(n) => rust_to_ros(n),
        other => panic!("no .msg type for serde format {other:?}"),
    }
}

fn msg_type(f: &MsgField) -> String {
    match f.array {
        None => f.base.clone(),
        Some(None) => format!("{}[]", f.base),
        Some(Some(n)) => format!("{}[{n}]", f.base),
    }
}

#[test]
fn rust_structs_match_the_msg_files() {
    let mut tracer = Tracer::new(TracerConfig::default());
    let mut names = Vec::new();
    trace::<Time>(&mut tracer, &mut names);
    trace::<Duration>(&mut tracer, &mut names);
    trace::<Header>(&mut tracer, &mut names);
    trace::<ColorRGBA>(&mut tracer, &mut names);
    trace::<Image>(&mut tracer, &mut names);
    trace::<CompressedImage>(&mut tracer, &mut names);
    trace::<Point>(&mut tracer, &mut names);
    trace::<Vector3>(&mut tracer, &mut names);
    trace::<Quaternion>(&mut tracer, &mut names);
    trace::<Pose>(&mut tracer, &mut names);
    trace::<PoseArray>(&mut tracer, &mut names);
    trace::<PoseStamped>(&mut tracer, &mut names);
    trace::<Path>(&mut tracer, &mut names);
    trace::<UVCoordinate>(&mut tracer, &mut names);
    trace::<MeshFile>(&mut tracer, &mut names);
    trace::<Marker>(&mut tracer, &mut names);
    trace::<MarkerArray>(&mut tracer, &mut names);
    trace::<ContourSegment>(&mut tracer, &mut names);
    trace::<SkeletonPoint>(&mut tracer, &mut names);
    trace::<ContourDetection>(&mut tracer, &mut names);
    trace::<ContourArray>(&mut tracer, &mut names);
    let registry: Registry = tracer.registry().expect("complete trace");
    let rust_to_ros = |rust: &str| {
        names
            .iter()
            .find(|(_, r)| r == rust)
            .map(|(ros, _)| ros.clone())
            .unwrap_or_else(|| panic!("struct {rust} is not a RosMessage"))
    };
    // Every embedded definition has a struct, and every struct a definition.
    assert_eq!(names.len(), DEFINITIONS.len());
    for (full, text) in DEFINITIONS {
        let (package, _) = full.split_once('/').unwrap();
        let want: Vec<(String, String)> = parse_fields(package, text)
            .unwrap()
            .iter()
            .map(|f| (f.name.clone(), msg_type(f)))
            .collect();
        let (_, rust) = names
            .iter()
            .find(|(ros, _)| ros == full)
            .unwrap_or_else(|| panic!("{full} has no Rust struct"));
        let Some(ContainerFormat::Struct(fields)) = registry.get(rust.as_str()) else {
            panic!("{rust} did not trace as a struct");
        };
        let got: Vec<(String, String)> = fields
            .iter()
            .map(|f| (f.name.clone(), ros_type(&f.value, &rust_to_ros)))
            .collect();
        assert_eq!(got, want, "fields of {full}");
    }
}
