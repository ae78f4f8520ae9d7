//! `replay --rerun-save` on the default bag (`bags/bottle_clutter.mcap`, 40 frames): one
//! recording, read back with the Python rerun-sdk 0.36.3, covers every frame of the bag in
//! bag order on the `frame` timeline (0..40) with its header stamp on `stamp`, one
//! `result/contour` row per frame equal to what the same pipeline finds in-process, and one
//! particle row per filter step (issue 8). `rerun rrd verify` is left to viz_node, viz_rrd
//! and viz_detect: on this ~65 MB recording it takes minutes.
#![cfg(feature = "viz")]

mod common;
mod replay_util;
mod viz_common;

use std::path::Path;

use contour_grouping::viz::paths;
use contour_grouping::{Params, Pipeline};
use viz_common::{assert_same_contour, summarise};

#[test]
fn replay_of_the_default_bag_is_one_recording_of_all_frames() {
    let Some(py) = common::python("replay --rerun-save") else {
        return;
    };
    let bag = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/bags/bottle_clutter.mcap"
    ));
    let dir = common::tempdir();
    let (out, rrd) = (dir.path().join("out.mcap"), dir.path().join("replay.rrd"));
    // --jobs 2 is accepted; with a recording one worker runs the frames, in bag order.
    replay_util::ok(&replay_util::replay(&[
        "--input",
        bag.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--model",
        "builtin:bottle",
        "--jobs",
        "2",
        "--rerun-save",
        rrd.to_str().unwrap(),
    ]));

    let params = Params::default();
    let model = contour_grouping::model::build_builtin("bottle", &params.model).unwrap();
    let pipeline = Pipeline::new(params.clone(), vec![model]).unwrap();
    let want = replay_util::expected(bag, &[], &pipeline);
    assert_eq!(want.len(), 40, "bags/README.md: 40 frames");

    let s = summarise(&py, &rrd, &[paths::CONTOUR]);
    assert_eq!(s.recordings, 1, "one recording for the whole bag");
    assert_eq!(s.application_id.as_deref(), Some("contour_grouping"));
    let images = s.cells(paths::IMAGE, "Image:buffer");
    let frames: Vec<i64> = images.iter().map(|c| c.frame).collect();
    assert_eq!(frames, (0..want.len() as i64).collect::<Vec<_>>());
    let stamps: Vec<Option<i64>> = images.iter().map(|c| c.stamp).collect();
    let bag_stamps: Vec<Option<i64>> = want
        .iter()
        .map(|w| Some(w.header.stamp.as_nanos()))
        .collect();
    assert_eq!(
        stamps, bag_stamps,
        "stamp timeline = the bag's header stamps"
    );

    let contours = s.strips(paths::CONTOUR);
    assert_eq!(contours.len(), want.len(), "one result per frame");
    let strips = s.cells(paths::PARTICLES, "LineStrips2D:strips");
    for (f, w) in want.iter().enumerate() {
        let result = w
            .result
            .as_ref()
            .expect("the engine runs on every bag frame");
        assert_same_contour(&contours[f], &result.detections);
        let steps = strips.iter().filter(|c| c.frame == f as i64).count();
        assert_eq!(
            steps, result.stats.filter_steps,
            "frame {f}: one particle row per filter step"
        );
    }
    let size = std::fs::metadata(&rrd).unwrap().len();
    eprintln!(
        "recorded {} frames, {} particle rows (filter steps), {size} bytes ({} bytes per frame)",
        want.len(),
        strips.len(),
        size / want.len() as u64
    );
}
