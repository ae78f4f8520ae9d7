//! Sect. 3, step 4: the contour estimate of a hypothesis — the source segments of the best
//! particles' centers, in walk order — cleaned and completed by the placed model outline.
//!
//! Departure: the walk only visits pairs of symmetric segments, so the outline's ends (a
//! bottle's base, a swan's beak) are never source segments; and a walk may step on a
//! distractor between the sides. A walk segment is kept when it lies along the placed outline
//! (within twice the verification tolerance, orientation matching); a segment the walk did not
//! visit joins when it lies along the outline within the tolerance. The outline is taken as
//! the elastic verification bent it (each arc at its best shift). The contour is ordered
//! along the outline.

use super::Detection;
use super::detect::FrameData;
use super::verify::{ElasticFit, Outline, Verdict, bbox_of};
use crate::filter::Walk;
use crate::model::ShapeModel;
use crate::params::Params;
use crate::segments::Segment;

/// Where a segment meets the placed outline: `Some(outline index of its midpoint)` when its
/// endpoints, midpoint and quarter points all lie within `tol` of outline points of matching
/// orientation.
fn along_outline(
    s: &Segment,
    pts: &[[f64; 2]],
    tans: &[[f64; 2]],
    tol: f64,
    sin_tol: f64,
) -> Option<usize> {
    let d = s.direction();
    let mut mid_index = None;
    for k in 0..5 {
        let u = k as f64 / 4.0;
        let q = [
            s.a[0] + u * (s.b[0] - s.a[0]),
            s.a[1] + u * (s.b[1] - s.a[1]),
        ];
        let mut best: Option<(f64, usize)> = None;
        for (i, (p, t)) in pts.iter().zip(tans).enumerate() {
            let dist = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]);
            if dist <= tol * tol
                && (t[0] * d[1] - t[1] * d[0]).abs() <= sin_tol
                && best.is_none_or(|(b, _)| dist < b)
            {
                best = Some((dist, i));
            }
        }
        let (_, i) = best?;
        if k == 2 {
            mid_index = Some(i);
        }
    }
    mid_index
}

/// Builds the detection of one hypothesis.
#[allow(clippy::too_many_arguments)]
pub fn detection(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    outline: &Outline,
    walks: &[(usize, Walk)],
    verdict: &Verdict,
    fit: &ElasticFit,
    score: f64,
    p: &Params,
) -> Detection {
    let (pts, tans) = outline.place(&verdict.placement);
    // The outline as the elastic fit bends it: each arc where the edges back it best.
    let pts = fit.deform(&pts);
    let ob = bbox_of(&pts);
    let tau = (p.detection.verify_tolerance * (ob[2] - ob[0]).hypot(ob[3] - ob[1])).max(1.5);
    let sin_tol = p.detection.orientation_tolerance_deg.to_radians().sin();
    // Walk segments, in walk order.
    let mut walked: Vec<usize> = Vec::new();
    let mut skeleton = Vec::new();
    for (_, w) in walks {
        for n in &w.nodes {
            if let Some(c) = n.center {
                skeleton.push(n.pose);
                for s in fd.centers[c as usize].segs {
                    if !walked.contains(&s) {
                        walked.push(s);
                    }
                }
            }
        }
    }
    let mut chosen: Vec<(usize, usize)> = Vec::new(); // (outline index, segment)
    for &s in &walked {
        if let Some(i) = along_outline(&fd.segments[s], &pts, &tans, 2.0 * tau, sin_tol) {
            chosen.push((i, s));
        }
    }
    let mut nearby: Vec<usize> = Vec::new();
    for q in &pts {
        fd.grid.near(*q, tau, |s| nearby.push(s));
    }
    nearby.sort_unstable();
    nearby.dedup();
    for s in nearby {
        if chosen.iter().any(|&(_, c)| c == s) {
            continue;
        }
        if let Some(i) = along_outline(&fd.segments[s], &pts, &tans, tau, sin_tol) {
            chosen.push((i, s));
        }
    }
    chosen.sort_unstable();
    let segments: Vec<Segment> = chosen.iter().map(|&(_, s)| fd.segments[s]).collect();
    let bbox = if p.detection.bbox_from_contour && !segments.is_empty() {
        let ends: Vec<[f64; 2]> = segments.iter().flat_map(|s| [s.a, s.b]).collect();
        bbox_of(&ends)
    } else {
        ob
    };
    // A box reaches no farther than the image: the object's part outside is not seen.
    let (w, h) = (fd.width as f64, fd.height as f64);
    let bbox = [
        bbox[0].clamp(0.0, w),
        bbox[1].clamp(0.0, h),
        bbox[2].clamp(0.0, w),
        bbox[3].clamp(0.0, h),
    ];
    Detection {
        model: model.name.clone(),
        score,
        bbox,
        segments,
        skeleton,
        evidence: Default::default(),
    }
}
