//! The sweep: which cases (geometry × lights × resolution, and the anti-aliasing axis), run
//! round-robin on one device, written as CSV, tables and plots, and checked for consistency.

use std::collections::HashMap;
use std::path::Path;

use anyhow::{bail, Context as _, Result};
use indicatif::{ProgressBar, ProgressStyle};

use vkshade::antialias::{Antialias, Filter};
use vkshade::gpu::msaa_sample_counts;
use vkshade::output;
use vkshade::reference::Truth;
use vkshade::shading::ShadingMode;

use crate::case::{self, Case, CaseResult, Geometry, RunOptions};
use crate::figures::{antialias_plot, error_plot};
use crate::report::{mode, write_report};
use crate::specialization::specialization_table;
use crate::tables::{antialias_markdown, to_csv, to_markdown};
use crate::{context, ctx_line, note, Args};

pub struct Sweep {
    pub segments: Vec<u32>,
    pub tori: Vec<u32>,
    pub meshes: Vec<(&'static str, &'static str)>,
    pub lights: Vec<usize>,
    pub resolutions: Vec<(u32, u32)>,
    pub run: RunOptions,
    /// Warm-up and timed rounds of the specialisation comparison (at the last resolution).
    pub special: RunOptions,
    pub truth_samples: u32,
    /// The anti-aliasing axis: these settings, on `aa_geometries`, at the first light count
    /// and resolution, beside the same case without anti-aliasing.
    pub aa: Vec<Antialias>,
    pub aa_geometries: Vec<Geometry>,
}

pub fn msaa(n: u32) -> Antialias {
    Antialias {
        msaa: n,
        ..Antialias::default()
    }
}

pub fn supersample(k: u32, filter: Filter) -> Antialias {
    Antialias {
        supersample: k,
        filter,
        ..Antialias::default()
    }
}

pub fn parse_size(text: &str) -> std::result::Result<(u32, u32), String> {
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

pub fn sweep(args: &Args) -> Sweep {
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

pub fn default_sweep(args: &Args) -> Sweep {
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
                adaptive_tolerance: args.adaptive_tolerance(),
            },
            special: RunOptions {
                warmup: 1,
                frames: args.frames.unwrap_or(5),
                depth_prepass: !args.no_depth_prepass,
                adaptive_tolerance: args.adaptive_tolerance(),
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
                adaptive_tolerance: args.adaptive_tolerance(),
            },
            special: RunOptions {
                warmup: 5,
                frames: args.frames.unwrap_or(40),
                depth_prepass: !args.no_depth_prepass,
                adaptive_tolerance: args.adaptive_tolerance(),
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

/// The sweep, as `bench` without a mode flag runs it.
pub fn run(args: &Args) -> Result<()> {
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
                .or_insert_with(|| case::truth(case, sweep.truth_samples)),
            None => {
                mesh_truth = case::truth(case, sweep.truth_samples);
                &mesh_truth
            }
        };
        let (result, images) = case::run_case(&ctx, case, truth, &sweep.run)?;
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
                .or_insert_with(|| case::truth(&base, sweep.truth_samples)),
            None => {
                mesh_truth = case::truth(&base, sweep.truth_samples);
                &mesh_truth
            }
        };
        let same = |r: &&CaseResult| {
            r.case.geometry.name() == base.geometry.name()
                && (r.case.lights, r.case.width, r.case.height) == (lights, width, height)
        };
        let plain = match results.iter().find(same) {
            Some(r) => r.clone(),
            None => case::run_case(&ctx, &base, truth, &sweep.run)?.0,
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
            aa_results.push(case::run_case(&ctx, &case, truth, &sweep.run)?.0);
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
    crate::out(&format!("{table}\n{aa_table}\n{special_table}"))?;
    crate::out(&format!(
        "wrote {} and plots, heat maps in {}",
        csv.display(),
        args.out.display()
    ))?;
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

/// The checks `--quick` exists for: every number finite and the numbers agreeing with each
/// other. No timing thresholds: timings on shared machines are noise.
pub fn check_consistency(results: &[CaseResult]) -> Result<()> {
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
pub fn check_antialiasing(aa_results: &[CaseResult]) -> Result<()> {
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
