//! The f64 ground truth, computed on the CPU independently of the GPU path.

mod agreement;
mod analytic;
mod bvh;
pub mod criterion;
mod lighting;
mod quadratic;
mod raycast;
mod truth;

pub use agreement::{agree, Agreement};
pub use bvh::Hit;
pub use lighting::{gap, power_near_one, unit_or, Lighting};
pub use raycast::{Ray, Reference};
pub use truth::{render_truth, Truth, TruthOptions};
