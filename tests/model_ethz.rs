//! The five ETHZ hand-drawn models (line drawings) become shape models whose main path runs
//! along the object. Reads the drawings from the dataset at test time; nothing is copied.

mod common;

use contour_grouping::ShapeModel;
use contour_grouping::model;
use contour_grouping::params::ModelParams;
use contour_grouping::skeleton::Skeleton;

fn build(dir: &std::path::Path, file: &str) -> (ShapeModel, Skeleton) {
    let path = dir.join("models").join(file);
    let img = image::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    model::build_image_with_skeleton(&img, file, file, &ModelParams::default())
        .unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// Main path's first and last point as fractions of the model's width and height.
fn main_ends(m: &ShapeModel) -> ([f64; 2], [f64; 2]) {
    let p = &m.paths[0].points;
    let (a, b) = (p[0], p[p.len() - 1]);
    (
        [a.x / m.width, a.y / m.height],
        [b.x / m.width, b.y / m.height],
    )
}

fn check_common(m: &ShapeModel, skel: &Skeleton, file: &str) {
    assert!(
        m.notes.iter().any(|n| n.starts_with("line drawing")),
        "{file}: {:?}",
        m.notes
    );
    assert!(m.outline.len() >= 8, "{file}: outline {}", m.outline.len());
    for n in skel.graph.ends() {
        let p = skel.graph.nodes[n].pixels[0];
        let d = skel.ft.dist(p % skel.width, p / skel.width);
        assert!(
            d <= 1.5,
            "{file}: an end point is {d:.2} px from the contour"
        );
    }
}

#[test]
fn ethz_drawings_give_models_along_the_object() {
    let Some(dir) = common::ethz_dir("ethz_drawings_give_models_along_the_object") else {
        return;
    };

    let (m, s) = build(&dir, "bottle.tif");
    check_common(&m, &s, "bottle");
    let (a, b) = main_ends(&m);
    assert!(
        a[1] > 0.9 && b[1] < 0.1,
        "bottle: main path {a:?} -> {b:?}, not bottom to neck"
    );
    assert!(
        (a[0] - b[0]).abs() < 0.2,
        "bottle: main path {a:?} -> {b:?} is not upright"
    );

    let (m, s) = build(&dir, "mug.tif");
    check_common(&m, &s, "mug");
    let (a, b) = main_ends(&m);
    assert!(
        a[1] > 0.9 && b[1] < 0.1,
        "mug: main path {a:?} -> {b:?}, not bottom to top"
    );
    // The handle (on the right) has its own path.
    assert!(m.paths.len() >= 2, "mug: {:?}", m.notes);
    let reach = m
        .paths
        .iter()
        .flat_map(|p| p.points.iter())
        .map(|q| q.x / m.width)
        .fold(0.0, f64::max);
    assert!(
        reach > 0.9,
        "mug: no path into the handle (max x {reach:.2})"
    );

    let (m, s) = build(&dir, "giraffe.tif");
    check_common(&m, &s, "giraffe");
    assert!(
        m.notes.iter().any(|n| n.contains("joined 2 pair")),
        "giraffe: the open leg ends were not joined: {:?}",
        m.notes
    );
    let (a, b) = main_ends(&m);
    assert!(
        a[1] > 0.9,
        "giraffe: main path starts at {a:?}, not at a hoof"
    );
    assert!(
        b[0] < 0.3 && b[1] < 0.2,
        "giraffe: main path ends at {b:?}, not at the head"
    );

    let (m, s) = build(&dir, "swan.tif");
    check_common(&m, &s, "swan");
    let (a, b) = main_ends(&m);
    assert!(
        (a[0] - b[0]).abs() > 0.8,
        "swan: main path {a:?} -> {b:?}, not tail to head"
    );

    let (m, s) = build(&dir, "applelogo.tif");
    check_common(&m, &s, "applelogo");
    assert!(
        m.notes.iter().any(|n| n.contains("dropped parts")),
        "applelogo: the leaf should be a dropped part: {:?}",
        m.notes
    );
    let (a, b) = main_ends(&m);
    assert!(
        a[1] > 0.8 && b[1] < 0.2,
        "apple: main path {a:?} -> {b:?}, not bottom to top"
    );
}
