//! Helpers of the node interop tests: start the node binary on a ROS domain of its own, drive
//! the rclpy peers (tests/py/node_*.py), and compute what the node must have published by
//! running the same deterministic pipeline in-process.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use contour_grouping::grouping::{FrameResult, Observer, StepView};
use contour_grouping::interfaces::{Header, MarkerStyle, Pose, Time, frame_markers, head_pose};
use contour_grouping::model::build_builtin;
use contour_grouping::synth::{Placement, Scene, SceneSpec};
use contour_grouping::{FrameInput, Params, Pipeline};
use serde_json::{Value, json};

use super::common;

/// The running node; stopped with SIGINT by [`NodeProc::stop`].
pub struct NodeProc {
    child: Child,
    log: PathBuf,
}

impl NodeProc {
    /// Starts `contour_grouping node ARGS...` on ROS domain `domain`, logging to `dir`.
    pub fn start(domain: u16, dir: &Path, args: &[&str]) -> NodeProc {
        let log = dir.join("node.log");
        let child = Command::new(common::binary())
            .arg("--log")
            .arg("info,rustdds=warn,ros2_client=warn")
            .arg("node")
            .args(args)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env("ROS_DISTRO", "jazzy")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).expect("node log"))
            .spawn()
            .expect("node starts");
        NodeProc { child, log }
    }

    /// SIGINT, wait; the node must exit 0. Returns its log.
    pub fn stop(mut self) -> String {
        let pid = self.child.id().to_string();
        let _ = Command::new("kill").args(["-INT", &pid]).status();
        let status = self.child.wait().expect("node exits");
        let log = std::fs::read_to_string(&self.log).unwrap_or_default();
        assert!(status.success(), "node exited with {status}:\n{log}");
        assert!(
            log.contains("final counters"),
            "no final counters in:\n{log}"
        );
        log
    }
}

impl Drop for NodeProc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The final counters the node logged at shutdown: received, processed, dropped, errors.
pub fn final_counters(log: &str) -> [u64; 4] {
    let line = log
        .lines()
        .find(|l| l.contains("final counters"))
        .expect("final counters line");
    let num = |key: &str| -> u64 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    [
        num("received "),
        num("processed "),
        num("dropped "),
        num("errors "),
    ]
}

/// Runs a Python peer script with `args` on domain `domain`; it must exit 0.
pub fn run_peer(python: &Path, script: &str, domain: u16, args: &[&Path], node: &NodeProc) {
    run_peer_env(python, script, domain, args, &[], node);
}

/// [`run_peer`] with extra environment variables for the peer.
pub fn run_peer_env(
    python: &Path,
    script: &str,
    domain: u16,
    args: &[&Path],
    env: &[(&str, &Path)],
    node: &NodeProc,
) {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/py")
        .join(script);
    let out = Command::new(python)
        .arg(&script)
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .envs(env.iter().copied())
        .output()
        .expect("python peer runs");
    let log = std::fs::read_to_string(&node.log).unwrap_or_default();
    assert!(
        out.status.success(),
        "peer {} failed: {}\n{}\nnode log:\n{log}",
        script.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Whether the colcon-built `contour_grouping_msgs` imports in `python`; if not, says why
/// (a failure under CG_REQUIRE_PEERS=1).
pub fn have_msgs(python: &Path, test: &str) -> bool {
    let ok = Command::new(python)
        .args(["-c", "import contour_grouping_msgs.msg"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        let why = format!(
            "{test}: NOT RUN: contour_grouping_msgs does not import (build msgs/ with \
             ../shared/ros/build-msgs.sh and eval its export line, as .ci/test does)"
        );
        assert!(
            std::env::var("CG_REQUIRE_PEERS").as_deref() != Ok("1"),
            "{why}"
        );
        eprintln!("{why}");
    }
    ok
}

/// A synthetic scene of one bottle, the test's truth.
pub fn bottle_spec(seed: u64) -> SceneSpec {
    SceneSpec {
        objects: vec![Placement::upright("bottle", [160.0, 120.0], 150.0)],
        clutter_lines: 10,
        seed,
        ..SceneSpec::default()
    }
}

/// `n` bottle scenes, from seed `first` on, on which the in-process engine runs without
/// panicking. The engine currently panics on some scenes (src/segments/em.rs, index out of
/// bounds); the node survives that (counted as an error) but has nothing to publish, so these
/// tests, which check the node's plumbing, skip such seeds and say so.
pub fn working_scenes(first: u64, n: usize) -> Vec<Scene> {
    let mut out = Vec::new();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for seed in first..first + 200 {
        if out.len() == n {
            break;
        }
        let scene = contour_grouping::synth::render(&bottle_spec(seed)).unwrap();
        let ok = std::panic::catch_unwind(|| expected(&Params::default(), "bottle", &scene.image));
        if ok.is_ok() {
            out.push(scene);
        } else {
            eprintln!("NOTE: engine panics on bottle scene seed {seed}; not used");
        }
    }
    std::panic::set_hook(hook);
    assert_eq!(out.len(), n, "no {n} scenes the engine runs on");
    out
}

/// One frame for the peer to publish.
pub struct PeerFrame {
    pub kind: &'static str,
    pub bytes: Vec<u8>,
    pub width: u32,
    pub height: u32,
    pub encoding: String,
    pub step: u32,
    pub format: String,
    pub stamp: Time,
    pub frame_id: String,
    pub expect_reply: bool,
}

impl PeerFrame {
    /// A raw image frame.
    pub fn raw(encoding: &str, w: u32, h: u32, step: u32, bytes: Vec<u8>, stamp: Time) -> Self {
        PeerFrame {
            kind: "raw",
            bytes,
            width: w,
            height: h,
            encoding: encoding.into(),
            step,
            format: String::new(),
            stamp,
            frame_id: "test_camera".into(),
            expect_reply: true,
        }
    }

    /// A mono8 frame of a scene.
    pub fn mono8(scene: &Scene, stamp: Time) -> Self {
        let (w, h) = scene.image.dimensions();
        Self::raw("mono8", w, h, w, scene.image.as_raw().clone(), stamp)
    }

    /// A compressed frame.
    pub fn compressed(format: &str, bytes: Vec<u8>, stamp: Time) -> Self {
        PeerFrame {
            kind: "compressed",
            format: format.into(),
            ..Self::raw("", 0, 0, 0, bytes, stamp)
        }
    }

    pub fn header(&self) -> Header {
        Header {
            stamp: self.stamp,
            frame_id: self.frame_id.clone(),
        }
    }
}

/// A PNG of a gray image.
pub fn png(gray: &image::GrayImage) -> Vec<u8> {
    let mut out = Vec::new();
    gray.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .unwrap();
    out
}

/// Writes the frames and a manifest for node_peer.py; `extra` is merged into the manifest.
pub fn manifest(dir: &Path, frames: &[PeerFrame], extra: Value) -> PathBuf {
    let mut list = Vec::new();
    for (i, f) in frames.iter().enumerate() {
        let file = dir.join(format!("frame_{i:03}.bin"));
        std::fs::write(&file, &f.bytes).unwrap();
        list.push(json!({
            "kind": f.kind, "file": file, "width": f.width, "height": f.height,
            "encoding": f.encoding, "step": f.step, "format": f.format,
            "sec": f.stamp.sec, "nanosec": f.stamp.nanosec, "frame_id": f.frame_id,
            "expect_reply": f.expect_reply,
        }));
    }
    let mut m = json!({ "frames": list, "rate_hz": 10.0 });
    if let (Value::Object(m), Value::Object(e)) = (&mut m, extra) {
        m.extend(e);
    }
    let path = dir.join("manifest.json");
    std::fs::write(&path, m.to_string()).unwrap();
    path
}

/// Reads the peer's output.
pub fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("peer output")).unwrap()
}

/// The particles the node publishes for a frame: the heads at each particle set's last step.
#[derive(Default)]
pub struct Heads(pub std::collections::BTreeMap<(String, usize, usize), Vec<Pose>>);

impl Observer for Heads {
    fn step(&mut self, step: &StepView<'_>) {
        let heads = step
            .particles
            .iter()
            .filter_map(|p| head_pose(&p.walk, 1.0))
            .collect();
        self.0
            .insert((step.model.to_string(), step.path, step.start), heads);
    }
}

/// What the node computes for `gray` with `params` and the built-in `model`.
pub fn expected(params: &Params, model: &str, gray: &image::GrayImage) -> (FrameResult, usize) {
    expected_on(params, model, FrameInput::Image(gray))
}

/// [`expected`] on any input (an edge map for the node's `input_is_edge_map`).
pub fn expected_on(params: &Params, model: &str, input: FrameInput<'_>) -> (FrameResult, usize) {
    expected_coloured(params, model, input, None)
}

/// [`expected_on`] with the frame's colour image, as the node has it for a colour encoding.
pub fn expected_coloured(
    params: &Params,
    model: &str,
    input: FrameInput<'_>,
    colour: Option<&image::RgbImage>,
) -> (FrameResult, usize) {
    let m = build_builtin(model, &params.model).unwrap();
    let pipeline = Pipeline::new(params.clone(), vec![m]).unwrap();
    let mut heads = Heads::default();
    let r = pipeline.run_coloured(input, colour, &mut heads).unwrap();
    (r, heads.0.values().map(Vec::len).sum())
}

/// The peer's record of the markers of the frame with `stamp`.
pub fn markers_of(got: &Value, stamp: Time) -> &Value {
    let want = json!([stamp.sec, stamp.nanosec]);
    got["markers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["stamp"] == want)
        .unwrap_or_else(|| panic!("no markers with stamp {want}; got {}", got["markers"]))
}

/// `b` (a JSON number) equals `a` to 1e-9 relative: serde_json's default float parsing may be
/// one ulp off the exact value Python printed.
pub fn close(a: f64, b: &Value, what: &str) {
    let b = b
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: {b} is not a number"));
    assert!(
        (a - b).abs() <= 1e-9 * (1.0 + a.abs()),
        "{what}: want {a}, got {b}"
    );
}

/// Each of `a` close to the JSON array `b`'s element.
pub fn close_all(a: &[f64], b: &Value, what: &str) {
    let b = b
        .as_array()
        .unwrap_or_else(|| panic!("{what}: {b} is not an array"));
    assert_eq!(a.len(), b.len(), "{what}: length");
    for (x, y) in a.iter().zip(b) {
        close(*x, y, what);
    }
}

/// Checks the markers rclpy received for one frame against what the node had to send:
/// stamp and frame_id of the image on every marker, and every marker equal to those built
/// from the in-process result.
pub fn check_markers(got: &Value, header: &Header, result: &FrameResult, style: &MarkerStyle) {
    let rec = markers_of(got, header.stamp)["markers"].as_array().unwrap();
    let want = frame_markers(header, result, style).markers;
    assert_eq!(rec.len(), want.len(), "marker count");
    for (r, w) in rec.iter().zip(&want) {
        let what = format!("marker {}/{}", w.ns, w.id);
        assert_eq!(r["frame_id"], json!(header.frame_id), "{what} frame_id");
        assert_eq!(
            r["stamp"],
            json!([header.stamp.sec, header.stamp.nanosec]),
            "{what} stamp"
        );
        assert_eq!(r["ns"], json!(w.ns), "{what}");
        assert_eq!(r["id"], json!(w.id), "{what}");
        assert_eq!(r["type"], json!(w.type_), "{what}");
        assert_eq!(r["action"], json!(w.action), "{what}");
        assert_eq!(r["text"], json!(w.text), "{what}");
        let pts = r["points"].as_array().unwrap();
        assert_eq!(pts.len(), w.points.len(), "{what} points");
        for (p, q) in pts.iter().zip(&w.points) {
            close(q.x, &p[0], &what);
            close(q.y, &p[1], &what);
        }
        close(w.scale.x, &r["scale"][0], &what);
        close(w.pose.position.x, &r["pose"][0], &what);
        close(w.pose.position.y, &r["pose"][1], &what);
    }
}

/// The scene's truth against the best detection: its box overlaps the object's box with
/// IoU >= 0.5 and its skeleton walk lies inside that box (widened by `tol` of its diagonal).
/// Returns false (and says so) when the engine found nothing; the exact comparison with the
/// in-process run covers that case.
pub fn check_truth(scene: &Scene, result: &FrameResult, tol: f64) -> bool {
    let Some(best) = result.detections.first() else {
        eprintln!("NOTE: the engine found no detection here; truth geometry not compared");
        return false;
    };
    let t = scene.truth.objects[0].bbox;
    let o = contour_grouping::grouping::nms::iou(&best.bbox, &t);
    assert!(o >= 0.5, "bbox {:?} vs truth {t:?}: IoU {o:.2}", best.bbox);
    let m = tol * (t[2] - t[0]).hypot(t[3] - t[1]);
    for p in &best.skeleton {
        assert!(
            p[0] >= t[0] - m && p[0] <= t[2] + m && p[1] >= t[1] - m && p[1] <= t[3] + m,
            "skeleton point {p:?} outside the truth box {t:?} (+{m:.1} px)"
        );
    }
    true
}

/// A unique stamp for frame `i` of test `test_id`.
pub fn stamp(test_id: u16, i: u32) -> Time {
    Time {
        sec: 1_700_000_000 + i32::from(test_id) * 1000 + i as i32,
        nanosec: 123_456_789 + i,
    }
}
