//! `bench`'s command line: its flags (clap, with those it shares with `render` flattened in
//! from `vkshade::cli`), the plain options each run takes from them, and which run they ask
//! for. The only module that knows the flags: every other takes a plain struct.

use std::path::PathBuf;

use anyhow::Result;
use clap::Parser;

use vkshade::cli::RendererArgs;
use vkshade::shading::ShadingMode;

use crate::sweep::SweepSpec;
use crate::{adaptive, batch_cost, merge, specialization, stability, steady};

#[derive(Parser)]
#[command(
    // `bench --version` names the project, as `render --version` does.
    name = "vkshade",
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
        bench --scene S.toml --frames 50   steady-state timing of one scene (the peers' JSON fields)",
    // The shared flags' help as the bench's runs read them.
    mut_arg("validate", |a| a.help("Run under the validation layer (slower; timings then mean little)")),
    mut_arg("device", |a| a.help("Use the first Vulkan device whose name contains this")),
    mut_arg("no_depth_prepass", |a| a.help("Shade Phong and quadratic without their depth pre-pass")),
    mut_arg("adaptive_tolerance", |a| a.help("The adaptive mode's tolerance in 8-bit steps (0 to 255) [default: 1]")),
    mut_arg("no_cache", |a| a.help("With --scene: parse the scene's OBJ files, neither reading nor writing the mesh cache (as render's --no-cache)"))
)]
pub struct Args {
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
    #[arg(long, value_delimiter = ',', value_parser = parse_size)]
    size: Option<Vec<(u32, u32)>>,
    /// Instead of the sweep: the adaptive mode against Gouraud and Phong, every mode timed side
    /// by side, on the sphere sweep and the meshes at 1920x1080 (--size), 1, 8 and 64 lights
    /// (--lights): its targets, predicted against measured error, its error-against-time curve
    /// and promotion maps. Writes <out>/adaptive.md; with --report, also assets/bench/adaptive.md
    /// (BENCHMARKS.md includes it)
    #[arg(long)]
    adaptive: bool,
    // --no-depth-prepass, --adaptive-tolerance, --validate, --device and --no-cache, as
    // `render` takes them (their help worded for the bench above).
    #[command(flatten)]
    renderer: RendererArgs,
    /// Leave out the meshes (teapot, bunny).
    #[arg(long)]
    no_meshes: bool,
    /// Leave out the anti-aliasing cases.
    #[arg(long)]
    no_aa: bool,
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
    mode: Option<ShadingMode>,
}

fn parse_mode(name: &str) -> Result<ShadingMode, String> {
    ShadingMode::from_name(name)
        .ok_or_else(|| format!("unknown mode {name:?}: use one of {}", ShadingMode::names()))
}

fn parse_size(text: &str) -> std::result::Result<(u32, u32), String> {
    let (w, h) = text
        .split_once('x')
        .ok_or_else(|| format!("{text:?}: write WIDTHxHEIGHT, e.g. 512x512"))?;
    let parse = |v: &str| {
        v.parse::<u32>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| format!("{text:?}: sizes are positive integers"))
    };
    Ok((parse(w)?, parse(h)?))
}

impl Args {
    /// The flags that define a sweep, as every shard records them.
    fn sweep_spec(&self) -> SweepSpec {
        SweepSpec {
            quick: self.quick,
            frames: self.frames,
            segments: self.segments.clone(),
            torus: self.torus.clone(),
            no_torus: self.no_torus,
            lights: self.lights.clone(),
            size: self.size.clone(),
            no_meshes: self.no_meshes,
            no_aa: self.no_aa,
            no_depth_prepass: self.renderer.no_depth_prepass,
            // The adaptive mode's tolerance for every case, in 8-bit steps.
            adaptive_tolerance: self
                .renderer
                .adaptive_tolerance
                .unwrap_or(vkshade::shading::DEFAULT_ADAPTIVE_TOLERANCE),
        }
    }
}

/// The run the flags ask for: one scene's steady state, the stability cases, the batch cost,
/// the specialisation comparison, the adaptive comparison, or the sweep (whole, a share, or the
/// merge of shares).
pub fn run(args: &Args) -> Result<()> {
    let context = args.renderer.context_options();
    if let Some(scene) = &args.scene {
        steady::run_steady(&steady::Options {
            scene: scene.clone(),
            frames: args.frames,
            mode: args.mode,
            no_cache: args.renderer.no_cache,
            depth_prepass: args.renderer.depth_prepass(),
            context,
        })
    } else if args.stability {
        stability::run_report(&context)
    } else if args.batch_cost {
        batch_cost::run_batch_cost(&batch_cost::Options {
            device: args.renderer.device.clone(),
            images: args.images,
            out: args.out.clone(),
            report: args.report,
        })
    } else if args.specialization {
        specialization::run_specialization(&args.sweep_spec(), &context, &args.out, args.report)
    } else if args.adaptive {
        adaptive::run_adaptive(&args.sweep_spec(), &context, &args.out, args.report)
    } else if let Some(dirs) = &args.merge {
        merge::merge(dirs, &args.out, args.report)
    } else {
        merge::run_sweep(
            &context,
            &args.sweep_spec(),
            args.shard,
            &args.out,
            args.report,
        )
    }
}
