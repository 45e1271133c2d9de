//! Graphics pipeline creation: one parameter struct, one function, for every shading mode.

use std::io::Cursor;

use ash::vk;

use super::context::Context;
use super::owned::Owned;
use crate::error::{Error, Result};

/// What differs between the pipelines of the shading modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VertexInput {
    /// Nothing: the shader pulls vertices from storage buffers (flat mode).
    None,
    Position,
    PositionNormal,
}

/// How a pipeline uses the depth buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthUse {
    /// Test GREATER (reversed Z) and write: the ordinary z-buffer.
    TestAndWrite,
    /// Test GREATER_OR_EQUAL without writing, after a depth pre-pass laid down the nearest depth:
    /// each pixel is shaded once, by the visible surface.
    AfterPrepass,
}

pub struct PipelineParams<'a> {
    pub vertex_spirv: &'a [u8],
    /// None for a depth-only pipeline.
    pub fragment_spirv: Option<&'a [u8]>,
    pub depth: DepthUse,
    /// Which vertex attributes the vertex shader reads from the vertex buffer.
    pub vertex_input: VertexInput,
    pub layout: vk::PipelineLayout,
    pub render_pass: vk::RenderPass,
    /// Samples per pixel of the render pass's attachments.
    pub samples: vk::SampleCountFlags,
    /// Specialization constant values, constant_id i at index i (see src/features.rs).
    pub constants: &'a [u32],
    /// Drop triangles seen from behind (clockwise on screen); the depth pre-pass must match.
    pub cull_back_faces: bool,
}

/// A shader module, needed only until the pipeline made from it exists.
fn shader_module<'c>(ctx: &'c Context, spirv: &[u8]) -> Result<Owned<'c, vk::ShaderModule>> {
    let words = ash::util::read_spv(&mut Cursor::new(spirv))
        .map_err(|e| Error::Internal(format!("bad SPIR-V: {e}")))?;
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: `words` is SPIR-V produced by build.rs.
    ctx.create("vkCreateShaderModule", |d| unsafe {
        d.create_shader_module(&info, None)
    })
}

/// Own the one pipeline a create call made.
fn own_one<'c>(
    ctx: &'c Context,
    call: &'static str,
    made: std::result::Result<Vec<vk::Pipeline>, (Vec<vk::Pipeline>, vk::Result)>,
) -> Result<Owned<'c, vk::Pipeline>> {
    match made {
        Ok(pipelines) => Ok(ctx.own(pipelines[0])),
        Err((_, result)) => Err(Error::Vulkan { call, result }),
    }
}

/// constant_id i at byte 4·i, four bytes each.
fn specialization_entries(constants: &[u32]) -> Vec<vk::SpecializationMapEntry> {
    (0..constants.len() as u32)
        .map(|i| vk::SpecializationMapEntry {
            constant_id: i,
            offset: 4 * i,
            size: 4,
        })
        .collect()
}

pub fn create_pipeline<'c>(
    ctx: &'c Context,
    p: &PipelineParams,
) -> Result<Owned<'c, vk::Pipeline>> {
    let vertex = shader_module(ctx, p.vertex_spirv)?;
    let fragment = p
        .fragment_spirv
        .map(|f| shader_module(ctx, f))
        .transpose()?;
    let entries = specialization_entries(p.constants);
    let specialization = vk::SpecializationInfo::default()
        .map_entries(&entries)
        .data(bytemuck::cast_slice(p.constants));
    let mut stages = vec![vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::VERTEX)
        .module(vertex.raw())
        .name(c"main")
        .specialization_info(&specialization)];
    if let Some(fragment) = &fragment {
        stages.push(
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fragment.raw())
                .name(c"main")
                .specialization_info(&specialization),
        );
    }
    let bindings = [vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<super::upload::GpuVertex>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];
    let attributes = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 0,
        },
        vk::VertexInputAttributeDescription {
            location: 1,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 12,
        },
    ];
    let attribute_count = match p.vertex_input {
        VertexInput::None => 0,
        VertexInput::Position => 1,
        VertexInput::PositionNormal => 2,
    };
    let vertex_input = if attribute_count > 0 {
        vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes[..attribute_count])
    } else {
        vk::PipelineVertexInputStateCreateInfo::default()
    };
    let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    // Front faces wind counter-clockwise on screen: the projection flips y, and Vulkan's y
    // points down, so that is counter-clockwise as seen from the eye in eye space too
    // (Reference::seen_from_behind). Without culling, open meshes show their inner side.
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(if p.cull_back_faces {
            vk::CullModeFlags::BACK
        } else {
            vk::CullModeFlags::NONE
        })
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(p.samples);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(p.depth == DepthUse::TestAndWrite)
        .depth_compare_op(match p.depth {
            // Reversed Z (Camera::projection): nearer is greater.
            DepthUse::TestAndWrite => vk::CompareOp::GREATER,
            DepthUse::AfterPrepass => vk::CompareOp::GREATER_OR_EQUAL,
        });
    let blend_attachments = [
        vk::PipelineColorBlendAttachmentState::default().color_write_mask(if fragment.is_some() {
            vk::ColorComponentFlags::RGBA
        } else {
            vk::ColorComponentFlags::empty()
        }),
    ];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(p.layout)
        .render_pass(p.render_pass)
        .subpass(0);
    let call = "vkCreateGraphicsPipelines";
    ctx.injected_failure(call)?;
    // SAFETY: every handle in `info` is live; the shader modules go when this returns.
    let made = unsafe {
        ctx.device
            .create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
    };
    own_one(ctx, call, made)
}

/// A compute pipeline with the same specialization constants as the graphics pipelines.
pub fn create_compute_pipeline<'c>(
    ctx: &'c Context,
    spirv: &[u8],
    layout: vk::PipelineLayout,
    constants: &[u32],
) -> Result<Owned<'c, vk::Pipeline>> {
    let module = shader_module(ctx, spirv)?;
    let entries = specialization_entries(constants);
    let specialization = vk::SpecializationInfo::default()
        .map_entries(&entries)
        .data(bytemuck::cast_slice(constants));
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module.raw())
        .name(c"main")
        .specialization_info(&specialization);
    let info = vk::ComputePipelineCreateInfo::default()
        .stage(stage)
        .layout(layout);
    let call = "vkCreateComputePipelines";
    ctx.injected_failure(call)?;
    // SAFETY: the module and layout are live; the module goes when this returns.
    let made = unsafe {
        ctx.device
            .create_compute_pipelines(vk::PipelineCache::null(), &[info], None)
    };
    own_one(ctx, call, made)
}
