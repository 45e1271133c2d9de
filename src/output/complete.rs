//! Whether an existing output is a whole image: what `render --batch` checks before it skips
//! one. Decoded completely, in the format its name asks for, and of the size the job renders; a
//! 0-byte, truncated, corrupt or other-sized file is not done.

use std::path::Path;

use super::{decode_pfm, ImageFormat};

/// What is at an output's name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Existing {
    Missing,
    /// A whole image of the expected size.
    Complete,
    /// Something else; why.
    Incomplete(String),
}

/// Check the file at `path` (a regular file or a new name: see `target::resolve`) against a
/// `width`×`height` image as `format`.
pub fn existing(path: &Path, format: ImageFormat, width: u32, height: u32) -> Existing {
    let bytes = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Existing::Missing,
        Err(e) => return Existing::Incomplete(format!("cannot be read: {e}")),
    };
    if bytes.is_empty() {
        return Existing::Incomplete("is empty".into());
    }
    let size = match format {
        ImageFormat::Pfm => decode_pfm(&bytes).map(|f| (f.width, f.height)),
        _ => {
            let kind = match format {
                ImageFormat::Exr => image::ImageFormat::OpenExr,
                _ => image::ImageFormat::Png,
            };
            image::load_from_memory_with_format(&bytes, kind)
                .map(|i| (i.width(), i.height()))
                .map_err(|e| e.to_string())
        }
    };
    match size {
        Ok(s) if s == (width, height) => Existing::Complete,
        Ok((w, h)) => Existing::Incomplete(format!("is {w}×{h}, not {width}×{height}")),
        Err(e) => Existing::Incomplete(format!("does not decode as {}: {e}", format.extension())),
    }
}
