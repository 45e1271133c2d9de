//! Triangle meshes: OBJ loading, vertex-normal generation and procedural shapes.

mod cache;
mod check;
mod faces;
mod normals;
mod obj;
mod shapes;
mod stages;

pub use cache::{load_obj_cached, Cached, MeshCache, CACHED_FROM_BYTES};
pub use normals::{
    generate_normals, vertex_normals, Generation, NormalOptions, NormalSource, Weighting,
    OBJ_WELD_DEFAULT, SHAPE_WELD_DEFAULT,
};
pub use obj::{load_obj, load_obj_in, load_obj_with, LoadedObj, MeshPart};
pub use shapes::{cube, plane, sphere, torus, Shape, MAX_TESSELLATION};

/// An indexed triangle mesh in object space: one position and one unit normal per vertex,
/// three indices per triangle, counter-clockwise seen from outside.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The three vertex indices of triangle `t`.
    pub fn triangle(&self, t: usize) -> [usize; 3] {
        let i = &self.indices[3 * t..3 * t + 3];
        [i[0] as usize, i[1] as usize, i[2] as usize]
    }
}
