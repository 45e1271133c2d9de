//! Writing output files whole: each through a temporary file beside it, renamed into place, so
//! an existing output is always complete; and a set of files (a `--mode` list and its sheet)
//! all or nothing.

use std::collections::HashSet;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::inflight::{self, Temporary};
use super::target::{resolve, Identity};
use crate::error::{Error, Result};

/// Write `bytes` to `path` whole, or leave it as it was (see `write_set`).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    write_set(&[(path, bytes)])
}

/// Write every file of `set`, or none. Each goes to a temporary file beside it (flushed to
/// disk); only when all are written are they renamed into place. A failure before that leaves
/// every old file as it was; a rename that fails puts back the files renamed before it (from
/// backups of their old contents, hard links made beside them) and removes those that were
/// new. Names are resolved first (`target::resolve`: regular files, new names, links followed).
pub fn write_set(set: &[(&Path, &[u8])]) -> Result<()> {
    let staged = stage(set)?;
    pause_for_tests(&staged);
    commit(staged)
}

/// One file of a set, written beside its target and not yet renamed.
struct Staged {
    /// The name as given, for messages.
    name: PathBuf,
    /// The file it replaces.
    target: PathBuf,
    new: Temporary,
    /// The target's old contents, where a later rename's failure would have to put it back.
    old: Option<Temporary>,
}

fn stage(set: &[(&Path, &[u8])]) -> Result<Vec<Staged>> {
    let mut staged = Vec::with_capacity(set.len());
    let mut seen = HashSet::new();
    for &(name, bytes) in set {
        let err = |source| Error::Write {
            path: name.to_path_buf(),
            source,
        };
        let target = resolve(name)?;
        let folder = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        if !folder.is_dir() {
            return Err(err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!(
                    "folder {} does not exist: create it first",
                    crate::input::shown(folder)
                ),
            )));
        }
        if !seen.insert(Identity::of(&target)) {
            return Err(Error::Output {
                path: name.to_path_buf(),
                message: "is written twice in one set (another name leads to the same file): \
                          give each image its own file"
                    .into(),
            });
        }
        // Two processes (on two machines sharing a folder, say) may write the same output at
        // once: each has its own temporary file (created exclusively, with a random name).
        let (new, mut file) = Temporary::create(&target).map_err(err)?;
        file.write_all(bytes)
            .and_then(|_| file.sync_all())
            .map_err(err)?;
        // A set of one needs no backup: its one rename either happens or not.
        let old = if set.len() > 1 && target.is_file() {
            Some(Temporary::backup(&target).map_err(err)?)
        } else {
            None
        };
        staged.push(Staged {
            name: name.to_path_buf(),
            target,
            new,
            old,
        });
    }
    Ok(staged)
}

/// Rename every staged file into place, under the list's lock (so a signal's clean-up waits
/// for the set to be in place, or put back, and never sees half of it).
fn commit(mut staged: Vec<Staged>) -> Result<()> {
    let mut list = inflight::lock();
    for i in 0..staged.len() {
        let (done, rest) = staged.split_at_mut(i);
        let s = &mut rest[0];
        let Err(source) = s.new.rename_to(&s.target, &mut list) else {
            continue;
        };
        let mut message = source.to_string();
        for d in done.iter_mut().rev() {
            let put_back = match &mut d.old {
                Some(old) => old.rename_to(&d.target, &mut list),
                None => std::fs::remove_file(&d.target),
            };
            if let (Err(e), Some(old)) = (put_back, &mut d.old) {
                // Keep the old contents where they are, and say where.
                let kept = old.keep(&mut list);
                message += &format!(
                    "; {} could not be put back ({e}): its old contents are in {}",
                    crate::input::shown(&d.target),
                    crate::input::shown(&kept)
                );
            }
        }
        for s in staged.iter_mut() {
            s.new.remove(&mut list);
            if let Some(old) = &mut s.old {
                old.remove(&mut list);
            }
        }
        return Err(Error::Write {
            path: staged[i].name.clone(),
            source: std::io::Error::other(message),
        });
    }
    for s in staged.iter_mut() {
        if let Some(old) = &mut s.old {
            old.remove(&mut list);
        }
    }
    Ok(())
}

/// The testing aid's variable (see `pause_for_tests`).
pub const TEST_PAUSE_VARIABLE: &str = "VKSHADE_TEST_PAUSE_WRITES";

/// A testing aid, not an interface: with `VKSHADE_TEST_PAUSE_WRITES=FILE` set, a write whose
/// temporary files are written creates FILE (listing them) and waits until FILE is removed (a
/// minute at most) before renaming them, so that a test can send a signal, or change a
/// target, at exactly that moment.
fn pause_for_tests(staged: &[Staged]) {
    let Some(marker) = std::env::var_os(TEST_PAUSE_VARIABLE) else {
        return;
    };
    let marker = PathBuf::from(marker);
    let names: Vec<String> = staged
        .iter()
        .map(|s| s.new.path().display().to_string())
        .collect();
    if std::fs::write(&marker, names.join("\n")).is_err() {
        return;
    }
    let start = std::time::Instant::now();
    while marker.exists() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder for one test.
    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vkshade-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn temporaries(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect()
    }

    #[test]
    fn names_up_to_the_file_name_limit_write_and_leave_no_temporary_file() {
        let dir = folder("name-max");
        // 255 bytes: the longest name a file may have; multi-byte characters at the cut too.
        let names = ["a".repeat(251) + ".png", "é".repeat(125) + "x.png"];
        for name in &names {
            let path = dir.join(name);
            write_atomically(&path, b"image").unwrap_or_else(|e| panic!("{}: {e}", name.len()));
            assert_eq!(std::fs::read(&path).unwrap(), b"image");
        }
        // Again as a set, over the existing files: their backups' names fit too.
        let paths: Vec<PathBuf> = names.iter().map(|n| dir.join(n)).collect();
        let set: Vec<(&Path, &[u8])> = paths.iter().map(|p| (p.as_path(), &b"again"[..])).collect();
        write_set(&set).unwrap();
        for p in &paths {
            assert_eq!(std::fs::read(p).unwrap(), b"again");
        }
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn simultaneous_writers_of_one_file_never_mix_their_bytes() {
        let dir = folder("atomic");
        let path = dir.join("out.png");
        // One process for all: only the exclusive creation keeps their temporary files apart.
        let contents: Vec<Vec<u8>> = (0..8u8).map(|k| vec![k; 1 << 20]).collect();
        std::thread::scope(|s| {
            for bytes in &contents {
                let path = &path;
                s.spawn(move || write_atomically(path, bytes).unwrap());
            }
        });
        let written = std::fs::read(&path).unwrap();
        assert!(contents.contains(&written), "the file mixes writers' bytes");
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "temporary files left behind");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_set_with_a_name_that_cannot_be_written_writes_nothing() {
        let dir = folder("set-refused");
        for name in ["a.png", "c.png"] {
            std::fs::write(dir.join(name), b"old").unwrap();
        }
        std::fs::create_dir(dir.join("b.png")).unwrap();
        let (a, b, c) = (dir.join("a.png"), dir.join("b.png"), dir.join("c.png"));
        let set: [(&Path, &[u8]); 3] = [(&a, b"new"), (&b, b"new"), (&c, b"new")];
        let err = write_set(&set).unwrap_err().to_string();
        assert!(err.contains("b.png") && err.contains("folder"), "{err}");
        assert_eq!(std::fs::read(&a).unwrap(), b"old");
        assert_eq!(std::fs::read(&c).unwrap(), b"old");
        // One file under two names is refused too.
        let twice = dir.join("sub/../a.png");
        std::fs::create_dir(dir.join("sub")).unwrap();
        let set: [(&Path, &[u8]); 2] = [(&a, b"new"), (&twice, b"new")];
        let err = write_set(&set).unwrap_err().to_string();
        assert!(err.contains("twice"), "{err}");
        assert_eq!(std::fs::read(&a).unwrap(), b"old");
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_failed_rename_puts_back_the_files_renamed_before_it() {
        let dir = folder("set-rollback");
        std::fs::write(dir.join("a.png"), b"old a").unwrap();
        let (a, b, c) = (dir.join("a.png"), dir.join("b.png"), dir.join("c.png"));
        let set: [(&Path, &[u8]); 3] = [(&a, b"new a"), (&b, b"new b"), (&c, b"new c")];
        let staged = stage(&set).unwrap();
        // Between staging and renaming, c.png becomes a folder with a file in it.
        std::fs::create_dir_all(dir.join("c.png/inside")).unwrap();
        let err = commit(staged).unwrap_err().to_string();
        assert!(err.contains("c.png"), "{err}");
        assert_eq!(std::fs::read(&a).unwrap(), b"old a", "a.png put back");
        assert!(!b.exists(), "b.png was new: removed again");
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
        assert!(
            !inflight::lock().iter().any(|p| p.starts_with(&dir)),
            "temporaries still listed"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
