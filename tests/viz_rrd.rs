//! The Rerun observer writes a real .rrd file that the Python rerun-sdk 0.36.3 reads back
//! with the documented entity paths and timelines, and that `rerun rrd verify` accepts.
#![cfg(feature = "viz")]

mod common;
mod viz_common;

use contour_grouping::Detection;
use contour_grouping::grouping::{Observer, ParticleView, StepView};
use contour_grouping::segments::Segment;
use contour_grouping::viz::{RerunObserver, paths};
use viz_common::{Summary, rrd_verify, summarise};

const PARTICLES: usize = 7;
const STEPS: usize = 5;
const STAMP0: i64 = 1_700_000_000_123_456_789;

fn walk(i: usize, t: usize) -> ParticleView {
    ParticleView {
        walk: (0..=t)
            .map(|j| [10.0 + i as f64, 10.0 + 3.0 * j as f64, 4.0])
            .collect(),
        weight: 1.0 / PARTICLES as f64,
    }
}

fn detection(f: usize) -> Detection {
    Detection {
        model: "mug".into(),
        score: 0.5 + f as f64 / 10.0,
        bbox: [5.0, 5.0, 30.0, 40.0],
        segments: vec![
            Segment::new([5.0, 5.0 + f as f64], [5.0, 40.0]),
            Segment::new([5.0, 40.0], [30.0, 40.0]),
            Segment::new([30.0, 40.0], [30.0, 5.0]),
        ],
        skeleton: vec![[17.0, 10.0, 12.0], [17.0, 25.0, 12.0], [17.0, 35.0, 12.0]],
        evidence: Default::default(),
    }
}

/// Two frames of `STEPS` steps of `PARTICLES` particles, saved to `rrd`.
fn write(rrd: &std::path::Path) -> usize {
    let rec = rerun::RecordingStreamBuilder::new("contour_grouping")
        .save(rrd)
        .expect("file sink");
    let mut obs = RerunObserver::new(rec);
    for f in 0..2 {
        obs.set_stamp(STAMP0 + f as i64 * 33_000_000);
        let img = image::GrayImage::from_pixel(48, 48, image::Luma([90]));
        obs.frame(48, 48, Some(&img), None);
        obs.edges(&img);
        obs.segments(&detection(f).segments);
        obs.centers(&[[17.0, 20.0, 12.0], [17.0, 30.0, 11.0]]);
        obs.placed_path("mug", 0, 0, &[[17.0, 8.0, 10.0], [17.0, 38.0, 10.0]]);
        for t in 0..STEPS {
            let ps: Vec<ParticleView> = (0..PARTICLES).map(|i| walk(i, t)).collect();
            obs.step(&StepView {
                model: "mug",
                path: 0,
                start: 0,
                step: t,
                particles: &ps,
                n_eff: PARTICLES as f64 - t as f64,
                candidates: 3 * PARTICLES,
                resampled: t == 2,
            });
        }
        obs.detections(&[detection(f)]);
    }
    let steps = obs.steps_logged();
    obs.finish().expect("flushed without error");
    steps
}

#[test]
fn python_reads_back_what_was_logged() {
    let Some(py) = common::python("python_reads_back_what_was_logged") else {
        return;
    };
    let dir = common::tempdir();
    let rrd = dir.path().join("walk.rrd");
    let steps = write(&rrd);
    assert_eq!(steps, 2 * STEPS);
    rrd_verify(&py, &rrd);
    let s: Summary = summarise(&py, &rrd, &[paths::CONTOUR, paths::N_EFF, paths::RESAMPLED]);
    assert_eq!(s.recordings, 1);
    assert_eq!(s.application_id.as_deref(), Some("contour_grouping"));
    for path in paths::ALL {
        assert!(s.has(path), "{path} not in the recording");
    }
    let strips = s.cells(paths::PARTICLES, "LineStrips2D:strips");
    assert_eq!(strips.len(), 2 * STEPS, "one particle row per step");
    assert!(strips.iter().all(|c| c.instances == PARTICLES));
    let ticks: Vec<i64> = strips.iter().map(|c| c.step).collect();
    assert_eq!(ticks, vec![0, 1, 2, 3, 4, 6, 7, 8, 9, 10]);
    let frames: Vec<i64> = strips.iter().map(|c| c.frame).collect();
    assert_eq!(frames, [vec![0; STEPS], vec![1; STEPS]].concat());
    let stamps: Vec<Option<i64>> = s
        .cells(paths::IMAGE, "Image:buffer")
        .iter()
        .map(|c| c.stamp)
        .collect();
    assert_eq!(stamps, vec![Some(STAMP0), Some(STAMP0 + 33_000_000)]);
    assert_eq!(s.cells(paths::RESAMPLED, "TextLog:text").len(), 2);
    let n_eff: Vec<Vec<f64>> = s.values(paths::N_EFF, "Scalars:scalars");
    assert_eq!(n_eff[..STEPS], [7.0, 6.0, 5.0, 4.0, 3.0].map(|v| vec![v]));
    let contours = s.strips(paths::CONTOUR);
    assert_eq!(contours.len(), 2);
    for (f, got) in contours.iter().enumerate() {
        viz_common::assert_same_contour(got, &[detection(f)]);
    }
}
