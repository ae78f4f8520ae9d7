//! The command line: one file per subcommand, all driving the same library core.

/// `println!` for a command's output on stdout, returning the write's error to the caller
/// (`?`): output piped into a reader that stops early (`| head`) ends the command quietly
/// ([`ClosedStdout`], [`main`]) instead of panicking as `println!` does.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*).map_err(crate::cli::stdout_error)?
    }};
}

/// [`outln!`] without the newline.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*).map_err(crate::cli::stdout_error)?
    }};
}

mod common;
mod demo;
mod detect;
mod eval;
mod model;
#[cfg(feature = "ros")]
mod node;
mod replay;
mod rerun;
mod segments;
mod synth;

use clap::{Parser, Subcommand};

/// Contour grouping based on local symmetry: find a known object's contour by walking its
/// skeleton with a particle filter.
#[derive(Debug, Parser)]
#[command(name = "contour_grouping", version, about, long_about = None)]
struct Cli {
    /// Log filter (tracing's EnvFilter syntax), e.g. `info` or `contour_grouping=debug`.
    #[arg(
        long,
        global = true,
        default_value = "info",
        env = "CONTOUR_GROUPING_LOG"
    )]
    log: String,
    #[command(subcommand)]
    command: Command,
}

// Arguments are parsed once per run; boxing the larger variants would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
enum Command {
    /// Find models' contours in an image or edge map (the whole method) and print detections.
    Detect(detect::DetectArgs),
    /// Draw synthetic scenes (the project's own silhouettes in clutter) with their truth.
    Synth(synth::SynthArgs),
    /// The ETHZ Shape Classes protocol: every class's hand-drawn model on every image;
    /// detection rate at 0.3/0.4 FPPI, AP, boundary precision/recall, timing.
    Eval(eval::EvalArgs),
    /// Build a shape model (DCE-pruned skeleton paths with radii) or show one.
    Model(model::ModelArgs),
    /// The front end alone (Sect. 1): edges (Canny or a given edge map), then line segments.
    Segments(segments::SegmentsArgs),
    /// Run the method over a rosbag2 MCAP recording and record the results (or make a bag).
    Replay(replay::ReplayArgs),
    /// Run the live ROS 2 Jazzy node (`image` in; contours, markers, particles, path out).
    #[cfg(feature = "ros")]
    Node(node::NodeArgs),
    /// Replay the bundled recording with the default models into out/ and say how to view it.
    Demo(demo::DemoArgs),
}

/// Parses the command line, runs the subcommand, and maps errors to exit code 1.
pub fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let filter = tracing_subscriber::EnvFilter::try_new(&cli.log)
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .init();
    let result = match cli.command {
        Command::Detect(args) => detect::run(args),
        Command::Synth(args) => synth::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Model(args) => model::run(args),
        Command::Segments(args) => segments::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Demo(args) => demo::run(args),
        #[cfg(feature = "ros")]
        Command::Node(args) => node::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // The reader of stdout went away (`| head`): what it wanted it got, as with any
        // Unix filter; files the command writes are written before its printout.
        Err(err) if err.is::<ClosedStdout>() => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// A command's printout found the reader of stdout gone. Only [`outln!`] and [`out!`] raise
/// it: a broken pipe anywhere else (a Rerun viewer's connection, say) stays an error.
#[derive(Debug)]
struct ClosedStdout;

impl std::fmt::Display for ClosedStdout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("stdout closed by its reader")
    }
}

impl std::error::Error for ClosedStdout {}

/// A failed write to stdout as the command's error: [`ClosedStdout`] for a broken pipe.
fn stdout_error(e: std::io::Error) -> anyhow::Error {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        ClosedStdout.into()
    } else {
        anyhow::Error::new(e).context("writing to stdout")
    }
}
