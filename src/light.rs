//! Light sources: point, directional, spot and Warn's spotlight, each with RGB ambient, diffuse
//! and specular parts.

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
    /// cos^exponent of the angle to the axis inside `cutoff_deg` and zero outside; between
    /// `inner_cutoff_deg` and `cutoff_deg` a soft edge (`spot_edge`) takes it smoothly to zero.
    /// `inner_cutoff_deg == cutoff_deg` is the classic hard edge.
    Spot {
        position: DVec3,
        direction: DVec3,
        cutoff_deg: f64,
        inner_cutoff_deg: f64,
        exponent: f64,
    },
    /// Warn's spotlight (seed 002): a point on a specular reflector aimed along `direction`
    /// (unit length), with intensity cos^exponent γ, γ the angle between −L and `direction`;
    /// restricted to a cone of half-angle `cutoff_deg` (180: no cone) and to the world-space
    /// box of its `flaps`.
    Warn {
        position: DVec3,
        direction: DVec3,
        cutoff_deg: f64,
        exponent: f64,
        flaps: Flaps,
    },
}

/// Warn's flaps: the light reaches only points whose coordinates lie in [lo, hi] on every axis
/// (±infinity where an axis has no flap). World space in a [`Scene`](super::Scene); relative to
/// the camera, on world axes, in an `EyeScene`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flaps {
    pub lo: DVec3,
    pub hi: DVec3,
}

impl Flaps {
    pub const NONE: Flaps = Flaps {
        lo: DVec3::NEG_INFINITY,
        hi: DVec3::INFINITY,
    };

    pub fn is_none(&self) -> bool {
        *self == Flaps::NONE
    }

    pub fn contains(&self, q: DVec3) -> bool {
        q.cmpge(self.lo).all() && q.cmple(self.hi).all()
    }
}

/// The cosine a cone test compares cos γ with, for a cone of half-angle `cutoff_deg`. A cone of
/// 180° or more excludes nothing: -2, below any rounded cos γ (which may come out a hair
/// under -1), rather than cos 180° = -1.
pub fn cone_cos(cutoff_deg: f64) -> f64 {
    if cutoff_deg >= 180.0 {
        -2.0
    } else {
        cutoff_deg.to_radians().cos()
    }
}

/// A spot's edge factor at cos γ, for a cone whose cosines are `cos_outer` (the cutoff) and
/// `cos_inner` ≥ `cos_outer`: 1 inside the inner cone, 0 outside the cutoff, and between them
/// smoothstep(cos_outer, cos_inner, cos γ) = t²(3 − 2t), t linear in cos γ (three.js's
/// penumbra; its first derivative is continuous at both ends, so the edge has no Mach band).
/// Equal cosines give the hard edge: 1 where cos γ ≥ cos_outer.
pub fn spot_edge(cos_angle: f64, cos_outer: f64, cos_inner: f64) -> f64 {
    if cos_inner > cos_outer {
        let t = ((cos_angle - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    } else if cos_angle >= cos_outer {
        1.0
    } else {
        0.0
    }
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
