//! Wavefront OBJ loading (through tobj) with MTL materials for the classic model.

use std::cell::RefCell;
use std::collections::HashSet;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use glam::DVec3;
use rayon::prelude::*;

use super::check::parse_checked;
use super::faces::whole_file_normals;
use super::stages::Stages;
use super::{Mesh, NormalOptions, NormalSource};
use crate::error::{Error, Result};
use crate::input::{self, shown};
use crate::material::{Material, MAX_COEFFICIENT, MAX_EXPONENT};

/// One part of a mesh file, triangulated: an OBJ file's object, group or material run, or a
/// glTF primitive.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPart {
    pub name: String,
    pub mesh: Mesh,
    /// The part's MTL material; `None` when it names none or its library did not load.
    pub material: Option<Material>,
}

/// A loaded OBJ file: its parts and anything that was wrong but not fatal.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedObj {
    pub parts: Vec<MeshPart>,
    pub warnings: Vec<String>,
}

/// Load an OBJ file: each object, group or material run with at least one triangle becomes a
/// part, polygons are triangulated, points and lines dropped. File normals are used (normalised) when every
/// vertex has a usable one, otherwise normals are generated: [`load_obj_with`] with the
/// default [`NormalOptions`].
///
/// Materials come from the `mtllib` files, read for Ka, Kd, Ks, Ke and Ns (fields a material
/// leaves out take [`Material::default`]'s value). Texture maps are not used. A material
/// library that is missing or broken, and a `usemtl` naming no material of the libraries, are
/// warnings, never failures. OBJ files over `input::MAX_OBJ_BYTES`, MTL files over
/// `input::MAX_MTL_BYTES` and anything but regular files are not read.
pub fn load_obj(path: &Path) -> Result<LoadedObj> {
    load_obj_with(path, &NormalOptions::default())
}

/// As [`load_obj`], with normals as `normals` asks: the file's, where every vertex has a usable
/// one and the source is [`NormalSource::File`], else [`generate_normals`](super::generate_normals) with its weighting,
/// crease and welding (default [`OBJ_WELD_DEFAULT`](super::OBJ_WELD_DEFAULT)), over the whole file at once: parts meet
/// where the file's faces share a vertex number, so a surface split into materials has no
/// seam. A crease may add vertices where it splits.
pub fn load_obj_with(path: &Path, normals: &NormalOptions) -> Result<LoadedObj> {
    load(path, normals, None)
}

/// As [`load_obj_with`], for an OBJ a scene in `scene_folder` names: a material library that
/// lies outside both that folder's tree and the OBJ's own folder tree is warned about (an
/// OBJ's `mtllib` may point anywhere on the disk).
pub fn load_obj_in(path: &Path, normals: &NormalOptions, scene_folder: &Path) -> Result<LoadedObj> {
    load(path, normals, Some(scene_folder))
}

fn load(path: &Path, normals: &NormalOptions, scene_folder: Option<&Path>) -> Result<LoadedObj> {
    let text = obj_text(path, read_obj_bytes(path)?)?;
    Ok(load_text(path, &text, normals, scene_folder)?.0)
}

/// The bytes of the OBJ file `path`, within its size limit.
pub(super) fn read_obj_bytes(path: &Path) -> Result<Vec<u8>> {
    input::read_bytes(
        path,
        "an OBJ file",
        input::MAX_OBJ_BYTES,
        "decimate the mesh (e.g. Blender's Decimate modifier) or split it into several OBJ files",
    )
}

/// The size of the OBJ file `path` and the XXH3-128 hash of its bytes, read as
/// [`read_obj_bytes`] reads them but never held whole.
pub(super) fn hash_obj(path: &Path) -> Result<(u64, u128)> {
    let mut h = xxhash_rust::xxh3::Xxh3::new();
    let len = input::read_pieces(
        path,
        "an OBJ file",
        input::MAX_OBJ_BYTES,
        "decimate the mesh (e.g. Blender's Decimate modifier) or split it into several OBJ files",
        |piece| h.update(piece),
    )?;
    Ok((len, h.digest128()))
}

/// The OBJ file `path`'s bytes as text.
pub(super) fn obj_text(path: &Path, bytes: Vec<u8>) -> Result<String> {
    input::text(path, "an OBJ file", bytes)
}

/// A material library an OBJ's `mtllib` line read: its path, and the hash of its text (None
/// where it could not be read), so the mesh cache can tell whether it changed.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Library {
    pub(super) path: PathBuf,
    pub(super) hash: Option<u64>,
}

fn read_mtl(path: &Path) -> Result<String> {
    input::read_text(
        path,
        "an MTL file",
        input::MAX_MTL_BYTES,
        "remove unused materials or split the library",
    )
}

/// The hash [`Library`] records for the library at `path`, read as a load reads it.
pub(super) fn library_hash(path: &Path) -> Option<u64> {
    mtl_hash(&read_mtl(path))
}

/// The hash of a library's text, as read (None where it could not be).
fn mtl_hash(text: &Result<String>) -> Option<u64> {
    text.as_ref()
        .ok()
        .map(|t| xxhash_rust::xxh3::xxh3_64(t.as_bytes()))
}

/// An OBJ file `path` whose text is `text` loaded as [`load_obj_in`] says, with the material
/// libraries it read.
pub(super) fn load_text(
    path: &Path,
    text: &str,
    normals: &NormalOptions,
    scene_folder: Option<&Path>,
) -> Result<(LoadedObj, Vec<Library>)> {
    let mut stages = Stages::start();
    let fail = |message: String| Error::Mesh {
        path: path.to_owned(),
        message,
    };
    let folder = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    // Where material libraries may lie without a warning.
    let trees: Vec<PathBuf> = [Some(folder), scene_folder]
        .into_iter()
        .flatten()
        .filter_map(|d| std::fs::canonicalize(d).ok())
        .collect();

    // tobj's loader callback is `Fn`, hence the RefCells to collect its warnings and, per
    // `mtllib` line, the names of the materials it loaded (None where it failed).
    let warnings = RefCell::new(Vec::new());
    let libraries: RefCell<Vec<Option<Vec<String>>>> = RefCell::new(Vec::new());
    let read: RefCell<Vec<Library>> = RefCell::new(Vec::new());
    let load_mtl = |name: &Path| {
        let full = folder.join(name);
        let text = read_mtl(&full);
        read.borrow_mut().push(Library {
            path: full.clone(),
            hash: mtl_hash(&text),
        });
        let result = text
            .map_err(|e| match e {
                Error::Read { source, .. } => source.to_string(),
                Error::Input { message, .. } => message,
                other => other.to_string(),
            })
            .and_then(|mtl| short_color_line(&mtl).map_or(Ok(mtl), Err))
            .and_then(|mtl| {
                tobj::load_mtl_buf(&mut Cursor::new(&mtl)).map_err(|e| {
                    let line = failing_line(&mtl, |prefix| {
                        tobj::load_mtl_buf(&mut Cursor::new(prefix)).err() == Some(e)
                    });
                    at_line(line, &e.to_string())
                })
            });
        if let Ok(real) = std::fs::canonicalize(&full) {
            if !trees.is_empty() && !trees.iter().any(|t| real.starts_with(t)) {
                warnings.borrow_mut().push(format!(
                    "{}: material library {} lies outside the scene's and the OBJ's folders: \
                     check the mtllib line, or copy the library beside the OBJ",
                    shown(path),
                    shown(&real)
                ));
            }
        }
        libraries.borrow_mut().push(
            result
                .as_ref()
                .ok()
                .map(|(m, _)| m.iter().map(|m| m.name.clone()).collect()),
        );
        result.map_err(|reason| {
            warnings.borrow_mut().push(format!(
                "{}: material library {} not loaded ({reason}); its materials are not used",
                shown(path),
                shown(&full)
            ));
            tobj::LoadError::OpenFileFailed
        })
    };
    // single_index, triangulate, ignore_points and ignore_lines: one index buffer of triangles.
    let options = tobj::GPU_LOAD_OPTIONS;
    let parsed = parse_checked(text, |reader| {
        tobj::load_obj_buf(reader, &options, load_mtl)
    })
    .map_err(|(line, e)| fail(at_line(Some(line), &describe(e, text))))?;
    let (models, materials) = parsed.map_err(|e| fail(describe(e, text)))?;
    stages.lap("index check and tobj");
    let mut warnings = warnings.into_inner();
    warnings.extend(unknown_materials(text, &libraries.into_inner(), path));

    // Failed libraries were warned about above; whatever did load is still used.
    let materials: Vec<Material> = materials
        .unwrap_or_default()
        .iter()
        .map(|m| material(m, path, &mut warnings))
        .collect();

    // Each part's triangles, and its file normals where they are used.
    let mut loaded = Vec::new();
    // Set when a part keeps its file normals although `normals` asks for custom generation.
    let mut ignored_options = false;
    for model in models {
        let m = model.mesh;
        // A part of points or lines only has no triangle, nor a corner in the file's faces.
        if m.indices.len() < 3 {
            continue;
        }
        let positions: Vec<[f32; 3]> = m
            .positions
            .par_chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        if positions.par_iter().flatten().any(|c| !c.is_finite()) {
            let line = find_line(text, non_finite_vertex);
            return Err(fail(at_line(line, "vertex coordinate is not finite")));
        }
        let from_file = match normals.source {
            NormalSource::File => unit_normals(&m.normals, positions.len()),
            NormalSource::Generate => None,
        };
        match from_file {
            Some(_) if normals.is_custom_generation() => ignored_options = true,
            None if !m.normals.is_empty() && normals.source == NormalSource::File => {
                warnings.push(format!(
                    "{}: part `{}`: file normals are incomplete, zero or not finite; \
                     regenerated from the faces",
                    shown(path),
                    input::escaped(&model.name)
                ))
            }
            _ => {}
        }
        let mesh = Mesh {
            positions,
            normals: from_file.unwrap_or_default(),
            indices: m.indices,
        };
        let material = m.material_id.and_then(|id| materials.get(id).copied());
        loaded.push((model.name, mesh, material));
    }
    stages.lap("copies");
    // Normals are generated over the whole file at once, so a surface split into groups or
    // materials has no seam where the parts meet.
    let meshes: Vec<&Mesh> = loaded.iter().map(|(_, mesh, _)| mesh).collect();
    if meshes.iter().any(|m| m.normals.is_empty()) {
        let generated = whole_file_normals(text, &meshes, normals, path, &mut warnings);
        for ((_, mesh, _), normals) in loaded.iter_mut().zip(generated) {
            if let Some(generated) = normals {
                *mesh = generated;
            }
        }
    }
    stages.lap("normals");
    stages.log(path);
    let parts: Vec<MeshPart> = loaded
        .into_iter()
        .map(|(name, mesh, material)| MeshPart {
            name,
            mesh,
            material,
        })
        .collect();
    if parts.is_empty() {
        return Err(fail("has no triangle faces".to_owned()));
    }
    if ignored_options {
        warnings.push(format!(
            "{}: the file's normals are used, so the weighting, crease_deg and weld asked for do \
             not apply: add source = \"generate\" to regenerate them from the faces",
            shown(path)
        ));
    }
    Ok((LoadedObj { parts, warnings }, read.into_inner()))
}

/// tobj panics on an MTL `Ka`, `Kd`, `Ks` or `Ke` line of fewer than three numbers; such a
/// line is reported here instead, as `line N: ...`.
fn short_color_line(mtl: &str) -> Option<String> {
    mtl.lines().enumerate().find_map(|(i, line)| {
        let mut words = line.split_whitespace();
        let key = words
            .next()
            .filter(|k| ["Ka", "Kd", "Ks", "Ke"].contains(k))?;
        (words.count() < 3).then(|| format!("line {}: {key} needs three numbers", i + 1))
    })
}

/// The file's normals, normalised, if there is one per vertex and none is zero or non-finite.
fn unit_normals(raw: &[f32], count: usize) -> Option<Vec<[f32; 3]>> {
    if raw.len() != 3 * count {
        return None;
    }
    raw.par_chunks_exact(3)
        .map(|c| {
            let v = [c[0], c[1], c[2]].map(f64::from);
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            (len.is_finite() && len > 0.0).then(|| v.map(|x| (x / len) as f32))
        })
        .collect()
}

/// An MTL material as the classic model's coefficients. A non-finite, negative or too large
/// value makes the whole material fall back to the default, with a warning, so no NaN or Inf
/// reaches shading.
fn material(m: &tobj::Material, path: &Path, warnings: &mut Vec<String>) -> Material {
    let d = Material::default();
    let rgb = |c: Option<[f32; 3]>, default: DVec3| {
        c.map_or(default, |c| DVec3::from_array(c.map(f64::from)))
    };
    let out = Material {
        ka: rgb(m.ambient, d.ka),
        kd: rgb(m.diffuse, d.kd),
        ks: rgb(m.specular, d.ks),
        ke: rgb(m.emissive, d.ke),
        shininess: m.shininess.map_or(d.shininess, f64::from),
    };
    let colors = [out.ka, out.kd, out.ks, out.ke];
    if colors
        .iter()
        .all(|v| v.is_finite() && v.min_element() >= 0.0 && v.max_element() <= MAX_COEFFICIENT)
        && (0.0..=MAX_EXPONENT).contains(&out.shininess)
    {
        return out;
    }
    warnings.push(format!(
        "{}: material `{}` has a negative, non-finite or above-1e6 value (Ka, Kd, Ks, Ke \
         channels and Ns are 0 to 1e6); the default material is used",
        shown(path),
        input::escaped(&m.name)
    ));
    d
}

/// A readable message for a tobj error, with the offending line where it can be found.
fn describe(e: tobj::LoadError, text: &str) -> String {
    use tobj::LoadError as E;
    let message = match e {
        E::PositionParseError => "a vertex (`v` line) coordinate is not a number",
        E::ScalingByZeroError => "a vertex (`v` line) has w = 0",
        E::ColorParseError => "a vertex (`v` line) has the wrong number of values",
        E::NormalParseError => "a normal (`vn` line) is not three numbers",
        E::TexcoordParseError => "a texture coordinate (`vt` line) is not two numbers",
        E::FaceParseError => "a face (`f` line) has an index that is not a number",
        E::MaterialParseError => "a `usemtl` line names no material",
        E::InvalidPolygon => "a face has fewer than three vertices",
        E::FaceVertexOutOfBounds => "face refers to a vertex that does not exist",
        E::FaceTexCoordOutOfBounds => "face refers to a texture coordinate that does not exist",
        E::FaceNormalOutOfBounds => "face refers to a normal that does not exist",
        E::FaceColorOutOfBounds => "face refers to a vertex color that does not exist",
        other => return format!("cannot be parsed ({other})"),
    };
    let line = match e {
        E::FaceVertexOutOfBounds => {
            let total = text.lines().filter(|l| is_vertex(l)).count() as i64;
            find_line(text, |line, before| face_out_of_range(line, before, total))
        }
        // Parse errors are a line's own: the shortest prefix that fails the same way ends
        // there. (Only these: a prefix drops attributes later faces use, which tobj checks
        // with arithmetic that overflows on the huge indices the other errors may involve;
        // here attribute_out_of_range has ruled those out.)
        E::PositionParseError
        | E::ScalingByZeroError
        | E::ColorParseError
        | E::NormalParseError
        | E::TexcoordParseError
        | E::FaceParseError
        | E::MaterialParseError
        | E::InvalidPolygon => failing_line(text, |prefix| {
            let no_mtl = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
            tobj::load_obj_buf(&mut Cursor::new(prefix), &tobj::GPU_LOAD_OPTIONS, no_mtl).err()
                == Some(e)
        }),
        _ => None,
    };
    at_line(line, message)
}

/// The 1-based number of the line that ends the shortest prefix of `text` for which `fails` is
/// true, by bisection (`fails` must hold for every longer prefix, as a parse error does once
/// its line is in); None when it does not hold for the whole text. Runs only on the error path.
fn failing_line(text: &str, fails: impl Fn(&str) -> bool) -> Option<usize> {
    let ends: Vec<usize> = text
        .match_indices('\n')
        .map(|(i, _)| i + 1)
        .chain((!text.ends_with('\n')).then_some(text.len()))
        .collect();
    let (mut lo, mut hi) = (0, ends.len());
    if hi == 0 || !fails(&text[..ends[hi - 1]]) {
        return None;
    }
    // fails(prefix of hi lines) holds; find the smallest such count.
    while lo + 1 < hi {
        let mid = (lo + hi) / 2;
        if fails(&text[..ends[mid - 1]]) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// Warnings for `usemtl` lines naming no material of the libraries loaded before them (tobj
/// then gives the part no material, silently). `libraries` holds, per `mtllib` line in order,
/// the names it loaded, or None where it failed (already warned about: its names are not
/// reported again). Each name is reported once, at its first line.
fn unknown_materials(text: &str, libraries: &[Option<Vec<String>>], path: &Path) -> Vec<String> {
    // Most large files name no material: no `usemtl` line, nothing to read line by line.
    if !text.contains("usemtl") {
        return Vec::new();
    }
    let mut known: HashSet<&str> = HashSet::new();
    let (mut seen, mut failed) = (0, false);
    let mut reported = HashSet::new();
    let mut warnings = Vec::new();
    for (i, line) in text.lines().enumerate() {
        // As tobj reads the name: everything after the first space.
        let rest = line.split_once(' ').unwrap_or_default().1.trim();
        match line.split_whitespace().next() {
            Some("mtllib") => {
                match libraries.get(seen) {
                    Some(Some(names)) => known.extend(names.iter().map(String::as_str)),
                    _ => failed = true,
                }
                seen += 1;
            }
            Some("usemtl")
                if !failed
                    && !rest.is_empty()
                    && !known.contains(rest)
                    && reported.insert(rest) =>
            {
                let libs = if seen == 0 {
                    "the file names no mtllib before it"
                } else {
                    "its material libraries have no such material"
                };
                warnings.push(format!(
                    "{}: line {}: usemtl `{}`: {libs}; the part gets the default material \
                     (or the scene's): check the name",
                    shown(path),
                    i + 1,
                    input::escaped(rest)
                ));
            }
            _ => {}
        }
    }
    warnings
}

fn at_line(line: Option<usize>, message: &str) -> String {
    match line {
        Some(line) => format!("line {line}: {message}"),
        None => message.to_owned(),
    }
}

fn is_vertex(line: &str) -> bool {
    line.split_whitespace().next() == Some("v")
}

/// The 1-based number of the first line for which `bad` is true, given the `v` lines before it.
fn find_line(text: &str, mut bad: impl FnMut(&str, i64) -> bool) -> Option<usize> {
    let mut vertices_before = 0;
    for (i, line) in text.lines().enumerate() {
        if bad(line, vertices_before) {
            return Some(i + 1);
        }
        if is_vertex(line) {
            vertices_before += 1;
        }
    }
    None
}

/// A `v` line whose x, y or z (divided by w, as tobj does) is not finite.
fn non_finite_vertex(line: &str, _: i64) -> bool {
    let mut words = line.split_whitespace();
    if words.next() != Some("v") {
        return false;
    }
    let values: Vec<f32> = words.filter_map(|w| w.parse().ok()).collect();
    let w = if values.len() == 4 { values[3] } else { 1.0 };
    values.iter().take(3).any(|c| !(c / w).is_finite())
}

/// An `f` line naming a vertex index outside the file's `total` vertices (indices are 1-based;
/// negative ones count back from the vertices read so far).
fn face_out_of_range(line: &str, vertices_before: i64, total: i64) -> bool {
    let mut words = line.split_whitespace();
    if words.next() != Some("f") {
        return false;
    }
    words
        .filter_map(|w| w.split('/').next()?.parse::<i64>().ok())
        .any(|x| {
            let index = if x < 0 { vertices_before + x } else { x - 1 };
            index < 0 || index >= total
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A fresh folder per test, so tests running in parallel do not share files.
    fn folder(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vkshade-obj-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create temp folder");
        dir
    }

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("write temp file");
        path
    }

    /// Load `text` as an OBJ file of its own.
    fn load_text(test: &str, text: &str) -> Result<LoadedObj> {
        load_obj(&write(&folder(test), "mesh.obj", text))
    }

    fn mesh_message(result: Result<LoadedObj>) -> String {
        match result {
            Err(Error::Mesh { message, .. }) => message,
            other => panic!("expected Error::Mesh, got {other:?}"),
        }
    }

    fn assert_unit(normals: &[[f32; 3]]) {
        for n in normals {
            let len = n.iter().map(|c| c * c).sum::<f32>().sqrt();
            assert!((len - 1.0).abs() < 1e-5, "normal {n:?} is not unit");
        }
    }

    const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

    #[test]
    fn quad_is_triangulated() {
        let obj = load_text("quad", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert!(obj.warnings.is_empty(), "{:?}", obj.warnings);
        let [part] = &obj.parts[..] else {
            panic!("expected one part, got {}", obj.parts.len())
        };
        assert_eq!(part.mesh.triangle_count(), 2);
        assert_eq!(part.mesh.positions.len(), 4);
        assert!(part.mesh.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
        assert_eq!(part.material, None);
    }

    #[test]
    fn faces_are_matched_to_their_vertex_numbers() {
        // A face before the `v` lines it names (tobj allows it), a negative index, an `l` line
        // of three corners (a face to tobj) and a point: all matched to the file's numbers, so
        // no fallback warning; the two triangles share v1 and v2 across the `g` line.
        let text = "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ng second\n\
                    l 2 -1 -2\np 1\n";
        let obj = load_text("numbers", text).unwrap();
        assert!(obj.warnings.is_empty(), "{:?}", obj.warnings);
        assert_eq!(obj.parts.len(), 2);
        for part in &obj.parts {
            assert!(part.mesh.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
        }
        let faces = crate::mesh::faces::file_faces(text).unwrap();
        assert_eq!(faces.corners, [0, 1, 2, 1, 3, 2]);
        assert_eq!(faces.polygon, [0, 1]);
    }

    #[test]
    fn missing_mtllib_is_a_warning() {
        let text = format!("mtllib nowhere.mtl\nusemtl red\n{TRIANGLE}f 1 2 3\n");
        let obj = load_text("missing-mtl", &text).unwrap();
        assert_eq!(obj.parts.len(), 1);
        assert_eq!(obj.parts[0].material, None);
        assert_eq!(obj.warnings.len(), 1);
        assert!(
            obj.warnings[0].contains("nowhere.mtl"),
            "{}",
            obj.warnings[0]
        );
    }

    #[test]
    fn mtl_coefficients_are_read() {
        let dir = folder("mtl");
        let mtl = "newmtl shiny\nKa 0.1 0.2 0.3\nKd 0.4 0.5 0.6\nKs 0.7 0.8 0.9\nNs 64\n\
                   Ke 1 0.5 0.25\nmap_Kd missing.png\n\nnewmtl partial\nKd 1 0 0\n";
        write(&dir, "m.mtl", mtl);
        let obj = format!(
            "mtllib m.mtl\n{TRIANGLE}o a\nusemtl shiny\nf 1 2 3\no b\nusemtl partial\nf 1 2 3\n"
        );
        let obj = load_obj(&write(&dir, "m.obj", &obj)).unwrap();
        assert!(obj.warnings.is_empty(), "{:?}", obj.warnings);
        let names: Vec<&str> = obj.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        let shiny = obj.parts[0].material.unwrap();
        let close = |a: DVec3, b: [f64; 3]| (a - DVec3::from_array(b)).abs().max_element() < 1e-6;
        assert!(close(shiny.ka, [0.1, 0.2, 0.3]));
        assert!(close(shiny.kd, [0.4, 0.5, 0.6]));
        assert!(close(shiny.ks, [0.7, 0.8, 0.9]));
        assert!(close(shiny.ke, [1.0, 0.5, 0.25]));
        assert_eq!(shiny.shininess, 64.0);
        let partial = obj.parts[1].material.unwrap();
        let d = Material::default();
        assert_eq!(partial.kd, DVec3::X);
        assert_eq!((partial.ka, partial.ks, partial.ke), (d.ka, d.ks, d.ke));
        assert_eq!(partial.shininess, d.shininess);
    }

    #[test]
    fn non_finite_vertex_names_its_line() {
        for bad in ["v nan 0 0", "v 0 1e39 0", "v 0 0 inf"] {
            let text = format!("# header\nv 0 0 0\n{bad}\nv 0 1 0\nf 1 2 3\n");
            let message = mesh_message(load_text("nan", &text));
            assert_eq!(message, "line 3: vertex coordinate is not finite");
        }
    }

    #[test]
    fn no_triangles_is_an_error() {
        for text in ["", "# nothing\n", "v 0 0 0\nv 1 0 0\nl 1 2\np 1\n"] {
            assert_eq!(
                mesh_message(load_text("empty", text)),
                "has no triangle faces"
            );
        }
    }

    #[test]
    fn index_out_of_range_is_an_error() {
        for face in ["f 1 2 4", "f 0 1 2", "f -1 -2 -4"] {
            let text = format!("{TRIANGLE}{face}\n");
            let message = mesh_message(load_text("range", &text));
            assert_eq!(
                message,
                "line 4: face refers to a vertex that does not exist"
            );
        }
    }

    #[test]
    fn unreadable_file_is_a_read_error() {
        let missing = folder("unreadable").join("absent.obj");
        assert!(matches!(load_obj(&missing), Err(Error::Read { .. })));
    }

    #[test]
    fn file_normals_are_normalised_or_regenerated() {
        let text = format!("{TRIANGLE}vn 0 0 2\nf 1//1 2//1 3//1\n");
        let obj = load_text("normals", &text).unwrap();
        assert!(obj.warnings.is_empty());
        assert!(obj.parts[0]
            .mesh
            .normals
            .iter()
            .all(|n| *n == [0.0, 0.0, 1.0]));

        // A zero normal, facing away from the winding, is replaced by the generated one.
        let text = format!("{TRIANGLE}vn 0 0 0\nf 1//1 2//1 3//1\n");
        let obj = load_text("normals", &text).unwrap();
        assert_eq!(obj.warnings.len(), 1, "{:?}", obj.warnings);
        assert!(obj.parts[0]
            .mesh
            .normals
            .iter()
            .all(|n| *n == [0.0, 0.0, 1.0]));
    }

    #[test]
    fn file_normals_win_unless_generation_is_asked_for() {
        // The file's normal disagrees with the winding, so each source shows which was used.
        let text = format!("{TRIANGLE}vn 1 0 0\nf 1//1 2//1 3//1\n");
        let file = [1.0, 0.0, 0.0];
        let obj = load_text("source", &text).unwrap();
        assert!(obj.parts[0].mesh.normals.iter().all(|n| *n == file));

        // Custom generation options alone keep the file's normals, with a warning.
        let creased = NormalOptions {
            crease_deg: Some(30.0),
            ..NormalOptions::default()
        };
        let obj = load_obj_with(&write(&folder("source"), "m.obj", &text), &creased).unwrap();
        assert!(obj.parts[0].mesh.normals.iter().all(|n| *n == file));
        assert_eq!(obj.warnings.len(), 1, "{:?}", obj.warnings);
        assert!(obj.warnings[0].contains("source = \"generate\""));

        let generate = NormalOptions {
            source: NormalSource::Generate,
            ..creased
        };
        let obj = load_obj_with(&write(&folder("source"), "m.obj", &text), &generate).unwrap();
        assert!(obj.warnings.is_empty(), "{:?}", obj.warnings);
        assert!(obj.parts[0]
            .mesh
            .normals
            .iter()
            .all(|n| *n == [0.0, 0.0, 1.0]));
    }

    /// The project's real-world models (`assets/models`, part of the repository).
    fn models() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models")
    }

    fn triangles(obj: &LoadedObj) -> usize {
        obj.parts.iter().map(|p| p.mesh.triangle_count()).sum()
    }

    #[test]
    fn teapot_loads_with_generated_normals() {
        let dir = models();
        let obj = load_obj(&dir.join("teapot.obj")).unwrap();
        assert_eq!(triangles(&obj), 6320);
        obj.parts.iter().for_each(|p| assert_unit(&p.mesh.normals));
    }

    #[test]
    fn suzanne_quads_and_normals() {
        let dir = models();
        let obj = load_obj(&dir.join("suzanne.obj")).unwrap();
        let n = triangles(&obj);
        assert!(n == 968 || n == 1000, "{n} triangles");
        obj.parts.iter().for_each(|p| assert_unit(&p.mesh.normals));
    }

    #[test]
    fn beetle_missing_mtl_is_a_warning() {
        let dir = models();
        let obj = load_obj(&dir.join("beetle.obj")).unwrap();
        assert!(triangles(&obj) > 0);
        assert!(
            obj.warnings.iter().any(|w| w.contains("VWBugMesh002.mtl")),
            "{:?}",
            obj.warnings
        );
        obj.parts.iter().for_each(|p| assert_unit(&p.mesh.normals));
    }

    #[test]
    fn cornell_box_parts_have_their_materials() {
        let dir = models();
        let obj = load_obj(&dir.join("cornell-box/cornell_box.obj")).unwrap();
        assert!(obj.parts.len() > 1);
        let part = |name: &str| {
            let p = obj.parts.iter().find(|p| p.name == name);
            p.and_then(|p| p.material)
                .unwrap_or_else(|| panic!("no material on {name}"))
        };
        assert_eq!(part("red_wall").kd, DVec3::X);
        assert_eq!(part("green_wall").kd, DVec3::Y);
        // White sets no Ns; front_wall has no faces, so it is no part.
        assert_eq!(part("floor").shininess, Material::default().shininess);
        assert!(obj.parts.iter().all(|p| p.name != "front_wall"));
        assert_eq!(part("floor").ke, DVec3::ONE);
        assert_eq!(part("light").ka, DVec3::splat(20.0));
        obj.parts.iter().for_each(|p| assert_unit(&p.mesh.normals));
    }
}
