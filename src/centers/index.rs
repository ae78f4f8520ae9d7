//! The grid index over center points (Sect. 4, for Sect. 6's candidates): "which center
//! points lie near (x, y) with a radius in [r0, r1]", answered from a few cells of a uniform
//! grid over position and log-radius.

use super::{CenterPoint, floor, trunc_index};

/// A uniform grid over center positions and log-radius: "which centers lie near (x, y)
/// with a radius in [r0, r1]".
#[derive(Debug, Clone)]
pub struct CenterIndex {
    cell: f64,
    cols: usize,
    rows: usize,
    bins: usize,
    /// Center indices sorted by cell; `starts[k]..starts[k + 1]` are those of cell `k`.
    order: Vec<u32>,
    /// `[x, y, r]` of the centers in `order`'s order: scans read memory in sequence.
    xyr: Vec<[f64; 3]>,
    starts: Vec<u32>,
}

/// Radius bins are `RBIN` wide in log2(r): a factor of about 1.19.
const RBIN: f64 = 0.25;

/// The radius bin of `r`. Its `log2` is non-negative, so `as` truncates it as `floor` would
/// (`floor` is a libm call on the baseline x86-64 target, and the filter's gate asks twice
/// per candidate search).
fn rbin(r: f64, bins: usize) -> usize {
    trunc_index(r.max(1.0).log2() / RBIN).min(bins - 1)
}

impl CenterIndex {
    /// Builds the grid for an image of `width` x `height` with square cells of `cell` pixels.
    pub fn new(centers: &[CenterPoint], width: u32, height: u32, cell: f64) -> Self {
        let cols = ((width as f64 / cell).ceil() as usize).max(1);
        let rows = ((height as f64 / cell).ceil() as usize).max(1);
        let rmax = centers.iter().map(|c| c.r).fold(1.0, f64::max);
        let bins = rbin(rmax, usize::MAX) + 1;
        let key = |c: &CenterPoint| {
            let cx = (floor(c.pos[0] / cell).max(0.0) as usize).min(cols - 1);
            let cy = (floor(c.pos[1] / cell).max(0.0) as usize).min(rows - 1);
            (rbin(c.r, bins) * rows + cy) * cols + cx
        };
        let mut counts = vec![0u32; bins * cols * rows + 1];
        for c in centers {
            counts[key(c) + 1] += 1;
        }
        for k in 1..counts.len() {
            counts[k] += counts[k - 1];
        }
        let mut fill = counts.clone();
        let mut order = vec![0u32; centers.len()];
        for (i, c) in centers.iter().enumerate() {
            let k = key(c);
            order[fill[k] as usize] = i as u32;
            fill[k] += 1;
        }
        let xyr = order.iter().map(|&i| centers[i as usize].xyr()).collect();
        CenterIndex {
            cell,
            cols,
            rows,
            bins,
            order,
            xyr,
            starts: counts,
        }
    }

    /// Calls `f(index)` for every center within the square of half-side `radius` around
    /// `(x, y)` (callers apply their own exact test).
    pub fn near(&self, x: f64, y: f64, radius: f64, f: impl FnMut(usize)) {
        self.near_r(x, y, radius, 0.0, f64::INFINITY, f);
    }

    /// Like [`CenterIndex::near`], visiting only radius bins that overlap `[r0, r1]` (some
    /// centers just outside the range may come too).
    pub fn near_r(&self, x: f64, y: f64, radius: f64, r0: f64, r1: f64, mut f: impl FnMut(usize)) {
        self.near_r_xyr(x, y, radius, r0, r1, |i, _| f(i));
    }

    /// Like [`CenterIndex::near_r`], passing each center's `[x, y, r]` along with its index.
    pub fn near_r_xyr(
        &self,
        x: f64,
        y: f64,
        radius: f64,
        r0: f64,
        r1: f64,
        mut f: impl FnMut(usize, [f64; 3]),
    ) {
        if x + radius < 0.0 || y + radius < 0.0 || r1 < r0 {
            return;
        }
        // Cells as `floor` clamped at 0 would give them: `as` truncates a non-negative value.
        let lo = |v: f64| trunc_index(((v - radius) / self.cell).max(0.0));
        let hi = |v: f64, n: usize| trunc_index(((v + radius) / self.cell).max(0.0)).min(n - 1);
        let (b0, b1) = (rbin(r0, self.bins), rbin(r1.min(1e12), self.bins));
        let (x0, x1) = (lo(x), hi(x, self.cols));
        if x0 > x1 {
            return;
        }
        for b in b0..=b1 {
            for cy in lo(y)..=hi(y, self.rows) {
                // The cells of one row are contiguous in `order`.
                let k0 = (b * self.rows + cy) * self.cols;
                let (a, z) = (
                    self.starts[k0 + x0] as usize,
                    self.starts[k0 + x1 + 1] as usize,
                );
                for (&i, &c) in self.order[a..z].iter().zip(&self.xyr[a..z]) {
                    f(i as usize, c);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::centers::{RadiusRange, generate};
    use crate::params::CenterParams;
    use crate::segments::Segment;

    fn params() -> CenterParams {
        CenterParams::default()
    }

    #[test]
    fn index_finds_exactly_the_nearby_centers() {
        let segs = [
            Segment::new([0.0, 0.0], [100.0, 0.0]),
            Segment::new([0.0, 30.0], [100.0, 30.0]),
        ];
        let cs = generate(
            &segs,
            &params(),
            RadiusRange {
                min: 1.0,
                max: 50.0,
            },
        );
        let idx = CenterIndex::new(&cs, 120, 60, 8.0);
        let mut found = Vec::new();
        idx.near(50.0, 15.0, 10.0, |i| found.push(i));
        let truth: Vec<usize> = (0..cs.len())
            .filter(|&i| (cs[i].pos[0] - 50.0).abs() <= 10.0 && (cs[i].pos[1] - 15.0).abs() <= 10.0)
            .collect();
        assert!(!truth.is_empty());
        for t in &truth {
            assert!(found.contains(t));
        }
    }

    #[test]
    fn a_query_beyond_the_image_visits_nothing() {
        let cps = generate(
            &[
                Segment::new([10.0, 10.0], [10.0, 60.0]),
                Segment::new([40.0, 10.0], [40.0, 60.0]),
            ],
            &params(),
            RadiusRange {
                min: 1.0,
                max: 100.0,
            },
        );
        assert!(!cps.is_empty());
        let index = CenterIndex::new(&cps, 100, 80, 16.0);
        let mut seen = 0;
        index.near_r_xyr(400.0, 40.0, 20.0, 0.0, 1e9, |_, _| seen += 1);
        index.near_r_xyr(40.0, 400.0, 20.0, 0.0, 1e9, |_, _| seen += 1);
        assert_eq!(seen, 0);
        index.near_r_xyr(25.0, 35.0, 20.0, 0.0, 1e9, |_, _| seen += 1);
        assert_eq!(seen, cps.len());
    }
}
