//! `contour_grouping model build/show` end to end, and the committed default models.

mod common;

use std::process::Command;

use contour_grouping::ShapeModel;
use contour_grouping::model;
use contour_grouping::params::ModelParams;
use contour_grouping::synth::Shape;

#[test]
fn committed_default_models_equal_a_fresh_build() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/models");
    for name in Shape::BUILTIN {
        let path = dir.join(format!("{name}.json"));
        // Compared as text: serde_json's default float parsing is not always exact.
        let committed = std::fs::read_to_string(&path).unwrap();
        let fresh = model::build_builtin(name, &ModelParams::default()).unwrap();
        assert!(ShapeModel::from_json(&committed, name).is_ok());
        assert!(
            committed == serde_json::to_string_pretty(&fresh).unwrap(),
            "{} is stale: run `contour_grouping model build --builtin {name} -o {}`",
            path.display(),
            path.display()
        );
    }
}

#[test]
fn build_show_and_preview_from_the_command_line() {
    let tmp = common::tempdir();
    let out = tmp.path().join("bottle.json");
    let png = tmp.path().join("bottle.png");
    let run = Command::new(common::binary())
        .args([
            "model",
            "build",
            "--builtin",
            "bottle",
            "--samples",
            "30",
            "-o",
        ])
        .arg(&out)
        .arg("--preview")
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let m = ShapeModel::load(&out).unwrap();
    assert_eq!(m.paths[0].points.len(), 30);
    let img = image::open(&png).unwrap();
    assert!(img.width() > 100 && img.height() > 300);
    let show = Command::new(common::binary())
        .args(["model", "show"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(show.status.success());
    let text = String::from_utf8_lossy(&show.stdout);
    assert!(text.contains("path 0 (main): 30 points"), "{text}");

    // A mask image built through --shape gives the same model as the built-in.
    let mask = tmp.path().join("mask.png");
    model::builtin_mask("bottle", &ModelParams::default())
        .unwrap()
        .save(&mask)
        .unwrap();
    let out2 = tmp.path().join("from_mask.json");
    let run = Command::new(common::binary())
        .args(["model", "build", "--shape"])
        .arg(&mask)
        .args(["--name", "bottle", "-o"])
        .arg(&out2)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let m2 = ShapeModel::load(&out2).unwrap();
    assert_eq!(m2.paths.len(), 1);
    assert!(
        m2.notes.iter().any(|n| n.contains("filled mask")),
        "{:?}",
        m2.notes
    );
}

#[test]
fn bad_inputs_fail_with_a_clear_message() {
    let tmp = common::tempdir();
    let junk = tmp.path().join("junk.png");
    std::fs::write(&junk, b"this is not an image").unwrap();
    let out = tmp.path().join("m.json");
    let run = Command::new(common::binary())
        .args(["model", "build", "--shape"])
        .arg(&junk)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("junk.png") && err.contains("not a readable image"),
        "{err}"
    );

    let blank = tmp.path().join("blank.png");
    image::GrayImage::from_pixel(40, 30, image::Luma([255]))
        .save(&blank)
        .unwrap();
    let run = Command::new(common::binary())
        .args(["model", "build", "--shape"])
        .arg(&blank)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("uniform"), "{err}");

    let run = Command::new(common::binary())
        .args(["model", "build", "--builtin", "teapot", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("teapot"));

    let run = Command::new(common::binary())
        .args(["model", "show"])
        .arg(&junk)
        .output()
        .unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("not JSON"));
}
