//! The contour beyond the drawing's free line ends (beyond the paper): a hand drawing may
//! stop short of closing its object (the ETHZ giraffe's legs run off the drawing's bottom
//! border), so where the placed outline has an open end the grouped contour is followed on
//! along the image's segments that continue it.

use super::detect::FrameData;
use super::support::SegmentGrid;
use super::verify::Verdict;
use crate::model::ShapeModel;
use crate::params::Params;
use crate::segments::Segment;

/// Where the drawing cut the object off (its free line ends, each `shifted` with the bent
/// outline), the contour goes on along the image's segments ([`follow`]) for up to
/// `detection.open_end_reach` of the placed height: the segments, in order, none of
/// `chosen` again. `tau` and `sin_tol` are the contour band's distance and orientation
/// tolerances.
pub(super) fn beyond_open_ends(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    verdict: &Verdict,
    (tau, sin_tol): (f64, f64),
    shifted: &dyn Fn([f64; 2]) -> [f64; 2],
    chosen: &[(usize, usize, Segment)],
    p: &Params,
) -> Vec<usize> {
    let reach = p.detection.open_end_reach * verdict.placement.scale * model.height;
    let mut beyond: Vec<usize> = Vec::new();
    for [at, dir] in &model.open_ends {
        // The end moves with the arc of the outline point nearest to it.
        let q = shifted(verdict.placement.apply(*at));
        let v = verdict.placement.apply_vec(*dir);
        let l = v[0].hypot(v[1]).max(1e-12);
        let used: Vec<usize> = chosen
            .iter()
            .map(|&(_, s, _)| s)
            .chain(beyond.iter().copied())
            .collect();
        beyond.extend(follow(
            fd.grid,
            q,
            [v[0] / l, v[1] / l],
            tau,
            sin_tol,
            reach,
            &used,
        ));
    }
    beyond
}

/// Follows the contour from `q` in direction `dir` (unit): repeatedly the grid's segment not in
/// `used` that starts within `tol` of the current point, runs along `dir` (orientation
/// within `sin_tol`) and reaches farthest along it, until none does or the contour has
/// gone `reach` pixels along `dir`. The segments, in order.
fn follow(
    grid: &SegmentGrid<'_>,
    q: [f64; 2],
    dir: [f64; 2],
    tol: f64,
    sin_tol: f64,
    reach: f64,
    used: &[usize],
) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    let (mut p, mut gone) = (q, 0.0);
    while gone < reach {
        let mut best: Option<(f64, usize, [f64; 2])> = None;
        grid.near(p, tol, |k| {
            if used.contains(&k) || out.contains(&k) {
                return;
            }
            let s = &grid.segments[k];
            let d = s.direction();
            if (d[0] * dir[1] - d[1] * dir[0]).abs() > sin_tol {
                return;
            }
            let along = |e: [f64; 2]| (e[0] - p[0]) * dir[0] + (e[1] - p[1]) * dir[1];
            let (near, far) = if along(s.a) <= along(s.b) {
                (s.a, s.b)
            } else {
                (s.b, s.a)
            };
            let gap = (near[0] - p[0]).hypot(near[1] - p[1]);
            let ahead = along(far);
            if gap <= tol && ahead > tol && best.is_none_or(|(b, _, _)| ahead > b) {
                best = Some((ahead, k, far));
            }
        });
        let Some((ahead, k, far)) = best else {
            break;
        };
        out.push(k);
        gone += ahead;
        p = far;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contour_is_followed_along_its_direction_only_and_within_reach() {
        let segs = vec![
            Segment::new([100.0, 52.0], [100.0, 90.0]), // continues the end at (100, 50)
            Segment::new([101.0, 92.0], [103.0, 130.0]), // and on, slightly bent
            Segment::new([100.0, 60.0], [140.0, 60.0]), // across: not followed
            Segment::new([103.0, 133.0], [104.0, 170.0]), // beyond the reach
            Segment::new([60.0, 40.0], [60.0, 80.0]),   // parallel but far
        ];
        let grid = SegmentGrid::new(&segs, 200, 200, 16.0);
        let sin_tol = 30f64.to_radians().sin();
        let from_end = |dir: [f64; 2], used: &[usize]| {
            follow(&grid, [100.0, 50.0], dir, 4.0, sin_tol, 70.0, used)
        };
        assert_eq!(from_end([0.0, 1.0], &[]), vec![0, 1]);
        // Already grouped segments are not taken again; nothing else starts there.
        let got = from_end([0.0, 1.0], &[0]);
        assert!(got.is_empty(), "{got:?}");
        // Pointing the other way: nothing ahead.
        let got = from_end([0.0, -1.0], &[]);
        assert!(got.is_empty(), "{got:?}");
    }
}
