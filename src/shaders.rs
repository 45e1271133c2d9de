//! SPIR-V compiled from glsl/ by build.rs, found by the mode table's shader names.

use crate::shading::{Interpolation, ShadingMode};

// `SPIRV`: (file name, bytes) of every stage build.rs compiled.
include!(concat!(env!("OUT_DIR"), "/spirv.rs"));

/// The SPIR-V of one compiled stage, e.g. "phong-screen-linear.frag".
fn stage(name: &str) -> &'static [u8] {
    SPIRV
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, bytes)| *bytes)
        // build.rs compiles every stage in glsl/; `every_mode_has_its_stages` proves the names.
        .unwrap_or_else(|| panic!("{name} is not among the compiled shaders"))
}

/// The vertex and fragment SPIR-V of a shading mode, as bytes. A mode that interpolates has a
/// screen-linear (noperspective) variant; flat mode interpolates nothing. A mode with varyings
/// for two-sided lighting only has a variant with them, for `two_sided` (one that may light
/// back faces: the scene asks for it, or the generic path decides at run time).
pub fn stages(
    mode: ShadingMode,
    interpolation: Interpolation,
    two_sided: bool,
) -> (&'static [u8], &'static [u8]) {
    let spec = mode.spec();
    let screen_linear = match interpolation {
        Interpolation::ScreenLinear if spec.interpolates => "-screen-linear",
        _ => "",
    };
    let sides = if two_sided && spec.two_sided_varyings {
        "-two-sided"
    } else {
        ""
    };
    (
        stage(&format!("{}{screen_linear}{sides}.vert", spec.shaders)),
        stage(&format!("{}{screen_linear}{sides}.frag", spec.shaders)),
    )
}

/// The floor pipeline's stages: geometry only, one constant color (the benchmark's baseline).
pub fn floor_stages() -> (&'static [u8], &'static [u8]) {
    (stage("floor.vert"), stage("floor.frag"))
}

/// A mode's compute pass (flat: one color per triangle; adaptive: the triangles sorted), in
/// its `-generic` variant for the generic path where it has one (adaptive: the runtime light
/// loop, which the specialised variant goes without).
pub fn compute(mode: ShadingMode, generic: bool) -> &'static [u8] {
    let name = mode.spec().shaders;
    let variant = format!("{name}-generic.comp");
    match SPIRV.iter().find(|(n, _)| generic && *n == variant) {
        Some((_, bytes)) => bytes,
        None => stage(&format!("{name}.comp")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_mode_has_its_stages() {
        for mode in ShadingMode::ALL {
            if mode.spec().compute_pass {
                for generic in [false, true] {
                    assert_eq!(
                        compute(mode, generic)[..4],
                        [0x03, 0x02, 0x23, 0x07],
                        "{mode:?}"
                    );
                }
            }
            if mode.spec().split {
                continue; // drawn with Gouraud's and Phong's stages
            }
            for interpolation in [Interpolation::Perspective, Interpolation::ScreenLinear] {
                for two_sided in [false, true] {
                    let (vert, frag) = stages(mode, interpolation, two_sided);
                    // SPIR-V's magic number, little-endian.
                    assert_eq!(vert[..4], [0x03, 0x02, 0x23, 0x07], "{mode:?}");
                    assert_eq!(frag[..4], [0x03, 0x02, 0x23, 0x07], "{mode:?}");
                }
            }
        }
        assert!(!floor_stages().0.is_empty());
        // Adaptive's generic variant carries the runtime light loop the specialised one lacks.
        assert_ne!(
            compute(ShadingMode::Adaptive, true),
            compute(ShadingMode::Adaptive, false)
        );
    }
}
