//! Shared by the Rerun tests: run the Python reader (tests/py/rrd_summary.py) and the
//! `rerun rrd verify` CLI of the rerun-sdk wheel on a recording.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use contour_grouping::Detection;
use serde::Deserialize;
use serde::de::DeserializeOwned;

/// One non-null cell of one component: its times and instance count.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(from = "(i64, i64, Option<i64>, usize)")]
pub struct Cell {
    pub frame: i64,
    pub step: i64,
    pub stamp: Option<i64>,
    pub instances: usize,
}

impl From<(i64, i64, Option<i64>, usize)> for Cell {
    fn from((frame, step, stamp, instances): (i64, i64, Option<i64>, usize)) -> Self {
        Cell {
            frame,
            step,
            stamp,
            instances,
        }
    }
}

/// Per entity path and component: the full values of each cell, with its frame and step.
type Values = BTreeMap<String, BTreeMap<String, Vec<(i64, i64, serde_json::Value)>>>;

/// What rrd_summary.py prints.
#[derive(Debug, Deserialize)]
pub struct Summary {
    pub recordings: usize,
    pub application_id: Option<String>,
    rows: BTreeMap<String, BTreeMap<String, Vec<Cell>>>,
    values: Values,
}

impl Summary {
    /// Whether anything was logged at `path` (given without the leading `/`).
    pub fn has(&self, path: &str) -> bool {
        self.rows.contains_key(&format!("/{path}"))
    }

    /// The cells of `component` at `path`, by (frame, step).
    pub fn cells(&self, path: &str, component: &str) -> Vec<Cell> {
        self.rows
            .get(&format!("/{path}"))
            .and_then(|c| c.get(component))
            .cloned()
            .unwrap_or_default()
    }

    /// The values of `component` at `path` (asked for with `--values`), by (frame, step).
    pub fn values<T: DeserializeOwned>(&self, path: &str, component: &str) -> Vec<T> {
        self.values
            .get(&format!("/{path}"))
            .and_then(|c| c.get(component))
            .map(|cells| {
                cells
                    .iter()
                    .map(|(_, _, v)| serde_json::from_value(v.clone()).expect("value shape"))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The line strips logged at `path`, one entry per row.
    pub fn strips(&self, path: &str) -> Vec<Vec<Vec<[f64; 2]>>> {
        self.values(path, "LineStrips2D:strips")
    }
}

/// Reads `rrd` with the Python rerun-sdk; `values` are the entity paths to read in full.
pub fn summarise(python: &Path, rrd: &Path, values: &[&str]) -> Summary {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/py/rrd_summary.py");
    let out = Command::new(python)
        .arg(script)
        .arg(rrd)
        .arg("--values")
        .args(values)
        .output()
        .expect("running python");
    assert!(
        out.status.success(),
        "rrd_summary.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("summary JSON")
}

/// `rerun rrd verify FILE` of the wheel beside `python` accepts the file.
pub fn rrd_verify(python: &Path, rrd: &Path) {
    let rerun = python.with_file_name("rerun");
    assert!(
        rerun.exists(),
        "no rerun CLI at {} (rerun-sdk wheel)",
        rerun.display()
    );
    let out = Command::new(&rerun)
        .args(["rrd", "verify"])
        .arg(rrd)
        .output()
        .expect("running rerun rrd verify");
    assert!(
        out.status.success(),
        "rerun rrd verify rejected {}: {}{}",
        rrd.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The strips of one `result/contour` row are the detections' segments, best first, each
/// in contour order (to f32 precision).
pub fn assert_same_contour(got: &[Vec<[f64; 2]>], detections: &[Detection]) {
    let want: Vec<[[f64; 2]; 2]> = detections
        .iter()
        .flat_map(|d| d.segments.iter().map(|s| [s.a, s.b]))
        .collect();
    assert_eq!(got.len(), want.len(), "segment count of the contour");
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g.len(), 2, "segment {k} is not a two-point strip");
        for (p, q) in g.iter().zip(w) {
            let d = (p[0] - q[0]).abs().max((p[1] - q[1]).abs());
            assert!(
                d < 1e-3 * (1.0 + q[0].abs().max(q[1].abs())),
                "segment {k}: {g:?} vs {w:?}"
            );
        }
    }
}
