//! Benchmarks of the engine: center-point generation against the number of segments (50 to
//! 2000, printing how many centers each size yields); the filter's inner pieces, each under
//! its own name (contour smoothness of eq. 13, the weights' normalisation, `N_eff` and
//! systematic resampling, the verification's support queries); and the whole pipeline on
//! synthetic scenes from a clean one to one with about 2000 segments of clutter (printing
//! segments, center points and filter steps of each).

use std::hint::black_box;

use contour_grouping::centers::{self, CenterIndex, RadiusRange};
use contour_grouping::filter::resample;
use contour_grouping::grouping::support::SegmentGrid;
use contour_grouping::grouping::{FrameInput, NoObserver, Pipeline};
use contour_grouping::model;
use contour_grouping::params::Params;
use contour_grouping::segments::Segment;
use contour_grouping::synth::{Placement, SceneSpec, render};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The radii the center-point benchmarks allow (pixels).
const RANGE: RadiusRange = RadiusRange {
    min: 3.0,
    max: 60.0,
};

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
    let mut g = c.benchmark_group("centers");
    for n in [50usize, 200, 500, 1000, 2000] {
        let segs = random_segments(n);
        let count = centers::generate(&segs, &p.centers, RANGE).len();
        eprintln!("centers: {n} segments -> {count} center points");
        g.bench_with_input(BenchmarkId::new("generate", n), &segs, |b, segs| {
            b.iter(|| centers::generate(black_box(segs), &p.centers, RANGE))
        });
        let cps = centers::generate(&segs, &p.centers, RANGE);
        g.bench_with_input(BenchmarkId::new("index", n), &cps, |b, cps| {
            b.iter(|| CenterIndex::new(black_box(cps), 640, 480, p.centers.index_cell))
        });
    }
    g.finish();
}

/// Eq. (13) between every center point and its 16 successors in generation order (pairs
/// of mostly nearby segments, as a walk's candidates are), on 500 random segments.
fn bench_smoothness(c: &mut Criterion) {
    let p = Params::default();
    let segs = random_segments(500);
    let cps = centers::generate(&segs, &p.centers, RANGE);
    let pairs = cps.len() * 16;
    eprintln!("smoothness: {} center points, {pairs} pairs", cps.len());
    c.bench_function("smoothness/eq13_pairs", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for (i, c1) in cps.iter().enumerate() {
                for c2 in cps.iter().cycle().skip(i + 1).take(16) {
                    sum += contour_grouping::smoothness::smoothness(&segs, c1, c2, &p.smoothness);
                }
            }
            black_box(sum)
        })
    });
}

/// One filter step's bookkeeping for the paper's 100 particles: log weights normalised,
/// `N_eff` (eq. 10), systematic resampling.
fn bench_resample(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let log_w: Vec<f64> = (0..100).map(|_| rng.random_range(-40.0..0.0)).collect();
    c.bench_function("filter/normalise_neff_resample_100", |b| {
        b.iter(|| {
            let mut lw = log_w.clone();
            let w = resample::normalise(black_box(&mut lw));
            let n = resample::n_eff(&w);
            black_box((n, resample::systematic(&w, 100, &mut rng)))
        })
    });
}

/// The verification's unit of work: the support of outline points by the segments near them
/// (`SegmentGrid::point_support`), 1000 queries among 1000 random segments, at a tolerance
/// of 3 px and the default orientation tolerance.
fn bench_support(c: &mut Criterion) {
    let p = Params::default();
    let sin_tol = p.detection.orientation_tolerance_deg.to_radians().sin();
    let segs = random_segments(1000);
    let grid = SegmentGrid::new(&segs, 640, 480, p.centers.index_cell);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let queries: Vec<([f64; 2], [f64; 2])> = (0..1000)
        .map(|_| {
            let t: f64 = rng.random_range(0.0..std::f64::consts::PI);
            (
                [rng.random_range(0.0..640.0), rng.random_range(0.0..480.0)],
                [t.cos(), t.sin()],
            )
        })
        .collect();
    c.bench_function("support/point_support_1000", |b| {
        b.iter(|| {
            let sum: f64 = queries
                .iter()
                .map(|&(q, t)| grid.point_support(q, t, 3.0, sin_tol))
                .sum();
            black_box(sum)
        })
    });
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

criterion_group!(
    benches,
    bench_centers,
    bench_smoothness,
    bench_resample,
    bench_support,
    bench_pipeline
);
criterion_main!(benches);
