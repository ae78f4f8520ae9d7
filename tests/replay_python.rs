//! The replay's output read by other implementations: Python `mcap` + `mcap-ros2-support`
//! decode every message of every channel from the schema text in the file alone, `rosbags`
//! opens it as a rosbag2 bag and deserialises every message with its own CDR code; and a bag
//! written by `rosbags` replays. Results are compared with what the engine produces on the
//! same frames in this process.

mod common;
mod replay_util;

use std::path::Path;

use contour_grouping::grouping::FrameResult;
use contour_grouping::interfaces::{Header, MarkerStyle, frame_markers};
use contour_grouping::replay::Layout;
use contour_grouping::replay::bagmaker::FrameFormat;
use contour_grouping::{FrameInput, synth};
use replay_util::{Expected, bag, expected, mcap_of, ok, pipeline, python_json, replay, spec};
use serde_json::Value;

/// The marker style of the replay binary's defaults.
const STYLE: MarkerStyle = contour_grouping::replay::DEFAULT_FRAME_SETTINGS.style;

fn header_json(h: &Header) -> Value {
    serde_json::json!([h.stamp.sec, h.stamp.nanosec, h.frame_id])
}

/// A float as the bit pattern the Python script reports.
fn bits(v: f64) -> Value {
    Value::from(v.to_bits())
}

fn bits_of(vs: &[f64]) -> Value {
    Value::from(vs.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
}

/// The decoded `ContourArray` equals the engine's result on the frame, bit for bit.
fn assert_contours(got: &Value, want: &Expected, result: &FrameResult) {
    assert_eq!(
        got["log_time"], want.log_time,
        "result logged at the image's time"
    );
    assert_eq!(got["header"], header_json(&want.header), "header copied");
    assert_eq!(got["width"], result.width);
    assert_eq!(got["height"], result.height);
    let dets = got["detections"].as_array().unwrap();
    assert_eq!(dets.len(), result.detections.len());
    for (g, d) in dets.iter().zip(&result.detections) {
        assert_eq!(g["model"], d.model);
        assert_eq!(g["score"], bits(d.score), "score {}", d.score);
        assert_eq!(g["bbox"], bits_of(&d.bbox), "bbox {:?}", d.bbox);
        let segs: Vec<Value> = d
            .segments
            .iter()
            .map(|s| serde_json::json!([bits_of(&s.a), bits_of(&s.b), s.support, bits(s.strength)]))
            .collect();
        assert_eq!(g["segments"], Value::from(segs));
        let skel: Vec<Value> = d.skeleton.iter().map(|p| bits_of(p)).collect();
        assert_eq!(g["skeleton"], Value::from(skel));
    }
}

/// The decoded `MarkerArray` has the markers the conversion makes of the result.
fn assert_markers(got: &Value, want: &Expected, result: &FrameResult) {
    let markers = frame_markers(&want.header, result, &STYLE).markers;
    let g = got["markers"].as_array().unwrap();
    assert_eq!(g.len(), markers.len());
    for (gm, m) in g.iter().zip(&markers) {
        assert_eq!(gm["ns"], m.ns);
        assert_eq!(gm["id"], m.id);
        assert_eq!(gm["type"], m.type_);
        assert_eq!(gm["points"], m.points.len());
        assert_eq!(gm["text"], m.text);
    }
}

/// Checks the decoded output against the engine on every frame of `input`.
fn check_output(decoded: &Value, input: &Path, passthrough: bool) {
    let want = expected(input, &[], &pipeline());
    assert!(!want.is_empty());
    assert_eq!(decoded["profile"], "ros2");
    for ch in decoded["channels"].as_array().unwrap() {
        assert_eq!(ch["encoding"], "cdr", "{ch}");
        assert_eq!(ch["schema_encoding"], "ros2msg", "{ch}");
        assert!(
            ch["metadata"]["offered_qos_profiles"]
                .as_str()
                .is_some_and(|q| q.contains("reliability")),
            "{ch}"
        );
    }
    assert!(decoded["metadata"]["rosbag2"]["serialized_metadata"].is_string());
    let msgs = &decoded["messages"];
    let none = Vec::new();
    let contours = msgs["/contour_grouping/contours"]
        .as_array()
        .unwrap_or(&none);
    let markers = msgs["/contour_grouping/markers"]
        .as_array()
        .unwrap_or(&none);
    let processed: Vec<(&Expected, &FrameResult)> = want
        .iter()
        .filter_map(|w| w.result.as_ref().map(|r| (w, r)))
        .collect();
    assert_eq!(contours.len(), processed.len());
    assert_eq!(markers.len(), processed.len());
    for (i, (w, r)) in processed.iter().enumerate() {
        assert_contours(&contours[i], w, r);
        assert_markers(&markers[i], w, r);
    }
    let images = msgs[want[0].topic.as_str()].as_array();
    if passthrough {
        let images = images.expect("input images copied");
        assert_eq!(images.len(), want.len());
        for (g, w) in images.iter().zip(&want) {
            assert_eq!(g["log_time"], w.log_time);
            assert_eq!(g["header"], header_json(&w.header));
        }
    } else {
        assert!(images.is_none(), "--no-passthrough copied the input");
    }
    let stats = &decoded["statistics"]["channel_message_counts"];
    let recorded = stats["/contour_grouping/contours"].as_u64().unwrap_or(0);
    assert_eq!(recorded as usize, contours.len());
    let topics: Vec<&str> = decoded["channels"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["topic"].as_str())
        .collect();
    assert!(topics.contains(&"/contour_grouping/contours"), "{topics:?}");
    assert!(topics.contains(&"/contour_grouping/markers"), "{topics:?}");
}

/// rosbags opens the output as a rosbag2 bag and deserialises every message.
fn check_rosbags(py: &Path, output: &Path, frames: usize, processed: usize) {
    let r = python_json(py, "replay_rosbags.py", &[output]);
    assert_eq!(
        r["topics"]["/contour_grouping/contours"]["count"],
        processed
    );
    assert_eq!(
        r["topics"]["/contour_grouping/markers"]["type"],
        "visualization_msgs/msg/MarkerArray"
    );
    assert_eq!(r["contours"].as_array().unwrap().len(), processed);
    let images = r["images"].as_array().unwrap().len();
    assert!(images == frames || images == 0, "{images} images");
}

#[test]
fn raw_bag_output_decodes_in_python_and_matches_the_engine() {
    let Some(py) = common::python("raw_bag_output_decodes_in_python_and_matches_the_engine") else {
        return;
    };
    let dir = common::tempdir();
    let input = bag(
        &dir.path().join("in.mcap"),
        &spec(4, FrameFormat::Mono8),
        Layout::File,
    );
    let output = dir.path().join("out.mcap");
    let args = [
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ];
    ok(&replay(
        &[&args[..], &["--model", "builtin:swan", "--jobs", "2"]].concat(),
    ));
    let counts = replay_util::valid_mcap(&output);
    assert_eq!(counts["/camera/image_raw"], 4);
    assert_eq!(counts["/synth/truth"], 4, "non-image topics copied");
    let decoded = python_json(&py, "replay_decode.py", &[&output]);
    check_output(&decoded, &input, true);
    let processed = decoded["messages"]["/contour_grouping/contours"]
        .as_array()
        .map_or(0, Vec::len);
    check_rosbags(&py, &output, 4, processed);
}

#[test]
fn compressed_bag_to_rosbag2_directory_without_passthrough() {
    let Some(py) = common::python("compressed_bag_to_rosbag2_directory_without_passthrough") else {
        return;
    };
    let dir = common::tempdir();
    let input = bag(
        &dir.path().join("in"),
        &spec(3, FrameFormat::Png),
        Layout::Rosbag2Dir,
    );
    assert!(input.join("metadata.yaml").exists());
    let output = dir.path().join("out");
    let args = [
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ];
    let extra = [
        "--model",
        "builtin:swan",
        "--rosbag2-dir",
        "--no-passthrough",
    ];
    ok(&replay(&[&args[..], &extra[..]].concat()));
    assert!(output.join("metadata.yaml").exists());
    let counts = replay_util::valid_mcap(&mcap_of(&output));
    assert!(!counts.contains_key("/camera/image_raw"));
    let decoded = python_json(&py, "replay_decode.py", &[&mcap_of(&output)]);
    check_output(&decoded, &input, false);
    let processed = counts
        .get("/contour_grouping/contours")
        .copied()
        .unwrap_or(0);
    check_rosbags(&py, &output, 0, processed as usize);
}

#[test]
fn a_bag_written_by_rosbags_replays() {
    let Some(py) = common::python("a_bag_written_by_rosbags_replays") else {
        return;
    };
    let dir = common::tempdir();
    let frames_dir = dir.path().join("frames");
    std::fs::create_dir_all(&frames_dir).unwrap();
    let s = spec(3, FrameFormat::Mono8);
    let scenes = synth::sequence(&s.scene, s.frames, s.velocity).unwrap();
    for (i, scene) in scenes.iter().enumerate() {
        std::fs::write(
            frames_dir.join(format!("frame_{i:04}.gray")),
            scene.image.as_raw(),
        )
        .unwrap();
    }
    let input = dir.path().join("pybag");
    let (start, step) = (1_650_000_000_123_000_000u64, 100_000_000u64);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/write_rosbags_bag.py");
    let status = std::process::Command::new(&py)
        .arg(&script)
        .arg(&frames_dir)
        .args([
            "320",
            "240",
            "/cam/image",
            &start.to_string(),
            &step.to_string(),
        ])
        .arg(&input)
        .status()
        .unwrap();
    assert!(status.success());
    let output = dir.path().join("out.mcap");
    let args = [
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ];
    let stdout = ok(&replay(&[&args[..], &["--model", "builtin:swan"]].concat()));
    assert!(stdout.contains("/cam/image"), "{stdout}");
    let decoded = python_json(&py, "replay_decode.py", &[&output]);
    let contours = decoded["messages"]["/contour_grouping/contours"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    // The engine on the very frames the Python bag was made from (not decoded by the replay).
    let p = pipeline();
    let mut got = contours.iter();
    for (i, scene) in scenes.iter().enumerate() {
        let stamp = start + i as u64 * step;
        let header = Header {
            stamp: contour_grouping::interfaces::Time::from_nanos(stamp as i64),
            frame_id: "cam".into(),
        };
        let want = Expected {
            topic: "/cam/image".into(),
            log_time: stamp + 1_000_000,
            header,
            result: None,
        };
        let run = std::panic::catch_unwind(|| {
            p.run(
                FrameInput::Image(&scene.image),
                &mut contour_grouping::grouping::NoObserver,
            )
            .ok()
        });
        if let Ok(Some(result)) = run {
            assert_contours(got.next().expect("a result per frame"), &want, &result);
        }
    }
    assert!(got.next().is_none());
    assert_eq!(decoded["messages"]["/notes"].as_array().unwrap().len(), 3);
}
