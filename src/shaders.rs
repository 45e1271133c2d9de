//! SPIR-V compiled from glsl/ by build.rs.

use crate::shading::ShadingMode;

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

/// The vertex and fragment SPIR-V of a shading mode, as bytes.
pub fn stages(mode: ShadingMode) -> (&'static [u8], &'static [u8]) {
    match mode {
        ShadingMode::Flat => (spirv!("flat.vert"), spirv!("flat.frag")),
        ShadingMode::Gouraud => (spirv!("gouraud.vert"), spirv!("gouraud.frag")),
        ShadingMode::Phong => (spirv!("phong.vert"), spirv!("phong.frag")),
    }
}

/// The floor pipeline's stages: geometry only, one constant color (the benchmark's baseline).
pub fn floor_stages() -> (&'static [u8], &'static [u8]) {
    (spirv!("floor.vert"), spirv!("floor.frag"))
}

/// Flat mode's compute pre-pass: one color per triangle.
pub fn flat_compute() -> &'static [u8] {
    spirv!("flat.comp")
}
