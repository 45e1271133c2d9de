//! The color target's format, as plain data: the plan picks it, the gpu maps it to Vulkan
//! (gpu/target.rs), outputs name the one they need.

/// The color target's format: as much precision as the output needs, and no more (see
/// `output::ImageFormat::color_target`; gpu/target.rs maps it to Vulkan).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorTarget {
    /// 32-bit float RGBA: measuring, float files, anti-aliasing.
    #[default]
    Float,
    /// 16-bit unorm: sRGB and 16-bit PNGs.
    Unorm16,
    /// 8-bit unorm: linear 8-bit PNGs.
    Unorm8,
}

impl ColorTarget {
    pub fn name(self) -> &'static str {
        match self {
            ColorTarget::Float => "32-bit float",
            ColorTarget::Unorm16 => "16-bit unorm",
            ColorTarget::Unorm8 => "8-bit unorm",
        }
    }

    pub fn bytes_per_pixel(self) -> u64 {
        match self {
            ColorTarget::Float => 16,
            ColorTarget::Unorm16 => 8,
            ColorTarget::Unorm8 => 4,
        }
    }
}
