//! Reading the user's input files: regular files only, bounded in size, and their names
//! escaped wherever a message shows them.

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};
use crate::size;

/// Largest scene file: hand-written scenes are kilobytes; meshes belong in OBJ files.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;
/// Largest jobs file: room for about a hundred thousand jobs or keyframes.
pub const MAX_JOBS_BYTES: u64 = 16 << 20;
/// Largest MTL file.
pub const MAX_MTL_BYTES: u64 = 16 << 20;
/// Largest OBJ file: about 50 million triangles as text; it is held in memory while parsed.
pub const MAX_OBJ_BYTES: u64 = 4 << 30;

pub use crate::escape::{escaped, shown};

/// Why `path` cannot be read as a file, or None for a regular file (links followed). Checked
/// before opening: opening a FIFO waits for a writer, and a device never ends.
fn not_regular(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_char_device() {
            return Some("a character device");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some(if t.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    })
}

/// The text of the file `path`, `what` (e.g. "a scene file") of at most `limit` bytes. A
/// folder, pipe or device, a larger file and text that is not UTF-8 are errors naming the
/// file; `fix` says what to do about a file over the limit.
pub fn read_text(path: &Path, what: &str, limit: u64, fix: &str) -> Result<String> {
    text(path, what, read_bytes(path, what, limit, fix)?)
}

/// As [`read_text`], the bytes as they are (the mesh cache hashes them before any parse).
pub fn read_bytes(path: &Path, what: &str, limit: u64, fix: &str) -> Result<Vec<u8>> {
    let (file, len) = open(path, what, limit, fix)?;
    let mut bytes = Vec::with_capacity(len as usize);
    // A file that grows while read is cut at one byte past the limit, and refused.
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|source| read_error(path, source))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, what, limit, fix, bytes.len() as u64));
    }
    Ok(bytes)
}

/// As [`read_bytes`], handing the bytes to `each` a piece at a time instead of holding them
/// (hashing a large file this way skips faulting in a buffer its size); the number read.
pub fn read_pieces(
    path: &Path,
    what: &str,
    limit: u64,
    fix: &str,
    mut each: impl FnMut(&[u8]),
) -> Result<u64> {
    let (file, _) = open(path, what, limit, fix)?;
    let mut file = file.take(limit + 1);
    let mut buffer = vec![0; 1 << 20];
    let mut total = 0u64;
    loop {
        let n = match file.read(&mut buffer) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(source) => return Err(read_error(path, source)),
        };
        total += n as u64;
        if total > limit {
            return Err(too_large(path, what, limit, fix, total));
        }
        each(&buffer[..n]);
    }
    Ok(total)
}

fn read_error(path: &Path, source: std::io::Error) -> Error {
    Error::Read {
        path: path.to_path_buf(),
        source,
    }
}

fn too_large(path: &Path, what: &str, limit: u64, fix: &str, bytes: u64) -> Error {
    Error::Input {
        path: path.to_path_buf(),
        message: format!(
            "is {} ({bytes} bytes), over the {} limit for {what}: {fix}",
            size::format(bytes),
            size::format(limit)
        ),
    }
}

/// The regular file `path`, opened, and its length, within `limit`.
fn open(path: &Path, what: &str, limit: u64, fix: &str) -> Result<(std::fs::File, u64)> {
    let kind_error = |kind: &str| Error::Input {
        path: path.to_path_buf(),
        message: format!(
            "is {kind}, not a regular file: give the path of {what} (a pipe or device \
             would be read without end)"
        ),
    };
    let meta = std::fs::metadata(path).map_err(|e| read_error(path, e))?;
    if let Some(kind) = not_regular(&meta) {
        return Err(kind_error(kind));
    }
    let file = std::fs::File::open(path).map_err(|e| read_error(path, e))?;
    // Checked again on the opened file: the name may have been replaced in between.
    let meta = file.metadata().map_err(|e| read_error(path, e))?;
    if let Some(kind) = not_regular(&meta) {
        return Err(kind_error(kind));
    }
    if meta.len() > limit {
        return Err(too_large(path, what, limit, fix, meta.len()));
    }
    Ok((file, meta.len()))
}

/// `bytes` read from `path` (`what`, as [`read_text`] names it) as UTF-8 text, without a
/// byte-order mark.
pub fn text(path: &Path, what: &str, bytes: Vec<u8>) -> Result<String> {
    let refuse = |message: String| Error::Input {
        path: path.to_path_buf(),
        message,
    };
    match String::from_utf8(bytes) {
        // A byte-order mark is not part of the text (editors on Windows write one).
        Ok(text) => Ok(match text.strip_prefix('\u{feff}') {
            Some(rest) => rest.to_owned(),
            None => text,
        }),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
            Err(refuse(format!(
                "line {line}: is not UTF-8 text (byte {at}): save {what} as UTF-8 (or ASCII)"
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shown_escapes_control_characters() {
        let name = Path::new("a\nb\u{1b}[31mc\td.toml");
        assert_eq!(shown(name), "a\\nb\\u{1b}[31mc\\td.toml");
        assert_eq!(shown(Path::new("plain/ü.obj")), "plain/ü.obj");
    }
}
