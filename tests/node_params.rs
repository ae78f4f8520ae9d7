//! The node's parameters through ros2-client's parameter services, from a remote rclpy
//! parameter client: list, get, set; invalid and start-up-only values refused with a reason;
//! accepted values (node and engine) in force from the next frame.
#![cfg(feature = "ros")]

mod common;
mod node_util;

use std::path::Path;

use contour_grouping::Params;
use contour_grouping::interfaces::MarkerStyle;
use contour_grouping::ros::NodeParams;
use node_util::*;
use serde_json::json;

#[test]
fn a_remote_parameter_client_lists_gets_and_sets() {
    const D: u16 = 47;
    let Some(py) = common::python("node parameters") else {
        return;
    };
    let dir = common::tempdir();
    let node = NodeProc::start(D, dir.path(), &["--ros-args", "-r", "__node:=pnode47"]);
    let req = dir.path().join("requests.json");
    let steps = json!([
        // With prefixes: the unfiltered list (about 90 names, a 1.4 kB reply) does not reach
        // rclpy from RustDDS 0.15.1 (see the Cargo.toml note on its message-size assert).
        {"list": ["marker_scale", "filter", "edges", "image_topic", "seed"]},
        {"get": ["marker_scale", "filter.particles", "models"]},
        {"set": {"marker_scale": 0.25}},
        {"set": {"marker_scale": -1.0}},
        {"set": {"models": ["mug"]}},
        {"set": {"filter.particles": 7}},
        {"set": {"filter.particles": "many"}},
        {"get": ["marker_scale", "filter.particles"]},
    ]);
    std::fs::write(&req, steps.to_string()).unwrap();
    let out = dir.path().join("params.json");
    run_peer(
        &py,
        "node_params.py",
        D,
        &[Path::new("/pnode47"), &req, &out],
        &node,
    );
    let r = read_json(&out);
    let names = r[0]["names"].as_array().unwrap();
    for n in [
        "marker_scale",
        "filter.particles",
        "edges.blur_sigma",
        "image_topic",
        "seed",
    ] {
        assert!(names.contains(&json!(n)), "{n} not listed: {names:?}");
    }
    let d = NodeParams::default();
    assert_eq!(r[1]["values"]["marker_scale"], json!(d.marker_scale));
    assert_eq!(
        r[1]["values"]["filter.particles"],
        json!(Params::default().filter.particles)
    );
    assert_eq!(r[1]["values"]["models"], json!(["bottle"]));
    assert_eq!(r[2]["results"]["marker_scale"][0], json!(true));
    let refused = |k: usize, name: &str, why: &str| {
        let res = &r[k]["results"][name];
        assert_eq!(res[0], json!(false), "step {k}: {res}");
        assert!(
            res[1].as_str().unwrap().contains(why),
            "step {k}: reason {res}"
        );
    };
    refused(3, "marker_scale", "marker_scale");
    refused(4, "models", "read only");
    assert_eq!(r[5]["results"]["filter.particles"][0], json!(true));
    assert_eq!(r[6]["results"]["filter.particles"][0], json!(false));
    assert_eq!(
        r[7]["values"],
        json!({"marker_scale": 0.25, "filter.particles": 7})
    );

    // The next frame is processed with the new values.
    let scene = working_scenes(13, 1).remove(0);
    let frames = [PeerFrame::mono8(&scene, stamp(D, 0))];
    let m = manifest(
        dir.path(),
        &frames,
        json!({"image_topic": "/image", "listen": {"markers": "/pnode47/markers"}}),
    );
    let got_path = dir.path().join("out.json");
    run_peer(&py, "node_peer.py", D, &[&m, &got_path], &node);
    let log = node.stop();
    assert!(log.contains("parameter marker_scale set"), "{log}");
    let got = read_json(&got_path);
    let mut params = Params::default();
    params.filter.particles = 7;
    let (result, _) = expected(&params, "bottle", &scene.image);
    let style = MarkerStyle {
        metres_per_pixel: 0.25,
        line_width_px: d.marker_line_width_px,
        text_height_px: d.marker_text_height_px,
    };
    check_markers(&got, &frames[0].header(), &result, &style);
}
