//! Elastic verification (beyond the paper): the placed model outline cut into arcs, each
//! shifting to where the edges back it best, the chain of shifts found by dynamic
//! programming. A hand-drawn model never fits an instance exactly; this is the score that
//! ranks walked hypotheses ([`super::detect::hypotheses`]).

use super::outline::Outline;
use super::support::SegmentGrid;
use super::verify::{Check, Placed, Placement, arc, bbox_of, tolerance};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grouping::verify::{placed_bottle, placed_outline_segments, verify};
    use crate::segments::Segment;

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
