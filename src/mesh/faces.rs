//! Normals over a whole OBJ file: which faces meet is the file's own business (its `v`
//! numbers), which tobj's per-part, per-attribute indices lose, so the `f` lines are read
//! again by number and matched to tobj's triangles; one generation then serves every part.

use std::collections::HashMap;
use std::path::Path;

use super::{generate_normals, Mesh, NormalOptions, OBJ_WELD_DEFAULT};
use crate::input::shown;

/// Generated normals for every part of `meshes` without its own (empty `normals`), None for
/// the others. One generation over the whole file: the file's own vertex numbers say which
/// faces meet, across objects, groups and materials (with `weld`, equal coordinates too), and
/// uniform weighting counts each polygon once. A part's vertices stay as tobj made them, split
/// further where a crease splits them (copies appended after the part's own).
pub(super) fn whole_file_normals(
    text: &str,
    meshes: &[&Mesh],
    options: &NormalOptions,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Vec<Option<Mesh>> {
    let generation = options.generation(OBJ_WELD_DEFAULT);
    let (positions, corners, polygon) = match file_topology(text, meshes) {
        Some((positions, faces)) => (positions, faces.corners, faces.polygon),
        None => {
            // Not expected (tobj read the same lines); tobj's vertices then stand for the file's.
            warnings.push(format!(
                "{}: the faces could not be matched to the file's vertex numbers; normals are \
                 generated over tobj's vertices, each triangle counted as a face",
                shown(path)
            ));
            let mut positions = Vec::new();
            let mut corners = Vec::new();
            for m in meshes {
                let base = positions.len() as u32;
                positions.extend(&m.positions);
                corners.extend(m.indices.iter().map(|i| i + base));
            }
            (positions, corners, Vec::new())
        }
    };
    // Every corner indexes `positions` by construction, so no triangle is dropped and the
    // output's corners line up with the input's.
    let out = generate_normals(&positions, &corners, &polygon, &generation);
    let mut first = 0;
    meshes
        .iter()
        .map(|m| {
            let ids = &out.indices[first..first + m.indices.len()];
            first += m.indices.len();
            m.normals
                .is_empty()
                .then(|| split_by_normal(m, ids, &out.normals))
        })
        .collect()
}

/// `m` with the normal `normals[ids[c]]` at its corner `c`: a vertex keeps its slot for the
/// first normal it gets; a vertex whose corners get other normals has one copy per other one,
/// appended.
fn split_by_normal(m: &Mesh, ids: &[u32], normals: &[[f32; 3]]) -> Mesh {
    let mut out = Mesh {
        positions: m.positions.clone(),
        normals: vec![[0.0, 0.0, 1.0]; m.positions.len()],
        indices: Vec::with_capacity(m.indices.len()),
    };
    let mut owner = vec![u32::MAX; m.positions.len()];
    let mut copies: HashMap<(u32, u32), u32> = HashMap::new();
    for (&v, &id) in m.indices.iter().zip(ids) {
        let slot = &mut owner[v as usize];
        let vertex = if *slot == u32::MAX || *slot == id {
            *slot = id;
            out.normals[v as usize] = normals[id as usize];
            v
        } else {
            *copies.entry((v, id)).or_insert_with(|| {
                out.positions.push(m.positions[v as usize]);
                out.normals.push(normals[id as usize]);
                (out.positions.len() - 1) as u32
            })
        };
        out.indices.push(vertex);
    }
    out
}

/// The file's faces by its own vertex numbers, as tobj triangulates them.
pub(super) struct FileFaces {
    /// Three 0-based `v` numbers per triangle, in file order.
    pub(super) corners: Vec<u32>,
    /// Per triangle, the number of the face (`f` line) it was cut from.
    pub(super) polygon: Vec<u32>,
}

/// The file's faces read again by their `v` numbers (tobj's single index splits a vertex per
/// texture coordinate and normal, and each part has its own), and one position per number:
/// `meshes` are tobj's parts, whose triangles are these faces in the same order (tobj cuts
/// each into a fan from its first corner). None if they do not line up.
fn file_topology(text: &str, meshes: &[&Mesh]) -> Option<(Vec<[f32; 3]>, FileFaces)> {
    let faces = file_faces(text)?;
    let tobj_corners: usize = meshes.iter().map(|m| m.indices.len()).sum();
    if tobj_corners != faces.corners.len() {
        return None;
    }
    let count = faces.corners.iter().max().map_or(0, |&v| v as usize + 1);
    let mut positions: Vec<Option<[f32; 3]>> = vec![None; count];
    let tobj = meshes
        .iter()
        .flat_map(|m| m.indices.iter().map(|&i| m.positions.get(i as usize)));
    for (&v, p) in faces.corners.iter().zip(tobj) {
        let p = *p?;
        match &mut positions[v as usize] {
            slot @ None => *slot = Some(p),
            Some(q) if *q == p => {}
            Some(_) => return None,
        }
    }
    // A number no face uses takes no part in any triangle: any position will do.
    let positions = positions
        .into_iter()
        .map(Option::unwrap_or_default)
        .collect();
    Some((positions, faces))
}

/// Every `f` (and, as tobj reads them, `l`) line of three or more corners as a fan of
/// triangles by `v` numbers (1-based in the file, negative ones counting back from the `v`
/// lines read so far; a face may name a `v` line after it, as tobj allows). None where a
/// corner is not a number below the file's count of `v` lines: tobj would have failed.
pub(super) fn file_faces(text: &str) -> Option<FileFaces> {
    let mut faces = FileFaces {
        corners: Vec::new(),
        polygon: Vec::new(),
    };
    let (mut vertices, mut face) = (0i64, 0u32);
    let mut corners = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => vertices += 1,
            Some("f" | "l") => {
                corners.clear();
                for word in words {
                    let x: i64 = word.split('/').next()?.parse().ok()?;
                    let index = if x < 0 { vertices + x } else { x - 1 };
                    corners.push(u32::try_from(index).ok()?);
                }
                if corners.len() < 3 {
                    continue;
                }
                for k in 1..corners.len() - 1 {
                    faces
                        .corners
                        .extend([corners[0], corners[k], corners[k + 1]]);
                    faces.polygon.push(face);
                }
                face += 1;
            }
            _ => {}
        }
    }
    // One pass: a face may name a `v` line after it, so the count is known only now.
    let within = |&v: &u32| i64::from(v) < vertices;
    faces.corners.iter().all(within).then_some(faces)
}
