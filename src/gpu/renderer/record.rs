//! Recording a frame: flat's compute pass, the optional depth pre-pass, the draw of every
//! object with its push constants, and the copy into the readback buffer.

use ash::vk;

use super::{Renderer, COLORS_BUFFER, INDEX_BUFFER, VERTEX_BUFFER};
use crate::error::{Error, Result, VkContext};
use crate::gpu::interface::FLAT_GROUP_SIZE;
use crate::gpu::pipeline::VertexInput;
use crate::gpu::upload::{DrawRange, GpuPush};
use crate::plan::Program;

impl Renderer<'_> {
    /// Every draw of the scene with the bound graphics pipeline.
    pub(super) fn draw_all(&self, cb: vk::CommandBuffer, indexed: bool) {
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

    pub(super) fn push(&self, cb: vk::CommandBuffer, range: &DrawRange) {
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

    pub(super) fn push_stages(&self) -> vk::ShaderStageFlags {
        let mut stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        if self.plan.has_compute_pass() {
            stages |= vk::ShaderStageFlags::COMPUTE;
        }
        stages
    }

    /// Flat mode's first step: light every triangle once into the triangle-color buffer.
    pub(super) fn record_flat_colors(&self, cb: vk::CommandBuffer) {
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

    pub(super) fn record(&self, pipeline: vk::Pipeline, program: Program) -> Result<()> {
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
