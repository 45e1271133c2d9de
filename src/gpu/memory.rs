//! Buffers and images with their memory, through gpu-allocator.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme, Allocator};
use gpu_allocator::MemoryLocation;

use crate::error::{Result, VkContext};

pub struct Buffer {
    pub buffer: vk::Buffer,
    pub allocation: Allocation,
}

pub struct Image {
    pub image: vk::Image,
    pub view: vk::ImageView,
    pub allocation: Allocation,
}

pub fn create_buffer(
    device: &ash::Device,
    allocator: &mut Allocator,
    name: &str,
    size: u64,
    usage: vk::BufferUsageFlags,
    location: MemoryLocation,
) -> Result<Buffer> {
    // Vulkan forbids zero-sized buffers; an empty array still needs a binding.
    let size = size.max(16);
    let info = vk::BufferCreateInfo::default()
        .size(size)
        .usage(usage)
        .sharing_mode(vk::SharingMode::EXCLUSIVE);
    // SAFETY: a live device; the buffer is bound below and destroyed by `destroy_buffer`.
    let buffer = unsafe { device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
    let requirements = unsafe { device.get_buffer_memory_requirements(buffer) };
    let allocation = allocator.allocate(&AllocationCreateDesc {
        name,
        requirements,
        location,
        linear: true,
        allocation_scheme: AllocationScheme::GpuAllocatorManaged,
    });
    let allocation = match allocation {
        Ok(a) => a,
        Err(e) => {
            unsafe { device.destroy_buffer(buffer, None) };
            return Err(e.into());
        }
    };
    // SAFETY: the allocation satisfies `requirements` of this buffer and is not bound elsewhere.
    let bound =
        unsafe { device.bind_buffer_memory(buffer, allocation.memory(), allocation.offset()) }
            .vk("vkBindBufferMemory");
    let buffer = Buffer { buffer, allocation };
    if let Err(e) = bound {
        destroy_buffer(device, allocator, buffer); // nothing is left behind on failure
        return Err(e);
    }
    Ok(buffer)
}

/// A host-visible buffer filled with `bytes`.
pub fn upload_buffer(
    device: &ash::Device,
    allocator: &mut Allocator,
    name: &str,
    bytes: &[u8],
    usage: vk::BufferUsageFlags,
) -> Result<Buffer> {
    let mut buffer = create_buffer(
        device,
        allocator,
        name,
        bytes.len() as u64,
        usage,
        MemoryLocation::CpuToGpu,
    )?;
    let Some(mapped) = buffer.allocation.mapped_slice_mut() else {
        destroy_buffer(device, allocator, buffer);
        return Err(crate::Error::Internal(format!(
            "buffer {name} is not host-visible"
        )));
    };
    mapped[..bytes.len()].copy_from_slice(bytes);
    Ok(buffer)
}

pub fn destroy_buffer(device: &ash::Device, allocator: &mut Allocator, buffer: Buffer) {
    // SAFETY: the caller waited for the GPU to finish with the buffer.
    unsafe { device.destroy_buffer(buffer.buffer, None) };
    let _ = allocator.free(buffer.allocation);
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

pub fn create_image(
    device: &ash::Device,
    allocator: &mut Allocator,
    p: &ImageParams,
) -> Result<Image> {
    let (name, extent, format, aspect) = (p.name, p.extent, p.format, p.aspect);
    let info = vk::ImageCreateInfo::default()
        .image_type(vk::ImageType::TYPE_2D)
        .format(format)
        .extent(vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        })
        .mip_levels(1)
        .array_layers(1)
        .samples(p.samples)
        .tiling(vk::ImageTiling::OPTIMAL)
        .usage(p.usage)
        .sharing_mode(vk::SharingMode::EXCLUSIVE)
        .initial_layout(vk::ImageLayout::UNDEFINED);
    // SAFETY: a live device; destroyed by `destroy_image`.
    let image = unsafe { device.create_image(&info, None) }.vk("vkCreateImage")?;
    let requirements = unsafe { device.get_image_memory_requirements(image) };
    let allocation = allocator.allocate(&AllocationCreateDesc {
        name,
        requirements,
        location: MemoryLocation::GpuOnly,
        linear: false,
        allocation_scheme: AllocationScheme::GpuAllocatorManaged,
    });
    let allocation = match allocation {
        Ok(a) => a,
        Err(e) => {
            unsafe { device.destroy_image(image, None) };
            return Err(e.into());
        }
    };
    // Frees the image and its memory on a failure below, so nothing is left behind.
    let fail = |allocator: &mut Allocator, allocation: Allocation, e| {
        // SAFETY: the image was never used; no view of it exists.
        unsafe { device.destroy_image(image, None) };
        let _ = allocator.free(allocation);
        Err(e)
    };
    // SAFETY: the allocation satisfies this image's requirements.
    let bound =
        unsafe { device.bind_image_memory(image, allocation.memory(), allocation.offset()) }
            .vk("vkBindImageMemory");
    if let Err(e) = bound {
        return fail(allocator, allocation, e);
    }
    let view_info = vk::ImageViewCreateInfo::default()
        .image(image)
        .view_type(vk::ImageViewType::TYPE_2D)
        .format(format)
        .subresource_range(vk::ImageSubresourceRange {
            aspect_mask: aspect,
            base_mip_level: 0,
            level_count: 1,
            base_array_layer: 0,
            layer_count: 1,
        });
    // SAFETY: a live, bound image; the view is destroyed with it by `destroy_image`.
    let view = match unsafe { device.create_image_view(&view_info, None) }.vk("vkCreateImageView") {
        Ok(view) => view,
        Err(e) => return fail(allocator, allocation, e),
    };
    Ok(Image {
        image,
        view,
        allocation,
    })
}

pub fn destroy_image(device: &ash::Device, allocator: &mut Allocator, image: Image) {
    // SAFETY: the caller waited for the GPU to finish with the image.
    unsafe {
        device.destroy_image_view(image.view, None);
        device.destroy_image(image.image, None);
    }
    let _ = allocator.free(image.allocation);
}
