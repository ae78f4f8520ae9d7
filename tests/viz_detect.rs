//! `detect --rerun-save` on a synthetic scene: the recording, read back with the Python
//! rerun-sdk 0.36.3, has the documented entity paths, one row per filter step the engine
//! ran (as `detect --format text` counts them), the configured number of particle strips in
//! every step, and the same grouped contour that `detect --format json` prints.
#![cfg(feature = "viz")]

mod common;
mod viz_common;

use std::path::Path;
use std::process::Command;

use contour_grouping::Detection;
use contour_grouping::segments::Segment;
use contour_grouping::synth::{Placement, SceneSpec, render};
use contour_grouping::viz::paths;
use viz_common::{assert_same_contour, rrd_verify, summarise};

/// Not the default (100), so the count in the recording is the configured one.
const PARTICLES: usize = 24;
const SEED: &str = "5";

fn detect(image: &Path, extra: &[&str]) -> String {
    let particles = format!("filter.particles={PARTICLES}");
    let out = Command::new(common::binary())
        .args(["detect", "--model", "builtin:bottle", "--image"])
        .arg(image)
        .args(["--seed", SEED, "--set", &particles])
        .args(extra)
        .output()
        .expect("running detect");
    assert!(
        out.status.success(),
        "detect {extra:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

/// The "N filter steps" of `detect --format text`'s first line (FrameStats.filter_steps).
fn filter_steps(text: &str) -> usize {
    let first = text.lines().next().expect("a summary line");
    let words: Vec<&str> = first.split_whitespace().collect();
    let at = words
        .windows(3)
        .position(|w| w[1] == "filter" && w[2].starts_with("steps"))
        .unwrap_or_else(|| panic!("no filter step count in {first:?}"));
    words[at].parse().expect("a count")
}

/// The detections of `detect --format json`, as the library's type.
fn detections(json: &str) -> Vec<Detection> {
    let v: serde_json::Value = serde_json::from_str(json).expect("detect JSON");
    v["detections"]
        .as_array()
        .expect("detections")
        .iter()
        .map(|d| {
            let segs: Vec<[f64; 4]> = serde_json::from_value(d["segments"].clone()).unwrap();
            Detection {
                model: d["model"].as_str().unwrap().into(),
                score: d["score"].as_f64().unwrap(),
                bbox: serde_json::from_value(d["bbox"].clone()).unwrap(),
                segments: segs
                    .iter()
                    .map(|s| Segment::new([s[0], s[1]], [s[2], s[3]]))
                    .collect(),
                skeleton: serde_json::from_value(d["skeleton"].clone()).unwrap(),
                evidence: Default::default(),
            }
        })
        .collect()
}

#[test]
fn detect_recording_matches_the_run() {
    let Some(py) = common::python("detect_recording_matches_the_run") else {
        return;
    };
    let dir = common::tempdir();
    let scene = render(&SceneSpec {
        width: 240,
        height: 200,
        objects: vec![Placement {
            shape: "bottle".into(),
            center: [120.0, 100.0],
            height: 130.0,
            rotation: 0.05,
        }],
        seed: 11,
        ..SceneSpec::default()
    })
    .expect("scene");
    let image = dir.path().join("bottle.png");
    scene.image.save(&image).expect("png");
    let rrd = dir.path().join("bottle.rrd");
    let rrd_arg = rrd.to_str().unwrap();
    let text = detect(&image, &["--format", "text", "--rerun-save", rrd_arg]);
    let steps = filter_steps(&text);
    let json = detections(&detect(&image, &["--format", "json"]));
    assert!(steps > 0, "the engine ran no filter step: {text}");
    assert!(!json.is_empty(), "no detection on the synthetic bottle");

    rrd_verify(&py, &rrd);
    let s = summarise(&py, &rrd, &[paths::CONTOUR]);
    assert_eq!(s.recordings, 1);
    for path in paths::ALL.iter().filter(|p| **p != paths::RESAMPLED) {
        assert!(s.has(path), "{path} not in the recording");
    }
    let strips = s.cells(paths::PARTICLES, "LineStrips2D:strips");
    assert_eq!(strips.len(), steps, "one particle row per filter step");
    assert!(
        strips.iter().all(|c| c.instances == PARTICLES),
        "a step without {PARTICLES} particle strips"
    );
    assert!(
        strips.windows(2).all(|w| w[0].step < w[1].step),
        "ticks increase"
    );
    assert!(strips.iter().all(|c| c.frame == 0));
    for path in [paths::N_EFF, paths::CANDIDATES, paths::ITERATION] {
        assert_eq!(s.cells(path, "Scalars:scalars").len(), steps, "{path}");
    }
    assert!(s.cells(paths::RESAMPLED, "TextLog:text").len() <= steps);
    let contours = s.strips(paths::CONTOUR);
    assert_eq!(contours.len(), 1, "one result per frame");
    assert_same_contour(&contours[0], &json);
    let boxes = s.cells(paths::DETECTIONS, "Boxes2D:half_sizes");
    assert_eq!(boxes.last().map(|c| c.instances), Some(json.len()));
    let size = std::fs::metadata(&rrd).unwrap().len();
    eprintln!("recording: {steps} steps of {PARTICLES} particles, {size} bytes");
}
