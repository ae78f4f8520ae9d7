//! Shape models from synthetic masks: the skeleton's end points, paths and radii against the
//! geometry the masks were drawn from.

use contour_grouping::model::{self, rasterize};
use contour_grouping::params::ModelParams;
use contour_grouping::skeleton::Skeleton;
use contour_grouping::synth::Shape;
use image::{GrayImage, Luma};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn rect_mask(w: u32, h: u32, x0: u32, y0: u32, x1: u32, y1: u32) -> GrayImage {
    GrayImage::from_fn(w, h, |x, y| {
        let inside = (x0..=x1).contains(&x) && (y0..=y1).contains(&y);
        Luma([if inside { 255 } else { 0 }])
    })
}

/// A star with `k` points: outer radius 0.5, inner radius `inner` (unit coordinates).
fn star(k: usize, inner: f64, phase: f64) -> Shape {
    let pts = (0..2 * k)
        .map(|i| {
            let a = phase + std::f64::consts::PI * i as f64 / k as f64;
            let r = if i % 2 == 0 { 0.5 } else { inner };
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    Shape::polygon("star", pts)
}

fn end_count(skel: &Skeleton) -> usize {
    skel.graph.ends().len()
}

/// Every end point of the skeleton lies within 1.5 px of the traced contour.
fn assert_ends_on_contour(skel: &Skeleton, what: &str) {
    for n in skel.graph.ends() {
        let p = skel.graph.nodes[n].pixels[0];
        let (x, y) = (p % skel.width, p / skel.width);
        let d = skel.ft.dist(x, y);
        assert!(
            d <= 1.5,
            "{what}: end point ({x},{y}) is {d:.2} px from the contour"
        );
    }
}

#[test]
fn rectangle_gives_one_path_along_the_long_axis() {
    // 151 x 51 pixels: the long axis is horizontal at y = 25.5 in model coordinates.
    let mask = rect_mask(220, 120, 30, 40, 180, 90);
    let p = ModelParams::default();
    let (m, skel) = model::build_with_skeleton(&mask, "rect", "test", &p).unwrap();
    assert_eq!(m.paths.len(), 1, "{:?}", m.notes);
    assert_eq!((m.width, m.height), (151.0, 51.0));
    let path = &m.paths[0].points;
    assert_eq!(path.len(), p.samples);
    let (a, b) = (path[0], path[path.len() - 1]);
    assert!(
        (a.x - b.x).abs() > 140.0,
        "path {a:?} -> {b:?} is not along the long side"
    );
    for q in path {
        assert!((q.y - 25.5).abs() < 1.5, "point {q:?} is off the axis");
    }
    // Away from the ends (one half-width), the radius is half the short side.
    for q in path.iter().filter(|q| q.x > 26.0 && q.x < 125.0) {
        assert!((q.r - 25.5).abs() < 1.0, "radius {q:?}");
    }
    assert_ends_on_contour(&skel, "rectangle");
    assert_eq!(m.outline.len(), 4, "{:?}", m.outline);
}

#[test]
fn disk_is_degenerate() {
    let disk = rasterize(&Shape::ellipse("disk", 0.4, 0.4), 150);
    let err = model::build_from_mask(&disk, "disk", "test", &ModelParams::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("degenerate"), "{err}");
}

#[test]
fn ellipse_gives_its_major_axis() {
    let e = rasterize(&Shape::ellipse("ellipse", 0.45, 0.2), 150);
    let (m, skel) = model::build_with_skeleton(&e, "e", "test", &ModelParams::default()).unwrap();
    assert_eq!(end_count(&skel), 2, "{:?}", m.notes);
    let path = &m.paths[0].points;
    let len = (path[0].x - path[path.len() - 1].x).abs();
    assert!(len > 0.9 * m.width, "{len} vs {}", m.width);
    assert_ends_on_contour(&skel, "ellipse");
}

#[test]
fn stars_have_one_end_point_per_protrusion() {
    let p = ModelParams::default();
    for k in 3..=8 {
        for (inner, phase) in [(0.22, 0.3), (0.25, 1.0)] {
            let mask = rasterize(&star(k, inner, phase), 150);
            let (m, skel) = model::build_with_skeleton(&mask, "star", "test", &p).unwrap();
            assert_eq!(
                end_count(&skel),
                k,
                "star k={k} inner={inner}: {:?}",
                m.notes
            );
            assert_ends_on_contour(&skel, &format!("star k={k}"));
            // The kept paths reach every end point.
            let mut ends: Vec<(i64, i64)> = m
                .paths
                .iter()
                .flat_map(|q| [q.points[0], q.points[q.points.len() - 1]])
                .map(|q| (q.x.round() as i64, q.y.round() as i64))
                .collect();
            ends.sort();
            ends.dedup();
            assert_eq!(ends.len(), k, "star k={k}: path ends {ends:?}");
        }
    }
}

/// Moves the boundary by up to one pixel: border pixels are removed and outside neighbours
/// added, each with probability `p`.
fn jitter(mask: &GrayImage, p: f64, rng: &mut ChaCha8Rng) -> GrayImage {
    let (w, h) = mask.dimensions();
    let on = |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && x < w as i64
            && y < h as i64
            && mask.get_pixel(x as u32, y as u32).0[0] > 0
    };
    GrayImage::from_fn(w, h, |x, y| {
        let (xi, yi) = (x as i64, y as i64);
        let me = on(xi, yi);
        let near = [(1, 0), (-1, 0), (0, 1), (0, -1)]
            .iter()
            .any(|(dx, dy)| on(xi + dx, yi + dy) != me);
        let flip = near && rng.random_bool(p);
        Luma([if me != flip { 255 } else { 0 }])
    })
}

#[test]
fn one_pixel_boundary_noise_keeps_the_end_point_count() {
    let p = ModelParams::default();
    let shapes = [
        (star(5, 0.22, 0.2), 5),
        (star(4, 0.25, 0.7), 4),
        (star(7, 0.25, 0.1), 7),
    ];
    for (shape, k) in shapes {
        let clean = rasterize(&shape, 150);
        for seed in 0..25 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let noisy = jitter(&clean, 0.35, &mut rng);
            let (m, skel) = model::build_with_skeleton(&noisy, "n", "test", &p).unwrap();
            assert_eq!(end_count(&skel), k, "seed {seed}, k={k}: {:?}", m.notes);
            assert_ends_on_contour(&skel, &format!("noisy star k={k} seed {seed}"));
        }
    }
    // A rectangle stays one path.
    let rect = rect_mask(220, 120, 30, 40, 180, 90);
    for seed in 0..25 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noisy = jitter(&rect, 0.35, &mut rng);
        let (m, skel) = model::build_with_skeleton(&noisy, "n", "test", &p).unwrap();
        assert_eq!(end_count(&skel), 2, "rectangle seed {seed}: {:?}", m.notes);
    }
}

#[test]
fn bad_masks_are_named_errors() {
    let p = ModelParams::default();
    let empty = GrayImage::new(30, 20);
    let err = model::build_from_mask(&empty, "e", "empty.png", &p)
        .unwrap_err()
        .to_string();
    assert!(err.contains("empty.png") && err.contains("empty"), "{err}");
    let full = GrayImage::from_pixel(30, 20, Luma([255]));
    let err = model::build_from_mask(&full, "f", "full.png", &p)
        .unwrap_err()
        .to_string();
    assert!(err.contains("no background"), "{err}");
    let mut frame = full.clone();
    for y in 5..15 {
        for x in 5..25 {
            frame.put_pixel(x, y, Luma([0]));
        }
    }
    let err = model::build_from_mask(&frame, "b", "frame.png", &p)
        .unwrap_err()
        .to_string();
    assert!(err.contains("all four image borders"), "{err}");
    let none = GrayImage::new(0, 0);
    assert!(model::build_from_mask(&none, "z", "zero.png", &p).is_err());
}

#[test]
fn builtins_build_with_paths_and_outlines() {
    let p = ModelParams::default();
    for name in Shape::BUILTIN {
        let m = model::build_builtin(name, &p).unwrap();
        assert!(!m.paths.is_empty(), "{name}");
        assert!(m.outline.len() >= 8, "{name}: outline {}", m.outline.len());
        let h = p.builtin_height as f64;
        assert!(
            m.height > 0.5 * h && m.height < 1.2 * h,
            "{name}: {}",
            m.height
        );
        for path in &m.paths {
            assert_eq!(path.points.len(), p.samples);
            assert!(path.points.iter().all(|q| q.r >= 0.5 && q.r < m.width));
        }
    }
    let err = model::build_builtin("teapot", &p).unwrap_err().to_string();
    assert!(err.contains("teapot") && err.contains("bottle"), "{err}");
}
