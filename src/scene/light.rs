//! Light sources: point, directional and spot, each with RGB ambient, diffuse and specular parts.

use glam::DVec3;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    Point {
        position: DVec3,
    },
    /// `direction` is the way the light travels (unit length).
    Directional {
        direction: DVec3,
    },
    /// A point light restricted to a cone around `direction` (unit length), with intensity
    /// cos^exponent of the angle to the axis inside `cutoff_deg` and zero outside.
    Spot {
        position: DVec3,
        direction: DVec3,
        cutoff_deg: f64,
        exponent: f64,
    },
}

/// f_att = 1 / (a + b·d + c·d²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attenuation {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Attenuation {
    pub const NONE: Attenuation = Attenuation {
        a: 1.0,
        b: 0.0,
        c: 0.0,
    };
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    pub ambient: DVec3,
    pub diffuse: DVec3,
    pub specular: DVec3,
    /// Ignored for directional lights, which have no distance.
    pub attenuation: Attenuation,
}
