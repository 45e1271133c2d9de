//! What a plan comes to on this device: the render size, sample count, color target and
//! uniform layout, or a refusal naming the setting to change, before anything is created.

use ash::vk;

use super::bindings::UniformLayout;
use super::DEPTH_FORMAT;
use crate::error::{Error, Result};
use crate::eye::EyeScene;
use crate::gpu::context::Context;
use crate::gpu::upload::{GpuDraw, GpuLight};
use crate::plan::{ColorTarget, RenderPlan};

/// Most lights the generic pipeline's array holds (the device's uniform range may lower it).
const GENERIC_LIGHT_CAPACITY: u32 = 256;

/// The sizes and formats a renderer is built with.
pub(super) struct Shape {
    /// The size rendered at: the scene's, times the supersampling factor.
    pub extent: vk::Extent2D,
    /// Samples per pixel of the attachments (multisampling).
    pub samples: vk::SampleCountFlags,
    /// The color target's format (what was asked for, if the device offers it).
    pub target: ColorTarget,
    pub uniforms: UniformLayout,
}

impl Shape {
    /// Fit `plan` for `scene` to the device, or refuse what it cannot hold.
    pub fn fit(ctx: &Context, scene: &EyeScene, plan: &RenderPlan) -> Result<Shape> {
        if plan.programs.is_empty() {
            return Err(Error::Usage(
                "a renderer needs at least one shading mode".into(),
            ));
        }
        let max = ctx.max_image_side();
        if scene.width > max || scene.height > max {
            return Err(Error::DeviceLimit {
                setting: "image.width/height",
                message: format!(
                    "image {}×{} is larger than this device allows ({max} per side): lower \
                     image.width/height",
                    scene.width, scene.height
                ),
            });
        }
        let aa = plan.antialias;
        let k = plan.supersample();
        let (width, height) = (
            scene.width.saturating_mul(k),
            scene.height.saturating_mul(k),
        );
        if width > max || height > max {
            return Err(Error::DeviceLimit {
                setting: "image.supersample",
                message: format!(
                    "image {}×{} with supersample = {k} renders a {width}×{height} target, \
                     larger than this device allows ({max} per side): lower image.supersample \
                     or image.width/height",
                    scene.width, scene.height
                ),
            });
        }
        let offered = msaa_sample_counts(ctx);
        if !offered.contains(&aa.msaa) {
            let list: Vec<String> = offered.iter().map(u32::to_string).collect();
            return Err(Error::DeviceLimit {
                setting: "image.msaa",
                message: format!(
                    "msaa = {} (image.msaa, --msaa): this device ({}) offers {} samples per \
                     pixel for float color and depth: use one of those",
                    aa.msaa,
                    ctx.device_name(),
                    list.join(", ")
                ),
            });
        }
        let samples = vk::SampleCountFlags::from_raw(aa.msaa);
        let target = if plan.target.supported(ctx, samples) {
            plan.target
        } else {
            ColorTarget::Float
        };
        // Color, depth, resolve and readback targets: refuse up front what the device's
        // largest memory heap cannot hold, rather than fail part-way through allocation.
        let pixels = width as u64 * height as u64;
        let texel = target.bytes_per_pixel();
        let resolve = if aa.msaa > 1 { texel } else { 0 };
        let needed = pixels * (u64::from(aa.msaa) * (texel + 4) + resolve + texel);
        let heap = ctx.largest_heap_bytes();
        if needed > heap {
            return Err(Error::DeviceLimit {
                setting: "image.width/height",
                message: format!(
                    "image {}×{} needs {} MiB of render targets, more than this device's largest \
                     memory heap ({} MiB): lower image.width/height, image.msaa or \
                     image.supersample",
                    scene.width,
                    scene.height,
                    needed >> 20,
                    heap >> 20
                ),
            });
        }
        let limits = &ctx.properties.limits;
        let device_capacity = limits.max_uniform_buffer_range / size_of::<GpuLight>() as u32;
        let light_capacity = if plan.generic {
            GENERIC_LIGHT_CAPACITY.min(device_capacity)
        } else {
            (scene.lights.len() as u32).max(1)
        };
        if scene.lights.len() as u32 > light_capacity.min(device_capacity) {
            let most = light_capacity.min(device_capacity);
            // The specialised pipelines hold what the device allows; the generic one may hold less.
            let fix = if plan.generic && device_capacity > most {
                format!(
                    "remove lights down to {most}, or render without --generic (a specialised \
                     pipeline holds up to {device_capacity} here)"
                )
            } else {
                format!("remove lights down to {most} (merge nearby lights into one)")
            };
            return Err(Error::DeviceLimit {
                setting: "lights",
                message: format!(
                    "lights: the scene has {} lights, but this {} pipeline holds at most {most} \
                     (the device's uniform buffer range is {} bytes): {fix}",
                    scene.lights.len(),
                    if plan.generic {
                        "generic"
                    } else {
                        "specialised"
                    },
                    limits.max_uniform_buffer_range
                ),
            });
        }
        let align = limits.min_uniform_buffer_offset_alignment.max(1);
        let draw_size = size_of::<GpuDraw>() as u64;
        Ok(Shape {
            extent: vk::Extent2D { width, height },
            samples,
            target,
            uniforms: UniformLayout {
                light_capacity,
                draw_stride: draw_size.div_ceil(align) * align,
            },
        })
    }
}

/// The multisample counts this device offers for both render targets (float color, float
/// depth), ascending; always includes 1.
pub fn msaa_sample_counts(ctx: &Context) -> Vec<u32> {
    let limits = &ctx.properties.limits;
    let mut offered =
        limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts;
    for (format, usage) in [
        (
            ColorTarget::Float.format(),
            vk::ImageUsageFlags::COLOR_ATTACHMENT,
        ),
        (DEPTH_FORMAT, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT),
    ] {
        // SAFETY: a plain query on a live physical device.
        let properties = unsafe {
            ctx.instance.get_physical_device_image_format_properties(
                ctx.physical,
                format,
                vk::ImageType::TYPE_2D,
                vk::ImageTiling::OPTIMAL,
                usage,
                vk::ImageCreateFlags::empty(),
            )
        };
        offered &= properties.map_or(vk::SampleCountFlags::TYPE_1, |p| p.sample_counts);
    }
    (0..7)
        .map(|i| 1u32 << i)
        .filter(|&n| n == 1 || offered.contains(vk::SampleCountFlags::from_raw(n)))
        .collect()
}
