//! Surface reflectance: the k coefficients of the classic model, per RGB channel. Plain data
//! shared by the scene (materials in the scene file) and the mesh loader (materials in MTL files),
//! so neither imports the other for it.

use glam::DVec3;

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
