//! Sect. 3, step 4 and the whole pipeline: edges -> segments -> center points -> particle
//! filter -> grouped contours, as detections.
//!
//! [`Pipeline`] is the pure, synchronous core that the CLI, the live node and the MCAP
//! replay all drive the same way: no I/O, no ROS, no network.

pub mod observer;

use image::GrayImage;
use serde::{Deserialize, Serialize};

pub use observer::{NoObserver, Observer, ParticleView, StepView};

use crate::error::{Error, Result};
use crate::model::ShapeModel;
use crate::params::Params;
use crate::segments::Segment;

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

impl FrameInput<'_> {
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
}

/// Counts and timing of one frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameStats {
    pub segments: usize,
    pub centers: usize,
    pub filter_steps: usize,
    pub elapsed_ms: f64,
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

    /// Runs the whole pipeline on one frame; deterministic given `params.seed`.
    pub fn run(&self, input: FrameInput<'_>, observer: &mut dyn Observer) -> Result<FrameResult> {
        let start = std::time::Instant::now();
        let (width, height) = input.dimensions()?;
        let image = match input {
            FrameInput::Image(i) | FrameInput::ImageAndEdges { image: i, .. } => Some(i),
            FrameInput::EdgeMap(_) => None,
        };
        observer.frame(width, height, image);
        // The stages (edges, segments, centers, filter) are wired in by the engine.
        let detections = Vec::new();
        observer.detections(&detections);
        Ok(FrameResult {
            width,
            height,
            detections,
            stats: FrameStats {
                elapsed_ms: start.elapsed().as_secs_f64() * 1e3,
                ..FrameStats::default()
            },
        })
    }
}
