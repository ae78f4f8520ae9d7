//! `node --rerun-save`: a real rclpy peer publishes synthetic frames to the live node, the
//! node is stopped with SIGINT, and the recording it flushed on the way out, read back with
//! the Python rerun-sdk 0.36.3, holds every processed frame on the `frame` timeline (0, 1,
//! ...) with the image header stamp on the `stamp` timeline, one particle row per filter
//! step, and the contour the same pipeline finds in-process; `rerun rrd verify` accepts it.
#![cfg(all(feature = "ros", feature = "viz"))]

mod common;
mod node_util;
mod viz_common;

use contour_grouping::Params;
use contour_grouping::viz::paths;
use node_util::*;
use serde_json::json;
use viz_common::{assert_same_contour, rrd_verify, summarise};

#[test]
fn node_records_every_processed_frame_with_its_header_stamp() {
    const D: u16 = 48;
    let Some(py) = common::python("node --rerun-save") else {
        return;
    };
    let dir = common::tempdir();
    let scenes = working_scenes(21, 3);
    let frames: Vec<PeerFrame> = scenes
        .iter()
        .enumerate()
        .map(|(i, s)| PeerFrame::mono8(s, stamp(D, i as u32)))
        .collect();
    let m = manifest(
        dir.path(),
        &frames,
        json!({
            "image_topic": "/t48/image",
            "listen": {"markers": "/t48/contour_grouping/markers"},
        }),
    );
    let rrd = dir.path().join("node.rrd");
    let node = NodeProc::start(
        D,
        dir.path(),
        &[
            "--model",
            "bottle",
            "--rerun-save",
            rrd.to_str().unwrap(),
            "--ros-args",
            "-r",
            "__ns:=/t48",
        ],
    );
    let out = dir.path().join("out.json");
    run_peer(&py, "node_peer.py", D, &[&m, &out], &node);
    let log = node.stop();
    let got = read_json(&out);
    assert_eq!(got["unanswered"], json!([]), "{log}");
    assert!(
        log.contains("rerun: recorded"),
        "no flush at shutdown:\n{log}"
    );
    let [_, processed, _, errors] = final_counters(&log);
    assert_eq!(errors, 0, "{log}");
    // The peer waits for each frame's markers before the next; a lost best-effort frame is
    // sent again, so a stamp may be processed (and recorded) twice, never skipped.
    assert!(processed >= frames.len() as u64, "{log}");

    rrd_verify(&py, &rrd);
    let s = summarise(&py, &rrd, &[paths::CONTOUR]);
    assert_eq!(s.recordings, 1);
    assert_eq!(s.application_id.as_deref(), Some("contour_grouping"));
    let images = s.cells(paths::IMAGE, "Image:buffer");
    assert_eq!(
        images.len() as u64,
        processed,
        "one image per processed frame"
    );
    let frame_index: Vec<i64> = images.iter().map(|c| c.frame).collect();
    assert_eq!(frame_index, (0..processed as i64).collect::<Vec<_>>());
    let mut stamps: Vec<i64> = images
        .iter()
        .map(|c| c.stamp.expect("every frame has the stamp timeline"))
        .collect();
    stamps.dedup();
    let want: Vec<i64> = frames.iter().map(|f| f.stamp.as_nanos()).collect();
    assert_eq!(stamps, want, "stamp timeline = the published header stamps");

    let contours = s.strips(paths::CONTOUR);
    assert_eq!(contours.len() as u64, processed, "one result per frame");
    let strips = s.cells(paths::PARTICLES, "LineStrips2D:strips");
    assert!(
        !strips.is_empty(),
        "the engine ran no filter step on any frame"
    );
    let particles = Params::default().filter.particles;
    for (k, img) in images.iter().enumerate() {
        let i = want
            .iter()
            .position(|&w| Some(w) == img.stamp)
            .expect("a published stamp");
        let (result, _) = expected(&Params::default(), "bottle", &scenes[i].image);
        assert_same_contour(&contours[k], &result.detections);
        let steps: Vec<_> = strips.iter().filter(|c| c.frame == img.frame).collect();
        assert_eq!(
            steps.len(),
            result.stats.filter_steps,
            "frame {k}: one particle row per filter step"
        );
        assert!(steps.iter().all(|c| c.stamp == img.stamp));
        assert!(steps.iter().all(|c| c.instances == particles));
    }
    eprintln!(
        "recorded {processed} frames, {} filter steps, {} bytes",
        strips.len(),
        std::fs::metadata(&rrd).map_or(0, |m| m.len())
    );
}
