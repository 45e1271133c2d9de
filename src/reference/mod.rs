//! The f64 ground truth, computed on the CPU independently of the GPU path.

mod lighting;
mod raycast;

pub use lighting::{specular_power, Lighting};
pub use raycast::{Hit, Reference};
