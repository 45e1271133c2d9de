//! Buffers and images with their memory (through the context's gpu-allocator), each freed
//! when dropped.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use super::context::Context;
use super::owned::Owned;
use crate::error::{Error, Result};

/// A block of device memory from the context's allocator, given back when dropped.
pub struct Memory<'c> {
    ctx: &'c Context,
    allocation: Allocation,
}

impl<'c> Memory<'c> {
    fn allocate(
        ctx: &'c Context,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Self> {
        ctx.injected_failure("vkAllocateMemory")?;
        let allocation = ctx.allocator().allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })?;
        Ok(Memory { ctx, allocation })
    }
}

impl Drop for Memory<'_> {
    fn drop(&mut self) {
        // The default allocation is null, which is what is left here after freeing.
        let allocation = std::mem::take(&mut self.allocation);
        let _ = self.ctx.allocator().free(allocation);
    }
}

/// A buffer and its memory. Fields drop in order: the buffer before the memory it is bound to.
pub struct Buffer<'c> {
    buffer: Owned<'c, vk::Buffer>,
    memory: Memory<'c>,
    /// The size it was created with.
    size: u64,
}

impl<'c> Buffer<'c> {
    pub fn new(
        ctx: &'c Context,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self> {
        // Vulkan forbids zero-sized buffers; an empty array still needs a binding.
        let size = size.max(16);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: `d` is the context's device, live for 'c; `info` (a nonzero size, no pNext
        // chain) outlives the call, and the new handle goes straight into an `Owned`.
        let buffer = ctx.create("vkCreateBuffer", |d| unsafe {
            d.create_buffer(&info, None)
        })?;
        // SAFETY: `buffer` was just created from `ctx.device` and is held live by its `Owned`.
        let requirements = unsafe { ctx.device.get_buffer_memory_requirements(buffer.raw()) };
        let memory = Memory::allocate(ctx, name, requirements, location, true)?;
        let a = &memory.allocation;
        // SAFETY: used only to bind `buffer` below, with `a.offset()`; the allocation is not
        // freed while the buffer is bound and in use: in a `Buffer`, `memory` drops after
        // `buffer` (field order), and if the bind fails the buffer is dropped unbound.
        let block = unsafe { a.memory() };
        // SAFETY: `buffer` is live and bound to nothing yet; the allocator made `a` for exactly
        // `requirements` (size, alignment, memory types) of this buffer, at `a.offset()` in
        // `block`.
        ctx.call("vkBindBufferMemory", |d| unsafe {
            d.bind_buffer_memory(buffer.raw(), block, a.offset())
        })?;
        Ok(Buffer {
            buffer,
            memory,
            size,
        })
    }

    /// A host-visible buffer filled with `bytes`.
    pub fn with_bytes(
        ctx: &'c Context,
        name: &str,
        bytes: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> Result<Self> {
        let size = bytes.len() as u64;
        let mut buffer = Self::new(ctx, name, size, usage, MemoryLocation::CpuToGpu)?;
        buffer.mapped_mut(name)?[..bytes.len()].copy_from_slice(bytes);
        Ok(buffer)
    }

    pub fn raw(&self) -> vk::Buffer {
        self.buffer.raw()
    }

    /// Its size in bytes (at least 16: an empty array still gets a buffer).
    pub fn size(&self) -> u64 {
        self.size
    }

    /// The buffer's bytes, for a host-visible buffer.
    pub fn mapped(&self, name: &str) -> Result<&[u8]> {
        self.memory
            .allocation
            .mapped_slice()
            .ok_or_else(|| not_host_visible(name))
    }

    /// The buffer's bytes to write, for a host-visible buffer the GPU is not using.
    pub fn mapped_mut(&mut self, name: &str) -> Result<&mut [u8]> {
        self.memory
            .allocation
            .mapped_slice_mut()
            .ok_or_else(|| not_host_visible(name))
    }
}

fn not_host_visible(name: &str) -> Error {
    Error::Internal(format!("buffer {name} is not host-visible"))
}

/// What an image is: a 2D render target with one mip level and layer.
pub struct ImageParams<'a> {
    pub name: &'a str,
    pub extent: vk::Extent2D,
    pub format: vk::Format,
    pub samples: vk::SampleCountFlags,
    pub usage: vk::ImageUsageFlags,
    pub aspect: vk::ImageAspectFlags,
}

/// An image, its memory and a view of the whole of it. Fields drop in order: the view, the
/// image, then its memory.
pub struct Image<'c> {
    view: Owned<'c, vk::ImageView>,
    image: Owned<'c, vk::Image>,
    _memory: Memory<'c>,
}

impl<'c> Image<'c> {
    pub fn new(ctx: &'c Context, p: &ImageParams) -> Result<Self> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(p.format)
            .extent(vk::Extent3D {
                width: p.extent.width,
                height: p.extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(p.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(p.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: `d` is the context's device, live for 'c; `info` (no pNext chain) outlives
        // the call, and the new handle goes straight into an `Owned`.
        let image = ctx.create("vkCreateImage", |d| unsafe { d.create_image(&info, None) })?;
        // SAFETY: `image` was just created from `ctx.device` and is held live by its `Owned`.
        let requirements = unsafe { ctx.device.get_image_memory_requirements(image.raw()) };
        let memory = Memory::allocate(ctx, p.name, requirements, MemoryLocation::GpuOnly, false)?;
        let a = &memory.allocation;
        // SAFETY: used only to bind `image` below, with `a.offset()`; the allocation is not
        // freed while the image is in use: in an `Image`, `_memory` drops after the view and
        // the image (field order), and on a `?` below the image is dropped never used.
        let block = unsafe { a.memory() };
        // SAFETY: `image` is live and bound to nothing yet; the allocator made `a` for exactly
        // `requirements` (size, alignment, memory types) of this image, at `a.offset()` in
        // `block`.
        ctx.call("vkBindImageMemory", |d| unsafe {
            d.bind_image_memory(image.raw(), block, a.offset())
        })?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image.raw())
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(p.format)
            .subresource_range(vk::ImageSubresourceRange {
                aspect_mask: p.aspect,
                base_mip_level: 0,
                level_count: 1,
                base_array_layer: 0,
                layer_count: 1,
            });
        // SAFETY: `view_info` names `image`, live in its `Owned` and bound to its memory above,
        // with the format it was created with and its one level and layer; the view goes into
        // an `Owned` that `Image` drops before the image.
        let view = ctx.create("vkCreateImageView", |d| unsafe {
            d.create_image_view(&view_info, None)
        })?;
        Ok(Image {
            view,
            image,
            _memory: memory,
        })
    }

    pub fn raw(&self) -> vk::Image {
        self.image.raw()
    }

    pub fn view(&self) -> vk::ImageView {
        self.view.raw()
    }
}
