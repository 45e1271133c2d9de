//! What an output name refers to: the regular file that writing it replaces (through a symbolic
//! link, the file the link leads to), refusing names that are not files (a FIFO, a device such
//! as `/dev/null`, a folder); and one identity per file, whatever the spelling of its name.

use std::fs::FileType;
use std::path::{Component, Path, PathBuf};

use crate::error::{Error, Result};

/// The file writing `path` replaces: `path` itself when it is a regular file or a new name;
/// where it is a symbolic link (or a chain of them) to a regular file, that file (the link stays
/// a link). Anything else is refused, naming what it is.
pub fn resolve(path: &Path) -> Result<PathBuf> {
    let refuse = |what: String| Error::Output {
        path: path.to_path_buf(),
        message: format!(
            "{what}: images are written only to regular files (replaced whole, through a new \
             file beside them): give the name of a file, or a new name"
        ),
    };
    // Names no file can have: a folder's (a trailing slash), or a last part longer than file
    // systems allow (a mode suffix or frame number can make it so).
    use std::os::unix::ffi::OsStrExt as _;
    if path.as_os_str().as_bytes().ends_with(b"/") {
        return Err(Error::Output {
            path: path.to_path_buf(),
            message: "ends in a slash, so it names a folder: give a file name in it".into(),
        });
    }
    let bytes = path.file_name().map_or(0, |n| n.len());
    if bytes > 255 {
        return Err(Error::Output {
            path: path.to_path_buf(),
            message: format!(
                "the file name is {bytes} bytes, more than file systems allow (255): shorten it"
            ),
        });
    }
    let meta = match std::fs::symlink_metadata(path) {
        Ok(meta) => meta,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(path.to_path_buf()),
        Err(source) => {
            return Err(Error::Write {
                path: path.to_path_buf(),
                source,
            })
        }
    };
    if meta.file_type().is_file() {
        return Ok(path.to_path_buf());
    }
    if !meta.file_type().is_symlink() {
        return Err(refuse(format!(
            "is {}, not a regular file",
            kind(meta.file_type())
        )));
    }
    let link = std::fs::read_link(path).unwrap_or_default();
    match std::fs::canonicalize(path) {
        Ok(real) => match std::fs::metadata(&real) {
            Ok(m) if m.file_type().is_file() => Ok(real),
            Ok(m) => Err(refuse(format!(
                "is a symbolic link to {}, which is {}",
                crate::input::shown(&real),
                kind(m.file_type())
            ))),
            Err(source) => Err(Error::Write { path: real, source }),
        },
        // A link the kernel follows but that names no path (/proc/self/fd/1 to a pipe or a
        // socket, as /dev/stdout is): what it leads to.
        Err(_) if std::fs::metadata(path).is_ok() => {
            let leads_to = std::fs::metadata(path).map(|m| m.file_type());
            Err(refuse(format!(
                "is a symbolic link to {}, which is {}",
                crate::input::shown(&link),
                leads_to.map_or("not a regular file", kind)
            )))
        }
        // Dangling: where the file would go is not what the name says; refuse rather than guess.
        Err(_) => Err(refuse(format!(
            "is a symbolic link to {}, which does not exist",
            crate::input::shown(&link)
        ))),
    }
}

/// What a file system object is, for a message.
fn kind(t: FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device (such as /dev/null or a terminal)";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

/// One name per output file: two spellings that write the same file (`sub/../a.png` and
/// `a.png`, an absolute name and a relative one, a symbolic link and its file, two hard links)
/// have equal identities.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Identity {
    /// An existing file: its device and inode.
    File(u64, u64),
    /// A new name: absolute, with `.`, `..` and the links of the folders that exist resolved.
    Name(PathBuf),
}

impl Identity {
    pub fn of(path: &Path) -> Identity {
        // Normalised first: `new/../a.png` names an existing a.png once `new` is made.
        let name = normalised(path);
        #[cfg(unix)]
        if let Ok(meta) = std::fs::metadata(&name) {
            use std::os::unix::fs::MetadataExt;
            return Identity::File(meta.dev(), meta.ino());
        }
        Identity::Name(name)
    }
}

/// `path` absolute, its longest existing folder canonical (links resolved), the rest with `.`
/// and `..` taken lexically (the batch creates those folders, so `new/..` is the folder itself).
/// A link whose target does not exist yet is followed by name: the batch will create its
/// target, so `lnk/a.png` with `lnk -> new` is `new/a.png`.
fn normalised(path: &Path) -> PathBuf {
    normalised_within(path, 0)
}

fn normalised_within(path: &Path, links: u32) -> PathBuf {
    // As many links as the kernel follows (ELOOP past 40).
    const MAX_LINKS: u32 = 40;
    let absolute = std::env::current_dir()
        .map(|cwd| cwd.join(path))
        .unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    let mut existing = true;
    for part in absolute.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir if !existing => {
                out.pop();
            }
            _ => {
                out.push(part);
                if !existing {
                    continue;
                }
                match std::fs::canonicalize(&out) {
                    Ok(real) => out = real,
                    Err(_) => match std::fs::read_link(&out) {
                        Ok(target) if links < MAX_LINKS => {
                            let folder = out.parent().map(Path::to_path_buf).unwrap_or_default();
                            out = normalised_within(&folder.join(target), links + 1);
                            existing = out.exists();
                        }
                        _ => existing = false,
                    },
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_fifos_and_folders_are_refused_links_are_followed() {
        // Only resolved, never written: this runs as root, where writing /dev/null would replace it.
        let err = resolve(Path::new("/dev/null")).unwrap_err().to_string();
        assert!(err.contains("character device"), "{err}");
        let dir = std::env::temp_dir().join(format!("vkshade-target-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("folder")).unwrap();
        std::fs::write(dir.join("file.png"), b"x").unwrap();
        let err = resolve(&dir.join("folder")).unwrap_err().to_string();
        assert!(err.contains("is a folder"), "{err}");
        #[cfg(unix)]
        {
            use std::os::unix::fs::symlink;
            symlink(dir.join("file.png"), dir.join("link.png")).unwrap();
            symlink("link.png", dir.join("chain.png")).unwrap();
            symlink("/dev/null", dir.join("null.png")).unwrap();
            symlink("gone.png", dir.join("dangling.png")).unwrap();
            let file = std::fs::canonicalize(dir.join("file.png")).unwrap();
            assert_eq!(resolve(&dir.join("link.png")).unwrap(), file);
            assert_eq!(resolve(&dir.join("chain.png")).unwrap(), file);
            let err = resolve(&dir.join("null.png")).unwrap_err().to_string();
            assert!(
                err.contains("link to /dev/null") && err.contains("device"),
                "{err}"
            );
            let err = resolve(&dir.join("dangling.png")).unwrap_err().to_string();
            assert!(err.contains("does not exist"), "{err}");
            assert_eq!(Identity::of(&dir.join("link.png")), Identity::of(&file));
        }
        assert_eq!(resolve(&dir.join("new.png")).unwrap(), dir.join("new.png"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn a_link_to_a_pipe_says_it_leads_to_a_pipe() {
        use std::os::fd::AsRawFd;
        // As /dev/stdout is when standard output is a pipe.
        let (reader, _writer) = std::io::pipe().unwrap();
        let path = PathBuf::from(format!("/proc/self/fd/{}", reader.as_raw_fd()));
        let err = resolve(&path).unwrap_err().to_string();
        assert!(err.contains("which is a FIFO"), "{err}");
    }

    #[test]
    fn spellings_of_one_name_have_one_identity() {
        let dir = std::env::temp_dir().join(format!("vkshade-identity-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let a = Identity::of(&dir.join("a.png"));
        assert_eq!(Identity::of(&dir.join("sub/../a.png")), a);
        assert_eq!(Identity::of(&dir.join("./new/../a.png")), a);
        // A link to a folder not made yet is followed by name.
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink("later", dir.join("lnk")).unwrap();
            assert_eq!(
                Identity::of(&dir.join("lnk/b.png")),
                Identity::of(&dir.join("later/b.png"))
            );
        }
        assert_ne!(Identity::of(&dir.join("sub/a.png")), a);
        std::fs::write(dir.join("a.png"), b"x").unwrap();
        let a = Identity::of(&dir.join("a.png"));
        assert_eq!(Identity::of(&dir.join("new/../sub/../a.png")), a);
        std::fs::hard_link(dir.join("a.png"), dir.join("b.png")).unwrap();
        assert_eq!(
            Identity::of(&dir.join("b.png")),
            a,
            "hard links are one file"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
