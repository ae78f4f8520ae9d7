//! A command whose stdout reader stops early (`contour_grouping detect ... | head`) ends
//! quietly and still writes its files, instead of panicking on the closed pipe.

mod common;

use contour_grouping::synth::{Placement, SceneSpec, render};

#[test]
fn detect_into_a_closed_pipe_ends_quietly_with_its_preview_written() {
    let dir = common::tempdir();
    let scene = render(&SceneSpec {
        width: 240,
        height: 200,
        objects: vec![Placement::upright("mug", [120.0, 100.0], 120.0)],
        seed: 4,
        ..SceneSpec::default()
    })
    .expect("scene");
    let image = dir.path().join("image.png");
    scene.image.save(&image).expect("png");
    let preview = dir.path().join("preview.png");
    for format in ["json", "text"] {
        std::fs::remove_file(&preview).ok();
        let out = common::with_closed_stdout(&[
            "detect".as_ref(),
            "--model".as_ref(),
            "builtin:mug".as_ref(),
            "--image".as_ref(),
            image.as_os_str(),
            "--preview".as_ref(),
            preview.as_os_str(),
            "--format".as_ref(),
            format.as_ref(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "--format {format}: {:?}\n{err}",
            out.status
        );
        assert!(!err.contains("panicked"), "--format {format}: {err}");
        assert!(preview.exists(), "--format {format}: no preview written");
    }
}
