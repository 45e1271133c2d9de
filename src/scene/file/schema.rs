//! The scene file's serde shape: what TOML deserializes into, before validation (file.rs turns
//! it into a `Scene`). Defaults live here with their fields; unknown fields are rejected.
//! Vectors are `Vec<f64>`, not `[f64; 3]`: serde would read a longer array's first three
//! numbers and drop the rest, so the validator checks each length and names the field.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Deserialize;

use crate::antialias::Filter;
use crate::encoding::Encoding;
use crate::mesh::{NormalSource, Weighting};
use crate::shading::{
    AttenuationForm, Cull, FlatMethod, Interpolation, LightAmbient, Overflow, ShadingMode,
    SpecularModel, Viewer,
};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SceneFile {
    #[serde(default)]
    pub(super) image: ImageFile,
    /// Required unless `[gltf]` names a file with a camera (or one is framed for it).
    pub(super) camera: Option<CameraFile>,
    /// A glTF file as the whole scene: its meshes, camera and lights.
    pub(super) gltf: Option<GltfFile>,
    #[serde(default)]
    pub(super) shading: ShadingFile,
    pub(super) depth_cue: Option<DepthCueFile>,
    #[serde(default)]
    pub(super) objects: Vec<ObjectFile>,
    #[serde(default)]
    pub(super) lights: Vec<LightFile>,
}

/// `[gltf]`: a glTF file as the scene's geometry, camera and lights.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct GltfFile {
    /// A `.gltf` or `.glb` file, relative to the scene file.
    pub(super) file: PathBuf,
    /// Which of the file's cameras (its index in `cameras`); the first a node uses if left out.
    pub(super) camera: Option<i64>,
    /// Multiplies every light's intensity (an exposure).
    #[serde(default = "default_light_scale")]
    pub(super) light_scale: f64,
    /// Where the file has no lights: one directional light from the camera.
    #[serde(default)]
    pub(super) headlight: bool,
    pub(super) material: Option<MaterialFile>,
    #[serde(default)]
    pub(super) part_materials: BTreeMap<String, MaterialFile>,
    pub(super) normals: Option<NormalsFile>,
}

pub(super) fn default_light_scale() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DepthCueFile {
    pub(super) color: Vec<f64>,
    pub(super) front: f64,
    pub(super) back: f64,
    #[serde(default = "default_front_scale")]
    pub(super) front_scale: f64,
    #[serde(default)]
    pub(super) back_scale: f64,
}

pub(super) fn default_front_scale() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(super) struct ImageFile {
    pub(super) width: i64,
    pub(super) height: i64,
    pub(super) background: Vec<f64>,
    pub(super) msaa: i64,
    pub(super) supersample: i64,
    pub(super) filter: Filter,
    pub(super) encoding: Encoding,
}

impl Default for ImageFile {
    fn default() -> Self {
        ImageFile {
            width: 640,
            height: 480,
            background: zero3(),
            msaa: 1,
            supersample: 1,
            filter: Filter::Box,
            encoding: Encoding::Linear,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CameraFile {
    pub(super) eye: Vec<f64>,
    pub(super) target: Vec<f64>,
    #[serde(default = "default_up")]
    pub(super) up: Vec<f64>,
    #[serde(default = "default_fov")]
    pub(super) fov_y_deg: f64,
    #[serde(default = "default_near")]
    pub(super) near: f64,
    #[serde(default = "default_far")]
    pub(super) far: f64,
    #[serde(default)]
    pub(super) projection: ProjectionFile,
    /// Orthographic: the view's height in world units.
    pub(super) height: Option<f64>,
}

#[derive(Debug, Deserialize, Clone, Copy, Default, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(super) enum ProjectionFile {
    #[default]
    Perspective,
    Orthographic,
}

pub(super) fn zero3() -> Vec<f64> {
    vec![0.0; 3]
}
pub(super) fn default_up() -> Vec<f64> {
    vec![0.0, 1.0, 0.0]
}
pub(super) fn default_fov() -> f64 {
    45.0
}
pub(super) fn default_near() -> f64 {
    0.1
}
pub(super) fn default_far() -> f64 {
    100.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(super) struct ShadingFile {
    pub(super) mode: ShadingMode,
    pub(super) specular: SpecularModel,
    pub(super) flat_method: FlatMethod,
    pub(super) interpolation: Interpolation,
    pub(super) global_ambient: Vec<f64>,
    pub(super) overflow: Overflow,
    pub(super) attenuation: AttenuationForm,
    pub(super) light_ambient: LightAmbient,
    pub(super) two_sided: bool,
    pub(super) cull: Cull,
    /// Local for a perspective camera, infinite for an orthographic one, where not given.
    pub(super) viewer: Option<Viewer>,
    /// The adaptive mode's tolerance, in 8-bit steps.
    pub(super) adaptive_tolerance: f64,
}

impl Default for ShadingFile {
    fn default() -> Self {
        ShadingFile {
            mode: ShadingMode::DEFAULT,
            specular: SpecularModel::Phong,
            flat_method: FlatMethod::Centroid,
            interpolation: Interpolation::Perspective,
            global_ambient: vec![0.1; 3],
            overflow: Overflow::Clamp,
            attenuation: AttenuationForm::Plain,
            light_ambient: LightAmbient::Attenuated,
            two_sided: false,
            cull: Cull::None,
            viewer: None,
            adaptive_tolerance: crate::shading::DEFAULT_ADAPTIVE_TOLERANCE,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObjectFile {
    pub(super) name: Option<String>,
    /// An OBJ or glTF (`.gltf`, `.glb`) file, relative to the scene file.
    pub(super) mesh: Option<PathBuf>,
    pub(super) shape: Option<ShapeFile>,
    #[serde(default = "zero3")]
    pub(super) translate: Vec<f64>,
    #[serde(default = "zero3")]
    pub(super) rotate_deg: Vec<f64>,
    #[serde(default)]
    pub(super) scale: Scale,
    pub(super) material: Option<MaterialFile>,
    /// Per-part overrides, by the OBJ's object or group name, applied after `material`.
    #[serde(default)]
    pub(super) part_materials: BTreeMap<String, MaterialFile>,
    pub(super) normals: Option<NormalsFile>,
}

/// How the object's vertex normals are made; every field optional.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "normals must be a table, e.g. { weighting = \"angle\", crease_deg = 30.0 }"
)]
pub(super) struct NormalsFile {
    #[serde(default)]
    pub(super) source: NormalSource,
    #[serde(default)]
    pub(super) weighting: Weighting,
    pub(super) crease_deg: Option<f64>,
    /// Whether equal coordinates are one vertex; left out, the mesh kind's default.
    pub(super) weld: Option<Weld>,
}

/// A boolean; a wrong type gets a message that says what each value does.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(
    untagged,
    expecting = "weld must be true (vertices with equal coordinates are one) or false (only \
                 the mesh's own vertex numbers join faces)"
)]
pub(super) enum Weld {
    Value(bool),
}

#[derive(Debug, Deserialize)]
#[serde(untagged, expecting = "scale must be a number or [x, y, z]")]
pub(super) enum Scale {
    Uniform(f64),
    PerAxis(Vec<f64>),
}

impl Default for Scale {
    fn default() -> Self {
        Scale::Uniform(1.0)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "lowercase")]
pub(super) enum ShapeFile {
    Sphere {
        #[serde(default = "default_segments")]
        segments: i64,
        rings: Option<i64>,
    },
    Torus {
        #[serde(default = "default_major")]
        major_radius: f64,
        #[serde(default = "default_minor")]
        minor_radius: f64,
        #[serde(default = "default_segments")]
        segments: i64,
        sides: Option<i64>,
    },
    Plane {
        #[serde(default = "default_plane_size")]
        size: f64,
        #[serde(default = "default_divisions")]
        divisions: i64,
    },
    Cube {
        #[serde(default = "default_cube_size")]
        size: f64,
    },
}

pub(super) fn default_segments() -> i64 {
    64
}
pub(super) fn default_major() -> f64 {
    1.0
}
pub(super) fn default_minor() -> f64 {
    0.35
}
pub(super) fn default_plane_size() -> f64 {
    10.0
}
pub(super) fn default_divisions() -> i64 {
    1
}
pub(super) fn default_cube_size() -> f64 {
    1.0
}

/// Every field optional: what is given overrides the mesh's MTL material or the default.
/// Either the k coefficients directly, or a base color with factors (seed 000), or both where
/// they do not name the same coefficient.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialFile {
    pub(super) preset: Option<Preset>,
    /// Od: the base color ka and kd derive from.
    pub(super) color: Option<Vec<f64>>,
    /// Factors: ka = ambient·Od, kd = diffuse·Od, ks = specular·Os.
    pub(super) ambient: Option<Factor>,
    pub(super) diffuse: Option<Factor>,
    pub(super) specular: Option<Factor>,
    /// Os: the specular color (seed 002); white by default, as in Phong's model.
    pub(super) specular_color: Option<Vec<f64>>,
    pub(super) ka: Option<Vec<f64>>,
    pub(super) kd: Option<Vec<f64>>,
    pub(super) ks: Option<Vec<f64>>,
    pub(super) ke: Option<Vec<f64>>,
    pub(super) shininess: Option<f64>,
}

/// One number; a wrong type gets a message that points to the RGB fields.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(
    untagged,
    expecting = "a factor must be one number (ka = ambient·color); for an RGB value use ka, kd or ks"
)]
pub(super) enum Factor {
    Value(f64),
}

/// The seeds' material table (seed 000): factors ka, kd, ks and the exponent e.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
pub(super) enum Preset {
    /// 0.1 1.0 0.0 1: diffuse only.
    Matte,
    /// 0.1 0.0 1.0 500: specular only, a tight highlight.
    Glossy,
    /// 0.1 0.5 0.3 10: both, a broad highlight.
    Plastic,
}

impl Preset {
    /// (ambient, diffuse, specular) factors and the exponent.
    pub(super) fn factors(self) -> ([f64; 3], f64) {
        match self {
            Preset::Matte => ([0.1, 1.0, 0.0], 1.0),
            Preset::Glossy => ([0.1, 0.0, 1.0], 500.0),
            Preset::Plastic => ([0.1, 0.5, 0.3], 10.0),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LightFile {
    pub(super) kind: LightKindFile,
    pub(super) position: Option<Vec<f64>>,
    pub(super) direction: Option<Vec<f64>>,
    #[serde(default = "zero3")]
    pub(super) ambient: Vec<f64>,
    #[serde(default = "default_white")]
    pub(super) diffuse: Vec<f64>,
    #[serde(default = "default_white")]
    pub(super) specular: Vec<f64>,
    #[serde(default = "default_attenuation")]
    pub(super) attenuation: Vec<f64>,
    pub(super) cutoff_deg: Option<f64>,
    /// Spot lights: the inner cone of a soft edge, full intensity inside it.
    pub(super) inner_cutoff_deg: Option<f64>,
    pub(super) exponent: Option<f64>,
    pub(super) flaps: Option<FlapsFile>,
}

/// Warn's flaps: world-space [min, max] ranges; an axis left out is unbounded.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FlapsFile {
    pub(super) x: Option<Vec<f64>>,
    pub(super) y: Option<Vec<f64>>,
    pub(super) z: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub(super) enum LightKindFile {
    Point,
    Directional,
    Spot,
    Warn,
}

pub(super) fn default_white() -> Vec<f64> {
    vec![1.0; 3]
}
pub(super) fn default_attenuation() -> Vec<f64> {
    vec![1.0, 0.0, 0.0]
}
