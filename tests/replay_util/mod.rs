//! Helpers of the replay tests: make small bags from synthetic sequences, run the replay
//! binary, check that an output is a valid finished MCAP, and compute what the replay must
//! have recorded by running the same pipeline in-process on the same decoded frames.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use contour_grouping::grouping::FrameResult;
use contour_grouping::interfaces::{Header, ImageLimits};
use contour_grouping::model::build_builtin;
use contour_grouping::replay::bagmaker::{BagSpec, FrameFormat, make_bag};
use contour_grouping::replay::messages::decode_frame;
use contour_grouping::replay::{BagReader, Event, Layout};
use contour_grouping::synth::{Placement, SceneSpec};
use contour_grouping::{FrameInput, Params, Pipeline};

use super::common;

/// The model the replay tests search for (given to the binary as `--model builtin:NAME`).
pub const MODEL: &str = "swan";

/// The limits the replay binary uses by default.
pub const LIMITS: ImageLimits = contour_grouping::replay::DEFAULT_FRAME_SETTINGS.limits;

/// A small sequence: a swan moving right through clutter.
pub fn spec(frames: usize, format: FrameFormat) -> BagSpec {
    BagSpec {
        scene: SceneSpec {
            width: 320,
            height: 240,
            objects: vec![Placement::upright(MODEL, [110.0, 120.0], 150.0)],
            seed: 7,
            ..SceneSpec::default()
        },
        velocity: [8.0, 0.0],
        frames,
        format,
        ..BagSpec::default()
    }
}

/// Records `spec` at `path`.
pub fn bag(path: &Path, spec: &BagSpec, layout: Layout) -> PathBuf {
    let rec = make_bag(spec, path, layout).expect("bag made");
    rec.directory.unwrap_or(rec.mcap)
}

/// Runs `contour_grouping replay ARGS...`.
pub fn replay(args: &[&str]) -> Output {
    Command::new(common::binary())
        .arg("replay")
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("replay runs")
}

/// Asserts success and returns stdout.
pub fn ok(out: &Output) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "replay failed: {}\nstdout: {stdout}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The pipeline the binary builds for `--model builtin:MODEL` and default parameters.
pub fn pipeline() -> Pipeline {
    let params = Params::default();
    let model = build_builtin(MODEL, &params.model).expect("built-in model");
    Pipeline::new(params, vec![model]).expect("pipeline")
}

/// One image of a bag and what the engine makes of it (`None`: the engine failed).
pub struct Expected {
    pub topic: String,
    pub log_time: u64,
    pub header: Header,
    pub result: Option<FrameResult>,
}

/// Every image of `bag` (topics `topics`, all image topics if empty), decoded as the replay
/// decodes it, and the pipeline's result on it.
pub fn expected(bag: &Path, topics: &[&str], pipeline: &Pipeline) -> Vec<Expected> {
    let files = contour_grouping::replay::rosbag2::bag_files(bag).unwrap();
    let mut out = Vec::new();
    for event in BagReader::new(files).unwrap() {
        let Event::Message(m) = event.unwrap() else {
            continue;
        };
        if !contour_grouping::replay::messages::is_image_channel(&m.channel)
            || (!topics.is_empty() && !topics.contains(&m.channel.topic.as_str()))
        {
            continue;
        }
        let Ok((header, decoded)) = decode_frame(&m, LIMITS) else {
            continue;
        };
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pipeline
                .run_coloured(
                    FrameInput::Image(&decoded.gray),
                    decoded.colour.as_ref(),
                    &mut contour_grouping::grouping::NoObserver,
                )
                .ok()
        }))
        .ok()
        .flatten();
        out.push(Expected {
            topic: m.channel.topic.clone(),
            log_time: m.log_time,
            header,
            result,
        });
    }
    out
}

/// Reads `path` with the `mcap` crate's strict reader (CRCs checked, summary required) and
/// returns the number of messages per topic. Panics if the file is not a valid finished MCAP.
pub fn valid_mcap(path: &Path) -> BTreeMap<String, u64> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let summary = mcap::Summary::read(&bytes)
        .unwrap_or_else(|e| panic!("{}: summary unreadable: {e}", path.display()))
        .unwrap_or_else(|| panic!("{}: no summary section", path.display()));
    let stats = summary.stats.expect("statistics record");
    let mut counts = BTreeMap::new();
    let options = mcap::read::Options::ValidateChunkCrcs.into();
    for m in mcap::MessageStream::new_with_options(&bytes, options).unwrap() {
        let m = m.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
    }
    assert_eq!(counts.values().sum::<u64>(), stats.message_count);
    counts
}

/// The `.mcap` file of an output (itself, or the one file of a rosbag2 directory).
pub fn mcap_of(output: &Path) -> PathBuf {
    if output.is_dir() {
        let files = contour_grouping::replay::rosbag2::bag_files(output).unwrap();
        assert_eq!(files.len(), 1);
        files[0].clone()
    } else {
        output.to_path_buf()
    }
}

/// Runs `tests/py/SCRIPT ARGS...` with the test Python and parses its JSON output.
pub fn python_json(py: &Path, script: &str, args: &[&Path]) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/py")
        .join(script);
    let out = Command::new(py)
        .arg(&script)
        .args(args)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{} failed: {}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON from the Python script")
}
