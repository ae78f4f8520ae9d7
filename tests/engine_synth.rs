//! The engine on synthetic scenes: the object is found and its contour grouped (boundary
//! precision >= 0.9, recall >= 0.8 against the true outline, tolerance 2% of the box
//! diagonal) at scales 0.5x-2x, anywhere in the image, with distractors between the sides,
//! with 30% of the outline faded out; same seed, same result.

use contour_grouping::grouping::{Detection, FrameInput, NoObserver, Pipeline};
use contour_grouping::model;
use contour_grouping::params::Params;
use contour_grouping::synth::{Placement, Scene, SceneSpec, render};

/// Boundary precision and recall of a detection's segments against an outline image.
fn boundary_pr(det: &Detection, outline: &image::GrayImage, bbox: [f64; 4]) -> (f64, f64) {
    let tol = 0.02 * (bbox[2] - bbox[0]).hypot(bbox[3] - bbox[1]);
    let truth: Vec<[f64; 2]> = outline
        .enumerate_pixels()
        .filter(|(_, _, v)| v.0[0] > 0)
        .map(|(x, y, _)| [x as f64, y as f64])
        .collect();
    let mut samples = Vec::new();
    for s in &det.segments {
        let n = (s.length().ceil() as usize).max(1);
        for k in 0..=n {
            let u = k as f64 / n as f64;
            samples.push([
                s.a[0] + u * (s.b[0] - s.a[0]),
                s.a[1] + u * (s.b[1] - s.a[1]),
            ]);
        }
    }
    let near = |p: &[f64; 2], set: &[[f64; 2]]| {
        set.iter().any(|q| (p[0] - q[0]).hypot(p[1] - q[1]) <= tol)
    };
    let precision =
        samples.iter().filter(|p| near(p, &truth)).count() as f64 / samples.len().max(1) as f64;
    let recall =
        truth.iter().filter(|p| near(p, &samples)).count() as f64 / truth.len().max(1) as f64;
    (precision, recall)
}

fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    contour_grouping::grouping::nms::iou(a, b)
}

fn scene(
    shape: &str,
    w: u32,
    h: u32,
    center: [f64; 2],
    height: f64,
    tweak: impl FnOnce(&mut SceneSpec),
) -> Scene {
    let mut spec = SceneSpec {
        width: w,
        height: h,
        objects: vec![Placement {
            shape: shape.into(),
            center,
            height,
            rotation: 0.05,
        }],
        seed: 11,
        ..SceneSpec::default()
    };
    tweak(&mut spec);
    render(&spec).expect("scene")
}

fn detect(shape: &str, sc: &Scene) -> Vec<Detection> {
    detect_with(shape, sc, Params::default())
}

fn detect_with(shape: &str, sc: &Scene, params: Params) -> Vec<Detection> {
    detect_coloured(shape, sc, params, None)
}

/// The scene's gray image with a colour image of it (`Pipeline::run_coloured`).
fn detect_coloured(
    shape: &str,
    sc: &Scene,
    params: Params,
    colour: Option<&image::RgbImage>,
) -> Vec<Detection> {
    let m = model::build_builtin(shape, &params.model).expect("model");
    let pipeline = Pipeline::new(params, vec![m]).expect("pipeline");
    pipeline
        .run_coloured(FrameInput::Image(&sc.image), colour, &mut NoObserver)
        .expect("run")
        .detections
}

/// Asserts the best detection is the object and its contour is grouped well.
fn assert_grouped(shape: &str, sc: &Scene, what: &str) {
    let dets = detect(shape, sc);
    let best = dets
        .first()
        .unwrap_or_else(|| panic!("{what}: no detection"));
    assert_contour(best, sc, 0.5, what);
}

/// Asserts `det` is the scene's first object (IoU at least `min_iou`) with its contour
/// grouped well (boundary precision >= 0.9, recall >= 0.8); returns that precision and recall.
fn assert_contour(det: &Detection, sc: &Scene, min_iou: f64, what: &str) -> (f64, f64) {
    let truth = sc.truth.objects[0].bbox;
    let o = iou(&det.bbox, &truth);
    assert!(
        o >= min_iou,
        "{what}: best box {:?} vs truth {truth:?}: IoU {o:.2}",
        det.bbox
    );
    let (p, r) = boundary_pr(det, &sc.outlines[0], truth);
    assert!(
        p >= 0.9 && r >= 0.8,
        "{what}: boundary precision {p:.2}, recall {r:.2}"
    );
    (p, r)
}

#[test]
fn bottle_found_at_scales_half_to_double_anywhere() {
    for (k, (scale, cx, cy)) in [
        (0.5, 90.0, 80.0),
        (1.0, 330.0, 200.0),
        (2.0, 240.0, 250.0),
        (0.5, 400.0, 380.0),
    ]
    .into_iter()
    .enumerate()
    {
        let sc = scene("bottle", 480, 480, [cx, cy], 120.0 * scale, |s| {
            s.seed = 20 + k as u64
        });
        assert_grouped("bottle", &sc, &format!("bottle x{scale} at ({cx}, {cy})"));
    }
}

#[test]
fn every_builtin_shape_is_found() {
    for shape in ["mug", "swan", "apple"] {
        let sc = scene(shape, 320, 240, [170.0, 120.0], 130.0, |_| {});
        assert_grouped(shape, &sc, shape);
    }
}

#[test]
fn distractors_between_the_sides() {
    let sc = scene("bottle", 320, 240, [160.0, 120.0], 150.0, |s| {
        s.distractor_lines = 6
    });
    assert_grouped("bottle", &sc, "bottle with 6 distractor lines");
}

/// Ten scenes of a bottle with 30% of its outline faded (the ground behind that arc takes
/// the bottle's tone): it must be found (IoU >= 0.5) and its visible contour grouped
/// (precision >= 0.9, recall >= 0.8 of the visible outline) in at least 8.
#[test]
fn thirty_percent_of_the_outline_missing() {
    let mut report = Vec::new();
    let mut grouped = 0;
    for seed in 11..21 {
        let sc = scene("bottle", 320, 240, [150.0, 120.0], 150.0, |s| {
            s.outline_gap = 0.3;
            s.seed = seed;
        });
        let t = &sc.truth.objects[0];
        let faded = 1.0 - t.visible_outline_pixels as f64 / t.outline_pixels as f64;
        assert!((faded - 0.3).abs() < 0.02, "seed {seed}: {faded:.3} faded");
        let dets = detect("bottle", &sc);
        let Some(best) = dets.first() else {
            report.push(format!("seed {seed}: no detection"));
            continue;
        };
        let o = iou(&best.bbox, &t.bbox);
        // Recall against the visible part of the outline (the faded arc has no edges).
        let (p, r) = boundary_pr(best, &sc.outlines[0], t.bbox);
        let r_visible = r * t.outline_pixels as f64 / t.visible_outline_pixels.max(1) as f64;
        let ok = o >= 0.5 && p >= 0.9 && r_visible >= 0.8;
        grouped += ok as usize;
        report.push(format!(
            "seed {seed}: IoU {o:.2}, precision {p:.2}, recall {r_visible:.2} of the visible outline"
        ));
    }
    assert!(
        grouped >= 8,
        "grouped in {grouped} of 10:\n{}",
        report.join("\n")
    );
}

#[test]
fn same_seed_same_result() {
    let sc = scene("swan", 320, 240, [160.0, 120.0], 120.0, |s| {
        s.clutter_lines = 40
    });
    let a = detect("swan", &sc);
    let b = detect("swan", &sc);
    assert_eq!(a, b);
    assert!(!a.is_empty());
}

#[test]
fn the_box_holds_the_placed_outline_and_every_grouped_segment() {
    use contour_grouping::grouping::verify::bbox_of;
    use contour_grouping::params::BoxFrom;
    // Clutter crossing the bottle leaves grouped segments running past its outline.
    let sc = scene("bottle", 320, 240, [160.0, 120.0], 140.0, |s| {
        s.clutter_lines = 40
    });
    let best = |bbox: BoxFrom| {
        let mut p = Params::default();
        p.detection.bbox = bbox;
        // No box vote: each box is the best hypothesis' own.
        p.detection.box_vote_ratio = 1.0;
        let dets = detect_with("bottle", &sc, p);
        dets.into_iter().next().expect("a detection")
    };
    let (outline, contour, both) = (
        best(BoxFrom::Outline),
        best(BoxFrom::Contour),
        best(BoxFrom::OutlineAndContour),
    );
    // The same hypothesis each time: the box decides neither its score nor its segments.
    assert_eq!(outline.score, both.score);
    assert_eq!(outline.segments, both.segments);
    assert!(!both.segments.is_empty());
    // The segments' ends, boxed by the engine's own `bbox_of`.
    let ends =
        |d: &Detection| -> Vec<[f64; 2]> { d.segments.iter().flat_map(|s| [s.a, s.b]).collect() };
    let close = |a: [f64; 4], b: [f64; 4]| (0..4).all(|i| (a[i] - b[i]).abs() < 1e-9);
    assert!(
        close(contour.bbox, bbox_of(&ends(&contour))),
        "{:?}",
        contour.bbox
    );
    let o = outline.bbox;
    let mut corners = vec![[o[0], o[1]], [o[2], o[3]]];
    corners.extend(ends(&both));
    let union = bbox_of(&corners);
    assert!(close(both.bbox, union), "{:?} against {union:?}", both.bbox);
    // The scene tells the modes apart: some grouped segment runs past the outline's box.
    assert!(!close(both.bbox, outline.bbox), "{:?}", both.bbox);
    assert!(iou(&both.bbox, &sc.truth.objects[0].bbox) >= 0.5);
}

/// Counts filter steps and checks what each step shows.
#[derive(Default)]
struct Steps {
    steps: usize,
    resampled: usize,
}

impl contour_grouping::grouping::Observer for Steps {
    fn step(&mut self, s: &contour_grouping::grouping::StepView<'_>) {
        self.steps += 1;
        self.resampled += s.resampled as usize;
        let total: f64 = s.particles.iter().map(|q| q.weight).sum();
        assert!((total - 1.0).abs() < 1e-9, "weights sum to {total}");
        assert!(s.n_eff >= 1.0 - 1e-9 && s.n_eff <= s.particles.len() as f64 + 1e-9);
        assert!(s.particles.iter().all(|q| q.walk.len() == s.step + 2));
    }
}

#[test]
fn observer_sees_every_filter_step() {
    let sc = scene("bottle", 320, 240, [160.0, 120.0], 140.0, |_| {});
    let mut params = Params::default();
    params.detection.starts = 2;
    params.filter.particles = 20;
    let m = model::build_builtin("bottle", &params.model).expect("model");
    let pipeline = Pipeline::new(params, vec![m]).expect("pipeline");
    let mut obs = Steps::default();
    let r = pipeline
        .run(FrameInput::Image(&sc.image), &mut obs)
        .expect("run");
    assert_eq!(obs.steps, r.stats.filter_steps);
    assert!(
        obs.steps > 0 && obs.resampled > 0,
        "{} steps, {} resampled",
        obs.steps,
        obs.resampled
    );
}

#[test]
fn the_stages_time_themselves_within_the_frame() {
    let sc = scene("bottle", 320, 240, [160.0, 120.0], 140.0, |_| {});
    let params = Params::default();
    let m = model::build_builtin("bottle", &params.model).expect("model");
    let pipeline = Pipeline::new(params, vec![m]).expect("pipeline");
    let st = pipeline
        .run(FrameInput::Image(&sc.image), &mut NoObserver)
        .expect("run")
        .stats;
    let t = st.stages;
    // Every stage ran (a bottle is found here: seeds, refinement, walks and their scoring).
    for (name, ms) in [
        ("seeds", t.seeds_ms),
        ("refinement", t.refine_ms),
        ("walks", t.walks_ms),
        ("scoring", t.scoring_ms),
    ] {
        assert!(ms > 0.0, "{name} took {ms} ms: {st:?}");
    }
    // They lie within the frame's time after its front end.
    assert!(
        st.front_end_ms + t.total_ms() <= st.elapsed_ms + 1e-9,
        "front end {} + stages {} > elapsed {}",
        st.front_end_ms,
        t.total_ms(),
        st.elapsed_ms
    );
}

/// A frame larger than `edges.max_side` is processed shrunk: its detections are those of
/// the shrunk frame, mapped back to the frame's pixels, and the object is still found and
/// grouped there. Edge maps alike (shrunk by their maximum).
#[test]
fn a_frame_beyond_max_side_is_processed_shrunk_and_answered_in_its_own_pixels() {
    use contour_grouping::grouping::downscale;
    let sc = scene("bottle", 1280, 960, [700.0, 460.0], 520.0, |_| {});
    let m = model::build_builtin("bottle", &Params::default().model).expect("model");
    let mut params = Params::default();
    params.edges.max_side = 640;
    let shrunk = Pipeline::new(params, vec![m.clone()]).expect("pipeline");
    let full = Pipeline::new(Params::default(), vec![m]).expect("pipeline");
    let size = downscale::processing_size(1280, 960, 640).expect("shrunk");
    assert_eq!(size, (640, 480));
    let back = downscale::Back::new(size, (1280, 960));
    for edge_map in [false, true] {
        let (input, small) = if edge_map {
            (
                sc.outlines[0].clone(),
                downscale::edge_map(&sc.outlines[0], size),
            )
        } else {
            (sc.image.clone(), downscale::photograph(&sc.image, size))
        };
        let got = shrunk
            .run(FrameInput::gray(&input, edge_map), &mut NoObserver)
            .expect("run");
        assert_eq!((got.width, got.height), (1280, 960));
        let mut want = full
            .run(FrameInput::gray(&small, edge_map), &mut NoObserver)
            .expect("run")
            .detections;
        want.iter_mut().for_each(|d| back.detection(d));
        assert_eq!(got.detections, want, "edge map: {edge_map}");
        let best = got.detections.first().expect("a detection");
        assert_contour(best, &sc, 0.7, &format!("edge map {edge_map}"));
    }
    // An image with its edge map: both shrunk, each its own way.
    let both = FrameInput::ImageAndEdges {
        image: &sc.image,
        edges: &sc.outlines[0],
    };
    let (image, edges) = (
        downscale::photograph(&sc.image, size),
        downscale::edge_map(&sc.outlines[0], size),
    );
    let got = shrunk.run(both, &mut NoObserver).expect("run").detections;
    let small = FrameInput::ImageAndEdges {
        image: &image,
        edges: &edges,
    };
    let mut want = full.run(small, &mut NoObserver).expect("run").detections;
    want.iter_mut().for_each(|d| back.detection(d));
    assert!(!got.is_empty());
    assert_eq!(got, want);
}

/// The colour path end to end (`Pipeline::run_coloured`; the colour-weighted trace and the
/// contour's colour rules are unit-tested in `grouping::trace`, `grouping::region` and
/// `grouping::contour`): with a shadow beside the object the grouped contour stays on its
/// outline and is no worse than without the colours.
#[test]
fn colours_hold_the_contour_to_the_edges_between_object_and_surround() {
    // A bottle among clutter lines, and a colour image of the same scene: the bottle red,
    // all else blue, so that the clutter's edges (in the gray image only) have the
    // surround's colour on both sides.
    let mut sc = scene("bottle", 400, 300, [200.0, 150.0], 200.0, |s| {
        s.clutter_lines = 60;
        s.distractor_lines = 4;
    });
    let mask = sc.mask();
    // A shadow beside the bottle's body, in the gray image alone: a band from 5 to 10 px
    // right of its right side, over the middle half of its height, darker than all else.
    let b = sc.truth.objects[0].bbox;
    let (top, bottom) = (b[1].ceil() as u32, b[3].floor() as u32);
    let (middle, quarter) = ((top + bottom) / 2, (bottom - top) / 4);
    for y in middle - quarter..middle + quarter {
        let right = (0..400)
            .rev()
            .find(|&x| mask.get_pixel(x, y)[0] > 0)
            .expect("body");
        for x in right + 5..right + 10 {
            sc.image.put_pixel(x, y, image::Luma([0]));
        }
    }
    let colour = image::RgbImage::from_fn(400, 300, |x, y| {
        if mask.get_pixel(x, y)[0] > 0 {
            image::Rgb([200, 40, 30])
        } else {
            image::Rgb([40, 70, 190])
        }
    });
    let run = |c| detect_coloured("bottle", &sc, Params::default(), c);
    let (plain, coloured) = (run(None), run(Some(&colour)));
    let (p0, r0) = {
        let (b, truth) = (
            plain.first().expect("a detection"),
            sc.truth.objects[0].bbox,
        );
        assert!(iou(&b.bbox, &truth) >= 0.5, "{:?} vs {truth:?}", b.bbox);
        boundary_pr(b, &sc.outlines[0], truth)
    };
    let (p1, r1) = assert_contour(coloured.first().expect("a detection"), &sc, 0.5, "coloured");
    // The colours reached the engine (the region contrast is theirs alone), and the trace and
    // the contour rules that read them keep the contour at least as good as the edges alone.
    assert_eq!(plain[0].evidence.region, 0.0);
    assert!(
        coloured[0].evidence.region > 0.5,
        "{}",
        coloured[0].evidence.region
    );
    assert!(
        p1 >= p0 && r1 >= r0 - 0.02,
        "{p1:.3} / {r1:.3} against {p0:.3} / {r0:.3}"
    );
}
