//! The pipeline thread of the node: takes the newest frame, decodes it, runs the
//! [`Pipeline`], publishes the results. Parameter changes apply from the next frame.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use image::{Rgb, RgbImage};
use imageproc::drawing::draw_line_segment_mut;
use ros2_client::Publisher;

use super::node::{Frame, Shared, Slot};
use super::params::NodeConfig;
use super::stats::Stats;
use crate::grouping::observer::Tee;
use crate::grouping::{FrameResult, NoObserver, Observer, Pipeline, StepView};
use crate::interfaces::{
    ContourArray, DecodedImage, Header, Image, ImageLimits, MarkerArray, MarkerStyle, Path, Pose,
    PoseArray, decode_compressed, decode_image, frame_markers, head_pose, walk_path,
};
use crate::model::ShapeModel;

/// The node's publishers.
pub(super) struct Outputs {
    pub contours: Publisher<ContourArray>,
    pub markers: Publisher<MarkerArray>,
    pub particles: Publisher<PoseArray>,
    pub path: Publisher<Path>,
    pub debug_image: Publisher<Image>,
}

/// Keeps, for every particle set (model, path, start), its particles' heads (pixels) at its
/// latest step.
#[derive(Default)]
struct ParticleCloud {
    latest: BTreeMap<(String, usize, usize), Vec<Pose>>,
}

impl Observer for ParticleCloud {
    fn step(&mut self, step: &StepView<'_>) {
        let heads = step
            .particles
            .iter()
            .filter_map(|p| head_pose(&p.walk, 1.0))
            .collect();
        self.latest
            .insert((step.model.to_string(), step.path, step.start), heads);
    }
}

impl ParticleCloud {
    /// Every particle's head, as AMCL's particle cloud, scaled to metres.
    fn poses(&self, header: &Header, s: f64) -> PoseArray {
        let mut poses: Vec<Pose> = self.latest.values().flatten().copied().collect();
        for p in &mut poses {
            p.position.x *= s;
            p.position.y *= s;
        }
        PoseArray {
            header: header.clone(),
            poses,
        }
    }
}

fn limits(cfg: &NodeConfig) -> ImageLimits {
    ImageLimits {
        max_pixels: u64::try_from(cfg.node.max_image_pixels).unwrap_or(0),
    }
}

/// The gray input in colour with the grouped segments (red) and skeleton walks (green).
fn debug_image(header: &Header, gray: &image::GrayImage, result: &FrameResult) -> Image {
    let mut rgb = RgbImage::from_fn(gray.width(), gray.height(), |x, y| {
        let v = gray.get_pixel(x, y)[0];
        Rgb([v, v, v])
    });
    for d in &result.detections {
        for s in &d.segments {
            let (a, b) = (
                (s.a[0] as f32, s.a[1] as f32),
                (s.b[0] as f32, s.b[1] as f32),
            );
            draw_line_segment_mut(&mut rgb, a, b, Rgb([255, 40, 40]));
        }
        for w in d.skeleton.windows(2) {
            let (a, b) = (
                (w[0][0] as f32, w[0][1] as f32),
                (w[1][0] as f32, w[1][1] as f32),
            );
            draw_line_segment_mut(&mut rgb, a, b, Rgb([40, 255, 40]));
        }
    }
    Image {
        header: header.clone(),
        height: rgb.height(),
        width: rgb.width(),
        encoding: "rgb8".into(),
        is_bigendian: 0,
        step: rgb.width() * 3,
        data: rgb.into_raw(),
    }
}

fn publish<M: serde::Serialize>(p: &Publisher<M>, what: &str, msg: M, stats: &Stats) {
    if let Err(e) = p.publish(msg) {
        stats.publish_failed(what, &e.to_string());
    }
}

/// The worker loop; returns when the slot is closed. `external` sees every frame given to
/// the pipeline, its stamp set from the image header first.
pub(super) fn run(
    models: Vec<ShapeModel>,
    out: Outputs,
    slot: &Slot,
    stats: &Stats,
    shared: &Shared,
    stop: &AtomicBool,
    external: &mut dyn Observer,
) {
    let mut cfg = shared
        .config
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clone();
    let mut seen = shared.generation.load(Ordering::SeqCst);
    let mut pipeline = match Pipeline::new(cfg.engine.clone(), models) {
        Ok(p) => p,
        Err(e) => {
            tracing::error!("pipeline: {e}");
            return;
        }
    };
    let mut next_start = Instant::now();
    while !stop.load(Ordering::SeqCst) {
        // Rate limit: let frames arrive (the newest replaces the others) until allowed.
        let now = Instant::now();
        if next_start > now {
            std::thread::sleep(next_start - now);
        }
        let Some((frame, received)) = slot.take() else {
            break;
        };
        let g = shared.generation.load(Ordering::SeqCst);
        if g != seen {
            seen = g;
            cfg = shared
                .config
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .clone();
            if let Err(e) = pipeline.set_params(cfg.engine.clone()) {
                tracing::error!("new engine parameters refused: {e}");
            }
        }
        if cfg.node.max_rate_hz > 0.0 {
            next_start = Instant::now() + Duration::from_secs_f64(1.0 / cfg.node.max_rate_hz);
        }
        let (topic, header, decoded) = match &frame {
            Frame::Raw(m) => ("image", &m.header, decode_image(m, limits(&cfg))),
            Frame::Compressed(m) => (
                "image/compressed",
                &m.header,
                decode_compressed(m, limits(&cfg)),
            ),
        };
        let decoded = match decoded {
            Ok(d) => d,
            Err(e) => {
                stats.error(topic, &e.to_string());
                continue;
            }
        };
        let mut cloud = ParticleCloud::default();
        let mut quiet = NoObserver;
        let own: &mut dyn Observer = if cfg.node.publish_particles {
            &mut cloud
        } else {
            &mut quiet
        };
        let mut observer = Tee(own, &mut *external);
        observer.set_stamp(header.stamp.as_nanos());
        let Some(result) = run_engine(&pipeline, &decoded, &cfg, &mut observer, topic, stats)
        else {
            continue;
        };
        publish_all(&out, header, &result, &cloud, &decoded, &cfg, stats);
        stats.processed(received.elapsed().as_secs_f64() * 1e3);
    }
}

/// Runs the pipeline on a decoded frame. An error or a panic inside the engine is counted
/// against `topic` (and `None` returned) so that the node keeps serving.
fn run_engine(
    pipeline: &Pipeline,
    decoded: &DecodedImage,
    cfg: &NodeConfig,
    observer: &mut dyn Observer,
    topic: &str,
    stats: &Stats,
) -> Option<FrameResult> {
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let (input, colour) = decoded.input(cfg.node.input_is_edge_map);
        pipeline.run_coloured(input, colour, observer)
    }));
    match run {
        Ok(Ok(r)) => Some(r),
        Ok(Err(e)) => {
            stats.error(topic, &format!("pipeline: {e}"));
            None
        }
        Err(panic) => {
            let why = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown");
            stats.error(topic, &format!("pipeline panicked: {why}"));
            None
        }
    }
}

/// Publishes a frame's results: its contours and skeleton markers, and, as configured, the
/// particles' heads, the best walk as a path and the debug image.
fn publish_all(
    out: &Outputs,
    header: &Header,
    result: &FrameResult,
    cloud: &ParticleCloud,
    decoded: &DecodedImage,
    cfg: &NodeConfig,
    stats: &Stats,
) {
    let s = cfg.node.marker_scale;
    let style = MarkerStyle {
        metres_per_pixel: s,
        line_width_px: cfg.node.marker_line_width_px,
        text_height_px: cfg.node.marker_text_height_px,
    };
    publish(
        &out.contours,
        "contours",
        ContourArray::from_result(header, result),
        stats,
    );
    publish(
        &out.markers,
        "markers",
        frame_markers(header, result, &style),
        stats,
    );
    if cfg.node.publish_particles {
        publish(&out.particles, "particles", cloud.poses(header, s), stats);
    }
    if cfg.node.publish_path {
        let walk = result
            .detections
            .first()
            .map(|d| d.skeleton.as_slice())
            .unwrap_or(&[]);
        publish(&out.path, "path", walk_path(header, walk, s), stats);
    }
    if cfg.node.enable_debug_image {
        publish(
            &out.debug_image,
            "debug image",
            debug_image(header, &decoded.gray, result),
            stats,
        );
    }
}
