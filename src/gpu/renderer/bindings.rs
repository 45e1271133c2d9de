//! The scene's buffers (frame uniforms, lights, draws, vertices, indices and flat's triangle
//! colors, at their binding numbers) and the descriptor sets and pipeline layout that bind
//! them: one set per storage-buffer window (src/gpu/slices.rs), most scenes have one.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::Result;
use crate::gpu::context::Context;
use crate::gpu::interface::binding;
use crate::gpu::memory::Buffer;
use crate::gpu::owned::Owned;
use crate::gpu::slices::{self, Slice, Window, WindowSize, WindowSizes};
use crate::gpu::upload::{GpuDraw, GpuLight, GpuPush, GpuVertex, Packed};
use crate::plan::RenderPlan;

// Slots in `SceneBuffers::buffers`, which are also the descriptor binding numbers
// (src/gpu/interface.rs).
pub(super) const FRAME_BUFFER: usize = binding::FRAME as usize;
pub(super) const LIGHTS_BUFFER: usize = binding::LIGHTS as usize;
pub(super) const DRAWS_BUFFER: usize = binding::DRAWS as usize;
pub(super) const COLORS_BUFFER: usize = binding::TRIANGLE_COLORS as usize;
pub(super) const VERTEX_BUFFER: usize = binding::VERTICES as usize;
pub(super) const INDEX_BUFFER: usize = binding::INDICES as usize;
pub(super) const GOURAUD_LIST: usize = binding::GOURAUD_INDICES as usize;
pub(super) const PHONG_LIST: usize = binding::PHONG_INDICES as usize;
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
    /// The objects' slices of the vertex and index buffers, in draw order.
    pub slices: Vec<Slice>,
    /// The storage-buffer windows, and each slice's window (its descriptor set).
    pub windows: Vec<Window>,
    pub slice_windows: Vec<usize>,
    /// Each object's index count (what `Renderer::update` holds a scene to).
    pub index_counts: Vec<usize>,
}

impl<'c> SceneBuffers<'c> {
    pub fn upload(
        ctx: &'c Context,
        plan: &RenderPlan,
        uniforms: &UniformLayout,
        window_sizes: &WindowSizes,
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
            // One color per triangle, written by flat.comp, read by flat.vert; or the adaptive
            // mode's bound per triangle, which the host may read back.
            let location = if plan.splits() {
                MemoryLocation::GpuToCpu
            } else {
                MemoryLocation::GpuOnly
            };
            buffers.push(Buffer::new(
                ctx,
                "triangle colors",
                (packed.indices.len() / 3 * 16) as u64,
                storage,
                location,
            )?);
        }
        if plan.splits() {
            // The adaptive mode's index lists, laid out as the index buffer.
            for name in ["Gouraud's triangles", "Phong's triangles"] {
                buffers.push(Buffer::new(
                    ctx,
                    name,
                    packed.indices.len() as u64 * 4,
                    storage | vk::BufferUsageFlags::INDEX_BUFFER,
                    MemoryLocation::GpuOnly,
                )?);
            }
        }
        let (windows, slice_windows) = slices::windows(&packed.slices, window_sizes);
        let mut index_counts = vec![0; packed.draws.len()];
        for slice in &packed.slices {
            index_counts[slice.draw] += slice.index_count as usize;
        }
        Ok(SceneBuffers {
            buffers,
            slices: packed.slices.clone(),
            windows,
            slice_windows,
            index_counts,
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

/// Fields drop in declaration order; the sets go with their pool.
pub(super) struct Descriptors<'c> {
    pub pipeline_layout: Owned<'c, vk::PipelineLayout>,
    /// One per storage-buffer window, in the order of `SceneBuffers::windows`.
    pub sets: Vec<vk::DescriptorSet>,
    _pool: Owned<'c, vk::DescriptorPool>,
    _set_layout: Owned<'c, vk::DescriptorSetLayout>,
}

impl<'c> Descriptors<'c> {
    pub fn new(
        ctx: &'c Context,
        plan: &RenderPlan,
        window_sizes: &WindowSizes,
        scene: &SceneBuffers,
    ) -> Result<Self> {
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
        let types = [ubo, ubo, dynamic, ssbo, ssbo, ssbo, ssbo, ssbo];
        let all_bindings = [
            layout_binding(binding::FRAME, ubo, shaded),
            layout_binding(binding::LIGHTS, ubo, shaded),
            layout_binding(binding::DRAWS, dynamic, shaded),
            layout_binding(binding::VERTICES, ssbo, pulled),
            layout_binding(binding::INDICES, ssbo, pulled),
            layout_binding(binding::TRIANGLE_COLORS, ssbo, pulled),
            layout_binding(binding::GOURAUD_INDICES, ssbo, compute),
            layout_binding(binding::PHONG_INDICES, ssbo, compute),
        ];
        // Bindings 3 and 4 (vertices, indices) exist only for the modes that pull vertices,
        // binding 5 (triangle colors or bounds) only for a compute pass, 6 and 7 (the index
        // lists) only for the adaptive mode.
        let used = match (
            plan.pulls_vertices(),
            plan.has_compute_pass(),
            plan.splits(),
        ) {
            (_, _, true) => 8,
            (_, true, false) => 6,
            (true, false, false) => 5,
            (false, false, false) => 3,
        };
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&all_bindings[..used]);
        // SAFETY (this and the calls below): plain creation on a live device.
        let set_layout = ctx.create("vkCreateDescriptorSetLayout", |d| unsafe {
            d.create_descriptor_set_layout(&info, None)
        })?;
        let sets = scene.windows.len() as u32;
        let mut sizes = vec![
            vk::DescriptorPoolSize {
                ty: ubo,
                descriptor_count: 2 * sets,
            },
            vk::DescriptorPoolSize {
                ty: dynamic,
                descriptor_count: sets,
            },
        ];
        if used > 3 {
            sizes.push(vk::DescriptorPoolSize {
                ty: ssbo,
                descriptor_count: (used as u32 - 3) * sets,
            });
        }
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(sets)
            .pool_sizes(&sizes);
        let pool = ctx.create("vkCreateDescriptorPool", |d| unsafe {
            d.create_descriptor_pool(&info, None)
        })?;
        let layouts = vec![set_layout.raw(); scene.windows.len()];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool.raw())
            .set_layouts(&layouts);
        let allocated = ctx.call("vkAllocateDescriptorSets", |d| unsafe {
            d.allocate_descriptor_sets(&info)
        })?;
        for (&set, window) in allocated.iter().zip(&scene.windows) {
            let infos: Vec<[vk::DescriptorBufferInfo; 1]> = scene.buffers[..used]
                .iter()
                .enumerate()
                .map(|(i, b)| [buffer_info(i, b, window, window_sizes)])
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
        }
        let push = [vk::PushConstantRange {
            stage_flags: push_stages(plan),
            offset: 0,
            size: size_of::<GpuPush>() as u32,
        }];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&layouts[..1])
            .push_constant_ranges(&push);
        let pipeline_layout = ctx.create("vkCreatePipelineLayout", |d| unsafe {
            d.create_pipeline_layout(&info, None)
        })?;
        Ok(Descriptors {
            pipeline_layout,
            sets: allocated,
            _pool: pool,
            _set_layout: set_layout,
        })
    }
}

/// What binding `slot` of `window`'s set shows of `buffer`: a storage buffer from the window's
/// start, at most the window's capacity (so within maxStorageBufferRange) and never past the
/// buffer's end; a uniform buffer whole, the dynamic draw block one Draw at a time.
fn buffer_info(
    slot: usize,
    buffer: &Buffer,
    window: &Window,
    sizes: &WindowSizes,
) -> vk::DescriptorBufferInfo {
    let storage = |size: Option<WindowSize>, first: u64, element: u64| {
        // A window exists for every storage binding the layout has (renderer/fit.rs).
        let capacity = size.map_or(u64::MAX / element, |w| w.capacity);
        let offset = first * element;
        vk::DescriptorBufferInfo {
            buffer: buffer.raw(),
            offset,
            range: (capacity * element).min(buffer.size().saturating_sub(offset)),
        }
    };
    match slot {
        VERTEX_BUFFER => storage(
            sizes.vertices,
            window.first_vertex,
            size_of::<GpuVertex>() as u64,
        ),
        INDEX_BUFFER | GOURAUD_LIST | PHONG_LIST => storage(sizes.indices, window.first_index, 4),
        COLORS_BUFFER => storage(sizes.colors, window.first_triangle, 16),
        _ => vk::DescriptorBufferInfo {
            buffer: buffer.raw(),
            offset: 0,
            // The dynamic draw block shows one Draw at a time, at its per-draw offset.
            range: if slot == DRAWS_BUFFER {
                DRAW_SIZE
            } else {
                vk::WHOLE_SIZE
            },
        },
    }
}
