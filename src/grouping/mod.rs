//! Sect. 3, step 4 and the whole pipeline: edges -> segments -> center points -> particle
//! filter -> grouped contours, as detections.
//!
//! [`Pipeline`] is the pure, synchronous core that the CLI, the live node and the MCAP
//! replay all drive the same way: no I/O, no ROS, no network.

pub mod contour;
pub mod detect;
pub mod downscale;
pub mod elastic;
pub mod nms;
pub mod observer;
pub mod open_ends;
pub mod outline;
pub mod refine;
pub mod region;
pub mod seeds;
pub mod support;
pub mod trace;
pub mod verify;
pub mod vote;

use image::GrayImage;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

pub use observer::{NoObserver, Observer, ParticleView, StepView};

use crate::centers::{self, CenterIndex, RadiusRange};
use crate::error::{Error, Result};
use crate::model::{MODEL_FORMAT_VERSION, ShapeModel};
use crate::params::Params;
use crate::segments::{self, Segment};

/// What a frame gives the pipeline.
#[derive(Debug, Clone, Copy)]
pub enum FrameInput<'a> {
    /// A gray image; edges by Canny.
    Image(&'a GrayImage),
    /// A given edge-strength map (e.g. the Berkeley edges of ETHZ).
    EdgeMap(&'a GrayImage),
    /// A gray image and its edge map, of the same size (the image is only observed).
    ImageAndEdges {
        image: &'a GrayImage,
        edges: &'a GrayImage,
    },
}

impl<'a> FrameInput<'a> {
    /// One gray frame: an edge-strength map when `edge_map` (thresholded), else a
    /// photograph (Canny). The node, `replay` and `eval` choose by it.
    pub fn gray(gray: &'a GrayImage, edge_map: bool) -> Self {
        if edge_map {
            FrameInput::EdgeMap(gray)
        } else {
            FrameInput::Image(gray)
        }
    }

    /// Width and height of the frame; an error if image and edge map differ in size.
    pub fn dimensions(&self) -> Result<(u32, u32)> {
        match self {
            FrameInput::Image(i) | FrameInput::EdgeMap(i) => Ok(i.dimensions()),
            FrameInput::ImageAndEdges { image, edges } => {
                if image.dimensions() != edges.dimensions() {
                    return Err(Error::input(
                        "edge map",
                        format!(
                            "is {}x{} but the image is {}x{}",
                            edges.width(),
                            edges.height(),
                            image.width(),
                            image.height()
                        ),
                    ));
                }
                Ok(image.dimensions())
            }
        }
    }
}

/// One point of a grouped skeleton walk: position and disk radius (image pixels).
pub type SkeletonPoint = [f64; 3];

/// A found object: its grouped contour (segments in contour order) and its skeleton walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// The model's name.
    pub model: String,
    /// Comparable across images: a global threshold on it means the same everywhere.
    pub score: f64,
    /// `[x0, y0, x1, y1]` of the grouped contour.
    pub bbox: [f64; 4],
    /// Grouped segments in contour order.
    pub segments: Vec<Segment>,
    /// The best particle's walk along the skeleton.
    pub skeleton: Vec<SkeletonPoint>,
    /// What the score was made of (for inspection and evaluation; not in the messages).
    #[serde(default)]
    pub evidence: Evidence,
}

/// The terms of a detection's score, each in 0..1.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Evidence {
    /// Verification score of the placed outline (clutter-corrected oriented support).
    pub outline: f64,
    /// Elastic verification score (`elastic::elastic_fit`; equals `outline`'s rigid
    /// counterpart when `detection.elastic_reach` is 0).
    pub elastic: f64,
    /// Mean oriented support of the placed outline, before the clutter correction.
    pub support: f64,
    /// Support expected from clutter in the placed outline's box.
    pub clutter: f64,
    /// The walks' mean likelihood per step (Sects. 5, 6).
    pub walk: f64,
    /// Share of the model's skeleton backed by center points at the placement.
    pub symmetry: f64,
    /// Scale of the placement (image pixels per model pixel).
    pub scale: f64,
    /// Mean oriented support of each eighth of the placed outline, in outline order, with the
    /// outline's point weights (mean 1 over the whole outline, so an eighth may exceed 1).
    pub arcs: [f64; 8],
    /// Share of the backing segments' length that runs on past the outline
    /// (`verify::overshoot`).
    #[serde(default)]
    pub overshoot: f64,
    /// Colour contrast of the grouped contour's region against its surround
    /// ([`region::contrast`]); 0 without a colour image.
    #[serde(default)]
    pub region: f64,
}

/// Counts and timing of one frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameStats {
    pub segments: usize,
    pub centers: usize,
    pub filter_steps: usize,
    /// Wall time of the whole frame (milliseconds).
    pub elapsed_ms: f64,
    /// Of which the front end: edges, segments, center points and their indexes (milliseconds).
    #[serde(default)]
    pub front_end_ms: f64,
    /// And where the rest goes, stage by stage (summed over the models).
    #[serde(default)]
    pub stages: StageTimes,
}

/// Wall time of the detector's stages after the front end, in milliseconds, summed over the
/// models of a frame: where a frame's time goes, for choosing a preset (`config/fast.yaml`)
/// without a profiler. What is left of `elapsed_ms` beyond the front end and these is
/// non-maximum suppression and bookkeeping.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimes {
    /// Starts (Sect. 6, the paper leaves them open): seeds from center points and from the
    /// skeleton's Hough votes, ranked by the coarse outline's support; the kept ones verified.
    pub seeds_ms: f64,
    /// Local search refining the best placements (`detection.refine_*`), and the choice of
    /// the walks' starts among them (a sort and a non-maximum suppression).
    pub refine_ms: f64,
    /// The particle filter walking the skeleton paths (Sects. 3, 5, 6).
    pub walks_ms: f64,
    /// Scoring each walked hypothesis: elastic verification, symmetry, overshoot and the
    /// grouped contour.
    pub scoring_ms: f64,
}

/// `seeds 25.7, refinement 11.8, walks 32.0, scoring 4.4 ms`: the one wording of `detect
/// --format text` and of `eval`'s report.
impl std::fmt::Display for StageTimes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "seeds {:.1}, refinement {:.1}, walks {:.1}, scoring {:.1} ms",
            self.seeds_ms, self.refine_ms, self.walks_ms, self.scoring_ms
        )
    }
}

impl StageTimes {
    /// The sum of the stages.
    pub fn total_ms(&self) -> f64 {
        self.seeds_ms + self.refine_ms + self.walks_ms + self.scoring_ms
    }
}

/// The result of one frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameResult {
    pub width: u32,
    pub height: u32,
    /// Detections sorted by score, best first.
    pub detections: Vec<Detection>,
    pub stats: FrameStats,
}

/// The front end (Sect. 1): the frame's edge map (Canny on an image, or a given edge map
/// thresholded and thinned) and the line segments fitted to it. [`Pipeline::run`] starts
/// with it; `eval`'s boundary-recall bound and the `segments` command ask it for the same
/// segments. An image and edge map of different sizes are an error ([`FrameInput::dimensions`]).
/// With `edges.colour`, Canny runs on `colour` (the frame's colour image) when it is given.
pub fn front_end(
    input: FrameInput<'_>,
    colour: Option<&image::RgbImage>,
    p: &Params,
) -> Result<(crate::edges::EdgeMap, Vec<Segment>)> {
    input.dimensions()?;
    let edges = match (input, colour) {
        (FrameInput::Image(_), Some(c)) if p.edges.colour => {
            crate::edges::from_colour_image(c, &p.edges)?
        }
        (FrameInput::Image(i), _) => crate::edges::from_image(i, &p.edges)?,
        (FrameInput::EdgeMap(e) | FrameInput::ImageAndEdges { edges: e, .. }, _) => {
            crate::edges::from_edge_map(e, &p.edges)?
        }
    };
    let segs = segments::fit(&edges, &p.segments);
    Ok((edges, segs))
}

/// The contour-grouping pipeline for a set of models.
#[derive(Debug, Clone)]
pub struct Pipeline {
    params: Params,
    models: Vec<ShapeModel>,
}

impl Pipeline {
    /// A pipeline for `models` with validated `params`.
    pub fn new(params: Params, models: Vec<ShapeModel>) -> Result<Self> {
        params.validate()?;
        for m in &models {
            check_model(m)?;
        }
        Ok(Pipeline { params, models })
    }

    /// The parameters in force.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Replaces the parameters (validated first; on error the old ones stay).
    pub fn set_params(&mut self, params: Params) -> Result<()> {
        params.validate()?;
        self.params = params;
        Ok(())
    }

    /// The models searched for.
    pub fn models(&self) -> &[ShapeModel] {
        &self.models
    }

    /// Runs the whole pipeline on one frame: edges -> segments (Sect. 1) -> center points
    /// (Sect. 4) -> one particle set per start and model path (Sects. 3, 5, 6) -> scored,
    /// suppressed detections. Deterministic given `params.seed`.
    pub fn run(&self, input: FrameInput<'_>, observer: &mut dyn Observer) -> Result<FrameResult> {
        self.run_coloured(input, None, observer)
    }

    /// [`Pipeline::run`] with the frame's colour image as well (of the frame's size): the
    /// outline is traced onto the edges that separate its region's colours from its
    /// surround's (`detection.trace_colour`, [`region::ColourModel`]), and each detection's
    /// score is multiplied by its region contrast to the power `detection.region_power`
    /// ([`region::contrast`]). A frame longer than
    /// `edges.max_side` is processed shrunk, and answered in its own pixels
    /// ([`downscale`]).
    pub fn run_coloured(
        &self,
        input: FrameInput<'_>,
        colour: Option<&image::RgbImage>,
        observer: &mut dyn Observer,
    ) -> Result<FrameResult> {
        let start = std::time::Instant::now();
        let (width, height) = input.dimensions()?;
        if let Some(c) = colour
            && c.dimensions() != (width, height)
        {
            return Err(Error::input(
                "colour image",
                format!(
                    "is {}x{} but the frame is {width}x{height}",
                    c.width(),
                    c.height()
                ),
            ));
        }
        let Some(size) = downscale::processing_size(width, height, self.params.edges.max_side)
        else {
            return self.run_at_size(input, colour, observer, start);
        };
        // Shrunk to `edges.max_side`: the observer sees the processed frame, the result is
        // in the frame's own pixels.
        let small = downscale::Shrunk::of(input, size);
        let colour = colour.map(|c| downscale::photograph(c, size));
        let mut result = self.run_at_size(small.input(), colour.as_ref(), observer, start)?;
        let back = downscale::Back::new(size, (width, height));
        result.detections.iter_mut().for_each(|d| back.detection(d));
        result.width = width;
        result.height = height;
        result.stats.elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(result)
    }

    /// [`Pipeline::run_coloured`] on a frame at the size it is processed at; `start` is when
    /// the frame's processing began (the front end's time includes any shrinking).
    fn run_at_size(
        &self,
        input: FrameInput<'_>,
        colour: Option<&image::RgbImage>,
        observer: &mut dyn Observer,
        start: std::time::Instant,
    ) -> Result<FrameResult> {
        let p = &self.params;
        let (width, height) = input.dimensions()?;
        let image = match input {
            FrameInput::Image(i) | FrameInput::ImageAndEdges { image: i, .. } => Some(i),
            FrameInput::EdgeMap(_) => None,
        };
        observer.frame(width, height, image, colour);
        let range = self.radius_range(width, height)?;
        let (edges, segs) = front_end(input, colour, p)?;
        observer.edges(&edges.binary);
        observer.segments(&segs);
        let cps = centers::generate(&segs, &p.centers, range);
        let xyr: Vec<[f64; 3]> = cps.iter().map(|c| c.xyr()).collect();
        observer.centers(&xyr);
        let index = CenterIndex::new(&cps, width, height, p.centers.index_cell);
        let grid = support::SegmentGrid::new(&segs, width, height, p.centers.index_cell)
            .with_strength_weights(p.detection.strength_gamma, p.detection.strength_reference);
        let fd = detect::FrameData {
            width,
            height,
            segments: &segs,
            centers: &cps,
            scene: crate::filter::Scene {
                segments: &segs,
                centers: &cps,
                index: &index,
            },
            grid: &grid,
            colour,
        };
        let front_end_ms = start.elapsed().as_secs_f64() * 1e3;
        let mut detections = Vec::new();
        let mut work = detect::Work::default();
        for (mi, model) in self.models.iter().enumerate() {
            let mut rng = ChaCha8Rng::seed_from_u64(p.seed.wrapping_add(mi as u64));
            let mut hyps = detect::hypotheses(&fd, model, p, &mut rng, observer, &mut work);
            if p.detection.mirror {
                let m = model.mirrored();
                hyps.extend(detect::hypotheses(
                    &fd, &m, p, &mut rng, observer, &mut work,
                ));
            }
            let dets = hyps.into_iter().map(|h| h.detection).collect();
            let mut kept = nms::suppress(dets, p);
            if let Some(c) = colour
                && p.detection.region_power > 0.0
            {
                for d in &mut kept {
                    let chi = region::contrast(
                        c,
                        &d.segments,
                        &d.bbox,
                        p.detection.region_ring,
                        p.detection.region_cells,
                    );
                    d.evidence.region = chi;
                    d.score *= (chi + 1e-3).powf(p.detection.region_power);
                }
            }
            detections.extend(kept);
        }
        detections.sort_by(|a, b| b.score.total_cmp(&a.score));
        observer.detections(&detections);
        Ok(FrameResult {
            width,
            height,
            detections,
            stats: FrameStats {
                segments: segs.len(),
                centers: cps.len(),
                filter_steps: work.steps,
                elapsed_ms: start.elapsed().as_secs_f64() * 1e3,
                front_end_ms,
                stages: work.times,
            },
        })
    }

    /// The radii center points need for these models at this image size; an error when the
    /// image is too small for any model to fit at the largest scale.
    fn radius_range(&self, width: u32, height: u32) -> Result<RadiusRange> {
        let p = &self.params;
        let mut max: f64 = 0.0;
        for m in &self.models {
            let s = detect::scale_range(m, height, p)[1];
            let r = m
                .paths
                .iter()
                .flat_map(|q| q.points.iter())
                .map(|q| q.r)
                .fold(0.0, f64::max);
            let w_needed = s * m.width.min(m.height * width as f64 / height as f64);
            if s * r < p.centers.min_radius || w_needed < 2.0 * p.centers.min_radius {
                return Err(Error::input(
                    format!("image {width}x{height}"),
                    format!(
                        "too small for model `{}`: at the largest scale (detection.scale_max = {}) its widest disk has radius {:.1} px, below centers.min_radius = {}",
                        m.name,
                        p.detection.scale_max,
                        s * r,
                        p.centers.min_radius
                    ),
                ));
            }
            max = max.max(1.25 * s * r);
        }
        Ok(RadiusRange {
            min: p.centers.min_radius,
            max,
        })
    }
}

/// A model the engine can walk: this format version, paths of two points or more, an outline.
fn check_model(m: &ShapeModel) -> Result<()> {
    let bad = |reason: String| Error::Model {
        what: m.name.clone(),
        reason,
    };
    if m.format_version != MODEL_FORMAT_VERSION {
        return Err(bad(format!(
            "format_version {} is not supported (this build reads {MODEL_FORMAT_VERSION})",
            m.format_version
        )));
    }
    if m.paths.is_empty() || m.paths.iter().any(|q| q.points.len() < 2) {
        return Err(bad(
            "needs at least one skeleton path of at least two points".into(),
        ));
    }
    if m.outline.len() < 3 {
        return Err(bad(
            "needs an outline polygon of at least three points".into()
        ));
    }
    if !(m.height > 0.0 && m.width > 0.0) {
        return Err(bad(format!("has an empty size {}x{}", m.width, m.height)));
    }
    Ok(())
}
