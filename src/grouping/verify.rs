//! Verification of a hypothesis (beyond the paper): the model outline placed by the transform
//! a walk implies, scored by oriented edge support, with the support expected from clutter
//! subtracted, and refined by a small local search over the placement ([`super::refine`]).
//!
//! The paper's grouping ends with the best particle; a detector ranking hypotheses of many
//! images together needs a score that means the same in every image. The walk's weights do
//! not (they grow with the number of center points around), so the final score leans on how
//! much of the whole outline is backed by segments of matching orientation.

use super::outline::Outline;
use super::support::SegmentGrid;
use crate::model::ShapeModel;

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
    pub(super) fn near(&self, other: &Placement) -> bool {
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
pub(super) fn arc(k: usize, n: usize, arcs: usize) -> std::ops::Range<usize> {
    k * n / arcs..(k + 1) * n / arcs
}

/// An outline placed in the image with its box and the distance tolerance there.
pub(super) struct Placed<'o> {
    pub(super) pts: Vec<[f64; 2]>,
    pub(super) tans: Vec<[f64; 2]>,
    /// The outline's point weights ([`Outline::with_rarity_weights`]).
    weights: &'o [f64],
    pub(super) bbox: [f64; 4],
    /// `check.tol` times the box diagonal, at least 1.5 px.
    pub(super) tau: f64,
}

/// The verification's distance tolerance for an outline placed with box `bbox`: `tol`
/// times the box diagonal, at least 1.5 px.
pub fn tolerance(tol: f64, bbox: &[f64; 4]) -> f64 {
    (tol * (bbox[2] - bbox[0]).hypot(bbox[3] - bbox[1])).max(1.5)
}

impl<'o> Placed<'o> {
    pub(super) fn of(outline: &'o Outline, pl: &Placement, check: &Check) -> Self {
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
    pub(super) fn weight(&self, i: usize) -> f64 {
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
    // `powf(1)` is the identity, bit for bit: the plain mean (the default) skips the calls.
    let pow = |x: f64, e: f64| if power == 1.0 { x } else { x.powf(e) };
    let mut acc = 0.0;
    for k in 0..parts {
        let s = mean(&supports[arc(k, n, parts)]);
        acc += pow(((s - c) / norm).max(0.0), power);
    }
    pow(acc / parts as f64, 1.0 / power)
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
            for s in grid.point_supports(q, &dirs, tau, sin_tol) {
                sum += s;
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
pub(crate) fn placed_outline_segments(
    m: &ShapeModel,
    pl: &Placement,
) -> Vec<crate::segments::Segment> {
    let o = &m.outline;
    (0..o.len())
        .map(|i| crate::segments::Segment::new(pl.apply(o[i]), pl.apply(o[(i + 1) % o.len()])))
        .filter(|s| s.length() >= 3.0)
        .collect()
}

/// The built-in bottle and a placement of it in a 400x300 frame.
#[cfg(test)]
pub(crate) fn placed_bottle() -> (crate::params::Params, ShapeModel, Placement) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::segments::Segment;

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
}
