//! The eye-space scene packed into the blocks the shaders read (src/blocks.rs), in f32.

use bytemuck::{Pod, Zeroable};
use glam::{DMat3, DMat4, DVec3};

use super::slices::{self, Slice, SliceLimits};
use crate::blocks::{GpuDraw, GpuFrame, GpuLight, GpuMaterial};
use crate::depth_cue::DepthCue;
use crate::error::Result;
use crate::eye::EyeScene;
use crate::interface::{light_kind, params};
use crate::light::{cone_cos, Flaps, LightKind};
use crate::material::Material;
use crate::shading::{AttenuationForm, FlatMethod, LightAmbient, Overflow, SpecularModel, Viewer};

/// Interleaved vertex: position then normal (also read as `float vertex_data[]` by flat.vert).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct GpuVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

// `Light.position.w` holds the kind as a float (src/interface.rs has the codes).
const LIGHT_POINT: f32 = light_kind::POINT as f32;
const LIGHT_DIRECTIONAL: f32 = light_kind::DIRECTIONAL as f32;
const LIGHT_SPOT: f32 = light_kind::SPOT as f32;
const LIGHT_WARN: f32 = light_kind::WARN as f32;

/// Everything the pipelines read, as bytes-ready arrays.
pub struct Packed {
    pub frame: GpuFrame,
    pub lights: Vec<GpuLight>,
    pub draws: Vec<GpuDraw>,
    pub vertices: Vec<GpuVertex>,
    pub indices: Vec<u32>,
    /// Each object as one or more slices of the vertex and index arrays.
    pub slices: Vec<Slice>,
}

fn v4(v: DVec3, w: f32) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w]
}

/// Infinite flap bounds as ±f32::MAX: comparisons stay exact, and no infinity reaches a
/// shader compiled with fast-math assumptions.
fn bound(v: DVec3) -> [f32; 4] {
    let c = v.clamp(DVec3::splat(f32::MIN as f64), DVec3::splat(f32::MAX as f64));
    v4(c, 0.0)
}

fn m4(m: &DMat4) -> [[f32; 4]; 4] {
    m.as_mat4().to_cols_array_2d()
}

fn m3(m: &DMat3) -> [[f32; 4]; 4] {
    m4(&DMat4::from_mat3(*m))
}

fn material(m: &Material) -> GpuMaterial {
    GpuMaterial {
        ka: v4(m.ka, m.shininess as f32),
        kd: v4(m.kd, 0.0),
        ks: v4(m.ks, 0.0),
        ke: v4(m.ke, 0.0),
    }
}

/// The camera-dependent part: frame uniforms, lights and per-draw blocks.
pub struct Uniforms {
    pub frame: GpuFrame,
    pub lights: Vec<GpuLight>,
    pub draws: Vec<GpuDraw>,
}

/// Everything the pipelines read, each object cut into slices within `limits`.
pub fn pack(scene: &EyeScene, limits: SliceLimits) -> Result<Packed> {
    let Uniforms {
        frame,
        lights,
        draws,
    } = pack_uniforms(scene);
    let sliced = slices::pack(scene.draws.iter().map(|d| d.mesh), limits, |m, v| {
        GpuVertex {
            position: m.positions[v],
            // A mesh has one normal per position (src/mesh); a missing one must not panic.
            normal: m.normals.get(v).copied().unwrap_or_default(),
        }
    })?;
    Ok(Packed {
        frame,
        lights,
        draws,
        vertices: sliced.vertices,
        indices: sliced.indices,
        slices: sliced.slices,
    })
}

pub fn pack_uniforms(scene: &EyeScene) -> Uniforms {
    let cue = scene.depth_cue.unwrap_or(DepthCue::NONE);
    let frame = GpuFrame {
        projection: m4(&scene.projection),
        eye_to_world: m3(&scene.eye_to_world),
        global_ambient: v4(scene.global_ambient, 0.0),
        depth_cue_color: v4(cue.color, 0.0),
        depth_cue: [
            cue.front as f32,
            cue.back as f32,
            cue.front_scale as f32,
            cue.back_scale as f32,
        ],
        params: [
            scene.lights.len() as u32,
            match scene.model.specular {
                SpecularModel::Phong => params::SPECULAR_PHONG,
                SpecularModel::Blinn => params::SPECULAR_BLINN,
            },
            match scene.model.flat_method {
                FlatMethod::Centroid => params::FLAT_CENTROID,
                FlatMethod::VertexAverage => params::FLAT_VERTEX_AVERAGE,
            },
            match scene.model.overflow {
                Overflow::Clamp => params::OVERFLOW_CLAMP,
                Overflow::Scale => params::OVERFLOW_SCALE,
            },
        ],
        model: [
            (scene.model.light_ambient == LightAmbient::Constant) as u32,
            scene.model.two_sided as u32,
            (scene.model.viewer == Viewer::Infinite) as u32,
            scene.orthographic as u32,
        ],
        adaptive: [(scene.adaptive_tolerance / 255.0) as f32, 0.0, 0.0, 0.0],
    };
    // Sorted by kind (points, directional, spots, Warn's): the specialised light loops rely on it.
    let mut sorted: Vec<_> = scene.lights.iter().collect();
    sorted.sort_by_key(|l| match l.kind {
        LightKind::Point { .. } => 0,
        LightKind::Directional { .. } => 1,
        LightKind::Spot { .. } => 2,
        LightKind::Warn { .. } => 3,
    });
    let f_att_max = match scene.model.attenuation_form {
        AttenuationForm::Plain => f32::MAX,
        AttenuationForm::Clamped => 1.0,
    };
    let lights = sorted
        .into_iter()
        .map(|l| {
            // The inner cone's cosine: the outer one's (a hard edge) but for soft spots.
            let (position, direction, exponent, flaps, cos_inner) = match l.kind {
                LightKind::Point { position } => {
                    (v4(position, LIGHT_POINT), [0.0; 4], 0.0, Flaps::NONE, 0.0)
                }
                LightKind::Directional { direction } => (
                    [0.0, 0.0, 0.0, LIGHT_DIRECTIONAL],
                    v4(direction, 0.0),
                    0.0,
                    Flaps::NONE,
                    0.0,
                ),
                LightKind::Spot {
                    position,
                    direction,
                    cutoff_deg,
                    inner_cutoff_deg,
                    exponent,
                } => (
                    v4(position, LIGHT_SPOT),
                    v4(direction, cone_cos(cutoff_deg) as f32),
                    exponent as f32,
                    Flaps::NONE,
                    cone_cos(inner_cutoff_deg) as f32,
                ),
                LightKind::Warn {
                    position,
                    direction,
                    cutoff_deg,
                    exponent,
                    flaps,
                } => (
                    v4(position, LIGHT_WARN),
                    v4(direction, cone_cos(cutoff_deg) as f32),
                    exponent as f32,
                    flaps,
                    cone_cos(cutoff_deg) as f32,
                ),
            };
            let k = l.attenuation;
            GpuLight {
                position,
                direction,
                ambient: v4(l.ambient, exponent),
                diffuse: v4(l.diffuse, cos_inner),
                specular: v4(l.specular, 0.0),
                attenuation: [k.a as f32, k.b as f32, k.c as f32, f_att_max],
                flap_lo: bound(flaps.lo),
                flap_hi: bound(flaps.hi),
            }
        })
        .collect();
    let draws = scene
        .draws
        .iter()
        .map(|d| GpuDraw {
            model_view: m4(&d.model_view),
            normal_matrix: m3(&d.normal_matrix),
            material: material(&d.material),
        })
        .collect();
    Uniforms {
        frame,
        lights,
        draws,
    }
}
