//! The ETHZ reader on the real dataset (`$CG_ETHZ`): image and instance counts of the dev
//! split (SPLIT.md), boxes inside their images, outlines thinned and matched to boxes, and the
//! quirks SPLIT.md lists. No engine run.

mod common;

use contour_grouping::eval::{Class, Dataset};

fn dataset(test: &str) -> Option<Dataset> {
    let dir = common::ethz_dir(test)?;
    Some(Dataset::open(&dir).expect("the ETHZ layout reads"))
}

#[test]
fn counts_of_the_dev_split() {
    let Some(ds) = dataset("counts_of_the_dev_split") else {
        return;
    };
    let per_class: Vec<usize> = Class::ALL
        .iter()
        .map(|&c| ds.images.iter().filter(|i| i.class == c).count())
        .collect();
    assert_eq!(per_class, vec![27, 34, 60, 32, 23]);
    assert_eq!(ds.images.len(), 176);
    let instances: Vec<usize> = Class::ALL.iter().map(|&c| ds.instances(c)).collect();
    assert_eq!(instances, vec![31, 38, 64, 43, 24]);
    assert_eq!(instances.iter().sum::<usize>(), 200);
    for class in Class::ALL {
        assert!(ds.model_path(class).is_file(), "{}", class.model_file());
    }
}

#[test]
fn boxes_lie_inside_their_images() {
    let Some(ds) = dataset("boxes_lie_inside_their_images") else {
        return;
    };
    for img in &ds.images {
        assert!(!img.boxes.is_empty(), "{} has no box", img.id());
        for b in &img.boxes {
            // Coordinates are 1-based pixel positions in the original annotation (Matlab), so
            // the right/bottom edge may equal the image size.
            assert!(
                b[0] >= 0.0 && b[1] >= 0.0 && b[2] <= img.width as f64 && b[3] <= img.height as f64,
                "{}: box {b:?} outside {}x{}",
                img.id(),
                img.width,
                img.height
            );
        }
    }
    let campfire = ds
        .images
        .iter()
        .find(|i| i.id() == "Mugs/campfire")
        .unwrap();
    assert!(campfire.boxes.iter().any(|b| b[0].fract() != 0.0));
}

#[test]
fn outlines_are_thinned_and_matched_to_boxes() {
    let Some(ds) = dataset("outlines_are_thinned_and_matched_to_boxes") else {
        return;
    };
    // Every outline file of this split belongs to an image.
    assert!(ds.stray_outlines.is_empty(), "{:?}", ds.stray_outlines);
    let mut unmatched = Vec::new();
    let mut missing = Vec::new();
    for img in &ds.images {
        let outlines = img.load_outlines();
        assert!(outlines.unreadable.is_empty(), "{:?}", outlines.unreadable);
        assert_eq!(outlines.per_box.len(), img.boxes.len());
        for (b, outline) in img.boxes.iter().zip(&outlines.per_box) {
            let Some(o) = outline else {
                missing.push(img.id());
                continue;
            };
            assert!(
                o.pixels.len() >= 20,
                "{}: {} pixels",
                o.source,
                o.pixels.len()
            );
            // Thin: at most one pixel per unit of a generous perimeter bound (the box's
            // perimeter times 3 allows wiggly outlines; a thick band would be far more).
            let perimeter = 2.0 * ((b[2] - b[0]) + (b[3] - b[1]));
            assert!(
                (o.pixels.len() as f64) < 3.0 * perimeter,
                "{}: {} pixels for perimeter {perimeter}",
                o.source,
                o.pixels.len()
            );
            // Most thinned pixels lie in the box (a little slack for hand-drawn boxes). The
            // giraffe boxes often stop above the hooves, so their outlines leave the box more.
            let share = if img.class == Class::Giraffes { 6 } else { 9 };
            let slack = 0.05 * (b[2] - b[0]).hypot(b[3] - b[1]);
            let inside = o
                .pixels
                .iter()
                .filter(|p| {
                    let (x, y) = (p[0] as f64, p[1] as f64);
                    x >= b[0] - slack && x <= b[2] + slack && y >= b[1] - slack && y <= b[3] + slack
                })
                .count();
            assert!(
                inside * 10 >= o.pixels.len() * share,
                "{} leaves its box",
                o.source
            );
        }
        unmatched.extend(outlines.unmatched.iter().map(|o| o.source.clone()));
    }
    // SPLIT.md: Giraffes/white has no outline file; Giraffes/tisa an outline with no box.
    assert_eq!(missing, vec!["Giraffes/white".to_string()]);
    assert_eq!(unmatched.len(), 1, "{unmatched:?}");
    assert!(unmatched[0].contains("tisa"), "{unmatched:?}");
}

#[test]
fn floor_file_is_a_detection_rate() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/ethz_floor.json");
    let text = std::fs::read_to_string(path).expect("tests/ethz_floor.json");
    let value: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let floor = value["mean_dr_at_0_4_fppi"]
        .as_f64()
        .expect("mean_dr_at_0_4_fppi is a number");
    assert!((0.0..=1.0).contains(&floor), "{floor}");
}
