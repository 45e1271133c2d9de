//! Helpers shared by the GPU tests: a validating context, rendering a scene text, comparing
//! with the f64 reference, and writing images a person can look at when a test fails.
#![allow(dead_code)] // each test file uses its own subset

use std::path::{Path, PathBuf};

use glam::DVec3;
use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::{Context, ContextOptions, Renderer};
use vkshade::reference::Reference;
use vkshade::scene::{self, Scene};
use vkshade::shading::ShadingMode;

/// A context with the validation layer on (core, synchronization and best practices). Fails
/// (never skips) where Vulkan or the layer is missing; the error names the package to install.
pub fn context() -> Context {
    context_with(false)
}

/// As `context`, with GPU-assisted validation too when `gpu_assisted`.
pub fn context_with(gpu_assisted: bool) -> Context {
    let options = ContextOptions {
        validate: true,
        device_name: None,
        gpu_assisted,
    };
    match Context::new(&options) {
        Ok(ctx) => ctx,
        Err(e) => panic!("GPU tests need Vulkan with validation: {e}"),
    }
}

/// Panics with every message if the validation layer said anything.
pub fn assert_validation_clean(ctx: &Context) {
    let report = ctx.validation_report();
    assert!(
        report.is_clean(),
        "validation layer: {} error(s), {} warning(s):\n{}",
        report.errors,
        report.warnings,
        report.messages.join("\n")
    );
}

pub fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `../shared/models`, or None (with a SKIPPED line) where that folder is absent.
pub fn shared_models() -> Option<PathBuf> {
    let dir = manifest_dir().join("../shared/models");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("SKIPPED: ../shared/models not found (CI always has it)");
        None
    }
}

/// Parse a scene given as TOML text; mesh paths resolve against `base` (default: the project root).
pub fn scene_from(text: &str, base: Option<&Path>) -> Scene {
    let root = manifest_dir();
    scene::parse(text, Path::new("test-scene.toml"), base.unwrap_or(&root))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Render every mode in `modes` under validation; asserts the layer stayed silent.
pub fn render(scene: &Scene, modes: &[ShadingMode]) -> Vec<Frame> {
    render_with(&context(), scene, modes)
}

/// As `render`, on a given context.
pub fn render_with(ctx: &Context, scene: &Scene, modes: &[ShadingMode]) -> Vec<Frame> {
    let eye = EyeScene::new(scene);
    let frames = {
        let mut renderer = Renderer::new(ctx, &eye, modes).unwrap_or_else(|e| panic!("{e}"));
        modes
            .iter()
            .map(|&m| renderer.render(m).unwrap_or_else(|e| panic!("{e}")))
            .collect()
    };
    assert_validation_clean(ctx);
    frames
}

/// Mean of the RGB channels over covered pixels (to catch black or empty images), and the
/// share of covered pixels.
pub fn coverage_and_mean(frame: &Frame) -> (f64, f64) {
    let covered: Vec<_> = frame.pixels.iter().filter(|p| p[3] > 0.5).collect();
    let mean = covered
        .iter()
        .map(|p| (p[0] + p[1] + p[2]) as f64 / 3.0)
        .sum::<f64>()
        / covered.len().max(1) as f64;
    (covered.len() as f64 / frame.pixels.len() as f64, mean)
}

/// Outcome of comparing a frame with the reference on sampled pixels.
pub struct Agreement {
    pub compared: usize,
    pub max_error: f64,
    pub worst: Option<(u32, u32, DVec3, [f32; 4])>,
}

/// Compare `frame` with the reference for `mode` at every `step`-th pixel, away from silhouettes
/// (the reference must hit at the pixel center and ±0.5 px around it) and, in flat mode, away
/// from triangle edges (all five points on one triangle), where rasterisation decides.
pub fn agree(eye: &EyeScene, frame: &Frame, mode: ShadingMode, step: u32) -> Agreement {
    let reference = Reference::new(eye);
    let mut out = Agreement {
        compared: 0,
        max_error: 0.0,
        worst: None,
    };
    for py in (step / 2..frame.height).step_by(step as usize) {
        for px in (step / 2..frame.width).step_by(step as usize) {
            let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
            let Some(center) = reference.hit(x, y) else {
                continue;
            };
            let around = [(-0.5, 0.0), (0.5, 0.0), (0.0, -0.5), (0.0, 0.5)]
                .map(|(dx, dy)| reference.hit(x + dx, y + dy));
            let interior = around.iter().all(|h| {
                h.is_some_and(|h| {
                    h.draw == center.draw
                        && (mode != ShadingMode::Flat || h.triangle == center.triangle)
                })
            });
            if !interior {
                continue;
            }
            let expect = reference.shade(&center, mode);
            let got = frame.pixel(px, py);
            assert!(
                got[3] > 0.5,
                "pixel ({px}, {py}) is covered in the reference but not on the GPU"
            );
            let err = (0..3)
                .map(|c| (got[c] as f64 - expect[c]).abs())
                .fold(0.0, f64::max);
            out.compared += 1;
            if err > out.max_error {
                out.max_error = err;
                out.worst = Some((px, py, expect, got));
            }
        }
    }
    out
}

/// Write a frame under target/test-output/ for a person to look at.
pub fn save(frame: &Frame, name: &str) -> PathBuf {
    let dir = manifest_dir().join("target/test-output");
    std::fs::create_dir_all(&dir).expect("create target/test-output");
    let path = dir.join(format!("{name}.png"));
    vkshade::output::write_png(&path, &vkshade::output::to_rgb8(frame)).expect("write test image");
    path
}

/// Assert the agreement is within `tolerance`; on failure write actual.png, expected.png and
/// diff.png under target/test-output/<name>/ and name them in the panic.
pub fn assert_agrees(
    eye: &EyeScene,
    frame: &Frame,
    mode: ShadingMode,
    step: u32,
    tolerance: f64,
    name: &str,
) -> Agreement {
    let a = agree(eye, frame, mode, step);
    if a.max_error > tolerance {
        let dir = manifest_dir().join("target/test-output").join(name);
        std::fs::create_dir_all(&dir).expect("create test output folder");
        let expected = Reference::new(eye).frame(mode);
        let write = |file: &str, img: &image::RgbImage| {
            vkshade::output::write_png(&dir.join(file), img).expect("write")
        };
        write("actual.png", &vkshade::output::to_rgb8(frame));
        write("expected.png", &vkshade::output::to_rgb8(&expected));
        write(
            "diff.png",
            &vkshade::output::heat_map(frame, &expected, 8.0 / 255.0),
        );
        panic!(
            "{name}: {} mode differs from the f64 reference by {:.5} (> {tolerance:.5}) at {:?}; images in {}",
            mode.name(),
            a.max_error,
            a.worst,
            dir.display()
        );
    }
    a
}
