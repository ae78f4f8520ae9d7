//! Shape-model building (skeleton, DCE pruning, paths) for shapes about 300 px tall.

use contour_grouping::model;
use contour_grouping::params::ModelParams;
use contour_grouping::synth::Shape;
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_model(c: &mut Criterion) {
    let p = ModelParams::default();
    let mut group = c.benchmark_group("model_build");
    for name in Shape::BUILTIN {
        let mask = model::builtin_mask(name, &p).expect("builtin");
        group.bench_function(name, |b| {
            b.iter(|| model::build_from_mask(&mask, name, "bench", &p).expect("model"))
        });
    }
    // A 300 x 300 star with five points.
    let pts = (0..10)
        .map(|i| {
            let a = std::f64::consts::PI * i as f64 / 5.0;
            let r = if i % 2 == 0 { 0.5 } else { 0.22 };
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let star = model::rasterize(&Shape::polygon("star", pts), 300);
    group.bench_function("star_300", |b| {
        b.iter(|| model::build_from_mask(&star, "star", "bench", &p).expect("model"))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench_model
}
criterion_main!(benches);
