//! `contour_grouping eval` end to end on a small slice of ETHZ: the results do not depend on
//! `--jobs`, the floor check fails with a clear message, bad input is named; and on a
//! synthetic set, an image that cannot be read is skipped and named, not fatal.

mod common;

use std::process::Command;

fn eval(args: &[&str]) -> std::process::Output {
    Command::new(common::binary())
        .arg("eval")
        .args(args)
        .output()
        .expect("run contour_grouping eval")
}

#[test]
fn missing_dataset_and_unknown_class_are_named() {
    let out = eval(&["--dataset", "/nonexistent/ethz"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent/ethz"), "{err}");

    let Some(dir) = common::ethz_dir("missing_dataset_and_unknown_class_are_named") else {
        return;
    };
    let out = eval(&["--dataset", dir.to_str().unwrap(), "--classes", "cats"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cats"), "{err}");
}

/// The results file without its timing fields.
fn untimed(path: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).expect("results written");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("results are JSON");
    for key in [
        "ms_per_pair_median",
        "ms_per_pair_p95",
        "front_end_ms_median",
    ] {
        let t = v.as_object_mut().unwrap().remove(key);
        assert!(
            t.is_some_and(|t| t.as_f64().is_some()),
            "`{key}` is a number"
        );
    }
    let stages = v.as_object_mut().unwrap().remove("stage_ms_median");
    let stages = stages.as_ref().and_then(|s| s.as_object());
    assert!(
        stages.is_some_and(|s| s.len() == 4 && s.values().all(|t| t.as_f64().is_some())),
        "`stage_ms_median` holds the four stages' times: {stages:?}"
    );
    for class in v["classes"].as_array_mut().unwrap() {
        let class = class.as_object_mut().unwrap();
        class.remove("ms_median");
        class.remove("ms_p95");
    }
    v
}

#[test]
fn results_do_not_depend_on_jobs_and_floor_is_enforced() {
    let Some(dir) = common::ethz_dir("results_do_not_depend_on_jobs_and_floor_is_enforced") else {
        return;
    };
    let tmp = common::tempdir();
    let (one, two) = (tmp.path().join("one.json"), tmp.path().join("two.json"));
    let base = [
        "--dataset",
        dir.to_str().unwrap(),
        "--images-per-class",
        "1",
        "--classes",
        "swans",
    ];
    let mut args = base.to_vec();
    args.extend([
        "--jobs",
        "1",
        "--out",
        one.to_str().unwrap(),
        "--min-mean-dr",
        "1.01",
    ]);
    let out = eval(&args);
    // No detection rate reaches 1.01: the floor check must fail, after writing the results.
    assert!(!out.status.success(), "the 1.01 floor passed");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("below the required 1.010"), "{err}");
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("| swans |") && table.contains("| mean |"),
        "{table}"
    );

    // The same with stdout's reader gone before the table (`| head`): the floor still fails.
    let mut args = vec!["eval"];
    args.extend(base);
    args.extend(["--min-mean-dr", "1.01"]);
    let out = common::with_closed_stdout(&args);
    assert!(
        !out.status.success(),
        "the 1.01 floor passed into a closed pipe"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("below the required 1.010"), "{err}");

    let mut args = base.to_vec();
    args.extend(["--jobs", "2", "--out", two.to_str().unwrap()]);
    args.extend(["--min-mean-dr", "0", "--min-boundary-recall", "0"]);
    let out = eval(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("mean DR@0.4 FPPI"), "{table}");
    assert!(table.contains("mean boundary recall"), "{table}");

    // The boundary floors are enforced too (no precision reaches 1.01), the DR's passing.
    let mut args = base.to_vec();
    args.extend(["--min-mean-dr", "0", "--min-boundary-precision", "1.01"]);
    let out = eval(&args);
    assert!(!out.status.success(), "the 1.01 precision floor passed");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("mean boundary precision is") && err.contains("below the required 1.010"),
        "{err}"
    );

    let (a, b) = (untimed(&one), untimed(&two));
    assert_eq!(a["edges"], "given", "the dataset's edge maps by default");
    assert_eq!(a["images"], 5);
    assert_eq!(a["pairs"], 5);
    assert_eq!(a, b, "results differ between --jobs 1 and --jobs 2");

    // Each correct detection's boundary recall has its bound, the recall of all the image's
    // segments on the same outline: at least the grouping's own (it keeps a subset of them,
    // some cut, hence the rasterisation's margin), at most 1.
    let scored: Vec<&serde_json::Value> = a["detections"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| !r["boundary"].is_null())
        .collect();
    assert!(!scored.is_empty(), "no correct detection with an outline");
    for r in &scored {
        let recall = r["boundary"]["recall"].as_f64().unwrap();
        let bound = r["front_end_recall"]
            .as_f64()
            .expect("a bound for each scored detection");
        assert!(
            bound <= 1.0 && bound + 0.05 >= recall,
            "bound {bound} against recall {recall}: {r}"
        );
    }
    let bound = a["classes"][0]["front_end_recall"].as_f64().unwrap();
    assert!(bound > 0.0 && a["mean"]["front_end_recall"].as_f64() == Some(bound));
    assert!(
        table.contains("Boundary recall bound") && table.contains(&format!("swans {bound:.3}")),
        "{table}"
    );
}

/// A dataset in which one image has lost its edge map: `eval` skips and names it, its bottle
/// counts as missed, the results are written; `--strict` then fails, naming it. The set has
/// no `models/`: the drawing comes from `--models`. Synthetic scenes, so this runs without
/// ETHZ.
#[test]
fn an_image_without_its_edge_map_is_skipped_and_named_and_strict_fails() {
    use contour_grouping::synth::{Placement, SceneSpec, render};
    let root = common::tempdir();
    let scene = render(&SceneSpec {
        width: 200,
        height: 200,
        objects: vec![Placement::upright("bottle", [100.0, 100.0], 150.0)],
        seed: 5,
        ..SceneSpec::default()
    })
    .unwrap();
    let drawings = common::tempdir();
    scene.masks[0]
        .save(drawings.path().join("bottle.tif"))
        .unwrap();
    let b = scene.truth.objects[0].bbox;
    let gt = format!("{} {} {} {}\n", b[0], b[1], b[2], b[3]);
    for (folder, class, stems) in [
        ("Applelogos", "applelogos", &["good"][..]),
        ("Bottles", "bottles", &["good", "lost"][..]),
        ("Giraffes", "giraffes", &["good"][..]),
        ("Mugs", "mugs", &["good"][..]),
        ("Swans", "swans", &["good"][..]),
    ] {
        let dir = root.path().join(folder);
        std::fs::create_dir_all(&dir).unwrap();
        for stem in stems {
            scene.image.save(dir.join(format!("{stem}.jpg"))).unwrap();
            std::fs::write(dir.join(format!("{stem}_{class}.groundtruth")), &gt).unwrap();
            if *stem != "lost" {
                scene
                    .outline()
                    .save(dir.join(format!("{stem}_edges.tif")))
                    .unwrap();
            }
        }
    }
    let results = root.path().join("results.json");
    let mut args = vec![
        "--dataset",
        root.path().to_str().unwrap(),
        "--classes",
        "bottles",
        "--jobs",
        "1",
        "--out",
        results.to_str().unwrap(),
    ];
    // Without `--models` the dataset's own `models/` is read, and it is not there.
    let out = eval(&args);
    assert!(!out.status.success(), "ran without a drawing");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("models/bottle.tif"), "{err}");
    args.extend(["--models", drawings.path().to_str().unwrap()]);
    let out = eval(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("lost_edges.tif"), "the skip is logged: {err}");
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("1 image(s) SKIPPED"), "{table}");
    assert!(
        table.contains("- Bottles/lost: ") && table.contains("missing"),
        "{table}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&results).unwrap()).unwrap();
    assert_eq!(v["images"], 5, "the skipped image is out of the FPPI count");
    assert_eq!(v["skipped"][0]["image"], "Bottles/lost");
    assert_eq!(v["skipped"][0]["missed_instances"], 1);
    let bottles = &v["classes"][0];
    assert_eq!(
        bottles["instances"], 2,
        "the lost image's bottle still counts"
    );
    assert_eq!(
        bottles["dr_at_0_4_fppi"], 0.5,
        "the good bottle is found: {bottles}"
    );

    std::fs::remove_file(&results).unwrap();
    let mut strict = args.to_vec();
    strict.push("--strict");
    let out = eval(&strict);
    assert!(
        !out.status.success(),
        "--strict passed with a skipped image"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("1 image(s) could not be evaluated") && err.contains("Bottles/lost"),
        "{err}"
    );
    assert!(
        results.is_file(),
        "--strict writes the results before failing"
    );
}
