//! Scoring the runs of [`super::run_all`]: per-class detection metrics (PASCAL matching over
//! the whole set), boundary precision/recall of the correct detections, timing, the JSON
//! results and the table printed by `contour_grouping eval`.
//!
//! Beside the boundary recall of each correct detection, its bound: the recall that all of
//! the image's segments (Sect. 1, the front end alone) reach on the same outline, so that
//! what the grouping leaves out is told apart from what the edges and segments never had.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use super::bootstrap::{ClassDetections, INTERVAL_LEVEL, Resampling};
use super::dataset::{Class, Dataset, MatchedOutlines};
use super::metrics::{
    BoundaryScore, Box4, FPPI_POINTS, IOU_LOOSE, IOU_PASCAL, Scored, boundary_score,
    boundary_tolerance, iou, match_detections, median_p95, rasterise,
};
use super::{EvalRun, PairResult};
use crate::error::Result;
use crate::params::Params;

/// Published detection rates at 0.3 / 0.4 FPPI with the hand-drawn models, read from the
/// dataset's `plots/hand-drawings` (Ferrari, Jurie, Schmid, IJCV 2009, fig. 17; all 255
/// images): (class, Ferrari IJCV09, chamfer matching; `None` where the curve is unreliable).
#[allow(clippy::approx_constant)] // 0.318 is a detection rate, not 1/pi
pub const BASELINES: [(Class, [f64; 2], Option<[f64; 2]>); 5] = [
    (Class::Applelogos, [0.841, 0.864], Some([0.136, 0.227])),
    (Class::Bottles, [0.909, 0.927], Some([0.273, 0.491])),
    (Class::Giraffes, [0.659, 0.703], None),
    (Class::Mugs, [0.803, 0.833], Some([0.242, 0.318])),
    (Class::Swans, [0.909, 0.939], Some([0.424, 0.485])),
];

/// One detection as written to the results file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DetectionRecord {
    /// `Class/name` of the image.
    pub image: String,
    /// The class whose model produced it.
    pub model: Class,
    pub score: f64,
    pub bbox: Box4,
    /// Highest IoU with a ground-truth box of the model's class in this image.
    pub best_iou: f64,
    /// Ground-truth box (index in the image's `.groundtruth`) matched at IoU 0.5 / 0.2.
    pub matched_iou50: Option<usize>,
    pub matched_iou20: Option<usize>,
    /// Boundary precision/recall, for correct (IoU 0.5) detections with an outline.
    pub boundary: Option<BoundaryScore>,
    /// The boundary recall all of the image's segments reach on the same outline: the bound
    /// of `boundary.recall` that the front end sets (the grouping keeps a subset of them).
    pub front_end_recall: Option<f64>,
    /// The grouped segments `[x1, y1, x2, y2]`, in contour order.
    pub segments: Vec<[f64; 4]>,
    /// The terms of the score.
    pub evidence: crate::grouping::Evidence,
}

/// The metrics of one class's model over the set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassReport {
    pub class: Class,
    /// Ground-truth instances of the class in the set.
    pub instances: usize,
    pub detections: usize,
    /// Correct detections at IoU 0.5 at the lowest threshold (all detections kept).
    pub true_positives: usize,
    pub dr_at_0_3_fppi: f64,
    pub dr_at_0_4_fppi: f64,
    /// The bootstrap's [`INTERVAL_LEVEL`] interval of `dr_at_0_4_fppi` over resamples of the
    /// set's images ([`super::bootstrap`]); none without resamples.
    pub dr_at_0_4_fppi_interval: Option<[f64; 2]>,
    /// Detection rate at 0.4 FPPI with the 20% (IoU 0.2) criterion.
    pub dr_at_0_4_fppi_iou20: f64,
    /// Average precision, IoU 0.5.
    pub ap: f64,
    /// Mean boundary precision/recall over the correct detections that have an outline.
    pub boundary_precision: Option<f64>,
    pub boundary_recall: Option<f64>,
    pub boundary_scored: usize,
    /// Mean over the same detections of their front end's recall bound.
    pub front_end_recall: Option<f64>,
    /// Pipeline time per image-model pair (ms).
    pub ms_median: f64,
    pub ms_p95: f64,
}

/// Means over the evaluated classes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeanRow {
    pub dr_at_0_3_fppi: f64,
    pub dr_at_0_4_fppi: f64,
    /// The same resamples' interval of the mean (each resample's mean over the classes).
    pub dr_at_0_4_fppi_interval: Option<[f64; 2]>,
    pub dr_at_0_4_fppi_iou20: f64,
    pub ap: f64,
    pub boundary_precision: Option<f64>,
    pub boundary_recall: Option<f64>,
    pub front_end_recall: Option<f64>,
}

/// An image the evaluation could not use, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SkippedImage {
    /// `Class/name`.
    pub image: String,
    pub error: String,
    /// Its ground-truth instances, which count as missed (the detection rates' denominators
    /// keep them); `None` when its ground truth could not be read, so that none are counted.
    pub missed_instances: Option<usize>,
}

/// The whole evaluation, as written to `--out`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalReport {
    pub dataset: String,
    /// Where the front end's edges came from.
    pub edges: super::EdgeSource,
    /// Images evaluated (the FPPI denominator): those of the set less the skipped ones.
    pub images: usize,
    /// Images that could not be evaluated (none on a clean copy of the dataset).
    pub skipped: Vec<SkippedImage>,
    pub pairs: usize,
    pub ms_per_pair_median: f64,
    pub ms_per_pair_p95: f64,
    /// Median time of the front end (edges, segments, center points) per pair (ms).
    pub front_end_ms_median: f64,
    /// Median per pair of each stage after the front end (milliseconds; the medians need
    /// not add up to the total's).
    pub stage_ms_median: crate::grouping::StageTimes,
    pub classes: Vec<ClassReport>,
    pub mean: MeanRow,
    /// Bootstrap resamples behind the intervals (0: none).
    pub resamples: usize,
    pub detections: Vec<DetectionRecord>,
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = values.collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Scores a run (from [`super::run_all`]) for `classes`. Outlines are read, and the front
/// end (with `params` and `source`, those of the run) is run again for its segments, only for
/// images with a correct detection. The run's skipped images are left out of the FPPI
/// count, and their instances count as missed. The detection rates at 0.4 FPPI get their
/// bootstrap intervals from `resamples` resamples of the images drawn from `params.seed`
/// (none for 0).
pub fn evaluate(
    dataset: &Dataset,
    run: &EvalRun,
    classes: &[Class],
    params: &Params,
    source: super::EdgeSource,
    resamples: usize,
) -> Result<EvalReport> {
    let pairs = &run.pairs;
    let evaluated = dataset.images.len() - run.skipped.len();
    let mut cache = ImageCache {
        params,
        source,
        outlines: BTreeMap::new(),
        segments: BTreeMap::new(),
    };
    let mut reports = Vec::new();
    let mut records = Vec::new();
    let mut ranked = Vec::new();
    for &class in classes {
        let (report, class_records, class_ranked) =
            evaluate_class(dataset, pairs, evaluated, class, &mut cache)?;
        // A class's correct detections lie in its own images only: their segments are not
        // asked again (and a whole set's would take tens of megabytes).
        cache.segments.clear();
        reports.push(report);
        records.extend(class_records);
        ranked.push(class_ranked);
    }
    let mut in_count = vec![true; dataset.images.len()];
    for (i, _) in &run.skipped {
        in_count[*i] = false;
    }
    let folders: Vec<Class> = dataset.images.iter().map(|e| e.class).collect();
    let intervals = Resampling::new(&folders, &in_count).detection_rate_intervals(
        &ranked,
        FPPI_POINTS[1],
        resamples,
        params.seed,
    );
    let mean_interval = intervals.as_ref().map(|(per, mean)| {
        for (r, i) in reports.iter_mut().zip(per) {
            r.dr_at_0_4_fppi_interval = Some(*i);
        }
        *mean
    });
    let ms: Vec<f64> = pairs.iter().map(|p| p.ms).collect();
    let (ms_per_pair_median, ms_per_pair_p95) = median_p95(&ms);
    let front: Vec<f64> = pairs.iter().map(|p| p.front_end_ms).collect();
    let front_end_ms_median = median_p95(&front).0;
    let stage = |f: fn(&crate::grouping::StageTimes) -> f64| {
        median_p95(&pairs.iter().map(|p| f(&p.stages)).collect::<Vec<_>>()).0
    };
    let stage_ms_median = crate::grouping::StageTimes {
        seeds_ms: stage(|s| s.seeds_ms),
        refine_ms: stage(|s| s.refine_ms),
        walks_ms: stage(|s| s.walks_ms),
        scoring_ms: stage(|s| s.scoring_ms),
    };
    let m = |f: fn(&ClassReport) -> f64| mean(reports.iter().map(f)).unwrap_or(0.0);
    let mean_row = MeanRow {
        dr_at_0_3_fppi: m(|r| r.dr_at_0_3_fppi),
        dr_at_0_4_fppi: m(|r| r.dr_at_0_4_fppi),
        dr_at_0_4_fppi_interval: mean_interval,
        dr_at_0_4_fppi_iou20: m(|r| r.dr_at_0_4_fppi_iou20),
        ap: m(|r| r.ap),
        boundary_precision: mean(reports.iter().filter_map(|r| r.boundary_precision)),
        boundary_recall: mean(reports.iter().filter_map(|r| r.boundary_recall)),
        front_end_recall: mean(reports.iter().filter_map(|r| r.front_end_recall)),
    };
    let skipped = run
        .skipped
        .iter()
        .map(|(i, error)| SkippedImage {
            image: dataset.images[*i].id(),
            error: error.clone(),
            missed_instances: Some(dataset.images[*i].boxes.len()),
        })
        .chain(dataset.set_aside.iter().map(|s| SkippedImage {
            image: s.image.clone(),
            error: s.error.clone(),
            missed_instances: None,
        }))
        .collect();
    Ok(EvalReport {
        dataset: dataset.root.display().to_string(),
        edges: source,
        images: evaluated,
        skipped,
        pairs: pairs.len(),
        ms_per_pair_median,
        ms_per_pair_p95,
        front_end_ms_median,
        stage_ms_median,
        classes: reports,
        mean: mean_row,
        resamples,
        detections: records,
    })
}

/// What the boundary measure reads of an image, read once: its outlines, and the rasterised
/// segments of the front end.
struct ImageCache<'p> {
    params: &'p Params,
    source: super::EdgeSource,
    outlines: BTreeMap<usize, MatchedOutlines>,
    segments: BTreeMap<usize, Vec<[i64; 2]>>,
}

impl ImageCache<'_> {
    fn outlines(&mut self, dataset: &Dataset, image: usize) -> &MatchedOutlines {
        self.outlines.entry(image).or_insert_with(|| {
            let read = dataset.images[image].load_outlines();
            for why in &read.unreadable {
                tracing::warn!("{why}: left out of the boundary measure");
            }
            read
        })
    }

    /// The pixels of all the segments the front end finds in the image's edge map.
    fn segments(&mut self, dataset: &Dataset, image: usize) -> Result<&[[i64; 2]]> {
        if !self.segments.contains_key(&image) {
            let entry = &dataset.images[image];
            let edge_map = self.source == super::EdgeSource::Given;
            // Canny on the channels (`edges.colour`) reads the photograph's colours too: the
            // photograph decoded once for both.
            let (loaded, colour) = if self.params.edges.colour && !edge_map {
                let (gray, colour) = entry.load_frame(self.source)?;
                (gray, colour.ok().flatten())
            } else {
                (entry.load_input(self.source)?, None)
            };
            let input = crate::grouping::FrameInput::gray(&loaded, edge_map);
            let (_, segs) = crate::grouping::front_end(input, colour.as_ref(), self.params)?;
            self.segments.insert(image, rasterise(&segs));
        }
        Ok(&self.segments[&image])
    }
}

/// One class's metrics, its detections' records, and the ranking the bootstrap resamples;
/// `images` is the FPPI denominator.
fn evaluate_class(
    dataset: &Dataset,
    pairs: &[PairResult],
    images: usize,
    class: Class,
    cache: &mut ImageCache<'_>,
) -> Result<(ClassReport, Vec<DetectionRecord>, ClassDetections)> {
    // Each image's boxes of this class (none for the other classes' images).
    let truth: Vec<Vec<Box4>> = dataset
        .images
        .iter()
        .map(|e| {
            if e.class == class {
                e.boxes.clone()
            } else {
                Vec::new()
            }
        })
        .collect();
    let mine: Vec<&PairResult> = pairs.iter().filter(|p| p.class == class).collect();
    let found: Vec<(usize, &crate::grouping::Detection)> = mine
        .iter()
        .flat_map(|p| p.detections.iter().map(move |d| (p.image, d)))
        .collect();
    let scored: Vec<Scored> = found
        .iter()
        .map(|(image, d)| Scored {
            image: *image,
            score: d.score,
            bbox: d.bbox,
        })
        .collect();
    let strict = match_detections(&scored, &truth, IOU_PASCAL);
    let loose = match_detections(&scored, &truth, IOU_LOOSE);
    let mut records = Vec::with_capacity(found.len());
    for (k, (image, d)) in found.iter().enumerate() {
        let gt = &truth[*image];
        let (boundary, front_end_recall) = match strict.matched[k] {
            Some(g) => boundary_of(dataset, cache, *image, &gt[g], g, d)?,
            None => (None, None),
        };
        records.push(DetectionRecord {
            image: dataset.images[*image].id(),
            model: class,
            score: d.score,
            bbox: d.bbox,
            best_iou: gt.iter().map(|b| iou(&d.bbox, b)).fold(0.0, f64::max),
            matched_iou50: strict.matched[k],
            matched_iou20: loose.matched[k],
            boundary,
            front_end_recall,
            segments: d.segments.iter().map(|s| s.to_array()).collect(),
            evidence: d.evidence,
        });
    }
    let ms: Vec<f64> = mine.iter().map(|p| p.ms).collect();
    let (ms_median, ms_p95) = median_p95(&ms);
    let scores: Vec<BoundaryScore> = records.iter().filter_map(|r| r.boundary).collect();
    let report = ClassReport {
        class,
        instances: strict.positives,
        detections: found.len(),
        true_positives: strict.matched.iter().filter(|m| m.is_some()).count(),
        dr_at_0_3_fppi: strict.detection_rate_at(FPPI_POINTS[0], images),
        dr_at_0_4_fppi: strict.detection_rate_at(FPPI_POINTS[1], images),
        dr_at_0_4_fppi_interval: None,
        dr_at_0_4_fppi_iou20: loose.detection_rate_at(FPPI_POINTS[1], images),
        ap: strict.average_precision(),
        boundary_precision: mean(scores.iter().map(|s| s.precision)),
        boundary_recall: mean(scores.iter().map(|s| s.recall)),
        boundary_scored: scores.len(),
        front_end_recall: mean(records.iter().filter_map(|r| r.front_end_recall)),
        ms_median,
        ms_p95,
    };
    let ranked = ClassDetections::new(&scored, &strict, &truth);
    Ok((report, records, ranked))
}

/// The boundary precision / recall of correct detection `d` (matched to box `g`, `bbox`, of
/// `image`) against that instance's ground-truth outline, and the recall all of the image's
/// segments reach on it; none when the instance has no outline.
fn boundary_of(
    dataset: &Dataset,
    cache: &mut ImageCache<'_>,
    image: usize,
    bbox: &Box4,
    g: usize,
    d: &crate::grouping::Detection,
) -> Result<(Option<BoundaryScore>, Option<f64>)> {
    let Some(o) = cache.outlines(dataset, image).per_box[g].as_ref() else {
        return Ok((None, None));
    };
    let outline: Vec<[i64; 2]> = o
        .pixels
        .iter()
        .map(|p| [p[0] as i64, p[1] as i64])
        .collect();
    let tol = boundary_tolerance(bbox);
    let contour = rasterise(&d.segments);
    let all = cache.segments(dataset, image)?;
    Ok((
        Some(boundary_score(&contour, &outline, tol)),
        Some(boundary_score(all, &outline, tol).recall),
    ))
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |v| format!("{v:.3}"))
}

/// A bootstrap interval as the table prints it.
fn interval(v: Option<[f64; 2]>) -> String {
    v.map_or("-".to_string(), |[lo, hi]| format!("{lo:.3}-{hi:.3}"))
}

impl EvalReport {
    /// The results table (Markdown), with the published baselines beside each class.
    pub fn table(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(
            t,
            "| class | DR@0.3 | DR@0.4 (IoU .5) | its {:.0}% interval | DR@0.4 (IoU .2) | AP \
             | boundary P | boundary R | ms/pair (median / p95) | Ferrari IJCV09 @0.3 / @0.4 \
             | chamfer @0.3 / @0.4 |",
            INTERVAL_LEVEL * 100.0
        );
        t.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
        let baseline = |c: Class| BASELINES.iter().find(|b| b.0 == c);
        let pair = |v: Option<[f64; 2]>| v.map_or("-".into(), |[a, b]| format!("{a:.3} / {b:.3}"));
        for r in &self.classes {
            let b = baseline(r.class);
            let _ = writeln!(
                t,
                "| {} | {:.3} | {:.3} | {} | {:.3} | {:.3} | {} | {} | {:.1} / {:.1} | {} | {} |",
                r.class.name(),
                r.dr_at_0_3_fppi,
                r.dr_at_0_4_fppi,
                interval(r.dr_at_0_4_fppi_interval),
                r.dr_at_0_4_fppi_iou20,
                r.ap,
                opt(r.boundary_precision),
                opt(r.boundary_recall),
                r.ms_median,
                r.ms_p95,
                pair(b.map(|b| b.1)),
                pair(b.and_then(|b| b.2)),
            );
        }
        let ferrari = |k: usize| {
            let rates = self.classes.iter().filter_map(|r| baseline(r.class));
            mean(rates.map(|b| b.1[k])).unwrap_or(0.0)
        };
        let m = &self.mean;
        let _ = writeln!(
            t,
            "| mean | {:.3} | {:.3} | {} | {:.3} | {:.3} | {} | {} | {:.1} / {:.1} | {:.3} / {:.3} | |",
            m.dr_at_0_3_fppi,
            m.dr_at_0_4_fppi,
            interval(m.dr_at_0_4_fppi_interval),
            m.dr_at_0_4_fppi_iou20,
            m.ap,
            opt(m.boundary_precision),
            opt(m.boundary_recall),
            self.ms_per_pair_median,
            self.ms_per_pair_p95,
            ferrari(0),
            ferrari(1),
        );
        let _ = writeln!(
            t,
            "\n{} images, {} image-model pairs, {} detections; FPPI over all {} images; {}. \
             Baselines: published, on all 255 images (this set may be a subset). \
             Front end (edges, segments, center points): median {:.1} ms per pair; then {} \
             (medians). Boundary recall bound, all of the image's segments on the outlines of \
             the correct detections: {}. {}",
            self.images,
            self.pairs,
            self.detections.len(),
            self.images,
            match self.edges {
                super::EdgeSource::Given => "edges: the dataset's edge maps",
                super::EdgeSource::Canny => "edges: Canny on the photographs",
            },
            self.front_end_ms_median,
            self.stage_ms_median,
            self.classes
                .iter()
                .map(|r| format!("{} {}", r.class.name(), opt(r.front_end_recall)))
                .chain([format!("mean {}", opt(self.mean.front_end_recall))])
                .collect::<Vec<_>>()
                .join(", "),
            if self.resamples > 0 {
                format!(
                    "Intervals: the {:.0}% percentile bootstrap of {} resamples of the images, \
                     drawn within each class folder (how far another draw of images of the \
                     same kind could move the rate).",
                    INTERVAL_LEVEL * 100.0,
                    self.resamples
                )
            } else {
                "Intervals: none (no resamples).".to_string()
            },
        );
        if !self.skipped.is_empty() {
            let missed: usize = self.skipped.iter().filter_map(|s| s.missed_instances).sum();
            let _ = writeln!(
                t,
                "\n{} image(s) SKIPPED, not in the FPPI count; {missed} instance(s) of theirs \
                 count as missed (an image whose ground truth is unreadable counts none):",
                self.skipped.len()
            );
            for s in &self.skipped {
                let _ = writeln!(t, "- {}: {}", s.image, s.error);
            }
        }
        t
    }
}
