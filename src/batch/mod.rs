//! `render --batch`: many images in one process, one Vulkan context for all of them, and a
//! renderer (uploaded meshes, pipelines, targets) reused for every image of the same scene
//! file and size, moved with `Renderer::update`.
//!
//! Each image is independent and idempotent: an output that exists as a whole image (it
//! decodes completely, at the job's size) is skipped, anything else at its name is rendered
//! again, and `--shard I/N` takes a deterministic share. Together those let Slurm arrays, Kubernetes indexed Jobs or GNU
//! parallel spread a batch over processes and machines, and rerun it after a failure.

mod camera_path;
mod jobs;
mod shard;
mod writer;

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

pub use camera_path::{CameraPath, Orbit};
pub use jobs::{load, parse, Batch, Image, Job};
pub use shard::Shard;

use crate::budget::{self, Budget};
use crate::error::{Error, Result};
use crate::eye::EyeScene;
use crate::gpu::{Context, ContextOptions, Renderer};
use crate::output::{self, Existing, ImageFormat};
use crate::pass;
use crate::plan::{ColorTarget, Program, RenderOptions};
use crate::prepare::Prepared;
use crate::shading::ShadingMode;
use writer::{Pending, Writer, Written};

/// Renderers kept at once: each holds its meshes and full-size targets on the device, so a
/// batch over many scenes or sizes must not keep one per kind forever.
const MAX_RENDERERS: usize = 4;

#[derive(Debug, Clone, Default)]
pub struct Options {
    pub context: ContextOptions,
    pub render: RenderOptions,
    pub shard: Option<Shard>,
    /// The memory each image may need (None: `Budget::from_machine`).
    pub budget: Option<Budget>,
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Summary {
    /// Images in this shard.
    pub images: usize,
    pub rendered: usize,
    /// Images whose output already existed, whole.
    pub skipped: usize,
    /// Of those rendered, images whose output existed but was not a whole image (empty,
    /// truncated, another size).
    pub redone: usize,
    /// Vulkan contexts (instance and device) created: 1, or 0 when nothing was left to render.
    pub contexts: usize,
    /// Renderers created (mesh upload, pipelines, targets).
    pub renderers: usize,
}

/// What a renderer is built for: the scene file, the image size, the color target.
type Key = (usize, u32, u32, ColorTarget);

/// A renderer and what it was built for.
struct Kept<'c> {
    key: Key,
    renderer: Renderer<'c>,
}

/// Render this shard's images of `batch` whose outputs do not exist yet; `log` gets one line
/// per image, and a failure to write it (say, a closed pipe) stops the run. Stops at the first
/// failure: images written until then stay, and a rerun continues where this one stopped.
pub fn run(
    batch: &mut Batch,
    options: &Options,
    log: &mut dyn FnMut(&str) -> std::io::Result<()>,
) -> Result<Summary> {
    let mut log = |line: &str| log(line).map_err(|source| Error::Log { source });
    let shard = options.shard.unwrap_or(Shard::ALL);
    let mine: Vec<usize> = (0..batch.images.len())
        .filter(|&k| shard.contains(k))
        .collect();
    let mut summary = Summary {
        images: mine.len(),
        ..Summary::default()
    };
    // Refuse what is not a file (a FIFO, a device) before any work; check the rest in parallel.
    for &k in &mine {
        output::resolve(&batch.images[k].output)?;
    }
    let found: Vec<(usize, Existing)> = mine
        .par_iter()
        .map(|&k| {
            let image = &batch.images[k];
            let job = &batch.jobs[image.job];
            let found = output::existing(&image.output, image.format, job.width, job.height);
            (k, found)
        })
        .collect();
    let mut todo = Vec::new();
    for (k, found) in found {
        let path = crate::input::shown(&batch.images[k].output);
        match found {
            Existing::Complete => {
                log(&format!("exists              {path}"))?;
                summary.skipped += 1;
                continue;
            }
            Existing::Incomplete(why) => {
                log(&format!(
                    "incomplete          {path}: {why}; rendering it again"
                ))?;
                summary.redone += 1;
            }
            Existing::Missing => {}
        }
        todo.push(k);
    }
    if todo.is_empty() {
        return Ok(summary);
    }
    // Every image against the budget before the device is opened: its scene's geometry, its
    // targets (as float, the widest), its frame and its output.
    let budget = options.budget.unwrap_or_else(Budget::from_machine);
    let geometry: Vec<u64> = batch.scenes.iter().map(|s| s.geometry_bytes()).collect();
    for &k in &todo {
        let image = &batch.images[k];
        let job = &batch.jobs[image.job];
        let scene = &batch.scenes[job.scene];
        let pixels = budget::Pixels {
            width: job.width,
            height: job.height,
            supersample: scene.antialias.supersample,
            msaa: scene.antialias.msaa,
            texel: 16,
            images: 1,
            output_texel: budget::output_texel(image.format.converted_bytes(), 1),
        };
        // Its mode's passes, as a renderer for it would run them.
        let passes = pass::resolve(
            Program::from(job.mode).passes(),
            options.render.depth_prepass,
        );
        let (vertices, triangles) = (scene.vertex_count() as u64, scene.triangle_count() as u64);
        let need = budget::render_need(
            &pixels,
            geometry[job.scene],
            pass::pipeline_count(&passes),
            pass::written_buffer_bytes(&passes, vertices, triangles),
        );
        let what = crate::input::shown(&image.output);
        budget
            .check(
                &what,
                &need,
                "lower the job's width/height or the scene's tessellation",
            )
            .map_err(|e| Error::Job {
                file: batch.file.clone(),
                job: image.job,
                source: Box::new(e),
            })?;
    }
    let ctx = Context::new(&options.context)?;
    summary.contexts = 1;
    std::thread::scope(|scope| {
        let writer = Writer::start(scope);
        let rendered = render_images(batch, &todo, &ctx, options, &writer, &mut log, &mut summary);
        // Whatever stopped the loop, the images already queued are written and reported.
        let reported = report(writer.finish(), &mut log, &mut summary);
        rendered.and(reported)
    })?;
    Ok(summary)
}

/// Render the images `todo` in order, each handed to `writer` once it is checked.
fn render_images(
    batch: &mut Batch,
    todo: &[usize],
    ctx: &Context,
    options: &Options,
    writer: &Writer,
    log: &mut dyn FnMut(&str) -> Result<()>,
    summary: &mut Summary,
) -> Result<()> {
    let mut kept: Vec<Kept> = Vec::new();
    for &k in todo {
        let t = Instant::now();
        let image = &batch.images[k];
        let job = &batch.jobs[image.job];
        let key = key_of(batch, k);
        // Name the job in a failure the scene file could not foresee (e.g. too large for the device).
        let in_job = |e: Error| Error::Job {
            file: batch.file.clone(),
            job: image.job,
            source: Box::new(e),
        };
        let slot = kept.iter().position(|r| r.key == key);
        // For a new renderer, every mode the batch uses with this key, so one serves them all.
        let modes = match slot {
            None => modes_for(batch, key),
            Some(_) => Vec::new(),
        };
        let scene = &mut batch.scenes[job.scene];
        scene.camera = image.camera;
        scene.lights.clone_from(&job.lights);
        scene.width = job.width;
        scene.height = job.height;
        let encoding = scene.encoding;
        let eye = EyeScene::new(scene);
        let slot = match slot {
            Some(i) => {
                kept[i].renderer.update(&eye).map_err(in_job)?;
                i
            }
            None => {
                if kept.len() == MAX_RENDERERS {
                    kept.remove(0);
                }
                let programs: Vec<Program> = modes.into_iter().map(Program::from).collect();
                // Into what the output's format needs (see ColorTarget).
                let render = RenderOptions {
                    target: key.3,
                    ..options.render
                };
                let renderer = Prepared::from_eye(eye, &programs, &render)
                    .renderer(ctx)
                    .map_err(in_job)?;
                summary.renderers += 1;
                kept.push(Kept { key, renderer });
                kept.len() - 1
            }
        };
        let png8 = image.format == ImageFormat::Png8;
        let frame = kept[slot]
            .renderer
            .render_for_file(job.mode.into(), png8)
            .map_err(in_job)?;
        // Check before writing, so an image rendered with a validation error is never kept.
        ctx.validation_report()
            .ensure_clean(&crate::input::shown(&image.output))?;
        let pending = Pending {
            frame,
            path: image.output.clone(),
            format: image.format,
            encoding,
            started: t,
        };
        if !writer.send(pending) {
            break; // the writer stopped; `finish` reports why
        }
        self::report(writer.written(), log, summary)?;
    }
    Ok(())
}

/// Log the images written, in order; the first that failed stops the run.
fn report(
    written: Vec<Written>,
    log: &mut dyn FnMut(&str) -> Result<()>,
    summary: &mut Summary,
) -> Result<()> {
    for w in written {
        w.result?;
        summary.rendered += 1;
        log(&format!(
            "image     {:>9.1} ms  -> {}",
            w.started.elapsed().as_secs_f64() * 1e3,
            crate::input::shown(&w.path)
        ))?;
    }
    Ok(())
}

/// What image `k` needs of a renderer.
fn key_of(batch: &Batch, k: usize) -> Key {
    let image = &batch.images[k];
    let job = &batch.jobs[image.job];
    let scene = &batch.scenes[job.scene];
    let target = image.format.color_target(scene.encoding, &scene.antialias);
    (job.scene, job.width, job.height, target)
}

/// The modes of the images with `key`, in first-use order.
fn modes_for(batch: &Batch, key: Key) -> Vec<ShadingMode> {
    let mut modes = Vec::new();
    for (k, image) in batch.images.iter().enumerate() {
        let mode = batch.jobs[image.job].mode;
        if key_of(batch, k) == key && !modes.contains(&mode) {
            modes.push(mode);
        }
    }
    modes
}

fn create_parent(path: &Path) -> Result<()> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => {
            std::fs::create_dir_all(dir).map_err(|source| Error::Write {
                path: path.to_path_buf(),
                source,
            })
        }
        _ => Ok(()),
    }
}
