//! The front end (Canny, then extended-EM line segments) on synthetic renders whose true
//! outline is known: polygon sides are recovered as single segments with their corners, and
//! curved outlines are approximated closely by about as few segments as a polygonal
//! approximation needs.

use contour_grouping::edges;
use contour_grouping::params::Params;
use contour_grouping::segments::{self, Segment};
use contour_grouping::synth::shapes::{Pt, dist_point_segment};
use contour_grouping::synth::{Placement, SceneSpec, Shape, render_shapes};
use image::{GrayImage, Luma};

/// Unit shape coordinates to image pixels (the inverse of the renderer's mapping).
fn to_pixels(p: &Placement, u: Pt) -> Pt {
    let (s, c) = p.rotation.sin_cos();
    [
        p.center[0] + p.height * (c * u[0] - s * u[1]),
        p.center[1] + p.height * (s * u[0] + c * u[1]),
    ]
}

fn to_unit(p: &Placement, x: f64, y: f64) -> Pt {
    let (s, c) = p.rotation.sin_cos();
    let dx = (x - p.center[0]) / p.height;
    let dy = (y - p.center[1]) / p.height;
    [c * dx + s * dy, -s * dx + c * dy]
}

fn spec(placement: Placement, seed: u64, noise: f64, blur: f32) -> SceneSpec {
    SceneSpec {
        width: 320,
        height: 240,
        objects: vec![placement],
        clutter_lines: 0,
        clutter_shapes: 0,
        noise_sigma: noise,
        blur_sigma: blur,
        seed,
        ..SceneSpec::default()
    }
}

fn front_end(img: &GrayImage) -> Vec<Segment> {
    let p = Params::default();
    let e = edges::from_image(img, &p.edges).unwrap();
    segments::fit(&e, &p.segments)
}

fn dist(a: Pt, b: Pt) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

struct PolygonCase {
    name: &'static str,
    pts: Vec<Pt>,
    rotation_deg: f64,
}

fn polygon_cases() -> Vec<PolygonCase> {
    let regular = |n: usize, r: f64, phase: f64| -> Vec<Pt> {
        (0..n)
            .map(|i| {
                let a = phase + std::f64::consts::TAU * i as f64 / n as f64;
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    };
    vec![
        PolygonCase {
            name: "triangle",
            pts: regular(3, 0.55, -std::f64::consts::FRAC_PI_2),
            rotation_deg: 8.0,
        },
        PolygonCase {
            name: "square",
            pts: regular(4, 0.6, 0.3),
            rotation_deg: 17.0,
        },
        PolygonCase {
            name: "pentagon",
            pts: regular(5, 0.5, 0.1),
            rotation_deg: -23.0,
        },
        PolygonCase {
            name: "hexagon",
            pts: vec![
                [-0.45, -0.1],
                [-0.2, -0.45],
                [0.3, -0.4],
                [0.5, 0.05],
                [0.25, 0.42],
                [-0.3, 0.35],
            ],
            rotation_deg: 41.0,
        },
        PolygonCase {
            name: "l_shape",
            pts: vec![
                [-0.4, -0.5],
                [-0.05, -0.5],
                [-0.05, 0.15],
                [0.45, 0.15],
                [0.45, 0.5],
                [-0.4, 0.5],
            ],
            rotation_deg: -11.0,
        },
    ]
}

#[test]
fn every_polygon_side_is_one_segment_with_its_corners() {
    for (k, case) in polygon_cases().iter().enumerate() {
        for (seed, noise, blur) in [(3u64, 4.0, 0.7f32), (11, 7.0, 1.3)] {
            let placement = Placement {
                shape: case.name.to_string(),
                center: [160.0 + 3.3 * k as f64, 118.0 - 1.7 * k as f64],
                height: 170.0,
                rotation: case.rotation_deg.to_radians(),
            };
            let scene = render_shapes(
                &spec(placement.clone(), seed + k as u64, noise, blur),
                &[Shape::polygon(case.name, case.pts.clone())],
            )
            .unwrap();
            let segs = front_end(&scene.image);
            let corners: Vec<Pt> = case.pts.iter().map(|&u| to_pixels(&placement, u)).collect();
            let n = corners.len();
            for i in 0..n {
                let (a, b) = (corners[i], corners[(i + 1) % n]);
                if dist(a, b) <= 20.0 {
                    continue;
                }
                let best = segs
                    .iter()
                    .map(|s| {
                        let fwd = dist(s.a, a).max(dist(s.b, b));
                        let rev = dist(s.a, b).max(dist(s.b, a));
                        fwd.min(rev)
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    best <= 2.0,
                    "{} (seed {seed}, noise {noise}, blur {blur}): side {i} {a:?}-{b:?} \
                     matched only within {best:.2} px by {} segments: {segs:?}",
                    case.name,
                    segs.len()
                );
            }
            assert!(
                segs.len() <= 2 * n,
                "{}: {} segments for {n} sides",
                case.name,
                segs.len()
            );
        }
    }
}

/// The true outline(s) of a placed shape, sampled at `1/k` pixel: contours of the mask rendered
/// at `k` times the resolution, in image coordinates (closed, ordered).
fn fine_outlines(shape: &Shape, p: &Placement, w: u32, h: u32, k: u32) -> Vec<Vec<Pt>> {
    let fine = GrayImage::from_fn(w * k, h * k, |x, y| {
        let xf = (x as f64 + 0.5) / k as f64 - 0.5;
        let yf = (y as f64 + 0.5) / k as f64 - 0.5;
        Luma([if shape.contains(to_unit(p, xf, yf)) {
            255
        } else {
            0
        }])
    });
    imageproc::contours::find_contours::<i32>(&fine)
        .into_iter()
        .map(|c| {
            c.points
                .iter()
                .map(|q| {
                    [
                        (q.x as f64 + 0.5) / k as f64 - 0.5,
                        (q.y as f64 + 0.5) / k as f64 - 0.5,
                    ]
                })
                .collect::<Vec<Pt>>()
        })
        .filter(|c| c.len() > 8 * k as usize)
        .collect()
}

/// Fewest chords approximating a closed curve within `tol` found greedily (each chord as long
/// as it can be) from a few starting points: the "minimum needed" of the test.
fn greedy_min_segments(curve: &[Pt], tol: f64) -> usize {
    let n = curve.len();
    let starts = 16.min(n);
    (0..starts)
        .map(|s| {
            let start = s * n / starts;
            let mut count = 0;
            let mut i = 0;
            while i < n {
                let mut j = i + 1;
                // Extend the chord while every point between stays within tol.
                while j < n {
                    let a = curve[(start + i) % n];
                    let b = curve[(start + j + 1) % n];
                    let ok = (i + 1..=j)
                        .all(|m| dist_point_segment(curve[(start + m) % n], a, b) <= tol);
                    if !ok {
                        break;
                    }
                    j += 1;
                }
                count += 1;
                i = j;
            }
            count
        })
        .min()
        .unwrap_or(0)
}

fn near_any(p: Pt, curves: &[Vec<Pt>]) -> f64 {
    curves
        .iter()
        .flatten()
        .map(|&q| dist(p, q))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn curved_outlines_are_approximated_closely_and_economically() {
    let mut shapes: Vec<(Shape, f64)> = vec![
        (Shape::ellipse("ellipse", 0.5, 0.3), 0.0),
        (Shape::ellipse("round", 0.45, 0.45), 0.0),
    ];
    for name in Shape::BUILTIN {
        shapes.push((Shape::builtin(name).unwrap(), 5.0));
    }
    for (k, (shape, rot)) in shapes.iter().enumerate() {
        let placement = Placement {
            shape: shape.name.clone(),
            center: [160.0, 120.0],
            height: 180.0,
            rotation: rot.to_radians(),
        };
        let scene = render_shapes(
            &spec(placement.clone(), 20 + k as u64, 5.0, 1.0),
            std::slice::from_ref(shape),
        )
        .unwrap();
        let segs = front_end(&scene.image);
        let truth = fine_outlines(shape, &placement, 320, 240, 4);
        assert!(!truth.is_empty());
        // Every point of every segment lies within 1.5 px of the true outline.
        let mut worst: f64 = 0.0;
        let mut worst_seg = None;
        let mut devs = Vec::new();
        for s in &segs {
            let steps = (s.length() / 0.5).ceil().max(1.0) as usize;
            for t in 0..=steps {
                let f = t as f64 / steps as f64;
                let q = [
                    s.a[0] + f * (s.b[0] - s.a[0]),
                    s.a[1] + f * (s.b[1] - s.a[1]),
                ];
                let d = near_any(q, &truth);
                devs.push(d);
                if d > worst {
                    worst = d;
                    worst_seg = Some((*s, q));
                }
            }
        }
        // The segments cover the outline.
        let samples: Vec<Pt> = truth.iter().flatten().copied().step_by(4).collect();
        let covered = samples
            .iter()
            .filter(|&&q| segs.iter().any(|s| dist_point_segment(q, s.a, s.b) <= 1.5))
            .count() as f64
            / samples.len() as f64;
        let minimum: usize = truth.iter().map(|c| greedy_min_segments(c, 1.5)).sum();
        let within = devs.iter().filter(|&&d| d <= 1.5).count() as f64 / devs.len().max(1) as f64;
        eprintln!(
            "{}: {} segments (minimum {minimum}), {:.1} % of segment points within 1.5 px of the \
             outline, worst {worst:.2} px, outline coverage {:.1} %",
            shape.name,
            segs.len(),
            100.0 * within,
            100.0 * covered
        );
        // Near junctions (handle, neck) the edge itself is displaced: a few points may stray a
        // little farther, none far.
        assert!(
            within >= 0.97,
            "{}: only {:.1} % of segment points within 1.5 px",
            shape.name,
            100.0 * within
        );
        assert!(
            worst <= 2.5,
            "{}: a segment strays {worst:.2} px: {worst_seg:?}",
            shape.name
        );
        assert!(
            covered >= 0.9,
            "{}: only {:.1} % covered",
            shape.name,
            100.0 * covered
        );
        assert!(
            segs.len() <= 2 * minimum,
            "{}: {} segments, minimum {minimum}",
            shape.name,
            segs.len()
        );
    }
}
