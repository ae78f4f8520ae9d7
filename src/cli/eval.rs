//! `contour_grouping eval`: the ETHZ Shape Classes protocol with the hand-drawn models
//! (every class's model on every image; DR at 0.3/0.4 FPPI, AP, boundary P/R, timing).

use std::path::PathBuf;

use anyhow::{Context, bail};
use contour_grouping::eval::{self, Class, Dataset};

use super::common::ConfigArgs;

/// Arguments of `eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The ETHZ Shape Classes folder (class folders and `models/`).
    #[arg(long, env = "CG_ETHZ", value_name = "DIR")]
    dataset: PathBuf,
    /// The hand drawings to build the class models from (`applelogo.tif`, `bottle.tif`,
    /// `giraffe.tif`, `mug.tif`, `swan.tif`; 1-bit line drawings or filled masks), when not
    /// the dataset's own `models/`: your own drawings, or a copy of the set without them.
    #[arg(long, value_name = "DIR")]
    models: Option<PathBuf>,
    /// Models to run, comma-separated (default: all five). The images of every class are
    /// still searched.
    #[arg(long, value_delimiter = ',', value_name = "CLASS,...")]
    classes: Vec<String>,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Keep only the first N images (by name) of each class, for quick tuning runs.
    #[arg(long, alias = "limit", value_name = "N")]
    images_per_class: Option<usize>,
    /// Write every detection and the per-class metrics here (JSON).
    #[arg(long, value_name = "RESULTS.json")]
    out: Option<PathBuf>,
    /// Bootstrap resamples of the images (drawn within each class folder, from `--seed`)
    /// behind the 90% intervals of the detection rates at 0.4 FPPI; 0: no intervals.
    #[arg(long, default_value_t = 1000, value_name = "N")]
    bootstrap: usize,
    /// Fail (exit 1) if the mean detection rate at 0.4 FPPI (IoU 0.5) is below this.
    #[arg(long, value_name = "X")]
    min_mean_dr: Option<f64>,
    /// Fail (exit 1) if the mean boundary precision of the correct detections is below this
    /// (or none could be measured).
    #[arg(long, value_name = "X")]
    min_boundary_precision: Option<f64>,
    /// Fail (exit 1) if their mean boundary recall is below this (or none could be measured).
    #[arg(long, value_name = "X")]
    min_boundary_recall: Option<f64>,
    /// Fail (exit 1, after writing the results) if any image could not be evaluated. Without
    /// it such images are skipped, named in the table and the results, and their instances
    /// count as missed.
    #[arg(long)]
    strict: bool,
    /// Where the front end's edges come from: the dataset's edge maps (`given`, the
    /// benchmark's protocol: ETHZ's Berkeley `*_edges.tif`), or Canny on the photographs
    /// (`canny`, as the node runs on camera images; `edges.canny_*` parameters).
    #[arg(long, value_enum, default_value_t = Edges::Given)]
    edges: Edges,
    #[command(flatten)]
    config: ConfigArgs,
}

/// `eval --edges`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Edges {
    Given,
    Canny,
}

impl From<Edges> for eval::EdgeSource {
    fn from(e: Edges) -> Self {
        match e {
            Edges::Given => eval::EdgeSource::Given,
            Edges::Canny => eval::EdgeSource::Canny,
        }
    }
}

/// Runs the evaluation, prints the table, writes the results, checks the floor.
pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    let params = args.config.load()?;
    let dataset = open_dataset(&args)?;
    let classes = classes(&args)?;
    let jobs = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    if jobs == 0 {
        bail!("--jobs must be at least 1");
    }
    let models = eval::build_models(&dataset, &classes, &params)?;
    tracing::info!(
        images = dataset.images.len(),
        models = models.len(),
        jobs,
        "running every model on every image"
    );
    let bar = indicatif::ProgressBar::new(dataset.images.len() as u64);
    let start = std::time::Instant::now();
    let source = eval::EdgeSource::from(args.edges);
    let run = eval::run_all(&dataset, &models, &params, source, jobs, &|done, _| {
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let report = eval::report::evaluate(&dataset, &run, &classes, &params, source, args.bootstrap)?;
    if report.images == 0 {
        let (image, error) = report
            .skipped
            .first()
            .map(|s| (s.image.as_str(), s.error.as_str()))
            .unwrap_or_default();
        bail!("no image could be evaluated; the first, {image}: {error}");
    }
    // The results file first, then the printout, then the floor's verdict: a reader of
    // stdout that stops early (`| head`) loses neither the file nor a failed floor.
    if let Some(path) = &args.out {
        let text = serde_json::to_string_pretty(&report)?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    let floors = floors(&args, &report.mean);
    let printed = (|| -> anyhow::Result<()> {
        out!("{}", report.table());
        outln!("wall time {wall:.1} s with {jobs} job(s)");
        if let Some(path) = &args.out {
            outln!("wrote {}", path.display());
        }
        for (what, got, floor) in &floors {
            if let Some(got) = got.filter(|g| g >= floor) {
                outln!("{what} {got:.3} >= floor {floor:.3}");
            }
        }
        Ok(())
    })();
    check_floors(&floors)?;
    if args.strict && !report.skipped.is_empty() {
        bail!(
            "{} image(s) could not be evaluated (--strict), the first {}: {}",
            report.skipped.len(),
            report.skipped[0].image,
            report.skipped[0].error
        );
    }
    printed
}

/// The dataset, its models folder as asked, cut to `--images-per-class`; what was set
/// aside while reading it is logged.
fn open_dataset(args: &EvalArgs) -> anyhow::Result<Dataset> {
    let mut dataset = Dataset::open(&args.dataset)
        .with_context(|| format!("reading the dataset at {}", args.dataset.display()))?;
    if let Some(dir) = &args.models {
        dataset.models_dir = dir.clone();
    }
    for f in &dataset.stray_outlines {
        tracing::warn!(
            "{}: outline file of no image, left out of the boundary measure",
            f.display()
        );
    }
    for s in &dataset.set_aside {
        tracing::warn!("{}: set aside, not evaluated: {}", s.image, s.error);
    }
    if let Some(n) = args.images_per_class {
        if n == 0 {
            bail!("--images-per-class must be at least 1");
        }
        dataset.truncate_per_class(n);
    }
    Ok(dataset)
}

/// The classes whose models run: `--classes`, or all five.
fn classes(args: &EvalArgs) -> anyhow::Result<Vec<Class>> {
    if args.classes.is_empty() {
        return Ok(Class::ALL.to_vec());
    }
    Ok(args
        .classes
        .iter()
        .map(|c| Class::parse(c))
        .collect::<Result<Vec<_>, _>>()?)
}

/// A floor asked for: what, its value if measured, the floor.
type Floor = (&'static str, Option<f64>, f64);

/// The floors asked for on the command line, with the values measured.
fn floors(args: &EvalArgs, m: &eval::report::MeanRow) -> Vec<Floor> {
    [
        ("mean DR@0.4 FPPI", Some(m.dr_at_0_4_fppi), args.min_mean_dr),
        (
            "mean boundary precision",
            m.boundary_precision,
            args.min_boundary_precision,
        ),
        (
            "mean boundary recall",
            m.boundary_recall,
            args.min_boundary_recall,
        ),
    ]
    .into_iter()
    .filter_map(|(what, got, floor)| floor.map(|f| (what, got, f)))
    .collect()
}

/// An error naming the first floor not reached (or not measured).
fn check_floors(floors: &[Floor]) -> anyhow::Result<()> {
    let Some((what, got, floor)) = floors
        .iter()
        .find(|(_, got, floor)| got.is_none_or(|g| g < *floor))
    else {
        return Ok(());
    };
    match got {
        Some(got) => bail!(
            "{what} is {got:.3}, below the required {floor:.3} (the floor in \
             tests/ethz_floor.json)"
        ),
        None => bail!(
            "{what}: no correct detection had an outline to measure, against the required \
             {floor:.3}"
        ),
    }
}
