//! Placements voted for by center points (beyond the paper): a generalised Hough transform
//! over the model's skeleton paths.
//!
//! The paper starts its walk at one end of a path and leaves open where. A center point `c`
//! with radius `r` and local axis direction `a` could be any point `k` of any model path
//! whose maximal disk fits at some scale: `s = r / R_k`, rotation `θ = a − φ_k` (φ_k the
//! path's direction at `k`, either sign of the axis, `|θ| ≤ max_rotation`). Each such
//! reading places the model's box centre at `c + s R(θ) (m_ref − m_k)`. On the object, the
//! readings of its many center points agree; in clutter they scatter. The peaks of these
//! votes, binned in position (relative to the placed size) and log-scale, are placements
//! that whole stretches of the skeleton agree on: seeds for the particle filter that do not
//! depend on a single symmetric pair being present at the start point.

use rustc_hash::FxHashMap as HashMap;

use super::verify::Placement;
use crate::centers::{CenterPoint, floor_i64};
use crate::model::ShapeModel;
use crate::params::Params;

/// One model path point as a voter reads it: offset to the reference point, radius, angle.
struct Reading {
    /// `m_ref − m_k` (model pixels).
    offset: [f64; 2],
    r: f64,
    /// `ln r`.
    ln_r: f64,
    /// `(cos φ_k, sin φ_k)`, φ_k the path's direction at the point.
    u: [f64; 2],
}

/// Sums of the votes that fell in one bin.
#[derive(Debug, Clone, Copy, Default)]
struct Bin {
    w: f64,
    x: f64,
    y: f64,
    ls: f64,
    sin: f64,
    cos: f64,
}

/// Vote bins keyed `(scale bin, x cell, y cell)`: a dense array per scale bin over the cells
/// its votes can reach, and a map for any vote outside them (none is lost).
struct Bins<T> {
    /// Scale bins with a dense layer: `sb0..sb0 + layers.len()`.
    sb0: i64,
    /// Per layer: first x and y cell, width and height in cells, offset into `cells`.
    layers: Vec<(i64, i64, i64, i64, usize)>,
    cells: Vec<Option<T>>,
    outside: HashMap<(i64, i64, i64), T>,
}

/// Most cells of one dense layer. With the default scale range a layer has some 10^4 cells
/// whatever the image's size (the smallest cell is a fixed share of the image's height); a
/// tiny `scale_min` would ask for far more, and such a layer's votes go to the map instead.
const MAX_LAYER_CELLS: i64 = 1 << 20;

impl<T: Copy> Bins<T> {
    /// Layers for the scale bins `sbs`, each over the cells `[x0, x1] x [y0, y1]` that
    /// `bounds` gives it (none when that is over [`MAX_LAYER_CELLS`]).
    fn new(sbs: std::ops::Range<i64>, bounds: impl Fn(i64) -> [i64; 4]) -> Self {
        let mut layers = Vec::new();
        let mut n = 0usize;
        for sb in sbs.clone() {
            let [x0, x1, y0, y1] = bounds(sb);
            let (w, h) = ((x1 - x0 + 1).max(0), (y1 - y0 + 1).max(0));
            let (w, h) = if w.saturating_mul(h) > MAX_LAYER_CELLS {
                (0, 0)
            } else {
                (w, h)
            };
            layers.push((x0, y0, w, h, n));
            n += (w * h) as usize;
        }
        Bins {
            sb0: sbs.start,
            layers,
            cells: vec![None; n],
            outside: HashMap::default(),
        }
    }

    /// The same layers, empty, holding another type.
    fn like<U: Copy>(&self) -> Bins<U> {
        Bins {
            sb0: self.sb0,
            layers: self.layers.clone(),
            cells: vec![None; self.cells.len()],
            outside: HashMap::default(),
        }
    }

    /// Index of `k` in `cells`, when it lies in a layer.
    fn index(&self, k: (i64, i64, i64)) -> Option<usize> {
        let l = usize::try_from(k.0 - self.sb0).ok()?;
        let &(x0, y0, w, h, at) = self.layers.get(l)?;
        let (dx, dy) = (k.1 - x0, k.2 - y0);
        ((0..w).contains(&dx) && (0..h).contains(&dy)).then(|| at + (dy * w + dx) as usize)
    }

    fn get(&self, k: (i64, i64, i64)) -> Option<T> {
        match self.index(k) {
            Some(i) => self.cells[i],
            None => self.outside.get(&k).copied(),
        }
    }

    fn set(&mut self, k: (i64, i64, i64), v: T) {
        match self.index(k) {
            Some(i) => self.cells[i] = Some(v),
            None => {
                self.outside.insert(k, v);
            }
        }
    }

    /// Every key holding a value (in no particular order).
    fn keys(&self) -> Vec<(i64, i64, i64)> {
        let mut out: Vec<(i64, i64, i64)> = self.outside.keys().copied().collect();
        for (l, &(x0, y0, w, h, at)) in self.layers.iter().enumerate() {
            let sb = self.sb0 + l as i64;
            for (i, c) in self.cells[at..at + (w * h) as usize].iter().enumerate() {
                if c.is_some() {
                    let i = i as i64;
                    out.push((sb, x0 + i % w, y0 + i / w));
                }
            }
        }
        out
    }
}

impl Bins<Bin> {
    /// The bin at `k`, empty when new.
    fn entry(&mut self, k: (i64, i64, i64)) -> &mut Bin {
        match self.index(k) {
            Some(i) => self.cells[i].get_or_insert_with(Bin::default),
            None => self.outside.entry(k).or_default(),
        }
    }
}

/// The rotations `θ` a reading implies from a center (`θ = axis − φ_k`, or `θ + π` the
/// other way along the axis) that lie within `|θ| ≤ max_rotation`, as `(sin θ, cos θ)`:
/// from the two unit directions' cross and dot products, with no angle and no trigonometry
/// per vote. `θ` within the bound is `cos θ ≥ cos_max` (`cos_max = cos(max_rotation)`); the
/// other way negates both sine and cosine. Calls `f` for each (at most one below a right
/// angle).
#[inline]
fn rotations(axis: [f64; 2], u: [f64; 2], cos_max: f64, mut f: impl FnMut(f64, f64)) {
    let cs = axis[0] * u[0] + axis[1] * u[1];
    if cs.abs() < cos_max {
        return;
    }
    let sn = axis[1] * u[0] - axis[0] * u[1];
    if cs >= cos_max {
        f(sn, cs);
    }
    if -cs >= cos_max {
        f(-sn, -cs);
    }
}

/// Center axes are bucketed by orientation (mod π) into this many buckets of equal width.
const AXIS_BUCKETS: usize = 32;

/// For each bucket of center-axis orientations, the readings whose direction can lie within
/// `max_rotation` of an axis in it ([`rotations`] passes no other), in their own order, so
/// that a center's votes are cast as they would be over all readings: the same bins, summed
/// in the same order.
struct ByAxis {
    /// The readings of bucket `b` are `reads[starts[b]..starts[b + 1]]`.
    starts: Vec<u32>,
    reads: Vec<u32>,
}

impl ByAxis {
    /// The buckets over `readings` (from a right angle on, each lists every reading: two
    /// orientations are never more than a right angle apart).
    fn of(readings: &[Reading], max_rot: f64) -> Self {
        use std::f64::consts::PI;
        let w = PI / AXIS_BUCKETS as f64;
        // An axis lies within w/2 of its bucket's middle, so a reading within `max_rot` of
        // it lies within `max_rot + w/2` of the middle; the margin covers rounding (each
        // vote is still decided by `rotations`).
        let reach = max_rot + 0.5 * w + 1e-6;
        let phis: Vec<f64> = readings
            .iter()
            .map(|rd| rd.u[1].atan2(rd.u[0]).rem_euclid(PI))
            .collect();
        let mut starts = vec![0u32];
        let mut reads = Vec::new();
        for b in 0..AXIS_BUCKETS {
            let mid = (b as f64 + 0.5) * w;
            for (i, &phi) in phis.iter().enumerate() {
                // Distance between the two orientations, mod π.
                let d = (phi - mid).rem_euclid(PI);
                if d.min(PI - d) <= reach {
                    reads.push(i as u32);
                }
            }
            starts.push(reads.len() as u32);
        }
        ByAxis { starts, reads }
    }

    /// The readings a center with unit axis `axis` can vote through.
    fn for_axis(&self, axis: [f64; 2]) -> &[u32] {
        use std::f64::consts::PI;
        let a = axis[1].atan2(axis[0]).rem_euclid(PI);
        let b = ((a * (AXIS_BUCKETS as f64 / PI)) as usize).min(AXIS_BUCKETS - 1);
        &self.reads[self.starts[b] as usize..self.starts[b + 1] as usize]
    }
}

fn readings(model: &ShapeModel) -> Vec<Reading> {
    let mref = [model.width / 2.0, model.height / 2.0];
    let mut out = Vec::new();
    for path in &model.paths {
        let pts = &path.points;
        let n = pts.len();
        if n < 3 {
            continue;
        }
        for k in 1..n - 1 {
            let (a, b) = (pts[k - 1], pts[k + 1]);
            let phi = (b.y - a.y).atan2(b.x - a.x);
            out.push(Reading {
                offset: [mref[0] - pts[k].x, mref[1] - pts[k].y],
                r: pts[k].r.max(1e-6),
                ln_r: pts[k].r.max(1e-6).ln(),
                u: [phi.cos(), phi.sin()],
            });
        }
    }
    out
}

/// The `n` strongest placements of `model` the center points vote for, strongest first,
/// each a local maximum of the vote sums over its 3x3x3 neighbourhood of bins. `range` is
/// the scale range (image pixels per model pixel).
pub fn placements(
    centers: &[CenterPoint],
    model: &ShapeModel,
    range: [f64; 2],
    p: &Params,
    n: usize,
) -> Vec<Placement> {
    if n == 0 || centers.is_empty() {
        return Vec::new();
    }
    let d = &p.detection;
    let max_rot = p.filter.max_rotation_deg.to_radians();
    let cos_max = max_rot.min(std::f64::consts::PI).cos();
    let reads = readings(model);
    let by_axis = ByAxis::of(&reads, max_rot);
    let lstep = d.vote_scale_step.ln();
    let l0 = range[0].max(1e-9).ln();
    // Position bins are `vote_cell` of the placed model's height at the bin's scale.
    let cell_at = |sb: i64| d.vote_cell * model.height * (l0 + (sb as f64 + 0.5) * lstep).exp();
    // The cell of every scale bin the range spans, computed once (not once per vote).
    let top = ((range[1].max(1e-9).ln() - l0) / lstep).floor().max(0.0) as i64 + 1;
    let cells: Vec<f64> = (0..=top).map(cell_at).collect();
    let inv_cells: Vec<f64> = cells.iter().map(|c| 1.0 / c).collect();
    let inv_cell_of = |sb: i64| match usize::try_from(sb).ok().and_then(|i| inv_cells.get(i)) {
        Some(&c) => c,
        None => 1.0 / cell_at(sb),
    };
    // Each scale bin's position bins over the area its votes can reach (the centers' box
    // grown by the farthest reading at the bin's largest scale), as one dense array.
    let omax = reads
        .iter()
        .map(|rd| rd.offset[0].hypot(rd.offset[1]))
        .fold(0.0, f64::max);
    let mut lo_pos = [f64::INFINITY; 2];
    let mut hi_pos = [f64::NEG_INFINITY; 2];
    for c in centers {
        for k in 0..2 {
            lo_pos[k] = lo_pos[k].min(c.pos[k]);
            hi_pos[k] = hi_pos[k].max(c.pos[k]);
        }
    }
    let mut bins = Bins::new(-1..top + 2, |sb| {
        let inv = inv_cell_of(sb);
        let reach = (l0 + (sb + 1) as f64 * lstep).exp() * omax;
        let key = |v: f64| floor_i64(v * inv);
        [
            key(lo_pos[0] - reach) - 1,
            key(hi_pos[0] + reach) + 1,
            key(lo_pos[1] - reach) - 1,
            key(hi_pos[1] + reach) + 1,
        ]
    });
    for c in centers {
        // A zero radius (ln = −∞) never gets to vote: its scale is below the range.
        let ln_r = c.r.ln();
        for rd in by_axis.for_axis(c.axis).iter().map(|&i| &reads[i as usize]) {
            let s = c.r / rd.r;
            if s < range[0] || s > range[1] {
                continue;
            }
            let o = rd.offset;
            rotations(c.axis, rd.u, cos_max, |sn, cs| {
                let ls = ln_r - rd.ln_r;
                let sb = floor_i64((ls - l0) / lstep);
                let inv_cell = inv_cell_of(sb);
                let x = c.pos[0] + s * (cs * o[0] - sn * o[1]);
                let y = c.pos[1] + s * (sn * o[0] + cs * o[1]);
                let key = (sb, floor_i64(x * inv_cell), floor_i64(y * inv_cell));
                let b = bins.entry(key);
                b.w += 1.0;
                b.x += x;
                b.y += y;
                b.ls += ls;
                b.sin += sn;
                b.cos += cs;
            });
        }
    }
    strongest(&bins, model, n)
}

/// The `n` strongest peaks of the `bins`' vote sums over their 3x3x3 neighbourhoods (a bin
/// is a peak when no neighbour's sum is larger; ties by key), strongest first, each as the
/// placement of `model` its neighbourhood's votes average to.
fn strongest(bins: &Bins<Bin>, model: &ShapeModel, n: usize) -> Vec<Placement> {
    // Neighbourhood sums; a bin is a peak when no neighbour's sum is larger (ties: by key).
    let neighbourhood = |k: (i64, i64, i64)| {
        let mut acc = Bin::default();
        for ds in -1..=1 {
            for dx in -1..=1 {
                for dy in -1..=1 {
                    if let Some(b) = bins.get((k.0 + ds, k.1 + dx, k.2 + dy)) {
                        acc.w += b.w;
                        acc.x += b.x;
                        acc.y += b.y;
                        acc.ls += b.ls;
                        acc.sin += b.sin;
                        acc.cos += b.cos;
                    }
                }
            }
        }
        acc
    };
    let mut keys = bins.keys();
    keys.sort_unstable();
    let sums: Vec<Bin> = keys.iter().map(|&k| neighbourhood(k)).collect();
    // The neighbourhood sum's weight of every voted bin, where the peak test reads it.
    let mut sum_w: Bins<f64> = bins.like();
    for (&k, b) in keys.iter().zip(&sums) {
        sum_w.set(k, b.w);
    }
    let mut peaks: Vec<((i64, i64, i64), Bin)> = keys
        .iter()
        .zip(&sums)
        .filter(|&(&k, b)| {
            let w = b.w;
            (-1..=1).all(|ds| {
                (-1..=1).all(|dx| {
                    (-1..=1).all(|dy| {
                        let q = (k.0 + ds, k.1 + dx, k.2 + dy);
                        q == k || sum_w.get(q).is_none_or(|bw| bw < w || (bw == w && q > k))
                    })
                })
            })
        })
        .map(|(&k, &b)| (k, b))
        .collect();
    peaks.sort_by(|a, b| b.1.w.total_cmp(&a.1.w).then(a.0.cmp(&b.0)));
    let mref = [model.width / 2.0, model.height / 2.0];
    peaks
        .into_iter()
        .take(n)
        .map(|(_, b)| {
            let scale = (b.ls / b.w).exp();
            let theta = b.sin.atan2(b.cos);
            let mut pl = Placement {
                t: [0.0, 0.0],
                scale,
                aspect: 1.0,
                theta,
            };
            let v = pl.apply(mref);
            pl.t = [b.x / b.w - v[0], b.y / b.w - v[1]];
            pl
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::detect::wrap;
    use super::*;
    use crate::centers::{self, RadiusRange};
    use crate::model;

    /// The rotations from the two directions' dot and cross products are the wrapped-angle
    /// test's, either way along the axis, with `(sin θ, cos θ)` of the angle it wraps.
    #[test]
    fn rotations_are_the_wrapped_angles_within_the_bound() {
        for max_deg in [5.0f64, 30.0, 60.0, 89.0, 120.0] {
            let max_rot = max_deg.to_radians();
            let (mut kept, mut out, mut both) = (0, 0, 0);
            for i in 0..3600 {
                let axis =
                    -std::f64::consts::PI + (i as f64 + 0.5) * std::f64::consts::TAU / 3600.0;
                // Readings just inside and just outside the bound either way, and spread around.
                for phi in [
                    axis - max_rot * (1.0 - 1e-6),
                    axis - max_rot * (1.0 + 1e-6),
                    axis + std::f64::consts::PI + max_rot * (1.0 - 1e-6),
                    axis + std::f64::consts::PI + max_rot * (1.0 + 1e-6),
                    0.3 * i as f64,
                ] {
                    let want: Vec<f64> = [0.0, std::f64::consts::PI]
                        .iter()
                        .map(|flip| wrap(axis + flip - phi))
                        .filter(|t| t.abs() <= max_rot)
                        .collect();
                    let mut got = Vec::new();
                    rotations(
                        [axis.cos(), axis.sin()],
                        [phi.cos(), phi.sin()],
                        max_rot.cos(),
                        |sn, cs| got.push((sn, cs)),
                    );
                    assert_eq!(got.len(), want.len(), "axis {axis}, phi {phi}, {max_deg}°");
                    for (t, (sn, cs)) in want.iter().zip(&got) {
                        assert!((t.sin() - sn).abs() < 1e-12 && (t.cos() - cs).abs() < 1e-12);
                    }
                    match want.len() {
                        0 => out += 1,
                        1 => kept += 1,
                        _ => both += 1,
                    }
                }
            }
            // Below a right angle some readings are out and none in both ways; from it on,
            // every reading is in one way at least, and some both ways.
            let (a, b) = if max_deg < 90.0 {
                (out, both)
            } else {
                (both, out)
            };
            assert!(
                kept > 0 && a > 0 && b == 0,
                "{max_deg}°: {kept} one way, {both} both, {out} out"
            );
        }
    }

    /// Bins inside a layer and outside every layer (another scale bin, or beyond a layer's
    /// cells) hold their values alike, and the keys list each voted bin once.
    #[test]
    fn vote_bins_keep_every_vote_inside_and_outside_their_layers() {
        // Scale bins 0 and 1; layer 0 over cells x 2..=4, y -1..=0; layer 1 over none.
        let mut bins: Bins<Bin> = Bins::new(0..2, |sb| {
            if sb == 0 {
                [2, 4, -1, 0]
            } else {
                [0, -1, 0, -1]
            }
        });
        let keys = [
            (0, 2, -1),
            (0, 4, 0),
            (0, 5, 0),
            (1, 0, 0),
            (-3, 2, -1),
            (0, 3, -1),
        ];
        for (n, &k) in keys.iter().enumerate() {
            for _ in 0..=n {
                bins.entry(k).w += 1.0;
            }
        }
        for (n, &k) in keys.iter().enumerate() {
            assert_eq!(bins.get(k).map(|b| b.w), Some(n as f64 + 1.0), "{k:?}");
        }
        assert!(bins.get((0, 3, 0)).is_none() && bins.get((2, 0, 0)).is_none());
        let mut got = bins.keys();
        got.sort_unstable();
        let mut want = keys.to_vec();
        want.sort_unstable();
        assert_eq!(got, want);
        let mut w: Bins<f64> = bins.like();
        assert!(w.keys().is_empty());
        w.set((0, 5, 0), 2.5);
        w.set((0, 4, 0), 1.5);
        assert_eq!(
            (w.get((0, 5, 0)), w.get((0, 4, 0)), w.get((0, 2, -1))),
            (Some(2.5), Some(1.5), None)
        );
        // A layer larger than the bound is not allocated; its votes are kept all the same.
        let mut big: Bins<Bin> = Bins::new(0..1, |_| [0, 1 << 11, 0, 1 << 11]);
        assert!(big.cells.is_empty());
        big.entry((0, 7, 9)).w += 2.0;
        assert_eq!(big.get((0, 7, 9)).map(|b| b.w), Some(2.0));
        assert_eq!(big.keys(), vec![(0, 7, 9)]);
    }

    /// A center's axis bucket lists, in their own order, every reading [`rotations`] lets it
    /// vote through (so its votes are cast as over all readings), and leaves most others out.
    #[test]
    fn axis_buckets_hold_every_reading_a_center_votes_through() {
        let p = Params::default();
        for name in ["bottle", "mug"] {
            let m = model::build_builtin(name, &p.model).unwrap();
            let reads = readings(&m);
            for max_deg in [5.0f64, 30.0, 60.0] {
                let max_rot = max_deg.to_radians();
                let by = ByAxis::of(&reads, max_rot);
                let mut listed = 0;
                // Axes spread round the circle, and either side of every bucket's border.
                let w = std::f64::consts::PI / AXIS_BUCKETS as f64;
                let borders = (0..2 * AXIS_BUCKETS)
                    .flat_map(|b| [-1e-12, 0.0, 1e-12].map(|e| b as f64 * w + e));
                for a in (0..3600)
                    .map(|i| i as f64 * 0.1f64.to_radians())
                    .chain(borders)
                {
                    let axis = [a.cos(), a.sin()];
                    let some = by.for_axis(axis);
                    assert!(
                        some.windows(2).all(|p| p[0] < p[1]),
                        "in the readings' order"
                    );
                    listed += some.len();
                    for (i, rd) in reads.iter().enumerate() {
                        let mut votes = 0;
                        rotations(axis, rd.u, max_rot.cos(), |_, _| votes += 1);
                        assert!(
                            votes == 0 || some.contains(&(i as u32)),
                            "{name}, {max_deg}°: axis {a} misses reading {i}"
                        );
                    }
                }
                let n = 3600 + 6 * AXIS_BUCKETS;
                let share = listed as f64 / (n * reads.len()) as f64;
                let bound = 2.0 * (max_rot + w) / std::f64::consts::PI;
                assert!(
                    share <= bound,
                    "{name}, {max_deg}°: {share} of the readings listed"
                );
            }
            // From a right angle on every reading can pass: every bucket lists them all.
            let all: Vec<u32> = (0..reads.len() as u32).collect();
            let wide = ByAxis::of(&reads, 89f64.to_radians());
            for b in 0..AXIS_BUCKETS {
                let a = (b as f64 + 0.5) * std::f64::consts::PI / AXIS_BUCKETS as f64;
                assert_eq!(wide.for_axis([a.cos(), a.sin()]), &all[..], "bucket {b}");
            }
        }
    }

    /// Center points of the model's own outline, drawn as segments at a known placement,
    /// vote for that placement first.
    #[test]
    fn the_outline_votes_for_its_own_placement() {
        let p = Params::default();
        let m = model::build_builtin("bottle", &p.model).unwrap();
        let truth = Placement {
            t: [120.0, 40.0],
            scale: 0.8,
            aspect: 1.0,
            theta: 0.1,
        };
        let segs = super::super::verify::placed_outline_segments(&m, &truth);
        let cps = centers::generate(
            &segs,
            &p.centers,
            RadiusRange {
                min: 2.0,
                max: 200.0,
            },
        );
        assert!(!cps.is_empty());
        let best = placements(&cps, &m, [0.2, 3.0], &p, 3);
        assert!(!best.is_empty());
        let mref = [m.width / 2.0, m.height / 2.0];
        let (want, got) = (truth.apply(mref), best[0].apply(mref));
        let size = truth.scale * m.height;
        assert!(
            (want[0] - got[0]).hypot(want[1] - got[1]) < 0.1 * size,
            "centre {got:?}, want {want:?}"
        );
        assert!(
            (best[0].scale / truth.scale - 1.0).abs() < 0.15,
            "{:?}",
            best[0]
        );
        assert!((best[0].theta - truth.theta).abs() < 0.15, "{:?}", best[0]);
    }
}
