//! No Vulkan object outlives its owner, on success or refusal: the validation layer reports
//! every object still alive when the device is destroyed, and these tests read its log after
//! the context is gone (`Context::validation_watch`), which the other tests' checks (taken
//! while the context lives) cannot see.

mod common;

use vkshade::antialias::Antialias;
use vkshade::eye::EyeScene;
use vkshade::gpu::{Program, RenderOptions, Renderer};
use vkshade::shading::ShadingMode;

const SCENE: &str = r#"
[image]
width = 64
height = 48

[camera]
eye = [0.0, 0.4, 3.2]
target = [0.0, 0.0, 0.0]

[[objects]]
shape = { kind = "sphere", segments = 24 }
material = { ka = [0.2, 0.15, 0.1], kd = [0.8, 0.6, 0.4], ks = [0.5, 0.5, 0.5], shininess = 30.0 }

[[lights]]
kind = "point"
position = [2.0, 3.0, 4.0]
"#;

#[test]
fn every_object_is_destroyed_after_renders_and_refusals() {
    let ctx = common::context();
    let watch = ctx.validation_watch();
    let scene = common::scene_from(SCENE, None);
    let eye = EyeScene::new(&scene);
    {
        // Every mode and the floor, with and without the pre-pass, into each color target.
        let mut programs: Vec<Program> = ShadingMode::ALL.map(Program::from).to_vec();
        programs.push(Program::Floor);
        for depth_prepass in [true, false] {
            let options = RenderOptions {
                depth_prepass,
                ..RenderOptions::default()
            };
            let mut r = Renderer::with_options(&ctx, &eye, &programs, &options).unwrap();
            for &p in &programs {
                r.render_program(p).unwrap();
            }
        }
        // Anti-aliased: multisampled attachments and the resolve target.
        let mut aa = scene.clone();
        aa.antialias = Antialias {
            msaa: 4,
            supersample: 2,
            ..Antialias::default()
        };
        let mut r = Renderer::new(&ctx, &EyeScene::new(&aa), &ShadingMode::ALL).unwrap();
        r.render(ShadingMode::Phong).unwrap();
        // Refusals: a sample count no device offers, an image beyond the device, an update
        // with other Features, a mode the renderer was not built for.
        let mut odd = scene.clone();
        odd.antialias.msaa = 3;
        assert!(Renderer::new(&ctx, &EyeScene::new(&odd), &[ShadingMode::Flat]).is_err());
        let mut huge = scene.clone();
        huge.width = ctx.max_image_side() + 1;
        assert!(Renderer::new(&ctx, &EyeScene::new(&huge), &[ShadingMode::Flat]).is_err());
        let mut r = Renderer::new(&ctx, &eye, &[ShadingMode::Gouraud]).unwrap();
        let mut unlit = scene.clone();
        unlit.lights.clear();
        assert!(r.update(&EyeScene::new(&unlit)).is_err());
        assert!(r.render(ShadingMode::Phong).is_err());
        r.render(ShadingMode::Gouraud).unwrap();
    }
    common::assert_validation_clean(&ctx);
    drop(ctx);
    common::assert_report_clean(&watch.report(), "objects left at device destruction");
}

/// The check above can fail: a renderer that is never dropped leaves its objects behind, and
/// the layer names them when the device goes.
#[test]
fn a_leaked_renderer_is_reported_at_device_destruction() {
    let ctx = common::context();
    let watch = ctx.validation_watch();
    let scene = common::scene_from(SCENE, None);
    let renderer = Renderer::new(&ctx, &EyeScene::new(&scene), &[ShadingMode::Phong]).unwrap();
    std::mem::forget(renderer);
    common::assert_validation_clean(&ctx);
    drop(ctx);
    let report = watch.report();
    assert!(report.errors > 0, "no leak reported: {report:?}");
    assert!(
        report
            .messages
            .iter()
            .any(|m| m.contains("vkDestroyDevice")),
        "{:?}",
        report.messages
    );
}
