//! SPIR-V compiled from glsl/ by build.rs, found by the shader names the passes declare.

use crate::pass::{Compute, Draw};
use crate::shading::Interpolation;

// `SPIRV`: (file name, bytes) of every stage build.rs compiled.
include!(concat!(env!("OUT_DIR"), "/spirv.rs"));

/// The SPIR-V of one compiled stage, e.g. "phong-screen-linear.frag".
fn stage(name: &str) -> &'static [u8] {
    SPIRV
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, bytes)| *bytes)
        // build.rs compiles every stage in glsl/; `every_pass_has_its_stages` proves the names.
        .unwrap_or_else(|| panic!("{name} is not among the compiled shaders"))
}

/// The vertex and fragment SPIR-V of a draw, as bytes. A draw that interpolates has a
/// screen-linear (noperspective) variant; flat's interpolates nothing. A draw with varyings
/// for two-sided lighting only has a variant with them, for `two_sided` (one that may light
/// back faces: the scene asks for it, or the generic path decides at run time).
pub fn stages(
    draw: &Draw,
    interpolation: Interpolation,
    two_sided: bool,
) -> (&'static [u8], &'static [u8]) {
    let screen_linear = match interpolation {
        Interpolation::ScreenLinear if draw.interpolates => "-screen-linear",
        _ => "",
    };
    let sides = if two_sided && draw.two_sided_varyings {
        "-two-sided"
    } else {
        ""
    };
    (
        stage(&format!("{}{screen_linear}{sides}.vert", draw.shaders)),
        stage(&format!("{}{screen_linear}{sides}.frag", draw.shaders)),
    )
}

/// The depth pre-pass's vertex stage: positions only (the floor's, whose `clip_position` every
/// draw shares bit for bit).
pub fn depth_only() -> &'static [u8] {
    stage("floor.vert")
}

/// A compute pass, in its `-generic` variant for the generic path where build.rs made one (a
/// stage with a `GENERIC_LIGHT_LOOP` section: adaptive's runtime light loop, which the
/// specialised variant goes without).
pub fn compute(pass: &Compute, generic: bool) -> &'static [u8] {
    let variant = format!("{}-generic.comp", pass.shader);
    match SPIRV.iter().find(|(n, _)| generic && *n == variant) {
        Some((_, bytes)) => bytes,
        None => stage(&format!("{}.comp", pass.shader)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pass::{Pass, FLOOR};
    use crate::shading::MODES;

    const MAGIC: [u8; 4] = [0x03, 0x02, 0x23, 0x07]; // SPIR-V's, little-endian

    #[test]
    fn every_pass_has_its_stages() {
        let passes = MODES.iter().flat_map(|m| m.passes).chain(FLOOR);
        for pass in passes {
            match pass {
                Pass::Compute(c) => {
                    for generic in [false, true] {
                        assert_eq!(compute(c, generic)[..4], MAGIC, "{}", c.shader);
                    }
                }
                Pass::Draw(d) => {
                    for interpolation in [Interpolation::Perspective, Interpolation::ScreenLinear] {
                        for two_sided in [false, true] {
                            let (vert, frag) = stages(d, interpolation, two_sided);
                            assert_eq!(vert[..4], MAGIC, "{}", d.shaders);
                            assert_eq!(frag[..4], MAGIC, "{}", d.shaders);
                        }
                    }
                }
                Pass::DepthPrepass(_) | Pass::Readback(_) => {}
            }
        }
        assert_eq!(depth_only()[..4], MAGIC);
    }

    /// A stage with a GENERIC_LIGHT_LOOP section gets a generic variant that differs.
    #[test]
    fn generic_variants_differ() {
        let with_variant: Vec<&str> = SPIRV
            .iter()
            .filter_map(|(n, _)| n.strip_suffix("-generic.comp"))
            .collect();
        assert!(!with_variant.is_empty());
        for shader in with_variant {
            let c = Compute {
                shader,
                reads: &[],
                writes: &[],
            };
            assert_ne!(compute(&c, true), compute(&c, false), "{shader}");
        }
    }
}
