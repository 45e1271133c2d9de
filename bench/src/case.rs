//! The benchmark harness: scenes for the sweep, timing of every program side by side in one
//! renderer, and the error of each shading mode against the f64 truth.

use std::path::Path;
use std::time::Instant;

use glam::{DMat4, DVec3};

use vkshade::antialias::Antialias;
use vkshade::error::{Error, Result};
use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::{ColorTarget, Context, Program, RenderOptions, Renderer};
use vkshade::mesh::{self, Mesh, Shape};
use vkshade::metrics::{self, ErrorStats, ImageErrors};

use crate::timing::{MedianCi, Spread};
use vkshade::output;
use vkshade::reference::{render_truth, Truth, TruthOptions};
use vkshade::scene::{
    Attenuation, Camera, Light, LightKind, Material, Object, Part, Projection, Scene,
};
use vkshade::shading::{FlatMethod, Interpolation, ModelChoices, ShadingMode, SpecularModel};

/// What the sweep renders: an analytic sphere or torus at a tessellation, or a mesh file.
#[derive(Debug, Clone)]
pub enum Geometry {
    Sphere {
        segments: u32,
    },
    /// Major radius 1, minor 0.35, `segments` × `segments`/2, tilted to show its inner side
    /// (where normals vary unlike a sphere's, and quadratic interpolation differs from Phong).
    Torus {
        segments: u32,
    },
    Mesh {
        name: String,
        mesh: Mesh,
    },
}

/// The bench torus's tilt about x, so the camera sees into the hole.
const TORUS_TILT_DEG: f64 = 55.0;
const TORUS_MINOR: f64 = 0.35;

impl Geometry {
    pub fn name(&self) -> String {
        match self {
            Geometry::Sphere { segments } => format!("sphere-{segments}"),
            Geometry::Torus { segments } => format!("torus-{segments}"),
            Geometry::Mesh { name, .. } => name.clone(),
        }
    }

    /// Every tessellation of this shape has the same exact surface (and so the same truth).
    pub fn analytic(&self) -> Option<&'static str> {
        match self {
            Geometry::Sphere { .. } => Some("sphere"),
            Geometry::Torus { .. } => Some("torus"),
            Geometry::Mesh { .. } => None,
        }
    }

    /// Load an OBJ file as one mesh (all its parts merged), for the sweep. Welded, as the
    /// sweep's figures were measured (the teapot's patch seams hidden).
    pub fn load(name: &str, path: &Path) -> Result<Geometry> {
        let welded = mesh::NormalOptions {
            weld: Some(true),
            ..mesh::NormalOptions::default()
        };
        let loaded = mesh::load_obj_with(path, &welded)?;
        let mut merged = Mesh::default();
        for part in loaded.parts {
            let base = merged.positions.len() as u32;
            merged.positions.extend(part.mesh.positions);
            merged.normals.extend(part.mesh.normals);
            merged
                .indices
                .extend(part.mesh.indices.iter().map(|i| i + base));
        }
        Ok(Geometry::Mesh {
            name: name.into(),
            mesh: merged,
        })
    }

    fn part(&self) -> (Mesh, Option<Shape>) {
        match self {
            Geometry::Sphere { segments } => {
                let shape = Shape::Sphere {
                    segments: *segments,
                    rings: (*segments / 2).max(2),
                };
                (shape.mesh(), Some(shape))
            }
            Geometry::Torus { segments } => {
                let shape = Shape::Torus {
                    major_radius: 1.0,
                    minor_radius: TORUS_MINOR,
                    segments: *segments,
                    sides: (*segments / 2).max(3),
                };
                (shape.mesh(), Some(shape))
            }
            Geometry::Mesh { mesh, .. } => (mesh.clone(), None),
        }
    }
}

/// One benchmark configuration.
#[derive(Debug, Clone)]
pub struct Case {
    pub geometry: Geometry,
    pub lights: usize,
    pub width: u32,
    pub height: u32,
    /// Multisampling and supersampling (the truth is the same whatever this is).
    pub antialias: Antialias,
}

/// A glossy material with a tight highlight, so that the modes differ.
pub fn bench_material() -> Material {
    Material {
        ka: DVec3::new(0.15, 0.12, 0.1),
        kd: DVec3::new(0.7, 0.5, 0.35),
        ks: DVec3::splat(0.6),
        ke: DVec3::ZERO,
        shininess: 50.0,
    }
}

/// `n` point lights spread over the hemisphere facing the camera (golden-angle spiral), with
/// intensities scaled so the total stays in range as `n` grows.
pub fn light_rig(n: usize) -> Vec<Light> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64;
            let z = 0.25 + 0.75 * t; // toward the camera (+z)
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64 + 0.7;
            let position = DVec3::new(r * a.cos(), r * a.sin(), z) * 4.0;
            let hue = DVec3::new(1.0, 0.85 + 0.15 * (a.sin()), 0.8 + 0.2 * a.cos());
            Light {
                kind: LightKind::Point { position },
                ambient: DVec3::ZERO,
                diffuse: hue * (1.2 / n as f64),
                specular: hue * (1.0 / (n as f64).sqrt()),
                attenuation: Attenuation {
                    a: 1.0,
                    b: 0.02,
                    c: 0.005,
                },
            }
        })
        .collect()
}

/// The scene of a case: the geometry scaled into the unit sphere at the origin, seen from +z.
pub fn scene(case: &Case) -> Scene {
    let (mesh, shape) = case.geometry.part();
    let mut object = Object {
        name: case.geometry.name(),
        parts: vec![Part {
            name: case.geometry.name(),
            mesh,
            material: bench_material(),
            shape,
        }],
        // Placed as it is first, so its bounds are the mesh's own.
        transform: DMat4::IDENTITY,
    };
    let (lo, hi) = object.bounds();
    let center = (lo + hi) * 0.5;
    let radius = object.parts[0]
        .mesh
        .positions
        .iter()
        .map(|p| DVec3::from_array(p.map(f64::from)).distance(center))
        .fold(0.0, f64::max)
        .max(1e-12);
    // The analytic sphere is already the unit sphere: keep it exact (the truth ray-casts it).
    object.transform = match case.geometry {
        Geometry::Sphere { .. } => DMat4::IDENTITY,
        // Scaled by its exact extent, not the tessellation's, so every tessellation has the
        // same exact surface.
        Geometry::Torus { .. } => {
            DMat4::from_scale(DVec3::splat(1.0 / (1.0 + TORUS_MINOR)))
                * DMat4::from_rotation_x(TORUS_TILT_DEG.to_radians())
        }
        Geometry::Mesh { .. } => {
            DMat4::from_scale(DVec3::splat(1.0 / radius)) * DMat4::from_translation(-center)
        }
    };
    Scene {
        width: case.width,
        height: case.height,
        background: DVec3::new(0.05, 0.05, 0.07),
        antialias: case.antialias,
        encoding: Default::default(),
        camera: Camera {
            eye: DVec3::new(0.0, 0.5, 3.2),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y_deg: 40.0,
            near: 0.5,
            far: 10.0,
            projection: Projection::Perspective,
        },
        mode: ShadingMode::DEFAULT,
        model: ModelChoices {
            specular: SpecularModel::Phong,
            flat_method: FlatMethod::Centroid,
            interpolation: Interpolation::Perspective,
            ..ModelChoices::default()
        },
        global_ambient: DVec3::splat(0.1),
        depth_cue: None,
        adaptive_tolerance: vkshade::shading::DEFAULT_ADAPTIVE_TOLERANCE,
        objects: vec![object],
        lights: light_rig(case.lights),
        loading_bytes: 0,
    }
}

/// How long things took for one program in one case.
#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    /// The first frame after pipeline creation (lavapipe compiles shaders at the first draw).
    pub first_frame_ms: f64,
    /// Submit to fence, per frame, after warm-up.
    pub frame_ms: Spread,
    /// GPU timestamps around the render pass.
    pub gpu_ms: Spread,
    pub readback_ms: Spread,
    /// PNG encoding of the frame (fast compression).
    pub png_ms: Spread,
    /// Filtering a supersampled frame down, on the CPU (0 without supersampling).
    pub downsample_ms: Spread,
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ModeResult {
    pub mode: ShadingMode,
    pub timing: Timing,
    /// The float frame against the truth.
    pub errors: ImageErrors,
    /// The same frame quantised to 8 bits (linear encoding) against the same truth: interior
    /// and silhouette. The difference from `errors` is what 8-bit output adds.
    pub errors_8bit: (ErrorStats, ErrorStats),
    pub non_finite: usize,
}

impl ModeResult {
    /// The share of the 8-bit frame's interior squared error that quantisation adds.
    pub fn interior_quantisation_share(&self) -> f64 {
        metrics::quantisation_share(&self.errors.interior, &self.errors_8bit.0)
    }
}

#[derive(Debug, Clone)]
pub struct CaseResult {
    pub case: Case,
    pub triangles: usize,
    pub floor: Timing,
    pub modes: Vec<ModeResult>,
}

impl CaseResult {
    /// A mode's median frame time over the floor's, both measured in this run.
    pub fn ratio_to_floor(&self, m: &ModeResult) -> f64 {
        m.timing.frame_ms.median / self.floor.frame_ms.median
    }
}

/// The result of mode `m` in a case, where it ran.
pub fn mode(r: &CaseResult, m: ShadingMode) -> Option<&ModeResult> {
    r.modes.iter().find(|x| x.mode == m)
}

#[derive(Debug, Clone, Copy)]
pub struct RunOptions {
    pub warmup: usize,
    pub frames: usize,
    /// Phong's depth pre-pass (see `RenderOptions`).
    pub depth_prepass: bool,
    /// The adaptive mode's tolerance, in 8-bit steps.
    pub adaptive_tolerance: f64,
}

/// The last frame of each mode in a case, kept for heat maps, and the adaptive mode's sort of
/// its last frame.
pub struct Images {
    pub frames: Vec<(ShadingMode, Frame)>,
    pub sort: Option<Vec<Vec<vkshade::adaptive::TriangleSort>>>,
}

/// The f64 truth of a case. For the sphere and torus it is the exact surface, the same at every
/// tessellation, so callers may reuse it across segment counts (see `Geometry::analytic`).
pub fn truth(case: &Case, samples_per_axis: u32) -> Truth {
    let scene = scene(case);
    render_truth(&EyeScene::new(&scene), &TruthOptions { samples_per_axis })
}

/// Render one case: every mode and the floor in one renderer, timed round-robin so that all
/// programs see the same machine state, then compare each mode with the truth.
pub fn run_case(
    ctx: &Context,
    case: &Case,
    truth: &Truth,
    options: &RunOptions,
) -> Result<(CaseResult, Images)> {
    let mut scene = scene(case);
    scene.adaptive_tolerance = options.adaptive_tolerance;
    let eye = EyeScene::new(&scene);
    let programs: Vec<Program> = std::iter::once(Program::Floor)
        .chain(ShadingMode::LIT.iter().map(|&m| m.into()))
        .collect();
    let render_options = RenderOptions {
        depth_prepass: options.depth_prepass,
        ..Default::default()
    };
    let mut renderer = Renderer::with_options(ctx, &eye, &programs, &render_options)?;

    let mut first = vec![0.0; programs.len()];
    let mut last: Vec<Option<Frame>> = vec![None; programs.len()];
    for (i, &p) in programs.iter().enumerate() {
        let t = Instant::now();
        last[i] = Some(renderer.render_program(p)?);
        first[i] = t.elapsed().as_secs_f64() * 1e3;
    }
    for _ in 0..options.warmup {
        for &p in &programs {
            renderer.render_program(p)?;
        }
    }
    let mut samples = vec![(Vec::new(), Vec::new(), Vec::new(), Vec::new()); programs.len()];
    for _ in 0..options.frames {
        for (i, &p) in programs.iter().enumerate() {
            let frame = renderer.render_program(p)?;
            let t = frame.timings;
            samples[i].0.push(t.submit_to_fence_ms);
            samples[i].1.push(t.gpu_draw_ms.unwrap_or(f64::NAN));
            samples[i].2.push(t.readback_ms);
            samples[i].3.push(t.downsample_ms);
            last[i] = Some(frame);
        }
    }
    // The mode that sorts its triangles (adaptive), drawn once more for its sort.
    let sorting = programs
        .iter()
        .copied()
        .find(|p| matches!(p, Program::Shade(m) if m.sorts()));
    let sort = match sorting {
        Some(program) => {
            renderer.render_program(program)?;
            Some(vkshade::adaptive::sort(&renderer.triangle_values()?))
        }
        None => None,
    };
    drop(renderer);

    let mut timings = Vec::new();
    for (i, frame) in last.iter().enumerate() {
        let frame = frame
            .as_ref()
            .expect("every program rendered at least once above");
        let png: Vec<f64> = (0..3)
            .map(|_| {
                let t = Instant::now();
                let _ = output::encode_png(&output::to_rgb8(frame));
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        timings.push(Timing {
            first_frame_ms: first[i],
            frame_ms: Spread::of(&samples[i].0),
            gpu_ms: Spread::of(&samples[i].1),
            readback_ms: Spread::of(&samples[i].2),
            png_ms: Spread::of(&png),
            downsample_ms: Spread::of(&samples[i].3),
        });
    }
    let truth_frame = truth.to_frame();
    let mut modes = Vec::new();
    let mut frames = Vec::new();
    for (i, &p) in programs.iter().enumerate().skip(1) {
        let Program::Shade(mode) = p else { continue };
        let frame = last[i].take().expect("rendered above");
        modes.push(ModeResult {
            mode,
            timing: timings[i],
            errors: metrics::compare_prepared(&frame, truth, &truth_frame),
            errors_8bit: metrics::pixel_errors(&metrics::quantised(&frame), truth),
            non_finite: frame.non_finite_count(),
        });
        frames.push((mode, frame));
    }
    let result = CaseResult {
        case: case.clone(),
        triangles: scene.triangle_count(),
        floor: timings[0],
        modes,
    };
    Ok((result, Images { frames, sort }))
}

/// The four scenes the specialisation is measured on (issue: one directional light without
/// specular; one point light; eight attenuated point lights; a mixed scene).
pub fn specialization_scenes(width: u32, height: u32) -> Vec<(&'static str, Scene)> {
    let base = scene(&Case {
        geometry: Geometry::Sphere { segments: 64 },
        lights: 1,
        width,
        height,
        antialias: Antialias::default(),
    });
    let with = |lights: Vec<Light>, material: Material| {
        let mut s = base.clone();
        s.lights = lights;
        s.objects[0].parts[0].material = material;
        s
    };
    let white = |kind| Light {
        kind,
        ambient: DVec3::ZERO,
        diffuse: DVec3::splat(0.9),
        specular: DVec3::ONE,
        attenuation: Attenuation::NONE,
    };
    let matte = Material {
        ks: DVec3::ZERO,
        ..bench_material()
    };
    let directional = LightKind::Directional {
        direction: DVec3::new(-0.4, -0.5, -1.0).normalize(),
    };
    let point = LightKind::Point {
        position: DVec3::new(2.0, 2.5, 3.0),
    };
    let spot = LightKind::Spot {
        position: DVec3::new(-2.0, 1.0, 3.0),
        direction: DVec3::new(0.5, -0.2, -1.0).normalize(),
        cutoff_deg: 25.0,
        inner_cutoff_deg: 25.0,
        exponent: 4.0,
    };
    let mut mixed = vec![white(point), white(directional), white(spot)];
    mixed[0].attenuation = Attenuation {
        a: 1.0,
        b: 0.05,
        c: 0.01,
    };
    mixed.push(Light {
        diffuse: DVec3::new(0.3, 0.2, 0.1),
        ..white(LightKind::Point {
            position: DVec3::new(-3.0, 0.0, 2.0),
        })
    });
    vec![
        (
            "1 directional, no specular",
            with(vec![white(directional)], matte),
        ),
        ("1 point", with(vec![white(point)], bench_material())),
        ("8 point, attenuated", with(light_rig(8), bench_material())),
        (
            "mixed: 2 point, 1 directional, 1 spot, emission",
            with(
                mixed,
                Material {
                    ke: DVec3::new(0.05, 0.02, 0.0),
                    ..bench_material()
                },
            ),
        ),
    ]
}

/// A pipeline variant the specialisation benchmark times: a label and how its pipelines are
/// built.
pub type Variant = (&'static str, RenderOptions);

/// The variant every other is measured against (speed-up = its frame time over theirs).
pub const BASELINE: &str = "generic";

/// The variants `compare_specialization` times side by side; the baseline must be one of them.
/// Adding a variant is one line here; the table makes its rows from this list.
pub fn specialization_variants() -> Vec<Variant> {
    vec![
        (
            BASELINE,
            RenderOptions {
                generic: true,
                ..Default::default()
            },
        ),
        ("specialised", RenderOptions::default()),
        // What `render -o OUT.png` runs: the specialised pipelines, into the 8-bit target an
        // 8-bit linear PNG needs (gpu::ColorTarget).
        (
            "specialised, 8-bit target",
            RenderOptions {
                target: ColorTarget::Unorm8,
                ..Default::default()
            },
        ),
    ]
}

/// One variant in one scene and mode.
#[derive(Debug, Clone)]
pub struct VariantResult {
    pub label: &'static str,
    pub options: RenderOptions,
    /// First frame (shader compilation), frame and GPU medians.
    pub timing: Timing,
    /// Paired speed-up over the baseline, per round: baseline frame time over this variant's
    /// in the same round (1 for the baseline itself).
    pub speedup_frame: MedianCi,
    /// The same for the GPU timestamp time.
    pub speedup_gpu: MedianCi,
    /// Largest channel difference from the baseline's image.
    pub max_difference: f32,
}

/// One mode of one scene: every variant and the floor timed round-robin in one run.
#[derive(Debug, Clone)]
pub struct SpecializationResult {
    pub scene: String,
    /// Lights in the scene (the target is set for one-light scenes).
    pub lights: usize,
    pub mode: ShadingMode,
    /// Variants in the order of the list given, the baseline among them.
    pub variants: Vec<VariantResult>,
    /// The floor (geometry only, no lighting), in its own renderer in the same rounds.
    pub floor: Timing,
}

impl SpecializationResult {
    pub fn baseline(&self) -> &VariantResult {
        // Every result comes from compare_specialization, which refuses a list without it.
        self.variants
            .iter()
            .find(|v| v.label == BASELINE)
            .expect("compare_specialization checks that the baseline is among the variants")
    }

    /// Baseline frame median over the floor's: the most any pipeline could gain over the
    /// baseline, since the floor draws the same geometry with no lighting.
    pub fn ceiling(&self) -> f64 {
        self.baseline().timing.frame_ms.median / self.floor.frame_ms.median
    }
}

/// Time every variant of `variants` (which must include `BASELINE`) and the floor on one scene,
/// in each shading mode: first frames, then `options.warmup` and `options.frames` rounds, each
/// rendering every program once. The order within a round rotates by one each round, so every
/// program is first, second, … equally often. (`options.depth_prepass` is not used: the
/// variants' options say how they draw.)
pub fn compare_specialization(
    ctx: &Context,
    name: &str,
    scene: &Scene,
    variants: &[Variant],
    options: &RunOptions,
) -> Result<Vec<SpecializationResult>> {
    let base = variants
        .iter()
        .position(|(label, _)| *label == BASELINE)
        .ok_or_else(|| Error::Usage(format!("the variants need a {BASELINE:?} one")))?;
    let eye = EyeScene::new(scene);
    let mut out = Vec::new();
    for mode in ShadingMode::LIT {
        // The variants' renderers, then the floor's.
        let mut renderers = Vec::new();
        for (_, render_options) in variants {
            renderers.push(Renderer::with_options(
                ctx,
                &eye,
                &[Program::Shade(mode)],
                render_options,
            )?);
        }
        renderers.push(Renderer::with_options(
            ctx,
            &eye,
            &[Program::Floor],
            &RenderOptions::default(),
        )?);
        let programs: Vec<Program> = (0..variants.len())
            .map(|_| Program::Shade(mode))
            .chain([Program::Floor])
            .collect();
        let count = renderers.len();

        let mut first = vec![0.0; count];
        let mut last = Vec::new();
        for (i, r) in renderers.iter_mut().enumerate() {
            let t = Instant::now();
            last.push(r.render_program(programs[i])?);
            first[i] = t.elapsed().as_secs_f64() * 1e3;
        }
        let mut frame_ms = vec![Vec::new(); count];
        let mut gpu_ms = vec![Vec::new(); count];
        for round in 0..options.warmup + options.frames {
            for j in 0..count {
                let i = (round + j) % count;
                let f = renderers[i].render_program(programs[i])?;
                if round >= options.warmup {
                    frame_ms[i].push(f.timings.submit_to_fence_ms);
                    gpu_ms[i].push(f.timings.gpu_draw_ms.unwrap_or(f64::NAN));
                }
                last[i] = f;
            }
        }
        drop(renderers);

        let timing = |i: usize| Timing {
            first_frame_ms: first[i],
            frame_ms: Spread::of(&frame_ms[i]),
            gpu_ms: Spread::of(&gpu_ms[i]),
            ..Timing::default()
        };
        // Per round, the baseline's time over this program's.
        let paired = |samples: &[Vec<f64>], i: usize| {
            let ratios: Vec<f64> = samples[base]
                .iter()
                .zip(&samples[i])
                .map(|(b, v)| b / v)
                .collect();
            MedianCi::of(&ratios)
        };
        let variants = variants
            .iter()
            .enumerate()
            .map(|(i, &(label, options))| VariantResult {
                label,
                options,
                timing: timing(i),
                speedup_frame: paired(&frame_ms, i),
                speedup_gpu: paired(&gpu_ms, i),
                max_difference: last[i].max_color_difference(&last[base]),
            })
            .collect();
        out.push(SpecializationResult {
            scene: name.into(),
            lights: scene.lights.len(),
            mode,
            variants,
            floor: timing(count - 1),
        });
    }
    Ok(out)
}
