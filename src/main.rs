//! `contour_grouping`: command-line entry point. Errors become `anyhow` only here.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
