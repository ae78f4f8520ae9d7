//! `contour_grouping replay`: run the method over a rosbag2 MCAP recording and record the
//! results, and `replay make-bag`: record a synthetic sequence as such a bag.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, bail};
use contour_grouping::interfaces::{ImageLimits, MarkerStyle};
use contour_grouping::replay::bagmaker::{BagSpec, FrameFormat, make_bag};
use contour_grouping::replay::{
    DEFAULT_FRAME_SETTINGS, FrameSettings, Layout, Progress, ReplayOptions, ReplaySummary,
};
use contour_grouping::synth::{Placement, SceneSpec};
use contour_grouping::{Params, Pipeline, ShapeModel};

use super::common::{ConfigArgs, numbers};
use super::rerun::RerunArgs;

/// Arguments of `replay`.
#[derive(Debug, clap::Args)]
#[command(subcommand_negates_reqs = true, args_conflicts_with_subcommands = true)]
pub struct ReplayArgs {
    #[command(subcommand)]
    pub action: Option<ReplayAction>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// What `replay` can do besides replaying.
#[derive(Debug, clap::Subcommand)]
pub enum ReplayAction {
    /// Record a synthetic sequence (an object moving through clutter) as a rosbag2 MCAP bag.
    MakeBag(MakeBagArgs),
}

/// Arguments of a replay run.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The recording: a .mcap file or a rosbag2 directory (metadata.yaml + .mcap files).
    #[arg(short, long, required = true, value_name = "BAG")]
    pub input: Option<PathBuf>,
    /// Where to record the results: a .mcap file, or a rosbag2 directory with --rosbag2-dir.
    #[arg(short, long, required = true, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// Image topic to process (repeatable); default: every image topic of the bag.
    #[arg(long = "topic", value_name = "TOPIC")]
    pub topics: Vec<String>,
    /// Shape model: builtin:NAME, a model .json, a drawing, or a folder of .json models
    /// (repeatable); default: the models in config/models/ (builtin:bottle without it).
    #[arg(long = "model", value_name = "MODEL")]
    pub models: Vec<String>,
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Record only the results, not the input messages.
    #[arg(long)]
    pub no_passthrough: bool,
    /// Frames processed in parallel (output order is kept).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Write a rosbag2 directory (OUT/metadata.yaml and OUT/OUT_0.mcap) instead of one file.
    #[arg(long)]
    pub rosbag2_dir: bool,
    /// Namespace of the result topics (`<node>/contours`, `<node>/markers`).
    #[arg(long, default_value = "/contour_grouping")]
    pub node: String,
    /// Metres per image pixel of the markers (x right, y down in the image's frame).
    #[arg(long, default_value_t = DEFAULT_FRAME_SETTINGS.style.metres_per_pixel)]
    pub metres_per_pixel: f64,
    /// Width of the marker lines (pixels).
    #[arg(long, default_value_t = DEFAULT_FRAME_SETTINGS.style.line_width_px)]
    pub line_width_px: f64,
    /// Height of the marker labels (pixels).
    #[arg(long, default_value_t = DEFAULT_FRAME_SETTINGS.style.text_height_px)]
    pub text_height_px: f64,
    /// Largest image (width * height) decoded; bigger frames are skipped.
    #[arg(long, default_value_t = DEFAULT_FRAME_SETTINGS.limits.max_pixels)]
    pub max_pixels: u64,
    /// The image topics carry edge-strength maps (mono8, 0..255), not photographs: threshold
    /// them (`edges.edge_map_*`) rather than run Canny (the node's `input_is_edge_map`).
    #[arg(long)]
    pub edge_map_input: bool,
    /// Process every N-th image of each topic (the others are only copied), e.g. to sample a
    /// long recording.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub every: usize,
    /// One Rerun recording of all frames (frames then run one at a time, in bag order).
    #[command(flatten)]
    pub rerun: RerunArgs,
}

/// Arguments of `replay make-bag`.
#[derive(Debug, clap::Args)]
pub struct MakeBagArgs {
    /// Output .mcap file (or rosbag2 directory with --rosbag2-dir).
    #[arg(short, long)]
    pub out: PathBuf,
    #[arg(long)]
    pub rosbag2_dir: bool,
    /// mono8 or rgb8 (sensor_msgs/Image), png or jpeg (sensor_msgs/CompressedImage).
    #[arg(long, default_value = "mono8")]
    pub format: String,
    /// The moving object: SHAPE:X,Y,HEIGHT[,ROT_DEG] (first frame; pixels, degrees).
    #[arg(long, default_value = "bottle:60,120,140")]
    pub object: String,
    /// Motion per frame DX,DY (pixels).
    #[arg(long, default_value = "6,0", value_name = "DX,DY")]
    pub velocity: String,
    #[arg(long, default_value_t = 320)]
    pub width: u32,
    #[arg(long, default_value_t = 240)]
    pub height: u32,
    #[arg(long, default_value_t = 30)]
    pub frames: usize,
    /// Distinct frames; the motion starts over after this many (0 = all frames distinct).
    #[arg(long, default_value_t = 0)]
    pub period: usize,
    #[arg(long, default_value_t = 10.0)]
    pub fps: f64,
    #[arg(long, default_value = "/camera/image_raw")]
    pub topic: String,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value_t = 25)]
    pub clutter_lines: usize,
    #[arg(long, default_value_t = 4)]
    pub clutter_shapes: usize,
    #[arg(long, default_value_t = 4.0)]
    pub noise: f64,
}

/// Runs `replay` or `replay make-bag`.
pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    match args.action {
        Some(ReplayAction::MakeBag(m)) => make(m),
        None => {
            let summary = replay_with(&args.run)?;
            print_summary(&summary)
        }
    }
}

fn make(args: MakeBagArgs) -> anyhow::Result<()> {
    let (shape, rest) = args
        .object
        .split_once(':')
        .context("--object: expected SHAPE:X,Y,HEIGHT[,ROT_DEG]")?;
    let v = numbers(rest, "--object")?;
    if !(3..=4).contains(&v.len()) || v[2] <= 0.0 {
        bail!(
            "--object {}: expected SHAPE:X,Y,HEIGHT[,ROT_DEG] with HEIGHT > 0",
            args.object
        );
    }
    let vel = numbers(&args.velocity, "--velocity")?;
    if vel.len() != 2 {
        bail!("--velocity: expected DX,DY");
    }
    let spec = BagSpec {
        scene: SceneSpec {
            width: args.width,
            height: args.height,
            objects: vec![Placement {
                shape: shape.to_string(),
                center: [v[0], v[1]],
                height: v[2],
                rotation: v.get(3).copied().unwrap_or(0.0).to_radians(),
            }],
            clutter_lines: args.clutter_lines,
            clutter_shapes: args.clutter_shapes,
            noise_sigma: args.noise,
            seed: args.seed,
            ..SceneSpec::default()
        },
        velocity: [vel[0], vel[1]],
        frames: args.frames,
        period: args.period,
        fps: args.fps,
        format: args.format.parse::<FrameFormat>()?,
        topic: args.topic.clone(),
        ..BagSpec::default()
    };
    let layout = if args.rosbag2_dir {
        Layout::Rosbag2Dir
    } else {
        Layout::File
    };
    let rec = make_bag(&spec, &args.out, layout)?;
    let size = std::fs::metadata(&rec.mcap).map(|m| m.len()).unwrap_or(0);
    outln!(
        "wrote {} messages ({} frames on {}) to {} ({:.1} MB)",
        rec.message_count,
        args.frames,
        args.topic,
        rec.directory.as_ref().unwrap_or(&rec.mcap).display(),
        size as f64 / 1e6
    );
    Ok(())
}

/// The models to search for: each spec is `builtin:NAME` (a built-in silhouette), a model
/// `.json`, a drawing or mask image (built like `contour_grouping model`), or a folder of
/// `.json` models. No spec: the models in `config/models/`, or, where that folder is
/// missing, the built-in bottle (the live node's default).
pub fn load_models(specs: &[String], params: &Params) -> anyhow::Result<Vec<ShapeModel>> {
    let specs: Vec<String> = if specs.is_empty() {
        let dir = super::demo::repo_path("config/models");
        if dir.is_dir() {
            vec![dir.display().to_string()]
        } else {
            tracing::info!("{} not found: using builtin:bottle", dir.display());
            vec!["builtin:bottle".to_string()]
        }
    } else {
        specs.to_vec()
    };
    let mut models = Vec::new();
    for spec in &specs {
        let p = PathBuf::from(spec);
        if !p.is_dir() {
            models.push(super::detect::load_model(spec, params)?);
            continue;
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(&p)
            .with_context(|| format!("reading {}", p.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|f| f.extension().is_some_and(|x| x == "json"))
            .collect();
        files.sort();
        if files.is_empty() {
            bail!("model folder {} holds no .json model", p.display());
        }
        for f in files {
            models.push(ShapeModel::load(&f)?);
        }
    }
    Ok(models)
}

/// Replays with a progress bar on a terminal; Ctrl-C stops reading and finishes the output.
pub fn replay_with(args: &RunArgs) -> anyhow::Result<ReplaySummary> {
    let (Some(input), Some(output)) = (&args.input, &args.output) else {
        bail!("--input and --output are required");
    };
    if args.jobs == 0 {
        bail!("--jobs must be at least 1");
    }
    let params = args.config.load()?;
    let models = load_models(&args.models, &params)?;
    let pipeline = Pipeline::new(params, models)?;
    let options = ReplayOptions {
        input: input.clone(),
        output: output.clone(),
        layout: if args.rosbag2_dir {
            Layout::Rosbag2Dir
        } else {
            Layout::File
        },
        topics: args.topics.clone(),
        passthrough: !args.no_passthrough,
        jobs: args.jobs,
        node: args.node.clone(),
        frame: FrameSettings {
            limits: ImageLimits {
                max_pixels: args.max_pixels,
            },
            style: MarkerStyle {
                metres_per_pixel: args.metres_per_pixel,
                line_width_px: args.line_width_px,
                text_height_px: args.text_height_px,
            },
            edge_map_input: args.edge_map_input,
        },
        every: args.every,
    };
    if args.every == 0 {
        bail!("--every must be at least 1");
    }
    let stop = interrupt_flag()?;
    let bar = progress_bar();
    let on_progress = |p: Progress| {
        bar.set_length(p.total_bytes);
        bar.set_position(p.bytes);
        bar.set_message(format!("{} frames", p.frames));
    };
    let mut viz = args.rerun.start("replay", &input.display().to_string())?;
    let observer = viz.enabled().then(|| viz.observer());
    let summary = contour_grouping::replay::replay_observed(
        &options,
        &pipeline,
        &stop,
        &on_progress,
        observer,
    )
    .with_context(|| format!("replaying {}", input.display()))?;
    viz.finish()?;
    bar.finish_and_clear();
    Ok(summary)
}

/// A flag set by the first SIGINT or SIGTERM; a second one ends the process at once.
fn interrupt_flag() -> anyhow::Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, 130, stop.clone())?;
        signal_hook::flag::register(sig, stop.clone())?;
    }
    Ok(stop)
}

fn progress_bar() -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {bytes}/{total_bytes} {msg} (eta {eta})",
        )
        .expect("valid template"),
    );
    bar
}

/// Prints what the replay did (stdout).
pub fn print_summary(s: &ReplaySummary) -> anyhow::Result<()> {
    let out = s.recorded.directory.as_ref().unwrap_or(&s.recorded.mcap);
    outln!(
        "{} {} -> {}",
        if s.interrupted {
            "interrupted:"
        } else {
            "replayed"
        },
        s.topics
            .iter()
            .map(|t| t.image.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        out.display()
    );
    for t in &s.topics {
        outln!("  {} -> {}, {}", t.image, t.contours, t.markers);
    }
    outln!(
        "  frames: {}, detections: {}, input messages copied: {}, {} messages recorded",
        s.frames,
        s.detections,
        s.passed_through,
        s.recorded.message_count
    );
    let skipped: u64 = s.skipped.values().sum();
    if skipped > 0 {
        let reasons: Vec<String> = s.skipped.iter().map(|(r, n)| format!("{r}: {n}")).collect();
        outln!("  frames skipped: {skipped} ({})", reasons.join(", "));
    }
    if !s.problems.is_empty() {
        outln!("  damage in the input ({}):", s.problems.len());
        for p in &s.problems {
            outln!("    {p}");
        }
    }
    outln!(
        "  {:.2} s, {:.1} images/s",
        s.elapsed.as_secs_f64(),
        s.fps()
    );
    Ok(())
}
