//! What `Renderer::with_plan` builds, in order: the render targets (color, its multisampled
//! attachment, depth, the readback buffer, the render pass and framebuffer), the scene's
//! buffers, the descriptor set and its layout, and the command buffer, fence and query pool.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::{Renderer, DEPTH_FORMAT, DRAWS_BUFFER, DRAW_SIZE};
use crate::error::{Result, VkContext};
use crate::gpu::interface::binding;
use crate::gpu::memory::{self, ImageParams};
use crate::gpu::upload::{GpuPush, Packed};

impl Renderer<'_> {
    pub(super) fn create_targets(&mut self) -> Result<()> {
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

    pub(super) fn upload(&mut self, packed: &Packed) -> Result<()> {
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

    pub(super) fn create_descriptors(&mut self) -> Result<()> {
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

    pub(super) fn create_commands(&mut self) -> Result<()> {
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
}
