//! `bench --scene FILE`: steady-state timing of one scene in one process, with the wgpu peer's
//! JSON field names (the outside wgpu renderer used for side-by-side timing), so the
//! comparison needs no outside harness.
//!
//! The scene is loaded once, the Vulkan context and one renderer (buffers uploaded, the mode's
//! pipeline built) are made once; then a first frame and `--frames` more, each recorded,
//! submitted, waited on and copied out (vkshade always reads back, so each frame is the peer's
//! `frame_readback`). The colour target is the one `render -o OUT.png` picks for the scene's
//! 8-bit PNG; with the 8-bit target the copy is `Renderer::render_rgba8_into`, into one buffer.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context as _, Result};
use serde::Serialize;

use vkshade::eye::EyeScene;
use vkshade::frame::Frame8;
use vkshade::gpu::{Context, ContextOptions, Program, RenderOptions, Renderer};
use vkshade::output::ImageFormat;
use vkshade::shading::ShadingMode;

use crate::console::out;
use crate::timing::Spread;

/// What `bench --scene` is asked for.
pub struct Options {
    pub scene: PathBuf,
    /// Timed frames after the first (default 50).
    pub frames: Option<usize>,
    /// The mode to time (default: the scene's).
    pub mode: Option<ShadingMode>,
    /// Parse the scene's OBJ files, neither reading nor writing the mesh cache.
    pub no_cache: bool,
    pub depth_prepass: bool,
    pub context: ContextOptions,
}

/// One JSON line; milliseconds. Fields the peer prints under the same name mean the same.
#[derive(Serialize)]
struct Steady {
    load_ms: f64,
    setup_ms: f64,
    upload_pipeline_ms: f64,
    first_frame_ms: f64,
    frame_readback_ms_median: f64,
    frame_readback_ms_min: f64,
    frame_readback_ms_mean: f64,
    submit_to_fence_ms_median: f64,
    readback_copy_ms_median: f64,
    gpu_draw_ms_median: Option<f64>,
    adapter: String,
    color_target: &'static str,
    frames: usize,
    triangles: usize,
    width: u32,
    height: u32,
    shading: &'static str,
    lights: usize,
}

/// Milliseconds since `t`, to the microsecond (as the peer rounds).
fn ms(t: Instant) -> f64 {
    round3(t.elapsed().as_secs_f64() * 1e3)
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

pub fn run_steady(o: &Options) -> Result<()> {
    let path = &o.scene;
    let frames = o.frames.unwrap_or(50).max(1);
    let t = Instant::now();
    let cache = vkshade::mesh::MeshCache::from_env_unless(o.no_cache);
    let budget = vkshade::budget::Budget::from_machine();
    let scene = vkshade::scene::load_cached(path, budget, cache)?;
    let eye = EyeScene::new(&scene);
    let load_ms = ms(t);

    let t = Instant::now();
    let ctx = Context::new(&o.context)?;
    let setup_ms = ms(t);

    let mode = o.mode.unwrap_or(scene.mode);
    let options = RenderOptions {
        depth_prepass: o.depth_prepass,
        target: ImageFormat::Png8.color_target(scene.encoding, &scene.antialias),
        ..RenderOptions::default()
    };
    let t = Instant::now();
    let mut renderer = Renderer::with_options(&ctx, &eye, &[Program::from(mode)], &options)
        .with_context(|| format!("{}", path.display()))?;
    let upload_pipeline_ms = ms(t);

    let t = Instant::now();
    renderer.render(mode)?;
    let first_frame_ms = ms(t);

    let (mut wall, mut fence, mut copy, mut gpu) = (vec![], vec![], vec![], vec![]);
    // An 8-bit PNG's frames are read back as the target's bytes into one reused buffer, as
    // `render` writes them (and as the peers read back into a preallocated array).
    let mut rgba = Frame8::default();
    for _ in 0..frames {
        let t = Instant::now();
        let timings = if renderer.reads_rgba8() {
            renderer.render_rgba8_into(Program::from(mode), &mut rgba)?;
            rgba.timings
        } else {
            renderer.render(mode)?.timings
        };
        wall.push(ms(t));
        fence.push(round3(timings.submit_to_fence_ms));
        copy.push(round3(timings.readback_ms));
        gpu.extend(timings.gpu_draw_ms.map(round3));
    }
    let line = Steady {
        load_ms,
        setup_ms,
        upload_pipeline_ms,
        first_frame_ms,
        frame_readback_ms_median: round3(Spread::of(&wall).median),
        frame_readback_ms_min: Spread::of(&wall).min,
        frame_readback_ms_mean: round3(wall.iter().sum::<f64>() / wall.len() as f64),
        submit_to_fence_ms_median: round3(Spread::of(&fence).median),
        readback_copy_ms_median: round3(Spread::of(&copy).median),
        gpu_draw_ms_median: (!gpu.is_empty()).then(|| round3(Spread::of(&gpu).median)),
        adapter: ctx.device_name().to_string(),
        color_target: renderer.color_target().name(),
        frames,
        triangles: scene.triangle_count(),
        width: scene.width,
        height: scene.height,
        shading: mode.name(),
        lights: scene.lights.len(),
    };
    out(&serde_json::to_string(&line)?)
}
