//! Shading modes and the scene-wide choices that select how the lighting model is evaluated.

use serde::{Deserialize, Serialize};

/// Where the lighting model is evaluated. Each mode is its own graphics pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ShadingMode {
    /// One color per triangle.
    Flat,
    /// Lighting per vertex, colors interpolated.
    Gouraud,
    /// Normals and positions interpolated, lighting per fragment.
    Phong,
    /// A quadratic normal field per triangle (van Overveld & Wyvill 1997), lighting per fragment.
    Quadratic,
    /// Per triangle and frame, Gouraud where a bound on its error against Phong is within the
    /// tolerance, Phong elsewhere (reference/criterion.rs, ADAPTIVE.md).
    Adaptive,
}

/// The adaptive mode's tolerance where the scene gives none, in 8-bit steps (1/255).
pub const DEFAULT_ADAPTIVE_TOLERANCE: f64 = 1.0;

/// An adaptive tolerance from a command line, in 8-bit steps, held to the scene file's range.
pub fn parse_tolerance(text: &str) -> Result<f64, String> {
    let steps: f64 = text
        .parse()
        .map_err(|_| format!("{text:?} is not a number of 8-bit steps, e.g. 1 or 0.5"))?;
    match tolerance_problem(steps) {
        Some(m) => Err(m),
        None => Ok(steps),
    }
}

/// What is wrong with an adaptive tolerance of `steps` 8-bit steps, if anything.
pub fn tolerance_problem(steps: f64) -> Option<String> {
    (!(steps.is_finite() && (0.0..=255.0).contains(&steps))).then(|| {
        format!(
            "{steps} is not a tolerance: give 8-bit steps from 0 (every triangle per fragment) \
             to 255 (every triangle per vertex), e.g. {DEFAULT_ADAPTIVE_TOLERANCE}"
        )
    })
}

/// How a mode's draw gets its triangles' corners.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fetch {
    /// Vertex attributes (position, normal) through the index buffer.
    Attributes,
    /// The vertex shader pulls its whole triangle from the vertex and index storage buffers
    /// (drawn without an index buffer), so it can pass per-triangle values on `flat`.
    Pulled,
}

/// One shading mode, everything the renderer, the command line and `--explain` derive from:
/// adding a mode is a row here, its shaders in glsl/, and its exact evaluation in the reference.
#[derive(Debug)]
pub struct ModeSpec {
    pub mode: ShadingMode,
    /// The name on the command line, in scene files, output names and reports.
    pub name: &'static str,
    /// The shader pair in glsl/: `<shaders>.vert` and `<shaders>.frag`.
    pub shaders: &'static str,
    pub fetch: Fetch,
    /// A compute pass before the draw (flat: lights each triangle once into a color buffer).
    pub compute_pass: bool,
    /// Lights per fragment, so the depth pre-pass pays: each pixel is shaded once.
    pub per_fragment: bool,
    /// Interpolates something across the triangle, so it has a screen-linear variant.
    pub interpolates: bool,
    /// Needs varyings of its own for two-sided lighting (Gouraud's back colors), so its shaders
    /// have a two-sided variant (`#ifdef TWO_SIDED_VARYINGS`) and the one-sided one goes without.
    pub two_sided_varyings: bool,
    /// Its compute pass sorts the triangles into two index lists, drawn with Gouraud's and
    /// Phong's shaders (adaptive); `shaders` then names only the compute pass.
    pub split: bool,
}

/// Every shading mode, in `ShadingMode::ALL` order.
pub const MODES: [ModeSpec; 5] = [
    ModeSpec {
        mode: ShadingMode::Flat,
        name: "flat",
        shaders: "flat",
        fetch: Fetch::Pulled,
        compute_pass: true,
        per_fragment: false,
        interpolates: false,
        two_sided_varyings: false,
        split: false,
    },
    ModeSpec {
        mode: ShadingMode::Gouraud,
        name: "gouraud",
        shaders: "gouraud",
        fetch: Fetch::Attributes,
        compute_pass: false,
        per_fragment: false,
        interpolates: true,
        two_sided_varyings: true,
        split: false,
    },
    ModeSpec {
        mode: ShadingMode::Phong,
        name: "phong",
        shaders: "phong",
        fetch: Fetch::Attributes,
        compute_pass: false,
        per_fragment: true,
        interpolates: true,
        two_sided_varyings: false,
        split: false,
    },
    ModeSpec {
        mode: ShadingMode::Quadratic,
        name: "quadratic",
        shaders: "quadratic",
        fetch: Fetch::Pulled,
        compute_pass: false,
        per_fragment: true,
        interpolates: true,
        two_sided_varyings: false,
        split: false,
    },
    ModeSpec {
        mode: ShadingMode::Adaptive,
        name: "adaptive",
        shaders: "adaptive",
        fetch: Fetch::Attributes,
        compute_pass: true,
        // Its Phong list does: without the depth pre-pass it shades hidden surfaces too
        // (measured 1.5× Phong's frame on spheres at tolerance 0).
        per_fragment: true,
        interpolates: true,
        two_sided_varyings: true,
        split: true,
    },
];

impl ShadingMode {
    pub const ALL: [ShadingMode; 5] = [
        ShadingMode::Flat,
        ShadingMode::Gouraud,
        ShadingMode::Phong,
        ShadingMode::Quadratic,
        ShadingMode::Adaptive,
    ];

    /// This mode's row of `MODES`.
    pub fn spec(self) -> &'static ModeSpec {
        &MODES[self as usize]
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }

    pub fn from_name(name: &str) -> Option<Self> {
        MODES.iter().find(|m| m.name == name).map(|m| m.mode)
    }

    /// The names, as a user would list them: "flat, gouraud, phong, quadratic".
    pub fn names() -> String {
        MODES.map(|m| m.name).join(", ")
    }
}

/// The specular term S.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpecularModel {
    /// S = max(R·V, 0)^e
    #[default]
    Phong,
    /// S = max(N·H, 0)^e with H = (L + V)/|L + V|
    Blinn,
}

/// How flat shading picks its one color per triangle (the seeds give both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlatMethod {
    /// Illuminate the triangle's centroid with its face normal.
    #[default]
    Centroid,
    /// Average the illumination of the three vertices (with their vertex normals).
    VertexAverage,
}

/// What happens when the summed lights exceed the displayable range in some channel (seed 002).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Overflow {
    /// Clamp each channel to [0, 1] on its own (a bright colored light turns white).
    #[default]
    Clamp,
    /// Where any channel exceeds 1, divide all three by the largest: hue and saturation are
    /// kept at the expense of the value.
    Scale,
}

/// The scene-wide choices of how the model is evaluated (the scene file's `[shading]`, besides
/// the mode), kept together so they pass from the scene to eye space, the reference and the GPU
/// as one value instead of field by field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ModelChoices {
    pub specular: SpecularModel,
    pub flat_method: FlatMethod,
    pub interpolation: Interpolation,
    pub overflow: Overflow,
    pub attenuation_form: AttenuationForm,
    pub light_ambient: LightAmbient,
    /// Back faces are lit with their normal reversed (GL's two-sided light model).
    pub two_sided: bool,
    pub cull: Cull,
    pub viewer: Viewer,
}

/// Whether each light's ambient part ka·Ia,i is scaled by that light's attenuation and spot
/// factor, as its diffuse and specular parts are. The seeds differ: seed 001 scales every term
/// (so does GL); seeds 000, 002 and 003 keep ambient outside the attenuated sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LightAmbient {
    /// f_att · spot · (ka·Ia,i + kd·Id,i·(N·L) + ks·Is,i·S): GL and seed 001.
    #[default]
    Attenuated,
    /// ka·Ia,i + f_att · spot · (kd·Id,i·(N·L) + ks·Is,i·S): seeds 000, 002 and 003.
    Constant,
}

/// Which triangles the rasteriser drops, by their winding on screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cull {
    /// Every triangle is drawn (GL's default): open meshes show their inside.
    #[default]
    None,
    /// Triangles wound clockwise on screen (seen from behind) are not drawn.
    Back,
}

/// Where the view vector V points from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Viewer {
    /// V from the point to the eye, per point (GL's local viewer).
    #[default]
    Local,
    /// V = (0, 0, 1) in eye space everywhere, the viewer at infinity along the view axis: the
    /// classic cheap variant (GL's default non-local viewer), exact for an orthographic view.
    Infinite,
}

/// The form of the distance attenuation factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AttenuationForm {
    /// f_att = 1/(a + b·d + c·d²), which exceeds 1 where the denominator is below 1.
    #[default]
    Plain,
    /// f_att = min(1/(a + b·d + c·d²), 1): a light never brightens a surface beyond its
    /// intensity (seed 002's form).
    Clamped,
}

/// How the smooth varyings (Gouraud's colors, Phong's and quadratic's positions, normals and
/// barycentrics) are interpolated across a triangle's pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// Perspective-correct: linear on the triangle in eye space.
    #[default]
    Perspective,
    /// Linear in screen space, after the perspective divide, as a scanline renderer that
    /// interpolates in screen coordinates does (the seeds' "perspective distortion").
    ScreenLinear,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_in_mode_order() {
        for (i, mode) in ShadingMode::ALL.into_iter().enumerate() {
            assert_eq!(MODES[i].mode, mode);
            assert_eq!(mode.spec().mode, mode);
            assert_eq!(ShadingMode::from_name(mode.name()), Some(mode));
        }
    }

    /// Scene files name modes through serde; those names are the table's.
    #[test]
    fn scene_files_use_the_table_names() {
        #[derive(Deserialize)]
        struct Shading {
            mode: ShadingMode,
        }
        for spec in &MODES {
            let parsed: Shading = toml::from_str(&format!("mode = {:?}", spec.name)).unwrap();
            assert_eq!(parsed.mode, spec.mode);
        }
    }
}
