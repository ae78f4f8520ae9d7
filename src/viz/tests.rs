//! The observer on constructed data, read back from an in-memory Rerun sink.

use std::collections::BTreeMap;

use rerun::external::arrow::array::Array as _;
use rerun::log::{Chunk, LogMsg};
use rerun::{LineStrips2D, RecordingStreamBuilder, TimelineName};

use super::*;
use crate::grouping::ParticleView;

/// Per entity path: for each logged row carrying `component`, the `step` tick and the
/// number of instances.
type Rows = BTreeMap<String, Vec<(i64, usize)>>;

fn rows_of(msgs: &[LogMsg], component: &rerun::ComponentDescriptor) -> Rows {
    let mut rows = Rows::new();
    for msg in msgs {
        let LogMsg::ArrowMsg(_, arrow) = msg else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(arrow).expect("decodable chunk");
        let Some(list) = chunk.components().get_array(component.component) else {
            continue;
        };
        let steps = chunk.timelines().get(&TimelineName::from(timelines::STEP));
        for i in 0..chunk.num_rows() {
            if list.is_valid(i) {
                let tick = steps.map_or(-1, |s| s.times_raw()[i]);
                rows.entry(
                    chunk
                        .entity_path()
                        .to_string()
                        .trim_start_matches('/')
                        .to_string(),
                )
                .or_default()
                .push((tick, list.value_length(i) as usize));
            }
        }
    }
    for v in rows.values_mut() {
        v.sort();
    }
    rows
}

fn particles(n: usize, len: usize, t: usize) -> Vec<ParticleView> {
    (0..n)
        .map(|i| ParticleView {
            walk: (0..len)
                .map(|j| [i as f64 + j as f64, t as f64, 2.0])
                .collect(),
            weight: (i + 1) as f64 / (n * (n + 1) / 2) as f64,
        })
        .collect()
}

/// One frame: 3 segments, 5 centers, a placed path, `steps` steps of 4 particles, one
/// detection of 2 segments.
fn one_frame(obs: &mut RerunObserver, steps: usize) {
    let img = GrayImage::from_fn(20, 10, |x, y| image::Luma([(x * 10 + y) as u8]));
    obs.frame(20, 10, Some(&img), None);
    obs.edges(&img);
    let segs: Vec<Segment> = (0..3)
        .map(|i| Segment::new([i as f64, 0.0], [i as f64, 5.0]))
        .collect();
    obs.segments(&segs);
    obs.centers(&[
        [1.0, 1.0, 1.0],
        [2.0, 2.0, 3.0],
        [3.0, 3.0, 2.0],
        [4.0, 4.0, 5.0],
        [5.0, 5.0, 1.0],
    ]);
    obs.placed_path("bottle", 0, 0, &[[1.0, 1.0, 2.0], [1.0, 8.0, 2.5]]);
    for t in 0..steps {
        let ps = particles(4, t + 1, t);
        obs.step(&StepView {
            model: "bottle",
            path: 0,
            start: 0,
            step: t,
            particles: &ps,
            n_eff: 3.0 - t as f64 * 0.5,
            candidates: 40,
            resampled: t == 1,
        });
    }
    obs.detections(&[Detection {
        model: "bottle".into(),
        score: 0.75,
        bbox: [0.0, 0.0, 2.0, 5.0],
        segments: segs[..2].to_vec(),
        skeleton: vec![[1.0, 1.0, 2.0], [1.0, 3.0, 2.0], [1.0, 5.0, 2.0]],
        evidence: Default::default(),
    }]);
}

fn record(frames: usize, steps: usize) -> (Vec<LogMsg>, usize) {
    let (rec, storage) = RecordingStreamBuilder::new("contour_grouping_test")
        .memory()
        .expect("memory stream");
    let mut obs = RerunObserver::new(rec);
    obs.set_stamp(1_700_000_000_000_000_000);
    for _ in 0..frames {
        one_frame(&mut obs, steps);
    }
    let logged = obs.steps_logged();
    assert_eq!(obs.frames_logged(), frames);
    obs.finish().expect("no logging error");
    (storage.take(), logged)
}

#[test]
fn one_strip_per_particle_per_step_on_consecutive_ticks() {
    let (msgs, logged) = record(2, 3);
    assert_eq!(logged, 6);
    let strips = rows_of(&msgs, &LineStrips2D::descriptor_strips());
    // Frame 0: steps at ticks 0, 1, 2, result at 3; frame 1: steps 4, 5, 6, result 7.
    let walked: Vec<(i64, usize)> = [0, 1, 2, 4, 5, 6].iter().map(|&t| (t, 4)).collect();
    assert_eq!(strips[paths::PARTICLES], walked);
    assert_eq!(strips[paths::CONTOUR], vec![(3, 2), (7, 2)]);
    assert_eq!(strips[paths::SKELETON], vec![(3, 1), (7, 1)]);
    assert_eq!(strips[paths::SEGMENTS], vec![(0, 3), (4, 3)]);
    assert_eq!(strips[paths::PLACED], vec![(0, 1), (4, 1)]);
}

#[test]
fn scalars_and_events_per_step() {
    let (msgs, _) = record(1, 3);
    let scalars = rows_of(&msgs, &Scalars::descriptor_scalars());
    for path in [paths::N_EFF, paths::CANDIDATES, paths::ITERATION] {
        assert_eq!(scalars[path], vec![(0, 1), (1, 1), (2, 1)], "{path}");
    }
    assert_eq!(scalars[paths::BEST_SCORE], vec![(3, 1)]);
    let texts = rows_of(&msgs, &TextLog::descriptor_text());
    assert_eq!(
        texts[paths::RESAMPLED],
        vec![(1, 1)],
        "resampled only at t = 1"
    );
    assert_eq!(texts[paths::SET], vec![(0, 1)], "one particle set");
}

#[test]
fn every_documented_path_is_logged() {
    let (msgs, _) = record(1, 2);
    let mut seen = std::collections::BTreeSet::new();
    for msg in &msgs {
        if let LogMsg::ArrowMsg(_, arrow) = msg {
            let chunk = Chunk::from_arrow_msg(arrow).unwrap();
            seen.insert(chunk.entity_path().to_string());
        }
    }
    for path in paths::ALL {
        assert!(
            seen.contains(&format!("/{path}")),
            "{path} missing from {seen:?}"
        );
    }
}

#[test]
fn stamp_is_a_timeline_only_once_set() {
    let (rec, storage) = RecordingStreamBuilder::new("contour_grouping_test")
        .memory()
        .unwrap();
    let mut obs = RerunObserver::new(rec);
    one_frame(&mut obs, 1);
    obs.set_stamp(42);
    one_frame(&mut obs, 1);
    obs.finish().unwrap();
    let mut stamps = Vec::new();
    for msg in storage.take() {
        if let LogMsg::ArrowMsg(_, arrow) = msg {
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            if chunk.entity_path().to_string() == format!("/{}", paths::IMAGE) {
                let has = chunk.timelines().get(&TimelineName::from(timelines::STAMP));
                let frames = chunk.timelines()[&TimelineName::from(timelines::FRAME)]
                    .times_raw()
                    .to_vec();
                stamps.push((frames, has.map(|s| s.times_raw().to_vec())));
            }
        }
    }
    stamps.sort();
    assert_eq!(stamps, vec![(vec![0], None), (vec![1], Some(vec![42]))]);
}

/// A frame with colour shows the colour image (three bytes a pixel), one without it the gray
/// input (one byte a pixel), one image per frame either way.
#[test]
fn the_frame_image_is_in_colour_when_the_frame_has_colour() {
    let (rec, storage) = RecordingStreamBuilder::new("contour_grouping_test")
        .memory()
        .unwrap();
    let mut obs = RerunObserver::new(rec);
    let gray = GrayImage::from_pixel(20, 10, image::Luma([90]));
    let colour = RgbImage::from_pixel(20, 10, image::Rgb([200, 30, 10]));
    obs.frame(20, 10, Some(&gray), Some(&colour));
    obs.frame(20, 10, Some(&gray), None);
    obs.finish().unwrap();
    use rerun::external::arrow::array::{ListArray, cast::AsArray};
    let mut sizes = Vec::new();
    for msg in storage.take() {
        let LogMsg::ArrowMsg(_, arrow) = msg else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
        if chunk.entity_path().to_string() != format!("/{}", paths::IMAGE) {
            continue;
        }
        let Some(rows) = chunk
            .components()
            .get_array(rerun::Image::descriptor_buffer().component)
        else {
            continue;
        };
        // Each row: a list of one blob, the blob a list of bytes.
        for i in 0..rows.len() {
            let blobs = rows.value(i);
            let blobs = blobs
                .as_any()
                .downcast_ref::<ListArray>()
                .expect("blob list");
            sizes.push(
                blobs
                    .value(0)
                    .as_primitive::<rerun::external::arrow::datatypes::UInt8Type>()
                    .len(),
            );
        }
    }
    assert_eq!(sizes, [600, 200], "one image per frame, RGB then gray");
}
