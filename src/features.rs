//! What a scene needs from the pipelines, so each pipeline can be compiled for its scene: light
//! loops with constant trip counts per light kind and constant switches for the model's terms.
//! The driver's compiler can only remove what it knows is unused; these tell it.

use std::fmt::Write as _;

use glam::DVec3;

use crate::eye::EyeScene;
use crate::interface::{constant, CONSTANTS, CONSTANT_COUNT, UNROLLED_LIGHTS};
use crate::scene::{Attenuation, LightKind};
use crate::shading::{
    Cull, Evaluation, Interpolation, LightAmbient, Overflow, ShadingMode, SpecularModel, Viewer,
    MODES,
};

#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    pub point_lights: u32,
    pub directional_lights: u32,
    pub spot_lights: u32,
    pub warn_lights: u32,
    /// Some Warn light has a flap (a finite bound on some world axis).
    pub warn_flaps: bool,
    /// Some Warn light has a cone narrower than 180°.
    pub warn_cones: bool,
    pub depth_cue: bool,
    pub overflow: Overflow,
    /// Some point or spot light has attenuation other than a = 1, b = c = 0.
    pub attenuation: bool,
    /// Some material has ks > 0 and some light has a specular part: the R or H vector is needed.
    pub specular: bool,
    /// Some spot or Warn light has a falloff exponent other than 0 (cos^0 = 1 inside the cone).
    pub spot_falloff: bool,
    /// Some material emits (ke > 0).
    pub emission: bool,
    /// Some ka·Ia term is non-zero (global ambient or a light's ambient part).
    pub ambient: bool,
    /// Some spot light has a soft edge (an inner cone narrower than its cutoff).
    pub soft_spot: bool,
    pub light_ambient: LightAmbient,
    pub two_sided: bool,
    pub cull: Cull,
    pub viewer: Viewer,
    pub specular_model: SpecularModel,
    /// Picks the SPIR-V variant of the smooth modes (a qualifier, not a constant).
    pub interpolation: Interpolation,
    pub modes: Vec<ShadingMode>,
}

/// "flat, quadratic and adaptive modes": the modes that pull triangles from storage buffers
/// (in their draw or their compute pass).
fn pulled_modes() -> String {
    let names: Vec<_> = MODES
        .iter()
        .filter(|m| m.pulls_vertices())
        .map(|m| m.name)
        .collect();
    let noun = if names.len() > 1 { "modes" } else { "mode" };
    format!("{} {noun}", crate::shading::join_names(&names, "and"))
}

impl Features {
    pub fn of(scene: &EyeScene, modes: &[ShadingMode]) -> Features {
        let count =
            |f: fn(&LightKind) -> bool| scene.lights.iter().filter(|l| f(&l.kind)).count() as u32;
        let positional = scene
            .lights
            .iter()
            .filter(|l| !matches!(l.kind, LightKind::Directional { .. }));
        let any_positive = |v: DVec3| v.max_element() > 0.0;
        let mut unique_modes = Vec::new();
        for &m in modes {
            if !unique_modes.contains(&m) {
                unique_modes.push(m);
            }
        }
        Features {
            point_lights: count(|k| matches!(k, LightKind::Point { .. })),
            directional_lights: count(|k| matches!(k, LightKind::Directional { .. })),
            spot_lights: count(|k| matches!(k, LightKind::Spot { .. })),
            warn_lights: count(|k| matches!(k, LightKind::Warn { .. })),
            warn_flaps: scene
                .lights
                .iter()
                .any(|l| matches!(l.kind, LightKind::Warn { flaps, .. } if !flaps.is_none())),
            warn_cones: scene.lights.iter().any(
                |l| matches!(l.kind, LightKind::Warn { cutoff_deg, .. } if cutoff_deg < 180.0),
            ),
            depth_cue: scene.depth_cue.is_some(),
            overflow: scene.model.overflow,
            attenuation: positional
                .clone()
                .any(|l| l.attenuation != Attenuation::NONE),
            specular: scene.draws.iter().any(|d| any_positive(d.material.ks))
                && scene.lights.iter().any(|l| any_positive(l.specular)),
            spot_falloff: scene.lights.iter().any(|l| match l.kind {
                LightKind::Spot { exponent, .. } | LightKind::Warn { exponent, .. } => {
                    exponent != 0.0
                }
                _ => false,
            }),
            emission: scene.draws.iter().any(|d| any_positive(d.material.ke)),
            ambient: scene.draws.iter().any(|d| any_positive(d.material.ka))
                && (any_positive(scene.global_ambient)
                    || scene.lights.iter().any(|l| any_positive(l.ambient))),
            soft_spot: scene.lights.iter().any(|l| {
                matches!(l.kind, LightKind::Spot { cutoff_deg, inner_cutoff_deg, .. }
                    if inner_cutoff_deg < cutoff_deg)
            }),
            light_ambient: scene.model.light_ambient,
            two_sided: scene.model.two_sided,
            cull: scene.model.cull,
            viewer: scene.model.viewer,
            specular_model: scene.model.specular,
            interpolation: scene.model.interpolation,
            modes: unique_modes,
        }
    }

    /// The specialization constants, by id (`constant::*`), as 32-bit values.
    /// `generic` keeps every feature on and loops over the runtime light count instead;
    /// `light_capacity` sizes the lights array.
    pub fn constants(&self, generic: bool, light_capacity: u32) -> [u32; CONSTANT_COUNT] {
        let mut c = [None; CONSTANT_COUNT];
        let mut set = |id: u32, value: u32| c[id as usize] = Some(value);
        set(constant::GENERIC, generic as u32);
        set(constant::POINT_LIGHTS, self.point_lights);
        set(constant::DIRECTIONAL_LIGHTS, self.directional_lights);
        set(constant::SPOT_LIGHTS, self.spot_lights);
        set(constant::ATTENUATION, self.attenuation as u32);
        set(constant::SPECULAR, self.specular as u32);
        set(
            constant::BLINN,
            (self.specular_model == SpecularModel::Blinn) as u32,
        );
        set(constant::SPOT_FALLOFF, self.spot_falloff as u32);
        set(constant::EMISSION, self.emission as u32);
        set(constant::AMBIENT, self.ambient as u32);
        set(constant::LIGHT_CAPACITY, light_capacity);
        set(constant::WARN_LIGHTS, self.warn_lights);
        set(constant::WARN_FLAPS, self.warn_flaps as u32);
        set(constant::WARN_CONES, self.warn_cones as u32);
        set(constant::DEPTH_CUE, self.depth_cue as u32);
        set(
            constant::OVERFLOW_SCALES,
            (self.overflow == Overflow::Scale) as u32,
        );
        set(
            constant::LIGHT_AMBIENT_CONSTANT,
            (self.light_ambient == LightAmbient::Constant) as u32,
        );
        set(constant::TWO_SIDED, self.two_sided as u32);
        set(
            constant::INFINITE_VIEWER,
            (self.viewer == Viewer::Infinite) as u32,
        );
        set(constant::SOFT_SPOT, self.soft_spot as u32);
        // A constant added to src/interface.rs but not set above is a programming error,
        // caught by the first render of any test.
        std::array::from_fn(|i| {
            c[i].unwrap_or_else(|| panic!("Features::constants sets no {}", CONSTANTS[i].name))
        })
    }

    /// Modes that pull their triangles (flat, quadratic, adaptive's compute pass) read vertices
    /// and indices from storage buffers.
    pub fn needs_vertex_storage(&self) -> bool {
        self.modes.iter().any(|m| m.spec().pulls_vertices())
    }

    /// Modes drawn from vertex attributes (Gouraud, Phong), and the depth pre-pass of the
    /// per-fragment modes (quadratic's too), read vertex attributes through the index buffer.
    pub fn needs_vertex_input(&self) -> bool {
        self.modes.iter().any(|m| m.spec().reads_attributes())
    }

    /// The terms the adaptive mode's criterion bounds for this scene (glsl/criterion.glsl is
    /// specialised like the pipelines, so the others are not evaluated).
    fn explain_criterion(&self, mode: &str) -> String {
        let mut terms =
            vec!["diffuse max(N·L, 0) across each triangle (the normal's and the light's turn)"];
        if self.specular {
            terms.push(match self.specular_model {
                SpecularModel::Phong => {
                    "the specular lobe (R·V)^e: its curvature, and a highlight peak inside"
                }
                SpecularModel::Blinn => {
                    "the specular lobe (N·H)^e: its curvature, and a highlight peak inside"
                }
            });
        }
        if self.attenuation {
            terms.push("attenuation 1/(a + b·d + c·d²) as d changes across a triangle");
        }
        if self.spot_lights > 0 {
            terms.push(if self.soft_spot {
                "the spot cone: its soft edge's curvature (a hard edge crossing a triangle bounds it by the light's size)"
            } else {
                "the spot cone: a hard edge crossing a triangle bounds it by the light's size"
            });
        }
        if self.spot_lights + self.warn_lights > 0 && self.spot_falloff {
            terms.push("the spot falloff cos^s γ");
        }
        if self.warn_lights > 0 {
            terms.push("Warn's cone and flaps: a boundary crossing a triangle bounds it by the light's size");
        }
        if self.viewer == Viewer::Local {
            terms.push("the view vector's turn (local viewer)");
        }
        terms.push(match self.overflow {
            Overflow::Clamp => "clamping: where the lights may sum above 1, the excess",
            Overflow::Scale => {
                "scaling: a triangle whose lights may sum above 1 is shaded per fragment"
            }
        });
        if self.depth_cue {
            terms.push("depth cueing: the cue's change across a triangle");
        }
        let mut s = format!(
            "{:<13} a triangle is shaded per vertex where the bound on |Gouraud − Phong| is \
             within the tolerance; the bound's terms:\n",
            format!("{mode}:")
        );
        for t in terms {
            let _ = writeln!(s, "                - {t}");
        }
        if !self.specular {
            s.push_str(
                "                (no specular: per vertex is exact up to the diffuse term)\n",
            );
        }
        s
    }

    /// Some kind has more lights than a specialised pipeline's loops unroll
    /// (`UNROLLED_LIGHTS`): its pipelines are the `-looped` variants (glsl/lighting.glsl).
    pub fn loops_lights(&self) -> bool {
        [
            self.point_lights,
            self.directional_lights,
            self.spot_lights,
            self.warn_lights,
        ]
        .into_iter()
        .any(|n| n > UNROLLED_LIGHTS)
    }

    /// How the pipelines loop over the lights, and why (`render --explain`).
    pub fn explain_light_loops(&self, generic: bool) -> String {
        if generic {
            return "light loops:  one runtime loop over the frame's lights, branching on each \
                    light's kind (--generic)"
                .to_string();
        }
        if self.loops_lights() {
            format!(
                "light loops:  loops of constant length (more than {UNROLLED_LIGHTS} lights of \
                 a kind: unrolled, the first image would take seconds more to compile)"
            )
        } else {
            format!(
                "light loops:  unrolled (at most {UNROLLED_LIGHTS} lights of each kind: no loop \
                 overhead per frame)"
            )
        }
    }

    /// The features and what the pipelines leave out, in plain words (`render --explain`).
    pub fn explain(&self) -> String {
        let yes_no = |b: bool| if b { "yes" } else { "no" };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "lights:       {} point, {} directional, {} spot, {} Warn",
            self.point_lights, self.directional_lights, self.spot_lights, self.warn_lights
        );
        if self.warn_lights > 0 {
            let _ = writeln!(
                s,
                "Warn:         flaps {}, cones {}",
                yes_no(self.warn_flaps),
                yes_no(self.warn_cones)
            );
        }
        let _ = writeln!(s, "attenuation:  {}", yes_no(self.attenuation));
        let model = match self.specular_model {
            SpecularModel::Phong => "Phong (R·V)^e",
            SpecularModel::Blinn => "Blinn-Phong (N·H)^e",
        };
        let _ = writeln!(
            s,
            "specular:     {}{}",
            yes_no(self.specular),
            if self.specular {
                format!(", {model}")
            } else {
                String::new()
            }
        );
        let _ = writeln!(s, "spot falloff: {}", yes_no(self.spot_falloff));
        if self.spot_lights > 0 {
            let _ = writeln!(s, "soft spots:   {}", yes_no(self.soft_spot));
        }
        let _ = writeln!(
            s,
            "light ambient: {}",
            match self.light_ambient {
                LightAmbient::Attenuated => "attenuated with the light (GL, seed 001)",
                LightAmbient::Constant =>
                    "constant, outside f_att and the spot factor (seeds 000, 002, 003)",
            }
        );
        let _ = writeln!(
            s,
            "faces:        {}, {}",
            if self.two_sided {
                "two-sided (back faces lit with N reversed)"
            } else {
                "one-sided lighting"
            },
            match self.cull {
                Cull::None => "no culling",
                Cull::Back => "back faces culled",
            }
        );
        let _ = writeln!(
            s,
            "viewer:       {}",
            match self.viewer {
                Viewer::Local => "local (V towards the eye at each point)",
                Viewer::Infinite => "infinite (V = (0, 0, 1) in eye space)",
            }
        );
        let _ = writeln!(s, "emission:     {}", yes_no(self.emission));
        let _ = writeln!(s, "ambient:      {}", yes_no(self.ambient));
        let _ = writeln!(s, "depth cueing: {}", yes_no(self.depth_cue));
        let _ = writeln!(
            s,
            "overflow:     {}",
            match self.overflow {
                Overflow::Clamp => "clamp each channel",
                Overflow::Scale => "scale by the largest channel",
            }
        );
        let names: Vec<_> = self.modes.iter().map(|m| m.name()).collect();
        let _ = writeln!(s, "modes:        {}", names.join(", "));
        let _ = writeln!(
            s,
            "interpolation: {}",
            match self.interpolation {
                Interpolation::Perspective => "perspective-correct",
                Interpolation::ScreenLinear =>
                    "screen-linear (noperspective; flat mode is unaffected)",
            }
        );
        for m in &self.modes {
            if m.spec().evaluation == Evaluation::Sorted {
                s.push_str(&self.explain_criterion(m.name()));
            }
        }
        s.push_str("left out:\n");
        let mut out = Vec::new();
        for (n, kind) in [
            (self.point_lights, "point"),
            (self.directional_lights, "directional"),
            (self.spot_lights, "spot"),
            (self.warn_lights, "Warn"),
        ] {
            if n == 0 {
                out.push(format!("the {kind}-light loop (no {kind} lights)"));
            }
        }
        if !self.attenuation {
            out.push(
                "attenuation 1/(a + b·d + c·d²) (every point and spot light has a = 1, b = c = 0)"
                    .into(),
            );
        }
        if !self.specular {
            out.push("the specular term: no reflection or half vector, no pow (all ks = 0 or no specular light)".into());
        } else {
            out.push(match self.specular_model {
                SpecularModel::Phong => "the half vector H (the scene uses Phong's R·V)".into(),
                SpecularModel::Blinn => {
                    "the reflection vector R (the scene uses Blinn's N·H)".into()
                }
            });
        }
        if self.spot_lights + self.warn_lights > 0 && !self.spot_falloff {
            out.push("the spot falloff pow (every spot and Warn exponent is 0)".into());
        }
        if self.spot_lights > 0 && !self.soft_spot {
            out.push("the soft spot edge (every spot has a hard cutoff)".into());
        }
        if !self.two_sided {
            out.push("the back-face normal flip (one-sided lighting)".into());
        }
        if self.viewer == Viewer::Infinite {
            out.push("the per-point view vector (the viewer is infinite)".into());
        }
        if self.warn_lights > 0 && !self.warn_flaps {
            out.push("Warn's flap test (no Warn light has flaps)".into());
        }
        if self.warn_lights > 0 && !self.warn_cones {
            out.push("Warn's cone test (every Warn cone is 180°)".into());
        }
        if !self.depth_cue {
            out.push("depth cueing (the scene has no [depth_cue])".into());
        }
        if self.overflow == Overflow::Clamp {
            out.push("the overflow scaling (channels are clamped)".into());
        }
        if !self.emission {
            out.push("emission (all ke = 0)".into());
        }
        if !self.ambient {
            out.push("the ambient terms (no ambient light, or all ka = 0)".into());
        }
        for m in ShadingMode::ALL {
            if !self.modes.contains(&m) {
                out.push(format!("the {} pipeline (not asked for)", m.name()));
            }
        }
        if !self.needs_vertex_storage() {
            out.push(format!(
                "the vertex and index storage buffers that only {} read",
                pulled_modes()
            ));
        }
        if !self.needs_vertex_input() {
            out.push(
                "vertex attributes and the index buffer binding (flat pulls vertices itself)"
                    .into(),
            );
        }
        for line in out {
            let _ = writeln!(s, "  - {line}");
        }
        s
    }
}
