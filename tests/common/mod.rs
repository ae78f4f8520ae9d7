//! Shared helpers of the integration tests: where the dataset and the Python peers are, and
//! whether their absence is a failure (CI) or a plainly reported skip (a user's own clone).
#![allow(dead_code)]

use std::path::PathBuf;

fn required(var: &str) -> bool {
    std::env::var(var).is_ok_and(|v| v == "1")
}

/// The ETHZ Shape Classes folder: `$CG_ETHZ`, else `../shared/ethz` beside the repository.
/// `None` (after saying so on stderr) when it is missing and `CG_REQUIRE_DATA` is not set;
/// a panic when it is missing and required.
pub fn ethz_dir(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("CG_ETHZ")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/ethz"));
    if dir.join("models").is_dir() {
        return Some(dir);
    }
    let why = format!(
        "{test}: NOT RUN: the ETHZ dataset is not at {} (set CG_ETHZ to its folder)",
        dir.display()
    );
    if required("CG_REQUIRE_DATA") {
        panic!("{why}; CG_REQUIRE_DATA=1 makes this a failure");
    }
    eprintln!("{why}");
    None
}

/// The Python with the interop packages: `$CG_PYTHON`, else `.venv/bin/python`.
/// `None` (said on stderr) when missing and `CG_REQUIRE_PEERS` is not set.
pub fn python(test: &str) -> Option<PathBuf> {
    let py = std::env::var_os("CG_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python"));
    if py.exists() {
        return Some(py);
    }
    let why = format!(
        "{test}: NOT RUN: no Python with the test packages at {} (run `bash .ci/test` once, or set CG_PYTHON)",
        py.display()
    );
    if required("CG_REQUIRE_PEERS") {
        panic!("{why}; CG_REQUIRE_PEERS=1 makes this a failure");
    }
    eprintln!("{why}");
    None
}

/// The `contour_grouping` binary built for the tests.
pub fn binary() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_contour_grouping"))
}

/// A fresh temporary folder.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temporary folder")
}

/// Runs `contour_grouping args` with its stdout's reader gone before it prints (as
/// `contour_grouping ... | head -0` would leave it).
pub fn with_closed_stdout<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> std::process::Output {
    let mut child = std::process::Command::new(binary())
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run contour_grouping");
    drop(child.stdout.take());
    child.wait_with_output().expect("wait for contour_grouping")
}
