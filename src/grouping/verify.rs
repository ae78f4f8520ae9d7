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

/// The model outline resampled at equal arc length, with unit tangents (model coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub points: Vec<[f64; 2]>,
    pub tangents: Vec<[f64; 2]>,
}

impl Outline {
    /// `n` points along the closed polygon `model.outline`.
    pub fn of(model: &ShapeModel, n: usize) -> Self {
        let poly = &model.outline;
        let m = poly.len();
        let seg_len = |i: usize| {
            let (a, b) = (poly[i], poly[(i + 1) % m]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        };
        let total: f64 = (0..m).map(seg_len).sum();
        let mut points = Vec::with_capacity(n);
        let mut tangents = Vec::with_capacity(n);
        if m < 2 || total <= 0.0 {
            return Outline { points, tangents };
        }
        let (mut i, mut acc) = (0usize, 0.0);
        for k in 0..n {
            let target = total * k as f64 / n as f64;
            while acc + seg_len(i) < target && i + 1 < m {
                acc += seg_len(i);
                i += 1;
            }
            let (a, b) = (poly[i], poly[(i + 1) % m]);
            let l = seg_len(i).max(1e-12);
            let u = ((target - acc) / l).clamp(0.0, 1.0);
            points.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
            tangents.push([(b[0] - a[0]) / l, (b[1] - a[1]) / l]);
        }
        Outline { points, tangents }
    }

    /// The outline placed in the image: points and unit tangents.
    pub fn place(&self, pl: &Placement) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let pts = self.points.iter().map(|&p| pl.apply(p)).collect();
        let tans = self
            .tangents
            .iter()
            .map(|&t| {
                let v = pl.apply_vec(t);
                let l = v[0].hypot(v[1]).max(1e-12);
                [v[0] / l, v[1] / l]
            })
            .collect();
        (pts, tans)
    }
}

/// Segments bucketed by the grid cells their bounding boxes cover.
#[derive(Debug, Clone)]
pub struct SegmentGrid<'a> {
    pub segments: &'a [Segment],
    /// Unit directions of the segments.
    dirs: Vec<[f64; 2]>,
    cell: f64,
    cols: usize,
    rows: usize,
    cells: Vec<Vec<u32>>,
}

impl<'a> SegmentGrid<'a> {
    /// The grid over an image of `width` x `height` with `cell`-pixel cells.
    pub fn new(segments: &'a [Segment], width: u32, height: u32, cell: f64) -> Self {
        let cols = ((width as f64 / cell).ceil() as usize).max(1);
        let rows = ((height as f64 / cell).ceil() as usize).max(1);
        let mut cells = vec![Vec::new(); cols * rows];
        let clampc = |v: f64, n: usize| ((v / cell).floor().max(0.0) as usize).min(n - 1);
        for (i, s) in segments.iter().enumerate() {
            let (x0, x1) = (
                clampc(s.a[0].min(s.b[0]), cols),
                clampc(s.a[0].max(s.b[0]), cols),
            );
            let (y0, y1) = (
                clampc(s.a[1].min(s.b[1]), rows),
                clampc(s.a[1].max(s.b[1]), rows),
            );
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    cells[cy * cols + cx].push(i as u32);
                }
            }
        }
        SegmentGrid {
            segments,
            dirs: segments.iter().map(Segment::direction).collect(),
            cell,
            cols,
            rows,
            cells,
        }
    }

    /// Calls `f` with every segment whose box cell lies within `radius` of `q` (a segment may
    /// come more than once).
    pub fn near(&self, q: [f64; 2], radius: f64, mut f: impl FnMut(usize)) {
        let lo = |v: f64, n: usize| (((v - radius) / self.cell).floor().max(0.0) as usize).min(n);
        let hi = |v: f64, n: usize| {
            (((v + radius) / self.cell).floor().max(-1.0) as isize).min(n as isize - 1)
        };
        let (x0, x1) = (lo(q[0], self.cols), hi(q[0], self.cols));
        let (y0, y1) = (lo(q[1], self.rows), hi(q[1], self.rows));
        for cy in y0 as isize..=y1 {
            for cx in x0 as isize..=x1 {
                for &i in &self.cells[cy as usize * self.cols + cx as usize] {
                    f(i as usize);
                }
            }
        }
    }

    /// Support of one point with unit tangent `t`: `max(0, 1 − d/τ)` over segments within
    /// `τ` whose orientation differs by less than the angle whose sine is `sin_tol`.
    pub fn point_support(&self, q: [f64; 2], t: [f64; 2], tau: f64, sin_tol: f64) -> f64 {
        let mut best: f64 = 0.0;
        self.near(q, tau, |i| {
            let s = &self.segments[i];
            let d = self.dirs[i];
            if (t[0] * d[1] - t[1] * d[0]).abs() > sin_tol {
                return;
            }
            let dist = crate::centers::point_segment_distance(q, s);
            best = best.max(1.0 - dist / tau);
        });
        best
    }
}

/// Mean oriented support of placed outline points.
pub fn support(
    grid: &SegmentGrid<'_>,
    pts: &[[f64; 2]],
    tans: &[[f64; 2]],
    tau: f64,
    sin_tol: f64,
) -> f64 {
    if pts.is_empty() {
        return 0.0;
    }
    let s: f64 = pts
        .iter()
        .zip(tans)
        .map(|(&q, &t)| grid.point_support(q, t, tau, sin_tol))
        .sum();
    s / pts.len() as f64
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
    /// Mean oriented support of the placed outline (0..1).
    pub support: f64,
    /// Support expected from clutter in its box (0..1).
    pub clutter: f64,
    /// `(support − clutter) / (1 − clutter)`, at least 0.
    pub score: f64,
}

/// Scores one placement; `tol` is the tolerance as a fraction of the placed box diagonal;
/// `clutter` is the clutter support when already known (it changes little under refinement).
pub fn verify(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    pl: Placement,
    tol: f64,
    sin_tol: f64,
    clutter: Option<f64>,
) -> Verdict {
    let (pts, tans) = outline.place(&pl);
    let b = bbox_of(&pts);
    let tau = (tol * (b[2] - b[0]).hypot(b[3] - b[1])).max(1.5);
    let s = support(grid, &pts, &tans, tau, sin_tol);
    let c = clutter.unwrap_or_else(|| clutter_support(grid, b, tau, sin_tol));
    Verdict {
        placement: pl,
        support: s,
        clutter: c,
        score: ((s - c) / (1.0 - c).max(1e-6)).max(0.0),
    }
}

/// The support of a placement alone (no clutter term): a cheap first ranking of seeds.
pub fn quick(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    pl: Placement,
    tol: f64,
    sin_tol: f64,
) -> Verdict {
    let (pts, tans) = outline.place(&pl);
    let b = bbox_of(&pts);
    let tau = (tol * (b[2] - b[0]).hypot(b[3] - b[1])).max(1.5);
    let s = support(grid, &pts, &tans, tau, sin_tol);
    Verdict {
        placement: pl,
        support: s,
        clutter: 0.0,
        score: s,
    }
}

/// Local search (coordinate ascent with shrinking steps) over translation, scale, aspect and
/// rotation, maximising the verification score; `rounds` halvings of the initial steps.
pub fn refine(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    start: Placement,
    tol: f64,
    sin_tol: f64,
    max_rot: f64,
    rounds: usize,
) -> Verdict {
    let mut best = verify(grid, outline, start, tol, sin_tol, None);
    let clutter = Some(best.clutter);
    let (pts, _) = outline.place(&start);
    let b = bbox_of(&pts);
    let size = (b[2] - b[0]).hypot(b[3] - b[1]);
    let mut step = [0.04 * size, 0.04 * size, 0.06, 0.06, 0.04];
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
                        3 => pl.aspect = (pl.aspect * d.exp()).clamp(0.7, 1.4),
                        _ => pl.theta = (pl.theta + d).clamp(-max_rot, max_rot),
                    }
                    let v = verify(grid, outline, pl, tol, sin_tol, clutter);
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
    verify(grid, outline, best.placement, tol, sin_tol, None)
}
