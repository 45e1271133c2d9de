//! The device limits the renderer depends on, read once when the context is made. The renderer
//! reads them only through `Context::limits`, so a test can lower them
//! (`Context::lower_limits`) and make small scenes take the paths that huge ones take; and the
//! properties that are requirements rather than limits (offset alignments, sample counts, the
//! timestamp period) through the accessors below, the only other reads of the device's limits.

use ash::vk;

use super::context::Context;

macro_rules! device_limits {
    ($($(#[doc = $doc:literal])* $field:ident: $ty:ty = |$l:ident, $m:ident| $value:expr;)*) => {
        /// The maxima the renderer fits its work to (renderer/fit.rs splits or refuses
        /// against them).
        #[doc(hidden)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct DeviceLimits {
            $($(#[doc = $doc])* pub $field: $ty,)*
        }

        impl DeviceLimits {
            fn read(
                limits: &vk::PhysicalDeviceLimits,
                maintenance3: &vk::PhysicalDeviceMaintenance3Properties,
            ) -> Self {
                DeviceLimits { $($field: { let ($l, $m) = (limits, maintenance3); $value },)* }
            }

            /// Each field the smaller of the two.
            fn min(self, other: Self) -> Self {
                DeviceLimits { $($field: self.$field.min(other.$field),)* }
            }
        }
    };
}

device_limits! {
    /// maxComputeWorkGroupCount[0]: groups in one flat dispatch.
    compute_work_group_count_x: u32 = |l, _m| l.max_compute_work_group_count[0];
    /// maxComputeWorkGroupSize[0]: flat's group size must fit.
    compute_work_group_size_x: u32 = |l, _m| l.max_compute_work_group_size[0];
    /// maxComputeWorkGroupInvocations.
    compute_work_group_invocations: u32 = |l, _m| l.max_compute_work_group_invocations;
    /// maxStorageBufferRange: bytes one storage-buffer descriptor may show.
    storage_buffer_range: u32 = |l, _m| l.max_storage_buffer_range;
    /// maxUniformBufferRange: bytes one uniform-buffer descriptor may show (the lights).
    uniform_buffer_range: u32 = |l, _m| l.max_uniform_buffer_range;
    /// maxPushConstantsSize.
    push_constants_size: u32 = |l, _m| l.max_push_constants_size;
    /// maxDrawIndexedIndexValue: the largest index value an indexed draw may read.
    draw_indexed_index_value: u32 = |l, _m| l.max_draw_indexed_index_value;
    /// maxBoundDescriptorSets.
    bound_descriptor_sets: u32 = |l, _m| l.max_bound_descriptor_sets;
    /// maxPerStageDescriptorUniformBuffers.
    per_stage_uniform_buffers: u32 = |l, _m| l.max_per_stage_descriptor_uniform_buffers;
    /// maxPerStageDescriptorStorageBuffers.
    per_stage_storage_buffers: u32 = |l, _m| l.max_per_stage_descriptor_storage_buffers;
    /// maxPerStageResources.
    per_stage_resources: u32 = |l, _m| l.max_per_stage_resources;
    /// maxDescriptorSetUniformBuffers (dynamic ones count here too).
    set_uniform_buffers: u32 = |l, _m| l.max_descriptor_set_uniform_buffers;
    /// maxDescriptorSetUniformBuffersDynamic.
    set_uniform_buffers_dynamic: u32 = |l, _m| l.max_descriptor_set_uniform_buffers_dynamic;
    /// maxDescriptorSetStorageBuffers.
    set_storage_buffers: u32 = |l, _m| l.max_descriptor_set_storage_buffers;
    /// maxVertexInputAttributes.
    vertex_input_attributes: u32 = |l, _m| l.max_vertex_input_attributes;
    /// maxVertexInputBindingStride.
    vertex_input_binding_stride: u32 = |l, _m| l.max_vertex_input_binding_stride;
    /// maxVertexOutputComponents.
    vertex_output_components: u32 = |l, _m| l.max_vertex_output_components;
    /// maxFragmentInputComponents.
    fragment_input_components: u32 = |l, _m| l.max_fragment_input_components;
    /// maxColorAttachments.
    color_attachments: u32 = |l, _m| l.max_color_attachments;
    /// maxMemoryAllocationSize (Vulkan 1.1): the largest single allocation.
    memory_allocation_size: u64 = |_l, m| m.max_memory_allocation_size;
    /// The largest side of a render target: maxImageDimension2D, maxFramebufferWidth and
    /// Height and maxViewportDimensions together.
    image_side: u32 = |l, _m| l
        .max_image_dimension2_d
        .min(l.max_framebuffer_width)
        .min(l.max_framebuffer_height)
        .min(l.max_viewport_dimensions[0])
        .min(l.max_viewport_dimensions[1]);
}

impl DeviceLimits {
    pub(crate) fn query(
        instance: &ash::Instance,
        physical: vk::PhysicalDevice,
        properties: &vk::PhysicalDeviceProperties,
    ) -> Self {
        let mut maintenance3 = vk::PhysicalDeviceMaintenance3Properties::default();
        let mut properties2 = vk::PhysicalDeviceProperties2::default().push_next(&mut maintenance3);
        // SAFETY: `Context::new` passes its live `instance` and the `physical` it enumerated
        // from it; vkGetPhysicalDeviceProperties2 is core in Vulkan 1.2, and `properties2`
        // chains only `maintenance3`, a local that outlives the call.
        unsafe { instance.get_physical_device_properties2(physical, &mut properties2) };
        Self::read(&properties.limits, &maintenance3)
    }
}

impl Context {
    /// The offset alignments of uniform and storage descriptors (minUniformBufferOffsetAlignment,
    /// minStorageBufferOffsetAlignment): requirements, not limits to fit to, so tests do not
    /// lower them; at least 1.
    pub(crate) fn offset_alignments(&self) -> (u64, u64) {
        let l = &self.properties.limits;
        (
            l.min_uniform_buffer_offset_alignment.max(1),
            l.min_storage_buffer_offset_alignment.max(1),
        )
    }

    /// Nanoseconds per timestamp tick (timestampPeriod).
    pub(crate) fn timestamp_period_ns(&self) -> f64 {
        f64::from(self.properties.limits.timestamp_period)
    }

    /// The sample counts the framebuffer offers for both color and depth attachments
    /// (framebufferColorSampleCounts and framebufferDepthSampleCounts together).
    pub(crate) fn framebuffer_sample_counts(&self) -> vk::SampleCountFlags {
        let l = &self.properties.limits;
        l.framebuffer_color_sample_counts & l.framebuffer_depth_sample_counts
    }

    /// The limits renderers on this context fit their work to: the device's, or lower ones a
    /// test set with `lower_limits`.
    #[doc(hidden)]
    pub fn limits(&self) -> DeviceLimits {
        *self.limits.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Testing aid: lower the limits renderers made from now on fit to, so that a small scene
    /// is sliced and chunked as a huge one would be. `lower` edits a copy of the current
    /// limits; each field keeps the smaller of the two values, so no limit is ever raised
    /// above what the device allows.
    #[doc(hidden)]
    pub fn lower_limits(&self, lower: impl FnOnce(&mut DeviceLimits)) {
        let mut limits = self.limits.lock().unwrap_or_else(|p| p.into_inner());
        let mut asked = *limits;
        lower(&mut asked);
        *limits = limits.min(asked);
    }
}
