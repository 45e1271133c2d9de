//! Shading modes and the scene-wide choices that select how the lighting model is evaluated.

use serde::Deserialize;

/// Where the lighting model is evaluated. Each mode is its own graphics pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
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
}

impl ShadingMode {
    pub const ALL: [ShadingMode; 4] = [
        ShadingMode::Flat,
        ShadingMode::Gouraud,
        ShadingMode::Phong,
        ShadingMode::Quadratic,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ShadingMode::Flat => "flat",
            ShadingMode::Gouraud => "gouraud",
            ShadingMode::Phong => "phong",
            ShadingMode::Quadratic => "quadratic",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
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
