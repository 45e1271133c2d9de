//! Everything that touches Vulkan. Nothing outside this module names a `vk::` type.

mod context;
mod limits;
mod memory;
mod owned;
mod pipeline;
mod renderer;
mod slices;
mod target;
mod upload;

pub use crate::plan::{Program, RenderOptions, RenderPlan};
pub use context::{
    Context, ContextOptions, ValidationReport, ValidationWatch, FILTERED_MESSAGES, VALIDATE_ENV,
};
pub use limits::DeviceLimits;
pub use renderer::{msaa_sample_counts, Renderer};
pub use target::ColorTarget;
