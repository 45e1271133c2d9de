//! SPIR-V compiled from glsl/ by build.rs.

use crate::shading::{Interpolation, ShadingMode};

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

/// The vertex and fragment SPIR-V of a shading mode, as bytes. The smooth modes have a
/// screen-linear (noperspective) variant; flat mode interpolates nothing.
pub fn stages(mode: ShadingMode, interpolation: Interpolation) -> (&'static [u8], &'static [u8]) {
    let screen = interpolation == Interpolation::ScreenLinear;
    match (mode, screen) {
        (ShadingMode::Flat, _) => (spirv!("flat.vert"), spirv!("flat.frag")),
        (ShadingMode::Gouraud, false) => (spirv!("gouraud.vert"), spirv!("gouraud.frag")),
        (ShadingMode::Gouraud, true) => (
            spirv!("gouraud-screen-linear.vert"),
            spirv!("gouraud-screen-linear.frag"),
        ),
        (ShadingMode::Phong, false) => (spirv!("phong.vert"), spirv!("phong.frag")),
        (ShadingMode::Phong, true) => (
            spirv!("phong-screen-linear.vert"),
            spirv!("phong-screen-linear.frag"),
        ),
        (ShadingMode::Quadratic, false) => (spirv!("quadratic.vert"), spirv!("quadratic.frag")),
        (ShadingMode::Quadratic, true) => (
            spirv!("quadratic-screen-linear.vert"),
            spirv!("quadratic-screen-linear.frag"),
        ),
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
