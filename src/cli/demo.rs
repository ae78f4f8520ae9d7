//! `contour_grouping demo`: replays the bundled recording with the default models into `out/`
//! and says where the results are and how to look at them.

use std::path::PathBuf;

use clap::Parser;

use super::replay::{RunArgs, print_summary, replay_with};

#[derive(Parser)]
struct RunDefaults {
    #[command(flatten)]
    run: RunArgs,
}

/// The bundled recording the demo replays (relative to the repository).
pub const DEMO_BAG: &str = "bags/bottle_clutter.mcap";

/// Arguments of `demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// The recording to replay (default: the bundled bags/bottle_clutter.mcap).
    #[arg(long, value_name = "BAG")]
    pub bag: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Frames processed in parallel.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
}

/// `rel` in the current folder if it exists there, else in the source tree this binary was
/// built from (so the demo also works from another folder).
pub fn repo_path(rel: &str) -> PathBuf {
    let here = PathBuf::from(rel);
    if here.exists() {
        return here;
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Runs the demo.
pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let bag = args.bag.unwrap_or_else(|| repo_path(DEMO_BAG));
    let stem = bag
        .file_stem()
        .map_or("demo".to_string(), |s| s.to_string_lossy().into_owned());
    let output = args.out.join(format!("{stem}_results.mcap"));
    // The replay's own defaults, as `replay --input BAG --output OUT --jobs N` gets them.
    let run = RunDefaults::try_parse_from([
        "replay".into(),
        "--input".into(),
        bag.clone().into_os_string(),
        "--output".into(),
        output.clone().into_os_string(),
        "--jobs".into(),
        args.jobs.to_string().into(),
    ])?
    .run;
    let summary = replay_with(&run)?;
    print_summary(&summary)?;
    let out = summary.recorded.mcap.display();
    let image = summary.topics.first().map_or("", |t| t.image.as_str());
    let markers = summary.topics.first().map_or("", |t| t.markers.as_str());
    let contours = summary.topics.first().map_or("", |t| t.contours.as_str());
    outln!();
    outln!("Results: {out}");
    outln!("  the input bag's topics, plus {contours} (contour_grouping_msgs/msg/ContourArray)");
    outln!("  and {markers} (visualization_msgs/msg/MarkerArray), at each image's time.");
    outln!("Look at them:");
    outln!("  Foxglove: open {out}; an Image panel on {image}, and a 3D panel showing {markers}");
    outln!("            (frame `camera`, 1 mm per pixel: x right, y down).");
    outln!("  Rerun:    rerun {out}");
    outln!(
        "  ROS 2:    ros2 bag info {out}; ros2 bag play {out}, then rviz2 with a MarkerArray display on {markers}."
    );
    outln!("  Python:   mcap-ros2-support decodes every topic from the schemas in the file.");
    Ok(())
}
