//! ROS arguments of the node as an rclpy peer sees them: remaps, namespace and node name
//! change the topic names on the ROS graph; a params file's values take effect.
#![cfg(feature = "ros")]

mod common;
mod node_util;

use contour_grouping::Params;
use contour_grouping::interfaces::MarkerStyle;
use contour_grouping::ros::NodeParams;
use node_util::*;
use serde_json::{Value, json};

fn has_topic(got: &Value, name: &str) -> bool {
    got["topics"]
        .as_array()
        .unwrap()
        .iter()
        .any(|t| t[0] == json!(name))
}

#[test]
fn remaps_namespace_and_node_name_move_the_topics() {
    const D: u16 = 45;
    let Some(py) = common::python("node remapping") else {
        return;
    };
    let dir = common::tempdir();
    let scene = working_scenes(11, 1).remove(0);
    let frames = [PeerFrame::mono8(&scene, stamp(D, 0))];
    let m = manifest(
        dir.path(),
        &frames,
        json!({
            "image_topic": "/camera45/image_raw",
            "listen": {"markers": "/viz45/markers", "path": "/cam45/grouper/path"},
        }),
    );
    let node = NodeProc::start(
        D,
        dir.path(),
        &[
            "--ros-args",
            "-r",
            "__ns:=/cam45",
            "-r",
            "__node:=grouper",
            "-r",
            "image:=/camera45/image_raw",
            "-r",
            "~/markers:=/viz45/markers",
        ],
    );
    let out = dir.path().join("out.json");
    run_peer(&py, "node_peer.py", D, &[&m, &out], &node);
    let log = node.stop();
    let got = read_json(&out);
    assert_eq!(got["unanswered"], json!([]), "{log}");
    for t in [
        "/viz45/markers",
        "/cam45/grouper/path",
        "/cam45/grouper/particles",
        "/camera45/image_raw",
    ] {
        assert!(
            has_topic(&got, t),
            "{t} not on the graph: {}",
            got["topics"]
        );
    }
    for t in ["/cam45/grouper/markers", "/cam45/image", "/image"] {
        assert!(
            !has_topic(&got, t),
            "{t} should have been remapped: {}",
            got["topics"]
        );
    }
}

#[test]
fn params_file_values_take_effect() {
    const D: u16 = 46;
    let Some(py) = common::python("node params file") else {
        return;
    };
    let dir = common::tempdir();
    let yaml = "/**:\n  ros__parameters:\n    image_topic: /pf46/in\n    marker_scale: 0.1\n\
                grouper:\n  ros__parameters:\n    marker_scale: 0.5\n    filter:\n      particles: 20\n\
                /elsewhere/grouper:\n  ros__parameters:\n    marker_scale: 9.0\n";
    let file = dir.path().join("params.yaml");
    std::fs::write(&file, yaml).unwrap();
    let scene = working_scenes(12, 1).remove(0);
    let frames = [PeerFrame::mono8(&scene, stamp(D, 0))];
    let m = manifest(
        dir.path(),
        &frames,
        json!({"image_topic": "/pf46/in", "listen": {"markers": "/grouper/markers"}}),
    );
    let node = NodeProc::start(
        D,
        dir.path(),
        &[
            "--ros-args",
            "-r",
            "__node:=grouper",
            "--params-file",
            file.to_str().unwrap(),
        ],
    );
    let out = dir.path().join("out.json");
    run_peer(&py, "node_peer.py", D, &[&m, &out], &node);
    let req = dir.path().join("requests.json");
    std::fs::write(
        &req,
        json!([{"get": ["marker_scale", "filter.particles", "image_topic"]}]).to_string(),
    )
    .unwrap();
    let pout = dir.path().join("params_out.json");
    run_peer(
        &py,
        "node_params.py",
        D,
        &[std::path::Path::new("/grouper"), &req, &pout],
        &node,
    );
    let log = node.stop();
    let got = read_json(&out);
    let params_got = read_json(&pout);
    assert_eq!(got["unanswered"], json!([]), "{log}");
    let mut params = Params::default();
    params.filter.particles = 20;
    let (result, _) = expected(&params, "bottle", &scene.image);
    let d = NodeParams::default();
    let style = MarkerStyle {
        metres_per_pixel: 0.5,
        line_width_px: d.marker_line_width_px,
        text_height_px: d.marker_text_height_px,
    };
    check_markers(&got, &frames[0].header(), &result, &style);
    let values = &params_got[0]["values"];
    assert_eq!(values["marker_scale"], json!(0.5));
    assert_eq!(values["filter.particles"], json!(20));
    assert_eq!(values["image_topic"], json!("/pf46/in"));
}
