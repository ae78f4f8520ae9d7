//! Oriented edge support (beyond the paper): the frame's segments bucketed by the grid cells
//! they pass through, so that "how well do segments of this orientation back this point" is
//! answered from a few cells. The verification ([`super::verify`]), its elastic fit
//! ([`super::elastic`]) and the contour ([`super::contour`]) all ask it.

use crate::centers::trunc_index;
use crate::segments::Segment;

/// A segment as the support queries read it, stored once per cell it passes through so
/// that a query reads memory in sequence.
#[derive(Debug, Clone, Copy)]
struct Entry {
    a: [f64; 2],
    /// `b − a`.
    d: [f64; 2],
    /// `|b − a|²`.
    l2: f64,
    /// Unit direction.
    u: [f64; 2],
    /// Weight of the segment's support.
    w: f64,
    index: u32,
}

/// Segments bucketed by the grid cells they pass through.
#[derive(Debug, Clone)]
pub struct SegmentGrid<'a> {
    pub segments: &'a [Segment],
    /// `1 / cell`: the queries multiply by it (the same cells as a division for the default
    /// 16 px, a power of two; otherwise a cell touching a query's square only at its edge
    /// may be left out, which holds nothing closer than the square's half-side).
    inv_cell: f64,
    cols: usize,
    rows: usize,
    /// The entries of cell `k` (row-major) are `entries[starts[k]..starts[k + 1]]`.
    entries: Vec<Entry>,
    starts: Vec<u32>,
}

impl<'a> SegmentGrid<'a> {
    /// The grid over an image of `width` x `height` with `cell`-pixel cells.
    pub fn new(segments: &'a [Segment], width: u32, height: u32, cell: f64) -> Self {
        let cols = ((width as f64 / cell).ceil() as usize).max(1);
        let rows = ((height as f64 / cell).ceil() as usize).max(1);
        let clampc = |v: f64, n: usize| ((v / cell).floor().max(0.0) as usize).min(n - 1);
        // (cell, segment) for every cell a segment passes through.
        let mut keyed: Vec<(u32, u32)> = Vec::new();
        for (i, s) in segments.iter().enumerate() {
            let (x0, x1) = (
                clampc(s.a[0].min(s.b[0]), cols),
                clampc(s.a[0].max(s.b[0]), cols),
            );
            let (y0, y1) = (
                clampc(s.a[1].min(s.b[1]), rows),
                clampc(s.a[1].max(s.b[1]), rows),
            );
            // Only the cells the segment passes through (its distance to the cell's centre
            // within half the cell's diagonal): a long diagonal segment is not listed in the
            // far corners of its box, which `near` would otherwise visit for nothing.
            let reach = cell * std::f64::consts::FRAC_1_SQRT_2;
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    let c = [(cx as f64 + 0.5) * cell, (cy as f64 + 0.5) * cell];
                    if crate::centers::point_segment_distance(c, s) <= reach {
                        keyed.push(((cy * cols + cx) as u32, i as u32));
                    }
                }
            }
        }
        keyed.sort_unstable();
        let nkeys = cols * rows;
        let mut starts = vec![0u32; nkeys + 1];
        for &(k, _) in &keyed {
            starts[k as usize + 1] += 1;
        }
        for k in 0..nkeys {
            starts[k + 1] += starts[k];
        }
        let entries = keyed
            .iter()
            .map(|&(_, i)| {
                let s = &segments[i as usize];
                let d = [s.b[0] - s.a[0], s.b[1] - s.a[1]];
                Entry {
                    a: s.a,
                    d,
                    l2: d[0] * d[0] + d[1] * d[1],
                    u: s.direction(),
                    w: 1.0,
                    index: i,
                }
            })
            .collect();
        SegmentGrid {
            segments,
            inv_cell: 1.0 / cell,
            cols,
            rows,
            entries,
            starts,
        }
    }

    /// Weighs each segment's support by its edge strength to the power `gamma` (0: all
    /// count alike): a strong boundary backs an outline more than faint texture does. The
    /// strength is taken relative to the frame's strong edges: the `reference` quantile of
    /// the segments' strengths counts as full (0: strengths as they are), so that a
    /// low-contrast image, or a Canny edge map's gradient scale, does not lower every score
    /// of the frame against other frames.
    pub fn with_strength_weights(mut self, gamma: f64, reference: f64) -> Self {
        let mut s: Vec<f64> = self.segments.iter().map(|s| s.strength).collect();
        let full = if s.is_empty() || reference <= 0.0 {
            1.0
        } else {
            let k = ((s.len() - 1) as f64 * reference.min(1.0)).round() as usize;
            *s.select_nth_unstable_by(k, f64::total_cmp).1
        };
        let full = if full > 0.0 { full } else { 1.0 };
        let weights: Vec<f64> = self
            .segments
            .iter()
            .map(|s| (s.strength / full).clamp(0.0, 1.0).powf(gamma))
            .collect();
        for e in &mut self.entries {
            e.w = weights[e.index as usize];
        }
        self
    }

    /// The cells within `radius` of `q`: columns `x0..x1`, rows `y0..y1` (half-open; empty
    /// when `q` is that far off the grid).
    fn cells_near(&self, q: [f64; 2], radius: f64) -> (usize, usize, usize, usize) {
        // `floor` by truncation: both ends are clamped at 0 first.
        let lo = |v: f64, n: usize| {
            let c = (v - radius) * self.inv_cell;
            if c > 0.0 { trunc_index(c).min(n) } else { 0 }
        };
        let hi = |v: f64, n: usize| {
            let c = (v + radius) * self.inv_cell;
            if c >= 0.0 {
                (trunc_index(c) + 1).min(n)
            } else {
                0
            }
        };
        let (x0, x1) = (lo(q[0], self.cols), hi(q[0], self.cols));
        let (y0, y1) = (lo(q[1], self.rows), hi(q[1], self.rows));
        if x0 >= x1 || y0 >= y1 {
            (0, 0, 0, 0)
        } else {
            (x0, x1, y0, y1)
        }
    }

    /// The entries of the cells within `radius` of `q`, row by row (a segment may come more
    /// than once: once per cell it passes through).
    fn entries_near(&self, q: [f64; 2], radius: f64) -> impl Iterator<Item = &Entry> {
        let (x0, x1, y0, y1) = self.cells_near(q, radius);
        // The cells of one row are contiguous in `entries`.
        (y0..y1).flat_map(move |cy| {
            let k = cy * self.cols;
            &self.entries[self.starts[k + x0] as usize..self.starts[k + x1] as usize]
        })
    }

    /// Calls `f` with every segment whose box cell lies within `radius` of `q` (a segment may
    /// come more than once).
    pub fn near(&self, q: [f64; 2], radius: f64, mut f: impl FnMut(usize)) {
        self.entries_near(q, radius)
            .for_each(|e| f(e.index as usize));
    }

    /// Support of one point with unit tangent `t`: `max(0, 1 − d/τ)` over segments within
    /// `τ` whose orientation differs by less than the angle whose sine is `sin_tol`.
    pub fn point_support(&self, q: [f64; 2], t: [f64; 2], tau: f64, sin_tol: f64) -> f64 {
        self.entries_near(q, tau)
            .filter(|e| !e.turned(t, sin_tol))
            .fold(0.0, |best: f64, e| best.max(e.support(q, tau)))
    }

    /// [`SegmentGrid::point_support`] of `q` for each of the unit tangents `ts`, the cells'
    /// segments gathered, and each one's distance taken, once for all of them (the same
    /// values, bit for bit).
    pub fn point_supports<const N: usize>(
        &self,
        q: [f64; 2],
        ts: &[[f64; 2]; N],
        tau: f64,
        sin_tol: f64,
    ) -> [f64; N] {
        let mut best = [0.0f64; N];
        for e in self.entries_near(q, tau) {
            let mut support = None;
            for (b, &t) in best.iter_mut().zip(ts) {
                if !e.turned(t, sin_tol) {
                    *b = b.max(*support.get_or_insert_with(|| e.support(q, tau)));
                }
            }
        }
        best
    }

    /// Calls `f` with every segment that backs a point `q` with unit tangent `t`: within
    /// `tau` of it, orientation within the tolerance (a segment may come more than once).
    pub fn backing(
        &self,
        q: [f64; 2],
        t: [f64; 2],
        tau: f64,
        sin_tol: f64,
        mut f: impl FnMut(usize),
    ) {
        self.entries_near(q, tau)
            .filter(|e| !e.turned(t, sin_tol) && e.distance(q) <= tau)
            .for_each(|e| f(e.index as usize));
    }

    /// The segments in the cells within `radius` of `q` whose orientation is within the
    /// tolerance of the unit tangent `t`, each once.
    fn oriented_near(&self, q: [f64; 2], t: [f64; 2], radius: f64, sin_tol: f64) -> Vec<&Entry> {
        let mut near: Vec<&Entry> = self
            .entries_near(q, radius)
            .filter(|e| !e.turned(t, sin_tol))
            .collect();
        near.sort_unstable_by_key(|e| e.index);
        near.dedup_by_key(|e| e.index);
        near
    }

    /// [`SegmentGrid::point_support`] of `q + off` for each of `offsets`, into `out`: the
    /// segments near all of them are gathered, and their orientation tested, once.
    pub fn shifted_supports(
        &self,
        q: [f64; 2],
        t: [f64; 2],
        tau: f64,
        sin_tol: f64,
        offsets: &[[f64; 2]],
        out: &mut [f64],
    ) {
        let reach = offsets
            .iter()
            .map(|o| o[0].abs().max(o[1].abs()))
            .fold(0.0, f64::max);
        let near = self.oriented_near(q, t, tau + reach, sin_tol);
        for (o, slot) in offsets.iter().zip(out.iter_mut()) {
            let x = [q[0] + o[0], q[1] + o[1]];
            // The same maximum as a query at `x`: segments beyond `tau` add nothing.
            *slot = near
                .iter()
                .fold(0.0, |best: f64, e| best.max(e.support(x, tau)));
        }
    }

    /// [`SegmentGrid::point_support`] of `q + o_j ν` for `o_j = (j − k) step`, `j` in
    /// `0..out.len()` (`ν` a unit normal of the tangent `t`), into `out`: the same values as
    /// a query at each of those points, with each segment tried only at the offsets where
    /// its line lies within `tau` (the distance to a segment is at least that to its line,
    /// which changes linearly along `ν`).
    #[allow(clippy::too_many_arguments)]
    pub fn normal_supports(
        &self,
        q: [f64; 2],
        t: [f64; 2],
        tau: f64,
        sin_tol: f64,
        nu: [f64; 2],
        step: f64,
        k: usize,
        out: &mut [f64],
    ) {
        let m = out.len();
        out.iter_mut().for_each(|v| *v = 0.0);
        if m == 0 {
            return;
        }
        // The largest offset's reach along x or y (`|j − k|` is largest at an end).
        let reach = (k.max((m - 1).saturating_sub(k)) as f64 * step) * nu[0].abs().max(nu[1].abs());
        let near = self.oriented_near(q, t, tau + reach, sin_tol);
        let at = |j: usize| {
            let o = (j as f64 - k as f64) * step;
            [q[0] + nu[0] * o, q[1] + nu[1] * o]
        };
        for e in near {
            // Signed distance to the segment's line at offset o: s0 + o rate.
            let n = [-e.u[1], e.u[0]];
            let s0 = (q[0] - e.a[0]) * n[0] + (q[1] - e.a[1]) * n[1];
            let rate = (nu[0] * n[0] + nu[1] * n[1]) * step;
            let (lo, hi) = if rate.abs() > 1e-12 {
                // |s0 + (j − k) rate| <= tau, with a hair of slack for rounding.
                let (a, b) = ((-tau - s0) / rate, (tau - s0) / rate);
                let (a, b) = (a.min(b), a.max(b));
                let lo = (a + k as f64 - 1e-6).ceil().max(0.0);
                let hi = (b + k as f64 + 1e-6).floor().min((m - 1) as f64);
                if lo > hi {
                    continue;
                }
                (lo as usize, hi as usize)
            } else if s0.abs() <= tau * (1.0 + 1e-9) {
                (0, m - 1)
            } else {
                continue;
            };
            for (j, slot) in out.iter_mut().enumerate().take(hi + 1).skip(lo) {
                *slot = slot.max(e.support(at(j), tau));
            }
        }
    }
}

impl Entry {
    /// Whether the segment's orientation differs from the unit tangent `t` by more than the
    /// angle whose sine is `sin_tol`.
    #[inline]
    fn turned(&self, t: [f64; 2], sin_tol: f64) -> bool {
        (t[0] * self.u[1] - t[1] * self.u[0]).abs() > sin_tol
    }

    /// `(1 − d/τ) w`, `d` the distance from `q` to the segment (negative beyond `τ`).
    #[inline]
    fn support(&self, q: [f64; 2], tau: f64) -> f64 {
        (1.0 - self.distance(q) / tau) * self.w
    }

    /// Distance from `q` to the segment.
    #[inline]
    fn distance(&self, q: [f64; 2]) -> f64 {
        // `centers::point_segment_distance`, on the stored `b − a`.
        let p = [q[0] - self.a[0], q[1] - self.a[1]];
        let s = if self.l2 > 0.0 {
            ((p[0] * self.d[0] + p[1] * self.d[1]) / self.l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let r = [
            q[0] - (self.a[0] + s * self.d[0]),
            q[1] - (self.a[1] + s * self.d[1]),
        ];
        (r[0] * r[0] + r[1] * r[1]).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strengths_count_relative_to_the_frames_strong_edges() {
        let seg = |x: f64, strength: f64| Segment {
            strength,
            ..Segment::new([x, 0.0], [x, 100.0])
        };
        // The same frame at two contrasts: relative weights agree, absolute ones do not.
        let bright: Vec<Segment> = (0..10).map(|i| seg(10.0 * i as f64, 0.8)).collect();
        let faint: Vec<Segment> = (0..10).map(|i| seg(10.0 * i as f64, 0.2)).collect();
        let support = |segs: &[Segment], reference: f64| {
            SegmentGrid::new(segs, 100, 100, 16.0)
                .with_strength_weights(0.5, reference)
                .point_support([30.0, 50.0], [0.0, 1.0], 4.0, 0.5)
        };
        assert!((support(&bright, 0.9) - 1.0).abs() < 1e-12);
        assert!((support(&faint, 0.9) - 1.0).abs() < 1e-12);
        assert!((support(&faint, 0.0) - 0.2f64.sqrt()).abs() < 1e-12);
        // A faint segment among strong ones still counts less.
        let mut mixed = bright.clone();
        mixed[3].strength = 0.2;
        assert!((support(&mixed, 0.9) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_grid_lists_a_segment_only_where_it_passes_and_misses_no_support() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let pt = |rng: &mut rand_chacha::ChaCha8Rng| {
            [rng.random_range(0.0..320.0), rng.random_range(0.0..240.0)]
        };
        let segs: Vec<Segment> = (0..60)
            .map(|_| Segment::new(pt(&mut rng), pt(&mut rng)))
            .collect();
        let grid = SegmentGrid::new(&segs, 320, 240, 16.0);
        // A long diagonal is not listed in the far corners of its box.
        let diagonal = [Segment::new([0.0, 0.0], [319.0, 239.0])];
        let g = SegmentGrid::new(&diagonal, 320, 240, 16.0);
        let listed = g.entries.len();
        assert!(listed < 3 * g.cols, "{listed} of {} cells", g.cols * g.rows);
        // Every query agrees with the brute-force maximum over all segments.
        for _ in 0..2000 {
            let q = pt(&mut rng);
            let a: f64 = rng.random_range(0.0..std::f64::consts::PI);
            let t = [a.cos(), a.sin()];
            let tau = rng.random_range(1.5..20.0);
            let brute = segs
                .iter()
                .filter(|s| {
                    let d = s.direction();
                    (t[0] * d[1] - t[1] * d[0]).abs() <= 0.5
                })
                .map(|s| 1.0 - crate::centers::point_segment_distance(q, s) / tau)
                .fold(0.0, f64::max);
            assert_eq!(grid.point_support(q, t, tau, 0.5), brute, "at {q:?}");
            // Several tangents at once: each one's own query, bit for bit.
            let ts = [t, [-t[1], t[0]], [1.0, 0.0], [0.0, 1.0]];
            let many = grid.point_supports(q, &ts, tau, 0.5);
            for (t, got) in ts.iter().zip(many) {
                assert_eq!(got, grid.point_support(q, *t, tau, 0.5), "at {q:?}, {t:?}");
            }
            // Shifted queries gather once and agree with one query per shift, bit for bit.
            let offsets: Vec<[f64; 2]> = (0..9)
                .map(|_| [rng.random_range(-12.0..12.0), rng.random_range(-12.0..12.0)])
                .collect();
            let mut out = vec![f64::NAN; offsets.len()];
            grid.shifted_supports(q, t, tau, 0.5, &offsets, &mut out);
            for (o, got) in offsets.iter().zip(&out) {
                let x = [q[0] + o[0], q[1] + o[1]];
                assert_eq!(*got, grid.point_support(x, t, tau, 0.5), "at {x:?}");
            }
            // Offsets along the normal: each segment tried only where its line is near,
            // the same values bit for bit.
            let nu = [-t[1], t[0]];
            let step = rng.random_range(0.2..3.0);
            let k = rng.random_range(0..12usize);
            let mut out = vec![f64::NAN; k + rng.random_range(1..12usize)];
            grid.normal_supports(q, t, tau, 0.5, nu, step, k, &mut out);
            for (j, got) in out.iter().enumerate() {
                let o = (j as f64 - k as f64) * step;
                let x = [q[0] + nu[0] * o, q[1] + nu[1] * o];
                assert_eq!(*got, grid.point_support(x, t, tau, 0.5), "at {x:?}");
            }
        }
    }
}
