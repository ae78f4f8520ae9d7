//! `contour_grouping detect`: run the whole method on one image (or edge map) with one or
//! more models and print the detections (JSON or text), optionally drawing a preview.

use std::path::PathBuf;

use anyhow::{Context, bail};
use contour_grouping::edges;
use contour_grouping::grouping::{FrameInput, Observer, Pipeline, region};
use contour_grouping::model::{self, ShapeModel};
use contour_grouping::params::Params;
use contour_grouping::segments::Segment;
use image::{GrayImage, Rgb, RgbImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_hollow_circle_mut, draw_line_segment_mut};
use serde::Serialize;

use super::common::ConfigArgs;
use super::rerun::{RerunArgs, Tee};

/// Output format of `detect`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Json,
    Text,
}

/// Arguments of `detect`.
#[derive(Debug, clap::Args)]
pub struct DetectArgs {
    /// A model: a model JSON file, a drawing or mask image (built on the fly), or
    /// `builtin:NAME` (bottle, mug, swan, apple). Repeatable.
    #[arg(long = "model", value_name = "MODEL", required = true)]
    models: Vec<String>,
    /// A given edge-strength map (e.g. ETHZ `*_edges.tif`).
    #[arg(long, value_name = "EDGEMAP", required_unless_present = "image")]
    edges: Option<PathBuf>,
    /// A gray or colour image: Canny edges (with `--edges`, the edges come from the map), and
    /// its colours weigh the detections by region contrast (`detection.region_power`).
    #[arg(long, value_name = "IMG")]
    image: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigArgs,
    /// Output format on stdout.
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Draw segments, center points, the winning walk with its disks and the grouped contour.
    #[arg(long, value_name = "PNG")]
    preview: Option<PathBuf>,
    #[command(flatten)]
    rerun: RerunArgs,
}

/// One detection as printed.
#[derive(Debug, Serialize)]
struct OutDetection {
    model: String,
    score: f64,
    bbox: [f64; 4],
    segments: Vec<[f64; 4]>,
    skeleton: Vec<[f64; 3]>,
}

/// What `detect --format json` prints (exactly one object).
#[derive(Debug, Serialize)]
struct Output {
    width: u32,
    height: u32,
    detections: Vec<OutDetection>,
    elapsed_ms: f64,
}

/// Loads `--model` values: JSON model files, images (drawings or masks), `builtin:NAME`.
pub fn load_model(spec: &str, params: &Params) -> anyhow::Result<ShapeModel> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        return Ok(model::build_builtin(name, &params.model)?);
    }
    let path = PathBuf::from(spec);
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if is_json {
        return Ok(ShapeModel::load(&path)?);
    }
    let img = image::DynamicImage::ImageLuma8(edges::load_gray(&path)?);
    let name = path
        .file_stem()
        .map_or("model".to_string(), |s| s.to_string_lossy().to_string());
    model::build_from_image(&img, &name, spec, &params.model)
        .with_context(|| format!("building a model from {spec}"))
}

/// Keeps what the preview draws.
#[derive(Default)]
struct Keep {
    segments: Vec<Segment>,
    centers: Vec<[f64; 3]>,
    edges: Option<GrayImage>,
}

impl Observer for Keep {
    fn wants_particles(&self) -> bool {
        false
    }
    fn edges(&mut self, edges: &GrayImage) {
        self.edges = Some(edges.clone());
    }
    fn segments(&mut self, segments: &[Segment]) {
        self.segments = segments.to_vec();
    }
    fn centers(&mut self, centers: &[[f64; 3]]) {
        self.centers = centers.to_vec();
    }
}

/// Runs the pipeline and prints the detections.
pub fn run(args: DetectArgs) -> anyhow::Result<()> {
    let params = args.config.load()?;
    let models = args
        .models
        .iter()
        .map(|m| load_model(m, &params))
        .collect::<anyhow::Result<Vec<_>>>()?;
    // The photograph in gray for the front end, and in colour (when it has colour, as the
    // node and `replay` do) for the region contrast.
    let decoded = args.image.as_deref().map(edges::load_image).transpose()?;
    let photo = decoded.as_ref().map(|d| d.to_luma8());
    let colour = decoded.as_ref().and_then(region::colour_of);
    let map = args.edges.as_deref().map(edges::load_gray).transpose()?;
    let input = match (&photo, &map) {
        (Some(image), Some(edges)) => FrameInput::ImageAndEdges { image, edges },
        (Some(image), None) => FrameInput::Image(image),
        (None, Some(edges)) => FrameInput::EdgeMap(edges),
        (None, None) => bail!("give --edges or --image"),
    };
    let pipeline = Pipeline::new(params, models)?;
    let mut keep = Keep::default();
    let name = args.image.as_ref().or(args.edges.as_ref());
    let name = name.map_or(String::new(), |p| p.display().to_string());
    let mut viz = args.rerun.start("detect", &name)?;
    let result =
        pipeline.run_coloured(input, colour.as_ref(), &mut Tee(&mut keep, viz.observer()))?;
    viz.finish()?;
    let out = Output {
        width: result.width,
        height: result.height,
        detections: result
            .detections
            .iter()
            .map(|d| OutDetection {
                model: d.model.clone(),
                score: d.score,
                bbox: d.bbox,
                segments: d.segments.iter().map(Segment::to_array).collect(),
                skeleton: d.skeleton.clone(),
            })
            .collect(),
        elapsed_ms: result.stats.elapsed_ms,
    };
    // The preview first: a reader of stdout that stops early (`| head`) ends the printout.
    if let Some(path) = &args.preview {
        let bg = photo.as_ref().or(keep.edges.as_ref());
        preview(bg, &keep, &result.detections, result.width, result.height)
            .save(path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    match args.format {
        Format::Json => outln!("{}", serde_json::to_string(&out)?),
        Format::Text => {
            outln!(
                "{}x{}: {} segments, {} center points, {} filter steps, {:.1} ms",
                out.width,
                out.height,
                result.stats.segments,
                result.stats.centers,
                result.stats.filter_steps,
                out.elapsed_ms
            );
            let (st, front) = (&result.stats.stages, result.stats.front_end_ms);
            outln!("time: front end {front:.1} ms, {st}");
            for d in &out.detections {
                let b = d.bbox;
                outln!(
                    "{} score {:.3} box [{:.0}, {:.0}, {:.0}, {:.0}] {} segments",
                    d.model,
                    d.score,
                    b[0],
                    b[1],
                    b[2],
                    b[3],
                    d.segments.len()
                );
            }
        }
    }
    Ok(())
}

fn line(img: &mut RgbImage, a: [f64; 2], b: [f64; 2], c: Rgb<u8>) {
    draw_line_segment_mut(
        img,
        (a[0] as f32, a[1] as f32),
        (b[0] as f32, b[1] as f32),
        c,
    );
}

/// The preview: dimmed background, segments (gray), center points (yellow), the best walk's
/// disks (blue) with the links to their source points, the grouped contour (red).
fn preview(
    bg: Option<&GrayImage>,
    keep: &Keep,
    dets: &[contour_grouping::Detection],
    w: u32,
    h: u32,
) -> RgbImage {
    let mut img = RgbImage::from_fn(w, h, |x, y| {
        let v = bg.map_or(0, |b| b.get_pixel(x, y).0[0] / 3);
        Rgb([v, v, v])
    });
    for s in &keep.segments {
        line(&mut img, s.a, s.b, Rgb([150, 150, 150]));
    }
    for c in &keep.centers {
        if let Some(px) = img.get_pixel_mut_checked(c[0] as u32, c[1] as u32) {
            *px = Rgb([200, 200, 0]);
        }
    }
    if let Some(d) = dets.first() {
        for p in &d.skeleton {
            let (x, y) = (p[0] as i32, p[1] as i32);
            draw_hollow_circle_mut(&mut img, (x, y), p[2].max(1.0) as i32, Rgb([60, 110, 255]));
            draw_filled_circle_mut(&mut img, (x, y), 2, Rgb([60, 110, 255]));
        }
        for s in &d.segments {
            line(&mut img, s.a, s.b, Rgb([255, 40, 40]));
        }
        let b = d.bbox;
        for (p, q) in [
            ([b[0], b[1]], [b[2], b[1]]),
            ([b[2], b[1]], [b[2], b[3]]),
            ([b[2], b[3]], [b[0], b[3]]),
            ([b[0], b[3]], [b[0], b[1]]),
        ] {
            line(&mut img, p, q, Rgb([0, 220, 0]));
        }
    }
    img
}
