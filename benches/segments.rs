//! Benchmarks of the front end (Sect. 1) at camera resolution, 640x480: Canny edges of a
//! photograph (gray, or colour channel by channel), line segments of those edges, both
//! together, and segments of a Berkeley edge map (an ETHZ `*_edges.tif` scaled to 640x480 when
//! the dataset is there, else the synthetic scene's gradient as a strength map); and a
//! 1280x960 frame and edge map shrunk to 640x480 (`edges.max_side`).

use std::hint::black_box;
use std::path::PathBuf;

use contour_grouping::edges;
use contour_grouping::grouping::downscale;
use contour_grouping::params::Params;
use contour_grouping::segments;
use contour_grouping::synth::{Placement, SceneSpec, render};
use criterion::{Criterion, criterion_group, criterion_main};
use image::{GrayImage, Luma};

/// A 640x480 synthetic frame: two objects in clutter.
fn scene() -> GrayImage {
    let place = |shape: &str, x: f64, y: f64, h: f64| Placement {
        shape: shape.into(),
        center: [x, y],
        height: h,
        rotation: 0.1,
    };
    let spec = SceneSpec {
        width: 640,
        height: 480,
        objects: vec![
            place("bottle", 200.0, 240.0, 300.0),
            place("mug", 460.0, 260.0, 200.0),
        ],
        clutter_lines: 60,
        clutter_shapes: 10,
        ..SceneSpec::default()
    };
    render(&spec).expect("scene").image
}

/// An ETHZ Berkeley edge map resized to 640x480, if the dataset is at `$CG_ETHZ` or
/// `../shared/ethz`.
fn ethz_edge_map() -> Option<(String, GrayImage)> {
    let dir = std::env::var_os("CG_ETHZ")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/ethz"));
    let path = dir.join("Mugs").join("cat_edges.tif");
    let raw = edges::load_gray(&path).ok()?;
    let img = image::imageops::resize(&raw, 640, 480, image::imageops::FilterType::Triangle);
    Some((path.display().to_string(), img))
}

fn bench_front_end(c: &mut Criterion) {
    let p = Params::default();
    let img = scene();
    let canny = edges::from_image(&img, &p.edges).expect("edges");
    let segs = segments::fit(&canny, &p.segments);
    eprintln!(
        "synthetic 640x480: {} edge pixels, {} segments",
        canny.edge_pixels(),
        segs.len()
    );
    let (label, map) = ethz_edge_map().unwrap_or_else(|| {
        let strength = GrayImage::from_fn(640, 480, |x, y| {
            let v = if canny.is_edge(x, y) {
                canny.strength_at(x, y)
            } else {
                0.0
            };
            Luma([(v * 4.0 * 255.0).min(255.0) as u8])
        });
        ("synthetic strength map".into(), strength)
    });
    let berkeley = edges::from_edge_map(&map, &p.edges).expect("edge map");
    eprintln!(
        "{label} at 640x480: {} edge pixels, {} segments",
        berkeley.edge_pixels(),
        segments::fit(&berkeley, &p.segments).len()
    );

    let mut g = c.benchmark_group("front_end_640x480");
    g.bench_function("canny", |b| {
        b.iter(|| edges::from_image(black_box(&img), &p.edges))
    });
    // The photographs' preset (`config/photos.yaml`): a 9x9 median filter first.
    let median = contour_grouping::params::EdgeParams {
        median_radius: 4,
        ..p.edges.clone()
    };
    g.bench_function("canny_median4", |b| {
        b.iter(|| edges::from_image(black_box(&img), &median))
    });
    // Canny on the channels (`edges.colour`), alone and with the preset's median: the
    // synthetic frame as RGB (the cost does not depend on the colours).
    let rgb = image::DynamicImage::ImageLuma8(img.clone()).to_rgb8();
    let colour = contour_grouping::params::EdgeParams {
        colour: true,
        ..p.edges.clone()
    };
    g.bench_function("canny_colour", |b| {
        b.iter(|| edges::from_colour_image(black_box(&rgb), &colour))
    });
    let colour_median = contour_grouping::params::EdgeParams {
        median_radius: 4,
        ..colour.clone()
    };
    g.bench_function("canny_colour_median4", |b| {
        b.iter(|| edges::from_colour_image(black_box(&rgb), &colour_median))
    });
    g.bench_function("segments_of_canny", |b| {
        b.iter(|| segments::fit(black_box(&canny), &p.segments))
    });
    g.bench_function("image_to_segments", |b| {
        b.iter(|| {
            let e = edges::from_image(black_box(&img), &p.edges).expect("edges");
            segments::fit(&e, &p.segments)
        })
    });
    g.bench_function("edge_map_to_segments", |b| {
        b.iter(|| {
            let e = edges::from_edge_map(black_box(&map), &p.edges).expect("edge map");
            segments::fit(&e, &p.segments)
        })
    });
    g.finish();

    // A camera's larger frame shrunk to the front end's 640x480 (`edges.max_side` 640): the
    // photograph's box filter and the edge map's maximum.
    let big = image::imageops::resize(&img, 1280, 960, image::imageops::FilterType::Triangle);
    let big_map = image::imageops::resize(&map, 1280, 960, image::imageops::FilterType::Nearest);
    let mut g = c.benchmark_group("shrink_1280x960_to_640x480");
    g.bench_function("photograph", |b| {
        b.iter(|| downscale::photograph(black_box(&big), (640, 480)))
    });
    g.bench_function("edge_map", |b| {
        b.iter(|| downscale::edge_map(black_box(&big_map), (640, 480)))
    });
    g.finish();
}

criterion_group!(benches, bench_front_end);
criterion_main!(benches);
