//! One glTF primitive as a vkshade mesh: its triangles (strips and fans unrolled), positions
//! and normals carried through the node's world matrix, every accessor checked against its
//! buffer and every index against the vertices before it is used.

use glam::{DMat3, DMat4, DVec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::{Mode, Semantic};

use crate::mesh::{generate_normals, Mesh, NormalOptions, NormalSource};

/// Why a primitive cannot be used (an error), or was dropped (a warning).
pub(super) enum Problem {
    Fatal(String),
    Dropped(String),
}

/// The primitive `p` under `world`, its normals as `normals` says: the file's (carried by the
/// inverse transpose) where it has usable ones and the source is the file's, else generated
/// from the placed triangles, welded only where `normals.weld` asks (a glTF's indices are its
/// topology, as an OBJ's).
pub(super) fn primitive_mesh(
    p: &gltf::Primitive,
    world: &DMat4,
    buffers: &[Vec<u8>],
    normals: &NormalOptions,
) -> Result<Mesh, Problem> {
    let reader = p.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let Some(position) = p.get(&Semantic::Positions) else {
        return Err(Problem::Dropped("has no POSITION: dropped".into()));
    };
    let positions = vec3s(&position, "POSITION", buffers, || reader.read_positions())?;
    let corners: Vec<u32> = match p.indices() {
        Some(accessor) => {
            if !matches!(
                accessor.data_type(),
                DataType::U8 | DataType::U16 | DataType::U32
            ) || accessor.dimensions() != Dimensions::Scalar
            {
                return Err(Problem::Fatal(format!(
                    "indices (accessor {}) is {:?} {:?}: indices are unsigned SCALARs; re-export the mesh",
                    accessor.index(),
                    accessor.data_type(),
                    accessor.dimensions()
                )));
            }
            readable(&accessor, buffers)?;
            let read: Vec<u32> = reader
                .read_indices()
                .ok_or_else(|| outside(&accessor))?
                .into_u32()
                .collect();
            if read.len() != accessor.count() {
                return Err(outside(&accessor));
            }
            if let Some(bad) = read.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(Problem::Fatal(format!(
                    "indices (accessor {}) holds {bad}, past its {} vertices: re-export the mesh",
                    accessor.index(),
                    positions.len()
                )));
            }
            read
        }
        None => (0..positions.len() as u32).collect(),
    };
    let mut indices = triangles(p.mode(), &corners)?;

    let linear = DMat3::from_mat4(*world);
    let det = linear.determinant();
    // A mirroring node turns counter-clockwise triangles clockwise: turn them back.
    if det < 0.0 {
        for t in indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    let placed: Vec<[f32; 3]> = positions
        .iter()
        .map(|&v| {
            let w = world.transform_point3(DVec3::from_array(v.map(f64::from)));
            [w.x as f32, w.y as f32, w.z as f32]
        })
        .collect();
    if let Some(k) = placed.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
        return Err(Problem::Fatal(format!(
            "POSITION (accessor {}) vertex {k} is not finite where its node places it: fix the \
             mesh or the node's transform",
            position.index()
        )));
    }

    let file_normals = match (normals.source, p.get(&Semantic::Normals)) {
        (NormalSource::File, Some(accessor)) if det.is_normal() => {
            let read = vec3s(&accessor, "NORMAL", buffers, || reader.read_normals())?;
            if read.len() != positions.len() {
                return Err(Problem::Fatal(format!(
                    "NORMAL (accessor {}) has {} elements for {} positions: glTF gives every \
                     vertex one of each; re-export the mesh",
                    accessor.index(),
                    read.len(),
                    positions.len()
                )));
            }
            let carry = linear.inverse().transpose();
            read.iter()
                .map(|&n| {
                    let n = carry * DVec3::from_array(n.map(f64::from));
                    let n = n.try_normalize()?;
                    Some([n.x as f32, n.y as f32, n.z as f32])
                })
                .collect::<Option<Vec<_>>>()
        }
        _ => None,
    };
    Ok(match file_normals {
        Some(normals) => Mesh {
            positions: placed,
            normals,
            indices,
        },
        None => generate_normals(&placed, &indices, &[], &normals.generation(false)),
    })
}

/// The float VEC3s of accessor `a` (the primitive's `semantic`), checked before `read` reads
/// them.
fn vec3s<I: Iterator<Item = [f32; 3]>>(
    a: &gltf::Accessor,
    semantic: &str,
    buffers: &[Vec<u8>],
    read: impl FnOnce() -> Option<I>,
) -> Result<Vec<[f32; 3]>, Problem> {
    float_vec3(a, semantic)?;
    readable(a, buffers)?;
    let values: Vec<[f32; 3]> = read().ok_or_else(|| outside(a))?.collect();
    if values.len() != a.count() {
        return Err(outside(a));
    }
    Ok(values)
}

/// The accessor must hold float VEC3s (not KHR_mesh_quantization's integers).
fn float_vec3(a: &gltf::Accessor, semantic: &str) -> Result<(), Problem> {
    if a.data_type() == DataType::F32 && a.dimensions() == Dimensions::Vec3 && !a.normalized() {
        Ok(())
    } else {
        Err(Problem::Fatal(format!(
            "{semantic} (accessor {}) is {:?} {:?}, not float VEC3: vkshade reads float \
             positions and normals; export without quantization",
            a.index(),
            a.data_type(),
            a.dimensions()
        )))
    }
}

/// The accessor's elements lie inside its buffer view, and the view inside its buffer: the
/// crate's reader computes these ranges unchecked (a zero count or a huge one overflows).
fn readable(a: &gltf::Accessor, buffers: &[Vec<u8>]) -> Result<(), Problem> {
    let fatal = |m: String| Err(Problem::Fatal(format!("accessor {}: {m}", a.index())));
    if a.sparse().is_some() {
        return fatal(
            "is sparse, which vkshade does not read: export without sparse accessors".into(),
        );
    }
    let Some(view) = a.view() else {
        return fatal("has no bufferView (all zeros): give it one, or re-export the mesh".into());
    };
    if a.count() == 0 {
        return fatal("has count 0: glTF requires at least 1; re-export the mesh".into());
    }
    let size = a.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return fatal(format!(
            "its bufferView's byteStride {stride} is less than its element size {size}: re-export the mesh"
        ));
    }
    let buffer = buffers.get(view.buffer().index()).map_or(0, Vec::len);
    let view_fits = view
        .offset()
        .checked_add(view.length())
        .is_some_and(|end| end <= buffer);
    let elements_fit = (a.count() - 1)
        .checked_mul(stride)
        .and_then(|x| x.checked_add(size))
        .and_then(|x| x.checked_add(a.offset()))
        .is_some_and(|end| end <= view.length());
    if view_fits && elements_fit {
        Ok(())
    } else {
        Err(outside(a))
    }
}

fn outside(a: &gltf::Accessor) -> Problem {
    Problem::Fatal(format!(
        "accessor {} ({} elements) reaches past its buffer view or buffer: the file is cut short \
         or broken; re-export it",
        a.index(),
        a.count()
    ))
}

/// Three indices per triangle from a primitive's corners: lists as they are, strips and fans
/// unrolled counter-clockwise (glTF's rules), points and lines dropped.
fn triangles(mode: Mode, c: &[u32]) -> Result<Vec<u32>, Problem> {
    Ok(match mode {
        Mode::Triangles => c[..c.len() / 3 * 3].to_vec(),
        // Triangle i of a strip is (i, i+1, i+2), every odd one turned back to counter-clockwise.
        Mode::TriangleStrip => (0..c.len().saturating_sub(2))
            .flat_map(|i| match i % 2 {
                0 => [c[i], c[i + 1], c[i + 2]],
                _ => [c[i + 1], c[i], c[i + 2]],
            })
            .collect(),
        Mode::TriangleFan => (1..c.len().saturating_sub(1))
            .flat_map(|i| [c[0], c[i], c[i + 1]])
            .collect(),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => {
            return Err(Problem::Dropped(format!(
                "is drawn as {mode:?}, not triangles: dropped"
            )))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_unroll_counter_clockwise() {
        let Ok(strip) = triangles(Mode::TriangleStrip, &[0, 1, 2, 3]) else {
            panic!()
        };
        assert_eq!(strip, [0, 1, 2, 2, 1, 3]);
        let Ok(fan) = triangles(Mode::TriangleFan, &[0, 1, 2, 3]) else {
            panic!()
        };
        assert_eq!(fan, [0, 1, 2, 0, 2, 3]);
        let Ok(list) = triangles(Mode::Triangles, &[0, 1, 2, 3]) else {
            panic!()
        };
        assert_eq!(list, [0, 1, 2], "a trailing partial triangle is dropped");
        assert!(matches!(
            triangles(Mode::Lines, &[0, 1]),
            Err(Problem::Dropped(_))
        ));
    }
}
