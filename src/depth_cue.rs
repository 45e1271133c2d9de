//! Depth cueing (atmospheric attenuation, seed 002): I′ = s₀·I + (1 − s₀)·I_dc, with s₀ linear
//! in depth between the front and back reference planes and clamped outside them.

use glam::DVec3;

/// Depths are eye-space distances along the view axis (−z), so "front" is the smaller one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthCue {
    /// I_dc: the color distant objects fade to (usually the background's).
    pub color: DVec3,
    /// z_f: nearer than this, s₀ = front_scale.
    pub front: f64,
    /// z_b: farther than this, s₀ = back_scale.
    pub back: f64,
    /// s_f, in [0, 1].
    pub front_scale: f64,
    /// s_b, in [0, 1].
    pub back_scale: f64,
}

impl DepthCue {
    /// The identity: s₀ = 1 everywhere, so I′ = I exactly (the generic pipeline uses it).
    pub const NONE: DepthCue = DepthCue {
        color: DVec3::ZERO,
        front: 0.0,
        back: 1.0,
        front_scale: 1.0,
        back_scale: 1.0,
    };

    /// s₀ at eye-space depth `depth`.
    pub fn scale(&self, depth: f64) -> f64 {
        let t = ((depth - self.front) / (self.back - self.front)).clamp(0.0, 1.0);
        self.front_scale + t * (self.back_scale - self.front_scale)
    }

    /// I′ for the displayable intensity `color` at eye-space depth `depth`.
    pub fn apply(&self, color: DVec3, depth: f64) -> DVec3 {
        let s = self.scale(depth);
        s * color + (1.0 - s) * self.color
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_is_linear_between_the_planes_and_clamped_outside() {
        let cue = DepthCue {
            color: DVec3::splat(0.5),
            front: 2.0,
            back: 10.0,
            front_scale: 1.0,
            back_scale: 0.2,
        };
        assert_eq!(cue.scale(0.0), 1.0);
        assert_eq!(cue.scale(2.0), 1.0);
        assert!((cue.scale(6.0) - 0.6).abs() < 1e-15);
        assert!((cue.scale(10.0) - 0.2).abs() < 1e-15);
        assert_eq!(cue.scale(1e9), cue.scale(10.0));
        let c = cue.apply(DVec3::ONE, 10.0);
        assert!((c - DVec3::splat(0.2 + 0.8 * 0.5)).length() < 1e-15);
    }

    #[test]
    fn none_is_the_identity() {
        let c = DVec3::new(0.3, 0.7, 1.0);
        for depth in [0.0, 0.5, 1.0, 1e6] {
            assert_eq!(DepthCue::NONE.apply(c, depth), c);
        }
    }
}
