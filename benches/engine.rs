//! Benchmarks of the engine: center-point generation against the number of segments (50 to
//! 2000, printing how many centers each size yields), and the whole pipeline on synthetic
//! scenes from a clean one to one with about 2000 segments of clutter (printing segments,
//! center points and filter steps of each).

use std::hint::black_box;

use contour_grouping::centers::{self, CenterIndex, RadiusRange};
use contour_grouping::grouping::{FrameInput, NoObserver, Pipeline};
use contour_grouping::model;
use contour_grouping::params::Params;
use contour_grouping::segments::Segment;
use contour_grouping::synth::{Placement, SceneSpec, render};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` random segments (length 8-60 px) in a 640x480 frame.
fn random_segments(n: usize) -> Vec<Segment> {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    (0..n)
        .map(|_| {
            let a = [rng.random_range(0.0..640.0), rng.random_range(0.0..480.0)];
            let t: f64 = rng.random_range(0.0..std::f64::consts::PI);
            let l: f64 = rng.random_range(8.0..60.0);
            Segment::new(a, [a[0] + l * t.cos(), a[1] + l * t.sin()])
        })
        .collect()
}

fn bench_centers(c: &mut Criterion) {
    let p = Params::default();
    let range = RadiusRange {
        min: 3.0,
        max: 60.0,
    };
    let mut g = c.benchmark_group("centers");
    for n in [50usize, 200, 500, 1000, 2000] {
        let segs = random_segments(n);
        let count = centers::generate(&segs, &p.centers, range).len();
        eprintln!("centers: {n} segments -> {count} center points");
        g.bench_with_input(BenchmarkId::new("generate", n), &segs, |b, segs| {
            b.iter(|| centers::generate(black_box(segs), &p.centers, range))
        });
        let cps = centers::generate(&segs, &p.centers, range);
        g.bench_with_input(BenchmarkId::new("index", n), &cps, |b, cps| {
            b.iter(|| CenterIndex::new(black_box(cps), 640, 480, p.centers.index_cell))
        });
    }
    g.finish();
}

fn bench_pipeline(c: &mut Criterion) {
    let params = Params::default();
    let mut g = c.benchmark_group("pipeline");
    g.sample_size(10);
    for (shape, clutter) in [
        ("bottle", 25usize),
        ("swan", 80),
        ("bottle", 200),
        ("bottle", 600),
        ("bottle", 2000),
    ] {
        let spec = SceneSpec {
            width: 640,
            height: 480,
            objects: vec![Placement::upright(shape, [320.0, 240.0], 240.0)],
            clutter_lines: clutter,
            seed: 4,
            ..SceneSpec::default()
        };
        let scene = render(&spec).expect("scene");
        let m = model::build_builtin(shape, &params.model).expect("model");
        let pipeline = Pipeline::new(params.clone(), vec![m]).expect("pipeline");
        let r = pipeline
            .run(FrameInput::Image(&scene.image), &mut NoObserver)
            .expect("run");
        eprintln!(
            "pipeline {shape}, {clutter} clutter lines: {} segments, {} centers, {} filter steps",
            r.stats.segments, r.stats.centers, r.stats.filter_steps
        );
        g.bench_function(BenchmarkId::new("run", format!("{shape}_{clutter}")), |b| {
            b.iter(|| pipeline.run(FrameInput::Image(black_box(&scene.image)), &mut NoObserver))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_centers, bench_pipeline);
criterion_main!(benches);
