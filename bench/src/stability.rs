//! Stiff and extreme cases (numerical stability): each a scene rendered in every shading mode,
//! checked for NaN and Inf anywhere in the float target and against the f64 reference.
//! `bench --stability` (`run_report`) writes STABILITY.md from them and fails where a result
//! is not finite, exceeds the bound or compares no pixel; the test suite runs it
//! (tests/doc_commands.rs), under the validation layer.

use std::fmt::Write as _;
use std::path::Path;

use glam::{DMat4, DVec3};

use vkshade::error::Result;
use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::{Context, ContextOptions, RenderOptions};
use vkshade::mesh::Mesh;
use vkshade::prepare::Prepared;
use vkshade::reference::agree;
use vkshade::scene::{self, Scene};
use vkshade::shading::ShadingMode;

/// The agreement bound every case is held to: 1/1024 in every channel of the float image, a
/// quarter of an 8-bit step (as in tests/reference_agreement.rs, where lavapipe measures
/// ~1e-5). A case that needs more has a cause to fix, not a bound to loosen.
pub const BOUND: f64 = 1.0 / 1024.0;

pub struct Case {
    pub name: String,
    /// The item of the stability list it belongs to.
    pub group: &'static str,
    /// What keeps it finite and right (the guard or formulation, where one was needed).
    pub mitigation: &'static str,
    pub scene: Scene,
    /// The same scene at the origin, where the case moves it far away: both must match.
    pub twin: Option<Scene>,
    /// Modes whose error this case reports but does not bound, and why: only where the case
    /// sits on a discontinuity of the model itself, which no f32 evaluation can resolve.
    pub unbounded: Option<(&'static [ShadingMode], &'static str)>,
}

/// One mode of one case.
#[derive(Debug, Clone)]
pub struct ModeOutcome {
    pub mode: ShadingMode,
    pub compared: usize,
    pub max_error: f64,
    /// NaN or ±Inf channel values anywhere in the float target.
    pub non_finite: usize,
    /// Pixels the reference covers that the GPU left empty.
    pub uncovered: usize,
    /// Largest difference from the twin's image, over pixels both cover.
    pub twin_difference: Option<f64>,
    /// Held to the bound (see `Case::unbounded`).
    pub bounded: bool,
}

impl ModeOutcome {
    pub fn passes(&self, bound: f64) -> bool {
        self.non_finite == 0
            && self.uncovered == 0
            && (!self.bounded
                || self.max_error <= bound && self.twin_difference.is_none_or(|d| d <= bound))
    }
}

/// Renders `case` in every mode and compares each image with the reference.
pub fn run(ctx: &Context, case: &Case) -> Result<Vec<ModeOutcome>> {
    let modes = ShadingMode::LIT;
    let frames = render(ctx, &case.scene, &modes)?;
    let twins = match &case.twin {
        Some(t) => Some(render(ctx, t, &modes)?),
        None => None,
    };
    let eye = EyeScene::new(&case.scene);
    let pixels = (case.scene.width * case.scene.height) as f64;
    // About 2,000 sampled pixels per mode, every pixel on small images.
    let step = ((pixels / 2000.0).sqrt().floor() as u32).max(1);
    Ok(modes
        .iter()
        .enumerate()
        .map(|(i, &mode)| {
            let a = agree(&eye, &frames[i], mode, step);
            ModeOutcome {
                mode,
                compared: a.compared,
                max_error: a.max_error,
                non_finite: frames[i].non_finite_count(),
                uncovered: a.uncovered,
                twin_difference: twins
                    .as_ref()
                    .map(|t| covered_difference(&frames[i], &t[i])),
                bounded: case
                    .unbounded
                    .is_none_or(|(modes, _)| !modes.contains(&mode)),
            }
        })
        .collect())
}

/// How many cases there are at least (a case lost from `cases` fails the run).
const MIN_CASES: usize = 40;

/// `bench --stability`: every case in every mode against the f64 reference, written to
/// STABILITY.md; fails where a result exceeds the bound, is not finite or compares no pixel
/// of an image at least 8 pixels on a side.
pub fn run_report(context: &ContextOptions) -> anyhow::Result<()> {
    use anyhow::bail;
    let ctx = Context::new(context)?;
    let (driver, driver_info) = ctx.driver_info();
    let device = format!("{} ({driver}, {driver_info})", ctx.device_name());
    let cases = cases();
    eprintln!("device: {device}; {} stability cases", cases.len());
    if cases.len() < MIN_CASES {
        bail!(
            "{} stability cases, fewer than the {MIN_CASES} STABILITY.md lists",
            cases.len()
        );
    }
    let mut results = Vec::new();
    let mut failed = 0;
    for case in cases {
        let outcomes = run(&ctx, &case)?;
        // A case must look at something. Images under 8 pixels on a side are the exception:
        // there the ±0.5-pixel interior test rejects every pixel of some modes.
        if case.scene.width.min(case.scene.height) >= 8 {
            for o in outcomes.iter().filter(|o| o.compared == 0) {
                failed += 1;
                eprintln!(
                    "FAIL {:<60} {:>8} no pixel compared",
                    case.name,
                    o.mode.name()
                );
            }
        }
        for o in &outcomes {
            let pass = o.passes(BOUND);
            failed += usize::from(!pass);
            eprintln!(
                "{} {:<60} {:>8} max error {:.1e}, NaN/Inf {}",
                if pass { "ok  " } else { "FAIL" },
                case.name,
                o.mode.name(),
                o.max_error,
                o.non_finite
            );
        }
        results.push((case, outcomes));
    }
    let validation = ctx.validation_report();
    if !validation.is_clean() {
        bail!("validation layer: {}", validation.messages.join("\n"));
    }
    let text = report(&results, &device);
    let path = crate::project::root().join("STABILITY.md");
    vkshade::output::write_atomically(&path, text.as_bytes())?;
    eprintln!("wrote {}", path.display());
    if failed > 0 {
        bail!(
            "{failed} case/mode results exceed the bound, are not finite or compare no pixel \
             (see STABILITY.md and the FAIL lines above)"
        );
    }
    Ok(())
}

fn render(ctx: &Context, scene: &Scene, modes: &[ShadingMode]) -> Result<Vec<Frame>> {
    Prepared::of_modes(scene, modes, &RenderOptions::default()).render(ctx)
}

/// The largest channel difference over pixels both frames cover (silhouette pixels may flip
/// coverage under a 1-ulp change of a vertex; that is rasterisation, not shading).
fn covered_difference(a: &Frame, b: &Frame) -> f64 {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, q)| p[3] > 0.5 && q[3] > 0.5)
        .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).abs() as f64))
        .map(|d| if d.is_nan() { f64::INFINITY } else { d })
        .fold(0.0, f64::max)
}

fn parse(text: &str) -> Scene {
    scene::parse(text, Path::new("stability case"), Path::new("."))
        .unwrap_or_else(|e| panic!("a built-in stability case is invalid: {e}"))
}

const IMAGE: &str = "[image]\nwidth = 96\nheight = 72\n";
const CAMERA: &str = "[camera]\neye = [0.0, 1.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n";
const SPHERE: &str = "[[objects]]\nshape = { kind = \"sphere\", segments = 48 }\n";
const PLANE: &str = "[[objects]]\nshape = { kind = \"plane\", size = 6.0, divisions = 8 }\ntranslate = [0.0, -1.0, 0.0]\n";
const WHITE_POINT: &str = "[[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n";

fn case(name: String, group: &'static str, mitigation: &'static str, scene: Scene) -> Case {
    Case {
        name,
        group,
        mitigation,
        scene,
        twin: None,
        unbounded: None,
    }
}

/// Every case, in the order of the stability list.
pub fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    shininess(&mut out);
    magnified_highlights(&mut out);
    lights_on_and_inside(&mut out);
    attenuation(&mut out);
    grazing_and_behind(&mut out);
    undefined_vectors(&mut out);
    degenerate_meshes(&mut out);
    far_from_origin(&mut out);
    extreme_scale(&mut out);
    near_and_far(&mut out);
    intensities(&mut out);
    spots(&mut out);
    image_sizes(&mut out);
    out
}

fn shininess(out: &mut Vec<Case>) {
    for (e, model) in [
        ("0", "phong"),
        ("1e-3", "phong"),
        ("0.5", "phong"),
        ("1", "phong"),
        ("128", "phong"),
        ("1e3", "phong"),
        ("1e4", "phong"),
        ("1e6", "phong"),
        ("1e4", "blinn"),
        ("1e6", "blinn"),
    ] {
        let text = format!(
            "{IMAGE}{CAMERA}[shading]\nspecular = \"{model}\"\n{SPHERE}\
             material = {{ ka = [0.1, 0.1, 0.1], kd = [0.4, 0.4, 0.4], ks = [0.8, 0.8, 0.8], shininess = {e} }}\n{WHITE_POINT}"
        );
        out.push(case(
            format!("shininess e = {e} ({model})"),
            "1. shininess",
            "x^e as exp(e·log(1 − u)) with u = 1 − x taken as |R − V|²/2 (|N − H|²/2): no cancellation near x = 1; e = 0 gives 1, x ≤ 0 gives 0",
            parse(&text),
        ));
    }
}

/// The mirror point on the unit sphere for the eye and light of `CAMERA` and `WHITE_POINT`:
/// where the highlight sits (fixed-point iteration on the half-vector condition).
fn mirror_point(eye: DVec3, light: DVec3) -> DVec3 {
    let mut n = (eye.normalize() + light.normalize()).normalize();
    for _ in 0..50 {
        n = ((light - n).normalize() + (eye - n).normalize()).normalize();
    }
    n
}

/// A highlight of exponent e magnified until it spans many pixels: the sampled pixels then
/// meet R·V within a few f32 ulps of 1, where pow(x, e) loses e·ε of its value.
fn magnified_highlights(out: &mut Vec<Case>) {
    let eye = DVec3::new(0.0, 1.0, 4.0);
    let light = DVec3::new(2.0, 3.0, 4.0);
    let p = mirror_point(eye, light);
    for (e, model, fov) in [
        ("1e4", "phong", "0.6"),
        ("1e6", "phong", "0.06"),
        ("1e6", "blinn", "0.09"),
    ] {
        let text = format!(
            "{IMAGE}[camera]\neye = [{}, {}, {}]\ntarget = [{}, {}, {}]\nfov_y_deg = {fov}\n\
             [shading]\nspecular = \"{model}\"\n{SPHERE}\
             material = {{ ka = [0.1, 0.1, 0.1], kd = [0.4, 0.4, 0.4], ks = [0.8, 0.8, 0.8], shininess = {e} }}\n{WHITE_POINT}",
            eye.x, eye.y, eye.z, p.x, p.y, p.z
        );
        out.push(case(
            format!("shininess e = {e} ({model}), highlight magnified"),
            "1. shininess",
            "x^e as exp(e·log(1 − u)) with u = 1 − x taken as |R − V|²/2 (|N − H|²/2): no cancellation near x = 1",
            parse(&text),
        ));
    }
}

fn lights_on_and_inside(out: &mut Vec<Case>) {
    // On a sphere, not a plane: a light in a plane gives N·L = 0 at every point of it, the
    // model's own on/off edge of the specular term, where f32 decides by rounding (STABILITY.md).
    // On the unit sphere N·L = (P·Q − 1)/|Q − P| < 0 for every point P but the light's Q.
    let text = format!(
        "{IMAGE}{CAMERA}{SPHERE}\
         [[lights]]\nkind = \"point\"\nposition = [0.6, 0.48, 0.64]\nambient = [0.1, 0.1, 0.1]\n\
         {WHITE_POINT}"
    );
    out.push(case(
        "light on the surface (d = 0)".into(),
        "2. light at or inside",
        "L = N where d = 0 (no direction to divide by)",
        parse(&text),
    ));
    let text = format!(
        "{IMAGE}{CAMERA}{SPHERE}\
         [[lights]]\nkind = \"point\"\nposition = [0.0, 0.0, 0.0]\nambient = [0.1, 0.1, 0.1]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [-0.3, -1.0, -0.5]\ndiffuse = [0.3, 0.3, 0.3]\n"
    );
    out.push(case(
        "light inside the object".into(),
        "2. light at or inside",
        "none needed: N·L < 0 everywhere, no diffuse or specular",
        parse(&text),
    ));
}

fn attenuation(out: &mut Vec<Case>) {
    let plane_light = |position: &str, k: &str| {
        parse(&format!(
            "{IMAGE}{CAMERA}{PLANE}\
             [[lights]]\nkind = \"point\"\nposition = {position}\nattenuation = {k}\ndiffuse = [0.5, 0.5, 0.5]\n\
             {WHITE_POINT}"
        ))
    };
    let guard = "f_att = 1/max(a + b·d + c·d², 1e-20): finite where c·d² → 0 with a = 0";
    out.push(case(
        "c alone, light on the surface".into(),
        "3. attenuation",
        guard,
        parse(&format!(
            "{IMAGE}{CAMERA}{SPHERE}\
             [[lights]]\nkind = \"point\"\nposition = [0.6, 0.48, 0.64]\nattenuation = [0.0, 0.0, 1.0]\ndiffuse = [0.5, 0.5, 0.5]\n\
             {WHITE_POINT}"
        )),
    ));
    out.push(case(
        "c alone, light 1e-4 above".into(),
        "3. attenuation",
        guard,
        plane_light("[0.2, -0.9999, 0.3]", "[0.0, 0.0, 1.0]"),
    ));
    out.push(case(
        "stiff a, b, c = 1e-8, 1e8, 1e-8".into(),
        "3. attenuation",
        "none needed: f32 holds the terms",
        plane_light("[0.2, 0.0, 0.3]", "[1e-8, 1e8, 1e-8]"),
    ));
    out.push(case(
        "stiff a, b, c = 1e8, 1e-8, 1e8".into(),
        "3. attenuation",
        "none needed: f32 holds the terms",
        plane_light("[0.2, 0.0, 0.3]", "[1e8, 1e-8, 1e8]"),
    ));
    out.push(case(
        "light at distance 1e6".into(),
        "3. attenuation",
        "none needed: d² = 1e12 is well inside f32",
        plane_light("[0.0, 1e6, 0.0]", "[0.0, 0.0, 1e-12]"),
    ));
}

fn grazing_and_behind(out: &mut Vec<Case>) {
    let exactly_grazing: Option<(&'static [ShadingMode], &'static str)> =
        Some((&[ShadingMode::Quadratic], EXACTLY_GRAZING));
    for (name, direction, unbounded) in [
        ("grazing light, N·L = 0", "[1.0, 0.0, 0.0]", exactly_grazing),
        ("grazing light, N·L = +1e-7", "[1.0, -1e-7, 0.0]", None),
        ("grazing light, N·L = −1e-7", "[1.0, 1e-7, 0.0]", None),
        ("light behind the surface", "[0.0, 1.0, 0.2]", None),
    ] {
        let text = format!(
            "{IMAGE}{CAMERA}{PLANE}material = {{ ka = [0.3, 0.3, 0.3], kd = [0.7, 0.7, 0.7], ks = [1, 1, 1], shininess = 5 }}\n\
             [[lights]]\nkind = \"directional\"\ndirection = {direction}\nambient = [0.2, 0.2, 0.2]\n"
        );
        out.push(Case {
            unbounded,
            ..case(
                name.into(),
                "4. grazing and behind",
                "specular only where N·L > 0: no leak",
                parse(&text),
            )
        });
    }
}

/// Why the exactly grazing case does not bound quadratic mode.
const EXACTLY_GRAZING: &str = "not bounded in quadratic mode: N·L = 0 exactly is where the model switches the specular term from 0 to (R·V)^e; quadratic's f32 normal field is ~1e-6 rad off, so its N·L is ±1e-6 and the term follows the sign of that rounding (see the notes)";

fn undefined_vectors(out: &mut Vec<Case>) {
    let text = format!(
        "{IMAGE}{CAMERA}{SPHERE}material = {{ ks = [1, 1, 1], shininess = 3 }}\n\
         [[lights]]\nkind = \"point\"\nposition = [0.0, 2.0, -6.0]\n[[lights]]\nkind = \"point\"\nposition = [1.0, 1.0, 3.0]\ndiffuse = [0.3, 0.3, 0.3]\n"
    );
    out.push(case(
        "Phong with R·V < 0".into(),
        "5. undefined vectors",
        "none needed: (R·V)^e is 0 for R·V ≤ 0",
        parse(&text),
    ));
    // Seen from below, lit from above: at the center pixel L = −V exactly, so L + V = 0.
    let text = format!(
        "{IMAGE}[camera]\neye = [0.0, -3.0, 0.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\n\
         [shading]\nspecular = \"blinn\"\n\
         [[objects]]\nshape = {{ kind = \"plane\", size = 6.0, divisions = 8 }}\nmaterial = {{ ks = [1, 1, 1], shininess = 2 }}\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, -1.0, 0.0]\nambient = [0.2, 0.2, 0.2]\n"
    );
    out.push(case(
        "Blinn with L = −V (H undefined)".into(),
        "5. undefined vectors",
        "S = 0 where |L + V| < 1e-6: no normalize(0)",
        parse(&text),
    ));
}

/// A 2×1 strip of quads whose vertex normals flip from +z to −z across the middle, plus
/// zero-area triangles and repeated vertices.
fn cancelling_mesh() -> Mesh {
    let positions = vec![
        [-1.5, -0.5, 0.0],
        [0.0, -0.5, 0.0],
        [1.5, -0.5, 0.0],
        [-1.5, 0.5, 0.0],
        [0.0, 0.5, 0.0],
        [1.5, 0.5, 0.0],
        [0.0, -0.5, 0.0], // a duplicate of vertex 1
    ];
    let normals = vec![
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [0.0, 0.0, -1.0],
        [0.0, 0.0, -1.0],
        [0.0, 0.0, 1.0],
    ];
    let indices = vec![
        0, 1, 4, 0, 4, 3, // left quad: normals cancel halfway up
        6, 2, 5, 6, 5, 4, // right quad, from the duplicate vertex
        1, 1, 4, // zero area: a repeated index
        0, 1, 2, // zero area: collinear
    ];
    Mesh {
        positions,
        normals,
        indices,
    }
}

fn degenerate_meshes(out: &mut Vec<Case>) {
    let mut scene = parse(&format!(
        "{IMAGE}[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n{SPHERE}\
         material = {{ ka = [0.2, 0.2, 0.2], ks = [0.5, 0.5, 0.5] }}\n\
         [[lights]]\nkind = \"point\"\nposition = [0.5, 0.5, 2.0]\n"
    ));
    let part = &mut scene.objects[0].parts[0];
    part.mesh = cancelling_mesh();
    part.shape = None;
    out.push(case(
        "normals that cancel; zero-area triangles; duplicate vertices".into(),
        "6. degenerate meshes",
        "a normal sum shorter than 1e-6 becomes V (faces the eye); degenerate faces give V too, and are never rasterised",
        scene,
    ));
}

fn translated(scene: &Scene, by: DVec3) -> Scene {
    let mut s = scene.clone();
    s.camera.eye += by;
    s.camera.target += by;
    for o in &mut s.objects {
        o.transform = DMat4::from_translation(by) * o.transform;
    }
    for l in &mut s.lights {
        use vkshade::scene::LightKind::*;
        match &mut l.kind {
            Point { position } | Spot { position, .. } | Warn { position, .. } => *position += by,
            Directional { .. } => {}
        }
        if let Warn { flaps, .. } = &mut l.kind {
            flaps.lo += by;
            flaps.hi += by;
        }
    }
    s
}

fn far_from_origin(out: &mut Vec<Case>) {
    let origin = parse(&format!(
        "{IMAGE}{CAMERA}{SPHERE}material = {{ ks = [0.8, 0.8, 0.8], shininess = 60 }}\n{PLANE}\
         [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\nattenuation = [1.0, 0.05, 0.01]\n\
         [[lights]]\nkind = \"warn\"\nposition = [-1.0, 3.0, 1.0]\ndirection = [0.2, -1.0, -0.2]\ncutoff_deg = 30\nflaps = {{ x = [-2.0, 0.5] }}\n"
    ));
    for t in [1e3, 1e5, 1e7] {
        let by = DVec3::new(t, -0.5 * t, 0.7 * t);
        let mut c = case(
            format!("everything translated by {t:e}"),
            "7. far from the origin",
            "matrices composed in f64 on the CPU; the GPU gets camera-relative eye-space f32 (model-view, lights, flaps)",
            translated(&origin, by),
        );
        c.twin = Some(origin.clone());
        out.push(c);
    }
}

fn extreme_scale(out: &mut Vec<Case>) {
    // Uniform: the whole scene scaled, so the image is the same; non-uniform: the object only.
    for s in [1e-4, 1e4] {
        let text = format!(
            "{IMAGE}[camera]\neye = [0.0, {e1}, {e4}]\ntarget = [0.0, 0.0, 0.0]\nnear = {near}\nfar = {far}\n\
             [[objects]]\nshape = {{ kind = \"sphere\", segments = 48 }}\nscale = {s}\nmaterial = {{ ks = [0.8, 0.8, 0.8], shininess = 40 }}\n\
             [[lights]]\nkind = \"point\"\nposition = [{l2}, {l3}, {l4}]\n",
            e1 = s,
            e4 = 4.0 * s,
            near = 0.1 * s,
            far = 100.0 * s,
            l2 = 2.0 * s,
            l3 = 3.0 * s,
            l4 = 4.0 * s,
        );
        out.push(case(
            format!("uniform scale {s:e}"),
            "8. extreme scale",
            "none needed: normals through the cofactor matrix, renormalised",
            parse(&text),
        ));
    }
    let text = format!(
        "{IMAGE}[camera]\neye = [0.5, 1.5, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [[objects]]\nshape = {{ kind = \"sphere\", segments = 48 }}\nscale = [1000.0, 1.0, 0.001]\nrotate_deg = [0.0, 30.0, 0.0]\nmaterial = {{ ks = [0.8, 0.8, 0.8], shininess = 40 }}\n\
         [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n"
    );
    out.push(case(
        "scale (1000, 1, 0.001)".into(),
        "8. extreme scale",
        "normals through the cofactor matrix (no division by the determinant), scaled to a largest entry of 1",
        parse(&text),
    ));
    // Near-singular: the front half of a sphere flattened by 1e-9 towards the camera (the
    // whole sphere would put two surfaces 2e-9 apart, which no depth buffer separates).
    let mut scene = parse(&format!(
        "{IMAGE}[camera]\neye = [0.3, 0.8, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [[objects]]\nshape = {{ kind = \"sphere\", segments = 48 }}\nscale = [1.0, 1.0, 1e-9]\nmaterial = {{ ks = [0.8, 0.8, 0.8], shininess = 40 }}\n\
         [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n"
    ));
    let part = &mut scene.objects[0].parts[0];
    let mesh = &mut part.mesh;
    let front: Vec<u32> = mesh
        .indices
        .chunks_exact(3)
        .filter(|t| t.iter().all(|&i| mesh.positions[i as usize][2] >= 0.0))
        .flatten()
        .copied()
        .collect();
    mesh.indices = front;
    part.shape = None;
    out.push(case(
        "near-singular scale (1, 1, 1e-9), front half".into(),
        "8. extreme scale",
        "normals through the cofactor matrix × sign(det), scaled to a largest entry of 1: no division by the determinant (1e-9), no underflow",
        scene,
    ));
}

fn near_and_far(out: &mut Vec<Case>) {
    // Two large quads 0.5 apart at depth ~1000: the near one must win everywhere it covers.
    let text = format!(
        "{IMAGE}[camera]\neye = [0.0, 0.0, 1000.0]\ntarget = [0.0, 0.0, 0.0]\nnear = 1e-4\nfar = 1e6\nfov_y_deg = 30\n\
         [[objects]]\nshape = {{ kind = \"plane\", size = 400.0 }}\nrotate_deg = [90.0, 0.0, 0.0]\ntranslate = [0.0, 0.0, 0.0]\n\
         material = {{ ka = [0.0, 0.0, 0.0], kd = [0.9, 0.1, 0.1], ks = [0, 0, 0] }}\n\
         [[objects]]\nshape = {{ kind = \"plane\", size = 300.0 }}\nrotate_deg = [90.0, 0.0, 0.0]\ntranslate = [40.0, 0.0, 0.5]\n\
         material = {{ ka = [0.0, 0.0, 0.0], kd = [0.1, 0.1, 0.9], ks = [0, 0, 0] }}\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n"
    );
    out.push(case(
        "near 1e-4, far 1e6, surfaces 0.5 apart at depth 1000".into(),
        "9. near and far",
        "reversed-Z: depth 1 at near, 0 at far, in a float depth buffer, compare GREATER",
        parse(&text),
    ));
}

fn intensities(out: &mut Vec<Case>) {
    for i in ["1e-6", "1e6"] {
        let text = format!(
            "{IMAGE}{CAMERA}{SPHERE}material = {{ ks = [0.8, 0.8, 0.8] }}\n\
             [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\ndiffuse = [{i}, {i}, {i}]\nspecular = [{i}, {i}, {i}]\n"
        );
        for overflow in ["clamp", "scale"] {
            out.push(case(
                format!("light intensity {i}, overflow {overflow}"),
                "10. intensities and many lights",
                "none needed: colors are capped at 1e6 on load, so sums stay finite in f32",
                parse(&text.replace(
                    "[[objects]]",
                    &format!("[shading]\noverflow = \"{overflow}\"\n[[objects]]"),
                )),
            ));
        }
    }
    for n in [64, 256] {
        let mut lights = String::new();
        for k in 0..n {
            let a = k as f64 * 2.399963; // golden angle: lights spread around the sphere
            let y = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - y * y).sqrt();
            let _ = write!(
                lights,
                "[[lights]]\nkind = \"point\"\nposition = [{:.4}, {:.4}, {:.4}]\ndiffuse = [0.05, 0.04, 0.03]\nspecular = [0.02, 0.02, 0.02]\n",
                3.0 * r * a.cos(),
                3.0 * y,
                3.0 * r * a.sin()
            );
        }
        for overflow in ["clamp", "scale"] {
            let text = format!(
                "{IMAGE}{CAMERA}[shading]\noverflow = \"{overflow}\"\n{SPHERE}material = {{ ks = [0.8, 0.8, 0.8] }}\n{lights}"
            );
            out.push(case(
                format!("{n} lights, overflow {overflow}"),
                "10. intensities and many lights",
                "none needed",
                parse(&text),
            ));
        }
    }
}

fn spots(out: &mut Vec<Case>) {
    for (cutoff, exponent) in [
        ("0", "1"),
        ("90", "1"),
        ("180", "1"),
        ("40", "0"),
        ("40", "1e4"),
    ] {
        let text = format!(
            "{IMAGE}{CAMERA}{PLANE}\
             [[lights]]\nkind = \"spot\"\nposition = [0.0, 2.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ncutoff_deg = {cutoff}\nexponent = {exponent}\nambient = [0.1, 0.1, 0.1]\n"
        );
        out.push(case(
            format!("spot cutoff {cutoff}°, exponent {exponent}"),
            "11. spots",
            if cutoff == "180" {
                "a 180° cone compares cos γ with −2, not cos 180° = −1 (which rounding can undercut)"
            } else if exponent == "1e4" {
                "cos^p γ as exp(p·log(1 − u)), u = |L + axis|²/2"
            } else {
                "none needed"
            },
            parse(&text),
        ));
    }
}

fn image_sizes(out: &mut Vec<Case>) {
    for (w, h) in [(1, 1), (1, 37), (37, 1), (333, 77), (16384, 4), (4, 16384)] {
        let text = format!(
            "[image]\nwidth = {w}\nheight = {h}\n{CAMERA}{SPHERE}material = {{ ks = [0.8, 0.8, 0.8] }}\n{PLANE}{WHITE_POINT}"
        );
        out.push(case(
            format!("image {w}×{h}"),
            "12. image sizes",
            "readback row pitch = width × 16 bytes, any width; larger than the device allows is refused before any allocation",
            parse(&text),
        ));
    }
}

/// STABILITY.md: the hand-written notes (assets/bench/stability-notes.md) and the table.
pub fn report(results: &[(Case, Vec<ModeOutcome>)], device: &str) -> String {
    let worst = results
        .iter()
        .flat_map(|(_, o)| o)
        .filter(|o| o.bounded)
        .map(|o| o.max_error)
        .fold(0.0, f64::max);
    let non_finite: usize = results
        .iter()
        .flat_map(|(_, o)| o)
        .map(|o| o.non_finite)
        .sum();
    let unbounded = match results
        .iter()
        .flat_map(|(_, o)| o)
        .filter(|o| !o.bounded)
        .count()
    {
        0 => String::new(),
        n => {
            format!(", leaving out {n} case-mode pair(s) on the model's own discontinuity (below)")
        }
    };
    let mut s = String::from("# Numerical stability on stiff and extreme cases\n\n");
    let _ = writeln!(
        s,
        "Generated by `scripts/run.sh bench --stability` on {device}: {} cases × {} modes. \
         Largest error against the f64 reference over all of them: {worst:.1e} (bound \
         {BOUND:.1e}){unbounded}; NaN or Inf values in the float targets: {non_finite}.\n",
        results.len(),
        ShadingMode::LIT.len()
    );
    s.push_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/bench/stability-notes.md"
    )));
    s.push_str("\n## Every case\n\n");
    s.push_str(&table(results));
    s
}

/// STABILITY.md's table: one row per case and mode.
pub fn table(results: &[(Case, Vec<ModeOutcome>)]) -> String {
    let mut s = String::from(
        "| group | case | mode | pixels | max error vs f64 | NaN/Inf | mitigation |\n|---|---|---|---|---|---|---|\n",
    );
    for (case, outcomes) in results {
        for o in outcomes {
            let twin = o
                .twin_difference
                .map(|d| format!(" (vs origin: {d:.1e})"))
                .unwrap_or_default();
            // A `|` inside a cell would end it.
            let cell = |text: &str| text.replace('|', "\\|");
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.1e}{twin} | {} | {} |",
                case.group,
                cell(&case.name),
                o.mode.name(),
                o.compared,
                o.max_error,
                o.non_finite,
                match case.unbounded {
                    Some((modes, why)) if modes.contains(&o.mode) =>
                        format!("{}; {}", cell(case.mitigation), cell(why)),
                    _ => cell(case.mitigation),
                }
            );
        }
    }
    s
}
