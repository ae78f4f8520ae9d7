//! Observation of the engine's internals: called by [`super::Pipeline`] at each stage and at
//! every particle-filter step. The default does nothing and costs nothing.

use image::GrayImage;

use super::Detection;
use crate::segments::Segment;

/// One particle at one filter step, for observers.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleView {
    /// The walk so far: center points `[x, y, r]`, oldest first.
    pub walk: Vec<[f64; 3]>,
    /// Normalised importance weight (the weights of one step sum to 1).
    pub weight: f64,
}

/// The state of one particle set after one filter step (Sect. 3, steps 1-3).
#[derive(Debug, Clone, PartialEq)]
pub struct StepView<'a> {
    /// Name of the model being walked.
    pub model: &'a str,
    /// Which path of the model.
    pub path: usize,
    /// Which start (seed hypothesis) of this image this particle set belongs to.
    pub start: usize,
    /// Filter iteration t (0-based).
    pub step: usize,
    pub particles: &'a [ParticleView],
    /// Eq. (10), before any resampling of this step.
    pub n_eff: f64,
    /// Candidates x_j considered over all particles in this step.
    pub candidates: usize,
    /// Whether selective resampling happened in this step.
    pub resampled: bool,
}

/// Hooks into the pipeline; every method has an empty default.
pub trait Observer {
    /// The shell's time of the next frame (e.g. the image header stamp, ns since the Unix
    /// epoch); called before [`Pipeline::run`](super::Pipeline::run), never by the pipeline.
    fn set_stamp(&mut self, _nanos_since_epoch: i64) {}
    /// A new frame begins; `image` is the gray input if there is one.
    fn frame(&mut self, _width: u32, _height: u32, _image: Option<&GrayImage>) {}
    /// The binary edge map the segments were fitted to.
    fn edges(&mut self, _edges: &GrayImage) {}
    /// The fitted line segments.
    fn segments(&mut self, _segments: &[Segment]) {}
    /// All center points `[x, y, r]` of the frame (Sect. 4).
    fn centers(&mut self, _centers: &[[f64; 3]]) {}
    /// A model path as placed in the image for one start (seed hypothesis), before its
    /// particle set is walked: points `[x, y, r]` in image pixels, in walking order.
    fn placed_path(&mut self, _model: &str, _path: usize, _start: usize, _points: &[[f64; 3]]) {}
    /// Whether [`Observer::step`] and [`Observer::placed_path`] are wanted: building every
    /// particle's walk at every step costs time, so observers that ignore them say `false`.
    fn wants_particles(&self) -> bool {
        true
    }
    /// One particle-filter step.
    fn step(&mut self, _step: &StepView<'_>) {}
    /// The frame's final detections.
    fn detections(&mut self, _detections: &[Detection]) {}
}

/// The observer that does nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn wants_particles(&self) -> bool {
        false
    }
}
