//! vkshade: the classic local illumination model rendered with raw Vulkan, measured against an
//! f64 reference.

pub mod error;
pub mod mesh;
pub mod scene;
pub mod shading;

pub use error::{Error, Result};
pub mod adaptive;
pub mod antialias;
pub mod batch;
pub mod blocks;
pub mod budget;
#[cfg(feature = "cli")]
pub mod cli;
pub mod color_target;
pub mod depth_cue;
pub mod encoding;
pub mod escape;
pub mod eye;
pub mod features;
pub mod frame;
pub mod gltf;
pub mod gpu;
pub mod input;
pub mod interface;
pub mod light;
pub mod material;
pub mod metrics;
pub mod output;
pub mod pass;
pub mod plan;
pub mod prepare;
pub mod reference;
pub mod shaders;
pub mod size;
pub mod text;
pub mod values;
