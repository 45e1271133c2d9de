//! The scene's buffers (frame uniforms, lights, draws, the mesh, and the storage buffers the
//! plan's passes use) and the descriptor sets and pipeline layout that bind them, read off the
//! binding table (src/interface.rs) and the plan: one set per storage-buffer window
//! (src/gpu/slices.rs), most scenes have one.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::blocks::{GpuDraw, GpuLight, GpuPush};
use crate::error::{Error, Result};
use crate::gpu::context::Context;
use crate::gpu::memory::Buffer;
use crate::gpu::owned::Owned;
use crate::gpu::slices::{self, Slice, Window, WindowSizes};
use crate::gpu::upload::Packed;
use crate::interface::{Binding, Holds, Kind, BINDINGS};
use crate::pass::{self, Per};
use crate::plan::RenderPlan;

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
    /// Every buffer the plan binds or draws from, by what it holds: the frame, lights and draw
    /// uniforms, the scene's vertices and indices, and the storage buffers of the passes.
    buffers: Vec<(Holds, Buffer<'c>)>,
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
        let uniform = vk::BufferUsageFlags::UNIFORM_BUFFER;
        let (lights, draws) = uniforms.bytes(&packed.lights, &packed.draws);
        let mut buffers = Vec::with_capacity(BINDINGS.len());
        for (holds, name, bytes) in [
            (Holds::Frame, "frame", bytemuck::bytes_of(&packed.frame)),
            (Holds::Lights, "lights", &lights[..]),
            (Holds::Draws, "draws", &draws[..]),
        ] {
            buffers.push((holds, Buffer::with_bytes(ctx, name, bytes, uniform)?));
        }
        let triangles = packed.indices.len() as u64 / 3;
        for buffer in pass::Buffer::ALL {
            let used = plan.buffer_use(buffer);
            let mut usage = vk::BufferUsageFlags::empty();
            if used.storage() {
                usage |= vk::BufferUsageFlags::STORAGE_BUFFER;
            }
            if used.index {
                usage |= vk::BufferUsageFlags::INDEX_BUFFER;
            }
            // The scene's own mesh is also what every attribute draw and the pre-pass read.
            let made = match buffer {
                pass::Buffer::Vertices | pass::Buffer::Indices => {
                    let (bytes, attribute_use): (&[u8], _) = if buffer == pass::Buffer::Vertices {
                        (
                            bytemuck::cast_slice(&packed.vertices),
                            vk::BufferUsageFlags::VERTEX_BUFFER,
                        )
                    } else {
                        (
                            bytemuck::cast_slice(&packed.indices),
                            vk::BufferUsageFlags::INDEX_BUFFER,
                        )
                    };
                    if plan.reads_attributes() {
                        usage |= attribute_use;
                    }
                    Buffer::with_bytes(ctx, buffer.name(), bytes, usage)?
                }
                _ if !used.any() => continue,
                _ => {
                    // Written by the GPU; where the host reads it back, in memory it can map.
                    let location = if used.host {
                        MemoryLocation::GpuToCpu
                    } else {
                        MemoryLocation::GpuOnly
                    };
                    let bytes = element_count(buffer, packed, triangles) * buffer.element().0;
                    Buffer::new(ctx, buffer.name(), bytes, usage, location)?
                }
            };
            buffers.push((Holds::Storage(buffer), made));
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

    /// The buffer that holds `holds` (the uniforms, the scene's mesh and the passes' storage
    /// buffers always exist; another storage buffer only where the plan uses it).
    pub fn get(&self, holds: Holds) -> Option<&Buffer<'c>> {
        self.buffers
            .iter()
            .find(|(h, _)| *h == holds)
            .map(|(_, b)| b)
    }

    /// As `get`, for a buffer the plan is known to have.
    pub fn buffer(&self, holds: Holds) -> Result<&Buffer<'c>> {
        self.get(holds)
            .ok_or_else(|| Error::Internal(format!("this renderer has no {holds:?} buffer")))
    }

    pub fn buffer_mut(&mut self, holds: Holds) -> Result<&mut Buffer<'c>> {
        self.buffers
            .iter_mut()
            .find(|(h, _)| *h == holds)
            .map(|(_, b)| b)
            .ok_or_else(|| Error::Internal(format!("this renderer has no {holds:?} buffer")))
    }
}

/// How many elements `buffer` holds for this scene.
pub(super) fn element_count(buffer: pass::Buffer, packed: &Packed, triangles: u64) -> u64 {
    match buffer.element().1 {
        Per::Vertex => packed.vertices.len() as u64,
        Per::Index => packed.indices.len() as u64,
        Per::Triangle => triangles,
    }
}

/// The stages that see `binding` in this plan: the uniforms every stage of every pipeline; a
/// storage buffer those of the passes that use it (none: it is not bound).
pub(super) fn binding_stages(plan: &RenderPlan, binding: &Binding) -> vk::ShaderStageFlags {
    match binding.holds {
        Holds::Storage(buffer) => {
            let used = plan.buffer_use(buffer);
            let mut stages = vk::ShaderStageFlags::empty();
            if used.vertex {
                stages |= vk::ShaderStageFlags::VERTEX;
            }
            if used.compute {
                stages |= vk::ShaderStageFlags::COMPUTE;
            }
            stages
        }
        Holds::Frame | Holds::Lights | Holds::Draws => push_stages(plan),
    }
}

/// The bindings this plan's descriptor set has, with their stages.
pub(super) fn present(plan: &RenderPlan) -> Vec<(&'static Binding, vk::ShaderStageFlags)> {
    BINDINGS
        .iter()
        .map(|b| (b, binding_stages(plan, b)))
        .filter(|(_, stages)| !stages.is_empty())
        .collect()
}

/// The descriptor type of a binding.
fn descriptor_type(kind: Kind) -> vk::DescriptorType {
    match kind {
        Kind::Uniform => vk::DescriptorType::UNIFORM_BUFFER,
        Kind::DynamicUniform => vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
        Kind::Storage => vk::DescriptorType::STORAGE_BUFFER,
    }
}

/// The stages that read the push constants: every stage of the plan's pipelines.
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
        let present = present(plan);
        let layout_bindings: Vec<_> = present
            .iter()
            .map(|(b, stages)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.number)
                    .descriptor_type(descriptor_type(b.kind))
                    .descriptor_count(1)
                    .stage_flags(*stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&layout_bindings);
        // SAFETY: plain creation on the live device; `layout_bindings` outlives the call.
        let set_layout = ctx.create("vkCreateDescriptorSetLayout", |d| unsafe {
            d.create_descriptor_set_layout(&info, None)
        })?;
        let sets = scene.windows.len() as u32;
        let sizes: Vec<vk::DescriptorPoolSize> =
            [Kind::Uniform, Kind::DynamicUniform, Kind::Storage]
                .into_iter()
                .map(|kind| vk::DescriptorPoolSize {
                    ty: descriptor_type(kind),
                    descriptor_count: present.iter().filter(|(b, _)| b.kind == kind).count() as u32
                        * sets,
                })
                .filter(|size| size.descriptor_count > 0)
                .collect();
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(sets)
            .pool_sizes(&sizes);
        // SAFETY: plain creation on the live device; `sizes` outlives the call.
        let pool = ctx.create("vkCreateDescriptorPool", |d| unsafe {
            d.create_descriptor_pool(&info, None)
        })?;
        let layouts = vec![set_layout.raw(); scene.windows.len()];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool.raw())
            .set_layouts(&layouts);
        // SAFETY: the pool and set layout are live, and the pool was sized for one set per
        // window with every binding of the layout.
        let allocated = ctx.call("vkAllocateDescriptorSets", |d| unsafe {
            d.allocate_descriptor_sets(&info)
        })?;
        for (&set, window) in allocated.iter().zip(&scene.windows) {
            let infos = present
                .iter()
                .map(|(b, _)| Ok([buffer_info(b, scene.buffer(b.holds)?, window, window_sizes)]))
                .collect::<Result<Vec<_>>>()?;
            let writes: Vec<_> = present
                .iter()
                .zip(&infos)
                .map(|((b, _), info)| {
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(b.number)
                        .descriptor_type(descriptor_type(b.kind))
                        .buffer_info(info)
                })
                .collect();
            // SAFETY: the set and buffers are live; each write names its binding's own type.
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
        // SAFETY: the set layout is live; the push range is within the device's limit
        // (fit.rs checked it).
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

/// What `binding` of `window`'s set shows of `buffer`: a storage buffer from the window's
/// start, at most the window's capacity (so within maxStorageBufferRange) and never past the
/// buffer's end; a uniform buffer whole, the dynamic draw block one Draw at a time.
fn buffer_info(
    binding: &Binding,
    buffer: &Buffer,
    window: &Window,
    sizes: &WindowSizes,
) -> vk::DescriptorBufferInfo {
    match binding.holds {
        Holds::Storage(b) => {
            let (element, per) = b.element();
            let (size, first) = match per {
                Per::Vertex => (sizes.vertices, window.first_vertex),
                Per::Index => (sizes.indices, window.first_index),
                Per::Triangle => (sizes.triangles, window.first_triangle),
            };
            // A window exists for every storage binding the layout has (renderer/fit.rs).
            let capacity = size.map_or(u64::MAX / element, |w| w.capacity);
            let offset = first * element;
            vk::DescriptorBufferInfo {
                buffer: buffer.raw(),
                offset,
                range: (capacity * element).min(buffer.size().saturating_sub(offset)),
            }
        }
        Holds::Draws => vk::DescriptorBufferInfo {
            buffer: buffer.raw(),
            offset: 0,
            // The dynamic draw block shows one Draw at a time, at its per-draw offset.
            range: DRAW_SIZE,
        },
        Holds::Frame | Holds::Lights => vk::DescriptorBufferInfo {
            buffer: buffer.raw(),
            offset: 0,
            range: vk::WHOLE_SIZE,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::upload::GpuVertex;

    /// The pass table's element sizes are what the upload packs and the shaders declare.
    #[test]
    fn element_sizes_match_the_packed_layouts() {
        assert_eq!(
            pass::Buffer::Vertices.element().0,
            size_of::<GpuVertex>() as u64
        );
        assert_eq!(pass::Buffer::Indices.element().0, size_of::<u32>() as u64);
        // vec4 per triangle (glsl: `vec4 triangle_colors[]`, `vec4 triangle_bounds[]`).
        assert_eq!(pass::Buffer::TriangleValues.element().0, 16);
    }
}
