//! The offscreen renderer: uploads one eye-space scene, builds a pipeline per asked-for shading
//! mode, and renders frames into a color target (float unless told otherwise) that it reads back.
//!
//! Every handle starts null and is filled in by `new`; `Drop` destroys the non-null ones, so a
//! failure half-way through construction cleans up what was made.

use std::time::{Duration, Instant};

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::interface::{binding, FLAT_GROUP_SIZE};
use super::memory::{self, Buffer, Image, ImageParams};
use super::pipeline::{
    create_compute_pipeline, create_pipeline, DepthUse, PipelineParams, VertexInput,
};
use super::upload::{self, DrawRange, GpuLight, GpuPush, Packed};
use crate::antialias;
use crate::error::{Error, Result, VkContext};
use crate::eye::EyeScene;
use crate::features::Features;
use crate::frame::{Frame, FrameTimings};
use crate::plan::{ColorTarget, Program, RenderOptions, RenderPlan};
use crate::shaders;
use crate::shading::{Fetch, Interpolation, ShadingMode};

const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// A frame that takes longer than this is treated as a lost device rather than waited on forever.
const FENCE_TIMEOUT: Duration = Duration::from_secs(300);

/// The Vulkan side of a program: its shaders and how its vertices arrive.
impl Program {
    fn stages(self, interpolation: Interpolation) -> (&'static [u8], &'static [u8]) {
        match self {
            Program::Shade(m) => shaders::stages(m, interpolation),
            Program::Floor => shaders::floor_stages(),
        }
    }

    fn vertex_input(self) -> VertexInput {
        match self {
            Program::Shade(m) => match m.spec().fetch {
                Fetch::Pulled => VertexInput::None,
                Fetch::Attributes => VertexInput::PositionNormal,
            },
            Program::Floor => VertexInput::Position,
        }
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

pub struct Renderer<'c> {
    ctx: &'c Context,
    /// The size rendered at: the scene's, times the supersampling factor.
    extent: vk::Extent2D,
    /// Samples per pixel of the attachments (multisampling).
    samples: vk::SampleCountFlags,
    clear_color: [f32; 4],
    render_pass: vk::RenderPass,
    framebuffer: vk::Framebuffer,
    /// The color target's format (what was asked for, if the device offers it).
    target: ColorTarget,
    /// The single-sample color target the frame is copied from (the resolve target when
    /// multisampling).
    color: Option<Image>,
    /// The multisampled color attachment (None without multisampling).
    color_ms: Option<Image>,
    depth: Option<Image>,
    readback: Option<Buffer>,
    /// Frame uniforms, lights, draws, vertices, indices (in that order).
    buffers: Vec<Buffer>,
    ranges: Vec<DrawRange>,
    set_layout: vk::DescriptorSetLayout,
    descriptor_pool: vk::DescriptorPool,
    descriptor_set: vk::DescriptorSet,
    pipeline_layout: vk::PipelineLayout,
    pipelines: Vec<(Program, vk::Pipeline)>,
    /// Flat mode's per-triangle lighting pass (null unless flat is asked for).
    flat_compute: vk::Pipeline,
    /// Depth-only pass before per-fragment shading (null unless used).
    depth_prepass: vk::Pipeline,
    /// Entries in the lights uniform array (specialization constant LIGHT_CAPACITY).
    light_capacity: u32,
    /// Bytes between consecutive Draw blocks: DRAW_SIZE rounded up to the offset alignment.
    draw_stride: u64,
    command_pool: vk::CommandPool,
    command_buffer: vk::CommandBuffer,
    fence: vk::Fence,
    query_pool: vk::QueryPool,
    /// What this renderer was built to do.
    plan: RenderPlan,
}

// Slots in `buffers`, which are also the descriptor binding numbers (src/gpu/interface.rs).
const FRAME_BUFFER: usize = binding::FRAME as usize;
const LIGHTS_BUFFER: usize = binding::LIGHTS as usize;
const DRAWS_BUFFER: usize = binding::DRAWS as usize;
const COLORS_BUFFER: usize = binding::TRIANGLE_COLORS as usize;
const VERTEX_BUFFER: usize = binding::VERTICES as usize;
const INDEX_BUFFER: usize = binding::INDICES as usize;
/// Bytes of one `Draw` block (glsl/scene.glsl).
const DRAW_SIZE: u64 = std::mem::size_of::<upload::GpuDraw>() as u64;
/// Most lights the generic pipeline's array holds (the device's uniform range may lower it).
const GENERIC_LIGHT_CAPACITY: u32 = 256;

impl<'c> Renderer<'c> {
    /// Upload `scene` and build pipelines for `modes` only.
    pub fn new(ctx: &'c Context, scene: &EyeScene, modes: &[ShadingMode]) -> Result<Self> {
        let programs: Vec<Program> = modes.iter().map(|&m| m.into()).collect();
        Self::with_programs(ctx, scene, &programs)
    }

    /// Upload `scene` and build a pipeline, specialised for the scene, for each of `programs`.
    pub fn with_programs(ctx: &'c Context, scene: &EyeScene, programs: &[Program]) -> Result<Self> {
        Self::with_options(ctx, scene, programs, &RenderOptions::default())
    }

    /// As `with_plan`, with the plan made from `programs` and `options`.
    pub fn with_options(
        ctx: &'c Context,
        scene: &EyeScene,
        programs: &[Program],
        options: &RenderOptions,
    ) -> Result<Self> {
        Self::with_plan(ctx, scene, RenderPlan::new(scene, programs, options))
    }

    /// Upload `scene` and build what `plan` says, complete: its targets, buffers, descriptors,
    /// pipelines and commands. Refuses first what the device cannot hold.
    pub fn with_plan(ctx: &'c Context, scene: &EyeScene, plan: RenderPlan) -> Result<Self> {
        let programs = &plan.programs;
        if programs.is_empty() {
            return Err(Error::Usage(
                "a renderer needs at least one shading mode".into(),
            ));
        }
        let max = ctx.max_image_side();
        if scene.width > max || scene.height > max {
            return Err(Error::DeviceLimit {
                setting: "image.width/height",
                message: format!(
                "image {}×{} is larger than this device allows ({max} per side): lower image.width/height",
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
                "image {}×{} with supersample = {k} renders a {width}×{height} target, larger than this device allows ({max} per side): lower image.supersample or image.width/height",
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
                "msaa = {} (image.msaa, --msaa): this device ({}) offers {} samples per pixel for float color and depth: use one of those",
                aa.msaa,
                ctx.device_name(),
                list.join(", ")
            ),
            });
        }
        let target = if plan
            .target
            .supported(ctx, vk::SampleCountFlags::from_raw(aa.msaa))
        {
            plan.target
        } else {
            ColorTarget::Float
        };
        // Color, depth, resolve and readback targets: refuse up front what the device's
        // largest memory heap cannot hold, rather than fail part-way through allocation.
        let pixels = width as u64 * height as u64;
        let samples = u64::from(aa.msaa);
        let texel = target.bytes_per_pixel();
        let resolve = if aa.msaa > 1 { texel } else { 0 };
        let needed = pixels * (samples * (texel + 4) + resolve + texel);
        let heap = ctx.largest_heap_bytes();
        if needed > heap {
            return Err(Error::DeviceLimit {
                setting: "image.width/height",
                message: format!(
                "image {}×{} needs {} MiB of render targets, more than this device's largest memory heap ({} MiB): lower image.width/height, image.msaa or image.supersample",
                scene.width,
                scene.height,
                needed >> 20,
                heap >> 20
            ),
            });
        }
        let bg = scene.background.as_vec3();
        let light_size = std::mem::size_of::<upload::GpuLight>() as u32;
        let limits = &ctx.properties.limits;
        let device_capacity = limits.max_uniform_buffer_range / light_size;
        let light_capacity = if plan.generic {
            GENERIC_LIGHT_CAPACITY.min(device_capacity)
        } else {
            (scene.lights.len() as u32).max(1)
        };
        if scene.lights.len() as u32 > light_capacity.min(device_capacity) {
            return Err(Error::DeviceLimit {
                setting: "lights",
                message: format!(
                "{} lights: this {} pipeline holds at most {} (the device's uniform buffer range is {} bytes)",
                scene.lights.len(),
                if plan.generic { "generic" } else { "specialised" },
                light_capacity.min(device_capacity),
                limits.max_uniform_buffer_range
            ),
            });
        }
        let align = limits.min_uniform_buffer_offset_alignment.max(1);
        let prepass = plan.depth_prepass;
        let mut r = Renderer {
            ctx,
            extent: vk::Extent2D { width, height },
            samples: vk::SampleCountFlags::from_raw(aa.msaa),
            target,
            // Alpha 0 marks background pixels: coverage is exact in the read-back frame.
            clear_color: [bg.x, bg.y, bg.z, 0.0],
            render_pass: vk::RenderPass::null(),
            framebuffer: vk::Framebuffer::null(),
            color: None,
            color_ms: None,
            depth: None,
            readback: None,
            buffers: Vec::new(),
            ranges: Vec::new(),
            set_layout: vk::DescriptorSetLayout::null(),
            descriptor_pool: vk::DescriptorPool::null(),
            descriptor_set: vk::DescriptorSet::null(),
            pipeline_layout: vk::PipelineLayout::null(),
            pipelines: Vec::new(),
            flat_compute: vk::Pipeline::null(),
            depth_prepass: vk::Pipeline::null(),
            light_capacity,
            draw_stride: DRAW_SIZE.div_ceil(align) * align,
            command_pool: vk::CommandPool::null(),
            command_buffer: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            query_pool: vk::QueryPool::null(),
            plan,
        };
        r.create_targets()?;
        r.upload(&upload::pack(scene))?;
        r.create_descriptors()?;
        let constants = r.plan.features.constants(r.plan.generic, r.light_capacity);
        if prepass {
            r.depth_prepass = create_pipeline(
                &ctx.device,
                &PipelineParams {
                    vertex_spirv: shaders::floor_stages().0,
                    fragment_spirv: None,
                    depth: DepthUse::TestAndWrite,
                    vertex_input: VertexInput::Position,
                    layout: r.pipeline_layout,
                    render_pass: r.render_pass,
                    samples: r.samples,
                    constants: &constants,
                },
            )?;
        }
        for program in r.plan.programs.clone() {
            let (vertex_spirv, fragment_spirv) = program.stages(r.plan.features.interpolation);
            let depth = if prepass && program.shades_per_fragment() {
                DepthUse::AfterPrepass
            } else {
                DepthUse::TestAndWrite
            };
            let pipeline = create_pipeline(
                &ctx.device,
                &PipelineParams {
                    vertex_spirv,
                    fragment_spirv: Some(fragment_spirv),
                    depth,
                    vertex_input: program.vertex_input(),
                    layout: r.pipeline_layout,
                    render_pass: r.render_pass,
                    samples: r.samples,
                    constants: &constants,
                },
            )?;
            r.pipelines.push((program, pipeline));
        }
        if r.plan.has_compute_pass() {
            r.flat_compute = create_compute_pipeline(
                &ctx.device,
                shaders::flat_compute(),
                r.pipeline_layout,
                &constants,
            )?;
        }
        r.create_commands()?;
        Ok(r)
    }

    /// The lights padded to the declared capacity, and the draws at the dynamic-offset stride.
    fn uniform_bytes(&self, lights: &[GpuLight], draws: &[upload::GpuDraw]) -> (Vec<u8>, Vec<u8>) {
        // The lights block is declared with `light_capacity` entries: fill the unused ones with
        // zeros so the whole declared block is backed.
        let mut padded = lights.to_vec();
        padded.resize(self.light_capacity as usize, bytemuck::Zeroable::zeroed());
        // One Draw per dynamic offset, each at the device's uniform offset alignment.
        let stride = self.draw_stride as usize;
        let mut blocks = vec![0u8; stride * draws.len().max(1)];
        for (i, d) in draws.iter().enumerate() {
            blocks[i * stride..i * stride + DRAW_SIZE as usize]
                .copy_from_slice(bytemuck::bytes_of(d));
        }
        (bytemuck::cast_slice(&padded).to_vec(), blocks)
    }

    /// Move the camera or lights: rewrite the camera-dependent uniforms for `scene`, which must
    /// have the same meshes, Features and image size as the scene the renderer was made for.
    /// Nothing is created or freed, so an animation of any length runs in constant memory.
    pub fn update(&mut self, scene: &EyeScene) -> Result<()> {
        // The pipelines are specialised for the scene's Features (light kinds and counts,
        // switches): those must stay as they are, like the meshes and the image size.
        let same = scene.draws.len() == self.ranges.len()
            && scene
                .draws
                .iter()
                .zip(&self.ranges)
                .all(|(d, r)| d.mesh.indices.len() as u32 == r.index_count)
            && Features::of(scene, &self.plan.features.modes) == self.plan.features
            && scene.antialias.supersample.max(1) == self.plan.supersample()
            && scene.antialias.msaa == self.samples.as_raw()
            && scene.antialias.filter == self.plan.antialias.filter
            && (
                scene.width * self.plan.supersample(),
                scene.height * self.plan.supersample(),
            ) == (self.extent.width, self.extent.height);
        if !same {
            return Err(Error::Usage(
                "update needs the same meshes, image size, anti-aliasing and Features (light \
                 kinds and counts, attenuation, specular, ...): make a new renderer"
                    .into(),
            ));
        }
        let u = upload::pack_uniforms(scene);
        let (lights, draws) = self.uniform_bytes(&u.lights, &u.draws);
        let frame = bytemuck::bytes_of(&u.frame).to_vec();
        for (slot, bytes) in [
            (FRAME_BUFFER, frame),
            (LIGHTS_BUFFER, lights),
            (DRAWS_BUFFER, draws),
        ] {
            let mapped = self.buffers[slot]
                .allocation
                .mapped_slice_mut()
                .ok_or_else(|| Error::Internal("uniform buffer is not host-visible".into()))?;
            // A plain copy into mapped memory the GPU is not using (the last frame's
            // fence was waited on in `render`).
            mapped[..bytes.len()].copy_from_slice(&bytes);
        }
        Ok(())
    }

    /// Live GPU memory allocations on this renderer's device (for tests that check an
    /// animation does not grow).
    pub fn allocation_count(&self) -> usize {
        self.ctx.allocation_count()
    }

    /// The color target frames are rendered into.
    pub fn color_target(&self) -> ColorTarget {
        self.target
    }

    /// What the scene needs, which the pipelines were specialised for.
    pub fn features(&self) -> &Features {
        &self.plan.features
    }

    fn device(&self) -> &ash::Device {
        &self.ctx.device
    }

    fn create_targets(&mut self) -> Result<()> {
        let multisampled = self.samples != vk::SampleCountFlags::TYPE_1;
        let attachment = |format: vk::Format, samples: vk::SampleCountFlags| {
            vk::AttachmentDescription::default()
                .format(format)
                .samples(samples)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(vk::ImageLayout::UNDEFINED)
        };
        // The single-sample target the frame is copied from.
        let readable = |a: vk::AttachmentDescription| {
            a.store_op(vk::AttachmentStoreOp::STORE)
                .final_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
        };
        let format = self.target.format();
        let color = attachment(format, self.samples);
        let depth = attachment(DEPTH_FORMAT, self.samples)
            .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
        // Attachments 0 color, 1 depth, and with multisampling 2, the single-sample target the
        // subpass resolves the multisampled color into (its samples averaged).
        let attachments: Vec<vk::AttachmentDescription> = if multisampled {
            vec![
                color.final_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
                depth,
                readable(
                    attachment(format, vk::SampleCountFlags::TYPE_1)
                        .load_op(vk::AttachmentLoadOp::DONT_CARE),
                ),
            ]
        } else {
            vec![readable(color), depth]
        };
        let color_ref = [vk::AttachmentReference {
            attachment: 0,
            layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        }];
        let resolve_ref = [vk::AttachmentReference {
            attachment: 2,
            layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        }];
        let depth_ref = vk::AttachmentReference {
            attachment: 1,
            layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        };
        let mut subpass = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_ref)
            .depth_stencil_attachment(&depth_ref);
        if multisampled {
            subpass = subpass.resolve_attachments(&resolve_ref);
        }
        let subpasses = [subpass];
        let fragment_tests = vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
            | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
        let attachment_writes = vk::AccessFlags::COLOR_ATTACHMENT_WRITE
            | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
        let dependencies = [
            // The previous frame's attachment writes and copy-out finish before this frame clears.
            vk::SubpassDependency {
                src_subpass: vk::SUBPASS_EXTERNAL,
                dst_subpass: 0,
                src_stage_mask: vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
                    | fragment_tests
                    | vk::PipelineStageFlags::TRANSFER,
                dst_stage_mask: vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT | fragment_tests,
                src_access_mask: attachment_writes,
                dst_access_mask: attachment_writes | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ,
                dependency_flags: vk::DependencyFlags::empty(),
            },
            // Color writes finish before the copy to the readback buffer reads the image.
            vk::SubpassDependency {
                src_subpass: 0,
                dst_subpass: vk::SUBPASS_EXTERNAL,
                src_stage_mask: vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
                dst_stage_mask: vk::PipelineStageFlags::TRANSFER,
                src_access_mask: vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
                dst_access_mask: vk::AccessFlags::TRANSFER_READ,
                dependency_flags: vk::DependencyFlags::empty(),
            },
        ];
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(&subpasses)
            .dependencies(&dependencies);
        // SAFETY: a live device; destroyed in Drop.
        self.render_pass =
            unsafe { self.device().create_render_pass(&info, None) }.vk("vkCreateRenderPass")?;

        let device = self.ctx.device.clone();
        let single = vk::SampleCountFlags::TYPE_1;
        let color = memory::create_image(
            &device,
            &mut self.ctx.allocator(),
            &ImageParams {
                name: "color target",
                extent: self.extent,
                format,
                samples: single,
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                aspect: vk::ImageAspectFlags::COLOR,
            },
        )?;
        let color_view = color.view;
        self.color = Some(color);
        if multisampled {
            let color_ms = memory::create_image(
                &device,
                &mut self.ctx.allocator(),
                &ImageParams {
                    name: "multisampled color target",
                    extent: self.extent,
                    format,
                    samples: self.samples,
                    usage: vk::ImageUsageFlags::COLOR_ATTACHMENT,
                    aspect: vk::ImageAspectFlags::COLOR,
                },
            )?;
            self.color_ms = Some(color_ms);
        }
        let depth = memory::create_image(
            &device,
            &mut self.ctx.allocator(),
            &ImageParams {
                name: "depth target",
                extent: self.extent,
                format: DEPTH_FORMAT,
                samples: self.samples,
                usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                aspect: vk::ImageAspectFlags::DEPTH,
            },
        )?;
        let depth_view = depth.view;
        self.depth = Some(depth);
        // In attachment order: color (multisampled where used), depth, resolve target.
        let views = match &self.color_ms {
            Some(ms) => vec![ms.view, depth_view, color_view],
            None => vec![color_view, depth_view],
        };
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(self.render_pass)
            .attachments(&views)
            .width(self.extent.width)
            .height(self.extent.height)
            .layers(1);
        // SAFETY: the views and render pass are live and compatible.
        self.framebuffer =
            unsafe { device.create_framebuffer(&info, None) }.vk("vkCreateFramebuffer")?;
        let size =
            self.extent.width as u64 * self.extent.height as u64 * self.target.bytes_per_pixel();
        self.readback = Some(memory::create_buffer(
            &device,
            &mut self.ctx.allocator(),
            "readback",
            size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?);
        Ok(())
    }

    fn upload(&mut self, packed: &Packed) -> Result<()> {
        let device = self.ctx.device.clone();
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        // Each mesh buffer gets only the usages some pipeline reads it through.
        let mut vertex_usage = vk::BufferUsageFlags::empty();
        let mut index_usage = vk::BufferUsageFlags::empty();
        if self.plan.pulls_vertices() {
            vertex_usage |= storage;
            index_usage |= storage;
        }
        if self.plan.reads_attributes() {
            vertex_usage |= vk::BufferUsageFlags::VERTEX_BUFFER;
            index_usage |= vk::BufferUsageFlags::INDEX_BUFFER;
        }
        let uniform = vk::BufferUsageFlags::UNIFORM_BUFFER;
        let (lights, draws) = self.uniform_bytes(&packed.lights, &packed.draws);
        let items: [(&str, &[u8], vk::BufferUsageFlags); 5] = [
            ("frame", bytemuck::bytes_of(&packed.frame), uniform),
            ("lights", &lights, uniform),
            ("draws", &draws, uniform),
            (
                "vertices",
                bytemuck::cast_slice(&packed.vertices),
                vertex_usage,
            ),
            (
                "indices",
                bytemuck::cast_slice(&packed.indices),
                index_usage,
            ),
        ];
        for (name, bytes, usage) in items {
            let buffer =
                memory::upload_buffer(&device, &mut self.ctx.allocator(), name, bytes, usage)?;
            self.buffers.push(buffer);
        }
        if self.plan.has_compute_pass() {
            // One color per triangle, written by flat.comp, read by flat.vert.
            let colors = memory::create_buffer(
                &device,
                &mut self.ctx.allocator(),
                "triangle colors",
                (packed.indices.len() / 3 * 16) as u64,
                storage,
                MemoryLocation::GpuOnly,
            )?;
            self.buffers.push(colors);
        }
        self.ranges = packed.ranges.clone();
        Ok(())
    }

    fn create_descriptors(&mut self) -> Result<()> {
        let device = self.ctx.device.clone();
        let compute = if self.plan.has_compute_pass() {
            vk::ShaderStageFlags::COMPUTE
        } else {
            vk::ShaderStageFlags::empty()
        };
        let shaded = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | compute;
        let pulled = vk::ShaderStageFlags::VERTEX | compute;
        let layout_binding = |b: u32, ty: vk::DescriptorType, stages: vk::ShaderStageFlags| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b)
                .descriptor_type(ty)
                .descriptor_count(1)
                .stage_flags(stages)
        };
        let ssbo = vk::DescriptorType::STORAGE_BUFFER;
        let ubo = vk::DescriptorType::UNIFORM_BUFFER;
        let dynamic = vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC;
        let types = [ubo, ubo, dynamic, ssbo, ssbo, ssbo];
        let all_bindings = [
            layout_binding(binding::FRAME, ubo, shaded),
            layout_binding(binding::LIGHTS, ubo, shaded),
            layout_binding(binding::DRAWS, dynamic, shaded),
            layout_binding(binding::VERTICES, ssbo, pulled),
            layout_binding(binding::INDICES, ssbo, pulled),
            layout_binding(binding::TRIANGLE_COLORS, ssbo, pulled),
        ];
        // Bindings 3 and 4 (vertices, indices) exist only for the modes that pull vertices,
        // binding 5 (triangle colors) only for flat mode.
        let used = match (self.plan.pulls_vertices(), self.plan.has_compute_pass()) {
            (_, true) => 6,
            (true, false) => 5,
            (false, false) => 3,
        };
        let bindings = &all_bindings[..used];
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(bindings);
        // SAFETY: plain object creation on a live device; all destroyed in Drop.
        self.set_layout = unsafe { device.create_descriptor_set_layout(&info, None) }
            .vk("vkCreateDescriptorSetLayout")?;
        let mut sizes = vec![
            vk::DescriptorPoolSize {
                ty: ubo,
                descriptor_count: 2,
            },
            vk::DescriptorPoolSize {
                ty: dynamic,
                descriptor_count: 1,
            },
        ];
        if used > 3 {
            sizes.push(vk::DescriptorPoolSize {
                ty: ssbo,
                descriptor_count: used as u32 - 3,
            });
        }
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        self.descriptor_pool =
            unsafe { device.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?;
        let layouts = [self.set_layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.descriptor_pool)
            .set_layouts(&layouts);
        self.descriptor_set =
            unsafe { device.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?[0];
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = self.buffers[..used]
            .iter()
            .enumerate()
            .map(|(i, b)| {
                [vk::DescriptorBufferInfo {
                    buffer: b.buffer,
                    offset: 0,
                    // The dynamic draw block shows one Draw at a time, at its per-draw offset.
                    range: if i == DRAWS_BUFFER {
                        DRAW_SIZE
                    } else {
                        vk::WHOLE_SIZE
                    },
                }]
            })
            .collect();
        let writes: Vec<_> = infos
            .iter()
            .enumerate()
            .map(|(i, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(self.descriptor_set)
                    .dst_binding(i as u32)
                    .descriptor_type(types[i])
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: the set and buffers are live; buffer order matches the binding numbers.
        unsafe { device.update_descriptor_sets(&writes, &[]) };
        let push = [vk::PushConstantRange {
            stage_flags: self.push_stages(),
            offset: 0,
            size: std::mem::size_of::<GpuPush>() as u32,
        }];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&layouts)
            .push_constant_ranges(&push);
        self.pipeline_layout =
            unsafe { device.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")?;
        Ok(())
    }

    fn create_commands(&mut self) -> Result<()> {
        let device = self.ctx.device.clone();
        // No RESET_COMMAND_BUFFER flag: the whole pool is reset before each frame is recorded.
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(self.ctx.queue_family);
        // SAFETY: plain object creation on a live device; all destroyed in Drop.
        self.command_pool =
            unsafe { device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        self.command_buffer =
            unsafe { device.allocate_command_buffers(&info) }.vk("vkAllocateCommandBuffers")?[0];
        self.fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }
            .vk("vkCreateFence")?;
        if self.ctx.timestamp_valid_bits > 0 {
            let info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::TIMESTAMP)
                .query_count(2);
            self.query_pool =
                unsafe { device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        }
        Ok(())
    }

    /// Render the scene in `mode` (one of the modes given to `new`) and read the image back.
    pub fn render(&mut self, mode: ShadingMode) -> Result<Frame> {
        self.render_program(mode.into())
    }

    /// Render with `program` (one given at creation) and read the image back.
    pub fn render_program(&mut self, program: Program) -> Result<Frame> {
        let pipeline = self
            .pipelines
            .iter()
            .find(|(p, _)| *p == program)
            .map(|(_, p)| *p)
            .ok_or_else(|| Error::Usage(format!("no pipeline was built for {}", program.name())))?;
        self.record(pipeline, program)?;
        let device = self.ctx.device.clone();
        let command_buffers = [self.command_buffer];
        let submit = [vk::SubmitInfo::default().command_buffers(&command_buffers)];
        let start = Instant::now();
        // SAFETY: the command buffer is fully recorded and not in use (we waited on the fence last time).
        unsafe { device.queue_submit(self.ctx.queue, &submit, self.fence) }.vk("vkQueueSubmit")?;
        let waited =
            unsafe { device.wait_for_fences(&[self.fence], true, FENCE_TIMEOUT.as_nanos() as u64) };
        match waited {
            Ok(()) => {}
            Err(vk::Result::TIMEOUT) => {
                return Err(Error::DeviceLost {
                    seconds: FENCE_TIMEOUT.as_secs(),
                })
            }
            Err(e) => {
                return Err(Error::Vulkan {
                    call: "vkWaitForFences",
                    result: e,
                })
            }
        }
        let submit_to_fence_ms = start.elapsed().as_secs_f64() * 1e3;
        unsafe { device.reset_fences(&[self.fence]) }.vk("vkResetFences")?;
        let gpu_draw_ms = self.gpu_draw_ms()?;

        let start = Instant::now();
        let bytes = self
            .readback
            .as_ref()
            .and_then(|b| b.allocation.mapped_slice())
            .ok_or_else(|| Error::Internal("readback buffer is not host-visible".into()))?;
        let used = (self.extent.width as u64
            * self.extent.height as u64
            * self.target.bytes_per_pixel()) as usize;
        let pixels = self.target.decode(&bytes[..used]);
        let readback_ms = start.elapsed().as_secs_f64() * 1e3;
        let frame = Frame {
            width: self.extent.width,
            height: self.extent.height,
            pixels,
            timings: FrameTimings {
                gpu_draw_ms,
                submit_to_fence_ms,
                readback_ms,
                downsample_ms: 0.0,
            },
        };
        if self.plan.supersample() <= 1 {
            return Ok(frame);
        }
        let start = Instant::now();
        let mut small =
            antialias::downsample(&frame, self.plan.supersample(), self.plan.antialias.filter);
        small.timings.downsample_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(small)
    }

    fn gpu_draw_ms(&self) -> Result<Option<f64>> {
        if self.query_pool == vk::QueryPool::null() {
            return Ok(None);
        }
        let mut ticks = [0u64; 2];
        // SAFETY: both queries were written by the command buffer that the fence just covered.
        unsafe {
            self.device().get_query_pool_results(
                self.query_pool,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        let bits = self.ctx.timestamp_valid_bits;
        let mask = if bits >= 64 {
            u64::MAX
        } else {
            (1u64 << bits) - 1
        };
        let elapsed = ticks[1].wrapping_sub(ticks[0]) & mask;
        Ok(Some(
            elapsed as f64 * self.ctx.properties.limits.timestamp_period as f64 * 1e-6,
        ))
    }

    /// Every draw of the scene with the bound graphics pipeline.
    fn draw_all(&self, cb: vk::CommandBuffer, indexed: bool) {
        let device = self.device();
        for (i, range) in self.ranges.iter().enumerate() {
            // SAFETY: recording inside the render pass, with a compatible pipeline bound.
            unsafe {
                // The draw's block: the same set, its own dynamic offset.
                device.cmd_bind_descriptor_sets(
                    cb,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.pipeline_layout,
                    0,
                    &[self.descriptor_set],
                    &[(i as u64 * self.draw_stride) as u32],
                );
                self.push(cb, range);
                if indexed {
                    device.cmd_draw_indexed(
                        cb,
                        range.index_count,
                        1,
                        range.first_index,
                        range.vertex_offset,
                        0,
                    );
                } else {
                    device.cmd_draw(cb, range.index_count, 1, 0, 0);
                }
            }
        }
    }

    fn push(&self, cb: vk::CommandBuffer, range: &DrawRange) {
        let push = GpuPush {
            first_index: range.first_index,
            vertex_offset: range.vertex_offset,
            triangle_count: range.index_count / 3,
        };
        // SAFETY: the layout's one push-constant range covers every stage in `push_stages`.
        unsafe {
            self.device().cmd_push_constants(
                cb,
                self.pipeline_layout,
                self.push_stages(),
                0,
                bytemuck::bytes_of(&push),
            )
        };
    }

    fn push_stages(&self) -> vk::ShaderStageFlags {
        let mut stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        if self.plan.has_compute_pass() {
            stages |= vk::ShaderStageFlags::COMPUTE;
        }
        stages
    }

    /// Flat mode's first step: light every triangle once into the triangle-color buffer.
    fn record_flat_colors(&self, cb: vk::CommandBuffer) {
        let device = self.device();
        let colors = self.buffers[COLORS_BUFFER].buffer;
        let barrier = |src_stage, src_access, dst_stage, dst_access| {
            let b = vk::BufferMemoryBarrier::default()
                .src_access_mask(src_access)
                .dst_access_mask(dst_access)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .buffer(colors)
                .offset(0)
                .size(vk::WHOLE_SIZE);
            // SAFETY: recording into an idle command buffer, outside a render pass.
            unsafe {
                device.cmd_pipeline_barrier(
                    cb,
                    src_stage,
                    dst_stage,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[b],
                    &[],
                )
            };
        };
        // The previous frame's vertex shader reads finish before this frame overwrites.
        barrier(
            vk::PipelineStageFlags::VERTEX_SHADER,
            vk::AccessFlags::empty(),
            vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::empty(),
        );
        // SAFETY: live handles owned by this renderer; the set layout includes compute.
        unsafe {
            device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, self.flat_compute);
            for (i, range) in self.ranges.iter().enumerate() {
                device.cmd_bind_descriptor_sets(
                    cb,
                    vk::PipelineBindPoint::COMPUTE,
                    self.pipeline_layout,
                    0,
                    &[self.descriptor_set],
                    &[(i as u64 * self.draw_stride) as u32],
                );
                self.push(cb, range);
                device.cmd_dispatch(cb, (range.index_count / 3).div_ceil(FLAT_GROUP_SIZE), 1, 1);
            }
        }
        // The colors are written before the vertex shader reads them.
        barrier(
            vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::SHADER_WRITE,
            vk::PipelineStageFlags::VERTEX_SHADER,
            vk::AccessFlags::SHADER_READ,
        );
    }

    fn record(&self, pipeline: vk::Pipeline, program: Program) -> Result<()> {
        let device = self.device();
        let cb = self.command_buffer;
        let (Some(color), Some(readback)) = (&self.color, &self.readback) else {
            return Err(Error::Internal("render targets were not created".into()));
        };
        let clear = [
            vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: self.clear_color,
                },
            },
            vk::ClearValue {
                // Reversed Z: 0 is the far plane.
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 0.0,
                    stencil: 0,
                },
            },
        ];
        let area = vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent: self.extent,
        };
        let pass = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass)
            .framebuffer(self.framebuffer)
            .render_area(area)
            .clear_values(&clear);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: self.extent.width as f32,
            height: self.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let timed = self.query_pool != vk::QueryPool::null();
        // SAFETY: all handles are live and owned by this renderer; the command buffer is idle.
        unsafe {
            device
                .reset_command_pool(self.command_pool, vk::CommandPoolResetFlags::empty())
                .vk("vkResetCommandPool")?;
            device
                .begin_command_buffer(
                    cb,
                    &vk::CommandBufferBeginInfo::default()
                        .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .vk("vkBeginCommandBuffer")?;
            if timed {
                device.cmd_reset_query_pool(cb, self.query_pool, 0, 2);
                device.cmd_write_timestamp(
                    cb,
                    vk::PipelineStageFlags::TOP_OF_PIPE,
                    self.query_pool,
                    0,
                );
            }
            if program.has_compute_pass() {
                self.record_flat_colors(cb);
            }
            device.cmd_begin_render_pass(cb, &pass, vk::SubpassContents::INLINE);
            device.cmd_set_viewport(cb, 0, &[viewport]);
            device.cmd_set_scissor(cb, 0, &[area]);
            let indexed = program.vertex_input() != VertexInput::None;
            let prepass =
                program.shades_per_fragment() && self.depth_prepass != vk::Pipeline::null();
            if indexed || prepass {
                device.cmd_bind_vertex_buffers(cb, 0, &[self.buffers[VERTEX_BUFFER].buffer], &[0]);
                device.cmd_bind_index_buffer(
                    cb,
                    self.buffers[INDEX_BUFFER].buffer,
                    0,
                    vk::IndexType::UINT32,
                );
            }
            if prepass {
                device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, self.depth_prepass);
                self.draw_all(cb, true);
            }
            device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, pipeline);
            self.draw_all(cb, indexed);
            device.cmd_end_render_pass(cb);
            if timed {
                device.cmd_write_timestamp(
                    cb,
                    vk::PipelineStageFlags::BOTTOM_OF_PIPE,
                    self.query_pool,
                    1,
                );
            }
            let region = vk::BufferImageCopy {
                buffer_offset: 0,
                buffer_row_length: 0, // tightly packed rows
                buffer_image_height: 0,
                image_subresource: vk::ImageSubresourceLayers {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    mip_level: 0,
                    base_array_layer: 0,
                    layer_count: 1,
                },
                image_offset: vk::Offset3D::default(),
                image_extent: vk::Extent3D {
                    width: self.extent.width,
                    height: self.extent.height,
                    depth: 1,
                },
            };
            device.cmd_copy_image_to_buffer(
                cb,
                color.image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                readback.buffer,
                &[region],
            );
            let to_host = vk::BufferMemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .dst_access_mask(vk::AccessFlags::HOST_READ)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .buffer(readback.buffer)
                .offset(0)
                .size(vk::WHOLE_SIZE);
            device.cmd_pipeline_barrier(
                cb,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                &[],
                &[to_host],
                &[],
            );
            device.end_command_buffer(cb).vk("vkEndCommandBuffer")?;
        }
        Ok(())
    }
}

impl Drop for Renderer<'_> {
    fn drop(&mut self) {
        let device = self.ctx.device.clone();
        // SAFETY: wait until the GPU is done with everything, then destroy what was created
        // (null handles are skipped by Vulkan's destroy functions).
        unsafe {
            let _ = device.device_wait_idle();
            device.destroy_query_pool(self.query_pool, None);
            device.destroy_fence(self.fence, None);
            device.destroy_command_pool(self.command_pool, None);
            for (_, p) in self.pipelines.drain(..) {
                device.destroy_pipeline(p, None);
            }
            device.destroy_pipeline(self.flat_compute, None);
            device.destroy_pipeline(self.depth_prepass, None);
            device.destroy_pipeline_layout(self.pipeline_layout, None);
            device.destroy_descriptor_pool(self.descriptor_pool, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
            device.destroy_framebuffer(self.framebuffer, None);
            device.destroy_render_pass(self.render_pass, None);
        }
        let mut allocator = self.ctx.allocator();
        for b in self.buffers.drain(..).chain(self.readback.take()) {
            memory::destroy_buffer(&device, &mut allocator, b);
        }
        let images = [self.color.take(), self.color_ms.take(), self.depth.take()];
        for i in images.into_iter().flatten() {
            memory::destroy_image(&device, &mut allocator, i);
        }
    }
}
