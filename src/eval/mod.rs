//! Evaluation on ETHZ Shape Classes with one hand-drawn model per class (the protocol of
//! Ferrari et al., ECCV 2006 / IJCV 2009, which the paper's follow-up, Lu et al. ICCV 2009,
//! also uses): every class's model is run on every image of the set, the other classes'
//! images being negatives; detections are matched to ground truth by PASCAL IoU >= 0.5 (and
//! 0.2); the detection rate is read at 0.3 and 0.4 false positives per image; grouped
//! contours of correct detections are scored against the ground-truth outlines.
//!
//! ACCURACY FLOORS: `tests/ethz_floor.json` (`{"mean_dr_at_0_4_fppi": X,
//! "mean_boundary_precision": P, "mean_boundary_recall": R}`). `.ci/test` runs
//! `contour_grouping eval --dataset $CG_ETHZ --jobs 2 --min-mean-dr X --min-boundary-precision P
//! --min-boundary-recall R` in release and fails when the mean detection rate at 0.4 FPPI (IoU
//! 0.5) over the five classes, or the mean boundary precision or recall of the correct
//! detections, falls below its floor. Raise them as the engine improves (to values it reaches
//! with a little margin).

pub mod bootstrap;
pub mod dataset;
pub mod metrics;
mod outlines;
pub mod report;

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::{Error, Result};
use crate::grouping::{Detection, FrameInput, NoObserver, Pipeline};
use crate::model::ShapeModel;
use crate::params::Params;

pub use dataset::{Class, Dataset, EdgeSource, ImageEntry, SetAside};
pub use report::{ClassReport, EvalReport};

/// One class's model, ready to run.
#[derive(Debug, Clone)]
pub struct ClassModel {
    pub class: Class,
    pub model: ShapeModel,
}

/// The detections of one model on one image, and how long the pipeline took.
#[derive(Debug, Clone, PartialEq)]
pub struct PairResult {
    /// Index into `Dataset::images`.
    pub image: usize,
    /// The class whose model ran.
    pub class: Class,
    pub detections: Vec<Detection>,
    /// Wall time of `Pipeline::run` (milliseconds).
    pub ms: f64,
    /// Of which the front end: edges, segments and center points (milliseconds).
    pub front_end_ms: f64,
    /// And the detector's stages after it.
    pub stages: crate::grouping::StageTimes,
}

/// What [`run_all`] returns: the pairs of the images it could run, and the images it could
/// not (an edge map missing, unreadable or of another size than its image; a pipeline
/// error), each with its error. One bad image does not cost the rest of the run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EvalRun {
    pub pairs: Vec<PairResult>,
    /// `(index into Dataset::images, error)`, in image order.
    pub skipped: Vec<(usize, String)>,
}

/// Builds each class's model from its hand drawing, a 1-bit line drawing (`<class>.tif` in
/// [`Dataset::models_dir`], the dataset's `models/` by default), with
/// [`crate::model::build_from_image`].
pub fn build_models(
    dataset: &Dataset,
    classes: &[Class],
    params: &Params,
) -> Result<Vec<ClassModel>> {
    classes
        .iter()
        .map(|&class| {
            let path = dataset.model_path(class);
            let drawing = image::DynamicImage::ImageLuma8(crate::edges::load_gray(&path)?);
            let source = path.display().to_string();
            let model =
                crate::model::build_from_image(&drawing, class.name(), &source, &params.model)?;
            Ok(ClassModel { class, model })
        })
        .collect()
}

/// Runs every model on every image with `jobs` worker threads, the front end on the edges
/// `source` says.
///
/// Work is handed out image by image (the edge map is read once and all models run on it);
/// results are stored by image index, so they do not depend on `jobs` or on scheduling.
/// `progress(done, total)` is called after each image. An image whose input cannot be read
/// or whose run fails (a panic in the pipeline included) is skipped with its error, which
/// is also logged; the run goes on with the next.
pub fn run_all(
    dataset: &Dataset,
    models: &[ClassModel],
    params: &Params,
    source: EdgeSource,
    jobs: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<EvalRun> {
    let pipelines = models
        .iter()
        .map(|m| Pipeline::new(params.clone(), vec![m.model.clone()]))
        .collect::<Result<Vec<_>>>()?;
    let total = dataset.images.len();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Result<Vec<PairResult>>>>> =
        Mutex::new((0..total).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= total {
                        break;
                    }
                    let run = || run_image(dataset, i, models, &pipelines, source);
                    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(run))
                        .unwrap_or_else(|panic| {
                            let why = panic
                                .downcast_ref::<String>()
                                .map(String::as_str)
                                .or_else(|| panic.downcast_ref::<&str>().copied())
                                .unwrap_or("unknown cause");
                            Err(Error::input(
                                dataset.images[i].id(),
                                format!("the pipeline panicked: {why}"),
                            ))
                        });
                    if let Err(e) = &result {
                        tracing::warn!("skipped: {e}");
                    }
                    slots.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(result);
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                }
            });
        }
    });
    let slots = slots.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut run = EvalRun {
        pairs: Vec::with_capacity(total * models.len()),
        skipped: Vec::new(),
    };
    for (i, slot) in slots.into_iter().enumerate() {
        match slot {
            Some(Ok(pairs)) => run.pairs.extend(pairs),
            Some(Err(e)) => run.skipped.push((i, e.to_string())),
            // Every index below `total` is handed out once, and its worker stores a result.
            None => return Err(Error::input(dataset.images[i].id(), "was not processed")),
        }
    }
    Ok(run)
}

fn run_image(
    dataset: &Dataset,
    index: usize,
    models: &[ClassModel],
    pipelines: &[Pipeline],
    source: EdgeSource,
) -> Result<Vec<PairResult>> {
    // The photograph's colours weigh the detections (`detection.region_power`); an image
    // whose photograph cannot be decoded is still evaluated, without them.
    let (loaded, colour) = dataset.images[index].load_frame(source)?;
    let colour = match colour {
        Ok(c) => c,
        Err(e) => {
            tracing::warn!(image = %dataset.images[index].id(), "no colour image, region contrast left out: {e}");
            None
        }
    };
    models
        .iter()
        .zip(pipelines)
        .map(|(m, pipeline)| {
            let start = std::time::Instant::now();
            let result = pipeline
                .run_coloured(
                    FrameInput::gray(&loaded, source == EdgeSource::Given),
                    colour.as_ref(),
                    &mut NoObserver,
                )
                .map_err(|e| Error::input(dataset.images[index].id(), e))?;
            Ok(PairResult {
                image: index,
                class: m.class,
                ms: start.elapsed().as_secs_f64() * 1e3,
                front_end_ms: result.stats.front_end_ms,
                stages: result.stats.stages,
                detections: result.detections,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Placement, Scene, SceneSpec, render};

    /// One synthetic bottle on a 200 x 200 image.
    fn bottle_scene() -> Scene {
        render(&SceneSpec {
            width: 200,
            height: 200,
            objects: vec![Placement::upright("bottle", [100.0, 100.0], 150.0)],
            seed: 3,
            ..SceneSpec::default()
        })
        .unwrap()
    }

    /// Writes image `stem` of `class` under `root`: the scene's photograph, `edges` as its
    /// edge map (none: no edge map file), and the scene's object box as its ground truth.
    fn write_image(
        root: &std::path::Path,
        class: Class,
        stem: &str,
        scene: &Scene,
        edges: Option<&image::GrayImage>,
    ) {
        let dir = root.join(class.dir());
        std::fs::create_dir_all(&dir).unwrap();
        scene.image.save(dir.join(format!("{stem}.jpg"))).unwrap();
        if let Some(edges) = edges {
            edges.save(dir.join(format!("{stem}_edges.tif"))).unwrap();
        }
        let b = scene.truth.objects[0].bbox;
        let gt = format!("{} {} {} {}\n", b[0], b[1], b[2], b[3]);
        std::fs::write(dir.join(format!("{stem}_{}.groundtruth", class.name())), gt).unwrap();
    }

    fn bottle_model(params: &Params) -> Vec<ClassModel> {
        vec![ClassModel {
            class: Class::Bottles,
            model: crate::model::build_builtin("bottle", &params.model).unwrap(),
        }]
    }

    /// A dataset of one synthetic bottle per class folder whose shipped edge maps are blank:
    /// the given edges find nothing there, Canny on the photographs finds each bottle.
    #[test]
    fn canny_runs_on_the_photographs_and_given_edges_on_the_edge_maps() {
        let root = tempfile::tempdir().unwrap();
        let scene = bottle_scene();
        let truth = scene.truth.objects[0].bbox;
        let blank = image::GrayImage::new(200, 200);
        for class in Class::ALL {
            write_image(root.path(), class, "one", &scene, Some(&blank));
        }
        let dataset = Dataset::open(root.path()).unwrap();
        let params = Params::default();
        let models = bottle_model(&params);
        let run = |source| run_all(&dataset, &models, &params, source, 1, &|_, _| {}).unwrap();
        let given = run(EdgeSource::Given);
        assert!(given.skipped.is_empty(), "{:?}", given.skipped);
        assert_eq!(given.pairs.len(), 5);
        assert!(
            given.pairs.iter().all(|p| p.detections.is_empty()),
            "blank edge maps"
        );
        let canny = run(EdgeSource::Canny);
        assert_eq!(canny.pairs.len(), 5);
        for pair in &canny.pairs {
            let best = pair.detections.first().expect("Canny finds the bottle");
            assert!(
                crate::grouping::nms::iou(&best.bbox, &truth) > 0.7,
                "{:?} against {truth:?}",
                best.bbox
            );
        }
        let report = report::evaluate(
            &dataset,
            &canny,
            &[Class::Bottles],
            &params,
            EdgeSource::Canny,
            100,
        )
        .unwrap();
        assert_eq!(report.edges, EdgeSource::Canny);
        assert_eq!(report.classes[0].dr_at_0_4_fppi, 1.0);
        // Every resample finds every drawn bottle.
        assert_eq!(report.classes[0].dr_at_0_4_fppi_interval, Some([1.0, 1.0]));
        assert_eq!(report.mean.dr_at_0_4_fppi_interval, Some([1.0, 1.0]));
        assert!(report.table().contains("| 1.000-1.000 |"));
        assert!(report.table().contains("bootstrap of 100 resamples"));
        assert!(report.table().contains("edges: Canny on the photographs"));
        assert!(report.skipped.is_empty() && !report.table().contains("SKIPPED"));
    }

    /// One bad file costs its image, not the run: an image without its edge map, one whose
    /// edge map is of another size, and one whose ground truth does not parse are skipped
    /// and named; the first two's bottles count as missed and they leave the FPPI count.
    #[test]
    fn bad_images_are_skipped_named_and_their_instances_count_as_missed() {
        let root = tempfile::tempdir().unwrap();
        let scene = bottle_scene();
        let outline = scene.outline();
        for class in Class::ALL {
            write_image(root.path(), class, "good", &scene, Some(&outline));
        }
        write_image(root.path(), Class::Bottles, "lost", &scene, None);
        let small = image::GrayImage::new(100, 100);
        write_image(root.path(), Class::Bottles, "small", &scene, Some(&small));
        write_image(root.path(), Class::Mugs, "torn", &scene, Some(&outline));
        std::fs::write(root.path().join("Mugs/torn_mugs.groundtruth"), "1 2 x 4\n").unwrap();

        let dataset = Dataset::open(root.path()).unwrap();
        assert_eq!(dataset.images.len(), 7);
        let params = Params::default();
        let models = bottle_model(&params);
        let run = run_all(&dataset, &models, &params, EdgeSource::Given, 2, &|_, _| {}).unwrap();
        let skipped: Vec<(String, &str)> = run
            .skipped
            .iter()
            .map(|(i, e)| (dataset.images[*i].id(), e.as_str()))
            .collect();
        assert_eq!(skipped.len(), 2, "{skipped:?}");
        assert_eq!(skipped[0].0, "Bottles/lost");
        assert!(skipped[0].1.contains("lost_edges.tif") && skipped[0].1.contains("missing"));
        assert_eq!(skipped[1].0, "Bottles/small");
        assert!(skipped[1].1.contains("is 100x100 but its image is 200x200"));
        assert_eq!(run.pairs.len(), 5, "the five good images ran");
        assert!(run.pairs.iter().all(|p| !p.detections.is_empty()));

        let report = report::evaluate(
            &dataset,
            &run,
            &[Class::Bottles],
            &params,
            EdgeSource::Given,
            1000,
        )
        .unwrap();
        assert_eq!(
            report.images, 5,
            "the FPPI count leaves the skipped images out"
        );
        let bottles = &report.classes[0];
        assert_eq!(
            bottles.instances, 3,
            "the skipped images' bottles still count"
        );
        assert!((bottles.dr_at_0_4_fppi - 1.0 / 3.0).abs() < 1e-12);
        // Resampled, the skipped images are drawn as often as the good one and their bottles
        // stay missed: the good image is left out of about 30% of the draws (rate 0), and
        // drawn three times (rate 1) in under 5%.
        let [lo, hi] = bottles.dr_at_0_4_fppi_interval.expect("1000 resamples");
        assert_eq!(lo, 0.0);
        assert!(
            (1.0 / 3.0 - 1e-12..=2.0 / 3.0 + 1e-12).contains(&hi),
            "{hi}"
        );
        let named: Vec<(&str, Option<usize>)> = report
            .skipped
            .iter()
            .map(|s| (s.image.as_str(), s.missed_instances))
            .collect();
        assert_eq!(
            named,
            [
                ("Bottles/lost", Some(1)),
                ("Bottles/small", Some(1)),
                ("Mugs/torn", None)
            ]
        );
        let table = report.table();
        assert!(table.contains("3 image(s) SKIPPED"), "{table}");
        assert!(
            table.contains("2 instance(s) of theirs count as missed"),
            "{table}"
        );
        assert!(table.contains("- Mugs/torn: ") && table.contains("`x` is not a number"));
    }
}
