//! Verification of a hypothesis (beyond the paper): the model outline placed by the transform
//! a walk implies, scored by oriented edge support, with the support expected from clutter
//! subtracted, and refined by a small local search over the placement.
//!
//! The paper's grouping ends with the best particle; a detector ranking hypotheses of many
//! images together needs a score that means the same in every image. The walk's weights do
//! not (they grow with the number of center points around), so the final score leans on how
//! much of the whole outline is backed by segments of matching orientation.

use crate::model::ShapeModel;
use crate::segments::Segment;

/// A placement of the model in the image: `x = A m + t` with
/// `A = R(θ) diag(s·a, s/a)` (similarity when the aspect `a` is 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub t: [f64; 2],
    pub scale: f64,
    pub aspect: f64,
    pub theta: f64,
}

impl Placement {
    /// Whether `other` is this placement but for rounding (every parameter within 1e-9 of
    /// its size, or 1e-9 absolute).
    fn near(&self, other: &Placement) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0);
        close(self.t[0], other.t[0])
            && close(self.t[1], other.t[1])
            && close(self.scale, other.scale)
            && close(self.aspect, other.aspect)
            && close(self.theta, other.theta)
    }

    /// Maps a model point into the image.
    pub fn apply(&self, m: [f64; 2]) -> [f64; 2] {
        let v = self.apply_vec(m);
        [v[0] + self.t[0], v[1] + self.t[1]]
    }

    /// Maps a model vector into the image.
    pub fn apply_vec(&self, m: [f64; 2]) -> [f64; 2] {
        let (sx, sy) = (self.scale * self.aspect, self.scale / self.aspect);
        let (s, c) = self.theta.sin_cos();
        let (u, v) = (sx * m[0], sy * m[1]);
        [c * u - s * v, s * u + c * v]
    }
}

/// The model outline resampled at equal arc length, with unit tangents (model coordinates)
/// and the weight of each point in the verification (1 for all unless
/// [`Outline::with_rarity_weights`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub points: Vec<[f64; 2]>,
    pub tangents: Vec<[f64; 2]>,
    pub weights: Vec<f64>,
}

impl Outline {
    /// `n` points at equal arc length along the model's contour: its drawn lines
    /// (`model.lines`, open polylines) when it has them, else the closed polygon
    /// `model.outline`.
    pub fn of(model: &ShapeModel, n: usize) -> Self {
        if model.lines.is_empty() {
            Self::along(std::slice::from_ref(&model.outline), true, n)
        } else {
            Self::along(&model.lines, false, n)
        }
    }

    /// `n` points at equal arc length along `curves` taken one after the other, each a
    /// closed polygon when `is_closed`, else an open polyline.
    pub fn along(curves: &[Vec<[f64; 2]>], is_closed: bool, n: usize) -> Self {
        // Every piece of every curve, as (start, end).
        let mut pieces: Vec<([f64; 2], [f64; 2])> = Vec::new();
        for c in curves {
            let m = c.len();
            if m < 2 {
                continue;
            }
            let last = if is_closed { m } else { m - 1 };
            pieces.extend((0..last).map(|i| (c[i], c[(i + 1) % m])));
        }
        let len = |&(a, b): &([f64; 2], [f64; 2])| (b[0] - a[0]).hypot(b[1] - a[1]);
        let total: f64 = pieces.iter().map(len).sum();
        let mut points = Vec::with_capacity(n);
        let mut tangents = Vec::with_capacity(n);
        if pieces.is_empty() || total <= 0.0 {
            return Outline {
                points,
                tangents,
                weights: Vec::new(),
            };
        }
        // Open curves: half a step in, so that their ends are not sampled twice.
        let first = if is_closed { 0.0 } else { 0.5 };
        let (mut i, mut acc) = (0usize, 0.0);
        for k in 0..n {
            let target = total * (k as f64 + first) / n as f64;
            while acc + len(&pieces[i]) < target && i + 1 < pieces.len() {
                acc += len(&pieces[i]);
                i += 1;
            }
            let (a, b) = pieces[i];
            let l = len(&pieces[i]).max(1e-12);
            let u = ((target - acc) / l).clamp(0.0, 1.0);
            points.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
            tangents.push([(b[0] - a[0]) / l, (b[1] - a[1]) / l]);
        }
        let weights = vec![1.0; points.len()];
        Outline {
            points,
            tangents,
            weights,
        }
    }

    /// Weighs each point by how rare its orientation is along the outline (beyond the
    /// paper): `w_i ∝ ρ_i^−power`, `ρ_i` the share of the outline's points whose tangent is
    /// within the verification's orientation tolerance of point `i`'s (`sin_tol`, the sine
    /// of that angle), normalised to mean 1. The verification's mean support becomes a
    /// weighted mean: a bottle's long sides, which any rectangle or shelf edge also backs,
    /// count less per point, and its shoulders and base, which set it apart, count more.
    /// `power` 0 leaves every point at 1.
    pub fn with_rarity_weights(mut self, power: f64, sin_tol: f64) -> Self {
        let n = self.tangents.len();
        if power == 0.0 || n == 0 {
            return self;
        }
        let raw: Vec<f64> = self
            .tangents
            .iter()
            .map(|t| {
                let alike = self
                    .tangents
                    .iter()
                    .filter(|u| (t[0] * u[1] - t[1] * u[0]).abs() <= sin_tol)
                    .count();
                (alike as f64 / n as f64).powf(-power)
            })
            .collect();
        let mean = raw.iter().sum::<f64>() / n as f64;
        self.weights = raw.into_iter().map(|w| w / mean).collect();
        self
    }

    /// The outline placed in the image: points and unit tangents.
    pub fn place(&self, pl: &Placement) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let pts = self.points.iter().map(|&p| pl.apply(p)).collect();
        let tans = if pl.aspect == 1.0 {
            // A similarity turns unit tangents into unit tangents: the rotation alone.
            let (s, c) = pl.theta.sin_cos();
            self.tangents
                .iter()
                .map(|t| [c * t[0] - s * t[1], s * t[0] + c * t[1]])
                .collect()
        } else {
            self.tangents
                .iter()
                .map(|&t| {
                    let v = pl.apply_vec(t);
                    let l = v[0].hypot(v[1]).max(1e-12);
                    [v[0] / l, v[1] / l]
                })
                .collect()
        };
        (pts, tans)
    }
}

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
            if c > 0.0 { (c as usize).min(n) } else { 0 }
        };
        let hi = |v: f64, n: usize| {
            let c = (v + radius) * self.inv_cell;
            if c >= 0.0 { (c as usize + 1).min(n) } else { 0 }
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
        let mut near: Vec<&Entry> = self
            .entries_near(q, tau + reach)
            .filter(|e| !e.turned(t, sin_tol))
            .collect();
        near.sort_unstable_by_key(|e| e.index);
        near.dedup_by_key(|e| e.index);
        for (o, slot) in offsets.iter().zip(out.iter_mut()) {
            let x = [q[0] + o[0], q[1] + o[1]];
            // The same maximum as a query at `x`: segments beyond `tau` add nothing.
            *slot = near
                .iter()
                .fold(0.0, |best: f64, e| best.max(e.support(x, tau)));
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

/// How placements are checked: tolerances and the part aggregation (from `detection.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Check {
    /// Distance tolerance as a fraction of the placed outline's box diagonal.
    pub tol: f64,
    /// Sine of the largest outline/edge orientation difference.
    pub sin_tol: f64,
    /// The outline is cut into this many arcs of equal length (1 = one whole).
    pub parts: usize,
    /// Exponent of the power mean over the arcs' scores (1 = plain mean; below 1, an arc
    /// with no support costs more than the others can make up).
    pub power: f64,
    /// Largest rotation of a placement (radians).
    pub max_rot: f64,
    /// Largest aspect `a` of a placement (and smallest `1 / a`): `x` scaled by `s a`, `y` by
    /// `s / a`.
    pub max_aspect: f64,
}

impl Check {
    /// The check the detection parameters ask for.
    pub fn of(p: &crate::params::Params) -> Self {
        let d = &p.detection;
        Check {
            tol: d.verify_tolerance,
            sin_tol: d.orientation_tolerance_deg.to_radians().sin(),
            parts: d.parts.max(1),
            power: d.part_power,
            max_rot: p.filter.max_rotation_deg.to_radians(),
            max_aspect: d.max_aspect,
        }
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The index range of arc `k` of `arcs` equal arcs over `n` outline points.
fn arc(k: usize, n: usize, arcs: usize) -> std::ops::Range<usize> {
    k * n / arcs..(k + 1) * n / arcs
}

/// An outline placed in the image with its box and the distance tolerance there.
struct Placed<'o> {
    pts: Vec<[f64; 2]>,
    tans: Vec<[f64; 2]>,
    /// The outline's point weights ([`Outline::with_rarity_weights`]).
    weights: &'o [f64],
    bbox: [f64; 4],
    /// `check.tol` times the box diagonal, at least 1.5 px.
    tau: f64,
}

/// The verification's distance tolerance for an outline placed with box `bbox`: `tol`
/// times the box diagonal, at least 1.5 px.
pub fn tolerance(tol: f64, bbox: &[f64; 4]) -> f64 {
    (tol * (bbox[2] - bbox[0]).hypot(bbox[3] - bbox[1])).max(1.5)
}

impl<'o> Placed<'o> {
    fn of(outline: &'o Outline, pl: &Placement, check: &Check) -> Self {
        let (pts, tans) = outline.place(pl);
        let bbox = bbox_of(&pts);
        let tau = tolerance(check.tol, &bbox);
        Placed {
            pts,
            tans,
            weights: &outline.weights,
            bbox,
            tau,
        }
    }

    /// Weight of point `i` (1 when the outline has none).
    fn weight(&self, i: usize) -> f64 {
        self.weights.get(i).copied().unwrap_or(1.0)
    }

    /// Weighted oriented support of each placed point.
    fn supports(&self, grid: &SegmentGrid<'_>, check: &Check) -> Vec<f64> {
        (0..self.pts.len())
            .map(|i| {
                self.weight(i)
                    * grid.point_support(self.pts[i], self.tans[i], self.tau, check.sin_tol)
            })
            .collect()
    }
}

/// The score of a placement from its points' supports and the clutter level `c`: each of
/// `parts` arcs scores `max(0, (s_i − c) / (1 − c))` with `s_i` its mean support, and the
/// arcs combine by the power mean of exponent `power`. With one part this is the plain
/// clutter-corrected mean; with several, an outline backed on only some of its arcs (a
/// mug's body without its handle on a bottle's label) scores less than one backed all round.
pub fn part_score(supports: &[f64], c: f64, parts: usize, power: f64) -> f64 {
    let n = supports.len();
    if n == 0 {
        return 0.0;
    }
    let parts = parts.clamp(1, n);
    let norm = (1.0 - c).max(1e-6);
    let mut acc = 0.0;
    for k in 0..parts {
        let s = mean(&supports[arc(k, n, parts)]);
        acc += ((s - c) / norm).max(0.0).powf(power);
    }
    (acc / parts as f64).powf(1.0 / power)
}

/// Support expected from clutter alone inside `bbox`: the mean support of an 8x8 grid of
/// points, each tried at four orientations.
pub fn clutter_support(grid: &SegmentGrid<'_>, bbox: [f64; 4], tau: f64, sin_tol: f64) -> f64 {
    let dirs = [
        [1.0, 0.0],
        [0.0, 1.0],
        [
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        ],
        [
            std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
        ],
    ];
    let mut sum = 0.0;
    let g = 8;
    for iy in 0..g {
        for ix in 0..g {
            let q = [
                bbox[0] + (ix as f64 + 0.5) / g as f64 * (bbox[2] - bbox[0]),
                bbox[1] + (iy as f64 + 0.5) / g as f64 * (bbox[3] - bbox[1]),
            ];
            for d in dirs {
                sum += grid.point_support(q, d, tau, sin_tol);
            }
        }
    }
    sum / (g * g * dirs.len()) as f64
}

/// Box `[x0, y0, x1, y1]` of a point set.
pub fn bbox_of(pts: &[[f64; 2]]) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in pts {
        b = [
            b[0].min(p[0]),
            b[1].min(p[1]),
            b[2].max(p[0]),
            b[3].max(p[1]),
        ];
    }
    b
}

/// The verification result of one placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    pub placement: Placement,
    /// Mean oriented support of the placed outline (0..1), weighted by the outline's point
    /// weights.
    pub support: f64,
    /// Support expected from clutter in its box (0..1).
    pub clutter: f64,
    /// `(support − clutter) / (1 − clutter)`, at least 0.
    pub score: f64,
}

/// Scores one placement; `clutter` is the clutter support when already known (it changes
/// little under refinement).
pub fn verify(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    pl: Placement,
    check: &Check,
    clutter: Option<f64>,
) -> Verdict {
    let placed = Placed::of(outline, &pl, check);
    let sup = placed.supports(grid, check);
    let c =
        clutter.unwrap_or_else(|| clutter_support(grid, placed.bbox, placed.tau, check.sin_tol));
    Verdict {
        placement: pl,
        support: mean(&sup),
        clutter: c,
        score: part_score(&sup, c, check.parts, check.power),
    }
}

/// The elastic fit of a placement: its score ([`elastic_fit`]) and each arc's best shift.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ElasticFit {
    pub score: f64,
    /// Image shift of each of the equal arcs, in outline order.
    pub shifts: Vec<[f64; 2]>,
}

/// An outline placed and bent by its elastic fit ([`ElasticFit::bend`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Bent {
    /// The placed outline points before the fit moves them.
    pub rigid: Vec<[f64; 2]>,
    /// The points with each arc moved by its shift.
    pub pts: Vec<[f64; 2]>,
    /// Unit tangents (the placement's; a shift does not turn an arc).
    pub tans: Vec<[f64; 2]>,
    /// Box of `pts`.
    pub bbox: [f64; 4],
    /// The distance tolerance there ([`tolerance`]).
    pub tau: f64,
}

impl ElasticFit {
    /// `outline` placed by `pl` and bent by this fit, with the tolerance `tol` of its box.
    pub fn bend(&self, outline: &Outline, pl: &Placement, tol: f64) -> Bent {
        let (rigid, tans) = outline.place(pl);
        let pts = self.deform(&rigid);
        let bbox = bbox_of(&pts);
        Bent {
            tau: tolerance(tol, &bbox),
            rigid,
            pts,
            tans,
            bbox,
        }
    }

    /// The placed outline points with each arc moved by its shift (unchanged if no shifts).
    pub fn deform(&self, pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let (n, arcs) = (pts.len(), self.shifts.len());
        let mut out = pts.to_vec();
        for (k, sh) in self.shifts.iter().enumerate() {
            for q in &mut out[arc(k, n, arcs)] {
                *q = [q[0] + sh[0], q[1] + sh[1]];
            }
        }
        out
    }
}

/// How far and how freely the arcs of an elastic fit may move (from `detection.elastic_*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    /// The outline is cut into this many arcs of equal length.
    pub arcs: usize,
    /// Largest shift of an arc along x or y, fraction of the placed outline's box diagonal.
    pub reach: f64,
    /// Shifts are tried on a grid of `2 steps + 1` offsets per axis within the reach.
    pub steps: usize,
    /// Neighbouring arcs' shifts differ by at most this many grid steps per axis (so the
    /// outline bends rather than tears); `2 steps` or more leaves every arc free.
    pub link: usize,
}

impl Elastic {
    /// The elastic fit the detection parameters ask for.
    pub fn of(d: &crate::params::DetectionParams) -> Self {
        Elastic {
            arcs: d.elastic_arcs,
            reach: d.elastic_reach,
            steps: d.elastic_steps,
            link: d.elastic_link,
        }
    }
}

/// Elastic verification (beyond the paper): the placed outline is cut into `e.arcs` arcs of
/// equal length, and each arc may shift by up to `e.reach` (fraction of the box diagonal; a
/// grid of offsets) to where the edges back it best, neighbouring arcs (in outline order)
/// by at most `e.link` grid steps apart. A hand-drawn model never fits an instance exactly (a
/// giraffe's neck, a mug's handle, a longer bottle neck); rigid verification then
/// under-scores the true object, while clutter gains little from the freedom since it
/// backs no chain of coherently shifted arcs well. The best chain of shifts is found exactly
/// by dynamic programming along the arcs (Viterbi; the link from the last arc back to the
/// first is not enforced). The score is the clutter-corrected mean of the arcs' supports
/// (`reach` 0 is the rigid score with `parts = arcs`, power 1).
pub fn elastic_fit(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    pl: &Placement,
    check: &Check,
    clutter: f64,
    e: &Elastic,
) -> ElasticFit {
    let placed = Placed::of(outline, pl, check);
    let n = placed.pts.len();
    if n == 0 {
        return ElasticFit::default();
    }
    let b = placed.bbox;
    let g = e.steps.max(1) as i32;
    let step = e.reach * (b[2] - b[0]).hypot(b[3] - b[1]) / g as f64;
    let side = (2 * g + 1) as usize;
    let states: Vec<(i32, i32)> = (-g..=g)
        .flat_map(|y| (-g..=g).map(move |x| (x, y)))
        .collect();
    let arcs = e.arcs.clamp(1, n);
    let norm = (1.0 - clutter).max(1e-6);
    // Each point's weighted support at each shift (`sup[i * states + j]`).
    let offsets: Vec<[f64; 2]> = states
        .iter()
        .map(|&(ox, oy)| [ox as f64 * step, oy as f64 * step])
        .collect();
    let m = states.len();
    let mut sup = vec![0.0; n * m];
    for (i, row) in sup.chunks_mut(m).enumerate() {
        let (q, t) = (placed.pts[i], placed.tans[i]);
        grid.shifted_supports(q, t, placed.tau, check.sin_tol, &offsets, row);
        let w = placed.weight(i);
        row.iter_mut().for_each(|v| *v *= w);
    }
    // Each arc's clutter-corrected support at each shift, less a hair per step of shift so
    // that ties keep the smallest.
    let gain: Vec<Vec<f64>> = (0..arcs)
        .map(|k| {
            let range = arc(k, n, arcs);
            let len = range.len().max(1) as f64;
            states
                .iter()
                .enumerate()
                .map(|(j, &(ox, oy))| {
                    let s: f64 = range.clone().map(|i| sup[i * m + j]).sum::<f64>() / len;
                    ((s - clutter) / norm).max(0.0) - 1e-9 * (ox.abs() + oy.abs()) as f64
                })
                .collect()
        })
        .collect();
    // Viterbi over the chain of arcs.
    let link = e.link as i32;
    let mut total = gain[0].clone();
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(arcs);
    back.push(Vec::new());
    for row in gain.iter().skip(1) {
        let mut next = vec![f64::NEG_INFINITY; states.len()];
        let mut from = vec![0usize; states.len()];
        for (j, &(x, y)) in states.iter().enumerate() {
            for py in (y - link).max(-g)..=(y + link).min(g) {
                for px in (x - link).max(-g)..=(x + link).min(g) {
                    let i = (py + g) as usize * side + (px + g) as usize;
                    if total[i] > next[j] {
                        next[j] = total[i];
                        from[j] = i;
                    }
                }
            }
            next[j] += row[j];
        }
        total = next;
        back.push(from);
    }
    let mut j = (0..states.len())
        .max_by(|&a, &b| total[a].total_cmp(&total[b]).then(b.cmp(&a)))
        .unwrap_or(0);
    let score = total[j].max(0.0) / arcs as f64;
    let mut shifts = vec![[0.0, 0.0]; arcs];
    for k in (0..arcs).rev() {
        let (ox, oy) = states[j];
        shifts[k] = [ox as f64 * step, oy as f64 * step];
        if k > 0 {
            j = back[k][j];
        }
    }
    ElasticFit { score, shifts }
}

/// Samples per segment in [`overshoot`].
const OVERSHOOT_SAMPLES: usize = 9;

/// Overshoot of the segments backing a placed outline (beyond the paper, in the spirit of
/// its grouping): of the total length of the segments that back some outline point (within
/// `tau`, orientation within the tolerance), the share lying farther than `2 tau` from every
/// outline point, judged at nine samples along each. An object's contour ends, or turns,
/// where its outline does; a mug placed on a bottle's label is backed by the bottle's sides,
/// which run on far past the mug's top and bottom, and a placement on a shelf by edges that
/// cross the whole cupboard.
pub fn overshoot(
    grid: &SegmentGrid<'_>,
    pts: &[[f64; 2]],
    tans: &[[f64; 2]],
    tau: f64,
    sin_tol: f64,
) -> f64 {
    let mut backing: Vec<usize> = Vec::new();
    for (q, t) in pts.iter().zip(tans) {
        grid.backing(*q, *t, tau, sin_tol, |i| backing.push(i));
    }
    backing.sort_unstable();
    backing.dedup();
    let band = 4.0 * tau * tau;
    let near_outline = |x: [f64; 2]| {
        pts.iter()
            .any(|p| (p[0] - x[0]) * (p[0] - x[0]) + (p[1] - x[1]) * (p[1] - x[1]) <= band)
    };
    let last = (OVERSHOOT_SAMPLES - 1) as f64;
    let (mut beyond, mut total) = (0.0, 0.0);
    for i in backing {
        let s = &grid.segments[i];
        let misses = (0..OVERSHOOT_SAMPLES)
            .filter(|&k| !near_outline(s.at(k as f64 / last)))
            .count();
        beyond += s.length() * misses as f64 / OVERSHOOT_SAMPLES as f64;
        total += s.length();
    }
    if total > 0.0 { beyond / total } else { 0.0 }
}

/// Mean oriented support of each eighth of a placed outline, in outline order.
pub fn arc_supports(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    pl: &Placement,
    check: &Check,
) -> [f64; 8] {
    let sup = Placed::of(outline, pl, check).supports(grid, check);
    let n = sup.len();
    std::array::from_fn(|k| mean(&sup[arc(k, n, 8)]))
}

/// The support of a placement alone (no clutter term): a cheap first ranking of seeds.
pub fn quick(grid: &SegmentGrid<'_>, outline: &Outline, pl: Placement, check: &Check) -> Verdict {
    let sup = Placed::of(outline, &pl, check).supports(grid, check);
    Verdict {
        placement: pl,
        support: mean(&sup),
        clutter: 0.0,
        score: part_score(&sup, 0.0, check.parts, check.power),
    }
}

/// Local search (coordinate ascent with shrinking steps) over translation, scale, aspect and
/// rotation, maximising the verification score; `rounds` halvings of the initial steps.
pub fn refine(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    start: Placement,
    check: &Check,
    rounds: usize,
) -> Verdict {
    let max_rot = check.max_rot;
    let mut best = verify(grid, outline, start, check, None);
    let clutter = Some(best.clutter);
    let (pts, _) = outline.place(&start);
    let b = bbox_of(&pts);
    let size = (b[2] - b[0]).hypot(b[3] - b[1]);
    let mut step = [0.04 * size, 0.04 * size, 0.06, 0.06, 0.04];
    // Placements already verified: none of them can beat the best any more (the best only
    // rises, and each was taken when it did), so a sweep after a move, the move back onto
    // the placement a move just left (the same but for rounding), and the last sweep of a
    // round skip the neighbours they saw before. A few dozen a search: a list suffices.
    let mut seen: Vec<Placement> = vec![start];
    for _ in 0..rounds {
        let mut improved = true;
        while improved {
            improved = false;
            for (k, &st) in step.iter().enumerate() {
                for sign in [-1.0, 1.0] {
                    let mut pl = best.placement;
                    let d = sign * st;
                    match k {
                        0 => pl.t[0] += d,
                        1 => pl.t[1] += d,
                        // Scale stays within 1.5x of the start: a collapsing outline would
                        // find "support" on a single segment.
                        2 => {
                            pl.scale =
                                (pl.scale * d.exp()).clamp(start.scale / 1.5, start.scale * 1.5)
                        }
                        3 => {
                            pl.aspect = (pl.aspect * d.exp())
                                .clamp(1.0 / check.max_aspect, check.max_aspect)
                        }
                        _ => pl.theta = (pl.theta + d).clamp(-max_rot, max_rot),
                    }
                    if seen.iter().any(|q| q.near(&pl)) {
                        continue;
                    }
                    seen.push(pl);
                    let v = verify(grid, outline, pl, check, clutter);
                    if v.score > best.score + 1e-9 {
                        best = v;
                        improved = true;
                    }
                }
            }
        }
        step.iter_mut().for_each(|s| *s /= 2.0);
    }
    // The final score takes the clutter of the final box.
    verify(grid, outline, best.placement, check, None)
}

/// Symmetry support of a placement (beyond the paper, in its spirit): how much of the
/// model's skeleton is backed by center points (Sect. 4). Each placed path point `k`, with
/// disk radius `ρ = s R_k` and skeleton direction `φ_k`, takes the best center point within
/// `ρ/2` whose radius is within `ρ/2` and whose axis is within the orientation tolerance:
/// `(1 − d/(ρ/2)) (1 − |r − ρ|/(ρ/2))`. Each path scores the mean over its points, and
/// the paths combine by their geometric mean (in 0..1): a hypothesis needs every part of
/// the skeleton backed, a mug's handle as well as its body, so one unbacked path costs
/// more than the others can make up (with the plain mean over all points it cost no more
/// than its share of the points).
/// Clutter seldom has pairs of segments facing each other at the right distance all along
/// a skeleton; a shape that shares only its outline with the model (a rectangle under a
/// mug's handle) leaves the other path's points unbacked.
pub fn skeleton_support(
    centers: &[crate::centers::CenterPoint],
    index: &crate::centers::CenterIndex,
    model: &ShapeModel,
    pl: &Placement,
    sin_tol: f64,
) -> f64 {
    // The product of the paths' mean supports; its root is exact for one path (`powf(1)`),
    // which leaves a one-path model's support the mean over its points.
    let (mut product, mut paths) = (1.0, 0usize);
    for path in &model.paths {
        let pts = &path.points;
        let n = pts.len();
        if n == 0 {
            continue;
        }
        let mut sum = 0.0;
        for k in 0..n {
            let (a, b) = (pts[k.saturating_sub(1)], pts[(k + 1).min(n - 1)]);
            let t = pl.apply_vec([b.x - a.x, b.y - a.y]);
            let tl = t[0].hypot(t[1]).max(1e-12);
            let t = [t[0] / tl, t[1] / tl];
            let q = pl.apply([pts[k].x, pts[k].y]);
            let rho = pl.scale * pts[k].r;
            let half = (0.5 * rho).max(1.0);
            let mut best: f64 = 0.0;
            index.near_r(q[0], q[1], half, rho - half, rho + half, |j| {
                let c = &centers[j];
                if (c.axis[0] * t[1] - c.axis[1] * t[0]).abs() > sin_tol {
                    return;
                }
                let d = (c.pos[0] - q[0]).hypot(c.pos[1] - q[1]);
                let v = (1.0 - d / half).max(0.0) * (1.0 - (c.r - rho).abs() / half).max(0.0);
                best = best.max(v);
            });
            sum += best;
        }
        product *= sum / n as f64;
        paths += 1;
    }
    if paths == 0 {
        0.0
    } else {
        product.powf(1.0 / paths as f64)
    }
}

/// The model's outline polygon placed in the image, as segments (edges of 3 px or more):
/// an ideal front end's output, for tests.
#[cfg(test)]
pub(crate) fn placed_outline_segments(m: &ShapeModel, pl: &Placement) -> Vec<Segment> {
    let o = &m.outline;
    (0..o.len())
        .map(|i| Segment::new(pl.apply(o[i]), pl.apply(o[(i + 1) % o.len()])))
        .filter(|s| s.length() >= 3.0)
        .collect()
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
    fn rare_orientations_weigh_more_and_the_long_sides_alone_score_less() {
        // A 10 x 30 rectangle: its vertical sides are 60 of its 80 px of outline.
        let rect = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 30.0], [0.0, 30.0]];
        let plain = Outline::along(std::slice::from_ref(&rect), true, 80);
        assert!(plain.weights.iter().all(|&w| w == 1.0));
        let sin_tol = 0.5;
        let weighted = plain.clone().with_rarity_weights(1.0, sin_tol);
        // Shares v = 59/80 and h = 21/80 (a point on a corner takes the side it ends, and
        // the horizontal sides end at two corners each): weights 1/v and 1/h over their
        // mean 2: 40/59 and 40/21.
        let vertical = plain.tangents.iter().filter(|t| t[0].abs() < 0.5).count();
        assert_eq!(vertical, 59);
        for (t, w) in weighted.tangents.iter().zip(&weighted.weights) {
            let want = if t[0].abs() < 0.5 {
                40.0 / 59.0
            } else {
                40.0 / 21.0
            };
            assert!((w - want).abs() < 1e-12, "tangent {t:?}: weight {w}");
        }
        let mean = weighted.weights.iter().sum::<f64>() / 80.0;
        assert!((mean - 1.0).abs() < 1e-12);
        assert_eq!(plain.clone().with_rarity_weights(0.0, sin_tol), plain);
        // Only the long sides in the image (a shelf's uprights, say): support 59/80
        // unweighted, 59/80 * 40/59 = 1/2 weighted.
        let pl = Placement {
            t: [50.0, 50.0],
            scale: 2.0,
            aspect: 1.0,
            theta: 0.0,
        };
        let sides = [
            Segment::new([50.0, 50.0], [50.0, 110.0]),
            Segment::new([70.0, 50.0], [70.0, 110.0]),
        ];
        let grid = SegmentGrid::new(&sides, 200, 200, 16.0);
        let check = Check::of(&crate::params::Params::default());
        let support = |o: &Outline| verify(&grid, o, pl, &check, Some(0.0)).support;
        assert!(
            (support(&plain) - 59.0 / 80.0).abs() < 1e-9,
            "{}",
            support(&plain)
        );
        assert!(
            (support(&weighted) - 0.5).abs() < 1e-9,
            "{}",
            support(&weighted)
        );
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
        }
    }

    #[test]
    fn segments_running_on_past_the_outline_overshoot_it() {
        // A 40 x 40 square outline, 160 points.
        let mut pts = Vec::new();
        let mut tans = Vec::new();
        for k in 0..40 {
            let u = k as f64;
            pts.extend([[u, 0.0], [40.0, u], [40.0 - u, 40.0], [0.0, 40.0 - u]]);
            tans.extend([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]);
        }
        let tau = 2.0;
        let ov = |segs: &[Segment]| {
            let grid = SegmentGrid::new(segs, 200, 200, 16.0);
            overshoot(&grid, &pts, &tans, tau, 0.5)
        };
        // The square's own sides: nothing beyond.
        let own = [
            Segment::new([0.0, 0.0], [40.0, 0.0]),
            Segment::new([40.0, 0.0], [40.0, 40.0]),
        ];
        assert_eq!(ov(&own), 0.0);
        // A left side that runs on 40 px below the square (80 long): the 4 samples past
        // y = 44 miss (y = 50, 60, 70, 80), 4 of 9 of its 80 px; the top side adds 40 px.
        let long = [
            Segment::new([0.0, 0.0], [0.0, 80.0]),
            Segment::new([0.0, 0.0], [40.0, 0.0]),
        ];
        let want = 80.0 * 4.0 / 9.0 / 120.0;
        assert!((ov(&long) - want).abs() < 1e-12, "{}", ov(&long));
        // A segment backing nothing (far away, or across the outline) does not count.
        let stray = [
            Segment::new([0.0, 0.0], [40.0, 0.0]),
            Segment::new([100.0, 100.0], [150.0, 100.0]),
        ];
        assert_eq!(ov(&stray), 0.0);
    }

    #[test]
    fn the_outline_follows_drawn_lines_when_the_model_has_them() {
        let (_, mut m, _) = placed_bottle();
        let closed = Outline::of(&m, 40);
        assert_eq!(closed.points.len(), 40);
        // Two open strokes, 30 and 10 px long: 3 of every 4 points on the first, none on the
        // (undrawn) chord that would close them.
        m.lines = vec![
            vec![[0.0, 0.0], [30.0, 0.0]],
            vec![[0.0, 20.0], [0.0, 30.0]],
        ];
        let o = Outline::of(&m, 40);
        let on_first = o.points.iter().filter(|q| q[1] == 0.0).count();
        let on_second = o
            .points
            .iter()
            .filter(|q| q[0] == 0.0 && q[1] >= 20.0)
            .count();
        assert_eq!((on_first, on_second), (30, 10), "{:?}", o.points);
        assert_eq!(o.tangents[0], [1.0, 0.0]);
        assert_eq!(o.tangents[39], [0.0, 1.0]);
    }

    #[test]
    fn placed_tangents_are_the_unit_images_of_the_model_tangents() {
        let (_, m, pl) = placed_bottle();
        let o = Outline::of(&m, 60);
        for (aspect, theta) in [(1.0, 0.0), (1.0, 0.4), (1.0, -2.9), (1.2, 0.4), (0.8, -0.3)] {
            let pl = Placement {
                aspect,
                theta,
                ..pl
            };
            let (pts, tans) = o.place(&pl);
            for (i, (t, q)) in tans.iter().zip(&pts).enumerate() {
                // The image of the tangent, normalised, and the image point itself.
                let v = pl.apply_vec(o.tangents[i]);
                let l = v[0].hypot(v[1]);
                assert!((t[0] - v[0] / l).abs() < 1e-12 && (t[1] - v[1] / l).abs() < 1e-12);
                assert_eq!(*q, pl.apply(o.points[i]));
            }
        }
    }

    #[test]
    fn one_part_is_the_clutter_corrected_mean() {
        let s = [1.0, 0.5, 0.0, 0.5];
        // mean 0.5, clutter 0.2: (0.5 - 0.2) / 0.8
        assert!((part_score(&s, 0.2, 1, 1.0) - 0.375).abs() < 1e-12);
        assert!((part_score(&s, 0.2, 1, 0.5) - 0.375).abs() < 1e-12);
    }

    #[test]
    fn an_unbacked_arc_costs_more_under_a_low_power() {
        // Two arcs: fully backed, and not at all; versus both half backed (same mean).
        let lopsided = [1.0, 1.0, 0.0, 0.0];
        let even = [0.5, 0.5, 0.5, 0.5];
        assert!(
            (part_score(&lopsided, 0.0, 2, 1.0) - part_score(&even, 0.0, 2, 1.0)).abs() < 1e-12
        );
        let (l, e) = (
            part_score(&lopsided, 0.0, 2, 0.5),
            part_score(&even, 0.0, 2, 0.5),
        );
        assert!((l - 0.25).abs() < 1e-12, "{l}"); // ((1 + 0) / 2)^2
        assert!((e - 0.5).abs() < 1e-12, "{e}");
    }

    /// The built-in bottle and a placement of it in a 400x300 frame.
    fn placed_bottle() -> (crate::params::Params, ShapeModel, Placement) {
        let p = crate::params::Params::default();
        let m = crate::model::build_builtin("bottle", &p.model).unwrap();
        let pl = Placement {
            t: [60.0, 30.0],
            scale: 0.7,
            aspect: 1.0,
            theta: 0.0,
        };
        (p, m, pl)
    }

    #[test]
    fn refinement_climbs_from_a_displaced_placement_and_keeps_a_true_one() {
        let (p, m, truth) = placed_bottle();
        let segs = placed_outline_segments(&m, &truth);
        let grid = SegmentGrid::new(&segs, 400, 300, 16.0);
        let outline = Outline::of(&m, 200);
        let check = Check::of(&p);
        let at_truth = verify(&grid, &outline, truth, &check, None).score;
        // From the true placement the local search has nowhere better to go.
        let kept = refine(&grid, &outline, truth, &check, 3);
        assert!(
            (kept.score - at_truth).abs() < 1e-9,
            "{} against {at_truth}",
            kept.score
        );
        assert_eq!(kept.placement, truth);
        // Displaced by 4 px and 3 px (the tolerance is 3% of the box diagonal, 6.7 px): the
        // search climbs (it is a pattern search; it need not reach the truth itself).
        let off = Placement {
            t: [truth.t[0] + 4.0, truth.t[1] - 3.0],
            ..truth
        };
        let before = verify(&grid, &outline, off, &check, None).score;
        let r = refine(&grid, &outline, off, &check, 3);
        assert!(before < 0.5 * at_truth, "before {before}, truth {at_truth}");
        assert!(
            r.score > before + 0.15,
            "refined {}, before {before}",
            r.score
        );
        // No rounds: the start, verified as it is.
        let same = refine(&grid, &outline, off, &check, 0);
        assert_eq!(same.placement, off);
        assert!((same.score - before).abs() < 1e-12);
        // The test that lets a sweep skip the move back onto the placement it left.
        let back = Placement {
            t: [off.t[0] - 0.3 + 0.3, off.t[1]],
            scale: off.scale * (-0.06f64).exp() * 0.06f64.exp(),
            ..off
        };
        assert!(off.near(&back));
        assert!(!off.near(&Placement { theta: 1e-6, ..off }));
    }

    #[test]
    fn a_placed_skeleton_on_its_own_centers_is_backed_and_elsewhere_not() {
        use crate::centers::{self, CenterIndex, RadiusRange};
        let (p, m, pl) = placed_bottle();
        let segs = placed_outline_segments(&m, &pl);
        let range = RadiusRange {
            min: 2.0,
            max: 200.0,
        };
        let cps = centers::generate(&segs, &p.centers, range);
        let index = CenterIndex::new(&cps, 400, 300, p.centers.index_cell);
        let sin_tol = 30f64.to_radians().sin();
        let on = skeleton_support(&cps, &index, &m, &pl, sin_tol);
        let shifted = Placement {
            t: [pl.t[0] + 0.5 * pl.scale * m.width, pl.t[1]],
            ..pl
        };
        let off = skeleton_support(&cps, &index, &m, &shifted, sin_tol);
        assert!(on > 0.5, "on {on}");
        assert!(off < 0.5 * on, "off {off}, on {on}");
        // Paths combine by their geometric mean: the same path twice scores as once; a
        // second path lying where no center points are (beside the bottle) costs far more
        // than its half of the points would.
        let mut twice = m.clone();
        twice.paths.push(m.paths[0].clone());
        let again = skeleton_support(&cps, &index, &twice, &pl, sin_tol);
        assert!((again - on).abs() < 1e-12, "{again} against {on}");
        let mut beside = m.clone();
        let mut away = m.paths[0].clone();
        away.points.iter_mut().for_each(|q| q.x += 1.5 * m.width);
        beside.paths.push(away);
        let half = skeleton_support(&cps, &index, &beside, &pl, sin_tol);
        assert!(half < 0.25 * on, "one path backed: {half}, both: {on}");
    }

    #[test]
    fn an_arc_shifted_off_the_outline_is_recovered_by_the_elastic_score_only() {
        let (p, m, pl) = placed_bottle();
        let truth = placed_outline_segments(&m, &pl);
        // The instance differs from the model: the right half of its outline sits 8 px
        // further right (about 5% of the box diagonal).
        let cx = pl.t[0] + 0.5 * pl.scale * m.width;
        let bent: Vec<Segment> = truth
            .iter()
            .map(|s| {
                if (s.a[0] + s.b[0]) / 2.0 > cx {
                    Segment::new([s.a[0] + 8.0, s.a[1]], [s.b[0] + 8.0, s.b[1]])
                } else {
                    *s
                }
            })
            .collect();
        let outline = Outline::of(&m, 200);
        let check = Check {
            parts: 1,
            power: 1.0,
            ..Check::of(&p)
        };
        let score = |segs: &[Segment], reach: f64| {
            let grid = SegmentGrid::new(segs, 400, 300, 16.0);
            let rigid = verify(&grid, &outline, pl, &check, Some(0.0)).score;
            (
                rigid,
                elastic_fit(
                    &grid,
                    &outline,
                    &pl,
                    &check,
                    0.0,
                    &Elastic {
                        arcs: 8,
                        reach,
                        steps: 2,
                        link: 4,
                    },
                )
                .score,
            )
        };
        let (rigid_true, elastic_true) = score(&truth, 0.06);
        let (rigid_bent, elastic_bent) = score(&bent, 0.06);
        assert!(rigid_true > 0.9 && elastic_true >= rigid_true - 1e-9);
        assert!(rigid_bent < 0.8 * rigid_true, "rigid {rigid_bent}");
        assert!(elastic_bent > 0.85, "elastic {elastic_bent}");
        // Arcs linked with no slack move as one: the bent arc is not recovered.
        let grid = SegmentGrid::new(&bent, 400, 300, 16.0);
        let e = |link| Elastic {
            arcs: 8,
            reach: 0.06,
            steps: 2,
            link,
        };
        let stiff = elastic_fit(&grid, &outline, &pl, &check, 0.0, &e(0));
        assert!(
            stiff.shifts.windows(2).all(|w| w[0] == w[1]),
            "{:?}",
            stiff.shifts
        );
        assert!(
            stiff.score < elastic_bent - 0.05,
            "{} vs {elastic_bent}",
            stiff.score
        );
        let free = elastic_fit(&grid, &outline, &pl, &check, 0.0, &e(4)).score;
        assert!((free - elastic_bent).abs() < 1e-12);
        // Without reach the elastic score is the rigid score over eight arcs.
        let (rigid0, elastic0) = score(&bent, 0.0);
        assert!((rigid0 - elastic0).abs() < 0.02, "{rigid0} vs {elastic0}");
    }
}
