//! The uniform blocks and push constants the shaders read, written once, in Rust. `build.rs`
//! compiles this file on its own (`#[path]`, beside src/interface.rs) and writes
//! `glsl_declarations()` into the generated `interface.glsl`, so glsl/scene.glsl declares no
//! block of its own; the upload (src/gpu/upload.rs) fills these structs and copies their bytes.
//! Every member is a 4-component vector, a 4×4 matrix or a 4-byte scalar, in an order where
//! `#[repr(C)]` and std140/std430 place each at the same offset; a test reads the offsets the
//! compiler gave the generated GLSL back out of the SPIR-V and compares them with these.
//! Plain data, std and bytemuck only: it must build inside build.rs.

use bytemuck::{Pod, Zeroable};

/// A member's GLSL type.
pub trait GlslType {
    const GLSL: &'static str;
}

impl GlslType for [f32; 4] {
    const GLSL: &'static str = "vec4";
}
impl GlslType for [u32; 4] {
    const GLSL: &'static str = "uvec4";
}
impl GlslType for [[f32; 4]; 4] {
    const GLSL: &'static str = "mat4";
}
impl GlslType for u32 {
    const GLSL: &'static str = "uint";
}
impl GlslType for i32 {
    const GLSL: &'static str = "int";
}

/// How GLSL declares a block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Declared {
    /// `struct Name { ... };`, used as a member of other blocks.
    Struct,
    /// `layout(std140, set = 0, binding = BINDING_<binding>) uniform Name { ... } instance;`
    Uniform {
        binding: &'static str,
        instance: &'static str,
    },
    /// `layout(push_constant) uniform Name { ... } instance;`
    PushConstants { instance: &'static str },
}

/// One member as GLSL sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Member {
    pub name: &'static str,
    pub glsl_type: &'static str,
    /// Its offset in the Rust struct, which the compiled shaders must give it too.
    pub offset: usize,
    pub size: usize,
    pub comment: &'static str,
}

/// One block: its GLSL name, how it is declared, its members and its size in bytes.
#[derive(Debug, Clone, Copy)]
pub struct Block {
    pub glsl: &'static str,
    pub declared: Declared,
    pub comment: &'static str,
    pub members: &'static [Member],
    pub size: usize,
}

macro_rules! blocks {
    ($(
        $(#[doc = $doc:literal])*
        $rust:ident as $glsl:literal, $declared:expr, {
            $($(#[doc = $mdoc:literal])* $field:ident: $ty:ty,)*
        }
    )*) => {
        $(
            $(#[doc = $doc])*
            #[repr(C)]
            #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
            pub struct $rust {
                $($(#[doc = $mdoc])* pub $field: $ty,)*
            }
            impl GlslType for $rust {
                const GLSL: &'static str = $glsl;
            }
        )*
        /// Every block, in the order GLSL declares them (a struct before the blocks holding it).
        pub const BLOCKS: &[Block] = &[$(Block {
            glsl: $glsl,
            declared: $declared,
            comment: concat!($($doc, "\n",)*),
            members: &[$(Member {
                name: stringify!($field),
                glsl_type: <$ty as GlslType>::GLSL,
                offset: std::mem::offset_of!($rust, $field),
                size: size_of::<$ty>(),
                comment: concat!($($mdoc,)*),
            }),*],
            size: size_of::<$rust>(),
        }),*];
    };
}

blocks! {
    /// One light, eye space, in the `Lights` block (sorted by kind: src/gpu/upload.rs).
    GpuLight as "Light", Declared::Struct, {
        /// xyz: eye-space position (point, spot); w: kind (LIGHT_*)
        position: [f32; 4],
        /// xyz: eye-space unit direction the light travels; w: cos(spot cutoff)
        direction: [f32; 4],
        /// rgb; w: spot exponent
        ambient: [f32; 4],
        /// rgb; w: cos(spot's inner cone): soft edge where above cos(cutoff)
        diffuse: [f32; 4],
        /// rgb
        specular: [f32; 4],
        /// a, b, c of 1/(a + b·d + c·d²); w: largest f_att (1 when clamped)
        attenuation: [f32; 4],
        /// Warn: xyz: flaps' lower bounds, relative to the camera on world axes
        flap_lo: [f32; 4],
        /// Warn: xyz: upper bounds (±FLT_MAX where an axis has no flap)
        flap_hi: [f32; 4],
    }

    /// One material.
    GpuMaterial as "Material", Declared::Struct, {
        /// rgb; w: shininess e
        ka: [f32; 4],
        /// rgb
        kd: [f32; 4],
        /// rgb
        ks: [f32; 4],
        /// rgb: emission
        ke: [f32; 4],
    }

    /// One draw (an object): in `DrawBlock`, bound at a dynamic offset per draw.
    GpuDraw as "Draw", Declared::Struct, {
        /// object -> eye space
        model_view: [[f32; 4]; 4],
        /// upper 3x3: inverse transpose of model_view (up to scale)
        normal_matrix: [[f32; 4]; 4],
        material: GpuMaterial,
    }

    /// What every pass of a frame reads the same: projection, ambient, depth cue, parameters.
    GpuFrame as "Frame", Declared::Uniform { binding: "FRAME", instance: "frame" }, {
        projection: [[f32; 4]; 4],
        /// upper 3x3: eye-space vectors onto world axes (Warn's flaps)
        eye_to_world: [[f32; 4]; 4],
        /// rgb
        global_ambient: [f32; 4],
        /// rgb: I_dc
        depth_cue_color: [f32; 4],
        /// front z_f, back z_b (eye-space depths), s_f, s_b
        depth_cue: [f32; 4],
        /// x: light count, y: specular model, z: flat method, w: overflow
        params: [u32; 4],
        /// x: light ambient constant, y: two-sided, z: infinite viewer, w: orthographic camera
        model: [u32; 4],
        /// x: the adaptive mode's tolerance, in color units
        adaptive: [f32; 4],
    }

    /// One slice of an object (src/gpu/slices.rs), in elements from the start of the storage
    /// windows its descriptor set binds: the windows keep each binding within
    /// maxStorageBufferRange. Read by the passes that pull triangles from storage (compute
    /// passes, pulled draws); an indexed draw takes its slice from vkCmdDrawIndexed instead.
    GpuPush as "PushConstants", Declared::PushConstants { instance: "pc" }, {
        /// where this slice's triangles start in the index window
        first_index: u32,
        /// added to every index, within the vertex window
        vertex_offset: i32,
        /// triangles in this slice
        triangle_count: u32,
        /// this slice's first slot in the per-triangle window
        first_triangle: u32,
    }
}

/// The GLSL declarations of `BLOCKS`, for the generated header: each member with its comment.
pub fn glsl_declarations() -> String {
    let mut s = String::new();
    for block in BLOCKS {
        for line in block.comment.lines() {
            s.push_str(&format!("//{line}\n"));
        }
        let (head, tail) = match block.declared {
            Declared::Struct => (format!("struct {}", block.glsl), String::new()),
            Declared::Uniform { binding, instance } => (
                format!(
                    "layout(std140, set = 0, binding = BINDING_{binding}) uniform {}",
                    block.glsl
                ),
                format!(" {instance}"),
            ),
            Declared::PushConstants { instance } => (
                format!("layout(push_constant) uniform {}", block.glsl),
                format!(" {instance}"),
            ),
        };
        s.push_str(&format!("{head} {{\n"));
        for m in block.members {
            let declaration = format!("    {} {};", m.glsl_type, m.name);
            match m.comment.trim() {
                "" => s.push_str(&format!("{declaration}\n")),
                comment => s.push_str(&format!("{declaration:<36}  // {comment}\n")),
            }
        }
        s.push_str(&format!("}}{tail};\n\n"));
    }
    s
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use rspirv::dr::{Module, Operand};
    use rspirv::spirv::{Decoration, Op};

    use super::*;

    #[test]
    fn a_struct_is_declared_before_a_block_that_holds_it() {
        for (i, block) in BLOCKS.iter().enumerate() {
            for m in block.members {
                if let Some(at) = BLOCKS.iter().position(|b| b.glsl == m.glsl_type) {
                    assert!(
                        at < i,
                        "{} holds {} before it is declared",
                        block.glsl,
                        m.name
                    );
                    assert_eq!(BLOCKS[at].declared, Declared::Struct);
                }
            }
        }
    }

    #[test]
    fn the_declarations_name_every_member() {
        let glsl = glsl_declarations();
        assert!(
            glsl.contains("struct Light {\n    vec4 position;"),
            "{glsl}"
        );
        assert!(glsl.contains(
            "layout(std140, set = 0, binding = BINDING_FRAME) uniform Frame {\n    mat4 projection;"
        ));
        assert!(glsl.contains("    Material material;\n}"));
        assert!(glsl.contains("} pc;\n"));
    }

    /// glsl/scene.glsl compiled as the build compiles it, but unoptimised, so that the block
    /// and member names survive: a compute stage that includes it and touches every block.
    fn scene_glsl_spirv() -> Module {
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
        let spirv = compiler
            .compile_into_spirv(
                source,
                shaderc::ShaderKind::Compute,
                "layout.comp",
                "main",
                Some(&options),
            )
            .unwrap_or_else(|e| panic!("{e}"));
        rspirv::dr::load_bytes(spirv.as_binary_u8()).expect("the compiled SPIR-V loads")
    }

    /// The ids of the struct types named `name`.
    fn structs_named(module: &Module, name: &str) -> Vec<u32> {
        let named = |id: u32| {
            module.debug_names.iter().any(|i| {
                i.class.opcode == Op::Name
                    && i.operands.first() == Some(&Operand::IdRef(id))
                    && i.operands.get(1) == Some(&Operand::LiteralString(name.into()))
            })
        };
        module
            .types_global_values
            .iter()
            .filter(|i| i.class.opcode == Op::TypeStruct)
            .filter_map(|i| i.result_id)
            .filter(|&id| named(id))
            .collect()
    }

    /// The members of each struct type named `name` as the compiler laid them out (std140
    /// for the uniform blocks): names and offsets, in order.
    fn spirv_layouts(module: &Module, name: &str) -> Vec<Vec<(String, u32)>> {
        let mut layouts = Vec::new();
        for id in structs_named(module, name) {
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
        layouts
    }

    /// Each Rust struct is laid out as the compiler laid out the GLSL generated from it: the
    /// same members, in order, at the same offsets, and no bytes past the last one.
    #[test]
    fn the_blocks_match_the_compiled_shaders() {
        let module = scene_glsl_spirv();
        for block in BLOCKS {
            let rust: Vec<(String, u32)> = block
                .members
                .iter()
                .map(|m| (m.name.to_string(), m.offset as u32))
                .collect();
            let compiled = spirv_layouts(&module, block.glsl);
            assert!(!compiled.is_empty(), "no shader declares {}", block.glsl);
            for layout in compiled {
                assert_eq!(
                    layout, rust,
                    "{}: compiled against src/blocks.rs",
                    block.glsl
                );
            }
            let last = block.members.last().unwrap();
            assert_eq!(
                block.size,
                last.offset + last.size,
                "{}: bytes past the last member",
                block.glsl
            );
        }
    }

    /// The `lights` array steps by one `GpuLight`, as the upload writes them.
    #[test]
    fn the_lights_array_steps_by_one_light() {
        let module = scene_glsl_spirv();
        let [lights] = structs_named(&module, "Lights")[..] else {
            panic!("one Lights block");
        };
        let array = module
            .types_global_values
            .iter()
            .find(|i| i.result_id == Some(lights))
            .and_then(|i| match i.operands.first() {
                Some(Operand::IdRef(t)) => Some(*t),
                _ => None,
            })
            .expect("Lights has a member");
        let stride = module.annotations.iter().find_map(|i| match &i.operands[..] {
            [Operand::IdRef(t), Operand::Decoration(Decoration::ArrayStride), Operand::LiteralBit32(s)]
                if *t == array =>
            {
                Some(*s)
            }
            _ => None,
        });
        assert_eq!(stride, Some(size_of::<GpuLight>() as u32));
    }

    /// The reader sees the compiler's layout, not the Rust one: the Frame it reads has its
    /// members, and a layout with a member moved would differ.
    #[test]
    fn the_reader_finds_the_blocks() {
        let frame = spirv_layouts(&scene_glsl_spirv(), "Frame");
        assert!(frame.iter().all(|l| l.len() == 8), "{frame:?}");
        assert_eq!(frame[0][1], ("eye_to_world".to_string(), 64));
    }
}
