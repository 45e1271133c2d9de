//! Vulkan objects that destroy themselves. Every object the renderer makes is created through
//! `Context::create`, which hands it back as an `Owned` tied to the context: dropping it
//! destroys it, so a `?` half-way through building a renderer leaves nothing behind.
//!
//! Every fallible creation step also passes through `Context::call`, one place where tests can
//! make the n-th step fail (`Context::fail_nth_step`) and count what is still alive
//! (`Context::live_objects`): tests/teardown.rs.

use std::sync::atomic::{AtomicUsize, Ordering};

use ash::vk;

use super::context::Context;
use crate::error::{Error, Result};

/// A Vulkan handle that can be destroyed on its own (objects allocated from a pool, like
/// descriptor sets and command buffers, go with their pool instead).
pub trait Destroy: Copy {
    /// # Safety
    /// The handle was created from `device`, and the GPU no longer uses it.
    unsafe fn destroy(self, device: &ash::Device);
}

macro_rules! destroy_with {
    ($($handle:ty => $destroy:ident,)*) => {$(
        impl Destroy for $handle {
            unsafe fn destroy(self, device: &ash::Device) {
                // SAFETY: the caller promises (the trait's contract) that `self` was created
                // from `device` and the GPU no longer uses it; `self` is a copy the caller
                // does not use again (`Owned::drop` is the one caller).
                unsafe { device.$destroy(self, None) }
            }
        }
    )*};
}

destroy_with! {
    vk::Buffer => destroy_buffer,
    vk::Image => destroy_image,
    vk::ImageView => destroy_image_view,
    vk::RenderPass => destroy_render_pass,
    vk::Framebuffer => destroy_framebuffer,
    vk::DescriptorSetLayout => destroy_descriptor_set_layout,
    vk::DescriptorPool => destroy_descriptor_pool,
    vk::PipelineLayout => destroy_pipeline_layout,
    vk::ShaderModule => destroy_shader_module,
    vk::Pipeline => destroy_pipeline,
    vk::CommandPool => destroy_command_pool,
    vk::Fence => destroy_fence,
    vk::QueryPool => destroy_query_pool,
}

/// A live Vulkan object and the context it belongs to; destroyed when dropped.
pub struct Owned<'c, T: Destroy> {
    ctx: &'c Context,
    handle: T,
}

impl<T: Destroy> Owned<'_, T> {
    /// The raw handle, for recording and for creating what depends on it.
    pub fn raw(&self) -> T {
        self.handle
    }
}

impl<T: Destroy> Drop for Owned<'_, T> {
    fn drop(&mut self) {
        // The GPU is done with it: `Renderer::drop` waits for the device to be idle before its
        // parts drop, and parts dropped by a `?` in `Renderer::with_plan` were never submitted.
        // SAFETY: `handle` came from `self.ctx.device`; this `Owned`, its only owner, drops once.
        unsafe { self.handle.destroy(&self.ctx.device) };
        self.ctx.steps.live.fetch_sub(1, Ordering::Relaxed);
    }
}

/// The context's count of creation steps and live objects, for fault-injection tests.
#[derive(Default)]
pub(crate) struct Steps {
    /// Steps left before the one that fails (0: none is set to fail).
    fail_in: AtomicUsize,
    /// Objects made by `Context::create` and not yet dropped.
    live: AtomicUsize,
}

impl Context {
    /// Run one fallible Vulkan step of building something (a create, allocate or bind call),
    /// named `call` in its error.
    pub(crate) fn call<T>(
        &self,
        call: &'static str,
        step: impl FnOnce(&ash::Device) -> ash::prelude::VkResult<T>,
    ) -> Result<T> {
        self.injected_failure(call)?;
        step(&self.device).map_err(|result| Error::Vulkan { call, result })
    }

    /// Create one Vulkan object with `create` and own it.
    pub(crate) fn create<T: Destroy>(
        &self,
        call: &'static str,
        create: impl FnOnce(&ash::Device) -> ash::prelude::VkResult<T>,
    ) -> Result<Owned<'_, T>> {
        let handle = self.call(call, create)?;
        Ok(self.own(handle))
    }

    /// Take ownership of a handle made by a call that creates several (pipelines).
    pub(crate) fn own<T: Destroy>(&self, handle: T) -> Owned<'_, T> {
        self.steps.live.fetch_add(1, Ordering::Relaxed);
        Owned { ctx: self, handle }
    }

    /// Fails with the out-of-memory error a driver would give if this step is the one
    /// `fail_nth_step` chose.
    pub(crate) fn injected_failure(&self, call: &'static str) -> Result<()> {
        let counted = self
            .steps
            .fail_in
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| n.checked_sub(1));
        match counted {
            Ok(1) => Err(Error::Vulkan {
                call,
                result: vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
            }),
            _ => Ok(()),
        }
    }

    /// Testing aid: make the `n`-th creation step from now (1 is the next one) fail as a driver
    /// out of device memory would; 0 turns it off. Steps are object creations, memory
    /// allocations and bindings.
    #[doc(hidden)]
    pub fn fail_nth_step(&self, n: usize) {
        self.steps.fail_in.store(n, Ordering::Relaxed);
    }

    /// Testing aid: whether the step chosen by `fail_nth_step` is still to come.
    #[doc(hidden)]
    pub fn failure_pending(&self) -> bool {
        self.steps.fail_in.load(Ordering::Relaxed) > 0
    }

    /// Vulkan objects made through this context (by renderers) that are still alive.
    pub fn live_objects(&self) -> usize {
        self.steps.live.load(Ordering::Relaxed)
    }
}
