//! The library's one error type. Every message names what went wrong and, where it can, the fix.

use std::path::PathBuf;

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A scene file that parsed but holds a bad value, or did not parse.
    #[error("{}: {field}: {message}", file.display())]
    Scene {
        file: PathBuf,
        field: String,
        message: String,
    },
    /// An OBJ/MTL file that cannot be used.
    #[error("{}: {message}", path.display())]
    Mesh { path: PathBuf, message: String },
    #[error("image encoding failed for {}: {message}", path.display())]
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
    #[error("{0}")]
    Invalid(String),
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
