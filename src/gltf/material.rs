//! glTF's metallic-roughness material mapped to the classic model's k coefficients. The rule
//! (README.md, glTF) in short: the diffuse part is what a metal-rough surface scatters
//! diffusely, the specular part its reflectance at normal incidence, the exponent the
//! Blinn-Phong lobe as wide as its microfacet lobe, the ambient part what it reflects of a
//! uniform surround.

use glam::DVec3;

use crate::material::{Material, MAX_COEFFICIENT, MAX_EXPONENT};

/// A dielectric's reflectance at normal incidence in glTF's metal-rough model (index of
/// refraction 1.5).
pub const DIELECTRIC_F0: f64 = 0.04;

/// The classic material for a glTF material's factors (textures are not read):
///
/// - kd = base · (1 − metallic): metals have no diffuse part;
/// - ks = 0.04 · (1 − metallic) + base · metallic: the Fresnel reflectance F0 at normal
///   incidence, glTF's own mix between a dielectric's 4 % and a metal's base colour;
/// - e = 2/α² − 2 with α = roughness², the Blinn-Phong exponent whose lobe matches a Beckmann
///   microfacet lobe of width α (Walter et al. 2007), held to [1, `MAX_EXPONENT`];
/// - ka = kd + ks: under a uniform surround a surface returns its diffuse part plus, roughly, its
///   specular reflectance, so an ambient-only render shows metals too;
/// - ke = emissive · emissive strength (KHR_materials_emissive_strength).
///
/// Factors outside glTF's range [0, 1] are held to it, and the strength to [0, 1e6].
pub fn classic(
    base: [f32; 4],
    metallic: f32,
    roughness: f32,
    emissive: [f32; 3],
    strength: f32,
) -> Material {
    let base = DVec3::new(unit(base[0]), unit(base[1]), unit(base[2]));
    let metallic = unit(metallic);
    let kd = base * (1.0 - metallic);
    let ks = DVec3::splat(DIELECTRIC_F0 * (1.0 - metallic)) + base * metallic;
    Material {
        ka: kd + ks,
        kd,
        ks,
        ke: DVec3::from_array(emissive.map(unit)) * at_most_max(strength),
        shininess: blinn_exponent(unit(roughness)),
    }
}

/// An unlit material (KHR_materials_unlit) in the classic model: its base colour as the
/// emission alone (ke = base, ka = kd = ks = 0), so lights and ambient leave it as it is.
pub fn unlit(base: [f32; 4]) -> Material {
    Material {
        ka: DVec3::ZERO,
        kd: DVec3::ZERO,
        ks: DVec3::ZERO,
        ke: DVec3::new(unit(base[0]), unit(base[1]), unit(base[2])),
        shininess: 1.0,
    }
}

/// A glTF factor held to its range [0, 1] (a number past f32's range reads as infinite).
fn unit(x: f32) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        (x as f64).clamp(0.0, 1.0)
    }
}

/// The emissive strength, ≥ 0, at most `MAX_COEFFICIENT` so ke stays within the range every
/// material keeps (sums in f32 stay finite).
fn at_most_max(x: f32) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        (x as f64).clamp(0.0, MAX_COEFFICIENT)
    }
}

/// The Blinn-Phong exponent for glTF's perceptual roughness: 2/α² − 2, α = roughness².
pub fn blinn_exponent(roughness: f64) -> f64 {
    let alpha = roughness.clamp(0.0, 1.0).powi(2);
    if alpha == 0.0 {
        return MAX_EXPONENT;
    }
    (2.0 / (alpha * alpha) - 2.0).clamp(1.0, MAX_EXPONENT)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_on_a_dielectric_a_metal_and_the_roughness_ends() {
        let red = [0.8, 0.1, 0.1, 1.0];
        let plastic = classic(red, 0.0, 0.5, [0.0; 3], 1.0);
        assert!((plastic.kd - DVec3::new(0.8, 0.1, 0.1)).abs().max_element() < 1e-6);
        assert_eq!(plastic.ks, DVec3::splat(DIELECTRIC_F0));
        assert!(
            (plastic.shininess - 30.0).abs() < 1e-9,
            "α = 0.25: 2/0.0625 − 2 = 30"
        );
        let gold = classic([1.0, 0.77, 0.34, 1.0], 1.0, 0.2, [0.0; 3], 1.0);
        assert_eq!(gold.kd, DVec3::ZERO);
        assert!((gold.ks - DVec3::new(1.0, 0.77, 0.34)).abs().max_element() < 1e-6);
        assert_eq!(gold.ka, gold.ks);
        assert_eq!(blinn_exponent(1.0), 1.0, "α = 1 gives 0, held to 1");
        assert_eq!(blinn_exponent(0.0), MAX_EXPONENT);
        let glow = classic(red, 0.0, 1.0, [1.0, 0.5, 0.0], 4.0);
        assert_eq!(glow.ke, DVec3::new(4.0, 2.0, 0.0));
        let wild = classic(
            [2.0, -1.0, f32::NAN, 1.0],
            0.0,
            f32::INFINITY,
            [0.0, 1.0, 0.0],
            f32::INFINITY,
        );
        assert_eq!(wild.kd, DVec3::new(1.0, 0.0, 0.0), "held to [0, 1]");
        assert_eq!(wild.ke, DVec3::new(0.0, MAX_COEFFICIENT, 0.0), "no inf · 0");
        assert_eq!(wild.shininess, 1.0);
    }
}
