//! The eye-space scene packed into the byte layouts of glsl/scene.glsl, in f32.

use bytemuck::{Pod, Zeroable};
use glam::{DMat3, DMat4, DVec3};

use super::slices::{self, Slice, SliceLimits};
use crate::depth_cue::DepthCue;
use crate::error::Result;
use crate::eye::EyeScene;
use crate::interface::{light_kind, params};
use crate::light::{cone_cos, Flaps, LightKind};
use crate::material::Material;
use crate::shading::{AttenuationForm, FlatMethod, LightAmbient, Overflow, SpecularModel, Viewer};

/// `uniform Frame` (std140).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct GpuFrame {
    pub projection: [[f32; 4]; 4],
    pub eye_to_world: [[f32; 4]; 4],
    pub global_ambient: [f32; 4],
    pub depth_cue_color: [f32; 4],
    /// Front and back depths, front and back scales.
    pub depth_cue: [f32; 4],
    /// x: light count, y: specular model, z: flat method, w: overflow.
    pub params: [u32; 4],
    /// x: light ambient attenuated (0) or constant (1), y: two-sided lighting, z: infinite
    /// viewer, w: orthographic camera.
    pub model: [u32; 4],
    /// x: the adaptive mode's tolerance, in color units.
    pub adaptive: [f32; 4],
}

/// `struct Light` (std140, which for vec4 members is the same as std430).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct GpuLight {
    pub position: [f32; 4],
    pub direction: [f32; 4],
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
    pub attenuation: [f32; 4],
    pub flap_lo: [f32; 4],
    pub flap_hi: [f32; 4],
}

/// `struct Material` (std430).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct GpuMaterial {
    pub ka: [f32; 4],
    pub kd: [f32; 4],
    pub ks: [f32; 4],
    pub ke: [f32; 4],
}

/// `struct Draw` (std140).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct GpuDraw {
    pub model_view: [[f32; 4]; 4],
    pub normal_matrix: [[f32; 4]; 4],
    pub material: GpuMaterial,
}

/// Interleaved vertex: position then normal (also read as `float vertex_data[]` by flat.vert).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct GpuVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

/// Push constants (glsl `PushConstants`): one slice (src/gpu/slices.rs), in elements from
/// the start of the storage-buffer window it is bound through.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct GpuPush {
    pub first_index: u32,
    pub vertex_offset: i32,
    pub triangle_count: u32,
    /// The slice's first slot in the triangle-color window.
    pub first_triangle: u32,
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

#[cfg(test)]
mod layout_tests {
    use std::collections::BTreeMap;
    use std::mem::{offset_of, size_of};

    use rspirv::dr::Operand;
    use rspirv::spirv::{Decoration, Op};

    use super::*;

    /// A struct's fields as (name, byte offset), in order; the destructuring pattern fails to
    /// compile if a field is left out, so the list is always the struct's whole.
    macro_rules! fields {
        ($t:ident { $($f:ident),* $(,)? }) => {{
            #[allow(unused_variables)]
            let $t { $($f: _),* } = <$t as Zeroable>::zeroed();
            vec![$((stringify!($f).to_string(), offset_of!($t, $f) as u32)),*]
        }};
    }

    /// glsl/scene.glsl compiled as the build compiles it, but unoptimised, so that the block
    /// and member names survive: a compute stage that includes it and touches every block.
    fn scene_glsl_spirv() -> Vec<u8> {
        let source = "#version 450\n#include \"scene.glsl\"\nlayout(local_size_x = 1) in;\n\
                      void main() { vec4 x = frame.adaptive + lights[0].position + \
                      draw.material.ka + vec4(float(pc.first_index)); if (x.x > 1e30) \
                      { barrier(); } }\n";
        let compiler = shaderc::Compiler::new().expect("shaderc");
        let mut options = shaderc::CompileOptions::new().expect("shaderc options");
        options.set_target_env(
            shaderc::TargetEnv::Vulkan,
            shaderc::EnvVersion::Vulkan1_2 as u32,
        );
        options.set_optimization_level(shaderc::OptimizationLevel::Zero);
        options.set_include_callback(|name, _, _, _| {
            let content = if name == "interface.glsl" {
                crate::interface::glsl_header()
            } else {
                let glsl = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
                std::fs::read_to_string(glsl.join(name)).map_err(|e| e.to_string())?
            };
            Ok(shaderc::ResolvedInclude {
                resolved_name: name.to_string(),
                content,
            })
        });
        compiler
            .compile_into_spirv(
                source,
                shaderc::ShaderKind::Compute,
                "layout.comp",
                "main",
                Some(&options),
            )
            .unwrap_or_else(|e| panic!("{e}"))
            .as_binary_u8()
            .to_vec()
    }

    /// The struct type named `name` in glsl/scene.glsl: its members' names and offsets as
    /// the compiler laid them out (std140 for the uniform blocks).
    fn spirv_layouts(name: &str) -> Vec<Vec<(String, u32)>> {
        let mut layouts = Vec::new();
        let bytes = scene_glsl_spirv();
        {
            let stage = "scene.glsl";
            let module = rspirv::dr::load_bytes(&bytes).unwrap_or_else(|e| panic!("{stage}: {e}"));
            let named = |id: u32| {
                module.debug_names.iter().any(|i| {
                    i.class.opcode == Op::Name
                        && i.operands.first() == Some(&Operand::IdRef(id))
                        && i.operands.get(1) == Some(&Operand::LiteralString(name.into()))
                })
            };
            let structs = module
                .types_global_values
                .iter()
                .filter(|i| i.class.opcode == Op::TypeStruct)
                .filter_map(|i| i.result_id)
                .filter(|&id| named(id));
            for id in structs {
                let mut members: BTreeMap<u32, (String, u32)> = BTreeMap::new();
                for i in &module.debug_names {
                    if let [Operand::IdRef(s), Operand::LiteralBit32(m), Operand::LiteralString(n)] =
                        &i.operands[..]
                    {
                        if i.class.opcode == Op::MemberName && *s == id {
                            members.entry(*m).or_default().0 = n.clone();
                        }
                    }
                }
                for i in &module.annotations {
                    if let [Operand::IdRef(s), Operand::LiteralBit32(m), Operand::Decoration(Decoration::Offset), Operand::LiteralBit32(offset)] =
                        &i.operands[..]
                    {
                        if i.class.opcode == Op::MemberDecorate && *s == id {
                            members.entry(*m).or_default().1 = *offset;
                        }
                    }
                }
                layouts.push(members.into_values().collect());
            }
        }
        layouts
    }

    /// The upload structs are laid out as the shaders declare their blocks: the same members,
    /// in order, at the same offsets, and no bytes past the last one.
    #[test]
    fn upload_structs_match_the_compiled_shaders() {
        let cases = [
            (
                "Frame",
                fields!(GpuFrame {
                    projection,
                    eye_to_world,
                    global_ambient,
                    depth_cue_color,
                    depth_cue,
                    params,
                    model,
                    adaptive
                }),
                size_of::<GpuFrame>(),
                16,
            ),
            (
                "Light",
                fields!(GpuLight {
                    position,
                    direction,
                    ambient,
                    diffuse,
                    specular,
                    attenuation,
                    flap_lo,
                    flap_hi
                }),
                size_of::<GpuLight>(),
                16,
            ),
            (
                "Material",
                fields!(GpuMaterial { ka, kd, ks, ke }),
                size_of::<GpuMaterial>(),
                16,
            ),
            (
                "Draw",
                fields!(GpuDraw {
                    model_view,
                    normal_matrix,
                    material
                }),
                size_of::<GpuDraw>(),
                size_of::<GpuMaterial>(),
            ),
            (
                "PushConstants",
                fields!(GpuPush {
                    first_index,
                    vertex_offset,
                    triangle_count,
                    first_triangle
                }),
                size_of::<GpuPush>(),
                4,
            ),
        ];
        for (name, rust, size, last_member_bytes) in cases {
            let compiled = spirv_layouts(name);
            assert!(!compiled.is_empty(), "no shader declares {name}");
            for layout in compiled {
                assert_eq!(
                    layout, rust,
                    "{name}: glsl/scene.glsl against src/gpu/upload.rs"
                );
            }
            let (_, last) = rust.last().unwrap();
            assert_eq!(
                size,
                *last as usize + last_member_bytes,
                "{name}: bytes past the last member"
            );
        }
    }

    /// The reader sees a drift: a layout with a member moved is not the Rust one.
    #[test]
    fn the_reader_finds_the_blocks() {
        let frame = spirv_layouts("Frame");
        assert!(frame.iter().all(|l| l.len() == 8), "{frame:?}");
        assert_eq!(frame[0][1], ("eye_to_world".to_string(), 64));
    }
}
