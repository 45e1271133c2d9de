//! glTF 2.0 input: a file's default scene flattened into parts placed by their nodes' world
//! matrices, its materials mapped to the classic model (`material.rs`), and its cameras and
//! KHR_lights_punctual lights as plain data with their nodes' world matrices. The scene file
//! decides what becomes of them (src/scene/file/gltf.rs); nothing here knows about scenes.

mod geometry;
mod material;
mod read;

use std::path::Path;

use glam::DMat4;

pub use material::{blinn_exponent, classic, unlit, DIELECTRIC_F0};
pub use read::MAX_GLTF_BYTES;

use crate::error::{Error, Result};
use crate::input::{escaped, shown};
use crate::material::Material;
use crate::mesh::{MeshPart, NormalOptions};
use geometry::Problem;

/// Whether `path` names a glTF file, by its extension (`.gltf` or `.glb`, any case).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// A loaded glTF file.
#[derive(Debug, Clone)]
pub struct LoadedGltf {
    /// One part per primitive with triangles, in world space (the file's), with its material
    /// (None where the primitive names none).
    pub parts: Vec<MeshPart>,
    /// The cameras nodes of the scene use, in node order.
    pub cameras: Vec<GltfCamera>,
    pub lights: Vec<GltfLight>,
    /// What was dropped or ignored.
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraProjection {
    /// `yfov_rad`; `aspect` and `zfar` as the file gives them (no zfar: an infinite one).
    Perspective {
        yfov_rad: f64,
        aspect: Option<f64>,
        znear: f64,
        zfar: Option<f64>,
    },
    /// Half the view's width and height.
    Orthographic {
        xmag: f64,
        ymag: f64,
        znear: f64,
        zfar: f64,
    },
}

/// A camera where a node puts it: it looks down the node's −z with +y up.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfCamera {
    /// The camera's index in the file's `cameras`.
    pub index: usize,
    pub name: String,
    pub world: DMat4,
    pub projection: CameraProjection,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GltfLightKind {
    Point,
    /// Shines down the node's −z.
    Directional,
    /// Down the node's −z; full inside `inner_cone_rad`, none outside `outer_cone_rad`.
    Spot {
        inner_cone_rad: f64,
        outer_cone_rad: f64,
    },
}

/// A KHR_lights_punctual light where a node puts it.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfLight {
    /// The light's index in the extension's `lights`.
    pub index: usize,
    pub name: String,
    pub world: DMat4,
    pub kind: GltfLightKind,
    /// Linear RGB.
    pub color: [f64; 3],
    /// Candela (point, spot) or lux (directional).
    pub intensity: f64,
    pub range: Option<f64>,
}

/// Load the glTF file `path`: every primitive with triangles of its default scene (else its
/// first), placed by its node's world matrix, normals as `normals` says; the cameras and
/// lights of the scene's nodes. Meshes with morph targets or skins are drawn in their rest
/// pose; textures are not read.
pub fn load_gltf(path: &Path, normals: &NormalOptions) -> Result<LoadedGltf> {
    load_gltf_within(path, normals, &|_| Ok(()))
}

/// As [`load_gltf`], asking `fits` before the buffers are read whether twice the bytes they
/// declare may be held (a memory budget's check; its error is returned as it is).
pub fn load_gltf_within(
    path: &Path,
    normals: &NormalOptions,
    fits: &dyn Fn(u64) -> Result<()>,
) -> Result<LoadedGltf> {
    let read::Read { document, buffers } = read::read(path, fits)?;
    let problem = |message: String| Error::Mesh {
        path: path.to_path_buf(),
        message,
    };
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| problem("has no scene: add one whose nodes hold the meshes".into()))?;
    let mut out = LoadedGltf {
        parts: Vec::new(),
        cameras: Vec::new(),
        lights: Vec::new(),
        warnings: Vec::new(),
    };
    let mut visited = vec![false; document.nodes().len()];
    let mut stack: Vec<(gltf::Node, DMat4)> = scene
        .nodes()
        .map(|n| (n, DMat4::IDENTITY))
        .collect::<Vec<_>>();
    stack.reverse();
    let mut textured = false;
    while let Some((node, parent)) = stack.pop() {
        // glTF nodes form trees; a node reached twice is a cycle or shared child, which would
        // loop or draw twice.
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(problem(format!(
                "nodes[{}] is reached twice (a cycle, or a child of two nodes): glTF nodes form \
                 trees; re-export the scene",
                node.index()
            )));
        }
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world = parent * local;
        let node_name = node
            .name()
            .map(escaped)
            .unwrap_or_else(|| format!("node {}", node.index()));
        if let Some(mesh) = node.mesh() {
            let count = mesh.primitives().len();
            for p in mesh.primitives() {
                let field = format!("meshes[{}].primitives[{}]", mesh.index(), p.index());
                let name = match count {
                    1 => node_name.clone(),
                    _ => format!("{node_name}.{}", p.index()),
                };
                match geometry::primitive_mesh(&p, &world, &buffers, normals) {
                    Ok(m) if m.indices.is_empty() => out.warnings.push(format!(
                        "{}: {field}: has no triangles: dropped",
                        shown(path)
                    )),
                    Ok(m) => {
                        let material = p.material();
                        textured |= material
                            .pbr_metallic_roughness()
                            .base_color_texture()
                            .is_some();
                        out.parts.push(MeshPart {
                            name,
                            mesh: m,
                            material: part_material(&material),
                        });
                    }
                    Err(Problem::Dropped(m)) => {
                        out.warnings.push(format!("{}: {field}: {m}", shown(path)))
                    }
                    Err(Problem::Fatal(m)) => return Err(problem(format!("{field}: {m}"))),
                }
            }
        }
        if let Some(camera) = node.camera() {
            out.cameras.push(placed_camera(&camera, world, &node_name));
        }
        if let Some(light) = node.light() {
            out.lights.push(placed_light(&light, world, &node_name));
        }
        let children: Vec<_> = node.children().map(|c| (c, world)).collect();
        stack.extend(children.into_iter().rev());
    }
    if textured {
        out.warnings.push(format!(
            "{}: texture maps are not read: each material's base colour factor is used",
            shown(path)
        ));
    }
    Ok(out)
}

/// A primitive's material in the classic model (`material.rs`); None where it names none.
fn part_material(material: &gltf::Material) -> Option<Material> {
    material.index()?;
    let pbr = material.pbr_metallic_roughness();
    if material.unlit() {
        return Some(unlit(pbr.base_color_factor()));
    }
    Some(classic(
        pbr.base_color_factor(),
        pbr.metallic_factor(),
        pbr.roughness_factor(),
        material.emissive_factor(),
        material.emissive_strength().unwrap_or(1.0),
    ))
}

/// A camera where its node puts it, named after the node where it has no name.
fn placed_camera(camera: &gltf::Camera, world: DMat4, node_name: &str) -> GltfCamera {
    GltfCamera {
        index: camera.index(),
        name: camera.name().map_or_else(|| node_name.to_string(), escaped),
        world,
        projection: match camera.projection() {
            gltf::camera::Projection::Perspective(p) => CameraProjection::Perspective {
                yfov_rad: p.yfov() as f64,
                aspect: p.aspect_ratio().map(f64::from),
                znear: p.znear() as f64,
                zfar: p.zfar().map(f64::from),
            },
            gltf::camera::Projection::Orthographic(o) => CameraProjection::Orthographic {
                xmag: o.xmag() as f64,
                ymag: o.ymag() as f64,
                znear: o.znear() as f64,
                zfar: o.zfar() as f64,
            },
        },
    }
}

/// A KHR_lights_punctual light where its node puts it, named as a camera is.
fn placed_light(
    light: &gltf::khr_lights_punctual::Light,
    world: DMat4,
    node_name: &str,
) -> GltfLight {
    use gltf::khr_lights_punctual::Kind;
    GltfLight {
        index: light.index(),
        name: light.name().map_or_else(|| node_name.to_string(), escaped),
        world,
        kind: match light.kind() {
            Kind::Point => GltfLightKind::Point,
            Kind::Directional => GltfLightKind::Directional,
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => GltfLightKind::Spot {
                inner_cone_rad: inner_cone_angle as f64,
                outer_cone_rad: outer_cone_angle as f64,
            },
        },
        color: light.color().map(f64::from),
        intensity: light.intensity() as f64,
        range: light.range().map(f64::from),
    }
}
