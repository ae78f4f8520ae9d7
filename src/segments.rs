//! Line segments fitted to edge pixels (Sect. 1: extended EM of Latecki & Lakaemper).
//!
//! The segments are the only input of the grouping.

use serde::{Deserialize, Serialize};

/// A fitted line segment: endpoints `a`, `b` (pixels), support and strength.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub a: [f64; 2],
    pub b: [f64; 2],
    /// Number of edge pixels assigned to this segment.
    pub support: usize,
    /// Mean edge strength (0..1) of its pixels.
    pub strength: f64,
}

impl Segment {
    /// A segment from its endpoints, with no support recorded.
    pub fn new(a: [f64; 2], b: [f64; 2]) -> Self {
        Segment {
            a,
            b,
            support: 0,
            strength: 1.0,
        }
    }

    /// Euclidean length.
    pub fn length(&self) -> f64 {
        (self.b[0] - self.a[0]).hypot(self.b[1] - self.a[1])
    }

    /// Unit direction from `a` to `b` (`[1, 0]` for a degenerate segment).
    pub fn direction(&self) -> [f64; 2] {
        let l = self.length();
        if l > 0.0 {
            [(self.b[0] - self.a[0]) / l, (self.b[1] - self.a[1]) / l]
        } else {
            [1.0, 0.0]
        }
    }

    /// Midpoint.
    pub fn midpoint(&self) -> [f64; 2] {
        [(self.a[0] + self.b[0]) / 2.0, (self.a[1] + self.b[1]) / 2.0]
    }

    /// As `[x1, y1, x2, y2]`.
    pub fn to_array(&self) -> [f64; 4] {
        [self.a[0], self.a[1], self.b[0], self.b[1]]
    }
}
