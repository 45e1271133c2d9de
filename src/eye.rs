//! The scene moved into eye space, in f64: what both the GPU and the f64 reference evaluate.
//!
//! Matrices are composed here in f64 (view × model) so far-from-origin scenes keep their precision;
//! the GPU receives the products as f32, camera-relative.

use glam::{DMat3, DMat4, DVec3};

use crate::antialias::Antialias;
use crate::mesh::{Mesh, Shape};
use crate::scene::{DepthCue, Flaps, Light, LightKind, Material, Scene};
use crate::shading::ModelChoices;

/// One mesh to draw, with its eye-space transforms.
#[derive(Debug, Clone, Copy)]
pub struct EyeDraw<'a> {
    pub mesh: &'a Mesh,
    /// The exact surface the mesh approximates, where there is one (procedural shapes).
    pub shape: Option<Shape>,
    pub material: Material,
    /// Object to eye space.
    pub model_view: DMat4,
    /// Maps object-space normals to eye space (up to a positive scale: renormalise after).
    pub normal_matrix: DMat3,
}

#[derive(Debug, Clone)]
pub struct EyeScene<'a> {
    pub width: u32,
    pub height: u32,
    pub background: DVec3,
    pub antialias: Antialias,
    pub projection: DMat4,
    /// Parallel rays along −z (an orthographic camera) rather than rays from the eye.
    pub orthographic: bool,
    pub global_ambient: DVec3,
    pub model: ModelChoices,
    pub depth_cue: Option<DepthCue>,
    /// The adaptive mode's tolerance, in 8-bit steps.
    pub adaptive_tolerance: f64,
    /// Rotates eye-space vectors onto the world axes: with it, Warn's flaps (stored relative to
    /// the camera) are tested without leaving camera-relative coordinates.
    pub eye_to_world: DMat3,
    /// Lights with positions and directions in eye space.
    pub lights: Vec<Light>,
    pub draws: Vec<EyeDraw<'a>>,
}

impl<'a> EyeScene<'a> {
    pub fn new(scene: &'a Scene) -> Self {
        let view = scene.camera.view();
        let lights = scene
            .lights
            .iter()
            .map(|l| light_to_eye(l, &view, scene.camera.eye))
            .collect();
        let draws = scene
            .objects
            .iter()
            .flat_map(|o| {
                let model_view = view * o.transform;
                let normal_matrix = normal_matrix(&model_view);
                o.parts.iter().map(move |p| EyeDraw {
                    mesh: &p.mesh,
                    shape: p.shape,
                    material: p.material,
                    model_view,
                    normal_matrix,
                })
            })
            .collect();
        EyeScene {
            width: scene.width,
            height: scene.height,
            background: scene.background,
            antialias: scene.antialias,
            projection: scene.camera.projection(scene.aspect()),
            orthographic: scene.camera.is_orthographic(),
            global_ambient: scene.global_ambient,
            model: scene.model,
            depth_cue: scene.depth_cue,
            adaptive_tolerance: scene.adaptive_tolerance,
            eye_to_world: DMat3::from_mat4(view).transpose(),
            lights,
            draws,
        }
    }
}

/// The inverse transpose of the upper 3×3, computed as the cofactor matrix times sign(det):
/// the same direction, but with no division by the determinant, so a near-singular model
/// matrix still gives finite normals. Scaled so its largest entry is 1 (directions do not
/// change), so a tiny or huge scale cannot underflow or overflow it in f32.
pub fn normal_matrix(m: &DMat4) -> DMat3 {
    let a = DMat3::from_mat4(*m);
    let cof = DMat3::from_cols(
        a.y_axis.cross(a.z_axis),
        a.z_axis.cross(a.x_axis),
        a.x_axis.cross(a.y_axis),
    );
    let largest = cof.abs().to_cols_array().into_iter().fold(0.0, f64::max);
    let scale = if largest > 0.0 { 1.0 / largest } else { 1.0 };
    if a.determinant() < 0.0 {
        cof * -scale
    } else {
        cof * scale
    }
}

/// `camera` is the eye's world position: flaps become ranges relative to it (f64 subtraction
/// here, so a scene far from the origin keeps its precision in f32 on the GPU).
fn light_to_eye(l: &Light, view: &DMat4, camera: DVec3) -> Light {
    let point = |p: DVec3| view.transform_point3(p);
    let dir = |d: DVec3| view.transform_vector3(d).normalize();
    let kind = match l.kind {
        LightKind::Point { position } => LightKind::Point {
            position: point(position),
        },
        LightKind::Directional { direction } => LightKind::Directional {
            direction: dir(direction),
        },
        LightKind::Spot {
            position,
            direction,
            cutoff_deg,
            inner_cutoff_deg,
            exponent,
        } => LightKind::Spot {
            position: point(position),
            direction: dir(direction),
            cutoff_deg,
            inner_cutoff_deg,
            exponent,
        },
        LightKind::Warn {
            position,
            direction,
            cutoff_deg,
            exponent,
            flaps,
        } => LightKind::Warn {
            position: point(position),
            direction: dir(direction),
            cutoff_deg,
            exponent,
            flaps: Flaps {
                lo: flaps.lo - camera,
                hi: flaps.hi - camera,
            },
        },
    };
    Light { kind, ..*l }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_matrix_is_inverse_transpose_direction() {
        let m = DMat4::from_scale_rotation_translation(
            DVec3::new(1000.0, 1.0, 0.001),
            glam::DQuat::from_rotation_y(0.3),
            DVec3::new(5.0, -2.0, 1.0),
        );
        let expect = DMat3::from_mat4(m).inverse().transpose();
        let got = normal_matrix(&m);
        for n in [DVec3::X, DVec3::Y, DVec3::new(1.0, 2.0, -3.0).normalize()] {
            let a = (expect * n).normalize();
            let b = (got * n).normalize();
            assert!((a - b).length() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn mirroring_keeps_normal_orientation() {
        let m = DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0));
        let n = normal_matrix(&m) * DVec3::X;
        assert!((n.normalize() - DVec3::NEG_X).length() < 1e-12);
    }
}
