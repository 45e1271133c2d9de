//! The offscreen renderer: uploads one eye-space scene, builds a pipeline per asked-for shading
//! mode, and renders frames into a color target (float unless told otherwise) that it reads back.
//!
//! Every handle starts null and is filled in by `with_plan` (its steps in renderer/setup.rs; a
//! frame's commands in renderer/record.rs); `Drop` destroys the non-null ones, so a failure
//! half-way through construction cleans up what was made (tests/teardown.rs).

mod record;
mod setup;

use std::time::{Duration, Instant};

use ash::vk;

use super::context::Context;
use super::interface::binding;
use super::memory::{self, Buffer, Image};
use super::pipeline::{
    create_compute_pipeline, create_pipeline, DepthUse, PipelineParams, VertexInput,
};
use super::upload::{self, DrawRange, GpuLight};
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
