//! `contour_grouping segments`: the front end alone (Sect. 1): edges, then line segments.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use contour_grouping::edges;
use contour_grouping::grouping::{self, FrameInput};
use contour_grouping::segments::Segment;
use image::{GrayImage, Rgb, RgbImage};
use serde::Serialize;

use super::common::ConfigArgs;

/// Arguments of `segments`.
#[derive(Debug, clap::Args)]
pub struct SegmentsArgs {
    /// A given edge-strength map (e.g. ETHZ `*_edges.tif`): thresholded and thinned.
    #[arg(long, value_name = "EDGES", required_unless_present = "image")]
    edges: Option<PathBuf>,
    /// A photograph: Canny edges (with `--edges` too, only the preview's background).
    #[arg(long, value_name = "IMAGE")]
    image: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigArgs,
    /// Output: the segments as JSON.
    #[arg(short, long, value_name = "SEGS.json")]
    out: PathBuf,
    /// Also draw the segments in colour over the dimmed image (PNG).
    #[arg(long, value_name = "PNG")]
    preview: Option<PathBuf>,
}

/// What `segments` writes.
#[derive(Debug, Serialize)]
struct Output<'a> {
    source: String,
    width: u32,
    height: u32,
    edge_pixels: usize,
    segments: &'a [Segment],
}

/// Runs the front end and writes the JSON (and the preview).
pub fn run(args: SegmentsArgs) -> anyhow::Result<()> {
    let params = args.config.load()?;
    let decoded = args.image.as_deref().map(edges::load_image).transpose()?;
    let photo = decoded.as_ref().map(|i| i.to_luma8());
    // Its colours, for Canny on the channels (`edges.colour`).
    let colour = decoded.as_ref().and_then(grouping::region::colour_of);
    let raw = args.edges.as_deref().map(edges::load_gray).transpose()?;
    // The same front end as `detect`, the node and the replay run.
    let input = match (&raw, &photo) {
        (Some(e), Some(i)) => FrameInput::ImageAndEdges { image: i, edges: e },
        (Some(e), None) => FrameInput::EdgeMap(e),
        (None, Some(i)) => FrameInput::Image(i),
        (None, None) => bail!("give --edges or --image"),
    };
    let source: &Path = args
        .edges
        .as_deref()
        .or(args.image.as_deref())
        .expect("an input");
    let (map, segs) = grouping::front_end(input, colour.as_ref(), &params).with_context(|| {
        match &args.image {
            Some(img) if raw.is_some() => format!(
                "--edges {} with --image {}",
                source.display(),
                img.display()
            ),
            _ => source.display().to_string(),
        }
    })?;
    let out = Output {
        source: source.display().to_string(),
        width: map.width(),
        height: map.height(),
        edge_pixels: map.edge_pixels(),
        segments: &segs,
    };
    let json = serde_json::to_string_pretty(&out)?;
    std::fs::write(&args.out, json).with_context(|| format!("writing {}", args.out.display()))?;
    if let Some(path) = &args.preview {
        let background = photo.unwrap_or_else(|| map.binary.clone());
        preview(&background, &segs)
            .save(path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    outln!(
        "{}: {} edge pixels, {} segments -> {}",
        source.display(),
        out.edge_pixels,
        segs.len(),
        args.out.display()
    );
    Ok(())
}

/// The segments in distinct colours over the image dimmed to 40 %.
fn preview(background: &GrayImage, segs: &[Segment]) -> RgbImage {
    let mut img = RgbImage::from_fn(background.width(), background.height(), |x, y| {
        let v = (background.get_pixel(x, y).0[0] as f32 * 0.4) as u8;
        Rgb([v, v, v])
    });
    for (i, s) in segs.iter().enumerate() {
        // Golden-ratio hue steps keep neighbouring segments apart in colour.
        let hue = (i as f32 * 0.618_034).fract();
        let colour = hsv(hue);
        let (a, b) = (
            (s.a[0] as f32, s.a[1] as f32),
            (s.b[0] as f32, s.b[1] as f32),
        );
        imageproc::drawing::draw_line_segment_mut(&mut img, a, b, colour);
        for p in [a, b] {
            let (x, y) = (p.0.round() as i64, p.1.round() as i64);
            if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
                img.put_pixel(x as u32, y as u32, Rgb([255, 255, 255]));
            }
        }
    }
    img
}

/// A saturated colour of hue `h` (0..1).
fn hsv(h: f32) -> Rgb<u8> {
    let x = h * 6.0;
    let f = x.fract();
    let (r, g, b) = match x as u32 % 6 {
        0 => (1.0, f, 0.0),
        1 => (1.0 - f, 1.0, 0.0),
        2 => (0.0, 1.0, f),
        3 => (0.0, 1.0 - f, 1.0),
        4 => (f, 0.0, 1.0),
        _ => (1.0, 0.0, 1.0 - f),
    };
    let c = |v: f32| (55.0 + 200.0 * v) as u8;
    Rgb([c(r), c(g), c(b)])
}
