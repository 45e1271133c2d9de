//! Tests that know the answer (issue 17, item 10). Every other model test compares the GPU with
//! the f64 reference, so a mistake made the same way in both passes; here each expected value
//! is worked out by hand in the comments and written down as a literal (or a short expression
//! of literals), then checked against the f64 reference (`Lighting::illuminate`, and the ray
//! caster's `Reference::pixel`) and against the GPU (a tiny scene rendered under the
//! validation layer into the float target, so no 8-bit rounding), through both the specialised
//! pipelines and the generic one.
//!
//! Seed 001's two worked problems are in worked_problems.rs; this file covers the rest of the
//! model: emission, global and per-light ambient, Lambert, Phong (R·V)^e and Blinn (N·H)^e,
//! attenuation plain and clamped, point / directional / spot / Warn (cone, flaps) lights,
//! overflow clamp and scale, depth cueing, RGB per channel, the base-color material, flat by
//! centroid and by vertex average, Gouraud and Phong interpolation inside a triangle by the
//! seeds' scan-line method (screen-linear, and what perspective-correct changes), and the
//! inverse-transpose normal under a non-uniform scale.
//!
//! Tolerances (`common::hand`, which does the checking), and what each allows:
//! - `EXACT` (1e-12): the f64 reference on a scene whose numbers are all exact in f64 (the
//!   plane's corners ±10 and the probe point are exact; rotating by 90° leaves ~1e-16).
//! - `F32_INPUT` (1e-7): the f64 reference on an OBJ mesh, whose normals are stored as f32
//!   (0.8 is kept as 0.800000011920929, 1.2e-8 off) and renormalised; the error that reaches
//!   an intensity is about that (up to 1e-8 seen).
//! - `GPU` (1e-5): f32 arithmetic through the projection, interpolation and the model (each
//!   step ~6e-8 relative; pow as exp(e·log x) loses ~e·ε; up to 2.2e-7 seen on lavapipe).
//!   1e-5 is 1/400 of an 8-bit step; each wrong reading checked for here (Phong for Blinn,
//!   perspective for screen-linear, centroid for vertex average, M for the inverse transpose,
//!   the clamp after the cue, ...) moves a value by 5e-3 or more, so none can pass.

mod common;

use common::hand::{check, grey, probe, EXACT, F32_INPUT};

use glam::DVec3;
use vkshade::eye::EyeScene;
use vkshade::reference::Lighting;
use vkshade::scene::Scene;
use vkshade::shading::ShadingMode;

// ---------------------------------------------------------------------------------------------
// The terms, at one point.
//
// The probe scene: the eye at the origin looking down −z with up +y, so the view matrix is the
// identity and world space is eye space. A 3×3 image: the centre pixel (1, 1) looks straight
// down −z, whatever the field of view. A 20×20 plane (normal +y) turned by 90° about x faces
// +z, moved to z = −4. So the centre pixel sees
//     P = (0, 0, −4),  N = (0, 0, 1),  V = (0 − P)/|P| = (0, 0, 1).
// The lights sit at (3, 0, 0) (or shine along (−0.6, 0, −0.8)):
//     P→light = (3, 0, 4),  d = √(9 + 16) = 5,  L = (0.6, 0, 0.8),  N·L = 0.8.
// Phong: R = 2(N·L)N − L = (0, 0, 1.6) − (0.6, 0, 0.8) = (−0.6, 0, 0.8),  R·V = 0.8.
// Blinn: L + V = (0.6, 0, 1.8),  |L + V|² = 0.36 + 3.24 = 3.6,  N·H = 1.8/√3.6,
//        (N·H)² = 3.24/3.6 = 0.9.
// ---------------------------------------------------------------------------------------------

const P: DVec3 = DVec3::new(0.0, 0.0, -4.0);
const N: DVec3 = DVec3::new(0.0, 0.0, 1.0);
const V: DVec3 = DVec3::new(0.0, 0.0, 1.0);

const NO_AMBIENT: &str = "global_ambient = [0.0, 0.0, 0.0]";
const POINT: &str = "[[lights]]\nkind = \"point\"\nposition = [3.0, 0.0, 0.0]\n";
const DIRECTIONAL: &str = "[[lights]]\nkind = \"directional\"\ndirection = [-0.6, 0.0, -0.8]\n";

/// The probe scene with `shading` (which must set global_ambient), the plane's `material` (the
/// inside of its table) and `rest` (lights, depth cue).
fn probe_scene(shading: &str, material: &str, rest: &str) -> Scene {
    common::scene_from(
        &format!(
            r#"
[image]
width = 3
height = 3
[camera]
eye = [0.0, 0.0, 0.0]
target = [0.0, 0.0, -1.0]
fov_y_deg = 20.0
[shading]
{shading}
[[objects]]
shape = {{ kind = "plane", size = 20.0 }}
rotate_deg = [90.0, 0.0, 0.0]
translate = [0.0, 0.0, -4.0]
material = {{ {material} }}
{rest}
"#
        ),
        None,
    )
}

/// One term test: `want` at P from `Lighting::illuminate` with the hand-given P, N, V (exact),
/// from the reference's ray cast through the centre pixel (exact), and from the GPU's Phong
/// mode at the centre pixel (within `GPU`).
fn check_term(name: &str, scene: &Scene, want: [f64; 3]) {
    let eye = EyeScene::new(scene);
    let direct = Lighting::of(&eye).illuminate(P, N, V, &eye.draws[0].material);
    check(
        name,
        scene,
        EXACT,
        &[probe("centre", ShadingMode::Phong, (1, 1), want)],
        Some(direct.to_array()),
    );
}

#[test]
fn emission() {
    // I = ke (self-luminous, seed 002), whatever the lights do: here kd = ks = ka = 0.
    let scene = probe_scene(
        NO_AMBIENT,
        "ka = [0.0, 0.0, 0.0], kd = [0.0, 0.0, 0.0], ks = [0.0, 0.0, 0.0], ke = [0.1, 0.2, 0.3]",
        POINT,
    );
    check_term("emission", &scene, [0.1, 0.2, 0.3]);
}

#[test]
fn global_ambient() {
    // I = ka·Ia = (0.5·0.2, 0.4·0.5, 0.2·1.0) = (0.1, 0.2, 0.2); the light adds nothing (kd = ks = 0).
    let scene = probe_scene(
        "global_ambient = [0.2, 0.5, 1.0]",
        "ka = [0.5, 0.4, 0.2], kd = [0.0, 0.0, 0.0], ks = [0.0, 0.0, 0.0]",
        POINT,
    );
    check_term("global ambient", &scene, [0.1, 0.2, 0.2]);
}

#[test]
fn per_light_ambient_is_summed_and_ignores_direction() {
    // Two lights' ambient parts: ka·Ia,1 + ka·Ia,2, no attenuation, no N·L.
    //   point, Ia = 0.5:                 ka·0.5 = (0.4, 0.6, 0.8)·0.5 = (0.2, 0.3, 0.4)
    //   directional from behind the plane (L = (0, 0, −1), N·L = −1), Ia = (0.1, 0.2, 0.3):
    //                                    ka·Ia = (0.04, 0.12, 0.24)
    //   sum                              (0.24, 0.42, 0.64)
    let scene = probe_scene(
        NO_AMBIENT,
        "ka = [0.4, 0.6, 0.8], kd = [0.0, 0.0, 0.0], ks = [0.0, 0.0, 0.0]",
        &format!(
            "{POINT}ambient = [0.5, 0.5, 0.5]\n\
             [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, 1.0]\nambient = [0.1, 0.2, 0.3]\n"
        ),
    );
    check_term("per-light ambient", &scene, [0.24, 0.42, 0.64]);
}

#[test]
fn lambert_diffuse() {
    // I = kd·Id·(N·L) = 0.5·1·0.8 = 0.4.
    let scene = probe_scene(
        NO_AMBIENT,
        "ka = [0.0, 0.0, 0.0], kd = [0.5, 0.5, 0.5], ks = [0.0, 0.0, 0.0]",
        POINT,
    );
    check_term("Lambert", &scene, grey(0.4));
}

#[test]
fn phong_specular() {
    // I = ks·Is·(R·V)^e = 0.5·0.8³ = 0.5·0.512 = 0.256.
    let scene = probe_scene(
        &format!("{NO_AMBIENT}\nspecular = \"phong\""),
        "ka = [0.0, 0.0, 0.0], kd = [0.0, 0.0, 0.0], ks = [0.5, 0.5, 0.5], shininess = 3.0",
        POINT,
    );
    check_term("Phong (R·V)^3", &scene, grey(0.256));
}

#[test]
fn blinn_specular() {
    // I = ks·Is·(N·H)^e = 0.5·((N·H)²)² = 0.5·0.9² = 0.5·0.81 = 0.405
    // (Phong's (R·V)^4 here would be 0.5·0.4096 = 0.2048).
    let scene = probe_scene(
        &format!("{NO_AMBIENT}\nspecular = \"blinn\""),
        "ka = [0.0, 0.0, 0.0], kd = [0.0, 0.0, 0.0], ks = [0.5, 0.5, 0.5], shininess = 4.0",
        POINT,
    );
    check_term("Blinn (N·H)^4", &scene, grey(0.405));
}

#[test]
fn directional_light() {
    // direction (−0.6, 0, −0.8): L = −direction = (0.6, 0, 0.8), the same L as the point light,
    // so I = kd·0.8 + ks·0.8³ = 0.5·0.8 + 0.5·0.512 = 0.4 + 0.256 = 0.656.
    let material =
        "ka = [0.0, 0.0, 0.0], kd = [0.5, 0.5, 0.5], ks = [0.5, 0.5, 0.5], shininess = 3.0";
    let scene = probe_scene(NO_AMBIENT, material, DIRECTIONAL);
    check_term("directional", &scene, grey(0.656));
    // A directional light has no distance: its attenuation is not applied (f_att = 1).
    let scene = probe_scene(
        NO_AMBIENT,
        material,
        &format!("{DIRECTIONAL}attenuation = [1.0, 0.2, 0.04]\n"),
    );
    check_term("directional, attenuation ignored", &scene, grey(0.656));
}

#[test]
fn attenuation_plain() {
    // f_att = 1/(a + b·d + c·d²) = 1/(1 + 0.2·5 + 0.04·25) = 1/(1 + 1 + 1) = 1/3.
    // I = f_att·(kd·N·L + ks·(R·V)³) = (0.6·0.8 + 0.3·0.512)/3 = (0.48 + 0.1536)/3 = 0.2112.
    let scene = probe_scene(
        NO_AMBIENT,
        "ka = [0.0, 0.0, 0.0], kd = [0.6, 0.6, 0.6], ks = [0.3, 0.3, 0.3], shininess = 3.0",
        &format!("{POINT}attenuation = [1.0, 0.2, 0.04]\n"),
    );
    check_term("attenuation 1/3", &scene, grey(0.2112));
}

#[test]
fn per_light_ambient_is_attenuated() {
    // Today's reading (seed 001: "each component of the lighting model is scaled"): the light's
    // ambient part is inside f_att. ka·Ia·f_att = 0.5·0.3·(1/3) = 0.05. (Issue 17 item 5 makes
    // this an option; under the other reading it would be 0.15.)
    let scene = probe_scene(
        NO_AMBIENT,
        "ka = [0.5, 0.5, 0.5], kd = [0.0, 0.0, 0.0], ks = [0.0, 0.0, 0.0]",
        &format!("{POINT}ambient = [0.3, 0.3, 0.3]\nattenuation = [1.0, 0.2, 0.04]\n"),
    );
    check_term("per-light ambient, attenuated", &scene, grey(0.05));
}

#[test]
fn attenuation_clamped() {
    let material = "ka = [0.0, 0.0, 0.0], kd = [0.1, 0.1, 0.1], ks = [0.0, 0.0, 0.0]";
    let near = "attenuation = [0.1, 0.02, 0.0]\n";
    // a + b·d = 0.1 + 0.02·5 = 0.2 < 1: plain f_att = 5, I = 5·0.1·0.8 = 0.4;
    let scene = probe_scene(
        &format!("{NO_AMBIENT}\nattenuation = \"plain\""),
        material,
        &format!("{POINT}{near}"),
    );
    check_term("attenuation plain, 1/0.2", &scene, grey(0.4));
    // clamped f_att = min(5, 1) = 1, I = 0.1·0.8 = 0.08;
    let scene = probe_scene(
        &format!("{NO_AMBIENT}\nattenuation = \"clamped\""),
        material,
        &format!("{POINT}{near}"),
    );
    check_term("attenuation clamped, min(5, 1)", &scene, grey(0.08));
    // and where the denominator is 3 > 1 the clamp does nothing: 0.1·0.8/3 = 0.08/3.
    let scene = probe_scene(
        &format!("{NO_AMBIENT}\nattenuation = \"clamped\""),
        material,
        &format!("{POINT}attenuation = [1.0, 0.2, 0.04]\n"),
    );
    check_term("attenuation clamped, 1/3", &scene, grey(0.08 / 3.0));
}

/// A spot or Warn light at (3, 0, 0) aimed straight down −z: −L = (−0.6, 0, −0.8), so
/// cos γ = (−L)·(0, 0, −1) = 0.8 (γ = 36.87°).
fn aimed(kind: &str, fields: &str) -> String {
    format!(
        "[[lights]]\nkind = \"{kind}\"\nposition = [3.0, 0.0, 0.0]\ndirection = [0.0, 0.0, -1.0]\n\
         ambient = [0.2, 0.2, 0.2]\n{fields}\n"
    )
}

/// Diffuse 0.5 and the light's ambient through ka = 0.5: unspotted, 0.5·0.8 + 0.5·0.2 = 0.5.
const SPOT_MATERIAL: &str = "ka = [0.5, 0.5, 0.5], kd = [0.5, 0.5, 0.5], ks = [0.0, 0.0, 0.0]";

#[test]
fn spot_light_cutoff_and_falloff() {
    // cutoff 40°: cos 40° = 0.766 ≤ 0.8, inside; spot = cos^e γ = 0.8² = 0.64,
    //   I = 0.64·(kd·N·L + ka·Ia) = 0.64·(0.4 + 0.1) = 0.32.
    let scene = probe_scene(
        NO_AMBIENT,
        SPOT_MATERIAL,
        &aimed("spot", "cutoff_deg = 40.0\nexponent = 2.0"),
    );
    check_term("spot inside, 0.8^2", &scene, grey(0.32));
    // exponent 5: 0.8⁵ = 0.32768, I = 0.32768·0.5 = 0.16384.
    let scene = probe_scene(
        NO_AMBIENT,
        SPOT_MATERIAL,
        &aimed("spot", "cutoff_deg = 40.0\nexponent = 5.0"),
    );
    check_term("spot inside, 0.8^5", &scene, grey(0.16384));
    // cutoff 30°: cos 30° = 0.866 > 0.8, outside: nothing, the light's ambient part included.
    let scene = probe_scene(
        NO_AMBIENT,
        SPOT_MATERIAL,
        &aimed("spot", "cutoff_deg = 30.0\nexponent = 2.0"),
    );
    check_term("spot outside", &scene, grey(0.0));
}

#[test]
fn warn_light_cone_and_flaps() {
    // Warn's I_L'·cos^p γ with p = 4: 0.8⁴ = 0.4096, I = 0.4096·0.5 = 0.2048.
    let warn = |fields: &str| probe_scene(NO_AMBIENT, SPOT_MATERIAL, &aimed("warn", fields));
    // No cone (Warn's cone is optional: cutoff_deg 180): the falloff alone.
    check_term("Warn, no cone", &warn("exponent = 4.0"), grey(0.2048));
    // Cone 40° (cos 40° = 0.766 ≤ 0.8): inside, the same; cone 30° (0.866 > 0.8): dark.
    check_term(
        "Warn, inside the cone",
        &warn("exponent = 4.0\ncutoff_deg = 40.0"),
        grey(0.2048),
    );
    check_term(
        "Warn, outside the cone",
        &warn("exponent = 4.0\ncutoff_deg = 30.0"),
        grey(0.0),
    );
    // Flaps: world-space ranges; P = (0, 0, −4) in world space too (identity view).
    //   x ∈ [−1, 1], y ∈ [−1, 1], z ∈ [−5, −3] hold P: lit, 0.2048;
    check_term(
        "Warn, flaps around P",
        &warn("exponent = 4.0\nflaps = { x = [-1.0, 1.0], y = [-1.0, 1.0], z = [-5.0, -3.0] }"),
        grey(0.2048),
    );
    //   x ∈ [1, 2] (P.x = 0 < 1), or z ∈ [−3.5, 0] (P.z = −4 < −3.5), each alone: dark.
    check_term(
        "Warn, x flap past P",
        &warn("exponent = 4.0\nflaps = { x = [1.0, 2.0] }"),
        grey(0.0),
    );
    check_term(
        "Warn, z flap past P",
        &warn("exponent = 4.0\nflaps = { z = [-3.5, 0.0] }"),
        grey(0.0),
    );
}

/// Two lights whose sum exceeds 1 in red: kd = 1, no specular.
///   directional along −z (L = N, N·L = 1), Id = (1.0, 0.5, 0.2):  (1.0, 0.5, 0.2)
///   point at (3, 0, 0) (N·L = 0.8), Id = (0.625, 0.3125, 0.125):   (0.5, 0.25, 0.1)
///   sum                                                             (1.5, 0.75, 0.3)
fn overflow_scene(overflow: &str) -> Scene {
    probe_scene(
        &format!("{NO_AMBIENT}\noverflow = \"{overflow}\""),
        "ka = [0.0, 0.0, 0.0], kd = [1.0, 1.0, 1.0], ks = [0.0, 0.0, 0.0]",
        "[[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ndiffuse = [1.0, 0.5, 0.2]\n\
         [[lights]]\nkind = \"point\"\nposition = [3.0, 0.0, 0.0]\ndiffuse = [0.625, 0.3125, 0.125]\n",
    )
}

#[test]
fn overflow_clamp_and_scale() {
    // Clamp each channel: (min(1.5, 1), 0.75, 0.3) = (1, 0.75, 0.3): the hue shifts.
    check_term("overflow clamp", &overflow_scene("clamp"), [1.0, 0.75, 0.3]);
    // Scale by the largest: (1.5, 0.75, 0.3)/1.5 = (1, 0.5, 0.2): the hue is kept.
    check_term("overflow scale", &overflow_scene("scale"), [1.0, 0.5, 0.2]);
}

#[test]
fn depth_cueing() {
    // I' = s0·I + (1 − s0)·Idc, s0 linear in depth between front and back, clamped outside.
    // The plane is at depth −P.z = 4.
    let cue = |front: f64, front_scale: f64| {
        format!(
            "{POINT}[depth_cue]\ncolor = [0.4, 0.45, 0.6]\nfront = {front:?}\nback = 10.0\n\
             front_scale = {front_scale:?}\nback_scale = 0.2\n"
        )
    };
    let material = |ke: &str| {
        format!("ka = [0.0, 0.0, 0.0], kd = [0.0, 0.0, 0.0], ks = [0.0, 0.0, 0.0], ke = {ke}")
    };
    // front 2, back 10: t = (4 − 2)/(10 − 2) = 0.25, s0 = 1 + 0.25·(0.2 − 1) = 0.8;
    //   I = ke = (0.5, 0.25, 1.0): I' = 0.8·I + 0.2·(0.4, 0.45, 0.6)
    //                                 = (0.4 + 0.08, 0.2 + 0.09, 0.8 + 0.12) = (0.48, 0.29, 0.92).
    let scene = probe_scene(NO_AMBIENT, &material("[0.5, 0.25, 1.0]"), &cue(2.0, 1.0));
    check_term("depth cue between the planes", &scene, [0.48, 0.29, 0.92]);
    // Cueing follows the overflow clamp: ke = (1.5, 0.25, 1.0) clamps to (1, 0.25, 1) first,
    //   I' = (0.8 + 0.08, 0.29, 0.92) = (0.88, 0.29, 0.92).
    let scene = probe_scene(NO_AMBIENT, &material("[1.5, 0.25, 1.0]"), &cue(2.0, 1.0));
    check_term("depth cue after the clamp", &scene, [0.88, 0.29, 0.92]);
    // front 6 > 4: nearer than the front plane, s0 = front_scale = 0.9;
    //   I' = 0.9·(0.5, 0.25, 1.0) + 0.1·(0.4, 0.45, 0.6) = (0.49, 0.27, 0.96).
    let scene = probe_scene(NO_AMBIENT, &material("[0.5, 0.25, 1.0]"), &cue(6.0, 0.9));
    check_term(
        "depth cue before the front plane",
        &scene,
        [0.49, 0.27, 0.96],
    );
}

#[test]
fn rgb_per_channel() {
    // Each channel on its own: diffuse kd·Id·0.8, specular ks·Is·0.8³ (Phong, e = 3).
    //   kd·Id = (0.9·0.5, 0.5·1.0, 0.2·0.5) = (0.45, 0.5, 0.1)  → ·0.8   = (0.36, 0.4, 0.08)
    //   ks·Is = (0.5·1.0, 0.25·0.8, 0.0·1.0) = (0.5, 0.2, 0.0)  → ·0.512 = (0.256, 0.1024, 0)
    //   sum                                                              (0.616, 0.5024, 0.08)
    let scene = probe_scene(
        NO_AMBIENT,
        "ka = [0.0, 0.0, 0.0], kd = [0.9, 0.5, 0.2], ks = [0.5, 0.25, 0.0], shininess = 3.0",
        &format!("{POINT}diffuse = [0.5, 1.0, 0.5]\nspecular = [1.0, 0.8, 1.0]\n"),
    );
    check_term("RGB", &scene, [0.616, 0.5024, 0.08]);
}

#[test]
fn base_color_material() {
    // Seed 000's material: Od = (1.0, 0.8, 0.0), factors 0.2, 0.8, 0.3:
    //   ka = 0.2·Od = (0.2, 0.16, 0),  kd = 0.8·Od = (0.8, 0.64, 0),  ks = 0.3 (white Os).
    // Global ambient 0.5, the point light (e = 3):
    //   ka·0.5 = (0.1, 0.08, 0);  kd·0.8 = (0.64, 0.512, 0);  ks·0.512 = 0.1536
    //   I = (0.8936, 0.7456, 0.1536).
    let scene = probe_scene(
        "global_ambient = [0.5, 0.5, 0.5]",
        "color = [1.0, 0.8, 0.0], ambient = 0.2, diffuse = 0.8, specular = 0.3, shininess = 3.0",
        POINT,
    );
    check_term("base color", &scene, [0.8936, 0.7456, 0.1536]);
    // With a specular color Os = (0.2, 0.5, 1.0): ks = 0.3·Os = (0.06, 0.15, 0.3),
    //   ks·0.512 = (0.03072, 0.0768, 0.1536),  I = (0.77072, 0.6688, 0.1536).
    let scene = probe_scene(
        "global_ambient = [0.5, 0.5, 0.5]",
        "color = [1.0, 0.8, 0.0], ambient = 0.2, diffuse = 0.8, specular = 0.3, \
         specular_color = [0.2, 0.5, 1.0], shininess = 3.0",
        POINT,
    );
    check_term(
        "base color, specular color",
        &scene,
        [0.77072, 0.6688, 0.1536],
    );
}

// ---------------------------------------------------------------------------------------------
// Inside a triangle: flat, Gouraud and Phong shading on meshes with given vertex normals.
//
// The camera: eye at the origin looking down −z (identity view), fov_y 90° (tan 45° = 1), a
// 16×16 image. An eye-space point (x, y, −z) projects to ndc (x/z, −y/z) (Vulkan's y points
// down) and to the pixel coordinates
//     xs = 8 + 8x/z,  ys = 8 − 8y/z        (pixel (i, j) has its centre at (i + 0.5, j + 0.5)),
// so a vertex wanted at (xs, ys) with depth z sits at x = (xs − 8)·z/8, y = (8 − ys)·z/8.
// ---------------------------------------------------------------------------------------------

/// Writes `obj` into a fresh folder and parses the scene with `objects` (which names the mesh
/// as "mesh.obj"), the 16×16 camera above and `shading` (which must set global_ambient).
fn mesh_scene(obj: &str, shading: &str, objects: &str, lights: &str) -> (tempfile::TempDir, Scene) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("mesh.obj"), obj).expect("write mesh.obj");
    let text = format!(
        r#"
[image]
width = 16
height = 16
[camera]
eye = [0.0, 0.0, 0.0]
target = [0.0, 0.0, -1.0]
fov_y_deg = 90.0
near = 0.1
far = 100.0
[shading]
{shading}
[[objects]]
mesh = "mesh.obj"
{objects}
{lights}
"#
    );
    let scene = common::scene_from(&text, Some(dir.path()));
    (dir, scene)
}

/// Diffuse only, kd = 1, lit by a directional light along −z: L = (0, 0, 1) everywhere, so a
/// point lit with unit normal n has intensity n·L = n_z, wherever the point is.
const DIFFUSE_ONLY: &str =
    "material = { ka = [0.0, 0.0, 0.0], kd = [1.0, 1.0, 1.0], ks = [0.0, 0.0, 0.0] }";
const HEAD_ON: &str = "[[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n";

// The tilted quad, two triangles A C B and C D B (counter-clockwise as seen), with
//     vertex  pixel (xs, ys)  depth z  eye-space position        unit normal         I = n·L
//     A       (1.5, 1.5)      2        (−1.625, 1.625, −2)       (0, 0, 1)           1.0
//     B       (13.5, 1.5)     4        (2.75, 3.25, −4)          (0.8, 0, 0.6)       0.6
//     C       (1.5, 13.5)     8        (−6.5, −5.5, −8)          (0, −0.96, 0.28)    0.28
//     D       (13.5, 13.5)    4        (2.75, −2.75, −4)         (0, 0.6, 0.8)       0.8
// (e.g. B: x = (13.5 − 8)·4/8 = 2.75, y = (8 − 1.5)·4/8 = 3.25). On screen A C B is the
// right triangle with legs 12 along x (A→B) and y (A→C); its hypotenuse BC, x + y = 15, is
// the edge it shares with C D B. No normal is near grazing (n·L ≥ 0.28).
const TILTED_QUAD: &str = "\
v -1.625 1.625 -2
v 2.75 3.25 -4
v -6.5 -5.5 -8
v 2.75 -2.75 -4
vn 0 0 1
vn 0.8 0 0.6
vn 0 -0.96 0.28
vn 0 0.6 0.8
f 1//1 3//3 2//2
f 3//3 4//4 2//2
";

// The seeds' scan-line method (seed 002: "linear interpolation of vertex intensities along each
// edge and then between edges along each scan line"), in screen space, on A C B. A scan line
// at height ys meets the left edge AC at xs = 1.5 and the right edge BC at xs = 15 − ys, both
// at the fraction t = (ys − 1.5)/12 from the top; then the span is crossed at
// s = (xs − 1.5)/(xR − 1.5).
//
// Edge point: pixel (10, 4), centre (10.5, 4.5), on BC (10.5 + 4.5 = 15), t = 3/12 = 1/4 from B:
//     Gouraud  I = I_B + t·(I_C − I_B) = 0.6 + 0.25·(0.28 − 0.6) = 0.6 − 0.08 = 0.52
//     Phong    n = n_B + t·(n_C − n_B) = 0.75·(0.8, 0, 0.6) + 0.25·(0, −0.96, 0.28)
//                = (0.6, −0.24, 0.52),  |n|² = 0.36 + 0.0576 + 0.2704 = 0.688,
//              I = n_z/|n| = 0.52/√0.688 = 0.62692
// Interior point: pixel (4, 4), centre (4.5, 4.5): t = 3/12 = 1/4, xR = 15 − 4.5 = 10.5 (the
// edge point above), s = (4.5 − 1.5)/(10.5 − 1.5) = 1/3:
//     Gouraud  I_L = I_A + t·(I_C − I_A) = 1 + 0.25·(0.28 − 1) = 0.82,  I_R = 0.52,
//              I = I_L + s·(I_R − I_L) = 0.82 − 0.3/3 = 0.72
//     Phong    n_L = 0.75·(0, 0, 1) + 0.25·(0, −0.96, 0.28) = (0, −0.24, 0.82),
//              n_R = (0.6, −0.24, 0.52),  n = n_L + (n_R − n_L)/3 = (0.2, −0.24, 0.72),
//              |n|² = 0.04 + 0.0576 + 0.5184 = 0.616,  I = 0.72/√0.616 = 0.91737
//     (Seed 003: n_C(α) = (1 − α)·n_A + α·n_B along the edges, n = (1 − β)·n_C + β·n_D along
//     the span, component by component; normalised only at the end, for the lighting.)
// Interior point off the symmetry line: pixel (2, 10), centre (2.5, 10.5): t = 9/12 = 3/4,
// xR = 4.5, s = (2.5 − 1.5)/(4.5 − 1.5) = 1/3:
//     Gouraud  I_L = 1 + 0.75·(0.28 − 1) = 0.46,  I_R = 0.6 + 0.75·(0.28 − 0.6) = 0.36,
//              I = 0.46 − 0.1/3 = 1.28/3 = 0.42667
//     Phong    n_L = 0.25·(0, 0, 1) + 0.75·(0, −0.96, 0.28) = (0, −0.72, 0.46),
//              n_R = 0.25·(0.8, 0, 0.6) + 0.75·(0, −0.96, 0.28) = (0.2, −0.72, 0.36),
//              n = n_L + (n_R − n_L)/3 = (0.2/3, −0.72, 0.46 − 0.1/3) = (0.8, −8.64, 5.12)/12
//              (the weights (A, B, C) = (1/6, 1/12, 3/4) = (2, 1, 9)/12, as they must be),
//              |12n|² = 0.64 + 74.6496 + 26.2144 = 101.504,  I = 5.12/√101.504 = 0.50819
//
// Perspective-correct interpolation is linear on the triangle in eye space, not on screen: the
// weights become βᵢ/zᵢ renormalised, zᵢ the vertex depths (2, 4, 8 for A, B, C):
//     (4, 4):   β = (1/2, 1/4, 1/4) → (1/4, 1/16, 1/32) ∝ (8, 2, 1)/11
//               Gouraud (8·1 + 2·0.6 + 0.28)/11 = 9.48/11 = 0.86182
//               Phong   11n = (1.6, −0.96, 9.48), |11n|² = 2.56 + 0.9216 + 89.8704 = 93.352,
//                       I = 9.48/√93.352 = 0.98118
//     (10, 4):  β = (0, 3/4, 1/4) → (0, 3/16, 1/32) ∝ (0, 6, 1)/7
//               Gouraud (6·0.6 + 0.28)/7 = 3.88/7 = 0.55429
//               Phong   7n = (4.8, −0.96, 3.88), |7n|² = 23.04 + 0.9216 + 15.0544 = 39.016,
//                       I = 3.88/√39.016 = 0.62117
//     (2, 10):  β = (1/6, 1/12, 3/4) → (1/12, 1/48, 3/32) = (8, 2, 9)/96 ∝ (8, 2, 9)/19
//               Gouraud (8 + 1.2 + 9·0.28)/19 = 11.72/19 = 0.61684
//               Phong   19n = (1.6, −8.64, 11.72), |19n|² = 2.56 + 74.6496 + 137.3584 = 214.568,
//                       I = 11.72/√214.568 = 0.80010
// The near vertex A (z = 2) gains weight over the far one C (z = 8).

#[test]
fn gouraud_and_phong_inside_a_triangle_screen_linear() {
    let (_dir, scene) = mesh_scene(
        TILTED_QUAD,
        &format!("{NO_AMBIENT}\ninterpolation = \"screen-linear\""),
        DIFFUSE_ONLY,
        HEAD_ON,
    );
    use ShadingMode::{Gouraud, Phong};
    check(
        "screen-linear",
        &scene,
        F32_INPUT,
        &[
            probe("edge point", Gouraud, (10, 4), grey(0.52)),
            probe("interior point", Gouraud, (4, 4), grey(0.72)),
            probe("interior point", Gouraud, (2, 10), grey(1.28 / 3.0)),
            probe("edge point", Phong, (10, 4), grey(0.52 / 0.688f64.sqrt())),
            probe(
                "interior point",
                Phong,
                (4, 4),
                grey(0.72 / 0.616f64.sqrt()),
            ),
            probe(
                "interior point",
                Phong,
                (2, 10),
                grey(5.12 / 101.504f64.sqrt()),
            ),
        ],
        None,
    );
}

#[test]
fn gouraud_and_phong_inside_a_triangle_perspective_correct() {
    let (_dir, scene) = mesh_scene(
        TILTED_QUAD,
        &format!("{NO_AMBIENT}\ninterpolation = \"perspective\""),
        DIFFUSE_ONLY,
        HEAD_ON,
    );
    use ShadingMode::{Gouraud, Phong};
    check(
        "perspective-correct",
        &scene,
        F32_INPUT,
        &[
            probe("edge point", Gouraud, (10, 4), grey(3.88 / 7.0)),
            probe("interior point", Gouraud, (4, 4), grey(9.48 / 11.0)),
            probe("interior point", Gouraud, (2, 10), grey(11.72 / 19.0)),
            probe("edge point", Phong, (10, 4), grey(3.88 / 39.016f64.sqrt())),
            probe(
                "interior point",
                Phong,
                (4, 4),
                grey(9.48 / 93.352f64.sqrt()),
            ),
            probe(
                "interior point",
                Phong,
                (2, 10),
                grey(11.72 / 214.568f64.sqrt()),
            ),
        ],
        None,
    );
}

#[test]
fn flat_vertex_average_and_centroid_on_the_tilted_quad() {
    // Vertex average: A C B → (I_A + I_C + I_B)/3 = (1 + 0.28 + 0.6)/3 = 1.88/3 = 0.62667;
    //                 C D B → (0.28 + 0.8 + 0.6)/3 = 1.68/3 = 0.56.
    // Centroid, with the face normal from the positions (a directional light, so where the
    // centroid lies does not matter here; see flat_centroid_with_a_point_light):
    //   A C B: C − A = (−4.875, −7.125, −6), B − A = (4.375, 1.625, −2),
    //          (C − A) × (B − A) = (−7.125·−2 − (−6)·1.625, −6·4.375 − (−4.875)·(−2),
    //                               −4.875·1.625 − (−7.125)·4.375)
    //                            = (14.25 + 9.75, −26.25 − 9.75, −7.921875 + 31.171875)
    //                            = (24, −36, 23.25) = (96, −144, 93)/4,
    //          |(96, −144, 93)|² = 9216 + 20736 + 8649 = 38601,  I = 93/√38601 = 0.47335.
    //   C D B: D − C = (9.25, 2.75, 4), B − C = (9.25, 8.75, 4),
    //          (D − C) × (B − C) = (2.75·4 − 4·8.75, 4·9.25 − 9.25·4, 9.25·8.75 − 2.75·9.25)
    //                            = (11 − 35, 0, 9.25·6) = (−24, 0, 55.5) = 1.5·(−16, 0, 37),
    //          |(−16, 0, 37)|² = 256 + 1369 = 1625,  I = 37/√1625 = 0.91786.
    for (method, a, b) in [
        ("vertex-average", 1.88 / 3.0, 1.68 / 3.0),
        ("centroid", 93.0 / 38601f64.sqrt(), 37.0 / 1625f64.sqrt()),
    ] {
        let (_dir, scene) = mesh_scene(
            TILTED_QUAD,
            &format!("{NO_AMBIENT}\nflat_method = \"{method}\""),
            DIFFUSE_ONLY,
            HEAD_ON,
        );
        check(
            method,
            &scene,
            F32_INPUT,
            &[
                probe("A C B", ShadingMode::Flat, (4, 4), grey(a)),
                probe("A C B", ShadingMode::Flat, (2, 10), grey(a)),
                probe("C D B", ShadingMode::Flat, (12, 12), grey(b)),
            ],
            None,
        );
    }
}

#[test]
fn flat_centroid_with_a_point_light() {
    // A triangle facing the eye at depth 4: (−1, −1, −4), (2, −1, −4), (−1, 2, −4), on screen
    // (6, 10), (12, 10), (6, 4); centroid (0, 0, −4) = P, face normal (3, 0, 0) × (0, 3, 0) ∝
    // (0, 0, 1) = N, V = (0, 0, 1): the probe's geometry, so with the point light at (3, 0, 0)
    // I = kd·0.8 + ks·0.8³ = 0.4 + 0.256 = 0.656 on every pixel of the triangle. Its vertex
    // normals lean away (n_z = 0.8), and are not used; a vertex average would differ (each
    // vertex has its own L and normal).
    let obj = "\
v -1 -1 -4
v 2 -1 -4
v -1 2 -4
vn 0.6 0 0.8
vn 0 0.6 0.8
vn -0.6 0 0.8
f 1//1 2//2 3//3
";
    let (_dir, scene) = mesh_scene(
        obj,
        &format!("{NO_AMBIENT}\nflat_method = \"centroid\""),
        "material = { ka = [0.0, 0.0, 0.0], kd = [0.5, 0.5, 0.5], ks = [0.5, 0.5, 0.5], shininess = 3.0 }",
        POINT,
    );
    // Pixel (7, 8), centre (7.5, 8.5): x ≥ 6, y ≤ 10 and x − y = −1 ≤ 2, inside. The model
    // itself at the centroid: Lighting::illuminate(P, N, V).
    let eye = EyeScene::new(&scene);
    let direct = Lighting::of(&eye).illuminate(P, N, V, &eye.draws[0].material);
    check(
        "flat centroid",
        &scene,
        EXACT,
        &[probe("centroid", ShadingMode::Flat, (7, 8), grey(0.656))],
        Some(direct.to_array()),
    );
}

#[test]
fn normals_under_a_non_uniform_scale() {
    // Object space: the triangle (−2, −3, −2), (2, −3, −6), (0, 3, −4) in the plane x + z = −4,
    // normal (1, 0, 1)/√2 (its face normal (4, 0, −4) × (2, 6, −2) = (24, 0, 24) agrees), given
    // as the vertex normals too. The object is scaled by M = diag(2, 1, 1):
    //   eye-space corners (−4, −3, −2), (4, −3, −6), (0, 3, −4), in the plane x/2 + z = −4,
    //   whose normal is (1/2, 0, 1) ∝ (1, 0, 2).
    // The inverse transpose: (M⁻¹)ᵀ = diag(1/2, 1, 1), (M⁻¹)ᵀ·(1, 0, 1) = (1/2, 0, 1) ∝ (1, 0, 2):
    //   n = (1, 0, 2)/√5 = (0.44721, 0, 0.89443).
    // Transformed by M itself it would be (2, 0, 1)/√5 (n_z = 0.44721), not transformed at all
    // (1, 0, 1)/√2 (n_z = 0.70711).
    // A 9×9 image: the centre pixel (4, 4) looks straight down −z and meets the plane at
    // (0, 0, −4), inside the triangle. Lit head-on (L = (0, 0, 1)), kd = 1: I = n_z = 2/√5.
    let obj = "\
v -2 -3 -2
v 2 -3 -6
v 0 3 -4
vn 1 0 1
vn 1 0 1
vn 1 0 1
f 1//1 2//2 3//3
";
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("mesh.obj"), obj).expect("write mesh.obj");
    let text = format!(
        r#"
[image]
width = 9
height = 9
[camera]
eye = [0.0, 0.0, 0.0]
target = [0.0, 0.0, -1.0]
fov_y_deg = 90.0
[shading]
{NO_AMBIENT}
[[objects]]
mesh = "mesh.obj"
scale = [2.0, 1.0, 1.0]
{DIFFUSE_ONLY}
{HEAD_ON}
"#
    );
    let scene = common::scene_from(&text, Some(dir.path()));
    let eye = EyeScene::new(&scene);
    let n = (eye.draws[0].normal_matrix * DVec3::new(1.0, 0.0, 1.0)).normalize();
    let want = DVec3::new(1.0, 0.0, 2.0) / 5f64.sqrt();
    assert!(
        (n - want).length() < EXACT,
        "normal matrix: (1, 0, 1) → {n}, hand-worked {want}"
    );
    let i = 2.0 / 5f64.sqrt();
    let mut probes = vec![
        probe("vertex normals", ShadingMode::Phong, (4, 4), grey(i)),
        probe("vertex normals", ShadingMode::Gouraud, (4, 4), grey(i)),
        probe("face normal", ShadingMode::Flat, (4, 4), grey(i)),
    ];
    check("scale x by 2", &scene, F32_INPUT, &probes, None);
    // The face normal's path does not use the file's normals: the same with them generated.
    let generated = text.replace(
        "scale = [2.0, 1.0, 1.0]",
        "scale = [2.0, 1.0, 1.0]\nnormals = { source = \"generate\" }",
    );
    let scene = common::scene_from(&generated, Some(dir.path()));
    probes.truncate(1);
    check(
        "scale x by 2, generated normals",
        &scene,
        F32_INPUT,
        &probes,
        None,
    );
}
