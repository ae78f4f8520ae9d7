//! Contour grouping based on local symmetry (Adluru, Latecki, Lakaemper, Young, Bai, Gross,
//! ICCV 2007): grouping edge segments into the contour of a known object by walking along its
//! skeleton with a Rao-Blackwellized particle filter.
//!
//! The core ([`grouping::Pipeline`] and the stage modules) is pure and synchronous; the CLI,
//! the ROS 2 node and the MCAP replay are thin shells around it.
//!
//! A bottle drawn into a synthetic scene, found by the bottle model built from the same
//! drawing (the whole pipeline: edges, segments, center points, particle filter, detections):
//!
//! ```
//! use contour_grouping::grouping::{FrameInput, NoObserver, Pipeline};
//! use contour_grouping::synth::{Placement, SceneSpec, render};
//! use contour_grouping::{Params, model};
//!
//! let spec = SceneSpec {
//!     objects: vec![Placement::upright("bottle", [160.0, 120.0], 150.0)],
//!     ..SceneSpec::default()
//! };
//! let scene = render(&spec)?;
//! let params = Params::default();
//! let bottle = model::build_builtin("bottle", &params.model)?;
//! let pipeline = Pipeline::new(params, vec![bottle])?;
//! let result = pipeline.run(FrameInput::Image(&scene.image), &mut NoObserver)?;
//!
//! let best = &result.detections[0];
//! let truth = scene.truth.objects[0].bbox;
//! assert_eq!(best.model, "bottle");
//! assert!(contour_grouping::grouping::nms::iou(&best.bbox, &truth) > 0.7);
//! // The grouped contour: the segments in the order the walk met them.
//! assert!(best.segments.len() >= 4);
//! # Ok::<(), contour_grouping::Error>(())
//! ```

pub mod centers;
pub mod edges;
pub mod error;
pub mod eval;
pub mod filter;
pub mod grouping;
pub mod interfaces;
pub mod model;
pub mod params;
pub mod replay;
#[cfg(feature = "ros")]
pub mod ros;
pub mod segments;
pub mod skeleton;
pub mod smoothness;
pub mod synth;
#[cfg(feature = "viz")]
pub mod viz;

pub use error::{Error, Result};
pub use grouping::{Detection, FrameInput, FrameResult, Pipeline};
pub use model::ShapeModel;
pub use params::Params;
