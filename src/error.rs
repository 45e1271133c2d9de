//! The library's one error type. Every message names what went wrong and, where it can, the fix.

use std::path::PathBuf;

use crate::escape::shown;

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: cannot read: {source}", shown(path))]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: cannot write: {source}", shown(path))]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    /// An input file that is not read: a folder, pipe or device, or larger than its limit.
    #[error("{}: {message}", shown(path))]
    Input { path: PathBuf, message: String },
    /// A scene file that parsed but holds a bad value, or did not parse.
    #[error("{}: {field}: {message}", shown(file))]
    Scene {
        file: PathBuf,
        field: String,
        message: String,
    },
    /// An OBJ/MTL file that cannot be used.
    #[error("{}: {message}", shown(path))]
    Mesh { path: PathBuf, message: String },
    #[error("image encoding failed for {}: {message}", shown(path))]
    Image { path: PathBuf, message: String },
    /// Vulkan is not usable here: the message says which package to install.
    #[error("{0}")]
    Setup(String),
    #[error("Vulkan call {call} failed: {result}")]
    Vulkan {
        call: &'static str,
        result: ash::vk::Result,
    },
    #[error("GPU memory allocation failed: {0}")]
    Allocation(#[from] gpu_allocator::AllocationError),
    /// The device cannot render what the scene asks. `setting` names the scene field or option
    /// that asks; the message says what the device allows and how to fit.
    #[error("{message}")]
    DeviceLimit {
        setting: &'static str,
        message: String,
    },
    /// A failure in one job of a jobs file, named by its index.
    #[error("{}: jobs[{job}]: {source}", shown(file))]
    Job {
        file: PathBuf,
        job: usize,
        source: Box<Error>,
    },
    /// The validation layer reported messages while rendering `what`, which was not written
    /// (`ValidationReport::ensure_clean`, the one refusal every caller gives).
    #[error(
        "validation layer reported {errors} error(s) and {warnings} warning(s) rendering {what}; nothing was written:\n{}",
        messages.join("\n")
    )]
    Validation {
        what: String,
        errors: u32,
        warnings: u32,
        messages: Vec<String>,
    },
    /// A job that would need more memory than its budget (`--max-memory`): the message gives
    /// the estimate by part, the budget and what to lower.
    #[error("{message}")]
    Budget {
        need: u64,
        budget: u64,
        message: String,
    },
    /// An output name that cannot be written with the options given.
    #[error("{}: {message}", shown(path))]
    Output { path: PathBuf, message: String },
    /// A renderer asked for what it was not built for (the caller's mistake, not the input's).
    #[error("{0}")]
    Usage(String),
    /// The progress log (standard output, for the binaries) could not be written: a closed
    /// pipe or a full device.
    #[error("cannot write the progress log: {source}")]
    Log { source: std::io::Error },
    /// The GPU stopped answering.
    #[error("the GPU did not finish a frame within {seconds} s: the device may be lost")]
    DeviceLost { seconds: u64 },
    /// Something the code guarantees did not hold (build.rs's SPIR-V, memory that must be
    /// host-visible): a bug to report, not bad input.
    #[error("internal error: {0}")]
    Internal(String),
}

/// Attach the name of the failing call to a raw Vulkan result.
pub(crate) trait VkContext<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkContext<T> for std::result::Result<T, ash::vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Vulkan { call, result })
    }
}
