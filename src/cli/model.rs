//! `contour_grouping model`: build a shape model from a silhouette or line drawing, or show one.

use std::path::PathBuf;

use anyhow::{Context, bail};
use contour_grouping::ShapeModel;
use contour_grouping::model;

use super::common::ConfigArgs;

/// Arguments of `model`.
#[derive(Debug, clap::Args)]
pub struct ModelArgs {
    #[command(subcommand)]
    command: ModelCommand,
}

#[derive(Debug, clap::Subcommand)]
enum ModelCommand {
    /// Build a model from a shape image (filled mask or line drawing) or a built-in silhouette.
    Build(BuildArgs),
    /// Print a model's summary: size, paths, radii, notes.
    Show {
        /// The model file (JSON).
        model: PathBuf,
    },
}

/// Arguments of `model build`.
#[derive(Debug, clap::Args)]
struct BuildArgs {
    /// Shape image: a filled mask (inside = the tone not on the border) or a line drawing.
    #[arg(long, value_name = "IMG", conflicts_with = "builtin")]
    shape: Option<PathBuf>,
    /// A built-in silhouette instead: bottle, mug, swan, apple.
    #[arg(long, value_name = "NAME")]
    builtin: Option<String>,
    /// DCE stops at this many vertices (same as `--set model.dce_vertices=N`).
    #[arg(long, value_name = "N")]
    vertices: Option<usize>,
    /// Points per path (same as `--set model.samples=N`).
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Class name (default: the built-in name or the file stem).
    #[arg(long)]
    name: Option<String>,
    /// Output model file (JSON).
    #[arg(short, long, value_name = "MODEL.json")]
    out: PathBuf,
    /// Also draw the shape, pruned skeleton and paths with disks into this PNG.
    #[arg(long, value_name = "PNG")]
    preview: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigArgs,
}

/// Runs `model build` or `model show`.
pub fn run(args: ModelArgs) -> anyhow::Result<()> {
    match args.command {
        ModelCommand::Build(b) => build(b),
        ModelCommand::Show { model } => show(&model),
    }
}

fn build(args: BuildArgs) -> anyhow::Result<()> {
    let mut config = args.config.clone();
    if let Some(v) = args.vertices {
        config.overrides.push(format!("model.dce_vertices={v}"));
    }
    if let Some(n) = args.samples {
        config.overrides.push(format!("model.samples={n}"));
    }
    let params = config.load()?.model;
    let (m, skel) = match (&args.shape, &args.builtin) {
        (Some(path), None) => {
            let img = image::open(path)
                .with_context(|| format!("{} is not a readable image", path.display()))?;
            let name = match &args.name {
                Some(n) => n.clone(),
                None => path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "shape".into()),
            };
            let source = path
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            model::build_image_with_skeleton(&img, &name, &source, &params)?
        }
        (None, Some(builtin)) => {
            let mask = model::builtin_mask(builtin, &params)?;
            let name = args.name.clone().unwrap_or_else(|| builtin.clone());
            model::build_with_skeleton(&mask, &name, &format!("builtin:{builtin}"), &params)?
        }
        _ => bail!("give exactly one of --shape IMG or --builtin NAME"),
    };
    m.save(&args.out)?;
    if let Some(png) = &args.preview {
        contour_grouping::skeleton::preview::render(&skel, &m, 2)
            .save(png)
            .with_context(|| format!("writing preview {}", png.display()))?;
    }
    eprintln!(
        "{}: {} path(s), {}x{} px -> {}",
        m.name,
        m.paths.len(),
        m.width,
        m.height,
        args.out.display()
    );
    Ok(())
}

fn show(path: &std::path::Path) -> anyhow::Result<()> {
    let m = ShapeModel::load(path)?;
    outln!("model {} (from {})", m.name, m.source);
    outln!("  size {:.0} x {:.0} px", m.width, m.height);
    outln!("  outline {} vertices", m.outline.len());
    for (i, p) in m.paths.iter().enumerate() {
        let (a, b) = (p.points[0], p.points[p.points.len() - 1]);
        let len: f64 = p
            .points
            .windows(2)
            .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
            .sum();
        let rmax = p.points.iter().map(|q| q.r).fold(0.0, f64::max);
        outln!(
            "  path {i}{}: {} points, ({:.1},{:.1}) -> ({:.1},{:.1}), length {len:.1}, max radius {rmax:.1}",
            if i == 0 { " (main)" } else { "" },
            p.points.len(),
            a.x,
            a.y,
            b.x,
            b.y
        );
    }
    for n in &m.notes {
        outln!("  note: {n}");
    }
    Ok(())
}
