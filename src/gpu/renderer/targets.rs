//! The render targets: the color image (and its multisampled attachment), depth, the render
//! pass and framebuffer over them, and the buffer a frame is read back through.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::fit::Shape;
use super::DEPTH_FORMAT;
use crate::error::Result;
use crate::gpu::context::Context;
use crate::gpu::memory::{Buffer, Image, ImageParams};
use crate::gpu::owned::Owned;

/// Fields drop in declaration order: the framebuffer before the pass and images it uses.
pub(super) struct Targets<'c> {
    pub framebuffer: Owned<'c, vk::Framebuffer>,
    pub render_pass: Owned<'c, vk::RenderPass>,
    /// The single-sample color target the frame is copied from (the resolve target when
    /// multisampling).
    pub color: Image<'c>,
    /// The multisampled color attachment (None without multisampling).
    _color_ms: Option<Image<'c>>,
    _depth: Image<'c>,
    pub readback: Buffer<'c>,
}

impl<'c> Targets<'c> {
    pub fn new(ctx: &'c Context, shape: &Shape) -> Result<Self> {
        let render_pass = render_pass(ctx, shape)?;
        let multisampled = shape.samples != vk::SampleCountFlags::TYPE_1;
        let format = shape.target.format();
        let image = |name, format, samples, usage, aspect| {
            Image::new(
                ctx,
                &ImageParams {
                    name,
                    extent: shape.extent,
                    format,
                    samples,
                    usage,
                    aspect,
                },
            )
        };
        let color = image(
            "color target",
            format,
            vk::SampleCountFlags::TYPE_1,
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            vk::ImageAspectFlags::COLOR,
        )?;
        let color_ms = multisampled
            .then(|| {
                image(
                    "multisampled color target",
                    format,
                    shape.samples,
                    vk::ImageUsageFlags::COLOR_ATTACHMENT,
                    vk::ImageAspectFlags::COLOR,
                )
            })
            .transpose()?;
        let depth = image(
            "depth target",
            DEPTH_FORMAT,
            shape.samples,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        // In attachment order: color (multisampled where used), depth, resolve target.
        let views = match &color_ms {
            Some(ms) => vec![ms.view(), depth.view(), color.view()],
            None => vec![color.view(), depth.view()],
        };
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(render_pass.raw())
            .attachments(&views)
            .width(shape.extent.width)
            .height(shape.extent.height)
            .layers(1);
        // SAFETY: the views and render pass are live and compatible.
        let framebuffer = ctx.create("vkCreateFramebuffer", |d| unsafe {
            d.create_framebuffer(&info, None)
        })?;
        let size =
            shape.extent.width as u64 * shape.extent.height as u64 * shape.target.bytes_per_pixel();
        let readback = Buffer::new(
            ctx,
            "readback",
            size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        Ok(Targets {
            framebuffer,
            render_pass,
            color,
            _color_ms: color_ms,
            _depth: depth,
            readback,
        })
    }
}

fn render_pass<'c>(ctx: &'c Context, shape: &Shape) -> Result<Owned<'c, vk::RenderPass>> {
    let multisampled = shape.samples != vk::SampleCountFlags::TYPE_1;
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
    let format = shape.target.format();
    let color = attachment(format, shape.samples);
    let depth = attachment(DEPTH_FORMAT, shape.samples)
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
    let fragment_tests =
        vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
    let attachment_writes =
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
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
    // SAFETY: plain creation on a live device.
    ctx.create("vkCreateRenderPass", |d| unsafe {
        d.create_render_pass(&info, None)
    })
}
