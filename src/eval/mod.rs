//! Evaluation on ETHZ Shape Classes with one hand-drawn model per class (the protocol of
//! Ferrari et al., ECCV 2006 / IJCV 2009, which the paper's follow-up, Lu et al. ICCV 2009,
//! also uses): every class's model is run on every image of the set, the other classes'
//! images being negatives; detections are matched to ground truth by PASCAL IoU >= 0.5 (and
//! 0.2); the detection rate is read at 0.3 and 0.4 false positives per image; grouped
//! contours of correct detections are scored against the ground-truth outlines.
//!
//! ACCURACY FLOOR: `tests/ethz_floor.json` (`{"mean_dr_at_0_4_fppi": X}`). `.ci/test` runs
//! `contour_grouping eval --dataset $CG_ETHZ --jobs 2 --min-mean-dr X` in release and fails
//! when the mean detection rate at 0.4 FPPI (IoU 0.5) over the five classes falls below X.
//! Raise X as the engine improves (to a value it reaches with a little margin).

pub mod dataset;
pub mod metrics;
pub mod report;
mod thin;

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use crate::error::{Error, Result};
use crate::grouping::{Detection, FrameInput, NoObserver, Pipeline};
use crate::model::ShapeModel;
use crate::params::Params;

pub use dataset::{Class, Dataset, EdgeSource, ImageEntry};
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

/// Builds each class's model from its hand drawing (`models/<class>.tif`, a 1-bit line
/// drawing) with [`crate::model::build_from_image`].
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
/// `progress(done, total)` is called after each image. After an error no new image is
/// started, and the first error in image order is returned; a panic in the pipeline becomes
/// an error naming the image.
pub fn run_all(
    dataset: &Dataset,
    models: &[ClassModel],
    params: &Params,
    source: EdgeSource,
    jobs: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<PairResult>> {
    let pipelines = models
        .iter()
        .map(|m| Pipeline::new(params.clone(), vec![m.model.clone()]))
        .collect::<Result<Vec<_>>>()?;
    let total = dataset.images.len();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let slots: Mutex<Vec<Option<Result<Vec<PairResult>>>>> =
        Mutex::new((0..total).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= total || failed.load(Ordering::Relaxed) {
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
                    failed.fetch_or(result.is_err(), Ordering::Relaxed);
                    slots.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(result);
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                }
            });
        }
    });
    let slots = slots.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut pairs = Vec::with_capacity(total * models.len());
    let mut skipped = None;
    for (i, slot) in slots.into_iter().enumerate() {
        match slot {
            Some(result) => pairs.extend(result?),
            None => skipped = skipped.or(Some(i)),
        }
    }
    if let Some(i) = skipped {
        return Err(Error::input(dataset.images[i].id(), "was not processed"));
    }
    Ok(pairs)
}

fn run_image(
    dataset: &Dataset,
    index: usize,
    models: &[ClassModel],
    pipelines: &[Pipeline],
    source: EdgeSource,
) -> Result<Vec<PairResult>> {
    let loaded = dataset.images[index].load_input(source)?;
    models
        .iter()
        .zip(pipelines)
        .map(|(m, pipeline)| {
            let start = std::time::Instant::now();
            let result = pipeline.run(
                FrameInput::gray(&loaded, source == EdgeSource::Given),
                &mut NoObserver,
            )?;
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
    use crate::synth::{Placement, SceneSpec, render};

    /// A dataset of one synthetic bottle per class folder whose shipped edge maps are blank:
    /// the given edges find nothing there, Canny on the photographs finds each bottle.
    #[test]
    fn canny_runs_on_the_photographs_and_given_edges_on_the_edge_maps() {
        let root = tempfile::tempdir().unwrap();
        let scene = render(&SceneSpec {
            width: 200,
            height: 200,
            objects: vec![Placement {
                shape: "bottle".into(),
                center: [100.0, 100.0],
                height: 150.0,
                rotation: 0.0,
            }],
            seed: 3,
            ..SceneSpec::default()
        })
        .unwrap();
        let truth = scene.truth.objects[0].bbox;
        for class in Class::ALL {
            let dir = root.path().join(class.dir());
            std::fs::create_dir_all(&dir).unwrap();
            scene.image.save(dir.join("one.jpg")).unwrap();
            image::GrayImage::new(200, 200)
                .save(dir.join("one_edges.tif"))
                .unwrap();
            let gt = format!("{} {} {} {}\n", truth[0], truth[1], truth[2], truth[3]);
            std::fs::write(dir.join(format!("one_{}.groundtruth", class.name())), gt).unwrap();
        }
        let dataset = Dataset::open(root.path()).unwrap();
        let params = Params::default();
        let models = vec![ClassModel {
            class: Class::Bottles,
            model: crate::model::build_builtin("bottle", &params.model).unwrap(),
        }];
        let run = |source| run_all(&dataset, &models, &params, source, 1, &|_, _| {}).unwrap();
        let given = run(EdgeSource::Given);
        assert_eq!(given.len(), 5);
        assert!(
            given.iter().all(|p| p.detections.is_empty()),
            "blank edge maps"
        );
        let canny = run(EdgeSource::Canny);
        assert_eq!(canny.len(), 5);
        for pair in &canny {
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
        )
        .unwrap();
        assert_eq!(report.edges, EdgeSource::Canny);
        assert_eq!(report.classes[0].dr_at_0_4_fppi, 1.0);
        assert!(report.table().contains("edges: Canny on the photographs"));
    }
}
