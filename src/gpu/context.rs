//! The Vulkan context: loader, instance, validation messenger, physical device, device, queue.
//! One `Context` owns them all and destroys them last, in reverse order of creation.

use std::ffi::{c_void, CStr};
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use super::limits::DeviceLimits;
use super::owned::Steps;
use crate::error::{Error, Result, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Environment variable that turns validation on, as `--validate` does.
pub const VALIDATE_ENV: &str = "VKSHADE_VALIDATE";
/// Environment variable that adds GPU-assisted validation.
pub const GPU_AV_ENV: &str = "VKSHADE_GPU_AV";

#[derive(Debug, Clone, Default)]
pub struct ContextOptions {
    /// Enable VK_LAYER_KHRONOS_validation with synchronization and best-practices validation.
    pub validate: bool,
    /// Pick the first device whose name contains this (case-insensitive).
    pub device_name: Option<String>,
    /// With `validate`, also GPU-assisted validation (shader instrumentation; slower).
    pub gpu_assisted: bool,
}

impl ContextOptions {
    /// Validation is on when asked for or when `VKSHADE_VALIDATE` is set to anything but 0;
    /// `VKSHADE_GPU_AV=1` adds GPU-assisted validation.
    pub fn validate_from_env(mut self) -> Self {
        let set = |name: &str| std::env::var(name).is_ok_and(|v| !v.is_empty() && v != "0");
        if set(VALIDATE_ENV) {
            self.validate = true;
        }
        if set(GPU_AV_ENV) {
            self.validate = true;
            self.gpu_assisted = true;
        }
        self
    }
}

/// What the validation layer said: counts by severity and every message's text.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ValidationReport {
    /// Messages listed in `FILTERED_MESSAGES`: counted, not failures.
    pub filtered: u32,
    pub errors: u32,
    pub warnings: u32,
    pub infos: u32,
    pub messages: Vec<String>,
}

impl ValidationReport {
    pub fn is_clean(&self) -> bool {
        self.errors == 0 && self.warnings == 0
    }

    /// Ok where clean; else the refusal that keeps what was rendered under the messages from
    /// being written (`what`: the images, as a message names them).
    pub fn ensure_clean(&self, what: &str) -> crate::error::Result<()> {
        if self.is_clean() {
            return Ok(());
        }
        Err(crate::error::Error::Validation {
            what: what.to_string(),
            errors: self.errors,
            warnings: self.warnings,
            messages: self.messages.clone(),
        })
    }
}

/// Validation messages that are expected and ignored, by message id, with the reason. Every
/// other warning or error fails a validating run.
pub const FILTERED_MESSAGES: [(&str, &str); 1] = [(
    "UNASSIGNED-BestPractices-vkCreateInstance-specialuse-extension-debugging",
    "VK_EXT_debug_utils and VK_EXT_validation_features are debugging extensions; vkshade enables \
     them only when validation is asked for, which is their purpose",
)];

/// Reads the validation log, also after the context is dropped (see
/// `Context::validation_watch`).
#[derive(Clone)]
pub struct ValidationWatch(Arc<ValidationLog>);

impl ValidationWatch {
    pub fn report(&self) -> ValidationReport {
        self.0.report()
    }
}

#[derive(Default)]
struct ValidationLog {
    filtered: AtomicU32,
    errors: AtomicU32,
    warnings: AtomicU32,
    infos: AtomicU32,
    messages: Mutex<Vec<String>>,
}

impl ValidationLog {
    fn report(&self) -> ValidationReport {
        ValidationReport {
            filtered: self.filtered.load(Ordering::Relaxed),
            errors: self.errors.load(Ordering::Relaxed),
            warnings: self.warnings.load(Ordering::Relaxed),
            infos: self.infos.load(Ordering::Relaxed),
            messages: self.messages.lock().map(|m| m.clone()).unwrap_or_default(),
        }
    }
}

/// Called by the layer on any thread. Never panics: a poisoned lock only loses the text.
unsafe extern "system" fn on_validation_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // The layer calls this only while the instance or messenger lives, and the ValidationLog
    // (`Context::new`'s `log`, then `Context::log`) outlives both (`Context::drop`).
    // SAFETY: `user` is `Arc::as_ptr` of that live ValidationLog (`messenger_info`).
    let log = unsafe { &*(user as *const ValidationLog) };
    // SAFETY: the layer passes callback data that is valid for the duration of this call, or
    // null (then `as_ref` gives None); the reference does not leave this function.
    let data = unsafe { data.as_ref() };
    let id = data
        .filter(|d| !d.p_message_id_name.is_null())
        .map(|d| {
            // SAFETY: checked non-null above; the spec makes a non-null pMessageIdName a
            // null-terminated string that lives as long as `data`, and it is copied out here.
            unsafe { CStr::from_ptr(d.p_message_id_name) }
                .to_string_lossy()
                .into_owned()
        })
        .unwrap_or_default();
    if FILTERED_MESSAGES
        .iter()
        .any(|(filtered, _)| *filtered == id)
    {
        log.filtered.fetch_add(1, Ordering::Relaxed);
        return vk::FALSE;
    }
    let counter = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        &log.errors
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        &log.warnings
    } else {
        &log.infos
    };
    counter.fetch_add(1, Ordering::Relaxed);
    let text = data
        .filter(|d| !d.p_message.is_null())
        .map(|d| {
            // SAFETY: checked non-null above; pMessage is a null-terminated string that lives
            // as long as `data`, and it is copied out here.
            unsafe { CStr::from_ptr(d.p_message) }
                .to_string_lossy()
                .into_owned()
        })
        .unwrap_or_default();
    if let Ok(mut messages) = log.messages.lock() {
        messages.push(format!("[{severity:?}] {text}"));
    }
    vk::FALSE
}

pub struct Context {
    _entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    log: Arc<ValidationLog>,
    pub(crate) physical: vk::PhysicalDevice,
    pub(crate) properties: vk::PhysicalDeviceProperties,
    pub(crate) device: ash::Device,
    pub(crate) queue: vk::Queue,
    pub(crate) queue_family: u32,
    /// Bits of a timestamp that are valid on our queue (0: no timestamps).
    pub(crate) timestamp_valid_bits: u32,
    validating: bool,
    /// The device's memory allocator (gpu-allocator), shared by its renderers; dropped before
    /// the device.
    allocator: ManuallyDrop<Mutex<Allocator>>,
    /// Live objects and injected failures (src/gpu/owned.rs).
    pub(crate) steps: Steps,
    /// What renderers fit their work to (src/gpu/limits.rs; tests may lower them).
    pub(crate) limits: Mutex<DeviceLimits>,
}

impl Context {
    /// The device's allocator, for one allocation or free. A panic while it was held leaves
    /// its bookkeeping intact (gpu-allocator updates it before returning), so a poisoned lock
    /// is taken over rather than propagated.
    pub(crate) fn allocator(&self) -> MutexGuard<'_, Allocator> {
        self.allocator
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Live allocations on this device, across its renderers.
    pub fn allocation_count(&self) -> usize {
        self.allocator().generate_report().allocations.len()
    }

    pub fn new(options: &ContextOptions) -> Result<Self> {
        // `entry` keeps libvulkan loaded: it ends in `Context::_entry`, dropped after the
        // instance and device (on an error return it is the first local, so dropped last).
        // SAFETY: loads the system's libvulkan and its entry points, kept alive as above.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| {
            Error::Setup(format!(
                "cannot load the Vulkan loader ({e}): install it (Debian/Ubuntu: apt-get install \
                 libvulkan1 mesa-vulkan-drivers)"
            ))
        })?;
        let log = Arc::new(ValidationLog::default());
        let validate = options.validate;
        if validate {
            require_validation_layer(&entry)?;
        }

        let app = vk::ApplicationInfo::default()
            .application_name(c"vkshade")
            .api_version(vk::API_VERSION_1_2);
        let layers = [VALIDATION_LAYER.as_ptr()];
        let extensions = [
            ash::ext::debug_utils::NAME.as_ptr(),
            ash::ext::validation_features::NAME.as_ptr(),
        ];
        let mut enabled_features = vec![
            vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION,
            vk::ValidationFeatureEnableEXT::BEST_PRACTICES,
        ];
        if options.gpu_assisted {
            // Instruments shaders to check buffer accesses on the GPU: slower, so opt-in.
            enabled_features.push(vk::ValidationFeatureEnableEXT::GPU_ASSISTED);
        }
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_features);
        let mut chained_messenger = messenger_info(&log);
        let mut info = vk::InstanceCreateInfo::default().application_info(&app);
        if validate {
            // Chained into instance creation so creation and destruction are checked too.
            info = info
                .enabled_layer_names(&layers)
                .enabled_extension_names(&extensions)
                .push_next(&mut features)
                .push_next(&mut chained_messenger);
        }
        // `info` points at `app`, `layers`, `extensions`, `features` and `chained_messenger`;
        // the chained messenger writes into `log`, which outlives the instance.
        // SAFETY: every pointer in `info` is a local that outlives the call.
        let made = unsafe { entry.create_instance(&info, None) };
        let instance = made.map_err(|result| match result {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::Setup(
                "no Vulkan driver found: install one (Debian/Ubuntu: apt-get install \
                 mesa-vulkan-drivers, which provides the CPU driver lavapipe)"
                    .into(),
            ),
            result => Error::Vulkan {
                call: "vkCreateInstance",
                result,
            },
        })?;

        let debug = if validate {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            // Its user data `log` outlives the messenger, which `Context::drop` (or `Partial` on
            // an error path) destroys before the instance.
            let info = messenger_info(&log);
            // SAFETY: `instance` was created just above and is live; `info` outlives the call.
            let messenger = unsafe { loader.create_debug_utils_messenger(&info, None) };
            match messenger {
                Ok(m) => Some((loader, m)),
                Err(e) => {
                    // SAFETY: `instance` was created above, nothing has been created from it
                    // (the messenger failed), and it is not used after this return.
                    unsafe { instance.destroy_instance(None) };
                    return Err(Error::Vulkan {
                        call: "vkCreateDebugUtilsMessengerEXT",
                        result: e,
                    });
                }
            }
        } else {
            None
        };

        let mut partial = Partial {
            instance: Some(instance.clone()),
            debug: debug.clone(),
        };
        let (physical, queue_family) = pick_device(&instance, options.device_name.as_deref())?;
        // SAFETY: `pick_device` enumerated `physical` from `instance`, which is live until this
        // function returns (`partial` destroys it only on an error return).
        let properties = unsafe { instance.get_physical_device_properties(physical) };
        let limits = DeviceLimits::query(&instance, physical, &properties);
        // SAFETY: as above, `physical` was enumerated from the live `instance`; the query returns
        // an owned Vec.
        let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
        let timestamp_valid_bits = families[queue_family as usize].timestamp_valid_bits;

        let priorities = [1.0];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let device_info = vk::DeviceCreateInfo::default().queue_create_infos(&queue_info);
        // `physical` comes from the live `instance`, and `queue_family` is one of its graphics
        // families (`pick_device`).
        // SAFETY: `device_info` points at `queue_info` and `priorities`, which outlive the call.
        let made = unsafe { instance.create_device(physical, &device_info, None) };
        let device = made.vk("vkCreateDevice")?;
        // SAFETY: `device` was just created with one queue of `queue_family` (`queue_info`), so
        // queue 0 of that family exists; the handle is used only while `device` lives.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        // One allocator for the device, shared by every renderer on it.
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: `device` was created above and nothing has been created from it
                // (`Allocator::new` failed, so it holds no memory); it is not used after this
                // return, and `partial` then destroys the instance after it.
                unsafe { device.destroy_device(None) };
                return Err(e.into()); // `partial` destroys the instance
            }
        };
        partial.instance = None;
        partial.debug = None;

        Ok(Context {
            _entry: entry,
            instance,
            debug,
            log,
            physical,
            properties,
            device,
            queue,
            queue_family,
            timestamp_valid_bits,
            validating: validate,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            steps: Steps::default(),
            limits: Mutex::new(limits),
        })
    }

    pub fn device_name(&self) -> String {
        device_name(&self.properties)
    }

    /// The driver's name and version string (e.g. "llvmpipe", "Mesa 22.3.6 (LLVM 15.0.6)").
    pub fn driver_info(&self) -> (String, String) {
        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut props = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
        // SAFETY: `self.physical` was enumerated from `self.instance`, live as long as `self`;
        // vkGetPhysicalDeviceProperties2 is core in the instance's Vulkan 1.2, and `props` chains
        // only `driver`, a local that outlives the call.
        unsafe {
            self.instance
                .get_physical_device_properties2(self.physical, &mut props)
        };
        let text = |s: Result<&std::ffi::CStr, _>| {
            s.map(|c| c.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        (
            text(driver.driver_name_as_c_str()),
            text(driver.driver_info_as_c_str()),
        )
    }

    pub fn is_validating(&self) -> bool {
        self.validating
    }

    /// Size of the device's largest memory heap, in bytes.
    pub fn largest_heap_bytes(&self) -> u64 {
        // SAFETY: `self.physical` was enumerated from `self.instance`, live as long as `self`;
        // the query returns the properties by value.
        let memory = unsafe {
            self.instance
                .get_physical_device_memory_properties(self.physical)
        };
        memory.memory_heaps[..memory.memory_heap_count as usize]
            .iter()
            .map(|h| h.size)
            .max()
            .unwrap_or(0)
    }

    /// Largest width or height of an image this device can render.
    pub fn max_image_side(&self) -> u32 {
        self.limits().image_side
    }

    /// Makes one deliberately invalid call (a zero-sized buffer), so tests can prove that the
    /// layer's messages reach `validation_report`. Not for other use.
    #[doc(hidden)]
    pub fn provoke_validation_error(&self) {
        let info = vk::BufferCreateInfo::default()
            .size(0)
            .usage(vk::BufferUsageFlags::UNIFORM_BUFFER);
        // SAFETY: invalid on purpose (VUID-VkBufferCreateInfo-size-00912) but harmless: drivers
        // accept it; `self.device` is live as long as `self`, and `info` outlives the call.
        let created = unsafe { self.device.create_buffer(&info, None) };
        if let Ok(buffer) = created {
            // SAFETY: `buffer` was just created from `self.device`, is bound to no memory, was
            // never used by the GPU, and is not used after this call.
            unsafe { self.device.destroy_buffer(buffer, None) };
        }
    }

    /// Everything the validation layer has said so far.
    pub fn validation_report(&self) -> ValidationReport {
        self.log.report()
    }

    /// A handle on the validation log that outlives the context: the layer reports objects
    /// left undestroyed when the device is destroyed, in `Drop`, after any report taken from
    /// the context itself.
    pub fn validation_watch(&self) -> ValidationWatch {
        ValidationWatch(Arc::clone(&self.log))
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // Every object made from the device (an `Owned`, `Buffer`, `Image` or `Renderer`)
        // borrows this Context, so all of them are already dropped: wait for the queue, then
        // destroy in reverse order of creation.
        // SAFETY: the device is live (destroyed only below), and `&mut self` means no renderer
        // is left to use its queue while we wait.
        let _ = unsafe { self.device.device_wait_idle() };
        // Every allocation was freed by its `Memory`; the allocator's memory blocks go before the
        // device that owns them.
        // SAFETY: dropped exactly once, here; nothing can call `allocator()` afterwards, since
        // `self` is being dropped and no borrower of it is left.
        unsafe { ManuallyDrop::drop(&mut self.allocator) };
        // SAFETY: every child object was destroyed by its owner (see above), the allocator has
        // just freed its device memory, and the wait above left the queue idle; the device is
        // not used after this.
        unsafe { self.device.destroy_device(None) };
        if let Some((loader, messenger)) = self.debug.take() {
            // SAFETY: `messenger` was made by `loader` from `self.instance`, which is still live;
            // taken out of `self.debug`, so it is destroyed once.
            unsafe { loader.destroy_debug_utils_messenger(messenger, None) };
        }
        // SAFETY: its children (the device and the messenger) are destroyed above; the chained
        // messenger still reports into `self.log`, a field that drops only after this body.
        unsafe { self.instance.destroy_instance(None) };
    }
}

/// Cleans up the instance if device selection fails part-way through `Context::new`.
struct Partial {
    instance: Option<ash::Instance>,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
}

impl Drop for Partial {
    fn drop(&mut self) {
        // Both are None once `Context::new` succeeds: it then hands the handles to the Context.
        if let Some((loader, messenger)) = self.debug.take() {
            // SAFETY: an error return of `Context::new`: `messenger` was made by `loader` from
            // the instance below, which is still live; taken out of `self.debug`, so destroyed
            // once.
            unsafe { loader.destroy_debug_utils_messenger(messenger, None) };
        }
        if let Some(instance) = self.instance.take() {
            // An error return of `Context::new`: the device was destroyed before this or never
            // made; the chained messenger's log is a local declared before `partial`.
            // SAFETY: nothing made from `instance` is left (the messenger went just above).
            unsafe { instance.destroy_instance(None) };
        }
    }
}

/// Warnings and errors of every type go to `on_validation_message`, which writes into `log`.
fn messenger_info(log: &Arc<ValidationLog>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_validation_message))
        .user_data(Arc::as_ptr(log) as *mut c_void)
}

fn require_validation_layer(entry: &ash::Entry) -> Result<()> {
    // SAFETY: `entry` holds the loaded Vulkan library for the whole call; the query takes no
    // handle and returns an owned Vec.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }
        .vk("vkEnumerateInstanceLayerProperties")?;
    let found = layers
        .iter()
        .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
    if found {
        Ok(())
    } else {
        Err(Error::Setup(
            "validation was asked for, but VK_LAYER_KHRONOS_validation is not installed: install it \
             (Debian/Ubuntu: apt-get install vulkan-validationlayers)"
                .into(),
        ))
    }
}

fn device_name(p: &vk::PhysicalDeviceProperties) -> String {
    p.device_name_as_c_str()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|_| "unnamed device".into())
}

/// A GPU if there is one (discrete before integrated), else the CPU device (lavapipe),
/// or the first whose name contains `wanted`.
fn pick_device(
    instance: &ash::Instance,
    wanted: Option<&str>,
) -> Result<(vk::PhysicalDevice, u32)> {
    // SAFETY: `instance` is the live instance `Context::new` just created (destroyed by its
    // `Partial` only after this returns); the query returns an owned Vec.
    let devices =
        unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
    let mut candidates = Vec::new();
    for &device in &devices {
        // SAFETY: `device` was enumerated from the live `instance` just above.
        let props = unsafe { instance.get_physical_device_properties(device) };
        // SAFETY: as above; the query returns an owned Vec.
        let families = unsafe { instance.get_physical_device_queue_family_properties(device) };
        if let Some(family) = families
            .iter()
            .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        {
            candidates.push((device, family as u32, props));
        }
    }
    if candidates.is_empty() {
        return Err(Error::Setup(
            "no Vulkan device with a graphics queue: install a driver (Debian/Ubuntu: apt-get install \
             mesa-vulkan-drivers, which provides the CPU driver lavapipe)"
                .into(),
        ));
    }
    let rank = |t: vk::PhysicalDeviceType| match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    };
    let chosen = match wanted {
        Some(name) => {
            let lower = name.to_lowercase();
            candidates
                .iter()
                .find(|(_, _, p)| device_name(p).to_lowercase().contains(&lower))
                .ok_or_else(|| {
                    let names: Vec<_> = candidates.iter().map(|(_, _, p)| device_name(p)).collect();
                    Error::Setup(format!(
                        "no Vulkan device named like {name:?}; found: {}",
                        names.join(", ")
                    ))
                })?
        }
        None => candidates
            .iter()
            .min_by_key(|(_, _, p)| rank(p.device_type))
            .expect("candidates is not empty: checked above"),
    };
    Ok((chosen.0, chosen.1))
}
