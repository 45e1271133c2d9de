//! The f64 ground truth, computed on the CPU independently of the GPU path.

mod analytic;
mod bvh;
mod lighting;
mod quadratic;
mod raycast;
mod truth;

pub use bvh::Hit;
pub use lighting::{specular_power, Lighting};
pub use raycast::Reference;
pub use truth::{render_truth, Truth, TruthOptions};
