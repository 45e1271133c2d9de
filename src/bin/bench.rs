//! `bench`: error against run time for every shading mode, measured side by side on one device.
//!
//! Sweeps geometry (an analytic sphere and torus at many tessellations, and real meshes) × light
//! count × resolution; for each case it times the floor (geometry only) and the four modes in one
//! renderer, and compares each mode's float image with the f64 truth. Writes a CSV, a Markdown
//! table, error-against-time plots and error heat maps; `--report` also writes BENCHMARKS.md.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context as _, Result};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};

use vkshade::antialias::{Antialias, Filter};
use vkshade::bench::{self, Case, CaseResult, Geometry, RunOptions};
use vkshade::gpu::{msaa_sample_counts, Context, ContextOptions};
use vkshade::metrics;
use vkshade::output;
use vkshade::plot::{Plot, Point, Series};
use vkshade::reference::Truth;
use vkshade::shading::ShadingMode;

#[derive(Parser)]
#[command(
    version,
    about = "Benchmark: error against run time for flat, Gouraud, Phong and quadratic shading",
    after_help = "Examples:\n  \
        bench --quick                 a small sweep (under a minute), checked for consistency\n  \
        bench                         the full sweep -> bench-out/\n  \
        bench --report                the full sweep, and BENCHMARKS.md with its figures in assets/bench/\n  \
        bench --stability             the stiff and extreme cases against the f64 reference -> STABILITY.md\n  \
        bench --batch-cost --report   render --batch against a process per image -> assets/bench/batch.md\n  \
        bench --specialization        specialised against generic pipelines, 1920x1080 -> bench-out/specialization.md"
)]
struct Args {
    /// A small sweep that finishes in under a minute (used by CI).
    #[arg(long)]
    quick: bool,
    /// Output folder for the CSV, table, plots and heat maps.
    #[arg(long, default_value = "bench-out")]
    out: PathBuf,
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
    /// Shade Phong and quadratic without their depth pre-pass.
    #[arg(long)]
    no_depth_prepass: bool,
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
}

struct Sweep {
    segments: Vec<u32>,
    tori: Vec<u32>,
    meshes: Vec<(&'static str, &'static str)>,
    lights: Vec<usize>,
    resolutions: Vec<(u32, u32)>,
    run: RunOptions,
    /// Warm-up and timed rounds of the specialisation comparison (at the last resolution).
    special: RunOptions,
    truth_samples: u32,
    /// The anti-aliasing axis: these settings, on `aa_geometries`, at the first light count
    /// and resolution, beside the same case without anti-aliasing.
    aa: Vec<Antialias>,
    aa_geometries: Vec<Geometry>,
}

fn msaa(n: u32) -> Antialias {
    Antialias {
        msaa: n,
        ..Antialias::default()
    }
}

fn supersample(k: u32, filter: Filter) -> Antialias {
    Antialias {
        supersample: k,
        filter,
        ..Antialias::default()
    }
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

fn sweep(args: &Args) -> Sweep {
    let mut sweep = default_sweep(args);
    if let Some(s) = &args.segments {
        sweep.segments = s.clone();
    }
    if let Some(t) = &args.torus {
        sweep.tori = t.clone();
    }
    if args.no_torus {
        sweep.tori.clear();
    }
    if let Some(l) = &args.lights {
        sweep.lights = l.clone();
    }
    if let Some(r) = &args.size {
        sweep.resolutions = r.clone();
    }
    if args.no_meshes {
        sweep.meshes.clear();
    }
    // A fine sphere, so its silhouette error is aliasing more than tessellation, and in the full
    // sweep a torus too (inner silhouettes), each as tessellated in the sweep where it is.
    let finest = |list: &[u32], cap: u32| list.iter().copied().filter(|&n| n <= cap).max();
    sweep.aa_geometries = finest(&sweep.segments, 256)
        .map(|segments| Geometry::Sphere { segments })
        .into_iter()
        .chain(
            finest(&sweep.tori, 64)
                .filter(|_| !args.quick)
                .map(|segments| Geometry::Torus { segments }),
        )
        .collect();
    if args.no_aa {
        sweep.aa.clear();
    }
    if sweep.aa.is_empty() {
        sweep.aa_geometries.clear();
    }
    sweep
}

fn default_sweep(args: &Args) -> Sweep {
    if args.quick {
        Sweep {
            segments: vec![8, 32, 128],
            tori: vec![16],
            meshes: vec![],
            lights: vec![1, 4],
            resolutions: vec![(192, 192)],
            run: RunOptions {
                warmup: 1,
                frames: args.frames.unwrap_or(5),
                depth_prepass: !args.no_depth_prepass,
            },
            special: RunOptions {
                warmup: 1,
                frames: args.frames.unwrap_or(5),
                depth_prepass: !args.no_depth_prepass,
            },
            truth_samples: 4,
            aa: vec![msaa(4), supersample(2, Filter::Box)],
            aa_geometries: Vec::new(),
        }
    } else {
        Sweep {
            segments: vec![8, 16, 32, 64, 128, 256, 512, 1024],
            tori: vec![8, 16, 32, 64, 128],
            meshes: vec![("teapot", "teapot.obj"), ("bunny", "stanford-bunny.obj")],
            lights: vec![1, 4, 8, 16, 64],
            resolutions: vec![(512, 512), (1920, 1080)],
            run: RunOptions {
                warmup: 3,
                frames: args.frames.unwrap_or(15),
                depth_prepass: !args.no_depth_prepass,
            },
            special: RunOptions {
                warmup: 5,
                frames: args.frames.unwrap_or(40),
                depth_prepass: !args.no_depth_prepass,
            },
            truth_samples: 4,
            aa: vec![
                msaa(4),
                supersample(2, Filter::Box),
                supersample(2, Filter::Tent),
                supersample(4, Filter::Box),
                Antialias {
                    msaa: 4,
                    supersample: 2,
                    filter: Filter::Box,
                },
            ],
            aa_geometries: Vec::new(),
        }
    }
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<()> {
    if args.stability {
        return run_stability(args);
    }
    if args.batch_cost {
        return run_batch_cost(args);
    }
    if args.specialization {
        return run_specialization(args);
    }
    let sweep = sweep(args);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut geometries: Vec<Geometry> = sweep
        .segments
        .iter()
        .map(|&segments| Geometry::Sphere { segments })
        .chain(
            sweep
                .tori
                .iter()
                .map(|&segments| Geometry::Torus { segments }),
        )
        .collect();
    // The project's own copies (a clone is complete); a missing one is an error, not a skip.
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models");
    for (name, file) in &sweep.meshes {
        geometries.push(Geometry::load(name, &models.join(file))?);
    }
    let mut cases = Vec::new();
    for &(width, height) in &sweep.resolutions {
        for &lights in &sweep.lights {
            for geometry in &geometries {
                cases.push(Case {
                    geometry: geometry.clone(),
                    lights,
                    width,
                    height,
                    antialias: Antialias::default(),
                });
            }
        }
    }

    if cases.is_empty() {
        bail!("the sweep is empty: give at least one of --segments or a mesh, and --lights and --size");
    }
    let ctx = context(args)?;
    let (driver, driver_info) = ctx.driver_info();
    eprintln!(
        "device: {} ({driver}, {driver_info}); {} cases",
        ctx.device_name(),
        cases.len()
    );

    let progress = ProgressBar::new(cases.len() as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed_precise} eta {eta} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // The sphere's and torus's truth is the exact surface: one per (shape, lights, resolution),
    // whatever the tessellation.
    let mut analytic_truths: HashMap<(&str, usize, u32, u32), Truth> = HashMap::new();
    let mut results = Vec::new();
    let mut heat_case = None;
    for case in &cases {
        progress.set_message(format!(
            "{} L{} {}x{}",
            case.geometry.name(),
            case.lights,
            case.width,
            case.height
        ));
        let mesh_truth;
        let truth = match case.geometry.analytic() {
            Some(shape) => &*analytic_truths
                .entry((shape, case.lights, case.width, case.height))
                .or_insert_with(|| bench::truth(case, sweep.truth_samples)),
            None => {
                mesh_truth = bench::truth(case, sweep.truth_samples);
                &mesh_truth
            }
        };
        let (result, images) = bench::run_case(&ctx, case, truth, &sweep.run)?;
        note(&format!(
            "case {}/{}: {} L{} {}x{}",
            results.len() + 1,
            cases.len(),
            case.geometry.name(),
            case.lights,
            case.width,
            case.height
        ));
        // Heat maps of one telling case: a coarse sphere, several lights, the first resolution.
        let telling = matches!(case.geometry, Geometry::Sphere { segments } if Some(&segments) == sweep.segments.get(1).or(sweep.segments.first()))
            && case.lights == *sweep.lights.last().unwrap_or(&1)
            && sweep.resolutions.first() == Some(&(case.width, case.height));
        if telling {
            heat_case = Some((case.clone(), truth.to_frame(), images));
        }
        results.push(result);
        progress.inc(1);
    }
    progress.finish_and_clear();

    // The anti-aliasing axis, each setting beside the same case without it.
    let offered = msaa_sample_counts(&ctx);
    let mut aa_results: Vec<CaseResult> = Vec::new();
    for geometry in &sweep.aa_geometries {
        let (Some(&lights), Some(&(width, height))) =
            (sweep.lights.first(), sweep.resolutions.first())
        else {
            break;
        };
        let base = Case {
            geometry: geometry.clone(),
            lights,
            width,
            height,
            antialias: Antialias::default(),
        };
        let mesh_truth;
        let truth = match geometry.analytic() {
            Some(shape) => &*analytic_truths
                .entry((shape, lights, width, height))
                .or_insert_with(|| bench::truth(&base, sweep.truth_samples)),
            None => {
                mesh_truth = bench::truth(&base, sweep.truth_samples);
                &mesh_truth
            }
        };
        let same = |r: &&CaseResult| {
            r.case.geometry.name() == base.geometry.name()
                && (r.case.lights, r.case.width, r.case.height) == (lights, width, height)
        };
        let plain = match results.iter().find(same) {
            Some(r) => r.clone(),
            None => bench::run_case(&ctx, &base, truth, &sweep.run)?.0,
        };
        aa_results.push(plain);
        for &antialias in &sweep.aa {
            if !offered.contains(&antialias.msaa) {
                eprintln!(
                    "SKIPPED {}: this device offers {offered:?} samples per pixel",
                    antialias.label()
                );
                continue;
            }
            let case = Case {
                antialias,
                ..base.clone()
            };
            note(&format!(
                "anti-aliasing: {} {}",
                geometry.name(),
                antialias.label()
            ));
            aa_results.push(bench::run_case(&ctx, &case, truth, &sweep.run)?.0);
        }
    }

    check_consistency(&results)?;
    check_antialiasing(&aa_results)?;
    let csv = args.out.join("results.csv");
    let all: Vec<CaseResult> = results
        .iter()
        .chain(
            aa_results
                .iter()
                .filter(|r| r.case.antialias != Antialias::default()),
        )
        .cloned()
        .collect();
    output::write_atomically(&csv, &to_csv(&all)?)?;
    let table = to_markdown(&results);
    output::write_atomically(&args.out.join("results.md"), table.as_bytes())?;
    let aa_table = antialias_markdown(&aa_results);
    output::write_atomically(&args.out.join("antialias.md"), aa_table.as_bytes())?;
    // Specialised against generic pipelines, side by side, at the sweep's last resolution: the
    // same table as --specialization.
    let special_table = specialization_table(&ctx, &sweep, &ctx_line(&driver, &driver_info))?;
    output::write_atomically(
        &args.out.join("specialization.md"),
        special_table.as_bytes(),
    )?;

    let report = ctx.validation_report();
    if !report.is_clean() {
        bail!("validation layer: {}", report.messages.join("\n"));
    }
    drop(ctx);

    let mut figures = Vec::new();
    for &(w, h) in &sweep.resolutions {
        for &lights in &sweep.lights {
            let stem = format!("error-vs-time-L{lights}-{w}x{h}");
            let plot = error_plot(&results, lights, w, h);
            plot.write(
                &args.out.join(format!("{stem}.svg")),
                &args.out.join(format!("{stem}.png")),
            )?;
            figures.push(stem);
        }
    }
    let mut aa_figures = Vec::new();
    for geometry in &sweep.aa_geometries {
        let stem = format!("silhouette-vs-time-{}", geometry.name());
        let plot = antialias_plot(&aa_results, &geometry.name());
        if plot.series.iter().all(|s| s.points.is_empty()) {
            continue;
        }
        plot.write(
            &args.out.join(format!("{stem}.svg")),
            &args.out.join(format!("{stem}.png")),
        )?;
        aa_figures.push(stem);
    }
    if let Some((case, truth_frame, images)) = &heat_case {
        for (mode, frame) in &images.frames {
            let path = args
                .out
                .join(format!("heat-{}-{}.png", case.geometry.name(), mode.name()));
            output::write_png(&path, &output::heat_map(frame, truth_frame, 8.0 / 255.0))?;
            output::write_png(
                &args.out.join(format!(
                    "render-{}-{}.png",
                    case.geometry.name(),
                    mode.name()
                )),
                &output::to_rgb8(frame),
            )?;
        }
        output::write_png(
            &args
                .out
                .join(format!("render-{}-truth.png", case.geometry.name())),
            &output::to_rgb8(truth_frame),
        )?;
    }
    println!("{table}\n{aa_table}\n{special_table}");
    println!(
        "wrote {} and plots, heat maps in {}",
        csv.display(),
        args.out.display()
    );
    if args.report {
        write_report(
            &results,
            &special_table,
            (&aa_table, &aa_figures),
            &figures,
            heat_case.as_ref().map(|(c, _, _)| c.geometry.name()),
            &args.out,
            &ctx_line(&driver, &driver_info),
        )?;
    }
    Ok(())
}

/// A progress line for logs, where the progress bar is hidden (not a terminal).
fn note(line: &str) {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        eprintln!("{line}");
    }
}

/// The per-frame target of the specialisation issue, on the one-light scenes.
const SPEEDUP_TARGET: f64 = 1.5;

/// The specialisation comparison at the sweep's last resolution: every scene of
/// `bench::specialization_scenes`, every mode and variant, with the floor; fails where a
/// variant's image differs from generic's by more than 1/255. Returns the Markdown that
/// `--specialization` and the full sweep both write.
fn specialization_table(ctx: &Context, sweep: &Sweep, device: &str) -> Result<String> {
    let &(w, h) = sweep.resolutions.last().unwrap_or(&(1920, 1080));
    let variants = bench::specialization_variants();
    let scenes = bench::specialization_scenes(w, h);
    let mut rows = Vec::new();
    for (i, (name, scene)) in scenes.iter().enumerate() {
        eprintln!("specialisation {}/{}: {name}", i + 1, scenes.len());
        rows.extend(bench::compare_specialization(
            ctx,
            name,
            scene,
            &variants,
            &sweep.special,
        )?);
    }
    for r in &rows {
        for v in &r.variants {
            if v.max_difference > 1.0 / 255.0 {
                bail!(
                    "{} {}: {} and {} images differ by {}",
                    r.scene,
                    r.mode.name(),
                    v.label,
                    bench::BASELINE,
                    v.max_difference
                );
            }
        }
    }
    Ok(specialization_markdown(
        &rows,
        (w, h),
        &sweep.special,
        device,
    ))
}

fn specialization_markdown(
    rows: &[bench::SpecializationResult],
    (w, h): (u32, u32),
    run: &RunOptions,
    device: &str,
) -> String {
    let base = bench::BASELINE;
    let build = if cfg!(debug_assertions) {
        "debug build"
    } else {
        "release build"
    };
    let n = run.frames;
    let ci = match metrics::median_ci_rank(n) {
        Some(k) => format!(
            "here ranks {k} and {} of the {n} sorted speed-ups, coverage {:.1} %",
            n - k + 1,
            100.0 * metrics::median_ci_coverage(n, k)
        ),
        None => format!("none here: it needs 6 rounds, this run has {n}"),
    };
    let mut s = format!(
        "## Specialised against generic pipelines ({w}×{h}, sphere, 64 segments)\n\n\
         Generated by `bench --specialization --report` (the full sweep, `bench --report`, writes the \
         same table): {device}, {} with {} threads, {build}; {n} rounds after {} warm-up.\n\n\
         **Target**: the specialised pipeline at least {SPEEDUP_TARGET}× faster per frame on the \
         one-light scenes, and never slower.\n\n\
         Each scene and mode has one renderer per pipeline and one for the *floor* (the same geometry, \
         no lighting); a round renders each once, in an order rotated by one per round. *Frame*: \
         submit-to-fence wall time (including the copy to the readback buffer, the same for all); \
         *GPU*: timestamp time of the render pass alone; medians in ms, variant / {base} (/ floor). \
         *Speed-up*: {base}'s time over the variant's in the same round, median over the rounds, with \
         a distribution-free 95 % confidence interval ({ci}). *Ceiling*: {base}'s frame over the \
         floor's (both into the float target), the most any pipeline into that target could gain \
         over {base}. *specialised, 8-bit target* is what `render -o OUT.png` runs: the specialised \
         pipelines into the 8-bit unorm target an 8-bit linear PNG needs (the floor and the other \
         variants render into the float target). *Verdict*: the median frame speed-up \
         against {SPEEDUP_TARGET}× (the target counts on the one-light scenes); *out of reach*: the \
         ceiling itself is below {SPEEDUP_TARGET}× for a pipeline into the float target; **slower**: the whole interval is below 1. \
         *First*: the first frame in ms (lavapipe compiles shaders at the first draw), variant / \
         {base}; *max diff.*: the largest channel difference from {base}'s image (the run fails \
         above 1/255).\n\n\
         | scene | mode | variant | frame ms | speed-up [95 % CI] | GPU ms | GPU speed-up [95 % CI] | ceiling | first ms | max diff. | verdict |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n",
        cpu_model(),
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        run.warmup
    );
    let speedup = |c: &metrics::MedianCi| {
        if c.lo.is_nan() {
            format!("{:.2} [–]", c.median)
        } else {
            format!("{:.2} [{:.2}, {:.2}]", c.median, c.lo, c.hi)
        }
    };
    let labels: Vec<&str> = rows
        .first()
        .map(|r| r.variants.iter().map(|v| v.label).collect())
        .unwrap_or_default();
    let mut summaries = Vec::new();
    for label in labels.iter().filter(|&&l| l != base) {
        let (mut met, mut misses, mut slower, mut one_light) = (0, Vec::new(), Vec::new(), 0);
        for r in rows {
            let Some(v) = r.variants.iter().find(|v| v.label == *label) else {
                continue;
            };
            let (g, c) = (r.baseline(), &v.speedup_frame);
            let reaches = c.median >= SPEEDUP_TARGET;
            let mut verdict = format!("{} {SPEEDUP_TARGET}×", if reaches { "≥" } else { "<" });
            // The ceiling bounds pipelines that write the baseline's (float) target.
            let bounded = v.options.target == g.options.target && r.ceiling() < SPEEDUP_TARGET;
            if bounded {
                verdict.push_str(", out of reach");
            }
            if c.hi < 1.0 {
                verdict.push_str(", **slower**");
                slower.push((r.scene.as_str(), r.mode.name().to_string()));
            } else if c.hi.is_nan() {
                verdict.push_str(", no CI");
            }
            if r.lights == 1 {
                one_light += 1;
                if reaches {
                    met += 1;
                } else {
                    let reach = if bounded { " (out of reach)" } else { "" };
                    misses.push((r.scene.as_str(), format!("{}{reach}", r.mode.name())));
                }
            }
            let _ = writeln!(
                s,
                "| {} | {} | {label} | {:.2} / {:.2} / {:.2} | {} | {:.2} / {:.2} | {} | {:.2} | {:.0} / {:.0} | {:.1e} | {verdict} |",
                r.scene,
                r.mode.name(),
                v.timing.frame_ms.median,
                g.timing.frame_ms.median,
                r.floor.frame_ms.median,
                speedup(c),
                v.timing.gpu_ms.median,
                g.timing.gpu_ms.median,
                speedup(&v.speedup_gpu),
                r.ceiling(),
                v.timing.first_frame_ms,
                g.timing.first_frame_ms,
                v.max_difference
            );
        }
        // " (scene: mode, mode; scene: mode)", rows of one scene being neighbours.
        let list = |items: &[(&str, String)]| {
            let mut text = String::new();
            for (i, (scene, what)) in items.iter().enumerate() {
                if i > 0 && items[i - 1].0 == *scene {
                    let _ = write!(text, ", {what}");
                } else {
                    let sep = if i == 0 { " (" } else { "; " };
                    let _ = write!(text, "{sep}{scene}: {what}");
                }
            }
            if !text.is_empty() {
                text.push(')');
            }
            text
        };
        summaries.push(format!(
            "**Verdict, {label}**: median frame speed-up ≥ {SPEEDUP_TARGET}× in {met} of {one_light} \
             one-light rows{}; significantly slower in {} of {} rows{}.",
            list(&misses),
            slower.len(),
            rows.len(),
            list(&slower)
        ));
    }
    let _ = writeln!(s, "\n{}", summaries.join("\n\n"));
    s
}

/// `bench --specialization`: only the specialisation comparison.
fn run_specialization(args: &Args) -> Result<()> {
    let sweep = sweep(args);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let ctx = context(args)?;
    let (driver, driver_info) = ctx.driver_info();
    let &(w, h) = sweep.resolutions.last().unwrap_or(&(1920, 1080));
    eprintln!(
        "device: {} ({driver}, {driver_info}); specialisation at {w}×{h}, {} rounds after {} warm-up",
        ctx.device_name(),
        sweep.special.frames,
        sweep.special.warmup
    );
    let table = specialization_table(&ctx, &sweep, &ctx_line(&driver, &driver_info))?;
    let report = ctx.validation_report();
    if !report.is_clean() {
        bail!("validation layer: {}", report.messages.join("\n"));
    }
    drop(ctx);
    println!("{table}");
    let path = args.out.join("specialization.md");
    output::write_atomically(&path, table.as_bytes())?;
    eprintln!("wrote {}", path.display());
    if args.report {
        write_specialization_report(&table)?;
        splice_report_section("## Specialised against generic pipelines", &table)?;
    }
    Ok(())
}

/// assets/bench/specialization.md, the section BENCHMARKS.md includes.
fn write_specialization_report(table: &str) -> Result<()> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/bench/specialization.md");
    output::write_atomically(&path, table.as_bytes())?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// `--specialization --report` and `--batch-cost --report`: put this run's section in place of
/// BENCHMARKS.md's section under `heading`, leaving the rest of the full sweep's report as it was.
fn splice_report_section(heading: &str, section: &str) -> Result<()> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("BENCHMARKS.md");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}: run `bench --report` first", path.display()))?;
    let Some(spliced) = replace_section(&text, heading, section) else {
        bail!(
            "{}: no \"{heading}\" section to replace: run `bench --report` to write the whole file",
            path.display()
        );
    };
    output::write_atomically(&path, spliced.as_bytes())?;
    eprintln!("replaced the \"{heading}\" section of {}", path.display());
    Ok(())
}

/// `text` with the section whose heading line starts with `heading` (up to the next `## `
/// heading, or the end) replaced by `section`; None where there is no such section.
fn replace_section(text: &str, heading: &str, section: &str) -> Option<String> {
    let start = if text.starts_with(heading) {
        0
    } else {
        text.find(&format!("\n{heading}"))? + 1
    };
    let after = start + heading.len();
    let end = text[after..]
        .find("\n## ")
        .map_or(text.len(), |i| after + i + 1);
    let rest = &text[end..];
    let gap = if rest.is_empty() { "\n" } else { "\n\n" };
    Some(format!(
        "{}{}{gap}{rest}",
        &text[..start],
        section.trim_end()
    ))
}

fn ctx_line(driver: &str, info: &str) -> String {
    format!("{driver}, {info}")
}

/// The checks `--quick` exists for: every number finite and the numbers agreeing with each
/// other. No timing thresholds: timings on shared machines are noise.
fn check_consistency(results: &[CaseResult]) -> Result<()> {
    for r in results {
        let name = format!(
            "{} L{} {}x{}",
            r.case.geometry.name(),
            r.case.lights,
            r.case.width,
            r.case.height
        );
        for m in &r.modes {
            let e = &m.errors.interior;
            let t = &m.timing;
            let finite = [
                e.rmse,
                e.max_abs,
                e.p99,
                m.errors.ssim,
                t.frame_ms.median,
                t.first_frame_ms,
                r.ratio_to_floor(m),
            ]
            .iter()
            .all(|x| x.is_finite());
            if !finite || m.non_finite > 0 {
                bail!("{name} {}: non-finite result: {m:?}", m.mode.name());
            }
            if e.pixels == 0 {
                bail!(
                    "{name} {}: no interior pixels: the object is not in view",
                    m.mode.name()
                );
            }
            if !(e.rmse <= e.max_abs + 1e-12 && e.p99 <= e.max_abs + 1e-12) {
                bail!(
                    "{name} {}: RMSE or p99 exceeds the max error: {e:?}",
                    m.mode.name()
                );
            }
            if !(0.0..=1.0).contains(&e.over_1_255) || e.over_8_255 > e.over_1_255 {
                bail!("{name} {}: inconsistent shares: {e:?}", m.mode.name());
            }
            if (e.psnr_db - (-20.0 * e.rmse.log10())).abs() > 1e-9 {
                bail!("{name} {}: PSNR does not match RMSE", m.mode.name());
            }
        }
    }
    // Phong's interior error falls with tessellation (deterministic: no timing involved).
    let phong_rmse = |segments: u32, lights: usize| {
        results.iter().find_map(|r| match r.case.geometry {
            Geometry::Sphere { segments: s } if s == segments && r.case.lights == lights => r
                .modes
                .iter()
                .find(|m| m.mode == ShadingMode::Phong)
                .map(|m| m.errors.interior.rmse),
            _ => None,
        })
    };
    let spheres: Vec<u32> = results
        .iter()
        .filter_map(|r| match r.case.geometry {
            Geometry::Sphere { segments } => Some(segments),
            _ => None,
        })
        .collect();
    if let (Some(&lo), Some(&hi)) = (spheres.iter().min(), spheres.iter().max()) {
        for lights in results.iter().map(|r| r.case.lights) {
            if let (Some(coarse), Some(fine)) = (phong_rmse(lo, lights), phong_rmse(hi, lights)) {
                if lo < hi && fine >= coarse {
                    bail!("Phong error does not fall with tessellation: {coarse} at {lo} vs {fine} at {hi} segments");
                }
            }
        }
    }
    Ok(())
}

/// Every anti-aliasing setting lowers every mode's silhouette error below the same case's
/// without it (deterministic: no timing involved).
fn check_antialiasing(aa_results: &[CaseResult]) -> Result<()> {
    for r in aa_results {
        let Some(plain) = aa_results.iter().find(|p| {
            p.case.antialias == Antialias::default()
                && p.case.geometry.name() == r.case.geometry.name()
        }) else {
            continue;
        };
        for m in &r.modes {
            let Some(p) = mode(plain, m.mode) else {
                continue;
            };
            let (with, without) = (m.errors.silhouette.rmse, p.errors.silhouette.rmse);
            if r.case.antialias != Antialias::default() && (with >= without || with.is_nan()) {
                bail!(
                    "{} {} {}: silhouette RMSE {with:.3e} is not below {without:.3e} without anti-aliasing",
                    r.case.geometry.name(),
                    r.case.antialias.label(),
                    m.mode.name()
                );
            }
        }
    }
    Ok(())
}

/// The anti-aliasing axis: per setting and mode, time and silhouette error beside the same
/// case without anti-aliasing.
fn antialias_markdown(aa_results: &[CaseResult]) -> String {
    if aa_results.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "| geometry | size | anti-aliasing | mode | frame ms | + downsample ms | × time without | silhouette RMSE | × silhouette RMSE without | interior RMSE |\n\
         |---|---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in aa_results {
        let plain = aa_results.iter().find(|p| {
            p.case.antialias == Antialias::default()
                && p.case.geometry.name() == r.case.geometry.name()
        });
        for m in &r.modes {
            let t = &m.timing;
            let total = t.frame_ms.median + t.downsample_ms.median;
            let (time_ratio, error_ratio) =
                plain
                    .and_then(|p| mode(p, m.mode))
                    .map_or((f64::NAN, f64::NAN), |p| {
                        (
                            total / (p.timing.frame_ms.median + p.timing.downsample_ms.median),
                            m.errors.silhouette.rmse / p.errors.silhouette.rmse,
                        )
                    });
            let _ = writeln!(
                s,
                "| {} | {}×{} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2e} | {:.2} | {:.2e} |",
                r.case.geometry.name(),
                r.case.width,
                r.case.height,
                r.case.antialias.label(),
                m.mode.name(),
                t.frame_ms.median,
                t.downsample_ms.median,
                time_ratio,
                m.errors.silhouette.rmse,
                error_ratio,
                m.errors.interior.rmse
            );
        }
    }
    s
}

/// Silhouette RMSE against frame time (with the downsampling), one curve per mode over the
/// anti-aliasing settings of one geometry.
fn antialias_plot(aa_results: &[CaseResult], geometry: &str) -> Plot {
    let series = MODE_COLORS
        .iter()
        .map(|&(mode, color)| Series {
            name: mode.name().into(),
            color,
            points: aa_results
                .iter()
                .filter(|r| r.case.geometry.name() == geometry)
                .filter_map(|r| {
                    let m = r.modes.iter().find(|m| m.mode == mode)?;
                    Some(Point {
                        x: m.timing.frame_ms.median + m.timing.downsample_ms.median,
                        y: m.errors.silhouette.rmse,
                        label: r.case.antialias.label(),
                    })
                })
                .collect(),
        })
        .collect();
    let (w, h) = aa_results
        .first()
        .map_or((0, 0), |r| (r.case.width, r.case.height));
    Plot {
        title: format!(
            "{geometry}, {w}x{h}: silhouette error against frame time (labels: anti-aliasing)"
        ),
        x_label: "median frame time + downsampling, ms".into(),
        y_label: "silhouette RMSE vs f64 truth".into(),
        series,
    }
}

/// One row of `results.csv`: a case and one program (the floor or a shading mode). The field
/// names are the header and their order the columns'; the error columns are empty on the
/// floor's rows.
#[derive(serde::Serialize)]
struct CsvRow {
    geometry: String,
    triangles: usize,
    lights: usize,
    width: u32,
    height: u32,
    antialias: String,
    program: &'static str,
    first_frame_ms: f64,
    frame_ms_median: f64,
    frame_ms_p25: f64,
    frame_ms_p75: f64,
    gpu_ms_median: f64,
    readback_ms_median: f64,
    downsample_ms_median: f64,
    png_ms_median: f64,
    ratio_to_floor: f64,
    interior_pixels: Option<usize>,
    interior_rmse: Option<f64>,
    interior_max: Option<f64>,
    interior_p99: Option<f64>,
    interior_psnr_db: Option<f64>,
    interior_over_1_255: Option<f64>,
    interior_over_8_255: Option<f64>,
    silhouette_pixels: Option<usize>,
    silhouette_rmse: Option<f64>,
    silhouette_max: Option<f64>,
    silhouette_p99: Option<f64>,
    silhouette_psnr_db: Option<f64>,
    silhouette_over_1_255: Option<f64>,
    silhouette_over_8_255: Option<f64>,
    ssim: Option<f64>,
    false_steps: Option<f64>,
    interior_rmse_8bit: Option<f64>,
    interior_max_8bit: Option<f64>,
    silhouette_rmse_8bit: Option<f64>,
    silhouette_max_8bit: Option<f64>,
    interior_quantisation_share: Option<f64>,
}

impl CsvRow {
    /// The case's columns and one program's timing; the error columns empty.
    fn timing(r: &CaseResult, program: &'static str, t: &bench::Timing, ratio: f64) -> CsvRow {
        CsvRow {
            geometry: r.case.geometry.name(),
            triangles: r.triangles,
            lights: r.case.lights,
            width: r.case.width,
            height: r.case.height,
            antialias: r.case.antialias.label(),
            program,
            first_frame_ms: t.first_frame_ms,
            frame_ms_median: t.frame_ms.median,
            frame_ms_p25: t.frame_ms.p25,
            frame_ms_p75: t.frame_ms.p75,
            gpu_ms_median: t.gpu_ms.median,
            readback_ms_median: t.readback_ms.median,
            downsample_ms_median: t.downsample_ms.median,
            png_ms_median: t.png_ms.median,
            ratio_to_floor: ratio,
            interior_pixels: None,
            interior_rmse: None,
            interior_max: None,
            interior_p99: None,
            interior_psnr_db: None,
            interior_over_1_255: None,
            interior_over_8_255: None,
            silhouette_pixels: None,
            silhouette_rmse: None,
            silhouette_max: None,
            silhouette_p99: None,
            silhouette_psnr_db: None,
            silhouette_over_1_255: None,
            silhouette_over_8_255: None,
            ssim: None,
            false_steps: None,
            interior_rmse_8bit: None,
            interior_max_8bit: None,
            silhouette_rmse_8bit: None,
            silhouette_max_8bit: None,
            interior_quantisation_share: None,
        }
    }

    fn mode(r: &CaseResult, m: &bench::ModeResult) -> CsvRow {
        let (i, s) = (&m.errors.interior, &m.errors.silhouette);
        CsvRow {
            interior_pixels: Some(i.pixels),
            interior_rmse: Some(i.rmse),
            interior_max: Some(i.max_abs),
            interior_p99: Some(i.p99),
            interior_psnr_db: Some(i.psnr_db),
            interior_over_1_255: Some(i.over_1_255),
            interior_over_8_255: Some(i.over_8_255),
            silhouette_pixels: Some(s.pixels),
            silhouette_rmse: Some(s.rmse),
            silhouette_max: Some(s.max_abs),
            silhouette_p99: Some(s.p99),
            silhouette_psnr_db: Some(s.psnr_db),
            silhouette_over_1_255: Some(s.over_1_255),
            silhouette_over_8_255: Some(s.over_8_255),
            ssim: Some(m.errors.ssim),
            false_steps: Some(m.errors.false_steps),
            interior_rmse_8bit: Some(m.errors_8bit.0.rmse),
            interior_max_8bit: Some(m.errors_8bit.0.max_abs),
            silhouette_rmse_8bit: Some(m.errors_8bit.1.rmse),
            silhouette_max_8bit: Some(m.errors_8bit.1.max_abs),
            interior_quantisation_share: Some(m.interior_quantisation_share()),
            ..CsvRow::timing(r, m.mode.name(), &m.timing, r.ratio_to_floor(m))
        }
    }
}

/// `results.csv`: per case, the floor's row and one row per mode.
fn to_csv(results: &[CaseResult]) -> Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for r in results {
        writer.serialize(CsvRow::timing(r, "floor", &r.floor, 1.0))?;
        for m in &r.modes {
            writer.serialize(CsvRow::mode(r, m))?;
        }
    }
    Ok(writer.into_inner().map_err(|e| e.into_error())?)
}

fn to_markdown(results: &[CaseResult]) -> String {
    let mut out = String::from(
        "| geometry | tris | lights | size | mode | frame ms (median [p25, p75]) | × floor | first frame ms | interior RMSE | interior max | p99 | > 1/255 | interior RMSE 8-bit | quant. share | silhouette RMSE | SSIM |\n\
         |---|---:|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in results {
        let size = format!("{}×{}", r.case.width, r.case.height);
        let f = &r.floor;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {size} | floor | {:.2} [{:.2}, {:.2}] | 1.00 | {:.1} | | | | | | | | |",
            r.case.geometry.name(),
            r.triangles,
            r.case.lights,
            f.frame_ms.median,
            f.frame_ms.p25,
            f.frame_ms.p75,
            f.first_frame_ms
        );
        for m in &r.modes {
            let (t, e) = (&m.timing, &m.errors);
            let _ = writeln!(
                out,
                "| {} | {} | {} | {size} | {} | {:.2} [{:.2}, {:.2}] | {:.2} | {:.1} | {:.2e} | {:.3} | {:.3} | {:.1}% | {:.2e} | {:.0}% | {:.2e} | {:.4} |",
                r.case.geometry.name(),
                r.triangles,
                r.case.lights,
                m.mode.name(),
                t.frame_ms.median,
                t.frame_ms.p25,
                t.frame_ms.p75,
                r.ratio_to_floor(m),
                t.first_frame_ms,
                e.interior.rmse,
                e.interior.max_abs,
                e.interior.p99,
                100.0 * e.interior.over_1_255,
                m.errors_8bit.0.rmse,
                100.0 * m.interior_quantisation_share(),
                e.silhouette.rmse,
                e.ssim
            );
        }
    }
    out
}

const MODE_COLORS: [(ShadingMode, [u8; 3]); 4] = [
    (ShadingMode::Flat, [214, 96, 77]),
    (ShadingMode::Gouraud, [67, 147, 195]),
    (ShadingMode::Phong, [77, 172, 38]),
    (ShadingMode::Quadratic, [152, 78, 163]),
];

/// Interior RMSE against median frame time over the sphere tessellations, one curve per mode.
fn error_plot(results: &[CaseResult], lights: usize, w: u32, h: u32) -> Plot {
    let series = MODE_COLORS
        .iter()
        .map(|&(mode, color)| Series {
            name: mode.name().into(),
            color,
            points: results
                .iter()
                .filter(|r| r.case.lights == lights && (r.case.width, r.case.height) == (w, h))
                .filter_map(|r| match r.case.geometry {
                    Geometry::Sphere { segments } => {
                        let m = r.modes.iter().find(|m| m.mode == mode)?;
                        Some(Point {
                            x: m.timing.frame_ms.median,
                            y: m.errors.interior.rmse,
                            label: format!("{segments}"),
                        })
                    }
                    Geometry::Torus { .. } | Geometry::Mesh { .. } => None,
                })
                .collect(),
        })
        .collect();
    Plot {
        title: format!("Sphere, {lights} light(s), {w}x{h}: interior error against frame time (labels: segments)"),
        x_label: "median frame time, ms (submit to fence)".into(),
        y_label: "interior RMSE vs f64 truth".into(),
        series,
    }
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

/// The stability cases, each in every mode, against the f64 reference: STABILITY.md.
fn run_stability(args: &Args) -> Result<()> {
    let ctx = context(args)?;
    let (driver, driver_info) = ctx.driver_info();
    let device = format!("{} ({driver}, {driver_info})", ctx.device_name());
    let cases = vkshade::stability::cases();
    eprintln!("device: {device}; {} stability cases", cases.len());
    let mut results = Vec::new();
    let mut failed = 0;
    for case in cases {
        let outcomes = vkshade::stability::run(&ctx, &case)?;
        for o in &outcomes {
            let pass = o.passes(vkshade::stability::BOUND);
            failed += usize::from(!pass);
            eprintln!(
                "{} {:<60} {:>8} max error {:.1e}, NaN/Inf {}",
                if pass { "ok  " } else { "FAIL" },
                case.name,
                o.mode.name(),
                o.max_error,
                o.non_finite
            );
        }
        results.push((case, outcomes));
    }
    let report = ctx.validation_report();
    if !report.is_clean() {
        bail!("validation layer: {}", report.messages.join("\n"));
    }
    let text = vkshade::stability::report(&results, &device);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("STABILITY.md");
    output::write_atomically(&path, text.as_bytes())?;
    eprintln!("wrote {}", path.display());
    if failed > 0 {
        bail!("{failed} case/mode results exceed the bound or are not finite (see STABILITY.md)");
    }
    Ok(())
}

/// Rounds of `--batch-cost`: each a batch run and as many single-image processes.
const BATCH_COST_ROUNDS: usize = 5;

fn run_batch_cost(args: &Args) -> Result<()> {
    use vkshade::batch::cost::{measure, CostOptions};
    let exe = std::env::current_exe().context("cannot find this executable's folder")?;
    let render = exe.with_file_name(format!("render{}", std::env::consts::EXE_SUFFIX));
    if !render.is_file() {
        bail!(
            "{} not found: build it beside bench first (cargo build --release)",
            render.display()
        );
    }
    let ctx = Context::new(&ContextOptions {
        device_name: args.device.clone(),
        ..ContextOptions::default()
    })?;
    let (driver, info) = ctx.driver_info();
    let device = ctx_line(&driver, &info);
    drop(ctx);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let options = CostOptions {
        render,
        scene: root.join("assets/scenes/default.toml"),
        images: args.images.max(1),
        rounds: BATCH_COST_ROUNDS,
        work: args.out.join("batch-cost"),
    };
    eprintln!(
        "{} images × {BATCH_COST_ROUNDS} rounds: render --batch against a process per image, on {device}",
        options.images
    );
    let cost = measure(&options)?;
    let build = if cfg!(debug_assertions) {
        "debug build"
    } else {
        "release build"
    };
    let setup = format!(
        "the default scene, 800×600 Phong, {build}; {device}, {} with {} threads",
        cpu_model(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    let text = cost.markdown(&setup);
    println!("{text}");
    if args.report {
        let path = root.join("assets/bench/batch.md");
        output::write_atomically(&path, text.as_bytes())?;
        eprintln!("wrote {}", path.display());
        splice_report_section("## Batch rendering: many images in one process", &text)?;
    }
    Ok(())
}

fn write_report(
    results: &[CaseResult],
    special_table: &str,
    (aa_table, aa_figures): (&str, &[String]),
    figures: &[String],
    heat: Option<String>,
    out: &Path,
    driver: &str,
) -> Result<()> {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/bench");
    std::fs::create_dir_all(&assets)?;
    for stem in figures.iter().chain(aa_figures) {
        for ext in ["png", "svg"] {
            std::fs::copy(
                out.join(format!("{stem}.{ext}")),
                assets.join(format!("{stem}.{ext}")),
            )?;
        }
    }
    if let Some(g) = &heat {
        for m in ShadingMode::ALL.map(ShadingMode::name) {
            std::fs::copy(
                out.join(format!("heat-{g}-{m}.png")),
                assets.join(format!("heat-{g}-{m}.png")),
            )?;
        }
    }
    // The specialisation section is assets/bench/specialization.md, as `--specialization
    // --report` writes it; this run's table, so BENCHMARKS.md and the file agree.
    write_specialization_report(special_table)?;
    let text = report_text(
        results,
        special_table,
        (aa_table, aa_figures),
        figures,
        heat.as_deref(),
        driver,
    );
    output::write_atomically(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("BENCHMARKS.md"),
        text.as_bytes(),
    )?;
    eprintln!("wrote BENCHMARKS.md and assets/bench/");
    Ok(())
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

fn report_text(
    results: &[CaseResult],
    special_table: &str,
    (aa_table, aa_figures): (&str, &[String]),
    figures: &[String],
    heat: Option<&str>,
    driver: &str,
) -> String {
    let mut s = String::new();
    let date = jiff::Timestamp::now().strftime("%Y-%m-%d"); // UTC, as `date -u` gave it
    let _ = writeln!(s, "# Benchmarks: error against run time\n");
    let _ = writeln!(
        s,
        "Generated by `scripts/run.sh bench --report` (the `bench` binary, full sweep) on {date}."
    );
    let _ = writeln!(
        s,
        "Device: {driver}; CPU: {} ({} threads).\n",
        cpu_model(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    s.push_str(include_str!("../../assets/bench/reading.md"));
    s.push('\n');
    s.push_str(include_str!("../../assets/bench/analysis.md"));
    s.push('\n');
    s.push_str(include_str!("../../assets/bench/batch.md"));
    s.push_str("\n## Findings, measured in this run\n\n");
    s.push_str(&findings(results));
    s.push_str("\n## Plots\n\n");
    for stem in figures {
        let _ = writeln!(s, "![{stem}](assets/bench/{stem}.png)\n");
    }
    if let Some(g) = heat {
        let _ = writeln!(
            s,
            "## Error heat maps ({g}, against the truth; black = 0, red ≥ 8/255)\n"
        );
        let names = ShadingMode::ALL.map(ShadingMode::name);
        let _ = writeln!(
            s,
            "| {} |\n|{}",
            names.join(" | "),
            "---|".repeat(names.len())
        );
        let cells: Vec<String> = names
            .iter()
            .map(|m| format!("![](assets/bench/heat-{g}-{m}.png)"))
            .collect();
        let _ = writeln!(s, "| {} |\n", cells.join(" | "));
    }
    if !aa_table.is_empty() {
        s.push_str("## Anti-aliasing: silhouette error against run time\n\n");
        s.push_str(include_str!("../../assets/bench/antialiasing.md"));
        s.push('\n');
        for stem in aa_figures {
            let _ = writeln!(s, "![{stem}](assets/bench/{stem}.png)\n");
        }
        s.push_str(aa_table);
        s.push('\n');
    }
    // assets/bench/specialization.md, which write_report has just written from this table.
    s.push_str(special_table);
    s.push_str("\n## All results\n\n");
    s.push_str(&to_markdown(results));
    s
}

/// Which mode wins at which budget: the Pareto front of interior RMSE against frame time over
/// every mode and sphere tessellation, per light count and resolution.
fn budgets(results: &[CaseResult]) -> String {
    let mut s = String::from(
        "\n**Which mode wins at which budget** (sphere; the Pareto front of interior RMSE against median \
         frame time over every mode and tessellation: for a budget of at least *t* ms, the best choice is \
         the last entry at or below *t*):\n\n",
    );
    let mut groups: Vec<(usize, u32, u32)> = results
        .iter()
        .map(|r| (r.case.lights, r.case.width, r.case.height))
        .collect();
    groups.dedup();
    groups.sort();
    groups.dedup();
    let mut wins = [0usize; ShadingMode::ALL.len()];
    for (lights, w, h) in groups {
        let mut points: Vec<(f64, f64, ShadingMode, u32)> = Vec::new();
        for r in results
            .iter()
            .filter(|r| (r.case.lights, r.case.width, r.case.height) == (lights, w, h))
        {
            if let Geometry::Sphere { segments } = r.case.geometry {
                for m in &r.modes {
                    points.push((
                        m.timing.frame_ms.median,
                        m.errors.interior.rmse,
                        m.mode,
                        segments,
                    ));
                }
            }
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = f64::INFINITY;
        let mut front = Vec::new();
        for p in points {
            if p.1 < best {
                best = p.1;
                front.push(format!(
                    "{:.1} ms: {} {} ({:.1e})",
                    p.0,
                    p.2.name(),
                    p.3,
                    p.1
                ));
                wins[ShadingMode::ALL.iter().position(|&m| m == p.2).unwrap_or(0)] += 1;
            }
        }
        if !front.is_empty() {
            let _ = writeln!(s, "- {lights} light(s), {w}×{h}: {}", front.join(" → "));
        }
    }
    let counts: Vec<String> = ShadingMode::ALL
        .iter()
        .zip(wins)
        .map(|(m, n)| format!("{} {n}", m.name()))
        .collect();
    let _ = writeln!(s, "\nPoints on the fronts: {}.\n", counts.join(", "));
    s
}

/// How much of each mode's interior error 8-bit output adds: the float frame and the same frame
/// quantised, against one truth.
fn quantisation(results: &[CaseResult]) -> String {
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        vkshade::metrics::percentile(v, 0.5)
    };
    let per_mode: Vec<String> = ShadingMode::ALL
        .iter()
        .map(|&m| {
            let mut shares: Vec<f64> = results
                .iter()
                .filter_map(|r| mode(r, m))
                .map(|x| x.interior_quantisation_share())
                .collect();
            format!("{} {:.0} %", m.name(), 100.0 * median(&mut shares))
        })
        .collect();
    // The finest sphere's Phong, where shading error is smallest and quantisation shows most.
    let finest = results
        .iter()
        .filter_map(|r| match r.case.geometry {
            Geometry::Sphere { segments } => Some((segments, r)),
            _ => None,
        })
        .max_by_key(|(segments, r)| (*segments, std::cmp::Reverse(r.case.lights)))
        .and_then(|(segments, r)| Some((segments, r, mode(r, ShadingMode::Phong)?)));
    let mut s = format!(
        "- **8-bit quantisation as a share of the error**: the float frame and the same frame rounded to \
         8 bits, against the same truth; the share is 1 − RMSE_float² / RMSE_8-bit², the part of the \
         8-bit image's squared interior error that quantisation adds (rounding alone gives an RMSE of \
         about 1/(255·√12) = 1.1e-3). Median over all cases: {}.",
        per_mode.join(", ")
    );
    if let Some((segments, r, p)) = finest {
        let _ = write!(
            s,
            " On the {segments}-segment sphere ({} light(s), {}×{}), Phong's interior RMSE is {:.2e} in float and \
             {:.2e} in 8 bits ({:.0} % quantisation).",
            r.case.lights,
            r.case.width,
            r.case.height,
            p.errors.interior.rmse,
            p.errors_8bit.0.rmse,
            100.0 * p.interior_quantisation_share()
        );
    }
    s.push('\n');
    s
}

fn mode(r: &CaseResult, m: ShadingMode) -> Option<&vkshade::bench::ModeResult> {
    r.modes.iter().find(|x| x.mode == m)
}

/// The seeds' claims, each checked on every case, and the targets as ratios to the floor.
fn findings(results: &[CaseResult]) -> String {
    let mut s = String::new();
    let count = |f: &dyn Fn(&CaseResult) -> Option<bool>| {
        let v: Vec<bool> = results.iter().filter_map(f).collect();
        (v.iter().filter(|&&b| b).count(), v.len())
    };
    let (a, n) = count(&|r| {
        Some(
            mode(r, ShadingMode::Phong)?.errors.interior.rmse
                < mode(r, ShadingMode::Gouraud)?.errors.interior.rmse,
        )
    });
    let _ = writeln!(s, "- **Phong is closer to the truth than Gouraud at equal tessellation**: interior RMSE lower in {a} of {n} cases.");
    let (a, n) = count(&|r| {
        Some(
            mode(r, ShadingMode::Gouraud)?.errors.interior.rmse
                < mode(r, ShadingMode::Flat)?.errors.interior.rmse,
        )
    });
    let _ = writeln!(s, "- **Gouraud is closer than flat**: in {a} of {n} cases.");
    // Counted on the torus only: on the sphere the quadratic field is Phong's (the mid-edge
    // correction vanishes there), and a mesh's truth is itself Phong's interpolated normal, so
    // there quadratic's difference measures how far it departs from Phong, not from a surface.
    let (a, n) = count(&|r| {
        let closer = mode(r, ShadingMode::Quadratic)?.errors.interior.rmse
            < mode(r, ShadingMode::Phong)?.errors.interior.rmse;
        matches!(r.case.geometry, Geometry::Torus { .. }).then_some(closer)
    });
    let _ = writeln!(s, "- **Quadratic normal interpolation is closer than Phong at equal tessellation** against the exact torus: interior RMSE lower in {a} of {n} cases. (On the sphere the two fields are the same; a mesh's truth uses Phong's interpolated normals, so the meshes' rows say how far quadratic departs from Phong, not which is right.)");
    let worst = results
        .iter()
        .filter_map(|r| {
            Some((
                r,
                mode(r, ShadingMode::Gouraud)?.errors.interior.max_abs,
                mode(r, ShadingMode::Phong)?.errors.interior.max_abs,
            ))
        })
        .filter(
            |(r, _, _)| matches!(r.case.geometry, Geometry::Sphere { segments } if segments <= 32),
        )
        .map(|(r, g, p)| {
            format!(
                "{} L{}: Gouraud {g:.3} vs Phong {p:.3}",
                r.case.geometry.name(),
                r.case.lights
            )
        })
        .take(4)
        .collect::<Vec<_>>();
    let _ = writeln!(s, "- **Gouraud misses or distorts highlights inside triangles**: largest interior error on coarse spheres ({}).", worst.join("; "));
    let (a, n) = count(&|r| {
        let t = |m| mode(r, m).map(|x| x.timing.frame_ms.median);
        Some(
            t(ShadingMode::Phong)? > t(ShadingMode::Gouraud)?
                && t(ShadingMode::Gouraud)? > t(ShadingMode::Flat)?,
        )
    });
    let _ = writeln!(
        s,
        "- **Cost Phong > Gouraud > flat** (median frame time): holds in {a} of {n} cases."
    );
    let (a, n) = count(&|r| {
        Some(
            mode(r, ShadingMode::Phong)?.timing.frame_ms.median
                > mode(r, ShadingMode::Gouraud)?.timing.frame_ms.median,
        )
    });
    let _ = writeln!(s, "  Phong > Gouraud alone: {a} of {n}.");
    // Mach bands: steps between neighbouring pixels that the truth does not have.
    let steps = |m: ShadingMode| {
        let mut v: Vec<f64> = results
            .iter()
            .filter_map(|r| mode(r, m))
            .map(|x| x.errors.false_steps)
            .collect();
        v.sort_by(f64::total_cmp);
        vkshade::metrics::percentile(&v, 0.5)
    };
    let _ = writeln!(
        s,
        "- **Flat shading shows Mach bands**: the share of neighbouring interior pixels with a luminance step > 2/255 \
         where the truth changes < 1/255 (facet edges, which the eye exaggerates), median over all cases: \
         flat {:.2} %, Gouraud {:.2} %, Phong {:.2} %. (Gouraud's bands come from jumps in the *slope* of \
         intensity at edges; this measure counts only jumps in value.)",
        100.0 * steps(ShadingMode::Flat),
        100.0 * steps(ShadingMode::Gouraud),
        100.0 * steps(ShadingMode::Phong)
    );
    s.push_str(&quantisation(results));
    s.push_str(&budgets(results));
    // Targets at 1080p.
    s.push_str("\n**Targets at 1920×1080, as median frame time over the floor's in the same run:**\n\n| geometry | tris | lights | flat (≤ 1.3) | gouraud (≤ 1.3) | phong (≤ 1.6 at 1 light, ≤ 3 at 8) | quadratic |\n|---|---:|---:|---:|---:|---:|---:|\n");
    for r in results
        .iter()
        .filter(|r| r.case.width == 1920 && r.triangles <= 200_000)
    {
        let ratio = |m| mode(r, m).map_or(f64::NAN, |x| r.ratio_to_floor(x));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} |",
            r.case.geometry.name(),
            r.triangles,
            r.case.lights,
            ratio(ShadingMode::Flat),
            ratio(ShadingMode::Gouraud),
            ratio(ShadingMode::Phong),
            ratio(ShadingMode::Quadratic)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::replace_section;

    #[test]
    fn a_section_is_replaced_up_to_the_next_heading() {
        let text = "# T\n\n## A\n\nold a\n\n## B (x)\n\nold b\n| row |\n\n## C\n\nc\n";
        let new = replace_section(text, "## B", "## B (y)\n\nnew b\n").unwrap();
        assert_eq!(
            new,
            "# T\n\n## A\n\nold a\n\n## B (y)\n\nnew b\n\n## C\n\nc\n"
        );
        let last = replace_section(text, "## C", "## C\n\nd\n").unwrap();
        assert_eq!(
            last,
            "# T\n\n## A\n\nold a\n\n## B (x)\n\nold b\n| row |\n\n## C\n\nd\n"
        );
        assert_eq!(replace_section(text, "## D", "x"), None);
    }
}
