//! The scene file's `[gltf]`: a glTF file as the whole scene. Its meshes become one object at
//! the origin (the file's world is the scene's), its camera the scene's camera unless
//! `[camera]` gives one, its KHR_lights_punctual lights join `[[lights]]`. The mapping rules
//! are in README.md (glTF).

use std::f64::consts::PI;
use std::path::Path;

use glam::DVec3;

use super::meshes::SceneParts;
use super::schema::{CameraFile, GltfFile, ObjectFile, Scale};
use super::{unit_vector, Validator};
use crate::error::Result;
use crate::gltf::{CameraProjection, GltfCamera, GltfLight, GltfLightKind};
use crate::scene::{Attenuation, Camera, Light, LightKind, Object, Projection};
use crate::values::{num, point_problem, MIN_NEAR};

/// A framed camera's vertical field of view, where the file has no camera.
const FRAMED_FOV_DEG: f64 = 45.0;

impl Validator<'_> {
    /// The `[gltf]` table's object, camera and lights. `camera` is the scene's `[camera]`, if
    /// it has one; `aspect` the image's.
    pub(super) fn gltf_scene(
        &self,
        g: GltfFile,
        camera: Option<&CameraFile>,
        aspect: f64,
        base: &Path,
    ) -> Result<(Object, Camera, Vec<Light>)> {
        if !(g.light_scale.is_finite() && g.light_scale >= 0.0) {
            return Err(self.err(
                "gltf.light_scale",
                format!(
                    "{} must be a finite number ≥ 0 (1 keeps the file's intensities)",
                    num(g.light_scale)
                ),
            ));
        }
        if !crate::gltf::is_gltf(&g.file) {
            return Err(self.err(
                "gltf.file",
                format!(
                    "{} is not a glTF file (.gltf or .glb): an OBJ belongs in [[objects]] mesh = ...",
                    super::one_line(&crate::input::shown(&g.file), 1000)
                ),
            ));
        }
        let as_object = ObjectFile {
            name: None,
            mesh: Some(g.file.clone()),
            shape: None,
            translate: vec![0.0; 3],
            rotate_deg: vec![0.0; 3],
            scale: Scale::Uniform(1.0),
            material: g.material,
            part_materials: g.part_materials,
            normals: g.normals,
        };
        let shown_file = super::one_line(&crate::input::shown(&base.join(&g.file)), 1000);
        // Fields inside the file are named after it: `gltf.file: x.glb: lights[2] (spot)`.
        let in_file = format!("gltf.file: {shown_file}: ");
        let (object, parts) = self.object("gltf", "file", as_object, base)?;
        let SceneParts { cameras, lights } = parts.unwrap_or(SceneParts {
            cameras: Vec::new(),
            lights: Vec::new(),
        });
        let (lo, hi) = object.bounds();
        let camera = match (camera, g.camera) {
            (Some(_), Some(_)) => return Err(self.err(
                "gltf.camera",
                "the scene has a [camera] too: remove one of them ([camera] replaces the file's)",
            )),
            (Some(c), None) => self.camera(c)?,
            (None, Some(k)) => {
                let Some(c) = cameras.iter().find(|c| c.index as i64 == k) else {
                    let have: Vec<String> = cameras
                        .iter()
                        .map(|c| format!("{} ({})", c.index, c.name))
                        .collect();
                    return Err(self.err(
                        "gltf.camera",
                        format!(
                            "{k} names no camera a node of the file's scene uses: {}",
                            if have.is_empty() {
                                "it has none; remove gltf.camera to frame the scene".into()
                            } else {
                                format!("use one of {}", have.join(", "))
                            }
                        ),
                    ));
                };
                self.file_camera(c, aspect, lo, hi, &in_file)?
            }
            (None, None) => match cameras.first() {
                Some(c) => self.file_camera(c, aspect, lo, hi, &in_file)?,
                None => {
                    log::warn!(
                        "{}: gltf.file: the file has no camera: framing its bounds from +z with a {FRAMED_FOV_DEG}° view (add [camera] to choose)",
                        crate::input::shown(self.file)
                    );
                    framed(lo, hi, aspect)
                }
            },
        };
        let mut out = lights
            .iter()
            .map(|l| self.file_light(l, g.light_scale, &in_file))
            .collect::<Result<Vec<_>>>()?;
        if out.is_empty() && g.headlight {
            let forward = unit_vector(camera.target - camera.eye).unwrap_or(DVec3::NEG_Z);
            out.push(Light {
                kind: LightKind::Directional { direction: forward },
                ambient: DVec3::ZERO,
                diffuse: DVec3::ONE,
                specular: DVec3::ONE,
                attenuation: Attenuation::NONE,
            });
        }
        Ok((object, camera, out))
    }

    /// A glTF camera as the scene's: eye at the node, looking down its −z, up its +y; the
    /// target on the view axis at the bounds' centre depth; no zfar (an infinite projection) a
    /// far plane past the farthest corner of the bounds.
    fn file_camera(
        &self,
        c: &GltfCamera,
        aspect: f64,
        lo: DVec3,
        hi: DVec3,
        in_file: &str,
    ) -> Result<Camera> {
        let eye = c.world.transform_point3(DVec3::ZERO);
        let forward = unit_vector(c.world.transform_vector3(DVec3::NEG_Z)).unwrap_or(DVec3::NEG_Z);
        let up = unit_vector(c.world.transform_vector3(DVec3::Y)).unwrap_or(DVec3::Y);
        let depth = (0.5 * (lo + hi) - eye).dot(forward);
        let target = eye + forward * if depth > 0.0 { depth } else { 1.0 };
        let farthest = corners(lo, hi)
            .iter()
            .map(|p| (*p - eye).length())
            .fold(0.0_f64, f64::max);
        let field = format!("{in_file}cameras[{}] ({})", c.index, c.name);
        let (fov_y_deg, near, far, projection, file_aspect) = match c.projection {
            CameraProjection::Perspective {
                yfov_rad,
                aspect,
                znear,
                zfar,
            } => {
                let far = zfar.unwrap_or_else(|| (2.0 * farthest).max(znear * 1e4));
                (
                    yfov_rad.to_degrees(),
                    znear,
                    far,
                    Projection::Perspective,
                    aspect,
                )
            }
            CameraProjection::Orthographic {
                xmag,
                ymag,
                znear,
                zfar,
            } => {
                // glTF allows an orthographic znear of 0; vkshade's depth needs it above 0.
                let height = 2.0 * ymag.abs();
                (
                    FRAMED_FOV_DEG,
                    znear.max(MIN_NEAR),
                    zfar,
                    Projection::Orthographic { height },
                    Some(xmag.abs() / ymag.abs()),
                )
            }
        };
        if let Some(a) = file_aspect.filter(|a| (a / aspect - 1.0).abs() > 0.01) {
            log::warn!(
                "{}: {field}: its aspect ratio is {a:.4}, the image's {aspect:.4}: the view keeps its height and shows more or less at the sides; set [image] width/height to match",
                crate::input::shown(self.file)
            );
        }
        let camera = Camera {
            eye,
            target,
            up,
            fov_y_deg,
            near,
            far,
            projection,
        };
        match camera.problem() {
            Some((what, message)) => Err(self.err(format!("{field}.{what}"), message)),
            None => Ok(camera),
        }
    }

    /// A KHR_lights_punctual light in the classic model: Id = Is = color · intensity ·
    /// `scale` / π, no ambient part; point and spot lights fall off as 1/d² (attenuation
    /// [0, 0, 1]); a spot's cones become the soft spot's cutoff and inner cone, with no cos^e
    /// falloff. `range` has no counterpart: it is warned about and ignored.
    fn file_light(&self, l: &GltfLight, scale: f64, in_file: &str) -> Result<Light> {
        let field = format!("{in_file}lights[{}] ({})", l.index, l.name);
        let intensity = l.intensity * scale / PI;
        let rgb = DVec3::from_array(l.color) * intensity;
        let rgb = self.color(&format!("{field}.color·intensity"), &rgb.to_array())?;
        let position = l.world.transform_point3(DVec3::ZERO);
        let direction = unit_vector(l.world.transform_vector3(DVec3::NEG_Z));
        let at = |p: DVec3| match point_problem(p) {
            Some(m) => Err(self.err(format!("{field}: its node's position"), m)),
            None => Ok(p),
        };
        let aim = || {
            direction.ok_or_else(|| {
                self.err(
                    format!("{field}: its node"),
                    "scales its direction to zero: fix the node's scale",
                )
            })
        };
        let kind = match l.kind {
            GltfLightKind::Point => LightKind::Point {
                position: at(position)?,
            },
            GltfLightKind::Directional => LightKind::Directional { direction: aim()? },
            GltfLightKind::Spot {
                inner_cone_rad,
                outer_cone_rad,
            } => {
                let (inner, outer) = (inner_cone_rad.to_degrees(), outer_cone_rad.to_degrees());
                if !(outer > 0.0 && outer <= 90.0 && (0.0..=outer).contains(&inner)) {
                    return Err(self.err(
                        format!("{field}.spot"),
                        format!("cones {} and {} (degrees) break glTF's 0 ≤ innerConeAngle < outerConeAngle ≤ π/2: re-export the light", num(inner), num(outer)),
                    ));
                }
                LightKind::Spot {
                    position: at(position)?,
                    direction: aim()?,
                    cutoff_deg: outer,
                    inner_cutoff_deg: inner,
                    exponent: 0.0,
                }
            }
        };
        if let Some(range) = l.range {
            log::warn!(
                "{}: {field}: range {} is ignored: the classic attenuation 1/(a + b·d + c·d²) has no cutoff, so the light reaches past it, falling off as 1/d²",
                crate::input::shown(self.file),
                num(range)
            );
        }
        Ok(Light {
            kind,
            ambient: DVec3::ZERO,
            diffuse: rgb,
            specular: rgb,
            attenuation: match l.kind {
                GltfLightKind::Directional => Attenuation::NONE,
                _ => Attenuation {
                    a: 0.0,
                    b: 0.0,
                    c: 1.0,
                },
            },
        })
    }
}

fn corners(lo: DVec3, hi: DVec3) -> [DVec3; 8] {
    std::array::from_fn(|i| {
        DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// A camera on +z of the bounds' centre, far enough that their bounding sphere fits the
/// view's height and width, looking down −z with +y up: the default view of glTF viewers.
fn framed(lo: DVec3, hi: DVec3, aspect: f64) -> Camera {
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-6);
    // The narrower of the vertical and horizontal half-angles decides the distance.
    let vertical = FRAMED_FOV_DEG.to_radians() / 2.0;
    let half = vertical.min((vertical.tan() * aspect).atan());
    let distance = radius / half.sin();
    Camera {
        eye: centre + DVec3::Z * distance,
        target: centre,
        up: DVec3::Y,
        fov_y_deg: FRAMED_FOV_DEG,
        near: (distance - radius) * 0.5,
        far: distance + 2.0 * radius,
        projection: Projection::Perspective,
    }
}
