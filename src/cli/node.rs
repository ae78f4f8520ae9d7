//! `contour_grouping node`: the live ROS 2 Jazzy node.
//!
//! ```text
//! contour_grouping node [--model bottle] [--config cfg.yaml] [--set filter.particles=50] \
//!     [--ros-args -r image:=/camera/image_raw -r __ns:=/cam -p enable_debug_image:=true \
//!      --params-file params.yaml]
//! contour_grouping node --model bottle --rerun-save node.rrd   # every processed frame
//! ```
//!
//! With a Rerun flag every processed frame is recorded (timelines `frame`: the processed
//! frame's index, `stamp`: its image header stamp, `step`); the recording is flushed when the
//! node stops on SIGINT or SIGTERM.

use anyhow::Context;
use contour_grouping::ros::{self, NodeConfig, NodeSetup};

use super::common::ConfigArgs;
use super::rerun::RerunArgs;

/// Run the ROS 2 node: `image` in; `~/contours`, `~/markers`, `~/particles`, `~/path`,
/// `~/debug_image` out. ROS arguments (remaps, parameters) follow `--ros-args`.
#[derive(Debug, clap::Args)]
pub struct NodeArgs {
    /// Shape model: a built-in silhouette (bottle, mug, swan, apple) or a model file
    /// (repeatable; replaces the `models` parameter's default).
    #[arg(long = "model", value_name = "NAME|FILE")]
    pub models: Vec<String>,
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub rerun: RerunArgs,
    /// `--ros-args ...` and anything after it, as rcl reads it.
    #[arg(
        trailing_var_arg = true,
        allow_hyphen_values = true,
        value_name = "ROS_ARGS"
    )]
    pub ros_args: Vec<String>,
}

pub fn run(args: NodeArgs) -> anyhow::Result<()> {
    if let Some(first) = args.ros_args.first()
        && first != "--ros-args"
    {
        anyhow::bail!("unexpected argument `{first}`: ROS arguments must follow `--ros-args`");
    }
    let mut base = NodeConfig {
        engine: args.config.load()?,
        ..NodeConfig::default()
    };
    if !args.models.is_empty() {
        base.node.models = args.models.clone();
    }
    let setup = NodeSetup::new(base, &args.ros_args).context("configuring the node")?;
    tracing::info!(
        "node {} with models {:?}",
        setup.resolver.fully_qualified_node(),
        setup.config.node.models
    );
    let fqn = setup.resolver.fully_qualified_node();
    let viz = args.rerun.start("node", &fqn)?;
    if !viz.enabled() {
        return ros::run(setup).context("running the node");
    }
    let viz = ros::run_observed(setup, viz).context("running the node")?;
    viz.finish().context("finishing the Rerun recording")
}
