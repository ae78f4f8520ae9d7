//! Observation of the engine's internals: called by [`super::Pipeline`] at each stage and at
//! every particle-filter step. The default does nothing and costs nothing.

use image::{GrayImage, RgbImage};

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
    /// A new frame begins; `image` is the gray input if there is one, `colour` the frame's
    /// colour image when it has one ([`Pipeline::run_coloured`](super::Pipeline::run_coloured)).
    fn frame(
        &mut self,
        _width: u32,
        _height: u32,
        _image: Option<&GrayImage>,
        _colour: Option<&RgbImage>,
    ) {
    }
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

/// Two observers that both see every call, the first first (e.g. the node's particle cloud
/// and a Rerun recording, or `detect`'s preview and the Rerun session).
pub struct Tee<'a>(pub &'a mut dyn Observer, pub &'a mut dyn Observer);

impl Observer for Tee<'_> {
    fn set_stamp(&mut self, nanos_since_epoch: i64) {
        self.0.set_stamp(nanos_since_epoch);
        self.1.set_stamp(nanos_since_epoch);
    }
    fn frame(
        &mut self,
        width: u32,
        height: u32,
        image: Option<&GrayImage>,
        colour: Option<&RgbImage>,
    ) {
        self.0.frame(width, height, image, colour);
        self.1.frame(width, height, image, colour);
    }
    fn edges(&mut self, edges: &GrayImage) {
        self.0.edges(edges);
        self.1.edges(edges);
    }
    fn segments(&mut self, segments: &[Segment]) {
        self.0.segments(segments);
        self.1.segments(segments);
    }
    fn centers(&mut self, centers: &[[f64; 3]]) {
        self.0.centers(centers);
        self.1.centers(centers);
    }
    fn placed_path(&mut self, model: &str, path: usize, start: usize, points: &[[f64; 3]]) {
        self.0.placed_path(model, path, start, points);
        self.1.placed_path(model, path, start, points);
    }
    fn wants_particles(&self) -> bool {
        self.0.wants_particles() || self.1.wants_particles()
    }
    fn step(&mut self, step: &StepView<'_>) {
        self.0.step(step);
        self.1.step(step);
    }
    fn detections(&mut self, detections: &[Detection]) {
        self.0.detections(detections);
        self.1.detections(detections);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts the calls it sees.
    #[derive(Default)]
    struct Count {
        stamp: Option<i64>,
        frames: usize,
        steps: usize,
        wants: bool,
    }

    impl Observer for Count {
        fn set_stamp(&mut self, ns: i64) {
            self.stamp = Some(ns);
        }
        fn frame(&mut self, _: u32, _: u32, _: Option<&GrayImage>, _: Option<&RgbImage>) {
            self.frames += 1;
        }
        fn wants_particles(&self) -> bool {
            self.wants
        }
        fn step(&mut self, _: &StepView<'_>) {
            self.steps += 1;
        }
    }

    #[test]
    fn tee_forwards_every_call_to_both_and_wants_what_either_wants() {
        let (mut a, mut b) = (Count::default(), Count::default());
        {
            let mut tee = Tee(&mut a, &mut b);
            assert!(!tee.wants_particles());
            tee.set_stamp(7);
            tee.frame(2, 2, None, None);
            let step = StepView {
                model: "m",
                path: 0,
                start: 0,
                step: 0,
                particles: &[],
                n_eff: 1.0,
                candidates: 0,
                resampled: false,
            };
            tee.step(&step);
        }
        for c in [&a, &b] {
            assert_eq!((c.stamp, c.frames, c.steps), (Some(7), 1, 1));
        }
        b.wants = true;
        assert!(Tee(&mut a, &mut b).wants_particles());
        assert!(!Tee(&mut a, &mut NoObserver).wants_particles());
    }
}
