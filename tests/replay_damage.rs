//! Bad input: a file truncated inside a chunk, a chunk with a bad CRC, a channel with an
//! undefined schema, an image whose CDR is cut short, a bag without image topics, and an
//! interrupted replay. Each is reported, what must be skipped is skipped, the rest is
//! processed, and the output is always a valid finished MCAP.

mod common;
mod replay_util;

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use contour_grouping::interfaces::{self, Header, PoseStamped, RosMessage, Time};
use contour_grouping::replay::bagmaker::{FrameFormat, encode_frame};
use contour_grouping::replay::{Layout, ReplayOptions, ReplaySummary, messages::IMAGE_TYPE};
use contour_grouping::{Params, Pipeline, synth};
use replay_util::{bag, replay, spec, valid_mcap};

const IMAGE_TOPIC: &str = "/camera/image_raw";
const START_NS: u64 = 1_700_000_000_000_000_000;
const STEP_NS: u64 = 100_000_000;

/// How the hand-made bag differs from a clean one.
#[derive(Default)]
struct Damage {
    /// Frame whose CDR is cut to this many bytes.
    cut_frame: Option<(usize, usize)>,
    /// A channel `/odd` with a schema of its own, one message per frame.
    odd_channel: bool,
}

/// `frames` synthetic 160x120 mono8 images written with the `mcap` crate directly:
/// uncompressed, one frame per chunk (or no chunks), so tests can damage known bytes.
fn hand_bag(path: &Path, frames: usize, chunked: bool, damage: &Damage) {
    let s = spec(frames, FrameFormat::Mono8);
    let scene = synth::SceneSpec {
        width: 160,
        height: 120,
        objects: Vec::new(),
        ..s.scene
    };
    let scenes = synth::sequence(&scene, frames, [0.0, 0.0]).unwrap();
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(None)
        .use_chunks(chunked)
        .chunk_size(Some(1))
        .create(file)
        .unwrap();
    let schema = interfaces::Image::schema();
    let sid = w
        .add_schema(IMAGE_TYPE, "ros2msg", schema.as_bytes())
        .unwrap();
    let cid = w
        .add_channel(sid, IMAGE_TOPIC, "cdr", &BTreeMap::new())
        .unwrap();
    let odd = if damage.odd_channel {
        let osid = w
            .add_schema("odd/msg/Thing", "ros2msg", b"int32 x")
            .unwrap();
        Some(
            w.add_channel(osid, "/odd", "cdr", &BTreeMap::new())
                .unwrap(),
        )
    } else {
        None
    };
    for (i, scene) in scenes.iter().enumerate() {
        let t = START_NS + i as u64 * STEP_NS;
        let header = Header {
            stamp: Time::from_nanos(t as i64),
            frame_id: "camera".into(),
        };
        let mut data = encode_frame(&scene.image, &header, FrameFormat::Mono8).unwrap();
        if let Some((frame, len)) = damage.cut_frame
            && frame == i
        {
            data.truncate(len);
        }
        let h = |channel_id| mcap::records::MessageHeader {
            channel_id,
            sequence: i as u32,
            log_time: t,
            publish_time: t,
        };
        w.write_to_known_channel(&h(cid), &data).unwrap();
        if let Some(o) = odd {
            w.write_to_known_channel(&h(o), &[0, 1, 0, 0, 7, 0, 0, 0])
                .unwrap();
        }
    }
    w.finish().unwrap();
}

/// Offset and length of the chunk holding frame `i` (from the summary's chunk indexes).
fn chunk_of_frame(path: &Path, i: usize) -> (u64, u64) {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let t = START_NS + i as u64 * STEP_NS;
    let c = summary
        .chunk_indexes
        .iter()
        .find(|c| c.message_start_time == t && c.message_end_time == t)
        .expect("frame i alone in a chunk");
    (c.chunk_start_offset, c.chunk_length)
}

/// The replay library on `input` with no models (the engine's cost is not under test here).
fn run(input: &Path, output: &Path) -> ReplaySummary {
    let pipeline = Pipeline::new(Params::default(), Vec::new()).unwrap();
    let options = ReplayOptions {
        jobs: 2,
        ..ReplayOptions::new(input, output)
    };
    contour_grouping::replay::replay(&options, &pipeline, &AtomicBool::new(false), &|_| {}).unwrap()
}

/// Image frames the replay decoded and gave the engine (whatever the engine made of them).
fn handled(s: &ReplaySummary) -> u64 {
    let engine_failed: u64 = ["pipeline error", "pipeline panic"]
        .iter()
        .filter_map(|r| s.skipped.get(*r))
        .sum();
    s.frames + engine_failed
}

/// The output holds one contours and one markers message per frame the engine processed.
fn assert_results(counts: &BTreeMap<String, u64>, s: &ReplaySummary) {
    for topic in ["/contour_grouping/contours", "/contour_grouping/markers"] {
        assert_eq!(counts.get(topic).copied().unwrap_or(0), s.frames, "{topic}");
    }
}

#[test]
fn truncated_inside_a_chunk_keeps_the_chunks_before() {
    let dir = common::tempdir();
    let good = dir.path().join("good.mcap");
    hand_bag(&good, 6, true, &Damage::default());
    // Cut in the middle of the chunk holding frame 3.
    let (start, len) = chunk_of_frame(&good, 3);
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..(start + len / 2) as usize]).unwrap();
    let out = dir.path().join("out.mcap");
    let s = run(&cut, &out);
    assert_eq!(handled(&s), 3, "{s:?}");
    assert_eq!(s.problems.len(), 1, "{:?}", s.problems);
    assert!(s.problems[0].contains("truncated"), "{}", s.problems[0]);
    let counts = valid_mcap(&out);
    assert_eq!(counts[IMAGE_TOPIC], 3);
    assert_results(&counts, &s);
}

#[test]
fn a_chunk_with_a_bad_crc_is_skipped_and_the_rest_processed() {
    let dir = common::tempdir();
    let path = dir.path().join("crc.mcap");
    hand_bag(&path, 6, true, &Damage::default());
    let (start, len) = chunk_of_frame(&path, 2);
    let mut bytes = std::fs::read(&path).unwrap();
    // A pixel near the end of the chunk: the records still parse, only the CRC disagrees.
    bytes[(start + len - 100) as usize] ^= 0x5a;
    std::fs::write(&path, &bytes).unwrap();
    let out = dir.path().join("out.mcap");
    let s = run(&path, &out);
    assert_eq!(handled(&s), 5, "{s:?}");
    assert_eq!(s.problems.len(), 1, "{:?}", s.problems);
    assert!(s.problems[0].contains("CRC"), "{}", s.problems[0]);
    let counts = valid_mcap(&out);
    assert_eq!(counts[IMAGE_TOPIC], 5);
    assert_results(&counts, &s);
}

#[test]
fn a_channel_with_an_undefined_schema_is_reported_and_skipped() {
    let dir = common::tempdir();
    let path = dir.path().join("schema.mcap");
    hand_bag(
        &path,
        3,
        false,
        &Damage {
            odd_channel: true,
            ..Damage::default()
        },
    );
    // Point `/odd` (schema 2) at schema 99, in the data section and in the summary.
    let mut bytes = std::fs::read(&path).unwrap();
    let mut pattern = 2u16.to_le_bytes().to_vec();
    pattern.extend_from_slice(&4u32.to_le_bytes());
    pattern.extend_from_slice(b"/odd");
    let mut patched = 0;
    for i in 0..bytes.len() - pattern.len() {
        if bytes[i..i + pattern.len()] == pattern[..] {
            bytes[i..i + 2].copy_from_slice(&99u16.to_le_bytes());
            patched += 1;
        }
    }
    assert_eq!(patched, 2, "channel record in data and summary");
    std::fs::write(&path, &bytes).unwrap();
    let out = dir.path().join("out.mcap");
    let s = run(&path, &out);
    assert_eq!(handled(&s), 3, "{s:?}");
    assert_eq!(s.problems.len(), 1, "{:?}", s.problems);
    assert!(
        s.problems[0].contains("/odd") && s.problems[0].contains("schema 99"),
        "{}",
        s.problems[0]
    );
    let counts = valid_mcap(&out);
    assert!(!counts.contains_key("/odd"));
    assert_eq!(counts[IMAGE_TOPIC], 3);
    assert_results(&counts, &s);
}

#[test]
fn an_image_with_cut_cdr_is_skipped_with_its_reason() {
    let dir = common::tempdir();
    let path = dir.path().join("cdr.mcap");
    let damage = Damage {
        cut_frame: Some((1, 40)),
        ..Damage::default()
    };
    hand_bag(&path, 4, true, &damage);
    let out = dir.path().join("out.mcap");
    let s = run(&path, &out);
    assert_eq!(s.skipped.get("undecodable CDR"), Some(&1), "{s:?}");
    assert_eq!(handled(&s), 3);
    assert!(s.problems.is_empty(), "{:?}", s.problems);
    let counts = valid_mcap(&out);
    assert_eq!(counts[IMAGE_TOPIC], 4, "the damaged image is still copied");
    assert_results(&counts, &s);
}

#[test]
fn a_bag_without_image_topics_is_an_error_listing_the_topics() {
    let dir = common::tempdir();
    let path = dir.path().join("poses.mcap");
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .create(file)
        .unwrap();
    let sid = w
        .add_schema(
            &PoseStamped::type_name(),
            "ros2msg",
            PoseStamped::schema().as_bytes(),
        )
        .unwrap();
    let cid = w
        .add_channel(sid, "/pose", "cdr", &BTreeMap::new())
        .unwrap();
    let data = interfaces::to_cdr(&PoseStamped::default()).unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: cid,
        sequence: 0,
        log_time: 1,
        publish_time: 1,
    };
    w.write_to_known_channel(&header, &data).unwrap();
    w.finish().unwrap();
    drop(w);
    let out = dir.path().join("out.mcap");
    let (p, o) = (path.to_str().unwrap(), out.to_str().unwrap());
    let r = replay(&["--model", "builtin:swan", "--input", p, "--output", o]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("has no image topic"), "{err}");
    assert!(
        err.contains("/pose (geometry_msgs/msg/PoseStamped)"),
        "{err}"
    );
    let r = replay(&[
        "--model",
        "builtin:swan",
        "--input",
        p,
        "--output",
        o,
        "--topic",
        "/camera",
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("--topic /camera") && err.contains("/pose"),
        "{err}"
    );
}

#[test]
fn sigint_stops_reading_and_finishes_the_output() {
    let dir = common::tempdir();
    let long = contour_grouping::replay::bagmaker::BagSpec {
        period: 10,
        ..spec(400, FrameFormat::Mono8)
    };
    let input = bag(&dir.path().join("long.mcap"), &long, Layout::File);
    let out = dir.path().join("out.mcap");
    let part = dir.path().join("out.mcap.part");
    let mut child = std::process::Command::new(common::binary())
        .args(["replay", "--model", "builtin:swan", "--input"])
        .arg(&input)
        .arg("--output")
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the replay has recorded a few MB (of 30), then interrupt it.
    let recorded = || std::fs::metadata(&part).map_or(0, |m| m.len());
    while recorded() < 3 << 20 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "replay ended before recording"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let pid = child.id().to_string();
    assert!(
        std::process::Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let result = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(result.status.success(), "{}: {stdout}", result.status);
    assert!(stdout.contains("interrupted"), "{stdout}");
    assert!(!part.exists(), "the .part file was renamed");
    let counts = valid_mcap(&out);
    let images = counts.get(IMAGE_TOPIC).copied().unwrap_or(0);
    assert!(images > 0 && images < 400, "{counts:?}");
}
