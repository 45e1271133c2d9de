//! Recording a frame into the renderer's command buffer, pass by pass as the plan declares
//! them: the compute passes, then inside the render pass each depth pre-pass and draw of every
//! object with its push constants, and the copy into the readback buffer.

use ash::vk;

use super::bindings::push_stages;
use super::Renderer;
use crate::blocks::GpuPush;
use crate::error::{Error, Result, VkContext};
use crate::gpu::context::Context;
use crate::gpu::owned::Owned;
use crate::gpu::slices::Slice;
use crate::interface::{Holds, FLAT_GROUP_SIZE};
use crate::pass::{self, Fetch, Pass, Triangles};
use crate::plan::Program;

/// What a frame is recorded into, waited on and timed with. Fields drop in declaration order;
/// the command buffer goes with its pool.
pub(super) struct Commands<'c> {
    /// Two timestamps around the frame (None where the queue has no timestamps).
    pub query_pool: Option<Owned<'c, vk::QueryPool>>,
    pub fence: Owned<'c, vk::Fence>,
    pub buffer: vk::CommandBuffer,
    pool: Owned<'c, vk::CommandPool>,
}

impl<'c> Commands<'c> {
    pub fn new(ctx: &'c Context) -> Result<Self> {
        // No RESET_COMMAND_BUFFER flag: the whole pool is reset before each frame is recorded.
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(ctx.queue_family);
        // SAFETY: plain creation on the live device, from a valid queue family.
        let pool = ctx.create("vkCreateCommandPool", |d| unsafe {
            d.create_command_pool(&info, None)
        })?;
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool.raw())
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: `info` names the live pool made just above.
        let buffer = ctx.call("vkAllocateCommandBuffers", |d| unsafe {
            d.allocate_command_buffers(&info)
        })?[0];
        // SAFETY: plain creation on the live device.
        let fence = ctx.create("vkCreateFence", |d| unsafe {
            d.create_fence(&vk::FenceCreateInfo::default(), None)
        })?;
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(2);
        let query_pool = (ctx.timestamp_valid_bits > 0)
            .then(|| {
                // SAFETY: plain creation on the live device, whose queue has timestamps.
                ctx.create("vkCreateQueryPool", |d| unsafe {
                    d.create_query_pool(&info, None)
                })
            })
            .transpose()?;
        Ok(Commands {
            query_pool,
            fence,
            buffer,
            pool,
        })
    }
}

impl Renderer<'_> {
    /// Every slice of every object with the bound graphics pipeline.
    pub(super) fn draw_all(&self, cb: vk::CommandBuffer, indexed: bool) {
        let device = self.device();
        for i in 0..self.scene.slices.len() {
            let slice = self.bind_slice(cb, vk::PipelineBindPoint::GRAPHICS, i);
            // SAFETY: recording inside the render pass, with a compatible pipeline bound.
            unsafe {
                if indexed {
                    // The slice's indices count from its first vertex, which fits vkCmdDrawIndexed's
                    // signed offset (src/gpu/slices.rs).
                    device.cmd_draw_indexed(
                        cb,
                        slice.index_count,
                        1,
                        slice.first_index,
                        slice.vertex_offset as i32,
                        0,
                    );
                } else {
                    device.cmd_draw(cb, slice.index_count, 1, 0, 0);
                }
            }
        }
    }

    /// Bind slice `i`'s window (its descriptor set) with its object's draw block, and push
    /// where the slice sits in that window.
    fn bind_slice(&self, cb: vk::CommandBuffer, point: vk::PipelineBindPoint, i: usize) -> Slice {
        let slice = self.scene.slices[i];
        let window = self.scene.windows[self.scene.slice_windows[i]];
        // Window starts are at or below the slice's first elements (src/gpu/slices.rs), and
        // fit u32 like the slices.
        let push = GpuPush {
            first_index: slice.first_index - window.first_index as u32,
            vertex_offset: (slice.vertex_offset - window.first_vertex as u32) as i32,
            triangle_count: slice.triangle_count(),
            first_triangle: slice.first_triangle() - window.first_triangle as u32,
        };
        let layout = self.descriptors.pipeline_layout.raw();
        // SAFETY: recording outside or inside a render pass (both allowed), a compatible
        // pipeline bound; the layout's one push-constant range covers every stage in
        // `push_stages`.
        unsafe {
            self.device().cmd_bind_descriptor_sets(
                cb,
                point,
                layout,
                0,
                &[self.descriptors.sets[self.scene.slice_windows[i]]],
                &[self.shape.uniforms.draw_offset(slice.draw)],
            );
            self.device().cmd_push_constants(
                cb,
                layout,
                push_stages(&self.plan),
                0,
                bytemuck::bytes_of(&push),
            );
        }
        slice
    }

    /// A compute pass over every slice, one invocation per triangle, between barriers that
    /// order it after the last frame's reads of what it writes and before this frame's.
    pub(super) fn record_compute(&self, cb: vk::CommandBuffer, compute: vk::Pipeline) {
        let device = self.device();
        let barrier = |src_stage, src_access, dst_stage, dst_access| {
            let b = vk::MemoryBarrier::default()
                .src_access_mask(src_access)
                .dst_access_mask(dst_access);
            // SAFETY: recording into an idle command buffer, outside a render pass.
            unsafe {
                device.cmd_pipeline_barrier(
                    cb,
                    src_stage,
                    dst_stage,
                    vk::DependencyFlags::empty(),
                    &[b],
                    &[],
                    &[],
                )
            };
        };
        let readers = vk::PipelineStageFlags::VERTEX_INPUT | vk::PipelineStageFlags::VERTEX_SHADER;
        // The previous frame's reads (per-triangle values, index lists) finish before this
        // frame overwrites them.
        barrier(
            readers,
            vk::AccessFlags::empty(),
            vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::empty(),
        );
        // SAFETY: live handles owned by this renderer; the set layout includes compute.
        unsafe {
            device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, compute);
            for i in 0..self.scene.slices.len() {
                // A slice holds at most maxComputeWorkGroupCount[0] groups' triangles
                // (renderer/fit.rs), so one dispatch covers it.
                let slice = self.bind_slice(cb, vk::PipelineBindPoint::COMPUTE, i);
                let groups = slice.triangle_count().div_ceil(FLAT_GROUP_SIZE);
                device.cmd_dispatch(cb, groups, 1, 1);
            }
        }
        // Written before the vertex stages read them, as storage or as indices.
        barrier(
            vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::SHADER_WRITE,
            readers,
            vk::AccessFlags::SHADER_READ | vk::AccessFlags::INDEX_READ,
        );
    }

    /// Bind the index buffer that `triangles` are drawn from: the scene's, or a list that a
    /// compute pass wrote.
    fn bind_triangles(&self, cb: vk::CommandBuffer, triangles: Triangles) -> Result<()> {
        let holds = match triangles {
            Triangles::Scene => Holds::Storage(pass::Buffer::Indices),
            Triangles::List(list) => Holds::Storage(list),
        };
        let buffer = self.scene.buffer(holds)?.raw();
        // SAFETY: recording inside the render pass; the buffer was made with INDEX_BUFFER
        // usage where the plan draws from it (bindings.rs) and has the index buffer's layout.
        unsafe {
            self.device()
                .cmd_bind_index_buffer(cb, buffer, 0, vk::IndexType::UINT32)
        };
        Ok(())
    }

    /// The passes inside the render pass, in the mode's order: each depth pre-pass and draw
    /// over every slice of every object.
    fn record_draws(
        &self,
        cb: vk::CommandBuffer,
        passes: &[Pass],
        pipelines: &[Option<Owned<'_, vk::Pipeline>>],
    ) -> Result<()> {
        let device = self.device();
        if passes.iter().any(Pass::reads_attributes) {
            let vertices = self.scene.buffer(Holds::Storage(pass::Buffer::Vertices))?;
            // SAFETY: recording inside the render pass; the vertex buffer has VERTEX_BUFFER
            // usage whenever some pass reads attributes (bindings.rs).
            unsafe { device.cmd_bind_vertex_buffers(cb, 0, &[vertices.raw()], &[0]) };
        }
        for (pass, pipeline) in passes.iter().zip(pipelines) {
            let (pipeline, indexed) = match pass {
                Pass::DepthPrepass(triangles) => {
                    self.bind_triangles(cb, *triangles)?;
                    (self.pipelines.depth_prepass.as_ref(), true)
                }
                Pass::Draw(d) => {
                    let indexed = d.fetch != Fetch::Pulled;
                    if indexed {
                        self.bind_triangles(cb, d.triangles)?;
                    }
                    (pipeline.as_ref(), indexed)
                }
                Pass::Compute(_) | Pass::Readback(_) => continue,
            };
            let pipeline = pipeline
                .ok_or_else(|| Error::Internal(format!("no pipeline for {pass:?}")))?
                .raw();
            // SAFETY: recording inside the render pass; the pipeline is live, owned by this
            // renderer and made for this render pass and layout.
            unsafe { device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::GRAPHICS, pipeline) };
            self.draw_all(cb, indexed);
        }
        Ok(())
    }

    pub(super) fn record(&self, program: Program) -> Result<()> {
        let passes = self.plan.passes_of(program);
        let pipelines = self
            .pipelines
            .of(program)
            .ok_or_else(|| Error::Usage(format!("no pipeline was built for {}", program.name())))?;
        let reads_back = passes.iter().any(|p| matches!(p, Pass::Readback(_)));
        let device = self.device();
        let cb = self.commands.buffer;
        let targets = &self.targets;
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
            extent: self.shape.extent,
        };
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(targets.render_pass.raw())
            .framebuffer(targets.framebuffer.raw())
            .render_area(area)
            .clear_values(&clear);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: self.shape.extent.width as f32,
            height: self.shape.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let queries = self.commands.query_pool.as_ref().map(Owned::raw);
        let begin_info = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the pool is this renderer's; its one command buffer is not pending (`draw`
        // waited on the last frame's fence before returning).
        unsafe {
            device.reset_command_pool(self.commands.pool.raw(), vk::CommandPoolResetFlags::empty())
        }
        .vk("vkResetCommandPool")?;
        // SAFETY: the buffer was just reset with its pool, so it is in the initial state.
        unsafe { device.begin_command_buffer(cb, &begin_info) }.vk("vkBeginCommandBuffer")?;
        if let Some(queries) = queries {
            // SAFETY: recording, outside a render pass; the pool holds the two queries reset here.
            unsafe { device.cmd_reset_query_pool(cb, queries, 0, 2) };
            // SAFETY: recording; query 0 was reset just above.
            unsafe {
                device.cmd_write_timestamp(cb, vk::PipelineStageFlags::TOP_OF_PIPE, queries, 0)
            };
        }
        // Compute passes run before the render pass (the table's test holds every row to that
        // order).
        for (step, pipeline) in passes.iter().zip(pipelines) {
            if let (Pass::Compute(_), Some(pipeline)) = (step, pipeline) {
                self.record_compute(cb, pipeline.raw());
            }
        }
        // SAFETY: recording, outside a render pass; the render pass and framebuffer are this
        // renderer's targets, and `clear` has a value for each of their attachments.
        unsafe { device.cmd_begin_render_pass(cb, &begin, vk::SubpassContents::INLINE) };
        // SAFETY: recording; viewport and scissor are the pipelines' dynamic state.
        unsafe {
            device.cmd_set_viewport(cb, 0, &[viewport]);
        }
        // SAFETY: recording; the scissor is dynamic state of every pipeline too.
        unsafe { device.cmd_set_scissor(cb, 0, &[area]) };
        self.record_draws(cb, passes, pipelines)?;
        // SAFETY: recording inside the render pass begun above.
        unsafe { device.cmd_end_render_pass(cb) };
        if let Some(queries) = queries {
            // SAFETY: recording; query 1 was reset with query 0.
            unsafe {
                device.cmd_write_timestamp(cb, vk::PipelineStageFlags::BOTTOM_OF_PIPE, queries, 1)
            };
        }
        self.record_readback(cb, reads_back)?;
        // SAFETY: the buffer is recording, outside a render pass.
        unsafe { device.end_command_buffer(cb) }.vk("vkEndCommandBuffer")?;
        Ok(())
    }

    /// The color target into the readback buffer, made visible to the host with whatever a
    /// compute pass wrote for reading back (`reads_back`).
    fn record_readback(&self, cb: vk::CommandBuffer, reads_back: bool) -> Result<()> {
        let (device, targets) = (self.device(), &self.targets);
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
                width: self.shape.extent.width,
                height: self.shape.extent.height,
                depth: 1,
            },
        };
        // SAFETY: recording, outside a render pass; the render pass left the color target in
        // TRANSFER_SRC_OPTIMAL (targets.rs), and the readback buffer holds the whole image.
        unsafe {
            device.cmd_copy_image_to_buffer(
                cb,
                targets.color.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                targets.readback.raw(),
                &[region],
            )
        };
        let to_host = vk::BufferMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(targets.readback.raw())
            .offset(0)
            .size(vk::WHOLE_SIZE);
        // A buffer a compute pass wrote is read back too (`Renderer::triangle_values`).
        let compute_to_host = vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::SHADER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ);
        let (stages, memory) = if reads_back {
            (
                vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::COMPUTE_SHADER,
                &[compute_to_host][..],
            )
        } else {
            (vk::PipelineStageFlags::TRANSFER, &[][..])
        };
        // SAFETY: recording, outside a render pass; the barrier names the live readback buffer.
        unsafe {
            device.cmd_pipeline_barrier(
                cb,
                stages,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                memory,
                &[to_host],
                &[],
            )
        };
        Ok(())
    }
}
