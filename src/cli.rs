//! The flags `render` and `bench` share: the Vulkan device and the validation layer, the depth
//! pre-pass, the adaptive mode's tolerance and the mesh cache. One clap struct, flattened into
//! each binary's own (`#[command(flatten)]`), so both spell, parse and default them alike.
//! Behind the `cli` feature, as clap is. The help texts are `render`'s; `bench` words some of
//! them for its runs (its `Args`).

use crate::gpu::ContextOptions;

#[derive(clap::Args, Debug, Clone, Default)]
pub struct RendererArgs {
    /// Run under VK_LAYER_KHRONOS_validation (also VKSHADE_VALIDATE=1); any message fails the run.
    #[arg(long)]
    pub validate: bool,
    /// Without the depth pre-pass (hidden surfaces are then shaded too; each binary's help
    /// names the modes that have one, from the mode table).
    #[arg(long)]
    pub no_depth_prepass: bool,
    /// The adaptive mode's tolerance in 8-bit steps (0 to 255): a triangle is shaded per vertex
    /// only where the bound on its Gouraud error is within it. Overrides the scene's
    /// shading.adaptive_tolerance (default 1).
    #[arg(
        long,
        value_name = "STEPS",
        allow_negative_numbers = true,
        value_parser = crate::shading::parse_tolerance
    )]
    pub adaptive_tolerance: Option<f64>,
    /// Parse every OBJ file, neither reading nor writing the mesh cache (large OBJ files are
    /// otherwise kept, parsed, in $XDG_CACHE_HOME/vkshade or ~/.cache/vkshade, or
    /// $VKSHADE_CACHE_DIR; VKSHADE_NO_CACHE=1 also turns it off).
    #[arg(long)]
    pub no_cache: bool,
    /// Use the first Vulkan device whose name contains this (e.g. llvmpipe).
    #[arg(long)]
    pub device: Option<String>,
}

impl RendererArgs {
    /// The Vulkan context the flags ask for: the device, and validation with `--validate` or
    /// `VKSHADE_VALIDATE` (`VKSHADE_GPU_AV` adds GPU-assisted validation).
    pub fn context_options(&self) -> ContextOptions {
        ContextOptions {
            validate: self.validate,
            device_name: self.device.clone(),
            gpu_assisted: false,
        }
        .validate_from_env()
    }

    /// Whether the modes with a depth pre-pass draw it first.
    pub fn depth_prepass(&self) -> bool {
        !self.no_depth_prepass
    }
}
