//! The color target's format: as much precision as the output needs, and no more.
//!
//! Measuring needs the float target (error against the truth, float files). A PNG needs only its
//! own bits, and on lavapipe most of a frame with cheap shading is writing the target: at
//! 1920×1080 the 8-bit target made specialised flat and Gouraud frames about 2.3× faster than
//! the float one (`bench --specialization`, BENCHMARKS.md).

use ash::vk;

use super::context::Context;
pub use crate::color_target::ColorTarget;

/// What the frame is rendered into, in Vulkan's terms. Each is read back as linear float RGBA
/// all the same.
impl ColorTarget {
    pub(super) fn format(self) -> vk::Format {
        match self {
            ColorTarget::Float => vk::Format::R32G32B32A32_SFLOAT,
            ColorTarget::Unorm16 => vk::Format::R16G16B16A16_UNORM,
            ColorTarget::Unorm8 => vk::Format::R8G8B8A8_UNORM,
        }
    }

    /// Whether this device can render into the target with `samples` per pixel and copy it out.
    /// R8G8B8A8_UNORM and the float format always can; R16G16B16A16_UNORM is optional.
    pub(super) fn supported(self, ctx: &Context, samples: vk::SampleCountFlags) -> bool {
        let needed =
            vk::FormatFeatureFlags::COLOR_ATTACHMENT | vk::FormatFeatureFlags::TRANSFER_SRC;
        // SAFETY: `ctx.physical` was enumerated from `ctx.instance`, which lives as long as
        // `ctx`; the query returns the properties by value.
        let features = unsafe {
            ctx.instance
                .get_physical_device_format_properties(ctx.physical, self.format())
        };
        // SAFETY: as above; the arguments are plain values (a core format, type, tiling and
        // usage, no flags).
        let properties = unsafe {
            ctx.instance.get_physical_device_image_format_properties(
                ctx.physical,
                self.format(),
                vk::ImageType::TYPE_2D,
                vk::ImageTiling::OPTIMAL,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                vk::ImageCreateFlags::empty(),
            )
        };
        features.optimal_tiling_features.contains(needed)
            && properties.is_ok_and(|p| p.sample_counts.contains(samples))
    }

    /// Tightly packed texels, as `vkCmdCopyImageToBuffer` writes them, as linear float RGBA.
    pub(super) fn decode(self, bytes: &[u8]) -> Vec<[f32; 4]> {
        match self {
            // pod_collect_to_vec copies without assuming the mapped pointer is 16-byte aligned.
            ColorTarget::Float => bytemuck::pod_collect_to_vec(bytes),
            ColorTarget::Unorm16 => bytes
                .chunks_exact(8)
                .map(|t| {
                    std::array::from_fn(|c| {
                        f32::from(u16::from_ne_bytes([t[2 * c], t[2 * c + 1]])) / 65535.0
                    })
                })
                .collect(),
            ColorTarget::Unorm8 => crate::frame::unorm8_to_float(bytes),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unorm_texels_decode_to_values_that_quantise_back_exactly() {
        let bytes8 = [0u8, 1, 128, 255];
        let p = ColorTarget::Unorm8.decode(&bytes8)[0];
        assert_eq!(p.map(crate::output::to_u8), bytes8);
        let words = [0u16, 1, 40000, 65535];
        let bytes16: Vec<u8> = words.iter().flat_map(|w| w.to_ne_bytes()).collect();
        let p = ColorTarget::Unorm16.decode(&bytes16)[0];
        assert_eq!(p.map(crate::output::to_u16), words);
        let floats = [0.25f32, 2.0, -1.0, 1.0];
        let bytes32: Vec<u8> = bytemuck::cast_slice(&floats).to_vec();
        assert_eq!(ColorTarget::Float.decode(&bytes32)[0], floats);
    }
}
