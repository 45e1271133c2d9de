//! Surface reflectance: the k coefficients of the classic model, per RGB channel. Plain data
//! shared by the scene (materials in the scene file) and the mesh loader (materials in MTL files),
//! so neither imports the other for it.

use glam::DVec3;

/// Largest color, intensity or reflectance channel and material factor, in scene and MTL files
/// alike: with the attenuation guard (f_att ≤ 1e20) and the few hundred lights a uniform block
/// holds (512 on lavapipe), every sum in the shaders stays below f32's 3.4e38.
pub const MAX_COEFFICIENT: f64 = 1e6;

/// Largest specular or spot exponent: e = 1e6 already makes a highlight about 1e-3 rad wide;
/// far beyond it the highlight is narrower than f32 resolves the angle, and an e past f32's
/// range turns the lit centre into NaN (inf · 0).
pub const MAX_EXPONENT: f64 = 1e6;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub ka: DVec3,
    pub kd: DVec3,
    pub ks: DVec3,
    /// Emission: the self-luminous term, added unlit.
    pub ke: DVec3,
    /// The specular exponent e.
    pub shininess: f64,
}

impl Default for Material {
    /// A neutral grey plastic, used where neither the scene nor an MTL file gives one.
    fn default() -> Self {
        Material {
            ka: DVec3::splat(0.2),
            kd: DVec3::splat(0.8),
            ks: DVec3::splat(0.5),
            ke: DVec3::ZERO,
            shininess: 32.0,
        }
    }
}
