//! The numbers the shaders and the Rust side must agree on, written once. `build.rs` compiles
//! this file on its own (`#[path]`) and writes `glsl_header()` as `interface.glsl`, which
//! glsl/scene.glsl includes; the renderer, the upload and the Features use the same constants.
//! So a binding, a light-kind code or a specialization constant cannot drift between GLSL and
//! Rust. Plain data and std only: it must build inside build.rs (with src/pass.rs and
//! src/blocks.rs beside it).

use crate::pass::Buffer;

/// What a binding of set 0 holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Holds {
    /// `Frame` uniform block: projection, ambient, depth cue, runtime parameters.
    Frame,
    /// `Lights` uniform block, sorted by kind.
    Lights,
    /// `DrawBlock`, one per draw at a dynamic offset.
    Draws,
    /// A storage buffer that passes read or write (src/pass.rs), present only where some pass
    /// of the plan uses it.
    Storage(Buffer),
}

/// The descriptor type of a binding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Uniform,
    DynamicUniform,
    Storage,
}

/// One binding of set 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Binding {
    pub number: u32,
    /// GLSL sees it as `BINDING_<glsl>`.
    pub glsl: &'static str,
    pub kind: Kind,
    pub holds: Holds,
}

/// Every binding of set 0, at its number: the generated header, the descriptor layout, the
/// pool, the device-limit checks and the scene buffers are all read off this table. The
/// stages that see a binding, and whether a storage binding exists at all, follow from the
/// plan's passes (src/plan.rs, `RenderPlan::buffer_use`); element sizes from `Buffer::element`.
pub const BINDINGS: [Binding; 8] = [
    uniform(0, "FRAME", Holds::Frame),
    uniform(1, "LIGHTS", Holds::Lights),
    Binding {
        kind: Kind::DynamicUniform,
        ..uniform(2, "DRAWS", Holds::Draws)
    },
    storage(3, "VERTICES", Buffer::Vertices),
    storage(4, "INDICES", Buffer::Indices),
    storage(5, "TRIANGLE_VALUES", Buffer::TriangleValues),
    storage(6, "PER_VERTEX_LIST", Buffer::PerVertexList),
    storage(7, "PER_FRAGMENT_LIST", Buffer::PerFragmentList),
];

const fn uniform(number: u32, glsl: &'static str, holds: Holds) -> Binding {
    Binding {
        number,
        glsl,
        kind: Kind::Uniform,
        holds,
    }
}

const fn storage(number: u32, glsl: &'static str, buffer: Buffer) -> Binding {
    Binding {
        number,
        glsl,
        kind: Kind::Storage,
        holds: Holds::Storage(buffer),
    }
}

/// `Light.position.w`: what kind of light it is (the generic light loop branches on it).
pub mod light_kind {
    pub const POINT: u32 = 0;
    pub const DIRECTIONAL: u32 = 1;
    pub const SPOT: u32 = 2;
    pub const WARN: u32 = 3;
}

/// Codes in `frame.params` (y: specular model, z: flat method, w: overflow rule).
pub mod params {
    pub const SPECULAR_PHONG: u32 = 0;
    pub const SPECULAR_BLINN: u32 = 1;
    pub const FLAT_CENTROID: u32 = 0;
    pub const FLAT_VERTEX_AVERAGE: u32 = 1;
    pub const OVERFLOW_CLAMP: u32 = 0;
    pub const OVERFLOW_SCALE: u32 = 1;
}

/// `local_size_x` of every compute pass (glsl/*.comp): triangles per workgroup.
pub const FLAT_GROUP_SIZE: u32 = 64;

/// The most lights of one kind a specialised pipeline's loops are unrolled for; a scene with
/// more of some kind gets build.rs's `-looped` variants, which keep them as loops
/// (glsl/lighting.glsl, `LIGHT_LOOP`). Unrolled, the first image's cold shader compilation
/// grows much faster than the light count; as a loop, a frame is up to a third slower at 64
/// lights (BENCHMARKS.md, "light loops").
pub const UNROLLED_LIGHTS: u32 = 8;

/// One specialization constant: its GLSL type and the generic path's default (every feature on,
/// one loop over the runtime light count).
pub struct Constant {
    pub id: u32,
    pub name: &'static str,
    pub glsl_type: &'static str,
    pub generic_default: &'static str,
    pub meaning: &'static str,
}

macro_rules! constants {
    ($($id:literal $name:ident: $ty:literal = $default:literal, $meaning:literal;)*) => {
        /// Specialization constant ids, by name.
        pub mod constant {
            $(pub const $name: u32 = $id;)*
        }
        /// Every specialization constant, in id order.
        pub const CONSTANTS: &[Constant] = &[$(Constant {
            id: $id,
            name: stringify!($name),
            glsl_type: $ty,
            generic_default: $default,
            meaning: $meaning,
        }),*];
        /// How many there are.
        pub const CONSTANT_COUNT: usize = CONSTANTS.len();
    };
}

constants! {
    0 GENERIC: "bool" = "true", "the generic path: every feature on, a runtime light loop";
    1 POINT_LIGHTS: "uint" = "0u", "lights[0 .. P)";
    2 DIRECTIONAL_LIGHTS: "uint" = "0u", "lights[P .. P+D)";
    3 SPOT_LIGHTS: "uint" = "0u", "lights[P+D .. P+D+S)";
    4 ATTENUATION: "bool" = "true", "some positional light has a, b, c other than 1, 0, 0";
    5 SPECULAR: "bool" = "true", "some material and light have a specular part";
    6 BLINN: "bool" = "false", "the specular model is Blinn's (N·H)^e, not Phong's (R·V)^e";
    7 SPOT_FALLOFF: "bool" = "true", "some spot or Warn light has a non-zero exponent";
    8 EMISSION: "bool" = "true", "some material has ke > 0";
    9 AMBIENT: "bool" = "true", "some material has ka > 0 and some ambient light exists";
    10 LIGHT_CAPACITY: "uint" = "1u", "size of the lights array: the scene's light count when specialised";
    11 WARN_LIGHTS: "uint" = "0u", "lights[P+D+S .. P+D+S+W)";
    12 WARN_FLAPS: "bool" = "true", "some Warn light has flaps";
    13 WARN_CONES: "bool" = "true", "some Warn light has a cone narrower than 180°";
    14 DEPTH_CUE: "bool" = "true", "the scene has depth cueing";
    15 OVERFLOW_SCALES: "bool" = "false", "overflow = \"scale\" instead of clamping";
    16 LIGHT_AMBIENT_CONSTANT: "bool" = "false", "light_ambient = \"constant\": a light's ambient part is not attenuated";
    17 TWO_SIDED: "bool" = "false", "two_sided: back faces are lit with the normal reversed";
    18 INFINITE_VIEWER: "bool" = "false", "viewer = \"infinite\": V = (0, 0, 1) in eye space";
    19 SOFT_SPOT: "bool" = "true", "some spot light has a soft edge (inner_cutoff_deg < cutoff_deg)";
}

/// The GLSL text of `interface.glsl`: the constants above, then the blocks of src/blocks.rs.
pub fn glsl_header() -> String {
    let mut s = String::from(
        "// Generated by build.rs from src/interface.rs and src/blocks.rs: edit those, not this.\n\n",
    );
    let mut define = |name: &str, value: u32| s.push_str(&format!("#define {name} {value}\n"));
    for b in &BINDINGS {
        define(&format!("BINDING_{}", b.glsl), b.number);
    }
    define("FLAT_GROUP_SIZE", FLAT_GROUP_SIZE);
    s.push('\n');
    let mut uint = |name: &str, value: u32| s.push_str(&format!("const uint {name} = {value}u;\n"));
    uint("LIGHT_POINT", light_kind::POINT);
    uint("LIGHT_DIRECTIONAL", light_kind::DIRECTIONAL);
    uint("LIGHT_SPOT", light_kind::SPOT);
    uint("LIGHT_WARN", light_kind::WARN);
    uint("SPECULAR_PHONG", params::SPECULAR_PHONG);
    uint("SPECULAR_BLINN", params::SPECULAR_BLINN);
    uint("FLAT_CENTROID", params::FLAT_CENTROID);
    uint("FLAT_VERTEX_AVERAGE", params::FLAT_VERTEX_AVERAGE);
    uint("OVERFLOW_CLAMP", params::OVERFLOW_CLAMP);
    uint("OVERFLOW_SCALE", params::OVERFLOW_SCALE);
    s.push_str(
        "\n// Specialization constants (src/features.rs): each pipeline is compiled for its scene.\n\
         // The defaults are the generic path.\n",
    );
    for c in CONSTANTS {
        s.push_str(&format!(
            "layout(constant_id = {}) const {} {} = {};  // {}\n",
            c.id, c.glsl_type, c.name, c.generic_default, c.meaning
        ));
    }
    s.push_str("\n// The blocks the shaders read (src/blocks.rs).\n");
    s.push_str(&crate::blocks::glsl_declarations());
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_ids_are_their_positions() {
        for (i, c) in CONSTANTS.iter().enumerate() {
            assert_eq!(c.id as usize, i, "{}", c.name);
        }
    }

    #[test]
    fn the_header_declares_every_constant() {
        let header = glsl_header();
        for c in CONSTANTS {
            assert!(header.contains(&format!("const {} {} =", c.glsl_type, c.name)));
        }
        assert!(header.contains("#define BINDING_TRIANGLE_VALUES 5"));
    }

    #[test]
    fn bindings_are_numbered_by_position() {
        for (i, b) in BINDINGS.iter().enumerate() {
            assert_eq!(b.number as usize, i, "{}", b.glsl);
        }
    }

    #[test]
    fn every_buffer_has_one_binding() {
        for buffer in Buffer::ALL {
            let rows = BINDINGS
                .iter()
                .filter(|b| b.holds == Holds::Storage(buffer))
                .count();
            assert_eq!(rows, 1, "{buffer:?}");
        }
    }
}
