//! Under load: a 1,000-frame turntable (the camera orbits) in one process renders in constant
//! memory: resident set and GPU allocations do not grow, validation stays silent.

mod common;

use glam::DVec3;
use vkshade::eye::EyeScene;
use vkshade::gpu::Renderer;
use vkshade::shading::ShadingMode;

/// Resident set size in KiB, from /proc/self/statm (pages × page size).
fn rss_kib() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .expect("statm field");
    pages * 4 // 4 KiB pages on x86_64 Linux
}

#[test]
fn thousand_frame_turntable_runs_in_constant_memory() {
    let text = "[image]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 1.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
        [[objects]]\nshape = { kind = \"torus\", segments = 32 }\n\
        [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n\
        [[lights]]\nkind = \"directional\"\ndirection = [0.0, -1.0, -0.5]\n";
    let mut scene = common::scene_from(text, None);
    let ctx = common::context();
    let modes = ShadingMode::ALL;
    let mut renderer =
        Renderer::new(&ctx, &EyeScene::new(&scene), &modes).unwrap_or_else(|e| panic!("{e}"));
    let allocations = renderer.allocation_count();
    let (mut rss_at_100, mut first, mut last) = (0, None, None);
    for frame in 0..1000 {
        let angle = frame as f64 * std::f64::consts::TAU / 1000.0;
        scene.camera.eye = DVec3::new(4.0 * angle.sin(), 1.0, 4.0 * angle.cos());
        renderer
            .update(&EyeScene::new(&scene))
            .unwrap_or_else(|e| panic!("{e}"));
        let image = renderer
            .render(modes[frame % modes.len()])
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(image.non_finite_count(), 0);
        if frame == 100 {
            rss_at_100 = rss_kib();
        }
        if frame == 0 {
            first = Some(image);
        } else if frame == 999 {
            last = Some(image);
        }
    }
    let growth = rss_kib() as i64 - rss_at_100 as i64;
    eprintln!("RSS growth over frames 100..1000: {growth} KiB; GPU allocations {allocations}");
    assert_eq!(
        renderer.allocation_count(),
        allocations,
        "GPU allocations grew"
    );
    // The validation layer keeps some per-submit bookkeeping; 4 MiB over 900 frames bounds it
    // while catching a per-frame leak of a frame's size (12 KiB) or more.
    assert!(
        growth < 4096,
        "resident set grew by {growth} KiB over 900 frames"
    );
    // The camera moved: the first and last frames differ, and both are lit.
    let (first, last) = (first.expect("frame 0"), last.expect("frame 999"));
    assert!(first.pixels != last.pixels, "the turntable did not move");
    assert!(
        common::coverage_and_mean(&last).1 > 0.05,
        "the last frame is black"
    );
    drop(renderer);
    common::assert_validation_clean(&ctx);
}

#[test]
fn update_rejects_a_different_scene() {
    let one = common::scene_from("[camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n[[objects]]\nshape = { kind = \"cube\" }\n[[lights]]\nkind = \"point\"\nposition = [1.0, 1.0, 3.0]\n", None);
    let two = common::scene_from("[camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n[[objects]]\nshape = { kind = \"sphere\" }\n[[lights]]\nkind = \"point\"\nposition = [1.0, 1.0, 3.0]\n", None);
    let ctx = common::context();
    let mut renderer = Renderer::new(&ctx, &EyeScene::new(&one), &[ShadingMode::Phong])
        .unwrap_or_else(|e| panic!("{e}"));
    let err = renderer
        .update(&EyeScene::new(&two))
        .expect_err("a different mesh must be rejected");
    assert!(err.to_string().contains("new renderer"), "{err}");
}

#[test]
fn update_rejects_changed_features() {
    // Same mesh, but the light changes kind: the pipelines were specialised for a point light.
    let base = "[camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n[[objects]]\nshape = { kind = \"cube\" }\n";
    let point = common::scene_from(
        &format!("{base}[[lights]]\nkind = \"point\"\nposition = [1.0, 1.0, 3.0]\n"),
        None,
    );
    let directional = common::scene_from(
        &format!("{base}[[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n"),
        None,
    );
    let ctx = common::context();
    let mut renderer = Renderer::new(&ctx, &EyeScene::new(&point), &[ShadingMode::Phong])
        .unwrap_or_else(|e| panic!("{e}"));
    let err = renderer
        .update(&EyeScene::new(&directional))
        .expect_err("a different light kind must be rejected");
    assert!(err.to_string().contains("Features"), "{err}");
}
