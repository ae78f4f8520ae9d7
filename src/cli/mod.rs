//! The command line: one file per subcommand, all driving the same library core.

mod common;
mod detect;
#[allow(dead_code)] // until detect, replay and node flatten RerunArgs
mod rerun;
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

#[derive(Debug, Subcommand)]
enum Command {
    /// Find models' contours in an image or edge map (the whole method) and print detections.
    Detect(detect::DetectArgs),
    /// Draw synthetic scenes (the project's own silhouettes in clutter) with their truth.
    Synth(synth::SynthArgs),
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
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
