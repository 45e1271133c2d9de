//! Reading a glTF 2.0 file (`.gltf` JSON or `.glb` binary) and its buffers, within the input
//! limits: the document is parsed and validated by the `gltf` crate; buffers are read here (data
//! URIs, files beside the glTF, the GLB's binary chunk), never images.

use std::path::{Path, PathBuf};

use base64::Engine as _;

use crate::error::{Error, Result};
use crate::input::{self, escaped};

/// Largest glTF file, and largest buffer file: as an OBJ file (`input::MAX_OBJ_BYTES`).
pub const MAX_GLTF_BYTES: u64 = input::MAX_OBJ_BYTES;

/// The extensions a file may require: what vkshade reads of each is in README.md (glTF).
const SUPPORTED_REQUIRED: [&str; 3] = [
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_unlit",
];

/// A parsed, validated document and its buffers' bytes, in the document's buffer order.
pub(super) struct Read {
    pub(super) document: gltf::Document,
    pub(super) buffers: Vec<Vec<u8>>,
}

/// Read `path` and its buffers; `fits` is asked, before any buffer is read, whether the bytes
/// the buffers declare, twice over (the buffers and the meshes built from them), may be held.
pub(super) fn read(path: &Path, fits: &dyn Fn(u64) -> Result<()>) -> Result<Read> {
    let bytes = input::read_bytes(
        path,
        "a glTF file",
        MAX_GLTF_BYTES,
        "split the scene into several glTF files",
    )?;
    let problem = |message: String| Error::Mesh {
        path: path.to_path_buf(),
        message,
    };
    let unchecked = gltf::Gltf::from_slice_without_validation(&bytes).map_err(|e| {
        problem(format!(
            "cannot be read as glTF 2.0 (a .gltf JSON or a .glb binary file): {e}"
        ))
    })?;
    // The crate refuses an unknown required extension among its validation errors; say
    // which one, and what to do, first.
    for required in unchecked.document.extensions_required() {
        if !SUPPORTED_REQUIRED.contains(&required) {
            return Err(problem(format!(
                "requires the extension {}, which vkshade does not read (it reads {}): export \
                 without it (e.g. without Draco or meshopt compression, or quantization)",
                escaped(required),
                SUPPORTED_REQUIRED.join(", ")
            )));
        }
    }
    crate_guards(unchecked.document.as_json()).map_err(problem)?;
    let blob = unchecked.blob;
    let document = gltf::Document::from_json(unchecked.document.into_json()).map_err(|e| {
        problem(match e {
            gltf::Error::Validation(list) => {
                let shown: Vec<String> = list
                    .iter()
                    .take(3)
                    .map(|(at, what)| format!("{}: {what}", at.as_str()))
                    .collect();
                let more = match list.len() {
                    n if n > 3 => format!(" (and {} more)", n - 3),
                    _ => String::new(),
                };
                format!(
                    "is not valid glTF 2.0: {}{more}: re-export it, or check it with the Khronos glTF validator",
                    shown.join("; ")
                )
            }
            other => format!("is not valid glTF 2.0: {other}"),
        })
    })?;
    drop(bytes);
    let declared: u64 = document.buffers().map(|b| b.length() as u64).sum();
    fits(declared.saturating_mul(2))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut blob = blob;
    let buffers = document
        .buffers()
        .map(|buffer| {
            let field = format!("buffers[{}]", buffer.index());
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                    problem(format!(
                        "{field} has no uri and the file has no binary chunk: give its uri, or \
                         export as .glb"
                    ))
                })?,
                gltf::buffer::Source::Uri(uri) => {
                    uri_bytes(uri, folder).map_err(|m| problem(format!("{field}.uri: {m}")))?
                }
            };
            if (data.len() as u64) < buffer.length() as u64 {
                return Err(problem(format!(
                    "{field} holds {} bytes, fewer than its byteLength {}: the file is cut short \
                     or the wrong one; re-export it",
                    data.len(),
                    buffer.length()
                )));
            }
            Ok(data)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Read { document, buffers })
}

/// What the crate takes for granted and would panic on, checked first: every primitive
/// attribute names an accessor the file has (its validation reads the POSITION accessor before
/// it checks the index), and a camera holds the projection its type names (its reader
/// unwraps it).
fn crate_guards(root: &gltf::json::Root) -> std::result::Result<(), String> {
    use gltf::json::camera::Type;
    use gltf::json::validation::Checked;
    for (i, camera) in root.cameras.iter().enumerate() {
        let (has, name) = match camera.type_ {
            Checked::Valid(Type::Perspective) => (camera.perspective.is_some(), "perspective"),
            Checked::Valid(Type::Orthographic) => (camera.orthographic.is_some(), "orthographic"),
            Checked::Invalid => continue,
        };
        if !has {
            return Err(format!(
                "cameras[{i}]: its type is {name} but it has no {name} object: add it, or fix the type"
            ));
        }
    }
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for index in primitive.attributes.values() {
                if index.value() >= root.accessors.len() {
                    return Err(format!(
                        "meshes[{m}].primitives[{p}].attributes: accessor {} does not exist (the \
                         file has {}): re-export it",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The bytes a buffer's URI names: a base64 data URI, or a file relative to `folder`.
fn uri_bytes(uri: &str, folder: &Path) -> std::result::Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest
            .split_once(',')
            .ok_or("a data URI without a comma: write data:application/octet-stream;base64,...")?;
        if !header.ends_with(";base64") {
            return Err("a data URI that is not base64: only ;base64 data URIs are read".into());
        }
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| format!("its base64 data is broken ({e}): re-export the file"));
    }
    if uri.contains("://") || uri.starts_with('/') {
        return Err(format!(
            "{} is not a relative file name: vkshade reads buffers only from data URIs and files \
             beside the glTF",
            escaped(uri)
        ));
    }
    let file: PathBuf = folder.join(percent_decoded(uri)?);
    input::read_bytes(
        &file,
        "a glTF buffer",
        MAX_GLTF_BYTES,
        "split the scene into several glTF files",
    )
    .map_err(|e| match e {
        Error::Read { source, .. } => format!(
            "cannot read {}: {source}: the uri is relative to the glTF file's folder",
            input::shown(&file)
        ),
        other => other.to_string(),
    })
}

/// A URI path with its %XX escapes decoded (RFC 3986): `Box%20With%20Spaces.bin`.
fn percent_decoded(uri: &str) -> std::result::Result<String, String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("{}: a % not followed by two hex digits", escaped(uri)))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out)
        .map_err(|_| format!("{}: decodes to a name that is not UTF-8", escaped(uri)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_escapes_decode_and_bad_ones_are_refused() {
        assert_eq!(
            percent_decoded("Box%20With%20Spaces.bin").unwrap(),
            "Box With Spaces.bin"
        );
        assert_eq!(percent_decoded("plain.bin").unwrap(), "plain.bin");
        assert!(percent_decoded("bad%2").is_err());
        assert!(percent_decoded("bad%zz.bin").is_err());
    }

    #[test]
    fn data_uris_decode_and_others_are_refused() {
        let folder = Path::new(".");
        assert_eq!(
            uri_bytes("data:application/octet-stream;base64,AAEC", folder).unwrap(),
            vec![0, 1, 2]
        );
        assert!(uri_bytes("data:text/plain,abc", folder).is_err());
        assert!(uri_bytes("https://example.com/a.bin", folder).is_err());
        assert!(uri_bytes("/etc/passwd", folder).is_err());
    }
}
