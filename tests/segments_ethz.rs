//! The front end on every ETHZ image of the development split: the Berkeley edge maps
//! (`*_edges.tif`, 8-bit PackBits TIFF) and Canny on the photographs. Records the number of
//! segments per image and prints the distribution.

mod common;

use std::path::PathBuf;

use contour_grouping::edges;
use contour_grouping::params::Params;
use contour_grouping::segments::{self, Segment};

fn files(dir: &std::path::Path, suffix: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for class in std::fs::read_dir(dir).unwrap().flatten() {
        if !class.path().is_dir() || class.file_name() == "models" {
            continue;
        }
        for f in std::fs::read_dir(class.path()).unwrap().flatten() {
            if f.file_name().to_string_lossy().ends_with(suffix) {
                out.push(f.path());
            }
        }
    }
    out.sort();
    out
}

fn check(segs: &[Segment], w: u32, h: u32, p: &Params, what: &str) {
    for s in segs {
        for q in [s.a, s.b] {
            assert!(
                q[0] > -p.segments.corner_snap
                    && q[1] > -p.segments.corner_snap
                    && q[0] < w as f64 + p.segments.corner_snap
                    && q[1] < h as f64 + p.segments.corner_snap,
                "{what}: endpoint {q:?} outside the {w}x{h} image"
            );
        }
        assert!(
            s.length() >= p.segments.min_length,
            "{what}: {s:?} too short"
        );
        assert!(
            s.support >= 2 && (0.0..=1.0).contains(&s.strength),
            "{what}: {s:?}"
        );
    }
}

fn summary(name: &str, mut counts: Vec<usize>) {
    counts.sort_unstable();
    let q = |f: f64| counts[((counts.len() - 1) as f64 * f).round() as usize];
    eprintln!(
        "{name}: {} images, segments per image min {} / median {} / p90 {} / max {}",
        counts.len(),
        counts[0],
        q(0.5),
        q(0.9),
        counts[counts.len() - 1]
    );
}

#[test]
fn front_end_runs_on_every_ethz_image() {
    let Some(dir) = common::ethz_dir("front_end_runs_on_every_ethz_image") else {
        return;
    };
    let p = Params::default();
    let maps = files(&dir, "_edges.tif");
    assert!(
        maps.len() >= 100,
        "only {} edge maps under {}",
        maps.len(),
        dir.display()
    );
    let mut counts = Vec::new();
    for path in &maps {
        let what = path.display().to_string();
        let raw = edges::load_gray(path).unwrap_or_else(|e| panic!("{e}"));
        let map = edges::from_edge_map(&raw, &p.edges).unwrap();
        let segs = segments::fit(&map, &p.segments);
        assert!(!segs.is_empty(), "{what}: no segments");
        check(&segs, raw.width(), raw.height(), &p, &what);
        counts.push(segs.len());
    }
    summary("Berkeley edge maps", counts);

    let photos = files(&dir, ".jpg");
    assert_eq!(photos.len(), maps.len(), "one photograph per edge map");
    let mut counts = Vec::new();
    for path in &photos {
        let what = path.display().to_string();
        let img = edges::load_gray(path).unwrap_or_else(|e| panic!("{e}"));
        let map = edges::from_image(&img, &p.edges).unwrap();
        let segs = segments::fit(&map, &p.segments);
        assert!(!segs.is_empty(), "{what}: no segments");
        check(&segs, img.width(), img.height(), &p, &what);
        counts.push(segs.len());
    }
    summary("Canny on the photographs", counts);
}

#[test]
fn ethz_front_end_is_deterministic() {
    let Some(dir) = common::ethz_dir("ethz_front_end_is_deterministic") else {
        return;
    };
    let p = Params::default();
    let path = &files(&dir, "_edges.tif")[0];
    let raw = edges::load_gray(path).unwrap();
    let run = || segments::fit(&edges::from_edge_map(&raw, &p.edges).unwrap(), &p.segments);
    assert_eq!(run(), run());
}

#[test]
fn ethz_model_drawings_decode() {
    // 1-bit TIFF, two of them big-endian.
    let Some(dir) = common::ethz_dir("ethz_model_drawings_decode") else {
        return;
    };
    for name in ["applelogo", "bottle", "giraffe", "mug", "swan"] {
        let path = dir.join("models").join(format!("{name}.tif"));
        let img = edges::load_gray(&path).unwrap_or_else(|e| panic!("{e}"));
        let dark = img.pixels().filter(|v| v.0[0] < 128).count();
        let n = (img.width() * img.height()) as usize;
        assert!(
            dark > 0 && dark < n / 2,
            "{name}: {dark} dark pixels of {n}"
        );
    }
}
