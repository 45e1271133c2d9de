//! The offscreen renderer: uploads one eye-space scene, builds a pipeline per asked-for shading
//! mode, and renders frames into a color target (float unless told otherwise) that it reads back.
//!
//! `with_plan` fits the plan to the device (renderer/fit.rs), then builds the parts in order,
//! each complete and owning its Vulkan objects: targets, scene buffers, descriptors, pipelines,
//! commands. A failure part-way drops what was already built, which destroys it
//! (tests/teardown.rs makes every step fail in turn).

mod bindings;
mod fit;
mod pipelines;
mod record;
mod targets;

use std::time::{Duration, Instant};

use ash::vk;

use self::bindings::{Descriptors, SceneBuffers};
use self::fit::Shape;
use self::pipelines::Pipelines;
use self::record::Commands;
use self::targets::Targets;
use super::context::Context;
use super::upload;
use crate::antialias;
use crate::error::{Error, Result, VkContext};
use crate::eye::EyeScene;
use crate::features::Features;
use crate::frame::{AnyFrame, Frame, Frame8, FrameTimings};
use crate::interface::Holds;
use crate::pass::{self, Pass};
use crate::plan::{ColorTarget, Program, RenderOptions, RenderPlan};
use crate::shading::ShadingMode;

pub use self::fit::msaa_sample_counts;

const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// A frame that takes longer than this is treated as a lost device rather than waited on forever.
const FENCE_TIMEOUT: Duration = Duration::from_secs(300);

pub struct Renderer<'c> {
    ctx: &'c Context,
    /// What this renderer was built to do.
    plan: RenderPlan,
    /// What the plan came to on this device.
    shape: Shape,
    clear_color: [f32; 4],
    /// The last frame's program read a buffer back (`Pass::Readback`): it can be read.
    read_back: Option<pass::Buffer>,
    // The Vulkan objects, in the order they are destroyed: fields drop in declaration order,
    // after `Drop::drop` has waited for the device. Each part only refers to the ones below it.
    commands: Commands<'c>,
    pipelines: Pipelines<'c>,
    descriptors: Descriptors<'c>,
    scene: SceneBuffers<'c>,
    targets: Targets<'c>,
}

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
        let shape = Shape::fit(ctx, scene, &plan)?;
        let t = std::time::Instant::now();
        let packed = upload::pack(scene, shape.slices)?;
        // The end of a mesh's way from its file: buffers as the GPU reads them, in host memory.
        log::debug!("packed in {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
        shape.fit_buffers(ctx, &plan, &packed)?;
        let targets = Targets::new(ctx, &shape)?;
        let buffers = SceneBuffers::upload(ctx, &plan, &shape.uniforms, &shape.windows, &packed)?;
        drop(packed);
        let descriptors = Descriptors::new(ctx, &plan, &shape.windows, &buffers)?;
        let pipelines = Pipelines::new(
            ctx,
            &plan,
            &shape,
            descriptors.pipeline_layout.raw(),
            targets.render_pass.raw(),
        )?;
        // The memory estimate counts pipelines from the plan (budget::render_need).
        debug_assert_eq!(pipelines.count(), plan.pipeline_count());
        let commands = Commands::new(ctx)?;
        let bg = scene.background.as_vec3();
        Ok(Renderer {
            ctx,
            plan,
            shape,
            // Alpha 0 marks background pixels: coverage is exact in the read-back frame.
            clear_color: [bg.x, bg.y, bg.z, 0.0],
            read_back: None,
            commands,
            pipelines,
            descriptors,
            scene: buffers,
            targets,
        })
    }

    /// Move the camera or lights: rewrite the camera-dependent uniforms for `scene`, which must
    /// have the same meshes, Features and image size as the scene the renderer was made for.
    /// Nothing is created or freed, so an animation of any length runs in constant memory.
    pub fn update(&mut self, scene: &EyeScene) -> Result<()> {
        // The pipelines are specialised for the scene's Features (light kinds and counts,
        // switches): those must stay as they are, like the meshes and the image size.
        let extent = self.shape.extent;
        let same = scene.draws.len() == self.scene.index_counts.len()
            && scene
                .draws
                .iter()
                .zip(&self.scene.index_counts)
                .all(|(d, &n)| d.mesh.indices.len() == n)
            && Features::of(scene, &self.plan.features.modes) == self.plan.features
            && scene.antialias.supersample.max(1) == self.plan.supersample()
            && scene.antialias.msaa == self.shape.samples.as_raw()
            && scene.antialias.filter == self.plan.antialias.filter
            && (
                scene.width * self.plan.supersample(),
                scene.height * self.plan.supersample(),
            ) == (extent.width, extent.height);
        if !same {
            return Err(Error::Usage(
                "update needs the same meshes, image size, anti-aliasing and Features (light \
                 kinds and counts, attenuation, specular, ...): make a new renderer"
                    .into(),
            ));
        }
        let u = upload::pack_uniforms(scene);
        let (lights, draws) = self.shape.uniforms.bytes(&u.lights, &u.draws);
        let frame = bytemuck::bytes_of(&u.frame).to_vec();
        for (holds, name, bytes) in [
            (Holds::Frame, "frame", frame),
            (Holds::Lights, "lights", lights),
            (Holds::Draws, "draws", draws),
        ] {
            // A plain copy into mapped memory the GPU is not using (the last frame's
            // fence was waited on in `render`).
            self.scene.buffer_mut(holds)?.mapped_mut(name)?[..bytes.len()].copy_from_slice(&bytes);
        }
        Ok(())
    }

    /// Live GPU memory allocations on this renderer's device (for tests that check an
    /// animation does not grow).
    pub fn allocation_count(&self) -> usize {
        self.ctx.allocation_count()
    }

    /// Testing aid: the slices the objects were cut into and the storage-buffer windows they
    /// are bound through (src/gpu/slices.rs); one slice per object and one window unless the
    /// scene passes a device limit.
    #[doc(hidden)]
    pub fn slicing(&self) -> (usize, usize) {
        (self.scene.slices.len(), self.scene.windows.len())
    }

    /// The color target frames are rendered into.
    pub fn color_target(&self) -> ColorTarget {
        self.shape.target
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
        let timings = self.draw(program)?;
        let start = Instant::now();
        let (extent, target) = (self.shape.extent, self.shape.target);
        let pixels = target.decode(self.readback_bytes()?);
        let frame = Frame {
            width: extent.width,
            height: extent.height,
            pixels,
            timings: FrameTimings {
                readback_ms: start.elapsed().as_secs_f64() * 1e3,
                ..timings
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

    /// Whether [`render_rgba8_into`](Self::render_rgba8_into) can serve this renderer: an 8-bit
    /// target without supersampling, so the target's bytes are the image.
    pub fn reads_rgba8(&self) -> bool {
        self.shape.target == ColorTarget::Unorm8 && self.plan.supersample() <= 1
    }

    /// As [`render_program`](Self::render_program), into `frame` as the 8-bit target holds it:
    /// one copy out of mapped memory, no float conversion, and no allocation once `frame` has
    /// held an image of this size. Refused unless [`reads_rgba8`](Self::reads_rgba8).
    pub fn render_rgba8_into(&mut self, program: Program, frame: &mut Frame8) -> Result<()> {
        if !self.reads_rgba8() {
            return Err(Error::Usage(format!(
                "8-bit readback needs the 8-bit target without supersampling; this renderer has \
                 the {} target and supersample {}",
                self.shape.target.name(),
                self.plan.supersample()
            )));
        }
        let timings = self.draw(program)?;
        let start = Instant::now();
        let bytes = self.readback_bytes()?;
        frame.rgba.clear();
        frame.rgba.extend_from_slice(bytes);
        frame.width = self.shape.extent.width;
        frame.height = self.shape.extent.height;
        frame.timings = FrameTimings {
            readback_ms: start.elapsed().as_secs_f64() * 1e3,
            ..timings
        };
        Ok(())
    }

    /// A frame for a file: the 8-bit target's bytes where `png8` (the file is an 8-bit PNG)
    /// and [`reads_rgba8`](Self::reads_rgba8), else the float readback.
    pub fn render_for_file(&mut self, program: Program, png8: bool) -> Result<AnyFrame> {
        if png8 && self.reads_rgba8() {
            let mut frame = Frame8::default();
            self.render_rgba8_into(program, &mut frame)?;
            return Ok(AnyFrame::Rgba8(frame));
        }
        self.render_program(program).map(AnyFrame::Float)
    }

    /// After a frame whose program reads per-triangle values back (`Pass::Readback`, the
    /// adaptive mode's bounds): for each object (in scene order), each triangle's vec4.
    pub fn triangle_values(&self) -> Result<Vec<Vec<[f32; 4]>>> {
        let buffer = pass::Buffer::TriangleValues;
        if self.read_back != Some(buffer) {
            return Err(Error::Usage(format!(
                "the {} are read after a frame rendered in a mode that reads them back ({})",
                buffer.name(),
                crate::shading::MODES
                    .iter()
                    .filter(|m| m.passes.contains(&Pass::Readback(buffer)))
                    .map(|m| m.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let bytes = self
            .scene
            .buffer(Holds::Storage(buffer))?
            .mapped(buffer.name())?;
        let values: &[[f32; 4]] = bytemuck::cast_slice(&bytes[..bytes.len() / 16 * 16]);
        let mut rows = values.iter().copied();
        Ok(self
            .scene
            .index_counts
            .iter()
            .map(|&n| rows.by_ref().take(n / 3).collect())
            .collect())
    }

    /// The target's texels in the readback buffer, tightly packed, after a frame.
    fn readback_bytes(&self) -> Result<&[u8]> {
        let (extent, target) = (self.shape.extent, self.shape.target);
        let used = (extent.width as u64 * extent.height as u64 * target.bytes_per_pixel()) as usize;
        Ok(&self.targets.readback.mapped("readback")?[..used])
    }

    /// Record and submit a frame with `program`, and wait for it: the draw's timings (the
    /// readback and downsampling ones are left 0 for the caller).
    fn draw(&mut self, program: Program) -> Result<FrameTimings> {
        self.record(program)?;
        self.read_back = None;
        let device = self.ctx.device.clone();
        let command_buffers = [self.commands.buffer];
        let fence = self.commands.fence.raw();
        let submit = [vk::SubmitInfo::default().command_buffers(&command_buffers)];
        let start = Instant::now();
        // SAFETY: the command buffer is fully recorded and not in use (we waited on the fence last time).
        unsafe { device.queue_submit(self.ctx.queue, &submit, fence) }.vk("vkQueueSubmit")?;
        // SAFETY: the fence is this renderer's, and the submit above signals it.
        let waited =
            unsafe { device.wait_for_fences(&[fence], true, FENCE_TIMEOUT.as_nanos() as u64) };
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
        self.read_back = self.plan.passes_of(program).iter().find_map(|p| match p {
            Pass::Readback(b) => Some(*b),
            _ => None,
        });
        // SAFETY: the fence was signalled and waited on: no submission uses it now.
        unsafe { device.reset_fences(&[fence]) }.vk("vkResetFences")?;
        Ok(FrameTimings {
            gpu_draw_ms: self.gpu_draw_ms()?,
            submit_to_fence_ms,
            readback_ms: 0.0,
            downsample_ms: 0.0,
        })
    }

    fn gpu_draw_ms(&self) -> Result<Option<f64>> {
        let Some(queries) = &self.commands.query_pool else {
            return Ok(None);
        };
        let mut ticks = [0u64; 2];
        // SAFETY: both queries were written by the command buffer that the fence just covered.
        unsafe {
            self.device().get_query_pool_results(
                queries.raw(),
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
        Ok(Some(elapsed as f64 * self.ctx.timestamp_period_ns() * 1e-6))
    }
}

impl Drop for Renderer<'_> {
    fn drop(&mut self) {
        // The GPU must be done with every object before the fields drop and destroy them. A
        // failure here means a lost device, whose objects may be destroyed anyway.
        // SAFETY: a live device.
        let _ = unsafe { self.ctx.device.device_wait_idle() };
    }
}
