//! The bundled recordings in `bags/` are what `bags/README.md` says (topics, types, frame
//! counts, header stamps) and replay cleanly; and `contour_grouping demo` replays the default
//! one and says how to look at the result.

mod common;
mod replay_util;

use std::path::Path;
use std::sync::atomic::AtomicBool;

use contour_grouping::replay::reader::survey;
use contour_grouping::replay::rosbag2::bag_files;
use contour_grouping::replay::{Layout, ReplayOptions};
use contour_grouping::{Params, Pipeline};
use replay_util::{expected, valid_mcap};

fn bags() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/bags"))
}

#[test]
fn bundled_bags_hold_what_the_readme_says_and_replay_cleanly() {
    let cases = [
        (
            "bottle_clutter.mcap",
            "/camera/image_raw",
            "sensor_msgs/msg/Image",
            40,
        ),
        (
            "mug_compressed",
            "/camera/image_raw/compressed",
            "sensor_msgs/msg/CompressedImage",
            30,
        ),
        (
            "swan_rgb8.mcap",
            "/camera/image_raw",
            "sensor_msgs/msg/Image",
            20,
        ),
    ];
    let no_models = Pipeline::new(Params::default(), Vec::new()).unwrap();
    for (name, topic, type_name, frames) in cases {
        let bag = bags().join(name);
        let topics = survey(&bag_files(&bag).unwrap()).unwrap();
        let names: Vec<(&str, &str)> = topics
            .iter()
            .map(|t| (t.topic.as_str(), t.type_name.as_str()))
            .collect();
        assert!(names.contains(&(topic, type_name)), "{name}: {names:?}");
        assert!(names.contains(&("/synth/truth", "geometry_msgs/msg/PoseStamped")));
        let images = expected(&bag, &[], &no_models);
        assert_eq!(images.len(), frames, "{name}");
        for (i, im) in images.iter().enumerate() {
            let stamp = 1_700_000_000_000_000_000 + i as u64 * 100_000_000;
            assert_eq!(im.header.stamp.as_nanos() as u64, stamp, "{name} frame {i}");
            assert_eq!(im.log_time, stamp + 2_000_000);
        }
        let dir = common::tempdir();
        let options = ReplayOptions {
            layout: Layout::Rosbag2Dir,
            topics: vec![topic.to_string()],
            jobs: 2,
            ..ReplayOptions::new(&bag, dir.path().join("out"))
        };
        let s = contour_grouping::replay::replay(
            &options,
            &no_models,
            &AtomicBool::new(false),
            &|_| {},
        )
        .unwrap();
        assert!(s.problems.is_empty(), "{name}: {:?}", s.problems);
        assert!(!s.skipped.contains_key("undecodable CDR"), "{name}: {s:?}");
        assert!(!s.skipped.contains_key("unusable image"), "{name}: {s:?}");
        let counts = valid_mcap(&replay_util::mcap_of(&dir.path().join("out")));
        assert_eq!(counts[topic], frames as u64, "{name}");
        assert_eq!(counts["/synth/truth"], frames as u64, "{name}");
    }
}

#[test]
fn every_nth_image_is_processed_and_all_are_copied() {
    let dir = common::tempdir();
    let no_models = Pipeline::new(Params::default(), Vec::new()).unwrap();
    let options = ReplayOptions {
        every: 4,
        ..ReplayOptions::new(
            bags().join("bottle_clutter.mcap"),
            dir.path().join("o.mcap"),
        )
    };
    let s =
        contour_grouping::replay::replay(&options, &no_models, &AtomicBool::new(false), &|_| {})
            .unwrap();
    let engine_failed: u64 = s.skipped.values().sum();
    assert_eq!(s.frames + engine_failed, 10, "{s:?}");
    let counts = valid_mcap(&dir.path().join("o.mcap"));
    assert_eq!(counts["/camera/image_raw"], 40);
    assert_eq!(
        counts
            .get("/contour_grouping/contours")
            .copied()
            .unwrap_or(0),
        s.frames
    );
}

#[test]
fn demo_replays_the_default_bag_and_says_how_to_look_at_it() {
    let dir = common::tempdir();
    let out = std::process::Command::new(common::binary())
        .args(["demo", "--jobs", "2", "--out"])
        .arg(dir.path())
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap();
    let stdout = replay_util::ok(&out);
    let result = dir.path().join("bottle_clutter_results.mcap");
    assert!(stdout.contains(&result.display().to_string()), "{stdout}");
    for viewer in ["Foxglove", "ros2 bag play", "rerun"] {
        assert!(stdout.contains(viewer), "{viewer}: {stdout}");
    }
    let counts = valid_mcap(&result);
    assert_eq!(counts["/camera/image_raw"], 40);
}

/// Results and copies of one output, in file order: (topic, log time, payload), with the
/// timing field of `ContourArray` cleared (it is wall time, not a result).
fn records(path: &Path) -> Vec<(String, u64, Vec<u8>)> {
    use contour_grouping::interfaces::{ContourArray, from_cdr, to_cdr};
    use contour_grouping::replay::{BagReader, Event};
    BagReader::new(vec![path.to_path_buf()])
        .unwrap()
        .map(|e| match e.unwrap() {
            Event::Message(m) => {
                let data = if m.channel.topic.ends_with("/contours") {
                    let mut c: ContourArray = from_cdr(&m.data).unwrap();
                    c.processing_ms = 0.0;
                    to_cdr(&c).unwrap()
                } else {
                    m.data.clone()
                };
                (m.channel.topic.clone(), m.log_time, data)
            }
            Event::Problem(p) => panic!("{p}"),
        })
        .collect()
}

#[test]
fn parallel_jobs_record_the_same_messages_in_the_same_order() {
    let dir = common::tempdir();
    let spec = replay_util::spec(6, contour_grouping::replay::bagmaker::FrameFormat::Mono8);
    let input = replay_util::bag(&dir.path().join("in.mcap"), &spec, Layout::File);
    let pipeline = replay_util::pipeline();
    let mut outputs = Vec::new();
    for jobs in [1, 3] {
        let output = dir.path().join(format!("out{jobs}.mcap"));
        let options = ReplayOptions {
            jobs,
            ..ReplayOptions::new(&input, &output)
        };
        contour_grouping::replay::replay(&options, &pipeline, &AtomicBool::new(false), &|_| {})
            .unwrap();
        outputs.push(records(&output));
    }
    assert_eq!(outputs[0].len(), outputs[1].len());
    assert!(outputs[0] == outputs[1], "jobs 1 and 3 differ");
    let times: Vec<u64> = outputs[0].iter().map(|r| r.1).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "log times in order");
}
