//! Detection and grouping metrics of the ETHZ protocol (Ferrari, Jurie, Schmid, IJCV 2009,
//! Sect. 8; PASCAL VOC matching): detection rate at a given number of false positives per
//! image, average precision, and boundary precision/recall of the grouped contours.

use serde::{Deserialize, Serialize};

use crate::segments::Segment;

/// A box `[x0, y0, x1, y1]` (pixels).
pub type Box4 = [f64; 4];

/// PASCAL criterion: a detection is correct when its box overlaps a ground-truth box by
/// intersection-over-union at least this.
pub const IOU_PASCAL: f64 = 0.5;

/// Ferrari et al.'s looser criterion (and Lu et al., ICCV 2009, "20% overlap").
pub const IOU_LOOSE: f64 = 0.2;

/// The false-positives-per-image points at which the detection rate is read (Ferrari et al.).
pub const FPPI_POINTS: [f64; 2] = [0.3, 0.4];

/// Boundary matching tolerance as a fraction of the ground-truth box diagonal.
pub const BOUNDARY_TOLERANCE: f64 = 0.02;

/// Intersection over union of two boxes (0 when either is empty).
pub fn iou(a: &Box4, b: &Box4) -> f64 {
    let iw = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let ih = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = iw * ih;
    let area = |r: &Box4| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

/// One detection of a class's model: the image it is in (index into the set), its score and
/// box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scored {
    pub image: usize,
    pub score: f64,
    pub bbox: Box4,
}

/// The outcome of greedy matching over all detections of one class on the whole set.
#[derive(Debug, Clone, PartialEq)]
pub struct Matching {
    /// Per detection (input order): the index of the ground-truth box (within its image) it
    /// was matched to, or `None` for a false positive.
    pub matched: Vec<Option<usize>>,
    /// Detection indices by decreasing score (ties: image, then input order).
    pub order: Vec<usize>,
    /// Ground-truth instances of the class over the set.
    pub positives: usize,
}

/// PASCAL VOC matching: detections by decreasing score over all images; each takes the
/// ground-truth box of its image it overlaps most; it is correct if that overlap is at least
/// `min_iou` and the box was not taken by a higher-scoring detection (a duplicate is a false
/// positive). `truth[image]` are the class's boxes in that image (empty for negatives).
pub fn match_detections(dets: &[Scored], truth: &[Vec<Box4>], min_iou: f64) -> Matching {
    let mut order: Vec<usize> = (0..dets.len()).collect();
    order.sort_by(|&a, &b| {
        dets[b]
            .score
            .total_cmp(&dets[a].score)
            .then(dets[a].image.cmp(&dets[b].image))
            .then(a.cmp(&b))
    });
    let mut taken: Vec<Vec<bool>> = truth.iter().map(|t| vec![false; t.len()]).collect();
    let mut matched = vec![None; dets.len()];
    for &d in &order {
        let det = &dets[d];
        let Some(boxes) = truth.get(det.image) else {
            continue;
        };
        let best = boxes
            .iter()
            .enumerate()
            .map(|(g, gt)| (g, iou(&det.bbox, gt)))
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
        if let Some((g, overlap)) = best
            && overlap >= min_iou
            && !taken[det.image][g]
        {
            taken[det.image][g] = true;
            matched[d] = Some(g);
        }
    }
    Matching {
        matched,
        order,
        positives: truth.iter().map(Vec::len).sum(),
    }
}

/// The most true positives of any prefix of `ranked` (detections in score order, each
/// `(times counted, correct)`) whose false positives stay within `allowed`: the DR/FPPI
/// curve read at `allowed` false positives (true positives only grow along the order).
pub(super) fn true_positives_within(
    ranked: impl IntoIterator<Item = (u64, bool)>,
    allowed: f64,
) -> u64 {
    let allowed = allowed + 1e-9;
    let (mut tp, mut fp) = (0u64, 0u64);
    for (times, correct) in ranked {
        if correct {
            tp += times;
        } else {
            fp += times;
            if fp as f64 > allowed {
                break;
            }
        }
    }
    tp
}

impl Matching {
    /// Cumulative (true positives, false positives) after each detection in score order.
    pub fn cumulative(&self) -> Vec<(usize, usize)> {
        let (mut tp, mut fp) = (0, 0);
        self.order
            .iter()
            .map(|&d| {
                match self.matched[d] {
                    Some(_) => tp += 1,
                    None => fp += 1,
                }
                (tp, fp)
            })
            .collect()
    }

    /// Detection rate (recall) at `fppi` false positives per image over `images` images: the
    /// highest recall of any score threshold whose false positives per image are at most
    /// `fppi` (the DR/FPPI curve read at that abscissa, as in Ferrari et al.).
    pub fn detection_rate_at(&self, fppi: f64, images: usize) -> f64 {
        if self.positives == 0 || images == 0 {
            return 0.0;
        }
        let ranked = self.order.iter().map(|&d| (1, self.matched[d].is_some()));
        true_positives_within(ranked, fppi * images as f64) as f64 / self.positives as f64
    }

    /// Average precision: the area under the precision/recall curve with precision made
    /// monotone from the right (PASCAL VOC 2010 onwards, all points).
    pub fn average_precision(&self) -> f64 {
        if self.positives == 0 {
            return 0.0;
        }
        let mut recall = vec![0.0];
        let mut precision = vec![0.0];
        for (tp, fp) in self.cumulative() {
            recall.push(tp as f64 / self.positives as f64);
            precision.push(tp as f64 / (tp + fp) as f64);
        }
        for i in (1..precision.len()).rev() {
            precision[i - 1] = precision[i - 1].max(precision[i]);
        }
        // A fold from +0 (`sum` starts at -0, which prints as "-0.000" with no detections).
        (1..recall.len())
            .map(|i| (recall[i] - recall[i - 1]) * precision[i])
            .fold(0.0, |a, b| a + b)
    }
}

/// Boundary precision and recall of one grouped contour against one outline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoundaryScore {
    /// Fraction of contour pixels within tolerance of the outline.
    pub precision: f64,
    /// Fraction of outline pixels within tolerance of the contour.
    pub recall: f64,
}

/// The pixels of the segments (each sampled at sub-pixel steps and rounded), without repeats.
pub fn rasterise(segments: &[Segment]) -> Vec<[i64; 2]> {
    let mut pixels = Vec::new();
    for s in segments {
        let steps = (s.length() * 2.0).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let [x, y] = s.at(k as f64 / steps as f64);
            pixels.push([x.round() as i64, y.round() as i64]);
        }
    }
    pixels.sort_unstable();
    pixels.dedup();
    pixels
}

/// Boundary precision/recall of `contour` pixels against `outline` pixels with distance
/// tolerance `tolerance` (pixels). Empty sets score 0.
pub fn boundary_score(contour: &[[i64; 2]], outline: &[[i64; 2]], tolerance: f64) -> BoundaryScore {
    let fraction_near = |from: &[[i64; 2]], to: &[[i64; 2]]| {
        if from.is_empty() || to.is_empty() {
            return 0.0;
        }
        let grid = PointGrid::new(to, tolerance);
        let near = from
            .iter()
            .filter(|p| grid.any_within(p, tolerance))
            .count();
        near as f64 / from.len() as f64
    };
    BoundaryScore {
        precision: fraction_near(contour, outline),
        recall: fraction_near(outline, contour),
    }
}

/// Points bucketed in square cells of the tolerance's size, for "is any point within d".
struct PointGrid {
    cell: f64,
    cells: std::collections::HashMap<(i64, i64), Vec<[i64; 2]>>,
}

impl PointGrid {
    fn new(points: &[[i64; 2]], tolerance: f64) -> Self {
        let cell = tolerance.max(1.0);
        let mut cells: std::collections::HashMap<(i64, i64), Vec<[i64; 2]>> =
            std::collections::HashMap::new();
        for p in points {
            cells.entry(Self::key(p, cell)).or_default().push(*p);
        }
        PointGrid { cell, cells }
    }

    fn key(p: &[i64; 2], cell: f64) -> (i64, i64) {
        (
            (p[0] as f64 / cell).floor() as i64,
            (p[1] as f64 / cell).floor() as i64,
        )
    }

    fn any_within(&self, p: &[i64; 2], d: f64) -> bool {
        let (cx, cy) = Self::key(p, self.cell);
        let d2 = d * d;
        (cx - 1..=cx + 1).any(|x| {
            (cy - 1..=cy + 1).any(|y| {
                self.cells.get(&(x, y)).is_some_and(|bucket| {
                    bucket.iter().any(|q| {
                        let (dx, dy) = ((q[0] - p[0]) as f64, (q[1] - p[1]) as f64);
                        dx * dx + dy * dy <= d2
                    })
                })
            })
        })
    }
}

/// The tolerance for a ground-truth box: [`BOUNDARY_TOLERANCE`] of its diagonal.
pub fn boundary_tolerance(gt: &Box4) -> f64 {
    BOUNDARY_TOLERANCE * (gt[2] - gt[0]).hypot(gt[3] - gt[1])
}

/// Median and 95th percentile (nearest rank) of `values`; `(0, 0)` when empty.
pub fn median_p95(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    };
    (median, rank(0.95))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iou_of_known_boxes() {
        assert_eq!(iou(&[0.0, 0.0, 10.0, 10.0], &[0.0, 0.0, 10.0, 10.0]), 1.0);
        // Overlap 5x10 = 50, union 150.
        let v = iou(&[0.0, 0.0, 10.0, 10.0], &[5.0, 0.0, 15.0, 10.0]);
        assert!((v - 1.0 / 3.0).abs() < 1e-12, "{v}");
        assert_eq!(iou(&[0.0, 0.0, 1.0, 1.0], &[2.0, 2.0, 3.0, 3.0]), 0.0);
        assert_eq!(iou(&[0.0, 0.0, 0.0, 0.0], &[0.0, 0.0, 0.0, 0.0]), 0.0);
    }

    fn det(image: usize, score: f64, bbox: Box4) -> Scored {
        Scored { image, score, bbox }
    }

    /// Four images, three ground-truth boxes; detections by score:
    /// 0.9 TP (img0), 0.8 FP (img2, negative), 0.7 duplicate FP (img0),
    /// 0.6 TP (img1 box 1), 0.5 FP (IoU 1/3 with img1 box 0), 0.4 TP at IoU 1/3 only.
    fn case() -> (Vec<Scored>, Vec<Vec<Box4>>) {
        let truth = vec![
            vec![[0.0, 0.0, 10.0, 10.0]],
            vec![[0.0, 0.0, 10.0, 10.0], [50.0, 50.0, 60.0, 60.0]],
            vec![],
            vec![],
        ];
        let dets = vec![
            det(0, 0.7, [0.0, 0.0, 10.0, 10.0]),
            det(2, 0.8, [0.0, 0.0, 10.0, 10.0]),
            det(0, 0.9, [1.0, 0.0, 10.0, 10.0]),
            det(1, 0.5, [5.0, 0.0, 15.0, 10.0]),
            det(1, 0.6, [50.0, 50.0, 60.0, 61.0]),
            det(3, 0.4, [0.0, 0.0, 1.0, 1.0]),
        ];
        (dets, truth)
    }

    #[test]
    fn greedy_matching_by_score_with_duplicates() {
        let (dets, truth) = case();
        let m = match_detections(&dets, &truth, IOU_PASCAL);
        assert_eq!(m.order, vec![2, 1, 0, 4, 3, 5]);
        assert_eq!(m.matched, vec![None, None, Some(0), None, Some(1), None]);
        assert_eq!(m.positives, 3);
        assert_eq!(
            m.cumulative(),
            vec![(1, 0), (1, 1), (1, 2), (2, 2), (2, 3), (2, 4)]
        );
        // With the 20% criterion the 0.5 detection (IoU 1/3) is also correct.
        let loose = match_detections(&dets, &truth, IOU_LOOSE);
        assert_eq!(loose.matched[3], Some(0));
    }

    #[test]
    fn detection_rate_at_fppi_reads_the_curve() {
        let (dets, truth) = case();
        let m = match_detections(&dets, &truth, IOU_PASCAL);
        // 4 images: FPPI 0.3 allows 1.2 -> 1 FP -> recall 1/3; 0.5 allows 2 -> 2/3.
        assert!((m.detection_rate_at(0.3, 4) - 1.0 / 3.0).abs() < 1e-12);
        assert!((m.detection_rate_at(0.5, 4) - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(m.detection_rate_at(0.0, 4), 1.0 / 3.0);
        // With 10 images, 0.4 FPPI allows 4 FP: every detection counts.
        assert!((m.detection_rate_at(0.4, 10) - 2.0 / 3.0).abs() < 1e-12);
        let none = match_detections(&[], &truth, IOU_PASCAL);
        assert_eq!(none.detection_rate_at(0.4, 4), 0.0);
    }

    #[test]
    fn average_precision_of_known_ranking() {
        let (dets, truth) = case();
        let m = match_detections(&dets, &truth, IOU_PASCAL);
        // Points (recall, precision): (1/3, 1), (1/3, 1/2), (1/3, 1/3), (2/3, 1/2), (2/3, 2/5),
        // (2/3, 1/3). Envelope: 1 up to recall 1/3, then 1/2 up to 2/3: AP = 1/3 + 1/6 = 1/2.
        assert!(
            (m.average_precision() - 0.5).abs() < 1e-12,
            "{}",
            m.average_precision()
        );
        let perfect = match_detections(&[det(0, 1.0, [0.0, 0.0, 10.0, 10.0])], &truth[..1], 0.5);
        assert_eq!(perfect.average_precision(), 1.0);
        let nothing = match_detections(&[], &truth, 0.5).average_precision();
        assert!(nothing == 0.0 && nothing.is_sign_positive(), "{nothing}");
    }

    fn square(x0: f64, y0: f64, side: f64) -> Vec<Segment> {
        let c = [
            [x0, y0],
            [x0 + side, y0],
            [x0 + side, y0 + side],
            [x0, y0 + side],
        ];
        (0..4).map(|k| Segment::new(c[k], c[(k + 1) % 4])).collect()
    }

    #[test]
    fn boundary_of_shifted_square() {
        let truth = rasterise(&square(10.0, 10.0, 100.0));
        assert_eq!(truth.len(), 400);
        let same = boundary_score(&truth, &truth, 0.5);
        assert_eq!((same.precision, same.recall), (1.0, 1.0));
        // Shifted right by 3: the left and right sides (101 pixels each) are 3 px off, the
        // top and bottom lose 3 pixels each at one end.
        let shifted = rasterise(&square(13.0, 10.0, 100.0));
        let tight = boundary_score(&shifted, &truth, 2.0);
        // Within 2 px: the shifted top and bottom rows for x in 13..=112 (100 each), and of
        // its left side (x = 13, 3 px from the true one) the 4 pixels within 2 px of a true
        // corner row (y = 11, 12, 108, 109): 204 of 400. Recall is the mirror image.
        assert!((tight.precision - 204.0 / 400.0).abs() < 1e-12, "{tight:?}");
        assert!((tight.recall - 204.0 / 400.0).abs() < 1e-12, "{tight:?}");
        let loose = boundary_score(&shifted, &truth, 3.0);
        assert_eq!((loose.precision, loose.recall), (1.0, 1.0));
        assert_eq!(boundary_score(&[], &truth, 3.0).precision, 0.0);
    }

    #[test]
    fn tolerance_and_percentiles() {
        assert!((boundary_tolerance(&[0.0, 0.0, 30.0, 40.0]) - 1.0).abs() < 1e-12);
        let (m, p) = median_p95(&(1..=100).map(f64::from).collect::<Vec<_>>());
        assert_eq!((m, p), (50.5, 95.0));
        assert_eq!(median_p95(&[3.0, 1.0, 2.0]), (2.0, 3.0));
    }
}
