//! Tracing the bent outline onto the edges (beyond the paper, before Sect. 3, step 4's
//! contour estimate): the elastic fit ([`super::elastic`]) moves whole arcs of the placed
//! outline on a coarse grid, so that in places the outline still runs a tolerance or two
//! beside the instance's boundary, and the segments there do not lie along it. Each
//! outline point may move along its normal; the chain of moves that the edges back best,
//! neighbouring points at most one offset apart, is found exactly by dynamic programming
//! (Viterbi) along the outline. The grouped contour ([`super::contour`]) then takes the
//! segments along the traced outline.

use super::support::SegmentGrid;

/// How far and how finely the outline is traced (from `detection.trace_*`), in units of the
/// verification tolerance of the placed outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trace {
    /// Largest move along the normal (0: the outline stays as it is).
    pub reach: f64,
    /// Offsets along the normal are this far apart.
    pub step: f64,
    /// A point's support at an offset counts segments within this distance.
    pub support: f64,
    /// Cost of each offset step away from the outline, against a support of at most 1.
    pub prior: f64,
}

impl Trace {
    /// The tracing the detection parameters ask for.
    pub fn of(d: &crate::params::DetectionParams) -> Self {
        Trace {
            reach: d.trace_reach,
            step: d.trace_step,
            support: d.trace_support,
            prior: d.trace_prior,
        }
    }
}

/// The outline `pts` (unit tangents `tans`, verification tolerance `tau`) traced onto the
/// segments of `grid`: each point moved along its normal by one of `2k + 1` offsets
/// (`k = reach / step`), the offsets of consecutive points at most one apart, maximising
/// the summed support of the moved points (each the oriented support
/// [`SegmentGrid::point_support`] within `support` tolerances, orientation within the angle
/// whose sine is `sin_tol`) less `prior` per offset step from the outline. Where two
/// consecutive points lie more than three times the median spacing apart (the outline's
/// separate curves, a line drawing's strokes) the chain is not linked; nor is the last
/// point of a closed outline to its first (as in [`super::elastic::elastic_fit`]). With
/// `weight`, a moved point's support is multiplied by `weight(point, unit normal)` (where
/// it is not 0) before the prior is taken off: on a colour frame, how well an edge there
/// separates the region's colours from the surround's ([`super::region::ColourModel`]).
pub fn trace(
    grid: &SegmentGrid<'_>,
    pts: &[[f64; 2]],
    tans: &[[f64; 2]],
    tau: f64,
    sin_tol: f64,
    tr: &Trace,
    weight: Option<&dyn Fn([f64; 2], [f64; 2]) -> f64>,
) -> Vec<[f64; 2]> {
    let n = pts.len();
    let step = tr.step * tau;
    let k = if step > 0.0 {
        (tr.reach * tau / step).round() as usize
    } else {
        0
    };
    if n < 2 || k == 0 {
        return pts.to_vec();
    }
    let m = 2 * k + 1;
    let offset = |j: usize| (j as f64 - k as f64) * step;
    // Point `i` moved by offset `j` along its normal (as `normal_supports` moves it).
    let moved = |i: usize, j: usize| {
        let (t, d) = (tans[i], offset(j));
        [pts[i][0] + -t[1] * d, pts[i][1] + t[0] * d]
    };
    let gaps: Vec<f64> = pts
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .collect();
    let mut order = gaps.clone();
    let median = *order
        .select_nth_unstable_by(gaps.len() / 2, f64::total_cmp)
        .1;
    let linked: Vec<bool> = gaps.iter().map(|&g| g <= 3.0 * median).collect();
    // Each point's gain at each offset (`gain[i * m + j]`).
    let mut gain = vec![0.0; n * m];
    for (i, row) in gain.chunks_mut(m).enumerate() {
        let t = tans[i];
        grid.normal_supports(
            pts[i],
            t,
            tr.support * tau,
            sin_tol,
            [-t[1], t[0]],
            step,
            k,
            row,
        );
        for (j, g) in row.iter_mut().enumerate() {
            if let Some(w) = weight
                && *g > 0.0
            {
                *g *= w(moved(i, j), [-t[1], t[0]]);
            }
            *g -= tr.prior * j.abs_diff(k) as f64;
        }
    }
    // Viterbi along the points; `back[i * m + j]`: the best offset of point `i − 1` before
    // offset `j` of point `i`.
    let argmax = |v: &[f64]| {
        // The first of equal ones.
        (0..v.len()).fold(0, |b, j| if v[j] > v[b] { j } else { b })
    };
    let mut total = gain[..m].to_vec();
    let mut back = vec![0usize; n * m];
    let mut next = vec![0.0; m];
    for i in 1..n {
        let free = argmax(&total);
        for j in 0..m {
            let from = if linked[i - 1] {
                let lo = j.saturating_sub(1);
                lo + argmax(&total[lo..(j + 2).min(m)])
            } else {
                free
            };
            next[j] = total[from] + gain[i * m + j];
            back[i * m + j] = from;
        }
        std::mem::swap(&mut total, &mut next);
    }
    let mut j = argmax(&total);
    let mut out = vec![[0.0; 2]; n];
    for i in (0..n).rev() {
        out[i] = moved(i, j);
        j = back[i * m + j];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::segments::Segment;

    /// A square outline of side 100 at (50, 50), 200 points, counter-clockwise.
    fn square() -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let corners = [[50.0, 50.0], [150.0, 50.0], [150.0, 150.0], [50.0, 150.0]];
        let (mut pts, mut tans) = (Vec::new(), Vec::new());
        for c in 0..4 {
            let (a, b) = (corners[c], corners[(c + 1) % 4]);
            let t = [(b[0] - a[0]) / 100.0, (b[1] - a[1]) / 100.0];
            for i in 0..50 {
                let u = i as f64 / 50.0;
                pts.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
                tans.push(t);
            }
        }
        (pts, tans)
    }

    const TR: Trace = Trace {
        reach: 3.0,
        step: 0.25,
        support: 1.0,
        prior: 0.01,
    };

    #[test]
    fn a_side_off_the_outline_is_traced_and_an_unbacked_one_stays() {
        let (pts, tans) = square();
        let tau = 4.0;
        // The instance's right side runs 9 px (2.25 tolerances) right of the outline, its
        // top and bottom as drawn (and long enough to meet it); its left side has no edge.
        let segs = [
            Segment::new([40.0, 50.0], [170.0, 50.0]),
            Segment::new([159.0, 50.0], [159.0, 150.0]),
            Segment::new([40.0, 150.0], [170.0, 150.0]),
        ];
        let grid = SegmentGrid::new(&segs, 300, 300, 16.0);
        let sin_tol = 30f64.to_radians().sin();
        let out = trace(&grid, &pts, &tans, tau, sin_tol, &TR, None);
        assert_eq!(out.len(), pts.len());
        for (i, (p, q)) in pts.iter().zip(&out).enumerate() {
            let side = i / 50;
            let at = i % 50;
            match side {
                // The right side, away from its corners (where the trace climbs from the
                // top's and bottom's line one offset per point), lies on its edge.
                1 if (12..38).contains(&at) => {
                    assert!((q[0] - 159.0).abs() <= 0.5, "point {i}: {q:?}");
                    assert_eq!(q[1], p[1]);
                }
                // The top and the bottom stay on theirs, the unbacked left side where it was.
                0 | 2 if (12..38).contains(&at) => assert_eq!(q, p, "point {i}"),
                3 if (12..38).contains(&at) => assert_eq!(q, p, "point {i}"),
                _ => {}
            }
            // No point moves beyond the reach.
            let d = (q[0] - p[0]).hypot(q[1] - p[1]);
            assert!(d <= TR.reach * tau + 1e-9, "point {i} moved {d}");
        }
        // Consecutive points move at most one offset apart.
        let off = |i: usize| {
            let (p, q, t) = (pts[i], out[i], tans[i]);
            ((q[0] - p[0]) * -t[1] + (q[1] - p[1]) * t[0]) / (TR.step * tau)
        };
        for i in 1..pts.len() {
            assert!((off(i) - off(i - 1)).abs() <= 1.0 + 1e-9, "at {i}");
        }
        // No reach: the outline as it was.
        let still = trace(
            &grid,
            &pts,
            &tans,
            tau,
            sin_tol,
            &Trace { reach: 0.0, ..TR },
            None,
        );
        assert_eq!(still, pts);
    }

    /// `n` points of a downward vertical stroke at `x` (from y = 40, 2 px apart), with
    /// their tangents.
    fn stroke(x: f64, n: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let pts = (0..n).map(|i| [x, 40.0 + 2.0 * i as f64]).collect();
        (pts, vec![[0.0, 1.0]; n])
    }

    #[test]
    fn a_weight_moves_the_trace_onto_the_edge_it_favours() {
        // A vertical stroke with two parallel edges, 4 px left and 6 px right of it: by
        // the edges alone the nearer wins (the prior charges every offset step); weighed
        // by a stand-in for the colours, 1 right of x = 150 and 0.1 left of it, the other.
        let tau = 4.0;
        let (pts, tans) = stroke(150.0, 40);
        let segs = [
            Segment::new([146.0, 30.0], [146.0, 130.0]),
            Segment::new([156.0, 30.0], [156.0, 130.0]),
        ];
        let grid = SegmentGrid::new(&segs, 300, 300, 16.0);
        let plain = trace(&grid, &pts, &tans, tau, 0.5, &TR, None);
        assert!(
            plain.iter().all(|q| (q[0] - 146.0).abs() <= 0.5),
            "{plain:?}"
        );
        let calls = std::cell::Cell::new(0);
        let favour = |q: [f64; 2], n: [f64; 2]| {
            calls.set(calls.get() + 1);
            // The normal is the tangent turned a quarter: -x for a downward tangent.
            assert_eq!(n, [-1.0, 0.0]);
            if q[0] > 150.0 { 1.0 } else { 0.1 }
        };
        let weighed = trace(&grid, &pts, &tans, tau, 0.5, &TR, Some(&favour));
        assert!(
            weighed.iter().all(|q| (q[0] - 156.0).abs() <= 0.5),
            "{weighed:?}"
        );
        // Only offsets some edge backs are weighed: far fewer than every point's 49.
        assert!(
            calls.get() > 0 && calls.get() < 40 * 49 / 2,
            "{}",
            calls.get()
        );
    }

    #[test]
    fn separate_strokes_are_traced_each_on_its_own() {
        // Two vertical strokes far apart; the edge of the second lies 2 tolerances to its
        // right: the first does not follow, though linked it would have to climb.
        let tau = 4.0;
        let (mut pts, mut tans) = stroke(50.0, 30);
        let (second, down) = stroke(150.0, 30);
        pts.extend(second);
        tans.extend(down);
        let segs = [
            Segment::new([50.0, 30.0], [50.0, 110.0]),
            Segment::new([142.0, 30.0], [142.0, 110.0]),
        ];
        let grid = SegmentGrid::new(&segs, 300, 300, 16.0);
        let out = trace(&grid, &pts, &tans, tau, 0.5, &TR, None);
        assert!(out[..30].iter().zip(&pts).all(|(q, p)| q == p));
        // The normal of a downward tangent points to -x: the second stroke moves onto its
        // edge all along.
        assert!(
            out[30..].iter().all(|q| (q[0] - 142.0).abs() <= 0.5),
            "{:?}",
            &out[30..]
        );
    }
}
