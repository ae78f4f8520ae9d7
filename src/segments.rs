//! Line segments fitted to edge pixels (Sect. 1: "we group edge pixels to linear structures
//! by applying an extended EM algorithm" of Latecki & Lakaemper).
//!
//! The segments are the only input of the grouping. [`fit`] runs the whole front end on an
//! [`EdgeMap`]: edge linking into chains ([`chains`]), split-and-merge initialisation and
//! total-least-squares lines ([`lines`]), the extended EM ([`em`]), then endpoints, corner
//! completion and the length filter.

pub mod chains;
pub mod corners;
pub mod em;
pub mod lines;

use serde::{Deserialize, Serialize};

use crate::edges::EdgeMap;
use crate::params::SegmentParams;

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

    /// The point at fraction `u` of the way from `a` to `b`.
    pub fn at(&self, u: f64) -> [f64; 2] {
        [
            self.a[0] + u * (self.b[0] - self.a[0]),
            self.a[1] + u * (self.b[1] - self.a[1]),
        ]
    }

    /// Where `q` projects onto the segment's line, as a fraction of the way from `a` to `b`
    /// (0 for a degenerate segment).
    pub fn project(&self, q: [f64; 2]) -> f64 {
        let (dx, dy) = (self.b[0] - self.a[0], self.b[1] - self.a[1]);
        let l2 = dx * dx + dy * dy;
        if l2 > 0.0 {
            ((q[0] - self.a[0]) * dx + (q[1] - self.a[1]) * dy) / l2
        } else {
            0.0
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

/// Sect. 1: the line segments of an edge map, in chain order (deterministic).
///
/// Each chain of at least `min_chain_pixels` pixels is cut by split-and-merge
/// (`split_tolerance`) and refined by the extended EM ([`em::refine`]). A segment spans the
/// projections of its extreme pixels onto its line. Segments shorter than `min_length` are
/// dropped, then corners are completed ([`corners::snap`]). No edges, no
/// segments.
///
/// A bright rectangle on a dark ground: Canny's edges, then one segment per side.
///
/// ```
/// use contour_grouping::{Params, edges, segments};
/// use image::{GrayImage, Luma};
///
/// let img = GrayImage::from_fn(120, 90, |x, y| {
///     Luma([if (30..90).contains(&x) && (20..70).contains(&y) { 200 } else { 40 }])
/// });
/// let p = Params::default();
/// let map = edges::from_image(&img, &p.edges)?;
/// let segs = segments::fit(&map, &p.segments);
/// assert_eq!(segs.len(), 4);
/// // Each runs along a side: 60 or 50 pixels long, within a pixel or two.
/// for s in &segs {
///     let l = s.length();
///     assert!((l - 60.0).abs() < 3.0 || (l - 50.0).abs() < 3.0, "{l}");
/// }
/// # Ok::<(), contour_grouping::Error>(())
/// ```
pub fn fit(edges: &EdgeMap, p: &SegmentParams) -> Vec<Segment> {
    let mut out = Vec::new();
    for chain in chains::link(edges, p.min_chain_pixels) {
        let pts: Vec<[f64; 2]> = chain
            .pixels
            .iter()
            .map(|q| [q[0] as f64, q[1] as f64])
            .collect();
        let pieces = lines::split_and_merge(&pts, chain.closed, p.split_tolerance, p.fit_window);
        let fitted = em::refine(&pts, chain.closed, &pieces, p);
        let strength = |i: usize| {
            let [x, y] = chain.pixels[i];
            edges.strength_at(x, y) as f64
        };
        out.extend(
            fitted
                .iter()
                .map(|f| segment_of(f, &pts, &strength))
                .filter(|s| s.length() >= p.min_length),
        );
    }
    corners::snap(&mut out, edges, p);
    out
}

/// The segment of one fitted run: the extreme projections, oriented along the chain.
fn segment_of(f: &em::Fitted, pts: &[[f64; 2]], strength: &dyn Fn(usize) -> f64) -> Segment {
    let ts: Vec<f64> = f.pixels.iter().map(|&i| f.line.t(pts[i])).collect();
    let lo = ts.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let forward = ts[ts.len() - 1] >= ts[0];
    let (ta, tb) = if forward { (lo, hi) } else { (hi, lo) };
    let total: f64 = f.pixels.iter().map(|&i| strength(i)).sum();
    Segment {
        a: f.line.at(ta),
        b: f.line.at(tb),
        support: f.pixels.len(),
        strength: total / f.pixels.len() as f64,
    }
}
