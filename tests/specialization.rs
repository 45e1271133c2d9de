//! Pipelines specialised for their scene's Features render the same image as the generic
//! pipeline (every feature on, a loop over the runtime light count), within 1/255, over a
//! matrix of feature combinations, validation-clean.

mod common;

use vkshade::eye::EyeScene;
use vkshade::features::Features;
use vkshade::gpu::{Program, RenderOptions, Renderer};
use vkshade::shading::ShadingMode;

const LIGHT_SETS: [(&str, &str); 6] = [
    ("directional", "[[lights]]\nkind = \"directional\"\ndirection = [-0.4, -0.6, -1.0]\n"),
    ("point", "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n"),
    ("point-attenuated", "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\nattenuation = [1.0, 0.1, 0.05]\n"),
    ("spot", "[[lights]]\nkind = \"spot\"\nposition = [0.0, 0.0, 3.0]\ndirection = [0.0, 0.0, -1.0]\ncutoff_deg = 20.0\nexponent = 3.0\n"),
    ("spot-no-falloff", "[[lights]]\nkind = \"spot\"\nposition = [0.0, 0.5, 3.0]\ndirection = [0.0, -0.1, -1.0]\ncutoff_deg = 25.0\nexponent = 0.0\n"),
    (
        "mixed",
        "[[lights]]\nkind = \"spot\"\nposition = [0.0, 0.0, 3.0]\ndirection = [0.0, 0.0, -1.0]\ncutoff_deg = 30.0\nexponent = 2.0\n\
         diffuse = [0.3, 0.3, 0.8]\n\
         [[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\nattenuation = [1.0, 0.0, 0.02]\nambient = [0.05, 0.0, 0.0]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.5, -0.2, -1.0]\ndiffuse = [0.2, 0.2, 0.2]\n\
         [[lights]]\nkind = \"point\"\nposition = [-2.0, 1.0, 2.0]\ndiffuse = [0.4, 0.2, 0.1]\n",
    ),
];

const MATERIALS: [(&str, &str); 4] = [
    ("plastic", "{ ka = [0.2, 0.2, 0.2], kd = [0.6, 0.4, 0.3], ks = [0.6, 0.6, 0.6], shininess = 30.0 }"),
    ("matte", "{ ka = [0.2, 0.2, 0.2], kd = [0.7, 0.5, 0.3], ks = [0.0, 0.0, 0.0] }"),
    ("emissive", "{ ka = [0.0, 0.0, 0.0], kd = [0.5, 0.5, 0.5], ks = [0.3, 0.3, 0.3], ke = [0.1, 0.05, 0.0], shininess = 8.0 }"),
    ("no-ambient", "{ ka = [0.0, 0.0, 0.0], kd = [0.8, 0.8, 0.8], ks = [0.5, 0.5, 0.5], shininess = 60.0 }"),
];

fn scene_text(lights: &str, material: &str, specular: &str) -> String {
    scene_text_with("", "", lights, material, specular)
}

/// With `shading` lines added to [shading] and `tables` (e.g. [depth_cue]) at the end.
fn scene_text_with(
    shading: &str,
    tables: &str,
    lights: &str,
    material: &str,
    specular: &str,
) -> String {
    format!(
        "[image]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 0.3, 3.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [shading]\nspecular = \"{specular}\"\n{shading}\
         [[objects]]\nshape = {{ kind = \"sphere\", segments = 16 }}\nmaterial = {material}\n{lights}{tables}"
    )
}

/// Renders `text` with specialised and with generic pipelines in every mode and asserts the
/// images agree within 1/255 and are not black.
fn assert_specialised_matches_generic(ctx: &vkshade::gpu::Context, text: &str, name: &str) {
    let programs: Vec<Program> = ShadingMode::ALL.iter().map(|&m| m.into()).collect();
    let scene = common::scene_from(text, None);
    let eye = EyeScene::new(&scene);
    let render = |generic| {
        let mut r = Renderer::with_options(
            ctx,
            &eye,
            &programs,
            &RenderOptions {
                generic,
                ..Default::default()
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
        programs
            .iter()
            .map(|&p| r.render_program(p).unwrap_or_else(|e| panic!("{e}")))
            .collect::<Vec<_>>()
    };
    let (special, generic) = (render(false), render(true));
    for (i, (a, b)) in special.iter().zip(&generic).enumerate() {
        let name = format!("{name}/{}", programs[i].name());
        let diff = a.max_difference(b);
        assert!(
            diff <= 1.0 / 255.0,
            "{name}: specialised and generic differ by {diff}"
        );
        let (_, mean) = common::coverage_and_mean(a);
        assert!(mean > 0.01, "{name}: black image");
    }
}

#[test]
fn specialised_and_generic_pipelines_agree() {
    let ctx = common::context();
    let mut combos = 0;
    for (light_name, lights) in LIGHT_SETS {
        for (material_name, material) in MATERIALS {
            for specular in ["phong", "blinn"] {
                assert_specialised_matches_generic(
                    &ctx,
                    &scene_text(lights, material, specular),
                    &format!("{light_name}/{material_name}/{specular}"),
                );
                combos += 1;
            }
        }
    }
    common::assert_validation_clean(&ctx);
    assert_eq!(combos, 48);
}

/// The fuller model's switches (issue 3): Warn lights with and without flaps and cones, depth
/// cueing, overflow scaling, clamped attenuation, and all of them at once. Each is (name,
/// [shading] lines, other tables, lights).
const MODEL_OPTIONS: [(&str, &str, &str, &str); 6] = [
    (
        "warn-flaps-cone",
        "",
        "",
        "[[lights]]\nkind = \"warn\"\nposition = [0.5, 2.0, 2.0]\ndirection = [-0.2, -0.6, -1.0]\nexponent = 4.0\ncutoff_deg = 25.0\nflaps = { x = [-0.4, 2.0], y = [-2.0, 0.5] }\n",
    ),
    (
        "warn-plain",
        "",
        "",
        "[[lights]]\nkind = \"warn\"\nposition = [0.5, 2.0, 2.0]\ndirection = [-0.2, -0.6, -1.0]\nexponent = 4.0\n",
    ),
    (
        "depth-cue",
        "",
        "[depth_cue]\ncolor = [0.3, 0.3, 0.5]\nfront = 2.0\nback = 4.0\nback_scale = 0.2\n",
        "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n",
    ),
    (
        "overflow-scale",
        "overflow = \"scale\"\n",
        "",
        "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\ndiffuse = [2.0, 0.8, 0.3]\n",
    ),
    (
        "attenuation-clamped",
        "attenuation = \"clamped\"\n",
        "",
        "[[lights]]\nkind = \"point\"\nposition = [1.0, 1.0, 2.0]\nattenuation = [0.2, 0.2, 0.1]\n",
    ),
    (
        "everything",
        "overflow = \"scale\"\nattenuation = \"clamped\"\n",
        "[depth_cue]\ncolor = [0.3, 0.3, 0.5]\nfront = 2.0\nback = 4.0\n",
        "[[lights]]\nkind = \"warn\"\nposition = [0.5, 2.0, 2.0]\ndirection = [-0.2, -0.6, -1.0]\ncutoff_deg = 30.0\nflaps = { y = [-2.0, 0.5] }\n\
         [[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\nattenuation = [0.3, 0.1, 0.0]\ndiffuse = [1.5, 0.5, 0.5]\n\
         [[lights]]\nkind = \"spot\"\nposition = [0.0, 0.0, 3.0]\ndirection = [0.0, 0.0, -1.0]\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.5, -0.2, -1.0]\ndiffuse = [0.2, 0.2, 0.2]\n",
    ),
];

#[test]
fn model_options_specialised_and_generic_agree() {
    let ctx = common::context();
    for (name, shading, tables, lights) in MODEL_OPTIONS {
        for (material_name, material) in &MATERIALS[..2] {
            let text = scene_text_with(shading, tables, lights, material, "phong");
            assert_specialised_matches_generic(&ctx, &text, &format!("{name}/{material_name}"));
        }
    }
    common::assert_validation_clean(&ctx);
}

#[test]
fn features_describe_the_scene() {
    let scene = common::scene_from(&scene_text(LIGHT_SETS[5].1, MATERIALS[1].1, "blinn"), None);
    let f = Features::of(
        &EyeScene::new(&scene),
        &[ShadingMode::Phong, ShadingMode::Phong],
    );
    assert_eq!(
        (f.point_lights, f.directional_lights, f.spot_lights),
        (2, 1, 1)
    );
    assert!(f.attenuation && f.spot_falloff && f.ambient);
    assert!(!f.specular, "matte material: ks = 0");
    assert!(!f.emission);
    assert_eq!(f.modes, vec![ShadingMode::Phong]);
    let text = f.explain();
    for needle in [
        "2 point, 1 directional, 1 spot",
        "the specular term",
        "emission",
        "flat pipeline",
        "storage buffers",
    ] {
        assert!(text.contains(needle), "explain lacks {needle:?}:\n{text}");
    }

    let scene = common::scene_from(&scene_text(LIGHT_SETS[0].1, MATERIALS[0].1, "phong"), None);
    let f = Features::of(&EyeScene::new(&scene), &[ShadingMode::Flat]);
    assert_eq!(
        (f.point_lights, f.directional_lights, f.spot_lights),
        (0, 1, 0)
    );
    assert!(!f.attenuation, "directional lights have no distance");
    assert!(f.specular && f.needs_vertex_storage() && !f.needs_vertex_input());
    assert!(f.explain().contains("the point-light loop"));

    // Quadratic pulls its triangle's corners like flat, and its depth pre-pass reads the
    // vertex attributes; the interpolation mode is named.
    let f = Features::of(&EyeScene::new(&scene), &[ShadingMode::Quadratic]);
    assert!(f.needs_vertex_storage() && f.needs_vertex_input());
    let text = f.explain();
    assert!(
        text.contains("interpolation: perspective-correct"),
        "{text}"
    );
    assert!(
        text.contains("the phong pipeline (not asked for)"),
        "{text}"
    );
    let mut scene = scene;
    scene.model.interpolation = vkshade::shading::Interpolation::ScreenLinear;
    let text = Features::of(&EyeScene::new(&scene), &[ShadingMode::Phong]).explain();
    assert!(text.contains("interpolation: screen-linear"), "{text}");
}

/// `--explain` says whether the light loops are unrolled, and why: up to `UNROLLED_LIGHTS`
/// lights of every kind they are; one kind over it keeps them all as loops.
#[test]
fn the_explanation_says_whether_the_light_loops_are_unrolled() {
    let limit = vkshade::interface::UNROLLED_LIGHTS as usize;
    let point = "[[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n";
    let directional = "[[lights]]\nkind = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n";
    let features = |points: usize| {
        let lights = format!("{}{}", point.repeat(points), directional.repeat(limit));
        let scene = common::scene_from(&scene_text(&lights, MATERIALS[0].1, "phong"), None);
        Features::of(&EyeScene::new(&scene), &[ShadingMode::Phong])
    };
    let at_limit = features(limit);
    assert!(!at_limit.loops_lights());
    let text = at_limit.explain_light_loops(false);
    assert!(text.contains("light loops:  unrolled"), "{text}");
    let over = features(limit + 1);
    assert!(over.loops_lights());
    let text = over.explain_light_loops(false);
    assert!(text.contains("loops of constant length"), "{text}");
    assert!(over.explain_light_loops(true).contains("one runtime loop"));
}

#[test]
fn every_single_mode_renderer_is_validation_clean() {
    // Building pipelines for one mode leaves out the other modes' buffers and bindings.
    let scene = common::scene_from(&scene_text(LIGHT_SETS[5].1, MATERIALS[0].1, "phong"), None);
    for mode in ShadingMode::ALL {
        let frames = common::render(&scene, &[mode]);
        let (coverage, mean) = common::coverage_and_mean(&frames[0]);
        assert!(
            coverage > 0.2 && mean > 0.05,
            "{}: empty or black",
            mode.name()
        );
    }
}

#[test]
fn depth_prepass_changes_nothing_but_cost() {
    // A self-occluding scene: a torus in front of a sphere. With the pre-pass, Phong and
    // quadratic shade each pixel once; the image must be the same, with no hole where depths
    // differ (quadratic draws without an index buffer, the pre-pass with one: its positions
    // must still be bit-identical).
    let text = "[image]\nwidth = 96\nheight = 72\n[camera]\neye = [0.0, 0.5, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
        [[objects]]\nshape = { kind = \"sphere\", segments = 24 }\ntranslate = [0.0, 0.0, -1.0]\n\
        [[objects]]\nshape = { kind = \"torus\", segments = 32 }\nrotate_deg = [70.0, 0.0, 0.0]\n\
        [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n";
    let scene = common::scene_from(text, None);
    let eye = EyeScene::new(&scene);
    let ctx = common::context();
    for mode in [ShadingMode::Phong, ShadingMode::Quadratic] {
        let programs = [Program::Shade(mode)];
        let render = |depth_prepass| {
            let options = RenderOptions {
                depth_prepass,
                ..Default::default()
            };
            let mut r = Renderer::with_options(&ctx, &eye, &programs, &options)
                .unwrap_or_else(|e| panic!("{e}"));
            r.render(mode).unwrap_or_else(|e| panic!("{e}"))
        };
        let (with, without) = (render(true), render(false));
        common::assert_validation_clean(&ctx);
        let covered = |f: &vkshade::frame::Frame| f.pixels.iter().filter(|p| p[3] > 0.5).count();
        assert_eq!(
            covered(&with),
            covered(&without),
            "{}: the pre-pass changed coverage",
            mode.name()
        );
        let diff = with.max_difference(&without);
        assert!(
            diff < 1e-6,
            "{}: the pre-pass changed the image by {diff}",
            mode.name()
        );
    }
}

#[test]
fn features_describe_the_fuller_model() {
    let (_, shading, tables, lights) = MODEL_OPTIONS[5];
    let text = scene_text_with(shading, tables, lights, MATERIALS[0].1, "phong");
    let scene = common::scene_from(&text, None);
    let f = Features::of(&EyeScene::new(&scene), &[ShadingMode::Gouraud]);
    assert_eq!(
        (
            f.point_lights,
            f.directional_lights,
            f.spot_lights,
            f.warn_lights
        ),
        (1, 1, 1, 1)
    );
    assert!(f.warn_flaps && f.warn_cones && f.depth_cue);
    assert_eq!(f.overflow, vkshade::shading::Overflow::Scale);
    let plain = common::scene_from(
        &scene_text(MODEL_OPTIONS[1].3, MATERIALS[0].1, "phong"),
        None,
    );
    let g = Features::of(&EyeScene::new(&plain), &[ShadingMode::Gouraud]);
    assert!(g.warn_lights == 1 && !g.warn_flaps && !g.warn_cones && !g.depth_cue);
    let text = g.explain();
    for needle in [
        "1 Warn",
        "Warn's flap test",
        "Warn's cone test",
        "depth cueing",
        "overflow scaling",
    ] {
        assert!(text.contains(needle), "explain lacks {needle:?}:\n{text}");
    }
}
