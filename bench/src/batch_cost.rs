//! What batching saves, measured side by side in one run: the per-image cost of `render
//! --batch` against one `render` process per image, and the first frame with Mesa's on-disk
//! shader cache cold (an empty MESA_SHADER_CACHE_DIR) and warm (the same folder again).
//! `bench --batch-cost` runs it; it drives the `render` binary as a user would.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{anyhow, bail, Context as _, Result};

use vkshade::error::Error;
use vkshade::gpu::{Context, ContextOptions};
use vkshade::shading::ShadingMode;

use crate::console;
use crate::machine;
use crate::project;
use crate::splice::splice_report_section;
use crate::timing::Spread;

pub struct CostOptions {
    /// The `render` binary.
    pub render: PathBuf,
    pub scene: PathBuf,
    /// Images per batch, and processes per round.
    pub images: usize,
    pub rounds: usize,
    /// Scratch folder (emptied first).
    pub work: PathBuf,
}

pub struct Cost {
    pub images: usize,
    pub rounds: usize,
    /// Wall time of one `render` process, per image.
    pub process_ms: Spread,
    /// Wall time of one `render --batch` run divided by its image count.
    pub batch_ms: Spread,
    /// The first frame's time as `render` prints it (shaders compile at the first draw), and
    /// the whole process, with the shader cache cold and warm.
    pub first_frame_cold_ms: Spread,
    pub first_frame_warm_ms: Spread,
    pub process_cold_ms: Spread,
    pub process_warm_ms: Spread,
}

/// One `render` run: wall time, and the first frame's time from its output.
fn run_render(o: &CostOptions, args: &[&str], cache: &Path) -> Result<(f64, Option<f64>)> {
    let t = Instant::now();
    let out = Command::new(&o.render)
        .args(args)
        .current_dir(&o.work)
        .env("MESA_SHADER_CACHE_DIR", cache)
        .env_remove("MESA_SHADER_CACHE_DISABLE")
        .env_remove("VKSHADE_VALIDATE")
        .output()
        .map_err(|e| anyhow!("cannot run {}: {e}", o.render.display()))?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(anyhow!(
            "{} {} failed: {}{}",
            o.render.display(),
            args.join(" "),
            stdout,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    // The line of the first mode rendered: "phong        41.2 ms  gpu ...".
    let first_frame = stdout.lines().find_map(|l| {
        let mut words = l.split_whitespace();
        ShadingMode::from_name(words.next()?)?;
        words.next()?.parse().ok()
    });
    Ok((ms, first_frame))
}

pub fn measure(o: &CostOptions) -> Result<Cost> {
    let _ = std::fs::remove_dir_all(&o.work);
    let io = |source| Error::Write {
        path: o.work.clone(),
        source,
    };
    std::fs::create_dir_all(&o.work).map_err(io)?;
    // Absolute: `render` runs in `work`, and the cache folder must not move with it.
    let work = std::path::absolute(&o.work).map_err(io)?;
    let o = &CostOptions {
        work,
        render: o.render.clone(),
        scene: o.scene.clone(),
        ..*o
    };
    let scene = std::path::absolute(&o.scene).map_err(io)?;
    let scene_arg = scene.to_string_lossy().into_owned();
    let cache = o.work.join("shader-cache");
    // Warm the cache, so the comparison is of process and setup costs, not of compilation.
    run_render(o, &[&scene_arg, "-o", "warm-up.png"], &cache)?;
    let (mut process, mut batch) = (Vec::new(), Vec::new());
    for round in 0..o.rounds {
        let mut jobs = format!("scene = {:?}\n", scene_arg);
        for k in 0..o.images {
            let _ = write!(jobs, "[[jobs]]\noutput = \"batch-{round}-{k}.png\"\n");
        }
        let file = format!("jobs-{round}.toml");
        std::fs::write(o.work.join(&file), jobs).map_err(io)?;
        let (ms, _) = run_render(o, &["--batch", &file], &cache)?;
        log::info!("round {round}: batch of {} in {ms:.0} ms", o.images);
        batch.push(ms / o.images.max(1) as f64);
        for k in 0..o.images {
            let out = format!("process-{round}-{k}.png");
            let (ms, _) = run_render(o, &[&scene_arg, "-o", &out], &cache)?;
            log::info!("round {round}: process {k} in {ms:.0} ms");
            process.push(ms);
        }
    }
    let (mut cold, mut warm, mut cold_ms, mut warm_ms) = (vec![], vec![], vec![], vec![]);
    for round in 0..o.rounds {
        let fresh = o.work.join(format!("cold-cache-{round}"));
        for (frames, wall) in [(&mut cold, &mut cold_ms), (&mut warm, &mut warm_ms)] {
            let (ms, first) = run_render(o, &[&scene_arg, "-o", "cache.png"], &fresh)?;
            log::info!("round {round}: first frame {first:?} ms, process {ms:.0} ms");
            frames.push(first.unwrap_or(f64::NAN));
            wall.push(ms);
        }
    }
    Ok(Cost {
        images: o.images,
        rounds: o.rounds,
        process_ms: Spread::of(&process),
        batch_ms: Spread::of(&batch),
        first_frame_cold_ms: Spread::of(&cold),
        first_frame_warm_ms: Spread::of(&warm),
        process_cold_ms: Spread::of(&cold_ms),
        process_warm_ms: Spread::of(&warm_ms),
    })
}

impl Cost {
    /// The BENCHMARKS.md section; `setup` says what was rendered, on what.
    pub fn markdown(&self, setup: &str) -> String {
        let row = |s: &Spread| format!("{:.0} ms | {:.0}–{:.0} ms", s.median, s.p25, s.p75);
        let mut s = String::from("## Batch rendering: many images in one process\n\n");
        let _ = writeln!(
            s,
            "Generated by `bench --batch-cost --report` ({setup}). The same image {n} times, \
             {r} rounds: one `render --batch` run with {n} jobs (its wall time ÷ {n}) against \
             {n} `render` processes, alternating, Mesa's shader cache warm for both. A batch \
             keeps one Vulkan instance and device, and one renderer (meshes uploaded, pipelines \
             compiled) for every image of the same scene and size.\n",
            n = self.images,
            r = self.rounds
        );
        let _ = writeln!(s, "| per image | median | quartiles |\n|---|---:|---:|");
        let _ = writeln!(
            s,
            "| one `render` process per image | {} |",
            row(&self.process_ms)
        );
        let _ = writeln!(s, "| `render --batch` | {} |", row(&self.batch_ms));
        let _ = writeln!(
            s,
            "\nPer image, the batch costs **{:.2}×** what a process per image does \
             (a process per image costs {:.1}× a batched one).\n",
            self.batch_ms.median / self.process_ms.median,
            self.process_ms.median / self.batch_ms.median
        );
        let _ = writeln!(
            s,
            "**Shader cache.** lavapipe compiles shaders at the first draw and keeps them in \
             Mesa's on-disk cache (README: *Keeping the shader cache warm*). One process, \
             {} runs each:\n",
            self.rounds
        );
        let _ = writeln!(
            s,
            "| shader cache | first frame | whole process |\n|---|---:|---:|"
        );
        for (name, frame, wall) in [
            (
                "cold (empty `MESA_SHADER_CACHE_DIR`)",
                &self.first_frame_cold_ms,
                &self.process_cold_ms,
            ),
            (
                "warm (the same folder, second run)",
                &self.first_frame_warm_ms,
                &self.process_warm_ms,
            ),
        ] {
            let _ = writeln!(
                s,
                "| {name} | {:.0} ms | {:.0} ms |",
                frame.median, wall.median
            );
        }
        // The cost model for sizing an array, from the medians above: a task pays a process's
        // start-up once, then the batch's cost per image.
        let (per_image, per_process) = (self.batch_ms.median, self.process_ms.median);
        let startup = per_process - per_image;
        let compile = self.first_frame_cold_ms.median - self.first_frame_warm_ms.median;
        let images_for_tenth = (startup / (0.1 * per_image)).ceil();
        let _ = writeln!(
            s,
            "\n**Sizing an array** (`render --batch --shard`; from the medians above). A task of k \
             images of one scene costs about {startup:.0} ms of start-up (a process per image \
             less a batched image: the process, the Vulkan device, the scene and pipelines) plus \
             k × {per_image:.0} ms; a node whose shader cache is cold adds {compile:.0} ms \
             (cold less warm first frame) once per kind of scene and mode, then keeps it (README: \
             *Keeping the shader cache warm*). Start-up stays under a tenth of a task from \
             {images_for_tenth:.0} images a task; with fewer, start-up is a growing share, and \
             fewer, longer tasks waste less of the cluster. The scheduler's own delay per task \
             comes on top, and is the cluster's."
        );
        s
    }
}

/// Rounds of `--batch-cost`: each a batch run and as many single-image processes.
pub const BATCH_COST_ROUNDS: usize = 5;

/// What `bench --batch-cost` is asked for: the device (by name; no validation, whose cost would
/// be measured too), the images per batch and processes per round, the scratch folder's parent,
/// and whether to write assets/bench/batch.md and its section of BENCHMARKS.md.
pub struct Options {
    pub device: Option<String>,
    pub images: usize,
    pub out: PathBuf,
    pub report: bool,
}

/// `bench --batch-cost`: measures and prints the table; with `report` writes it into
/// assets/bench/batch.md and BENCHMARKS.md.
pub fn run_batch_cost(o: &Options) -> Result<()> {
    let exe = std::env::current_exe().context("cannot find this executable's folder")?;
    let render = exe.with_file_name(format!("render{}", std::env::consts::EXE_SUFFIX));
    if !render.is_file() {
        bail!(
            "{} not found: build it beside bench first (cargo build --release)",
            render.display()
        );
    }
    let ctx = Context::new(&ContextOptions {
        device_name: o.device.clone(),
        ..ContextOptions::default()
    })?;
    let device = machine::driver_line(&ctx);
    drop(ctx);
    let root = project::root();
    let options = CostOptions {
        render,
        scene: root.join("assets/scenes/default.toml"),
        images: o.images.max(1),
        rounds: BATCH_COST_ROUNDS,
        work: o.out.join("batch-cost"),
    };
    eprintln!(
        "{} images × {BATCH_COST_ROUNDS} rounds: render --batch against a process per image, on {device}",
        options.images
    );
    let cost = measure(&options)?;
    let setup = format!(
        "the default scene, 800×600 Phong, {} build; {device}, {} with {} threads",
        machine::build(),
        machine::cpu_model(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    let text = cost.markdown(&setup);
    console::out(&text)?;
    if o.report {
        let path = root.join("assets/bench/batch.md");
        vkshade::output::write_atomically(&path, text.as_bytes())?;
        eprintln!("wrote {}", path.display());
        splice_report_section("## Batch rendering: many images in one process", &text)?;
    }
    Ok(())
}
