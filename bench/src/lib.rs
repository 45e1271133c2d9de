//! `bench`: error against run time for every shading mode, measured side by side on one device.
//!
//! Sweeps geometry (an analytic sphere and torus at many tessellations, and real meshes) × light
//! count × resolution; for each case it times the floor (geometry only) and every mode in one
//! renderer, and compares each mode's float image with the f64 truth. Writes a CSV, a Markdown
//! table, error-against-time plots and error heat maps; `--report` also writes BENCHMARKS.md.

mod adaptive;
mod batch_cost;
pub mod case;
mod figures;
mod merge;
mod plot;
mod project;
mod report;
mod shard;
mod specialization;
pub mod stability;
mod steady;
mod sweep;
mod tables;
pub mod timing;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;

use vkshade::gpu::{Context, ContextOptions};

#[derive(Parser)]
#[command(
    version,
    about = "Benchmark: error against run time for flat, Gouraud, Phong, quadratic and adaptive shading",
    after_help = "Examples:\n  \
        bench --quick                 a small sweep (under a minute), checked for consistency\n  \
        bench                         the full sweep -> bench-out/\n  \
        bench --report                the full sweep, and BENCHMARKS.md with its figures in assets/bench/\n  \
        bench --shard 0/4 --out s0    a quarter of the sweep (then 1/4, 2/4, 3/4 anywhere alike)\n  \
        bench --merge s0 s1 s2 s3     the four shards' results as one run's -> bench-out/\n  \
        bench --stability             the stiff and extreme cases against the f64 reference -> STABILITY.md\n  \
        bench --batch-cost --report   render --batch against a process per image -> assets/bench/batch.md\n  \
        bench --specialization        specialised against generic pipelines, 1920x1080 -> bench-out/specialization.md\n  \
        bench --scene S.toml --frames 50   steady-state timing of one scene (the peers' JSON fields)"
)]
struct Args {
    /// A small sweep that finishes in under a minute (used by CI).
    #[arg(long)]
    quick: bool,
    /// Output folder for the CSV, table, plots and heat maps (with --shard, for the shard's
    /// record, shard.toml).
    #[arg(long, default_value = "bench-out")]
    out: PathBuf,
    /// Run share I (0-based) of N of the sweep: its units (cases, anti-aliasing settings, the
    /// specialisation comparison) k with k mod N = I. Writes <out>/shard.toml (and the heat
    /// maps where its share has their case); `bench --merge` builds the outputs from all N.
    #[arg(
        long,
        value_name = "I/N",
        conflicts_with_all = ["merge", "report", "stability", "batch_cost", "specialization", "adaptive", "scene"]
    )]
    shard: Option<vkshade::batch::Shard>,
    /// Instead of the sweep: merge the folders of every shard of one `bench --shard I/N` run
    /// into --out: the same CSV, tables and plots (and with --report BENCHMARKS.md) as one
    /// process writes. Refuses shards of different sweeps or machines.
    #[arg(
        long,
        value_name = "DIR",
        num_args = 1..,
        conflicts_with_all = ["quick", "frames", "segments", "torus", "no_torus", "lights", "size", "no_meshes", "no_aa", "no_depth_prepass", "adaptive_tolerance", "validate", "device", "stability", "batch_cost", "specialization", "adaptive", "scene"]
    )]
    merge: Option<Vec<PathBuf>>,
    /// Also write BENCHMARKS.md (project root) and copy its figures into assets/bench/.
    #[arg(long)]
    report: bool,
    /// Instead of the sweep: run the numerical-stability cases in every mode and write
    /// STABILITY.md (project root) with each case's max error against the f64 reference.
    #[arg(long)]
    stability: bool,
    /// Timed frames per program and case (after warm-up); with --specialization, timed rounds
    /// (default 40, after 5 warm-up rounds).
    #[arg(long)]
    frames: Option<usize>,
    /// Sphere tessellations to sweep (segments), replacing the default list, e.g. 16,64,256.
    #[arg(long, value_delimiter = ',')]
    segments: Option<Vec<u32>>,
    /// Torus tessellations to sweep (segments), replacing the default list, e.g. 8,32.
    #[arg(long, value_delimiter = ',')]
    torus: Option<Vec<u32>>,
    /// Leave out the torus.
    #[arg(long)]
    no_torus: bool,
    /// Light counts to sweep, replacing the default list, e.g. 1,8.
    #[arg(long, value_delimiter = ',')]
    lights: Option<Vec<usize>>,
    /// Resolutions to sweep, replacing the default list, e.g. 512x512,1920x1080 (the
    /// specialisation comparison runs at the last).
    #[arg(long, value_delimiter = ',', value_parser = sweep::parse_size)]
    size: Option<Vec<(u32, u32)>>,
    /// Instead of the sweep: the adaptive mode against Gouraud and Phong, every mode timed side
    /// by side, on the sphere sweep and the meshes at 1920x1080 (--size), 1, 8 and 64 lights
    /// (--lights): its targets, predicted against measured error, its error-against-time curve
    /// and promotion maps. Writes <out>/adaptive.md; with --report, also assets/bench/adaptive.md
    /// (BENCHMARKS.md includes it)
    #[arg(long)]
    adaptive: bool,
    /// Shade Phong and quadratic without their depth pre-pass.
    #[arg(long)]
    no_depth_prepass: bool,
    /// The adaptive mode's tolerance in 8-bit steps (0 to 255) [default: 1]
    #[arg(
        long,
        value_name = "STEPS",
        allow_negative_numbers = true,
        value_parser = vkshade::shading::parse_tolerance
    )]
    adaptive_tolerance: Option<f64>,
    /// Leave out the meshes (teapot, bunny).
    #[arg(long)]
    no_meshes: bool,
    /// Leave out the anti-aliasing cases.
    #[arg(long)]
    no_aa: bool,
    /// Run under the validation layer (slower; timings then mean little).
    #[arg(long)]
    validate: bool,
    /// Use the first Vulkan device whose name contains this.
    #[arg(long)]
    device: Option<String>,
    /// Instead of the sweep: time `render --batch` against one `render` process per image,
    /// and the first frame with Mesa's shader cache cold and warm. With --report, also write
    /// assets/bench/batch.md (BENCHMARKS.md includes it).
    #[arg(long)]
    batch_cost: bool,
    /// With --batch-cost: images per batch, and processes per round.
    #[arg(long, default_value_t = 16)]
    images: usize,
    /// Instead of the sweep: only the specialised-against-generic comparison (the four scenes,
    /// every mode) at the last --size (default 1920x1080), with the floor in the same rounds.
    /// Writes <out>/specialization.md; with --report, also assets/bench/specialization.md
    /// (BENCHMARKS.md includes it).
    #[arg(long)]
    specialization: bool,
    /// Instead of the sweep: steady-state timing of this scene file in one process (load,
    /// context, renderer, a first frame, then --frames frames, default 50), printed as one JSON
    /// line with the wgpu peer's field names.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// With --scene: the shading mode to time (default: the scene's).
    #[arg(long, value_parser = parse_mode)]
    mode: Option<vkshade::shading::ShadingMode>,
    /// With --scene: parse the scene's OBJ files, neither reading nor writing the mesh cache
    /// (as render's --no-cache).
    #[arg(long)]
    no_cache: bool,
}

fn parse_mode(name: &str) -> Result<vkshade::shading::ShadingMode, String> {
    vkshade::shading::ShadingMode::from_name(name).ok_or_else(|| {
        format!(
            "unknown mode {name:?}: use one of {}",
            vkshade::shading::ShadingMode::names()
        )
    })
}

/// One of the modes the flags ask for: the stability cases, the batch cost, the specialisation
/// comparison, or the sweep.
fn run(args: &Args) -> Result<()> {
    if let Some(scene) = &args.scene {
        steady::run_steady(args, scene)
    } else if args.stability {
        report::run_stability(args)
    } else if args.batch_cost {
        batch_cost::run_batch_cost(args)
    } else if args.specialization {
        specialization::run_specialization(args)
    } else if args.adaptive {
        adaptive::run_adaptive(args)
    } else {
        sweep::run(args)
    }
}

/// `bench` as its command line asks; the binary is this.
pub fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of standard output went away (`bench | head`): stop quietly.
        Err(e)
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) =>
        {
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Results on standard output; a failure to write them (a closed pipe, a full device) is an
/// error, not a panic as `println!`'s.
fn out(text: &str) -> Result<()> {
    use anyhow::Context as _;
    use std::io::Write as _;
    writeln!(std::io::stdout(), "{text}").context("cannot write to standard output")
}

/// A progress line for logs, where the progress bar is hidden (not a terminal).
fn note(line: &str) {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        eprintln!("{line}");
    }
}

fn ctx_line(driver: &str, info: &str) -> String {
    format!("{driver}, {info}")
}

/// The Vulkan context the command line asks for (device, validation).
fn context(args: &Args) -> Result<Context> {
    let options = ContextOptions {
        validate: args.validate,
        device_name: args.device.clone(),
        gpu_assisted: false,
    }
    .validate_from_env();
    Ok(Context::new(&options)?)
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

impl Args {
    /// The adaptive mode's tolerance for every case, in 8-bit steps.
    fn adaptive_tolerance(&self) -> f64 {
        self.adaptive_tolerance
            .unwrap_or(vkshade::shading::DEFAULT_ADAPTIVE_TOLERANCE)
    }
}
