//! `contour_grouping synth` end to end: files written, deterministic by seed.

mod common;

use std::process::Command;

fn synth(dir: &std::path::Path, seed: u64) {
    let out = Command::new(common::binary())
        .args([
            "synth",
            "--object",
            "mug:160,120,140,3",
            "--seed",
            &seed.to_string(),
            "--out",
        ])
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn writes_image_mask_outline_truth_deterministically() {
    let (a, b, c) = (common::tempdir(), common::tempdir(), common::tempdir());
    synth(a.path(), 9);
    synth(b.path(), 9);
    synth(c.path(), 10);
    for f in [
        "image.png",
        "mask.png",
        "outline.png",
        "mask.0.png",
        "truth.json",
    ] {
        assert!(a.path().join(f).exists(), "{f} missing");
    }
    let read = |d: &tempfile::TempDir| std::fs::read(d.path().join("image.png")).unwrap();
    assert_eq!(read(&a), read(&b));
    assert_ne!(read(&a), read(&c));
    let truth: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.path().join("truth.json")).unwrap()).unwrap();
    assert_eq!(truth["objects"][0]["shape"], "mug");
}

#[test]
fn unknown_shape_is_a_clear_error() {
    let d = common::tempdir();
    let out = Command::new(common::binary())
        .args(["synth", "--object", "teapot", "--out"])
        .arg(d.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("teapot"));
}
