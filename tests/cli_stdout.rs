//! A command whose stdout reader stops early (`contour_grouping detect ... | head`) ends
//! quietly and still writes its files, instead of panicking on the closed pipe.

mod common;

use std::process::Command;

#[test]
fn detect_into_a_closed_pipe_ends_quietly_with_its_preview_written() {
    let dir = common::tempdir();
    let out = Command::new(common::binary())
        .args([
            "synth",
            "--object",
            "mug:160,120,140,3",
            "--seed",
            "4",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (image, preview) = (dir.path().join("image.png"), dir.path().join("preview.png"));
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
