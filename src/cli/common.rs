//! Options shared by the subcommands that run the method.

use std::path::PathBuf;

use anyhow::Context;
use contour_grouping::Params;

/// `--config FILE` and `--set key.path=value` overrides.
#[derive(Debug, Clone, clap::Args)]
pub struct ConfigArgs {
    /// Parameter file (YAML); defaults are those of `config/default.yaml`.
    #[arg(long, value_name = "YAML")]
    pub config: Option<PathBuf>,
    /// Override one parameter, e.g. `--set filter.particles=200` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Seed of the random choices (same as `--set seed=N`).
    #[arg(long)]
    pub seed: Option<u64>,
}

impl ConfigArgs {
    /// Loads the file (if any), applies the overrides, validates.
    #[allow(dead_code)] // used by the subcommands that run the method
    pub fn load(&self) -> anyhow::Result<Params> {
        let text = match &self.config {
            Some(path) => std::fs::read_to_string(path)
                .with_context(|| format!("reading config {}", path.display()))?,
            None => String::new(),
        };
        let mut overrides = self.overrides.clone();
        if let Some(seed) = self.seed {
            overrides.push(format!("seed={seed}"));
        }
        Ok(Params::from_yaml_with_overrides(&text, &overrides)?)
    }
}

/// The comma-separated numbers of an option's value (`--velocity 2,0`); `what` names the
/// option in the error.
pub fn numbers(text: &str, what: &str) -> anyhow::Result<Vec<f64>> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .with_context(|| format!("{what}: `{v}` is not a number"))
        })
        .collect()
}
