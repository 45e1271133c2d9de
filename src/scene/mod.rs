//! The scene: camera, lights, materials and objects, as plain validated data.

mod camera;
mod file;

use glam::{DMat4, DVec3};

pub use crate::depth_cue::DepthCue;
pub use crate::light::{cone_cos, spot_edge, Attenuation, Flaps, Light, LightKind};
pub use crate::material::Material;
pub(crate) use crate::values::{exact, point_problem};
pub use crate::values::{
    MAX_ANGLE_DEG, MAX_ATTENUATION, MAX_COORDINATE, MAX_DEPTH, MAX_FOV_DEG, MIN_FOV_DEG, MIN_NEAR,
    MIN_SIZE,
};
pub use camera::{Camera, Projection};
pub use file::{load, load_cached, load_within, parse, parse_within};
pub(crate) use file::{toml_error, unit_vector};

use crate::antialias::Antialias;
use crate::encoding::Encoding;
use crate::mesh::{Mesh, Shape};
use crate::shading::{ModelChoices, ShadingMode};

/// A validated scene with its meshes loaded. Plain data: nothing here knows about Vulkan.
#[derive(Debug, Clone)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    /// Color of pixels no object covers.
    pub background: DVec3,
    /// Multisampling and supersampling.
    pub antialias: Antialias,
    /// How the model's values become 8- and 16-bit pixel values (float output is unencoded).
    pub encoding: Encoding,
    pub camera: Camera,
    pub mode: ShadingMode,
    /// Specular model, flat method, interpolation, overflow rule and attenuation form.
    pub model: ModelChoices,
    /// The scene-wide ambient intensity Ia (the ka·Ia term outside the light sum).
    pub global_ambient: DVec3,
    pub depth_cue: Option<DepthCue>,
    /// The adaptive mode's tolerance, in 8-bit steps.
    pub adaptive_tolerance: f64,
    pub objects: Vec<Object>,
    pub lights: Vec<Light>,
    /// The memory budget's estimate of what loading the geometry held (OBJ parsing and
    /// generated normals counted); 0 for a scene built in code.
    pub loading_bytes: u64,
}

impl Scene {
    pub fn aspect(&self) -> f64 {
        self.width as f64 / self.height as f64
    }

    pub fn triangle_count(&self) -> usize {
        self.objects
            .iter()
            .flat_map(|o| &o.parts)
            .map(|p| p.mesh.triangle_count())
            .sum()
    }

    pub fn vertex_count(&self) -> usize {
        self.objects
            .iter()
            .flat_map(|o| &o.parts)
            .map(|p| p.mesh.positions.len())
            .sum()
    }
}

/// One placed object: one or more meshes (an OBJ may hold several), each with its material.
#[derive(Debug, Clone)]
pub struct Object {
    pub name: String,
    pub parts: Vec<Part>,
    /// Object to world.
    pub transform: DMat4,
}

impl Object {
    /// The world-space bounds of the object's vertices, lowest and highest corner (infinite
    /// and inverted for an object without vertices).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let to_world = |v: &[f32; 3]| {
            self.transform
                .transform_point3(DVec3::from_array(v.map(f64::from)))
        };
        self.parts
            .iter()
            .flat_map(|p| p.mesh.positions.iter().map(to_world))
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p), hi.max(p))
            })
    }
}

#[derive(Debug, Clone)]
pub struct Part {
    pub name: String,
    pub mesh: Mesh,
    pub material: Material,
    /// The exact surface `mesh` tessellates, for procedural shapes (the reference ray-casts it).
    pub shape: Option<Shape>,
}

impl Scene {
    /// The memory its geometry takes in all its copies (`budget::geometry_bytes`), or what
    /// loading it held, if more.
    pub fn geometry_bytes(&self) -> u64 {
        let (vertices, triangles) = (self.vertex_count() as u64, self.triangle_count() as u64);
        crate::budget::geometry_bytes(vertices, triangles).max(self.loading_bytes)
    }
}
