//! What a plan comes to on this device: the render size, sample count, color target, uniform
//! layout, and how large a slice of an object and a storage-buffer window may be
//! (src/gpu/slices.rs); or a refusal naming the setting to change, before anything is created.
//! Every device limit the renderer depends on is read here (src/gpu/limits.rs lists them).

use ash::vk;

use super::bindings::{self, element_count, UniformLayout};
use super::DEPTH_FORMAT;
use crate::blocks::{GpuDraw, GpuFrame, GpuLight, GpuPush};
use crate::error::{Error, Result};
use crate::eye::EyeScene;
use crate::gpu::context::Context;
use crate::gpu::limits::DeviceLimits;
use crate::gpu::slices::{SliceLimits, WindowSize, WindowSizes};
use crate::gpu::upload::{GpuVertex, Packed};
use crate::interface::Kind;
use crate::interface::FLAT_GROUP_SIZE;
use crate::pass::{self, Per};
use crate::plan::{ColorTarget, RenderPlan};
use crate::size;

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
    /// The most one slice of an object may hold.
    pub slices: SliceLimits,
    /// The storage buffers' windows.
    pub windows: WindowSizes,
}

impl Shape {
    /// Fit `plan` for `scene` to the device, or refuse what it cannot hold.
    pub fn fit(ctx: &Context, scene: &EyeScene, plan: &RenderPlan) -> Result<Shape> {
        if plan.programs.is_empty() {
            return Err(Error::Usage(
                "a renderer needs at least one shading mode".into(),
            ));
        }
        let limits = ctx.limits();
        check_interface(ctx, plan, &limits)?;
        let max = limits.image_side;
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
        // The largest of the targets, each its own allocation: the multisampled color or depth
        // attachment, or the single-sample color target and readback buffer.
        let largest = pixels * (u64::from(aa.msaa) * texel.max(4)).max(texel);
        if largest > limits.memory_allocation_size {
            return Err(Error::DeviceLimit {
                setting: "image.width/height",
                message: format!(
                    "image {}×{} needs a {} render target, more than this device allocates at \
                     once ({}): lower image.width/height, image.msaa or image.supersample",
                    scene.width,
                    scene.height,
                    size::format(largest),
                    size::format(limits.memory_allocation_size)
                ),
            });
        }
        if needed > heap {
            return Err(Error::DeviceLimit {
                setting: "image.width/height",
                message: format!(
                    "image {}×{} needs {} of render targets, more than this device's largest \
                     memory heap ({}): lower image.width/height, image.msaa or \
                     image.supersample",
                    scene.width,
                    scene.height,
                    size::format(needed),
                    size::format(heap)
                ),
            });
        }
        let device_capacity = limits.uniform_buffer_range / size_of::<GpuLight>() as u32;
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
                    limits.uniform_buffer_range
                ),
            });
        }
        let align = ctx.offset_alignments().0;
        let draw_size = size_of::<GpuDraw>() as u64;
        let (slices, windows) = slicing(ctx, plan, &limits)?;
        Ok(Shape {
            extent: vk::Extent2D { width, height },
            samples,
            target,
            uniforms: UniformLayout {
                light_capacity,
                draw_stride: draw_size.div_ceil(align) * align,
            },
            slices,
            windows,
        })
    }

    /// Refuse scene buffers the device cannot allocate, now that they are packed.
    pub fn fit_buffers(&self, ctx: &Context, plan: &RenderPlan, packed: &Packed) -> Result<()> {
        let most = ctx.limits().memory_allocation_size;
        let triangles = packed.indices.len() as u64 / 3;
        // Every storage buffer the plan has (the mesh always), and the per-object uniforms.
        let mut buffers: Vec<(&str, u64)> = pass::Buffer::ALL
            .into_iter()
            .filter(|&b| plan.buffer_use(b).any() || is_mesh(b))
            .map(|b| {
                (
                    b.name(),
                    element_count(b, packed, triangles) * b.element().0,
                )
            })
            .collect();
        buffers.push((
            "per-object uniforms",
            packed.draws.len() as u64 * self.uniforms.draw_stride,
        ));
        for (name, bytes) in buffers {
            if bytes > most {
                return Err(Error::DeviceLimit {
                    setting: "objects",
                    message: format!(
                        "the scene's {name} take {}, more than this device allocates at once \
                         ({}): use fewer or coarser objects (shape segments, rings, sides, \
                         divisions; a decimated mesh)",
                        size::format(bytes),
                        size::format(most)
                    ),
                });
            }
        }
        // Draw blocks are bound at 32-bit dynamic offsets.
        if packed.draws.len() as u64 * self.uniforms.draw_stride > u64::from(u32::MAX) {
            return Err(Error::DeviceLimit {
                setting: "objects",
                message: format!(
                    "{} objects: their uniform blocks pass 4 GiB, beyond 32-bit offsets: use \
                     fewer objects",
                    packed.draws.len()
                ),
            });
        }
        Ok(())
    }
}

/// Bytes of one packed vertex.
const VERTEX_BYTES: u64 = size_of::<GpuVertex>() as u64;

/// The scene's own mesh, which every renderer uploads.
fn is_mesh(buffer: pass::Buffer) -> bool {
    matches!(buffer, pass::Buffer::Vertices | pass::Buffer::Indices)
}

/// How large a slice and a storage window may be: each slice must fit one flat dispatch
/// (maxComputeWorkGroupCount[0] groups of FLAT_GROUP_SIZE triangles), its indices and colors
/// and vertices one window of maxStorageBufferRange bytes starting at an aligned offset at or
/// below its first element, and its index values one indexed draw (maxDrawIndexedIndexValue).
fn slicing(
    ctx: &Context,
    plan: &RenderPlan,
    limits: &DeviceLimits,
) -> Result<(SliceLimits, WindowSizes)> {
    let range = u64::from(limits.storage_buffer_range);
    let align = ctx.offset_alignments().1;
    // One window size per kind of element, for the largest element of that kind the plan
    // binds as storage.
    let window = |per: Per| {
        pass::Buffer::ALL
            .into_iter()
            .filter(|&b| b.element().1 == per && plan.buffer_use(b).storage())
            .map(|b| b.element().0)
            .max()
            .map(|bytes| WindowSize::new(bytes, range, align))
    };
    let windows = WindowSizes {
        vertices: window(Per::Vertex),
        indices: window(Per::Index),
        triangles: window(Per::Triangle),
    };
    let mut triangles = u64::from(u32::MAX);
    let mut vertices = u64::from(u32::MAX);
    if plan.has_compute_pass() {
        triangles = triangles
            .min(u64::from(limits.compute_work_group_count_x) * u64::from(FLAT_GROUP_SIZE));
    }
    if let Some(w) = windows.indices {
        triangles = triangles.min(w.per_slice() / 3);
    }
    if let Some(w) = windows.triangles {
        triangles = triangles.min(w.per_slice());
    }
    if let Some(w) = windows.vertices {
        vertices = vertices.min(w.per_slice());
    }
    if plan.reads_attributes() {
        vertices = vertices.min(u64::from(limits.draw_indexed_index_value) + 1);
    }
    if triangles == 0 || vertices < 3 {
        return Err(Error::DeviceLimit {
            setting: "device",
            message: format!(
                "this device ({}) cannot hold one triangle in a draw (storage buffer range {} \
                 bytes, {} compute groups, largest index {}): use another device (--device)",
                ctx.device_name(),
                limits.storage_buffer_range,
                limits.compute_work_group_count_x,
                limits.draw_indexed_index_value
            ),
        });
    }
    let slices = SliceLimits {
        triangles: triangles as u32,
        vertices: vertices.min(u64::from(u32::MAX)) as u32,
    };
    Ok((slices, windows))
}

/// The fixed needs of the pipelines and descriptor set against the device: every conformant
/// device meets them (they are within Vulkan's required minima), so a refusal here means a
/// device that is not.
fn check_interface(ctx: &Context, plan: &RenderPlan, limits: &DeviceLimits) -> Result<()> {
    let compute = plan.has_compute_pass();
    let bindings = bindings::present(plan);
    let count = |kinds: &[Kind]| {
        bindings
            .iter()
            .filter(|(b, _)| kinds.contains(&b.kind))
            .count() as u32
    };
    let uniform_buffers = count(&[Kind::Uniform, Kind::DynamicUniform]);
    let dynamic_uniform_buffers = count(&[Kind::DynamicUniform]);
    let storage_buffers = count(&[Kind::Storage]);
    let uniform_block = size_of::<GpuFrame>().max(size_of::<GpuDraw>()) as u32;
    let needs = [
        (
            "push constant bytes",
            size_of::<GpuPush>() as u32,
            limits.push_constants_size,
        ),
        ("bound descriptor sets", 1, limits.bound_descriptor_sets),
        (
            "uniform buffers per stage",
            uniform_buffers,
            limits.per_stage_uniform_buffers,
        ),
        (
            "storage buffers per stage",
            storage_buffers,
            limits.per_stage_storage_buffers,
        ),
        (
            // The fragment stage's color attachment counts too.
            "resources per stage",
            uniform_buffers + storage_buffers + 1,
            limits.per_stage_resources,
        ),
        (
            "uniform buffers per set",
            uniform_buffers,
            limits.set_uniform_buffers,
        ),
        (
            "dynamic uniform buffers per set",
            dynamic_uniform_buffers,
            limits.set_uniform_buffers_dynamic,
        ),
        (
            "storage buffers per set",
            storage_buffers,
            limits.set_storage_buffers,
        ),
        (
            "uniform block bytes",
            uniform_block,
            limits.uniform_buffer_range,
        ),
        ("vertex attributes", 2, limits.vertex_input_attributes),
        (
            "vertex stride bytes",
            VERTEX_BYTES as u32,
            limits.vertex_input_binding_stride,
        ),
        // Quadratic's varyings: 8 locations of 4 components.
        (
            "vertex output components",
            32,
            limits.vertex_output_components,
        ),
        (
            "fragment input components",
            32,
            limits.fragment_input_components,
        ),
        ("color attachments", 1, limits.color_attachments),
        (
            "compute group size",
            if compute { FLAT_GROUP_SIZE } else { 0 },
            limits
                .compute_work_group_size_x
                .min(limits.compute_work_group_invocations),
        ),
    ];
    for (what, needed, allowed) in needs {
        if needed > allowed {
            return Err(Error::DeviceLimit {
                setting: "device",
                message: format!(
                    "this device ({}) allows {allowed} {what}, and vkshade needs {needed}: use \
                     another device (--device)",
                    ctx.device_name()
                ),
            });
        }
    }
    Ok(())
}

/// The multisample counts this device offers for both render targets (float color, float
/// depth), ascending; always includes 1.
pub fn msaa_sample_counts(ctx: &Context) -> Vec<u32> {
    let mut offered = ctx.framebuffer_sample_counts();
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
