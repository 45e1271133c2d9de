//! Helpers shared by the GPU tests: a validating context, rendering a scene text, comparing
//! with the f64 reference, and writing images a person can look at when a test fails. Two
//! modules serve tests without a GPU: `fuzz` (the fuzz tests' proptest harness) and
//! `scene_text` (scene texts for the scene error tests).
#![allow(dead_code)] // each test file uses its own subset

pub mod bench_csv;
pub mod fuzz;
pub mod gltf_file;
pub mod hand;
pub mod scene_text;

use std::path::{Path, PathBuf};

use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::{Context, ContextOptions, Program, RenderOptions, Renderer};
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
    assert_report_clean(&ctx.validation_report(), "validation layer");
}

/// Panics with every message of `report` unless it is clean; `what` names when it was taken.
pub fn assert_report_clean(report: &vkshade::gpu::ValidationReport, what: &str) {
    assert!(
        report.is_clean(),
        "{what}: {} error(s), {} warning(s):\n{}",
        report.errors,
        report.warnings,
        report.messages.join("\n")
    );
}

pub fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `assets/models`, the real meshes the repository ships. Fails (never skips) where it is
/// missing: a clone of the project is complete, so a missing model is a broken tree.
pub fn models() -> PathBuf {
    let dir = manifest_dir().join("assets/models");
    for file in [
        "teapot.obj",
        "suzanne.obj",
        "stanford-bunny.obj",
        "fandisk.obj",
        "beetle.obj",
    ] {
        assert!(
            dir.join(file).is_file(),
            "{} is missing: it is part of the repository (restore it with `git checkout -- assets/models`)",
            dir.join(file).display()
        );
    }
    dir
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
    render_with_options(ctx, scene, modes, &RenderOptions::default())
}

/// As `render_with`, with one renderer built with `options`.
pub fn render_with_options(
    ctx: &Context,
    scene: &Scene,
    modes: &[ShadingMode],
    options: &RenderOptions,
) -> Vec<Frame> {
    let eye = EyeScene::new(scene);
    let programs: Vec<Program> = modes.iter().map(|&m| m.into()).collect();
    let frames = {
        let mut renderer =
            Renderer::with_options(ctx, &eye, &programs, options).unwrap_or_else(|e| panic!("{e}"));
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

pub use vkshade::reference::{agree, Agreement};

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
    assert_eq!(
        a.uncovered, 0,
        "{name}: {} pixels covered in the reference but not on the GPU",
        a.uncovered
    );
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

/// The mesh cache folder for the binaries the tests run (VKSHADE_CACHE_DIR), under the target
/// folder: a test never writes into the user's cache.
pub fn cache_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("mesh-cache")
}

/// Run the `render` binary with `args` in `cwd`, without inheriting VKSHADE_VALIDATE (a test
/// that wants validation passes --validate).
pub fn run_render(cwd: &Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_render"))
        .args(args)
        .current_dir(cwd)
        .env("VKSHADE_CACHE_DIR", cache_dir())
        .env_remove("VKSHADE_VALIDATE")
        .output()
        .expect("run the render binary")
}

/// The `bench` binary built from this tree, beside `render`. It is the workspace's
/// `vkshade-bench` package's, so cargo names it (`CARGO_BIN_EXE_bench`) only to that package's
/// own tests: it is built here, once per test process, into this build's target folder and
/// profile. Built with one of the harness's own tests (`bench/tests/modules.rs`), so that cargo
/// resolves the features as for this test run (dev-dependencies on) and reuses what the run
/// compiled: after `cargo test` at the top, which has built it already, this only checks that
/// it is fresh.
pub fn bench_binary() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            // target/<profile>/render
            let dir = Path::new(env!("CARGO_BIN_EXE_render"))
                .parent()
                .expect("the binaries' folder");
            let target = dir.parent().expect("the target folder");
            let profile = match dir.file_name().and_then(|n| n.to_str()) {
                Some("debug") => "dev",
                Some(name) => name,
                None => panic!("{}: no profile folder", dir.display()),
            };
            let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
            let o = std::process::Command::new(cargo)
                .args(["build", "--quiet", "--bin", "bench", "--test", "modules"])
                .args(["--profile", profile, "--target-dir"])
                .arg(target)
                .current_dir(manifest_dir())
                .output()
                .expect("run cargo to build the bench binary");
            assert_ok(&o);
            dir.join(format!("bench{}", std::env::consts::EXE_SUFFIX))
        })
        .clone()
}

/// An empty temporary folder named after `what`, removed when the value is dropped.
pub fn temp_folder(what: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("vkshade-{what}-"))
        .tempdir()
        .expect("create a temporary folder")
}

/// PATH with the folder of the binaries under test first, so a documented command that says
/// `render` or `bench` (a Slurm script, a pod's command, a GNU parallel line) runs them.
pub fn path_with_binaries() -> String {
    let bin = Path::new(env!("CARGO_BIN_EXE_render"))
        .parent()
        .expect("the binary's folder");
    format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

/// Asserts a command succeeded, printing both of its streams otherwise; returns its stdout.
#[track_caller]
pub fn assert_ok(o: &std::process::Output) -> String {
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    assert!(
        o.status.success(),
        "failed with {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        text(&o.stdout),
        text(&o.stderr)
    );
    text(&o.stdout)
}

/// Asserts exit code 1 and an error line with no panic, printing both streams otherwise;
/// returns stderr.
#[track_caller]
pub fn assert_fails(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(
        o.status.code(),
        Some(1),
        "expected exit 1\nstdout:\n{}\nstderr:\n{err}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(!err.contains("panicked"), "render panicked:\n{err}");
    assert!(err.contains("error: "), "no error line:\n{err}");
    err
}

/// A fresh copy of the tree as a clone has it: the files git tracks, plus new files not
/// ignored, copied into an empty temporary folder (`<tmp>/vkshade`) with nothing beside it, so
/// a path that reaches outside the repository finds nothing. Build outputs
/// (`target/`, `out/`) are ignored, so they are not copied.
pub fn fresh_copy() -> (tempfile::TempDir, PathBuf) {
    let root = manifest_dir();
    let listed = std::process::Command::new("git")
        .args([
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
        ])
        .current_dir(&root)
        .output()
        .expect("git runs (the fresh-copy tests list the tree with `git ls-files`)");
    assert_ok(&listed);
    let temp = temp_folder("fresh");
    let copy = temp.path().join("vkshade");
    for name in listed.stdout.split(|&b| b == 0).filter(|n| !n.is_empty()) {
        let name = Path::new(std::str::from_utf8(name).expect("UTF-8 file names in the tree"));
        let from = root.join(name);
        if !from.is_file() {
            continue; // listed but deleted in the work tree: a clone of this state lacks it too
        }
        let to = copy.join(name);
        std::fs::create_dir_all(to.parent().unwrap()).expect("create a folder in the copy");
        std::fs::copy(&from, &to).unwrap_or_else(|e| panic!("copy {}: {e}", from.display()));
    }
    (temp, copy)
}
