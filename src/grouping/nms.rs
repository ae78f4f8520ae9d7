//! Non-maximum suppression (beyond the paper): of a frame's hypotheses, best first, those a
//! better one overlaps are dropped, and each kept box is the vote of the close rivals it
//! suppressed. The detector also thins its placements with the same greedy rule.

use super::Detection;
use crate::params::Params;

/// Intersection over union of two boxes.
pub fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    overlap(a, b).0
}

/// Intersection of two boxes over their union, and over the smaller box's area.
pub fn overlap(a: &[f64; 4], b: &[f64; 4]) -> (f64, f64) {
    let w = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = w * h;
    let area = |r: &[f64; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    let smaller = area(a).min(area(b));
    (
        if union > 0.0 { inter / union } else { 0.0 },
        if smaller > 0.0 { inter / smaller } else { 0.0 },
    )
}

/// Whether a box is suppressed by a better one: IoU above `nms_iou`, or one box lying
/// within the other by more than `nms_containment` of its area (a placement on part of
/// the object, or one around it, is the same detection).
pub fn suppresses(better: &[f64; 4], other: &[f64; 4], d: &crate::params::DetectionParams) -> bool {
    let (iou, contained) = overlap(better, other);
    iou > d.nms_iou || contained > d.nms_containment
}

/// Greedy non-maximum suppression over `n` items sorted best first: at most `limit` items,
/// each kept unless `suppressed(kept, item)` holds for one already kept, and with each kept
/// item the items it was the first to suppress (the items past the limit that no kept one
/// suppresses are dropped).
pub(super) fn greedy_nms(
    n: usize,
    limit: usize,
    suppressed: impl Fn(usize, usize) -> bool,
) -> Vec<(usize, Vec<usize>)> {
    let mut kept: Vec<(usize, Vec<usize>)> = Vec::new();
    for i in 0..n {
        match kept.iter().position(|(k, _)| suppressed(*k, i)) {
            Some(j) => kept[j].1.push(i),
            None if kept.len() < limit => kept.push((i, Vec::new())),
            None => {}
        }
    }
    kept
}

/// Greedy non-maximum suppression: best first, drop any a kept one `suppresses`, keep
/// at most `max_detections` scoring at least `min_score`. Each kept detection's box is then
/// the vote of the hypotheses it suppressed ([`vote_box`]): a giraffe's neck bent more than
/// the drawing's, or its legs spread wider, leaves rival placements of close score at
/// somewhat different scales; their consensus locates the animal better than either one.
/// The kept detection's score, segments and skeleton stay its own.
pub fn suppress(mut hyps: Vec<Detection>, p: &Params) -> Vec<Detection> {
    let d = &p.detection;
    hyps.retain(|h| h.score >= d.min_score);
    hyps.sort_by(|a, b| b.score.total_cmp(&a.score));
    let kept = greedy_nms(hyps.len(), d.max_detections, |k, i| {
        hyps[k].model == hyps[i].model && suppresses(&hyps[k].bbox, &hyps[i].bbox, d)
    });
    kept.into_iter()
        .map(|(k, rivals)| {
            let voters: Vec<Voter> = rivals
                .iter()
                .map(|&i| (hyps[i].bbox, hyps[i].score))
                .collect();
            let mut det = hyps[k].clone();
            det.bbox = vote_box(
                &det.bbox,
                det.score,
                &voters,
                d.box_vote_ratio,
                d.box_vote_iou,
            );
            det
        })
        .collect()
}

/// A suppressed hypothesis's box and score, as [`vote_box`] weighs it.
pub type Voter = ([f64; 4], f64);

/// Box voting: the mean of `kept` (scoring `score`) and of the `voters` (box, score) that
/// overlap it by IoU at least `min_iou` and score at least `ratio * score`, each weighted
/// by `s − ratio * score`. `ratio` 1 (or no such voter) leaves `kept` as it is.
pub fn vote_box(
    kept: &[f64; 4],
    score: f64,
    voters: &[Voter],
    ratio: f64,
    min_iou: f64,
) -> [f64; 4] {
    let floor = ratio * score;
    let own = score - floor;
    if ratio >= 1.0 || own <= 0.0 {
        return *kept;
    }
    let votes: Vec<&Voter> = voters
        .iter()
        .filter(|(b, s)| *s >= floor && overlap(kept, b).0 >= min_iou)
        .collect();
    if votes.is_empty() {
        return *kept;
    }
    let mut sum = kept.map(|v| v * own);
    let mut total = own;
    for (b, s) in votes {
        let w = s - floor;
        (0..4).for_each(|i| sum[i] += w * b[i]);
        total += w;
    }
    sum.map(|v| v / total)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_of_known_boxes() {
        let (iou, within) = overlap(&[0.0, 0.0, 10.0, 10.0], &[5.0, 0.0, 15.0, 10.0]);
        assert!((iou - 50.0 / 150.0).abs() < 1e-12);
        assert!((within - 0.5).abs() < 1e-12);
        // A small box inside a big one: low IoU, fully contained.
        let (iou, within) = overlap(&[0.0, 0.0, 10.0, 10.0], &[2.0, 2.0, 6.0, 6.0]);
        assert!((iou - 0.16).abs() < 1e-12);
        assert!((within - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_box_within_a_better_one_is_suppressed_unless_containment_is_off() {
        let mut d = Params::default().detection;
        d.nms_iou = 0.5;
        d.nms_containment = 0.8;
        let (big, small, apart) = (
            [0.0, 0.0, 10.0, 10.0],
            [2.0, 2.0, 6.0, 6.0],
            [20.0, 0.0, 30.0, 10.0],
        );
        assert!(suppresses(&big, &small, &d));
        assert!(suppresses(&small, &big, &d));
        assert!(!suppresses(&big, &apart, &d));
        d.nms_containment = 1.0;
        assert!(!suppresses(&big, &small, &d));
    }

    #[test]
    fn a_kept_box_is_the_vote_of_the_close_rivals_it_suppressed() {
        let kept = [0.0, 0.0, 10.0, 10.0];
        // Ratio 0.8 of score 1.0: own weight 0.2; a rival at 0.9 weighs 0.1, one at 0.7 (below
        // the share) and one that overlaps too little (IoU 0.16) count for nothing.
        let rival = [3.0, 0.0, 13.0, 10.0];
        let weak = [0.0, 0.0, 20.0, 20.0];
        let inside = [2.0, 2.0, 6.0, 6.0];
        let voters = [(rival, 0.9), (weak, 0.7), (inside, 0.95)];
        let b = vote_box(&kept, 1.0, &voters, 0.8, 0.2);
        let want = [1.0, 0.0, 11.0, 10.0]; // (0.2 * kept + 0.1 * rival) / 0.3
        for i in 0..4 {
            assert!((b[i] - want[i]).abs() < 1e-12, "{b:?}");
        }
        // Ratio 1 turns voting off; with no IoU floor the small box inside votes too.
        assert_eq!(vote_box(&kept, 1.0, &voters, 1.0, 0.2), kept);
        let all = vote_box(&kept, 1.0, &voters, 0.8, 0.0);
        assert!((all[2] - (0.2 * 10.0 + 0.1 * 13.0 + 0.15 * 6.0) / 0.45).abs() < 1e-12);
    }

    #[test]
    fn suppress_keeps_the_best_box_moved_by_its_rivals_and_its_own_score() {
        let det = |bbox: [f64; 4], score: f64| Detection {
            model: "m".into(),
            score,
            bbox,
            segments: Vec::new(),
            skeleton: Vec::new(),
            evidence: Default::default(),
        };
        let mut p = Params::default();
        p.detection.box_vote_ratio = 0.8;
        p.detection.box_vote_iou = 0.2;
        let hyps = vec![
            det([3.0, 0.0, 13.0, 10.0], 0.9),
            det([0.0, 0.0, 10.0, 10.0], 1.0),
            det([50.0, 50.0, 60.0, 60.0], 0.5),
        ];
        let out = suppress(hyps.clone(), &p);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].score, 1.0);
        assert!((out[0].bbox[0] - 1.0).abs() < 1e-12, "{:?}", out[0].bbox);
        assert_eq!(out[1].bbox, [50.0, 50.0, 60.0, 60.0]);
        p.detection.box_vote_ratio = 1.0;
        assert_eq!(suppress(hyps, &p)[0].bbox, [0.0, 0.0, 10.0, 10.0]);
    }

    proptest::proptest! {
        /// With box voting off, `suppress` is plain greedy suppression: its detections come
        /// best first, at most `max_detections`, none below `min_score`, none that a better
        /// kept one of the same model suppresses; and every hypothesis left out is below
        /// `min_score`, suppressed by a kept one, or beyond a full list.
        #[test]
        fn suppression_keeps_the_greedy_invariants(
            raw in proptest::collection::vec(
                (0.0f64..80.0, 0.0f64..80.0, 2.0f64..40.0, 2.0f64..40.0, 0.0f64..1.0, 0usize..2),
                0..40,
            ),
            nms_iou in 0.1f64..0.9,
            nms_containment in 0.5f64..1.0,
            max_detections in 1usize..8,
            min_score in 0.0f64..0.5,
        ) {
            let mut p = Params::default();
            let d = &mut p.detection;
            (d.nms_iou, d.nms_containment, d.max_detections, d.min_score) =
                (nms_iou, nms_containment, max_detections, min_score);
            d.box_vote_ratio = 1.0;
            let hyps: Vec<Detection> = raw
                .iter()
                .map(|&(x, y, w, h, score, m)| Detection {
                    model: ["a", "b"][m].into(),
                    score,
                    bbox: [x, y, x + w, y + h],
                    segments: Vec::new(),
                    skeleton: Vec::new(),
                    evidence: Default::default(),
                })
                .collect();
            let out = suppress(hyps.clone(), &p);
            let d = &p.detection;
            proptest::prop_assert!(out.len() <= d.max_detections);
            proptest::prop_assert!(out.windows(2).all(|w| w[0].score >= w[1].score));
            proptest::prop_assert!(out.iter().all(|o| o.score >= d.min_score));
            for (i, a) in out.iter().enumerate() {
                for b in &out[i + 1..] {
                    proptest::prop_assert!(
                        a.model != b.model || !suppresses(&a.bbox, &b.bbox, d),
                        "{:?} kept under {:?}", b.bbox, a.bbox
                    );
                }
            }
            let kept = |h: &Detection| {
                out.iter().any(|o| o.score == h.score && o.bbox == h.bbox && o.model == h.model)
            };
            for h in hyps.iter().filter(|h| h.score >= d.min_score && !kept(h)) {
                let covered = out.iter().any(|o| {
                    o.model == h.model && o.score >= h.score && suppresses(&o.bbox, &h.bbox, d)
                });
                proptest::prop_assert!(covered || out.len() == d.max_detections, "{:?} lost", h.bbox);
            }
        }
    }
}
