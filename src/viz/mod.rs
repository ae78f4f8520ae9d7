//! The Rerun timeline of the method: an [`Observer`] that logs every stage of every frame and
//! every particle-filter step (Sect. 3, steps 1-3) to a [`rerun::RecordingStream`], so the
//! particles can be watched walking the skeleton.
//!
//! Logging is a side channel: the pipeline computes, then hands its results to this observer,
//! which only converts and sends them. Nothing here changes a result.
//!
//! # Timelines
//! - `frame`: sequence, one per [`Observer::frame`] call (0-based).
//! - `stamp`: the frame's header time (ns since the Unix epoch), when the shell gave one with
//!   [`Observer::set_stamp`]; absent otherwise.
//! - `step`: one tick per filter step across the whole recording, plus one tick per frame for
//!   its final result, so scrubbing it walks every particle set of every frame in order. The
//!   frame's inputs sit at the tick of its first step.
//!
//! # Entity paths
//! See [`paths`]; they are stable (the README lists them).

pub mod style;

use image::{GrayImage, RgbImage};
use rerun::{
    Boxes2D, Clear, Ellipses2D, Image, LineStrips2D, Points2D, RecordingStream, Scalars, TextLog,
};

use crate::error::{Error, Result};
use crate::grouping::{Detection, Observer, StepView};
use crate::segments::Segment;
use style::Layer;

/// The stable entity paths of the recording (what each holds, in which archetype).
pub mod paths {
    /// `Image`: the input frame, RGB8 when the frame has colour, else L8.
    pub const IMAGE: &str = "image";
    /// `Image` (L8): the edge map the segments were fitted to.
    pub const EDGES: &str = "image/edges";
    /// `LineStrips2D`: one two-point strip per fitted segment.
    pub const SEGMENTS: &str = "image/segments";
    /// `Points2D`: all center points of the frame (Sect. 4), coloured by radius (viridis,
    /// smallest to largest of the frame).
    pub const CENTERS: &str = "image/centers";
    /// `LineStrips2D`: the model path placed for the current start, labelled
    /// `model path p start s`.
    pub const PLACED: &str = "model/placed";
    /// `Ellipses2D`: the placed path's maximal disks.
    pub const PLACED_DISKS: &str = "model/placed/disks";
    /// `LineStrips2D`: instance i is particle i's walk so far, coloured by its weight
    /// relative to the step's best (viridis: yellow = best).
    pub const PARTICLES: &str = "filter/particles";
    /// `Points2D`: the center point each particle chose in this step (last point of its
    /// walk), coloured as its strip.
    pub const CHOSEN: &str = "filter/chosen";
    /// `Scalars`: N_eff of eq. (10), before any resampling of the step.
    pub const N_EFF: &str = "filter/n_eff";
    /// `Scalars`: candidates x_j considered over all particles in the step.
    pub const CANDIDATES: &str = "filter/candidates";
    /// `Scalars`: the filter iteration t within its particle set (0-based).
    pub const ITERATION: &str = "filter/iteration";
    /// `TextLog`: an event when a particle set begins (`model path p start s`).
    pub const SET: &str = "filter/set";
    /// `TextLog`: an event on each step that resampled (with its N_eff).
    pub const RESAMPLED: &str = "filter/resampled";
    /// `LineStrips2D`: the grouped contours, one two-point strip per segment, detections
    /// best first and each in contour order.
    pub const CONTOUR: &str = "result/contour";
    /// `LineStrips2D`: one strip per detection, its skeleton walk.
    pub const SKELETON: &str = "result/skeleton";
    /// `Ellipses2D`: the maximal disks along every detection's skeleton.
    pub const SKELETON_DISKS: &str = "result/skeleton/disks";
    /// `Boxes2D`: one box per detection, labelled `model score`.
    pub const DETECTIONS: &str = "result/detections";
    /// `Scalars`: the best detection's score (only logged in frames with a detection).
    pub const BEST_SCORE: &str = "result/best_score";

    /// Every path above, for tests and documentation.
    pub const ALL: &[&str] = &[
        IMAGE,
        EDGES,
        SEGMENTS,
        CENTERS,
        PLACED,
        PLACED_DISKS,
        PARTICLES,
        CHOSEN,
        N_EFF,
        CANDIDATES,
        ITERATION,
        SET,
        RESAMPLED,
        CONTOUR,
        SKELETON,
        SKELETON_DISKS,
        DETECTIONS,
        BEST_SCORE,
    ];
}

/// Names of the timelines.
pub mod timelines {
    pub const FRAME: &str = "frame";
    pub const STAMP: &str = "stamp";
    pub const STEP: &str = "step";
}

/// An [`Observer`] that logs to a Rerun recording. Build the stream with
/// [`rerun::RecordingStreamBuilder`] (save, connect or spawn) and hand it over.
///
/// Logging errors do not stop the pipeline: the first is kept and returned by
/// [`RerunObserver::finish`].
pub struct RerunObserver {
    rec: RecordingStream,
    /// Index of the current frame; `None` before the first.
    frame: Option<i64>,
    /// The next tick of the `step` timeline.
    tick: i64,
    stamp: Option<i64>,
    steps: usize,
    /// (model, path, start) of the particle set last stepped.
    set: Option<(String, usize, usize)>,
    error: Option<String>,
}

impl std::fmt::Debug for RerunObserver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RerunObserver")
            .field("frame", &self.frame)
            .field("tick", &self.tick)
            .field("stamp", &self.stamp)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

impl RerunObserver {
    /// An observer logging to `rec`.
    pub fn new(rec: RecordingStream) -> Self {
        RerunObserver {
            rec,
            frame: None,
            tick: 0,
            stamp: None,
            steps: 0,
            set: None,
            error: None,
        }
    }

    /// Filter steps logged so far (over all frames).
    pub fn steps_logged(&self) -> usize {
        self.steps
    }

    /// Frames begun so far.
    pub fn frames_logged(&self) -> usize {
        self.frame.map_or(0, |f| f as usize + 1)
    }

    /// The stream logged to.
    pub fn recording(&self) -> &RecordingStream {
        &self.rec
    }

    /// Flushes the stream (blocking) and reports the first logging error, if any.
    pub fn finish(self) -> Result<()> {
        let flushed = self.rec.flush_blocking();
        if let Some(reason) = self.error {
            return Err(Error::input("rerun recording", reason));
        }
        flushed.map_err(|e| Error::input("rerun recording", format!("flush failed: {e}")))
    }

    /// Puts the stream's clock of this thread at the current frame, stamp and tick.
    fn at(&self, tick: i64) {
        self.rec
            .set_time_sequence(timelines::FRAME, self.frame.unwrap_or(0));
        match self.stamp {
            Some(ns) => self
                .rec
                .set_timestamp_nanos_since_epoch(timelines::STAMP, ns),
            None => self.rec.disable_timeline(timelines::STAMP),
        }
        self.rec.set_time_sequence(timelines::STEP, tick);
    }

    /// Logs one archetype, keeping the first error.
    fn log(&mut self, path: &str, what: &impl rerun::AsComponents) {
        if let Err(e) = self.rec.log(path, what)
            && self.error.is_none()
        {
            tracing::warn!("rerun: logging {path} failed: {e}");
            self.error = Some(format!("logging {path}: {e}"));
        }
    }

    fn gray(image: &GrayImage) -> Image {
        Image::from_l8(image.as_raw().clone(), [image.width(), image.height()])
    }
}

fn xy(p: &[f64]) -> [f32; 2] {
    [p[0] as f32, p[1] as f32]
}

fn segment_strips(segments: &[Segment]) -> Vec<[[f32; 2]; 2]> {
    segments.iter().map(|s| [xy(&s.a), xy(&s.b)]).collect()
}

/// Maximal disks `[x, y, r]` as outlined circles.
fn disks(points: &[[f64; 3]]) -> Ellipses2D {
    Ellipses2D::from_centers_and_half_sizes(
        points.iter().map(|p| xy(p)),
        points.iter().map(|p| [p[2] as f32, p[2] as f32]),
    )
    .with_line_radii([style::ui(style::DISK_WIDTH)])
}

impl Observer for RerunObserver {
    /// Sets the `stamp` time of the next frame and of everything logged after it, until set
    /// again.
    fn set_stamp(&mut self, nanos_since_epoch: i64) {
        self.stamp = Some(nanos_since_epoch);
    }

    fn frame(
        &mut self,
        _width: u32,
        _height: u32,
        image: Option<&GrayImage>,
        colour: Option<&RgbImage>,
    ) {
        self.frame = Some(self.frame.map_or(0, |f| f + 1));
        self.set = None;
        self.at(self.tick);
        // What the last frame left must not show in this one.
        for stale in ["filter", "model", "result", paths::EDGES] {
            self.log(stale, &Clear::recursive());
        }
        // The photograph as the camera gave it: in colour when the frame has colour.
        match (colour, image) {
            (Some(c), _) => {
                let img = Image::from_rgb24(c.as_raw().clone(), [c.width(), c.height()]);
                self.log(paths::IMAGE, &img);
            }
            (None, Some(img)) => {
                let img = Self::gray(img);
                self.log(paths::IMAGE, &img);
            }
            (None, None) => self.log(paths::IMAGE, &Clear::flat()),
        }
    }

    fn edges(&mut self, edges: &GrayImage) {
        self.at(self.tick);
        let img = Self::gray(edges)
            .with_opacity(style::EDGE_OPACITY)
            .with_draw_order(style::order(Layer::Edges));
        self.log(paths::EDGES, &img);
    }

    fn segments(&mut self, segments: &[Segment]) {
        self.at(self.tick);
        let strips = LineStrips2D::new(segment_strips(segments))
            .with_colors([style::SEGMENT_COLOR])
            .with_radii([style::ui(style::SEGMENT_WIDTH)])
            .with_draw_order(style::order(Layer::Segments));
        self.log(paths::SEGMENTS, &strips);
    }

    fn centers(&mut self, centers: &[[f64; 3]]) {
        self.at(self.tick);
        let radii: Vec<f64> = centers.iter().map(|c| c[2]).collect();
        let points = Points2D::new(centers.iter().map(|c| xy(c)))
            .with_colors(style::spread(&radii).into_iter().map(style::viridis))
            .with_radii([style::ui(style::CENTER_SIZE)])
            .with_draw_order(style::order(Layer::Centers));
        self.log(paths::CENTERS, &points);
    }

    fn placed_path(&mut self, model: &str, path: usize, start: usize, points: &[[f64; 3]]) {
        self.at(self.tick);
        let line: Vec<[f32; 2]> = points.iter().map(|p| xy(p)).collect();
        let strip = LineStrips2D::new([line])
            .with_colors([style::PLACED_COLOR])
            .with_radii([style::ui(style::SKELETON_WIDTH)])
            .with_labels([format!("{model} path {path} start {start}")])
            .with_draw_order(style::order(Layer::Placed));
        self.log(paths::PLACED, &strip);
        let rings = disks(points)
            .with_colors([style::PLACED_COLOR])
            .with_draw_order(style::order(Layer::Placed));
        self.log(paths::PLACED_DISKS, &rings);
    }

    fn step(&mut self, step: &StepView<'_>) {
        let tick = self.tick;
        self.tick += 1;
        self.steps += 1;
        self.at(tick);
        let set = (step.model.to_string(), step.path, step.start);
        if self.set.as_ref() != Some(&set) {
            let text = format!("{} path {} start {}", set.0, set.1, set.2);
            self.log(paths::SET, &TextLog::new(text).with_level("INFO"));
            self.set = Some(set);
        }
        let colors: Vec<_> = style::relative(step.particles.iter().map(|p| p.weight))
            .into_iter()
            .map(style::viridis)
            .collect();
        let walks = step
            .particles
            .iter()
            .map(|p| p.walk.iter().map(|c| xy(c)).collect::<Vec<_>>());
        let strips = LineStrips2D::new(walks)
            .with_colors(colors.iter().copied())
            .with_radii([style::ui(style::PARTICLE_WIDTH)])
            .with_draw_order(style::order(Layer::Particles));
        self.log(paths::PARTICLES, &strips);
        let (chosen, chosen_colors): (Vec<_>, Vec<_>) = step
            .particles
            .iter()
            .zip(&colors)
            .filter_map(|(p, c)| p.walk.last().map(|l| (xy(l), *c)))
            .unzip();
        let points = Points2D::new(chosen)
            .with_colors(chosen_colors)
            .with_radii([style::ui(style::CHOSEN_SIZE)])
            .with_draw_order(style::order(Layer::Particles));
        self.log(paths::CHOSEN, &points);
        self.log(paths::N_EFF, &Scalars::single(step.n_eff));
        self.log(paths::CANDIDATES, &Scalars::single(step.candidates as f64));
        self.log(paths::ITERATION, &Scalars::single(step.step as f64));
        if step.resampled {
            let text = format!("resampled at t = {} (N_eff = {:.2})", step.step, step.n_eff);
            self.log(paths::RESAMPLED, &TextLog::new(text).with_level("INFO"));
        }
    }

    fn detections(&mut self, detections: &[Detection]) {
        let tick = self.tick;
        self.tick += 1;
        self.at(tick);
        // The filter's last particles would hide the result.
        self.log(paths::PARTICLES, &Clear::flat());
        self.log(paths::CHOSEN, &Clear::flat());
        let (mut strips, mut colors) = (Vec::new(), Vec::new());
        for (k, d) in detections.iter().enumerate() {
            strips.extend(segment_strips(&d.segments));
            colors.extend(std::iter::repeat_n(
                style::detection_color(k),
                d.segments.len(),
            ));
        }
        let contour = LineStrips2D::new(strips)
            .with_colors(colors)
            .with_radii([style::ui(style::CONTOUR_WIDTH)])
            .with_draw_order(style::order(Layer::Result));
        self.log(paths::CONTOUR, &contour);
        let skeleton = LineStrips2D::new(
            detections
                .iter()
                .map(|d| d.skeleton.iter().map(|p| xy(p)).collect::<Vec<_>>()),
        )
        .with_colors((0..detections.len()).map(style::detection_color))
        .with_radii([style::ui(style::SKELETON_WIDTH)])
        .with_draw_order(style::order(Layer::Result));
        self.log(paths::SKELETON, &skeleton);
        let all: Vec<[f64; 3]> = detections.iter().flat_map(|d| d.skeleton.clone()).collect();
        let rings = disks(&all)
            .with_colors(detections.iter().enumerate().flat_map(|(k, d)| {
                std::iter::repeat_n(style::detection_color(k), d.skeleton.len())
            }))
            .with_draw_order(style::order(Layer::Result));
        self.log(paths::SKELETON_DISKS, &rings);
        let boxes = Boxes2D::from_mins_and_sizes(
            detections
                .iter()
                .map(|d| [d.bbox[0] as f32, d.bbox[1] as f32]),
            detections.iter().map(|d| {
                [
                    (d.bbox[2] - d.bbox[0]) as f32,
                    (d.bbox[3] - d.bbox[1]) as f32,
                ]
            }),
        )
        .with_labels(
            detections
                .iter()
                .map(|d| format!("{} {:.3}", d.model, d.score)),
        )
        .with_colors((0..detections.len()).map(style::detection_color))
        .with_draw_order(style::order(Layer::Result));
        self.log(paths::DETECTIONS, &boxes);
        if let Some(best) = detections.first() {
            self.log(paths::BEST_SCORE, &Scalars::single(best.score));
        }
    }
}

#[cfg(test)]
mod tests;
