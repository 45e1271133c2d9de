//! The temporary files of writes in flight, listed so that a signal handler can remove them
//! (`abandon_writes`) before the process exits. The library installs no handler itself: a
//! library user's process keeps its own signal disposition; `render` installs one.

use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use tempfile::TempPath;

/// Every temporary file this process has made and not yet renamed or removed.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The list, held while a temporary file is created and listed, or renamed and unlisted, so a
/// handler never sees half of either.
pub(crate) fn lock() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while listing leaves the list itself consistent (push and retain).
    IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner())
}

/// Remove every temporary file of a write in flight, and block every write from now on (the
/// list stays locked): for a signal handler, on its way to exiting the process. Files already
/// renamed into place stay; a set being renamed finishes (or is put back) first.
pub fn abandon_writes() {
    let list = lock();
    for path in list.iter() {
        let _ = std::fs::remove_file(path);
    }
    // Never unlocked: a write that comes later waits here until the process exits.
    std::mem::forget(list);
}

/// A temporary file beside its target, listed while it exists; dropped, it is removed.
pub(crate) struct Temporary(Option<TempPath>);

impl Temporary {
    /// A new, empty temporary file beside `target` (`.NAME.XXXXXX.tmp`), and its open file.
    /// Created with the ordinary mode (0666 less the umask, as any new file), since it becomes
    /// the output.
    pub fn create(target: &Path) -> io::Result<(Temporary, File)> {
        let mut list = lock();
        let (file, path) = beside(target, |p| {
            std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(p)
        })?
        .into_parts();
        list.push(path.to_path_buf());
        Ok((Temporary(Some(path)), file))
    }

    /// The old contents of `existing`, beside it: a hard link, or a copy where the file system
    /// has none (or refuses one).
    pub fn backup(existing: &Path) -> io::Result<Temporary> {
        let mut list = lock();
        let path = beside(existing, |p| match std::fs::hard_link(existing, p) {
            Err(e) if e.kind() != io::ErrorKind::AlreadyExists => copy_new(existing, p),
            done => done,
        })?
        .into_temp_path();
        list.push(path.to_path_buf());
        Ok(Temporary(Some(path)))
    }

    pub fn path(&self) -> &Path {
        self.0.as_deref().unwrap_or(Path::new(""))
    }

    /// Rename over `target`; `list` is the held lock.
    pub fn rename_to(&mut self, target: &Path, list: &mut Vec<PathBuf>) -> io::Result<()> {
        std::fs::rename(self.path(), target)?;
        self.forget(list);
        Ok(())
    }

    /// Remove now; `list` is the held lock.
    pub fn remove(&mut self, list: &mut Vec<PathBuf>) {
        if self.0.is_some() {
            let _ = std::fs::remove_file(self.path());
            self.forget(list);
        }
    }

    /// Leave the file where it is, for good (a signal no longer removes it); its name.
    pub fn keep(&mut self, list: &mut Vec<PathBuf>) -> PathBuf {
        let path = self.path().to_path_buf();
        self.forget(list);
        path
    }

    fn forget(&mut self, list: &mut Vec<PathBuf>) {
        if let Some(path) = self.0.take() {
            list.retain(|p| p != &*path);
            // Gone or renamed: nothing is left at that name to remove.
            let _ = path.keep();
        }
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        // Only a file still there takes the lock (a renamed one was forgotten under it).
        if self.0.is_some() {
            let mut list = lock();
            self.remove(&mut list);
        }
    }
}

/// `make` at a new name beside `target`: `.NAME.`, tempfile's random part and `.tmp`, tried
/// again under another random part while the name is taken.
fn beside<R>(
    target: &Path,
    make: impl FnMut(&Path) -> io::Result<R>,
) -> io::Result<tempfile::NamedTempFile<R>> {
    tempfile::Builder::new()
        .prefix(&temporary_prefix(target))
        .suffix(".tmp")
        .make_in(folder(target), make)
}

fn folder(target: &Path) -> &Path {
    match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

fn copy_new(from: &Path, to: &Path) -> io::Result<()> {
    let mut out = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(to)?;
    io::copy(&mut File::open(from)?, &mut out)?;
    out.sync_all()
}

/// `.NAME.` for the temporary file beside `path`, NAME cut (at a character boundary) so that the
/// whole temporary name, with tempfile's 6 random characters and `.tmp`, stays within the 255
/// bytes a file name may have.
pub(crate) fn temporary_prefix(path: &Path) -> String {
    const NAME_MAX: usize = 255;
    const ADDED: usize = 2 + 6 + 4; // the two dots, the random part, ".tmp"
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut end = name.len().min(NAME_MAX - ADDED);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!(".{}.", &name[..end])
}
