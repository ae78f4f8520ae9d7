//! The live ROS 2 Jazzy node on ros2-client (RustDDS; no ROS install needed): image in,
//! contours, markers, particles and path out, parameters served to `ros2 param`.

pub mod names;
pub mod node;
pub mod params;
mod stats;
mod worker;

pub use node::{DEFAULT_NODE_NAME, NodeSetup, load_models, run, run_observed};
pub use params::{NodeConfig, NodeParams};
