//! Contour grouping based on local symmetry (Adluru, Latecki, Lakaemper, Young, Bai, Gross,
//! ICCV 2007): grouping edge segments into the contour of a known object by walking along its
//! skeleton with a Rao-Blackwellized particle filter.
//!
//! The core ([`grouping::Pipeline`] and the stage modules) is pure and synchronous; the CLI,
//! the ROS 2 node and the MCAP replay are thin shells around it.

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
