//! The scene's buffers (frame uniforms, lights, draws, vertices, indices and flat's triangle
//! colors, at their binding numbers) and the descriptor set and pipeline layout that bind them.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::Result;
use crate::gpu::context::Context;
use crate::gpu::interface::binding;
use crate::gpu::memory::Buffer;
use crate::gpu::owned::Owned;
use crate::gpu::upload::{DrawRange, GpuDraw, GpuLight, GpuPush, Packed};
use crate::plan::RenderPlan;

// Slots in `SceneBuffers::buffers`, which are also the descriptor binding numbers
// (src/gpu/interface.rs).
pub(super) const FRAME_BUFFER: usize = binding::FRAME as usize;
pub(super) const LIGHTS_BUFFER: usize = binding::LIGHTS as usize;
pub(super) const DRAWS_BUFFER: usize = binding::DRAWS as usize;
pub(super) const COLORS_BUFFER: usize = binding::TRIANGLE_COLORS as usize;
pub(super) const VERTEX_BUFFER: usize = binding::VERTICES as usize;
pub(super) const INDEX_BUFFER: usize = binding::INDICES as usize;
/// Bytes of one `Draw` block (glsl/scene.glsl).
const DRAW_SIZE: u64 = size_of::<GpuDraw>() as u64;

/// How the light and draw uniforms are laid out on this device.
pub(super) struct UniformLayout {
    /// Entries in the lights uniform array (specialization constant LIGHT_CAPACITY).
    pub light_capacity: u32,
    /// Bytes between consecutive Draw blocks: DRAW_SIZE rounded up to the offset alignment.
    pub draw_stride: u64,
}

impl UniformLayout {
    /// The lights padded to the declared capacity, and the draws at the dynamic-offset stride.
    pub fn bytes(&self, lights: &[GpuLight], draws: &[GpuDraw]) -> (Vec<u8>, Vec<u8>) {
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

    /// The dynamic offset of draw `i`'s block.
    pub fn draw_offset(&self, i: usize) -> u32 {
        (i as u64 * self.draw_stride) as u32
    }
}

pub(super) struct SceneBuffers<'c> {
    /// At their binding numbers: frame, lights, draws, vertices, indices, and for flat mode
    /// the triangle colors.
    pub buffers: Vec<Buffer<'c>>,
    /// Each object's part of the vertex and index buffers.
    pub ranges: Vec<DrawRange>,
}

impl<'c> SceneBuffers<'c> {
    pub fn upload(
        ctx: &'c Context,
        plan: &RenderPlan,
        uniforms: &UniformLayout,
        packed: &Packed,
    ) -> Result<Self> {
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        // Each mesh buffer gets only the usages some pipeline reads it through.
        let mut vertex_usage = vk::BufferUsageFlags::empty();
        let mut index_usage = vk::BufferUsageFlags::empty();
        if plan.pulls_vertices() {
            vertex_usage |= storage;
            index_usage |= storage;
        }
        if plan.reads_attributes() {
            vertex_usage |= vk::BufferUsageFlags::VERTEX_BUFFER;
            index_usage |= vk::BufferUsageFlags::INDEX_BUFFER;
        }
        let uniform = vk::BufferUsageFlags::UNIFORM_BUFFER;
        let (lights, draws) = uniforms.bytes(&packed.lights, &packed.draws);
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
        let mut buffers = Vec::with_capacity(6);
        for (name, bytes, usage) in items {
            buffers.push(Buffer::with_bytes(ctx, name, bytes, usage)?);
        }
        if plan.has_compute_pass() {
            // One color per triangle, written by flat.comp, read by flat.vert.
            buffers.push(Buffer::new(
                ctx,
                "triangle colors",
                (packed.indices.len() / 3 * 16) as u64,
                storage,
                MemoryLocation::GpuOnly,
            )?);
        }
        Ok(SceneBuffers {
            buffers,
            ranges: packed.ranges.clone(),
        })
    }
}

/// The stages that read the push constants.
pub(super) fn push_stages(plan: &RenderPlan) -> vk::ShaderStageFlags {
    let mut stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
    if plan.has_compute_pass() {
        stages |= vk::ShaderStageFlags::COMPUTE;
    }
    stages
}

/// Fields drop in declaration order; the set goes with its pool.
pub(super) struct Descriptors<'c> {
    pub pipeline_layout: Owned<'c, vk::PipelineLayout>,
    pub set: vk::DescriptorSet,
    _pool: Owned<'c, vk::DescriptorPool>,
    _set_layout: Owned<'c, vk::DescriptorSetLayout>,
}

impl<'c> Descriptors<'c> {
    pub fn new(ctx: &'c Context, plan: &RenderPlan, scene: &SceneBuffers) -> Result<Self> {
        let compute = if plan.has_compute_pass() {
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
        let used = match (plan.pulls_vertices(), plan.has_compute_pass()) {
            (_, true) => 6,
            (true, false) => 5,
            (false, false) => 3,
        };
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&all_bindings[..used]);
        // SAFETY (this and the calls below): plain creation on a live device.
        let set_layout = ctx.create("vkCreateDescriptorSetLayout", |d| unsafe {
            d.create_descriptor_set_layout(&info, None)
        })?;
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
        let pool = ctx.create("vkCreateDescriptorPool", |d| unsafe {
            d.create_descriptor_pool(&info, None)
        })?;
        let layouts = [set_layout.raw()];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool.raw())
            .set_layouts(&layouts);
        let set = ctx.call("vkAllocateDescriptorSets", |d| unsafe {
            d.allocate_descriptor_sets(&info)
        })?[0];
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = scene.buffers[..used]
            .iter()
            .enumerate()
            .map(|(i, b)| {
                [vk::DescriptorBufferInfo {
                    buffer: b.raw(),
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
                    .dst_set(set)
                    .dst_binding(i as u32)
                    .descriptor_type(types[i])
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: the set and buffers are live; buffer order matches the binding numbers.
        unsafe { ctx.device.update_descriptor_sets(&writes, &[]) };
        let push = [vk::PushConstantRange {
            stage_flags: push_stages(plan),
            offset: 0,
            size: size_of::<GpuPush>() as u32,
        }];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&layouts)
            .push_constant_ranges(&push);
        let pipeline_layout = ctx.create("vkCreatePipelineLayout", |d| unsafe {
            d.create_pipeline_layout(&info, None)
        })?;
        Ok(Descriptors {
            pipeline_layout,
            set,
            _pool: pool,
            _set_layout: set_layout,
        })
    }
}
