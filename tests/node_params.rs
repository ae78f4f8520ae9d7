//! The node's parameters through ros2-client's parameter services, from a remote rclpy
//! parameter client: list, get, set; invalid and start-up-only values refused with a reason;
//! accepted values (node and engine) in force from the next frame.
#![cfg(feature = "ros")]

mod common;
mod node_util;

use std::path::Path;

use contour_grouping::Params;
use contour_grouping::interfaces::MarkerStyle;
use contour_grouping::ros::{NodeConfig, NodeParams};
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
        // With prefixes: the unfiltered list (81 names, a 2.1 kB reply) does not reach an
        // rclpy peer on the default Fast DDS transports (see the test below).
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

/// Every parameter listed without a prefix. RustDDS 0.15.1 sends a sample larger than its
/// datagram budget for a reader as DATA_FRAG submessages (256-byte fragments); the budget is
/// the MTU of the local interface on the reader's subnet minus 48 bytes. A Fast DDS peer on
/// this host advertises the host address (eth0, MTU 1400 here: 1352 bytes), so the 2.1 kB
/// unfiltered list_parameters reply goes out in fragments, and the rclpy client never takes it:
/// RustDDS resends the fragments to every ACKNACK, the reply never completes, and every later
/// reply to that client waits behind it (reliable, in order). Fragmented *topic* samples reach
/// rclpy (debug images of 1.4-30 kB, 41 of 41); the service replies differ in carrying the
/// related-sample-identity inline QoS. With the peer on a loopback-only Fast DDS profile
/// (tests/py/fastdds_loopback.xml) the budget is the loopback MTU's and the reply is one DATA
/// submessage: this test. Without the profile it times out (NOT asserted: that is the bug).
#[test]
fn an_unfiltered_list_reaches_a_loopback_only_rclpy_peer() {
    const D: u16 = 49;
    let Some(py) = common::python("node unfiltered parameter list") else {
        return;
    };
    let dir = common::tempdir();
    let node = NodeProc::start(D, dir.path(), &["--ros-args", "-r", "__node:=pnode49"]);
    let req = dir.path().join("requests.json");
    std::fs::write(&req, json!([{"list": true}, {"get": ["seed"]}]).to_string()).unwrap();
    let out = dir.path().join("params.json");
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/fastdds_loopback.xml");
    let env = [
        ("FASTDDS_DEFAULT_PROFILES_FILE", profile.as_path()),
        ("FASTRTPS_DEFAULT_PROFILES_FILE", profile.as_path()),
    ];
    run_peer_env(
        &py,
        "node_params.py",
        D,
        &[Path::new("/pnode49"), &req, &out],
        &env,
        &node,
    );
    node.stop();
    let r = read_json(&out);
    let got: Vec<String> = serde_json::from_value(r[0]["names"].clone()).unwrap();
    let mut want: Vec<String> = NodeConfig::default()
        .flat()
        .unwrap()
        .into_iter()
        .map(|(n, _)| n)
        .chain(["use_sim_time".to_string()])
        .collect();
    want.sort();
    assert_eq!(got, want, "every declared parameter, and use_sim_time");
    assert_eq!(r[1]["values"]["seed"], json!(Params::default().seed));
}
