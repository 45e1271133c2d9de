//! The mesh cache: a loaded OBJ kept on disk under a hash of everything that made it (the
//! OBJ's bytes, its paths, the normal options, the format and crate versions), with the
//! material libraries it read and their hashes, so loading the same file with the same options
//! again reads the result instead of parsing it.
//!
//! Entries are written whole to a temporary file in the cache folder and renamed into place, so
//! concurrent writers each leave a complete entry (the last rename wins). An entry is a fixed
//! header, then a head in postcard's format (the material libraries, the warnings, each part's
//! name, material and counts), then each part's arrays as raw bytes. Every read checks the
//! magic, the format, the key, the length and a checksum of the payload, then the head (it
//! must decode whole, and its counts must account for every byte after it) and the arrays'
//! indices: a truncated, corrupt or foreign entry is a warning and is rebuilt, never a crash
//! or an allocation larger than the entry.
//! No fsync: a torn entry after a power cut fails its checksum and is rebuilt like any other.

use std::io::Read;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use xxhash_rust::xxh3::{xxh3_128, Xxh3};

use super::obj::{self, Library};
use super::{LoadedObj, Mesh, MeshPart, NormalOptions};
use crate::error::Result;
use crate::input::shown;
use crate::material::Material;

/// Where loaded meshes are cached, if anywhere.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum MeshCache {
    /// Every load parses the file.
    #[default]
    Off,
    /// Entries live in this folder (made when the first one is written).
    In(PathBuf),
}

/// OBJ files smaller than this are parsed every time: they load in a few milliseconds, so an
/// entry would save little and still cost a file per mesh (measured in HANDOVER-load.md:
/// teapot, 206 KiB, loads in about 3 ms).
pub const CACHED_FROM_BYTES: u64 = 1 << 20;

/// The entry layout's version: change it whenever the payload's encoding changes.
const FORMAT: u32 = 2;
const MAGIC: [u8; 8] = *b"VKSHMESH";
/// Magic, format, key, payload length, payload checksum (XXH3-128 of the payload).
const HEADER_BYTES: usize = 8 + 4 + 16 + 8 + 16;

/// What the cache did for one load.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Cached {
    /// The cache is off.
    Off,
    /// The file is below [`CACHED_FROM_BYTES`]: parsed, not cached.
    Small,
    /// Read from the cache.
    Hit,
    /// Parsed and written to the cache (`false`: the write failed, with a warning).
    Miss { written: bool },
    /// The entry was corrupt (the reason), so the file was parsed and the entry rewritten.
    Rebuilt(String),
}

impl MeshCache {
    /// The cache the environment asks for: none when `VKSHADE_NO_CACHE` is set (to anything
    /// but `0`), else `VKSHADE_CACHE_DIR`, else `vkshade` in the user's cache folder as the
    /// dirs crate finds it: on Linux `$XDG_CACHE_HOME` (when absolute, as the XDG rules ask),
    /// else `~/.cache`, the home from HOME or, where HOME is unset or empty, the password
    /// database; on macOS `~/Library/Caches`, on Windows the local application data. None
    /// where there is no such folder.
    pub fn from_env() -> MeshCache {
        let var = |name| std::env::var_os(name).filter(|v| !v.is_empty());
        if var("VKSHADE_NO_CACHE").is_some_and(|v| v != "0") {
            return MeshCache::Off;
        }
        if let Some(dir) = var("VKSHADE_CACHE_DIR") {
            return MeshCache::In(dir.into());
        }
        dirs::cache_dir().map_or(MeshCache::Off, |dir| MeshCache::In(dir.join("vkshade")))
    }

    /// As [`from_env`](Self::from_env), or off where the command line says `--no-cache`.
    pub fn from_env_unless(no_cache: bool) -> MeshCache {
        if no_cache {
            MeshCache::Off
        } else {
            MeshCache::from_env()
        }
    }

    pub fn folder(&self) -> Option<&Path> {
        match self {
            MeshCache::Off => None,
            MeshCache::In(dir) => Some(dir),
        }
    }
}

/// As [`load_obj_in`](super::load_obj_in), through `cache`: an OBJ of at least
/// [`CACHED_FROM_BYTES`] whose entry is whole and whose material libraries are unchanged is
/// read from it; otherwise it is parsed and its entry written. Either way the result, warnings
/// included, is the same as a parse's. A cache that cannot be written is a warning.
pub fn load_obj_cached(
    path: &Path,
    normals: &NormalOptions,
    scene_folder: &Path,
    cache: &MeshCache,
) -> Result<(LoadedObj, Cached)> {
    let t = std::time::Instant::now();
    let ms = |t: std::time::Instant| t.elapsed().as_secs_f64() * 1e3;
    let parse = |bytes: Vec<u8>| {
        let text = obj::obj_text(path, bytes)?;
        obj::load_text(path, &text, normals, Some(scene_folder))
    };
    let folder = match cache.folder() {
        Some(f) => f,
        None => return Ok((parse(obj::read_obj_bytes(path)?)?.0, Cached::Off)),
    };
    // Hashed as it is read, not held: a hit never needs the text.
    let (len, hash) = obj::hash_obj(path)?;
    if len < CACHED_FROM_BYTES {
        return Ok((parse(obj::read_obj_bytes(path)?)?.0, Cached::Small));
    }
    let hash_ms = ms(t);
    let wanted = key(path, normals, scene_folder, hash);
    let entry = folder.join(format!("{wanted:032x}.mesh"));
    let mut state = Cached::Miss { written: false };
    match read_entry(&entry, wanted) {
        Ok(Some((obj, libraries))) if unchanged(&libraries) => {
            log::debug!(
                "{}: mesh cache hit: OBJ read and hashed {hash_ms:.1} ms, entry {:.1} ms",
                shown(path),
                ms(t) - hash_ms
            );
            return Ok((obj, Cached::Hit));
        }
        Ok(_) => {}
        Err(why) => {
            log::warn!(
                "{}: mesh cache entry for {} is corrupt ({why}): it is rebuilt",
                shown(&entry),
                shown(path)
            );
            state = Cached::Rebuilt(why);
        }
    }
    let t = std::time::Instant::now();
    let bytes = obj::read_obj_bytes(path)?;
    let read_ms = ms(t);
    // Keyed by the bytes parsed: the file may have changed since it was hashed.
    let written = key(path, normals, scene_folder, xxh3_128(&bytes));
    let (obj, libraries) = parse(bytes)?;
    let parse_ms = ms(t) - read_ms;
    let entry = folder.join(format!("{written:032x}.mesh"));
    let result = write_entry(folder, &entry, written, &obj, &libraries);
    log::debug!(
        "{}: mesh cache miss: OBJ hashed {hash_ms:.1} ms, read {read_ms:.1} ms, parsed {parse_ms:.1} ms, entry written {:.1} ms",
        shown(path),
        ms(t) - read_ms - parse_ms
    );
    match result {
        Ok(()) => {
            if let Cached::Miss { written } = &mut state {
                *written = true;
            }
        }
        Err(e) => log::warn!(
            "{}: cannot write the mesh cache ({e}): set VKSHADE_CACHE_DIR to a writable folder, \
             or pass --no-cache",
            shown(folder)
        ),
    }
    Ok((obj, state))
}

/// The entry's name, from `obj_hash` (the OBJ's bytes' XXH3-128) and everything else the
/// loaded result depends on but the material libraries
/// (checked by their hashes in the entry). The paths are in because the warnings name them and
/// the check that libraries lie in the scene's or the OBJ's folder resolves them.
fn key(path: &Path, normals: &NormalOptions, scene_folder: &Path, obj_hash: u128) -> u128 {
    let mut h = Xxh3::new();
    let mut field = |b: &[u8]| {
        h.update(&(b.len() as u64).to_le_bytes());
        h.update(b);
    };
    field(&FORMAT.to_le_bytes());
    field(env!("CARGO_PKG_VERSION").as_bytes());
    field(format!("{normals:?}").as_bytes());
    for p in [path, scene_folder] {
        field(&path_bytes(p));
        field(&std::fs::canonicalize(p).map_or_else(|_| Vec::new(), |c| path_bytes(&c)));
    }
    field(&obj_hash.to_le_bytes());
    h.digest128()
}

/// Whether every material library reads as it did when the entry was written.
fn unchanged(libraries: &[Library]) -> bool {
    libraries
        .iter()
        .all(|l| obj::library_hash(&l.path) == l.hash)
}

#[cfg(unix)]
fn path_bytes(p: &Path) -> Vec<u8> {
    use std::os::unix::ffi::OsStrExt;
    p.as_os_str().as_bytes().to_vec()
}

#[cfg(not(unix))]
fn path_bytes(p: &Path) -> Vec<u8> {
    p.to_string_lossy().as_bytes().to_vec()
}

#[cfg(unix)]
fn bytes_path(b: &[u8]) -> PathBuf {
    use std::os::unix::ffi::OsStrExt;
    std::ffi::OsStr::from_bytes(b).into()
}

#[cfg(not(unix))]
fn bytes_path(b: &[u8]) -> PathBuf {
    String::from_utf8_lossy(b).into_owned().into()
}

/// The entry at `entry`: None if there is none; an error (the reason) if it is not a whole,
/// valid entry for `key`.
fn read_entry(
    entry: &Path,
    key: u128,
) -> std::result::Result<Option<(LoadedObj, Vec<Library>)>, String> {
    // A regular file only, checked before opening (opening a FIFO waits for a writer) and
    // again on the opened file.
    match std::fs::metadata(entry) {
        Ok(meta) if !meta.is_file() => return Err("not a regular file".into()),
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("unreadable: {e}")),
    }
    let file = std::fs::File::open(entry).map_err(|e| format!("unreadable: {e}"))?;
    let meta = file.metadata().map_err(|e| format!("unreadable: {e}"))?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    let size = meta.len();
    if size < HEADER_BYTES as u64 {
        return Err(format!("{size} bytes, shorter than its header"));
    }
    let mut header = [0; HEADER_BYTES];
    let mut file = std::io::BufReader::with_capacity(1 << 16, file);
    file.read_exact(&mut header)
        .map_err(|e| format!("unreadable: {e}"))?;
    let field = |at: usize, n: usize| &header[at..at + n];
    let le = |b: &[u8]| b.iter().rev().fold(0u128, |v, &x| v << 8 | u128::from(x));
    if field(0, 8) != MAGIC {
        return Err("not a mesh cache entry (wrong magic)".into());
    }
    let format = le(field(8, 4)) as u32;
    if format != FORMAT {
        return Err(format!("format {format}, expected {FORMAT}"));
    }
    if le(field(12, 16)) != key {
        return Err("its key does not match its name".into());
    }
    let length = le(field(28, 8)) as u64;
    let checksum = le(field(36, 16));
    let payload = size - HEADER_BYTES as u64;
    if payload != length {
        return Err(format!(
            "payload of {payload} bytes, its header says {length} (truncated?)"
        ));
    }
    let mut r = Reader {
        file,
        hash: Xxh3::new(),
        left: length,
    };
    let decoded = decode(&mut r)?;
    if r.hash.digest128() != checksum {
        return Err("checksum mismatch".into());
    }
    Ok(Some(decoded))
}

/// The payload's head: all but the vertex and index arrays, in postcard's format (serde;
/// documented and stable since postcard 1.0). Its length comes first, as 8 bytes, and the
/// arrays follow it raw, part by part (positions, normals, indices), so a hit reads them
/// straight into their vectors.
#[derive(Serialize, Deserialize)]
struct Head {
    /// Each material library the OBJ read: its path (the bytes of the name) and its hash.
    libraries: Vec<(Vec<u8>, Option<u64>)>,
    warnings: Vec<String>,
    parts: Vec<PartHead>,
}

#[derive(Serialize, Deserialize)]
struct PartHead {
    name: String,
    material: Option<MaterialHead>,
    /// Positions, and as many normals.
    vertices: u64,
    indices: u64,
}

#[derive(Serialize, Deserialize)]
struct MaterialHead {
    ka: [f64; 3],
    kd: [f64; 3],
    ks: [f64; 3],
    ke: [f64; 3],
    shininess: f64,
}

impl Head {
    fn of(obj: &LoadedObj, libraries: &[Library]) -> Head {
        let material = |m: &Material| MaterialHead {
            ka: m.ka.to_array(),
            kd: m.kd.to_array(),
            ks: m.ks.to_array(),
            ke: m.ke.to_array(),
            shininess: m.shininess,
        };
        Head {
            libraries: libraries
                .iter()
                .map(|l| (path_bytes(&l.path), l.hash))
                .collect(),
            warnings: obj.warnings.clone(),
            parts: obj
                .parts
                .iter()
                .map(|p| PartHead {
                    name: p.name.clone(),
                    material: p.material.as_ref().map(material),
                    vertices: p.mesh.positions.len() as u64,
                    indices: p.mesh.indices.len() as u64,
                })
                .collect(),
        }
    }
}

/// Bytes of one position or normal.
const VECTOR_BYTES: u64 = 12;

/// The payload: the head, then the arrays read straight into their vectors (no copy of the
/// whole entry in between). The head's counts must account for every byte after it, so none
/// can ask for more memory than the entry holds.
fn decode(r: &mut Reader) -> std::result::Result<(LoadedObj, Vec<Library>), String> {
    let head_bytes = u64::from_le_bytes(r.array()?);
    let head = r.bytes(head_bytes)?;
    let head: Head = match postcard::take_from_bytes(&head) {
        Ok((head, [])) => head,
        Ok(_) => return Err("bytes after its head".into()),
        Err(e) => return Err(format!("its head does not decode ({e})")),
    };
    let arrays = head.parts.iter().try_fold(0u64, |sum, p| {
        let vectors = p.vertices.checked_mul(2 * VECTOR_BYTES)?;
        sum.checked_add(vectors)?
            .checked_add(p.indices.checked_mul(4)?)
    });
    if arrays != Some(r.left) {
        return Err(format!(
            "its head counts arrays of {} bytes, and {} follow it",
            arrays.map_or_else(|| "too many".into(), |n| n.to_string()),
            r.left
        ));
    }
    let libraries = head
        .libraries
        .into_iter()
        .map(|(path, hash)| Library {
            path: bytes_path(&path),
            hash,
        })
        .collect();
    let parts = head
        .parts
        .into_iter()
        .map(|p| {
            let mesh = Mesh {
                positions: r.pods(p.vertices)?,
                normals: r.pods(p.vertices)?,
                indices: r.pods(p.indices)?,
            };
            let count = mesh.positions.len();
            if !mesh.indices.len().is_multiple_of(3) {
                return Err(format!("part `{}` ends in a partial triangle", p.name));
            }
            if mesh.indices.par_iter().any(|&i| i as usize >= count) {
                return Err(format!("part `{}` names a vertex it does not have", p.name));
            }
            let material = p.material.map(|m| Material {
                ka: m.ka.into(),
                kd: m.kd.into(),
                ks: m.ks.into(),
                ke: m.ke.into(),
                shininess: m.shininess,
            });
            Ok(MeshPart {
                name: p.name,
                mesh,
                material,
            })
        })
        .collect::<std::result::Result<Vec<_>, String>>()?;
    let warnings = head.warnings;
    Ok((LoadedObj { parts, warnings }, libraries))
}

/// Write the entry for `obj` under `entry`, through a temporary file beside it: the header,
/// the head's length and the head, then each part's arrays from the mesh itself.
fn write_entry(
    folder: &Path,
    entry: &Path,
    key: u128,
    obj: &LoadedObj,
    libraries: &[Library],
) -> std::io::Result<()> {
    use std::io::Write;
    if let Some(p) = obj
        .parts
        .iter()
        .find(|p| p.mesh.normals.len() != p.mesh.positions.len())
    {
        return Err(std::io::Error::other(format!(
            "part `{}` has {} normals for {} positions",
            p.name,
            p.mesh.normals.len(),
            p.mesh.positions.len()
        )));
    }
    let head = postcard::to_allocvec(&Head::of(obj, libraries)).map_err(std::io::Error::other)?;
    let head_bytes = (head.len() as u64).to_le_bytes();
    let mut pieces: Vec<&[u8]> = vec![&head_bytes, &head];
    for p in &obj.parts {
        // Little-endian, the only byte order vkshade runs on.
        pieces.push(bytemuck::cast_slice(&p.mesh.positions));
        pieces.push(bytemuck::cast_slice(&p.mesh.normals));
        pieces.push(bytemuck::cast_slice(&p.mesh.indices));
    }
    let mut checksum = Xxh3::new();
    pieces.iter().for_each(|piece| checksum.update(piece));
    let length: u64 = pieces.iter().map(|piece| piece.len() as u64).sum();
    let mut header = Vec::with_capacity(HEADER_BYTES);
    header.extend(MAGIC);
    header.extend(FORMAT.to_le_bytes());
    header.extend(key.to_le_bytes());
    header.extend(length.to_le_bytes());
    header.extend(checksum.digest128().to_le_bytes());
    std::fs::create_dir_all(folder)?;
    let mut file = tempfile::Builder::new()
        .prefix(".")
        .suffix(".tmp")
        .tempfile_in(folder)?;
    file.write_all(&header)?;
    for piece in pieces {
        file.write_all(piece)?;
    }
    file.persist(entry).map_err(|e| e.error)?;
    Ok(())
}

/// Reads the payload from the entry file, hashing every byte it reads; every read is bounded
/// by what the header says is left, so a corrupt payload is an error and never a huge
/// allocation, and an allocation that fails is an error too.
struct Reader {
    file: std::io::BufReader<std::fs::File>,
    hash: Xxh3,
    left: u64,
}

impl Reader {
    fn fill(&mut self, out: &mut [u8]) -> std::result::Result<(), String> {
        if out.len() as u64 > self.left {
            return Err("a length runs past its end".into());
        }
        self.file
            .read_exact(out)
            .map_err(|e| format!("unreadable: {e}"))?;
        self.hash.update(out);
        self.left -= out.len() as u64;
        Ok(())
    }
    fn array<const N: usize>(&mut self) -> std::result::Result<[u8; N], String> {
        let mut out = [0; N];
        self.fill(&mut out)?;
        Ok(out)
    }
    fn bytes(&mut self, n: u64) -> std::result::Result<Vec<u8>, String> {
        self.pods(n)
    }
    /// `count` values, read as their bytes.
    fn pods<T: bytemuck::Pod + Default>(
        &mut self,
        count: u64,
    ) -> std::result::Result<Vec<T>, String> {
        let bytes = count.checked_mul(std::mem::size_of::<T>() as u64);
        if bytes.is_none_or(|n| n > self.left) {
            return Err("a length runs past its end".into());
        }
        let mut out = Vec::new();
        out.try_reserve_exact(count as usize)
            .map_err(|_| format!("no memory for {count} values"))?;
        out.resize(count as usize, T::default());
        self.fill(bytemuck::cast_slice_mut::<T, u8>(&mut out))?;
        Ok(out)
    }
}
