//! Shading modes and the scene-wide choices that select how the lighting model is evaluated.

use serde::{Deserialize, Serialize};

use crate::pass::{Buffer, Compute, Depth, Draw, Fetch, Pass, Triangles};
use crate::values::MAX_TOLERANCE_STEPS;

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
    /// The interpolated eye-space normal as a color, n·0.5 + 0.5: the debug view, unlit.
    Normals,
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
    (!(steps.is_finite() && (0.0..=MAX_TOLERANCE_STEPS).contains(&steps))).then(|| {
        format!(
            "{steps} is not a tolerance: give 8-bit steps from 0 (every triangle per fragment) \
             to 255 (every triangle per vertex), e.g. {DEFAULT_ADAPTIVE_TOLERANCE}"
        )
    })
}

/// What a mode's image holds, which the reference evaluates exactly (src/reference/raycast.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Evaluation {
    /// The lighting model once per triangle (the scene's flat method).
    PerTriangle,
    /// The model at the vertices, colors interpolated.
    PerVertex,
    /// The model per point, with the interpolated unit normal.
    PerFragment,
    /// The model per point, with the quadratic normal field's unit normal.
    QuadraticField,
    /// Per vertex where the adaptive criterion's bound is within the tolerance, else per
    /// fragment.
    Sorted,
    /// No lighting: the interpolated unit eye-space normal n as the color n·0.5 + 0.5.
    EyeNormal,
}

/// One shading mode, everything the renderer, the command line, `--explain` and the reports
/// derive from: adding a mode is a row here, its shaders in glsl/, its tests and its docs.
#[derive(Debug)]
pub struct ModeSpec {
    pub mode: ShadingMode,
    /// The name on the command line, in scene files, output names and reports.
    pub name: &'static str,
    /// What a frame runs, in order (src/pass.rs).
    pub passes: &'static [Pass],
    pub evaluation: Evaluation,
    /// Evaluates the lighting model, so it is among `--mode all`, the benchmark's sweep and
    /// the error measures (the normals view is not).
    pub lit: bool,
    /// Its color in the benchmark's plots (sRGB).
    pub color: [u8; 3],
}

impl ModeSpec {
    /// Some draw lights per fragment after the depth pre-pass, where shading a hidden
    /// surface costs the most.
    pub fn has_prepass(&self) -> bool {
        self.passes
            .iter()
            .any(|p| matches!(p, Pass::DepthPrepass(_)))
    }

    /// Some pass pulls the mesh from the vertex and index storage buffers.
    pub fn pulls_vertices(&self) -> bool {
        self.passes
            .iter()
            .any(|p| p.storage().iter().any(|&(b, _)| b == Buffer::Vertices))
    }

    /// Some pass reads vertex attributes through an index buffer.
    pub fn reads_attributes(&self) -> bool {
        self.passes.iter().any(Pass::reads_attributes)
    }

    /// Its draws, in order.
    pub fn draws(&self) -> impl Iterator<Item = &'static Draw> {
        self.passes.iter().filter_map(|p| match p {
            Pass::Draw(d) => Some(d),
            _ => None,
        })
    }
}

/// A draw through the vertex attributes over `triangles`, in the ordinary way.
const fn attributes(shaders: &'static str, triangles: Triangles, depth: Depth) -> Draw {
    Draw {
        shaders,
        fetch: Fetch::Attributes,
        triangles,
        reads: &[],
        depth,
        interpolates: true,
        two_sided_varyings: false,
    }
}

/// Gouraud's draw: its colors interpolated, with back colors for two-sided lighting.
const fn gouraud(triangles: Triangles) -> Draw {
    Draw {
        two_sided_varyings: true,
        ..attributes("gouraud", triangles, Depth::Write)
    }
}

/// Every shading mode, in `ShadingMode::ALL` order.
pub const MODES: [ModeSpec; 6] = [
    ModeSpec {
        mode: ShadingMode::Flat,
        name: "flat",
        passes: &[
            // Lights each triangle once into its color...
            Pass::Compute(Compute {
                shader: "flat",
                reads: &[Buffer::Vertices, Buffer::Indices],
                writes: &[Buffer::TriangleValues],
            }),
            // ...which the draw passes on `flat`.
            Pass::Draw(Draw {
                shaders: "flat",
                fetch: Fetch::Pulled,
                triangles: Triangles::Scene,
                reads: &[Buffer::TriangleValues],
                depth: Depth::Write,
                interpolates: false,
                two_sided_varyings: false,
            }),
        ],
        evaluation: Evaluation::PerTriangle,
        lit: true,
        color: [214, 96, 77],
    },
    ModeSpec {
        mode: ShadingMode::Gouraud,
        name: "gouraud",
        passes: &[Pass::Draw(gouraud(Triangles::Scene))],
        evaluation: Evaluation::PerVertex,
        lit: true,
        color: [67, 147, 195],
    },
    ModeSpec {
        mode: ShadingMode::Phong,
        name: "phong",
        passes: &[
            Pass::DepthPrepass(Triangles::Scene),
            Pass::Draw(attributes("phong", Triangles::Scene, Depth::AfterPrepass)),
        ],
        evaluation: Evaluation::PerFragment,
        lit: true,
        color: [77, 172, 38],
    },
    ModeSpec {
        mode: ShadingMode::Quadratic,
        name: "quadratic",
        passes: &[
            Pass::DepthPrepass(Triangles::Scene),
            Pass::Draw(Draw {
                shaders: "quadratic",
                fetch: Fetch::Pulled,
                triangles: Triangles::Scene,
                reads: &[],
                depth: Depth::AfterPrepass,
                interpolates: true,
                two_sided_varyings: false,
            }),
        ],
        evaluation: Evaluation::QuadraticField,
        lit: true,
        color: [152, 78, 163],
    },
    ModeSpec {
        mode: ShadingMode::Adaptive,
        name: "adaptive",
        passes: &[
            // Bounds each triangle's |Gouraud − Phong| and sorts it into one of two lists.
            Pass::Compute(Compute {
                shader: "adaptive",
                reads: &[Buffer::Vertices, Buffer::Indices],
                writes: &[
                    Buffer::TriangleValues,
                    Buffer::PerVertexList,
                    Buffer::PerFragmentList,
                ],
            }),
            // Gouraud's list first, laying down depth; then the pre-pass over Phong's list
            // alone, so each of its pixels is shaded once (all three compute bit-identical
            // depths: clip_position). Without the pre-pass Phong's list shades hidden surfaces
            // too (measured 1.5× Phong's frame on spheres at tolerance 0).
            Pass::Draw(gouraud(Triangles::List(Buffer::PerVertexList))),
            Pass::DepthPrepass(Triangles::List(Buffer::PerFragmentList)),
            Pass::Draw(attributes(
                "phong",
                Triangles::List(Buffer::PerFragmentList),
                Depth::AfterPrepass,
            )),
            // Each triangle's bound and list, for the promotion map and the reports.
            Pass::Readback(Buffer::TriangleValues),
        ],
        evaluation: Evaluation::Sorted,
        lit: true,
        color: [230, 159, 0],
    },
    ModeSpec {
        mode: ShadingMode::Normals,
        name: "normals",
        passes: &[Pass::Draw(attributes(
            "normals",
            Triangles::Scene,
            Depth::Write,
        ))],
        evaluation: Evaluation::EyeNormal,
        lit: false,
        color: [128, 128, 255],
    },
];

impl ShadingMode {
    /// Every mode, in the table's order.
    /// The mode of a scene file that names none (`[shading] mode`): per-fragment lighting,
    /// the model as the lecture notes define it.
    pub const DEFAULT: ShadingMode = ShadingMode::Phong;

    pub const ALL: [ShadingMode; MODES.len()] = {
        let mut all = [ShadingMode::Flat; MODES.len()];
        let mut i = 0;
        while i < MODES.len() {
            all[i] = MODES[i].mode;
            i += 1;
        }
        all
    };

    /// The modes that evaluate the lighting model (`--mode all`, the benchmark, the error
    /// measures), in the table's order.
    pub const LIT: [ShadingMode; lit_count()] = {
        let mut lit = [ShadingMode::Flat; lit_count()];
        let (mut i, mut n) = (0, 0);
        while i < MODES.len() {
            if MODES[i].lit {
                lit[n] = MODES[i].mode;
                n += 1;
            }
            i += 1;
        }
        lit
    };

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

    /// Sorts its triangles per frame into per-vertex and per-fragment shading, and reads the
    /// sort back (`Evaluation::Sorted`: what `--promotion-map` shows).
    pub fn sorts(self) -> bool {
        self.spec().evaluation == Evaluation::Sorted
    }

    /// The names, as a user would list them: "flat, gouraud, phong, quadratic".
    pub fn names() -> String {
        MODES.map(|m| m.name).join(", ")
    }
}

/// Names as a sentence lists them: "a, b or c" with `joint` "or", "a" alone.
pub fn join_names(names: &[&str], joint: &str) -> String {
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} {joint} {last}", rest.join(", ")),
        _ => names.join(""),
    }
}

const fn lit_count() -> usize {
    let (mut i, mut n) = (0, 0);
    while i < MODES.len() {
        if MODES[i].lit {
            n += 1;
        }
        i += 1;
    }
    n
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

    /// The memory estimate's counts, read off the passes (budget::render_need): Phong's draw
    /// and its pre-pass, flat's per-triangle colors, adaptive's bounds (read back) and lists.
    #[test]
    fn the_estimate_counts_what_the_passes_declare() {
        let passes = |m: ShadingMode| crate::pass::resolve(m.spec().passes, true);
        let count = |m| crate::pass::pipeline_count(&passes(m));
        let bytes = |m| crate::pass::written_buffer_bytes(&passes(m), 500, 1000);
        assert_eq!(
            (count(ShadingMode::Phong), bytes(ShadingMode::Phong)),
            (2, 0)
        );
        assert_eq!(
            (count(ShadingMode::Gouraud), bytes(ShadingMode::Gouraud)),
            (1, 0)
        );
        assert_eq!(bytes(ShadingMode::Flat), 16 * 1000);
        assert_eq!(bytes(ShadingMode::Adaptive), (2 * 16 + 2 * 12) * 1000);
    }

    #[test]
    fn the_table_is_in_mode_order() {
        for (i, mode) in ShadingMode::ALL.into_iter().enumerate() {
            assert_eq!(MODES[i].mode, mode);
            assert_eq!(mode.spec().mode, mode);
            assert_eq!(ShadingMode::from_name(mode.name()), Some(mode));
        }
    }

    /// What the renderer assumes of every row: compute passes first (they run before the
    /// render pass), an after-pre-pass draw preceded by the pre-pass over its triangles, a list
    /// drawn, read or read back only after a compute pass of the same mode wrote it, and at
    /// least one draw.
    #[test]
    fn every_row_declares_passes_the_renderer_can_run() {
        for spec in &MODES {
            let passes = spec.passes;
            let first_other = passes
                .iter()
                .position(|p| !matches!(p, Pass::Compute(_)))
                .unwrap_or(passes.len());
            assert!(
                passes[first_other..]
                    .iter()
                    .all(|p| !matches!(p, Pass::Compute(_))),
                "{}: a compute pass after a draw",
                spec.name
            );
            assert!(spec.draws().count() > 0, "{}: no draw", spec.name);
            let written_before = |i: usize, b: Buffer| {
                matches!(b, Buffer::Vertices | Buffer::Indices)
                    || passes[..i]
                        .iter()
                        .any(|p| matches!(p, Pass::Compute(c) if c.writes.contains(&b)))
            };
            for (i, p) in passes.iter().enumerate() {
                match p {
                    Pass::Draw(d) => {
                        if d.depth == Depth::AfterPrepass {
                            assert!(
                                passes[..i].contains(&Pass::DepthPrepass(d.triangles)),
                                "{}: {} draws after a pre-pass it lacks",
                                spec.name,
                                d.shaders
                            );
                        }
                        if let Triangles::List(b) = d.triangles {
                            assert!(b.is_index_list() && written_before(i, b), "{}", spec.name);
                            assert_ne!(d.fetch, Fetch::Pulled, "{}: a pulled list", spec.name);
                        }
                        for &b in d.reads {
                            assert!(written_before(i, b), "{}: reads {b:?}", spec.name);
                        }
                    }
                    Pass::DepthPrepass(Triangles::List(b)) | Pass::Readback(b) => {
                        assert!(written_before(i, *b), "{}: {b:?} unwritten", spec.name);
                    }
                    Pass::Compute(c) => {
                        for &b in c.reads {
                            assert!(written_before(i, b), "{}: reads {b:?}", spec.name);
                        }
                    }
                    Pass::DepthPrepass(Triangles::Scene) => {}
                }
            }
        }
    }

    #[test]
    fn all_and_lit_follow_the_table() {
        assert_eq!(ShadingMode::ALL.len(), MODES.len());
        let lit: Vec<_> = MODES.iter().filter(|m| m.lit).map(|m| m.mode).collect();
        assert_eq!(ShadingMode::LIT.to_vec(), lit);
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
