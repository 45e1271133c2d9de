//! No Vulkan object outlives its owner, on success or refusal: the validation layer reports
//! every object still alive when the device is destroyed, and these tests read its log after
//! the context is gone (`Context::validation_watch`), which the other tests' checks (taken
//! while the context lives) cannot see.

mod common;

use vkshade::antialias::Antialias;
use vkshade::eye::EyeScene;
use vkshade::gpu::{Program, RenderOptions, Renderer};
use vkshade::shading::ShadingMode;
use vkshade::Error;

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
    assert!(
        ctx.live_objects() > 0,
        "the context lost count of a live renderer"
    );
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

/// Every step of building a renderer can fail, as a driver out of device memory fails it: make
/// each fail in turn. After each refusal nothing the renderer made is alive: not in the
/// context's count of objects, not in the allocator, and not, at device destruction, in the
/// validation layer's.
#[test]
fn a_failure_at_any_step_of_construction_leaves_nothing_behind() {
    let ctx = common::context();
    let watch = ctx.validation_watch();
    let mut scene = common::scene_from(SCENE, None);
    // Every part there is: multisampled targets, flat's compute pass and pulled vertices,
    // Phong's attributes after the depth pre-pass, the adaptive mode's pass, index lists and
    // two pipelines, the floor.
    scene.antialias.msaa = 4;
    let eye = EyeScene::new(&scene);
    let programs = [
        Program::from(ShadingMode::Flat),
        Program::from(ShadingMode::Phong),
        Program::from(ShadingMode::Adaptive),
        Program::Floor,
    ];
    let options = RenderOptions {
        depth_prepass: true,
        ..RenderOptions::default()
    };
    let mut failed = Vec::new();
    for n in 1.. {
        ctx.fail_nth_step(n);
        let built = Renderer::with_options(&ctx, &eye, &programs, &options);
        let reached = !ctx.failure_pending();
        ctx.fail_nth_step(0);
        match built {
            Err(Error::Vulkan { call, result }) => {
                assert!(reached, "step {n}: {call} failed, but not by injection");
                assert_eq!(format!("{result:?}"), "ERROR_OUT_OF_DEVICE_MEMORY");
                failed.push(call);
            }
            Err(e) => panic!("step {n}: the renderer failed otherwise than injected: {e}"),
            Ok(mut r) => {
                // Past the last step: built whole, it renders.
                assert!(!reached, "step {n} failed but the renderer was built");
                let frame = r.render(ShadingMode::Phong).unwrap();
                let (coverage, mean) = common::coverage_and_mean(&frame);
                assert!(
                    coverage > 0.1 && mean > 0.05,
                    "coverage {coverage}, mean {mean}"
                );
                eprintln!("{} steps, each made to fail in turn", failed.len());
                break;
            }
        }
        assert_eq!(
            ctx.live_objects(),
            0,
            "objects alive after step {n} ({failed:?}) failed"
        );
        assert_eq!(
            ctx.allocation_count(),
            0,
            "memory held after step {n} failed"
        );
    }
    assert_eq!(
        ctx.live_objects(),
        0,
        "objects alive after the renderer was dropped"
    );
    for kind in [
        "vkCreateRenderPass",
        "vkCreateImage",
        "vkAllocateMemory",
        "vkBindImageMemory",
        "vkCreateImageView",
        "vkCreateFramebuffer",
        "vkCreateBuffer",
        "vkBindBufferMemory",
        "vkCreateDescriptorSetLayout",
        "vkCreateDescriptorPool",
        "vkAllocateDescriptorSets",
        "vkCreatePipelineLayout",
        "vkCreateShaderModule",
        "vkCreateGraphicsPipelines",
        "vkCreateComputePipelines",
        "vkCreateCommandPool",
        "vkAllocateCommandBuffers",
        "vkCreateFence",
    ] {
        assert!(
            failed.contains(&kind),
            "no step failed in {kind}: {failed:?}"
        );
    }
    common::assert_validation_clean(&ctx);
    drop(ctx);
    common::assert_report_clean(&watch.report(), "objects left at device destruction");
}
