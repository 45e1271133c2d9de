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
/// back faces: the scene asks for it, or the generic path decides at run time). A stage with
/// light loops has a `-looped` variant that keeps them as loops, for `looped`.
pub fn stages(
    draw: &Draw,
    interpolation: Interpolation,
    two_sided: bool,
    looped: bool,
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
    let base = format!("{}{screen_linear}{sides}", draw.shaders);
    (
        with_loops(&base, "vert", looped),
        with_loops(&base, "frag", looped),
    )
}

/// `base.ext`, or its `-looped` variant where `looped` and the stage has light loops.
fn with_loops(base: &str, ext: &str, looped: bool) -> &'static [u8] {
    let variant = format!("{base}-looped.{ext}");
    match SPIRV.iter().find(|(n, _)| looped && *n == variant) {
        Some((_, bytes)) => bytes,
        None => stage(&format!("{base}.{ext}")),
    }
}

/// The depth pre-pass's vertex stage: positions only (the floor's, whose `clip_position` every
/// draw shares bit for bit).
pub fn depth_only() -> &'static [u8] {
    stage("floor.vert")
}

/// A compute pass, in its `-generic` variant for the generic path where build.rs made one (a
/// stage with a `GENERIC_LIGHT_LOOP` section: adaptive's runtime light loop, which the
/// specialised variant goes without), else in its `-looped` variant for `looped`.
pub fn compute(pass: &Compute, generic: bool, looped: bool) -> &'static [u8] {
    let variant = format!("{}-generic.comp", pass.shader);
    match SPIRV.iter().find(|(n, _)| generic && *n == variant) {
        Some((_, bytes)) => bytes,
        None => with_loops(pass.shader, "comp", looped && !generic),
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
                        for looped in [false, true] {
                            assert_eq!(compute(c, generic, looped)[..4], MAGIC, "{}", c.shader);
                        }
                    }
                }
                Pass::Draw(d) => {
                    for interpolation in [Interpolation::Perspective, Interpolation::ScreenLinear] {
                        for two_sided in [false, true] {
                            for looped in [false, true] {
                                let (vert, frag) = stages(d, interpolation, two_sided, looped);
                                assert_eq!(vert[..4], MAGIC, "{}", d.shaders);
                                assert_eq!(frag[..4], MAGIC, "{}", d.shaders);
                            }
                        }
                    }
                }
                Pass::DepthPrepass(_) | Pass::Readback(_) => {}
            }
        }
        assert_eq!(depth_only()[..4], MAGIC);
    }

    /// Every stage that loops over lights has a `-looped` variant, and it differs.
    #[test]
    fn light_loops_have_looped_variants() {
        for name in [
            "gouraud.vert",
            "phong.frag",
            "quadratic.frag",
            "flat.comp",
            "adaptive.comp",
        ] {
            let (stem, ext) = name.split_once('.').unwrap();
            let looped = format!("{stem}-looped.{ext}");
            let found = SPIRV.iter().find(|(n, _)| *n == looped);
            assert!(found.is_some_and(|(_, b)| *b != stage(name)), "{looped}");
        }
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
            assert_ne!(
                compute(&c, true, false),
                compute(&c, false, false),
                "{shader}"
            );
        }
    }
}
