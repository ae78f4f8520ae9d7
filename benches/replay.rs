//! Benchmarks of the replay's own work, with a pipeline without models (so no filter runs):
//! reading a 640x480 mono8 bag, decoding every image, encoding the results and recording
//! everything, with 1 and 2 jobs; and the bare read of the same bag. Frames/s = 20 / time.

use std::sync::atomic::AtomicBool;

use contour_grouping::replay::bagmaker::{BagSpec, make_bag};
use contour_grouping::replay::rosbag2::bag_files;
use contour_grouping::replay::{BagReader, Layout, ReplayOptions, replay};
use contour_grouping::synth::{Placement, SceneSpec};
use contour_grouping::{Params, Pipeline};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_replay(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.mcap");
    let spec = BagSpec {
        scene: SceneSpec {
            width: 640,
            height: 480,
            objects: vec![Placement::upright("bottle", [200.0, 240.0], 300.0)],
            ..SceneSpec::default()
        },
        frames: 20,
        period: 5,
        ..BagSpec::default()
    };
    make_bag(&spec, &input, Layout::File).unwrap();
    let pipeline = Pipeline::new(Params::default(), Vec::new()).unwrap();
    let mut g = c.benchmark_group("replay_640x480_20_frames");
    g.sample_size(10);
    g.bench_function("read", |b| {
        b.iter(|| BagReader::new(bag_files(&input).unwrap()).unwrap().count())
    });
    for jobs in [1, 2] {
        g.bench_function(format!("replay_no_models_jobs_{jobs}"), |b| {
            b.iter(|| {
                let options = ReplayOptions {
                    jobs,
                    ..ReplayOptions::new(&input, dir.path().join("out.mcap"))
                };
                replay(&options, &pipeline, &AtomicBool::new(false), &|_| {}).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_replay);
criterion_main!(benches);
