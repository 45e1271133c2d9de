//! The classic local illumination model in f64: the reference implementation. Mirrors
//! glsl/lighting.glsl line by line; keep the two in step.
//!
//! I = ke + ka·Ia + Σ_i f_att,i · spot_i · (ka·Ia,i + kd·Id,i·max(N·L,0) + ks·Is,i·S)
//! (with light_ambient = "constant", ka·Ia,i stands outside f_att,i · spot_i), evaluated in eye space, per RGB channel; then overflow handling (clamp, or scale by the
//! largest channel) and depth cueing.

use glam::{DMat3, DVec3};

use crate::eye::EyeScene;
use crate::scene::{cone_cos, spot_edge, DepthCue, Light, LightKind, Material};
use crate::shading::{
    AttenuationForm, LightAmbient, ModelChoices, Overflow, SpecularModel, Viewer,
};

/// What the model needs besides the surface point: the lights (in eye space) and the choices.
#[derive(Debug, Clone, Copy)]
pub struct Lighting<'a> {
    pub global_ambient: DVec3,
    pub lights: &'a [Light],
    /// The specular model, overflow rule and attenuation form (the rest is the GPU's).
    pub model: ModelChoices,
    pub depth_cue: Option<DepthCue>,
    /// Eye-space vectors onto world axes, for Warn's flaps (see `EyeScene::eye_to_world`).
    pub eye_to_world: DMat3,
}

/// Guards, mirrored in glsl/lighting.glsl (see there and STABILITY.md for why each exists).
pub const ATTENUATION_MIN_DENOMINATOR: f64 = 1e-20;
pub const MIN_DIRECTION_LENGTH: f64 = 1e-6;

/// x^e for x = 1 − u, from u ≥ 0 obtained without cancellation ([`gap`]). e = 0 gives 1 (a
/// constant term), x ≤ 0 (u ≥ 1) gives 0 otherwise.
pub fn power_near_one(u: f64, e: f64) -> f64 {
    if e == 0.0 {
        return 1.0;
    }
    if u >= 1.0 {
        return 0.0;
    }
    (e * (-u).ln_1p()).exp()
}

/// |a − b|²/2 = 1 − a·b for unit a and b, without cancellation near a·b = 1.
pub fn gap(a: DVec3, b: DVec3) -> f64 {
    0.5 * (a - b).length_squared()
}

/// `v` scaled to unit length, or `fallback` where `v` is too short to have a direction.
pub fn unit_or(v: DVec3, fallback: DVec3) -> DVec3 {
    let len = v.length();
    if len >= MIN_DIRECTION_LENGTH {
        v / len
    } else {
        fallback
    }
}

impl<'a> Lighting<'a> {
    /// The core model: overflow clamped, plain attenuation, no depth cueing.
    pub fn new(global_ambient: DVec3, lights: &'a [Light], specular: SpecularModel) -> Self {
        Lighting {
            global_ambient,
            lights,
            model: ModelChoices {
                specular,
                overflow: Overflow::Clamp,
                attenuation_form: AttenuationForm::Plain,
                ..ModelChoices::default()
            },
            depth_cue: None,
            eye_to_world: DMat3::IDENTITY,
        }
    }

    pub fn of(scene: &'a EyeScene) -> Self {
        Lighting {
            global_ambient: scene.global_ambient,
            lights: &scene.lights,
            model: scene.model,
            depth_cue: scene.depth_cue,
            eye_to_world: scene.eye_to_world,
        }
    }

    /// The unit view vector at eye-space point `p`: towards the eye (a local viewer), or along
    /// the view axis everywhere (an infinite viewer).
    pub fn view(&self, p: DVec3) -> DVec3 {
        match self.model.viewer {
            Viewer::Local => (-p).normalize(),
            Viewer::Infinite => DVec3::Z,
        }
    }

    /// `p`: eye-space point, `n`: unit normal, `v`: unit vector from `p` to the eye.
    pub fn illuminate(&self, p: DVec3, n: DVec3, v: DVec3, m: &Material) -> DVec3 {
        let mut color = m.ke + m.ka * self.global_ambient;
        for light in self.lights {
            color += self.light_term(light, p, n, v, m);
        }
        if self.model.overflow == Overflow::Scale {
            let largest = color.max_element();
            if largest > 1.0 {
                color /= largest;
            }
        }
        let color = color.clamp(DVec3::ZERO, DVec3::ONE);
        match self.depth_cue {
            Some(cue) => cue.apply(color, -p.z),
            None => color,
        }
    }

    fn light_term(&self, light: &Light, p: DVec3, n: DVec3, v: DVec3, m: &Material) -> DVec3 {
        let l;
        let mut f_att = 1.0;
        let mut spot = 1.0;
        match light.kind {
            LightKind::Directional { direction } => l = -direction,
            LightKind::Point { position }
            | LightKind::Spot { position, .. }
            | LightKind::Warn { position, .. } => {
                let to_light = position - p;
                let d = to_light.length();
                // A light exactly at P has no direction; treat it as head-on rather than divide by 0.
                l = if d > 0.0 { to_light / d } else { n };
                let k = light.attenuation;
                f_att = 1.0 / (k.a + k.b * d + k.c * d * d).max(ATTENUATION_MIN_DENOMINATOR);
                if self.model.attenuation_form == AttenuationForm::Clamped {
                    f_att = f_att.min(1.0);
                }
                if let LightKind::Spot {
                    direction,
                    cutoff_deg,
                    inner_cutoff_deg,
                    exponent,
                    ..
                } = light.kind
                {
                    // cos γ, γ the angle between −L and the light's axis.
                    let cos_angle = (-l).dot(direction);
                    let edge =
                        spot_edge(cos_angle, cone_cos(cutoff_deg), cone_cos(inner_cutoff_deg));
                    spot = power_near_one(gap(-l, direction), exponent) * edge;
                }
                if let LightKind::Warn {
                    direction,
                    cutoff_deg,
                    exponent,
                    ..
                } = light.kind
                {
                    let cos_angle = (-l).dot(direction);
                    spot = if cos_angle >= cone_cos(cutoff_deg) {
                        power_near_one(gap(-l, direction), exponent)
                    } else {
                        0.0
                    };
                }
                if let LightKind::Warn { flaps, .. } = light.kind {
                    if !flaps.contains(self.eye_to_world * p) {
                        spot = 0.0;
                    }
                }
            }
        }
        let n_dot_l = n.dot(l);
        let mut s = 0.0;
        if n_dot_l > 0.0 {
            s = match self.model.specular {
                SpecularModel::Blinn => {
                    // L = −V leaves H undefined: no highlight.
                    let sum = l + v;
                    let len = sum.length();
                    if len >= MIN_DIRECTION_LENGTH {
                        power_near_one(gap(n, sum / len), m.shininess)
                    } else {
                        0.0
                    }
                }
                SpecularModel::Phong => {
                    let r = 2.0 * n_dot_l * n - l;
                    power_near_one(gap(r, v), m.shininess)
                }
            };
        }
        let ambient = m.ka * light.ambient;
        let lit = m.kd * light.diffuse * n_dot_l.max(0.0) + m.ks * light.specular * s;
        match self.model.light_ambient {
            LightAmbient::Attenuated => f_att * spot * (ambient + lit),
            LightAmbient::Constant => ambient + f_att * spot * lit,
        }
    }
}
