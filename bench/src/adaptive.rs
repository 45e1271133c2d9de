//! What the adaptive mode decided in a case, beside its error and time: the share it shaded per
//! fragment, the bound the criterion predicted for the rest, and how far the image really is
//! from Phong's and from the truth.

use std::fmt::Write as _;
use std::path::Path;

use vkshade::adaptive::TriangleSort;
use vkshade::adaptive::{promoted_pixels, promotion_map, SortSummary};
use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::{Context, ContextOptions};
use vkshade::reference::{Reference, Truth};
use vkshade::shading::ShadingMode;

use crate::case::{self, mode, Case, CaseResult, Geometry, RunOptions};
use crate::console;
use crate::figures::{error_plot, mode_colors};
use crate::machine;
use crate::plot::{Plot, Point, Series};
use crate::project;
use crate::splice::splice_report_section;
use crate::sweep::SweepSpec;

#[derive(Debug, Clone, Copy)]
pub struct AdaptiveRecord {
    pub sort: SortSummary,
    /// The share of the truth's interior pixels whose triangle was shaded per fragment.
    pub promoted_pixels: f64,
    /// The largest |adaptive − Phong| (both from the GPU) over interior pixels, in color units.
    pub max_from_phong: f64,
}

/// Sum up the GPU's `sort` of an adaptive frame, and compare the frame with Phong's over the
/// truth's interior pixels. Also returns the promotion map.
pub fn record(
    sort: &[Vec<TriangleSort>],
    eye: &EyeScene,
    truth: &Truth,
    adaptive: &Frame,
    phong: &Frame,
) -> (AdaptiveRecord, image::RgbImage) {
    let reference = Reference::new(eye);
    let promoted = promoted_pixels(&reference, sort, eye.width, eye.height);
    let (mut interior, mut promoted_interior, mut max_from_phong) = (0usize, 0usize, 0.0f64);
    for y in 0..eye.height {
        for x in 0..eye.width {
            if !truth.interior(x, y) {
                continue;
            }
            let i = (y * eye.width + x) as usize;
            interior += 1;
            promoted_interior += usize::from(promoted[i] == Some(true));
            let (a, p) = (adaptive.pixels[i], phong.pixels[i]);
            for c in 0..3 {
                max_from_phong = max_from_phong.max(f64::from((a[c] - p[c]).abs()));
            }
        }
    }
    let map = promotion_map(adaptive, &promoted);
    (
        AdaptiveRecord {
            sort: SortSummary::of(sort),
            promoted_pixels: promoted_interior as f64 / interior.max(1) as f64,
            max_from_phong,
        },
        map,
    )
}

/// The frame of `mode` among a case's images.
pub fn frame_of(frames: &[(ShadingMode, Frame)], mode: ShadingMode) -> Option<&Frame> {
    frames.iter().find(|(m, _)| *m == mode).map(|(_, f)| f)
}

/// One case of the adaptive comparison: its result (every mode, timed side by side) and the
/// adaptive mode's record.
pub struct Row {
    pub result: CaseResult,
    pub record: AdaptiveRecord,
}

const TARGET: f64 = 1.25;
/// The tolerances of the trade-off table, in 8-bit steps.
const TOLERANCES: [f64; 7] = [0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];

/// `bench --adaptive`: the sphere sweep and the meshes at one resolution (1920×1080 unless
/// --size), at 1, 8 and 64 lights (--lights), every mode timed side by side; the adaptive
/// mode's targets, its predicted against measured error, its curve on the error-against-time
/// plots, and a promotion map. Writes <out>/adaptive.md; with --report also
/// assets/bench/adaptive.md and its figures, spliced into BENCHMARKS.md.
pub fn run_adaptive(
    spec: &SweepSpec,
    context: &ContextOptions,
    out: &Path,
    report: bool,
) -> anyhow::Result<()> {
    use anyhow::Context as _;
    let (width, height) = spec
        .size
        .as_ref()
        .and_then(|s| s.last().copied())
        .unwrap_or((1920, 1080));
    let segments = spec
        .segments
        .clone()
        .unwrap_or_else(|| vec![16, 32, 64, 128, 256, 512]);
    let lights = spec.lights.clone().unwrap_or_else(|| vec![1, 8, 64]);
    let models = project::root().join("assets/models");
    let mut geometries: Vec<Geometry> = segments
        .iter()
        .map(|&segments| Geometry::Sphere { segments })
        .collect();
    if !spec.no_meshes {
        for (name, file) in [("teapot", "teapot.obj"), ("bunny", "stanford-bunny.obj")] {
            geometries.push(Geometry::load(name, &models.join(file))?);
        }
    }
    let run = RunOptions {
        warmup: 2,
        frames: spec.frames.unwrap_or(10),
        depth_prepass: !spec.no_depth_prepass,
        adaptive_tolerance: spec.adaptive_tolerance,
    };
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let ctx = Context::new(context)?;
    let device = machine::driver_line(&ctx);
    let mut rows = Vec::new();
    let mut maps = Vec::new();
    for &n in &lights {
        let mut sphere_truth: Option<Truth> = None;
        for geometry in &geometries {
            let case = Case {
                geometry: geometry.clone(),
                lights: n,
                width,
                height,
                antialias: Default::default(),
            };
            let mesh_truth;
            let truth = if geometry.analytic().is_some() {
                &*sphere_truth.get_or_insert_with(|| case::truth(&case, 4))
            } else {
                mesh_truth = case::truth(&case, 4);
                &mesh_truth
            };
            let (row, map) = measure(&ctx, &case, truth, &run)?;
            console::note(&format!(
                "{} L{n}: promoted {:.0}% of pixels",
                geometry.name(),
                100.0 * row.record.promoted_pixels
            ));
            if n == 8 {
                maps.push((geometry.name(), map));
            }
            rows.push(row);
        }
    }
    // The tolerance's trade, on one fine sphere and one mesh at the middle light count.
    let sweep_lights = lights[lights.len() / 2];
    let mut sweep = Vec::new();
    for geometry in geometries
        .iter()
        .filter(|g| matches!(g, Geometry::Sphere { segments: 256 }) || g.name() == "bunny")
    {
        let case = Case {
            geometry: geometry.clone(),
            lights: sweep_lights,
            width,
            height,
            antialias: Default::default(),
        };
        let truth = case::truth(&case, 4);
        for tolerance in TOLERANCES {
            let options = RunOptions {
                adaptive_tolerance: tolerance,
                ..run
            };
            let (row, _) = measure(&ctx, &case, &truth, &options)?;
            console::note(&format!(
                "{} tolerance {tolerance}: promoted {:.0}% of pixels",
                geometry.name(),
                100.0 * row.record.promoted_pixels
            ));
            sweep.push((tolerance, row));
        }
    }
    let results: Vec<CaseResult> = rows.iter().map(|r| r.result.clone()).collect();
    let mut figures = Vec::new();
    for &n in &lights {
        let stem = format!("adaptive-error-vs-time-L{n}");
        error_plot(&results, n, width, height).write(
            &out.join(format!("{stem}.svg")),
            &out.join(format!("{stem}.png")),
        )?;
        figures.push(stem);
    }
    let mut traded: Vec<String> = sweep
        .iter()
        .map(|(_, r)| r.result.case.geometry.name())
        .collect();
    traded.dedup();
    for name in &traded {
        let stem = format!("adaptive-tolerance-{name}");
        tolerance_plot(&sweep, name).write(
            &out.join(format!("{stem}.svg")),
            &out.join(format!("{stem}.png")),
        )?;
        figures.push(stem);
    }
    if results
        .iter()
        .any(|r| matches!(r.case.geometry, Geometry::Mesh { .. }))
    {
        for &n in &lights {
            let stem = format!("adaptive-meshes-L{n}");
            mesh_plot(&results, n).write(
                &out.join(format!("{stem}.svg")),
                &out.join(format!("{stem}.png")),
            )?;
            figures.push(stem);
        }
    }
    let mut map_names = Vec::new();
    for (name, map) in &maps {
        let file = format!("adaptive-promotion-{name}.png");
        vkshade::output::write_png(&out.join(&file), map)?;
        map_names.push((name.clone(), file));
    }
    let setup = format!(
        "{width}×{height}, tolerance {} steps, {} timed frames per program after 2 warm-up rounds, every mode in one renderer, round-robin; {device}, {} with {} threads",
        run.adaptive_tolerance,
        run.frames,
        machine::cpu_model(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    let text = markdown(&rows, &sweep, &figures, &map_names, &setup);
    std::fs::write(out.join("adaptive.md"), &text)?;
    console::out(&text)?;
    if report {
        let assets = project::root().join("assets/bench");
        for stem in &figures {
            for ext in ["png", "svg"] {
                std::fs::copy(
                    out.join(format!("{stem}.{ext}")),
                    assets.join(format!("{stem}.{ext}")),
                )?;
            }
        }
        for (_, file) in &map_names {
            std::fs::copy(out.join(file), assets.join(file))?;
        }
        let path = assets.join("adaptive.md");
        vkshade::output::write_atomically(&path, text.as_bytes())?;
        eprintln!("wrote {}", path.display());
        splice_report_section(HEADING, &text)?;
    }
    Ok(())
}

/// One case run (every mode, side by side) and the adaptive mode's record and promotion map.
fn measure(
    ctx: &Context,
    case: &Case,
    truth: &Truth,
    run: &RunOptions,
) -> anyhow::Result<(Row, image::RgbImage)> {
    use anyhow::Context as _;
    let (result, images) = case::run_case(ctx, case, truth, run)?;
    let mut scene = case::scene(case);
    scene.adaptive_tolerance = run.adaptive_tolerance;
    let eye = EyeScene::new(&scene);
    let frame = |m| frame_of(&images.frames, m).context("every mode was rendered");
    let sort = images
        .sort
        .as_ref()
        .context("the adaptive mode was rendered")?;
    let (record, map) = record(
        sort,
        &eye,
        truth,
        frame(ShadingMode::Adaptive)?,
        frame(ShadingMode::Phong)?,
    );
    Ok((Row { result, record }, map))
}

pub const HEADING: &str = "## Adaptive shading: Phong's error at Gouraud's cost";

fn steps(x: f64) -> String {
    format!("{:.2}", x * 255.0)
}

/// The tolerance's trade on one geometry: the adaptive mode's curve over the tolerances, and the
/// other modes' points from the run at the default tolerance (labels: tolerance, steps).
fn tolerance_plot(sweep: &[(f64, Row)], geometry: &str) -> Plot {
    let rows: Vec<&(f64, Row)> = sweep
        .iter()
        .filter(|(_, r)| r.result.case.geometry.name() == geometry)
        .collect();
    let point = |r: &CaseResult, m, label: String| {
        mode(r, m).map(|result| Point {
            x: result.timing.frame_ms.median,
            y: result.errors.interior.rmse,
            label,
        })
    };
    let series = mode_colors()
        .map(|(m, color)| Series {
            name: m.name().into(),
            color,
            points: if m == ShadingMode::Adaptive {
                rows.iter()
                    .filter_map(|(t, r)| point(&r.result, m, format!("{t}")))
                    .collect()
            } else {
                rows.iter()
                    .filter(|(t, _)| *t == vkshade::shading::DEFAULT_ADAPTIVE_TOLERANCE)
                    .filter_map(|(_, r)| point(&r.result, m, String::new()))
                    .collect()
            },
        })
        .collect();
    let lights = rows.first().map_or(0, |(_, r)| r.result.case.lights);
    Plot {
        title: format!("{geometry}, {lights} lights: adaptive over its tolerance (labels: steps)"),
        x_label: "median frame time, ms (submit to fence)".into(),
        y_label: "interior RMSE vs f64 truth".into(),
        series,
    }
}

/// Interior RMSE against median frame time on the meshes, one curve per mode (labels: mesh).
fn mesh_plot(results: &[CaseResult], lights: usize) -> Plot {
    let series = mode_colors()
        .map(|(m, color)| Series {
            name: m.name().into(),
            color,
            points: results
                .iter()
                .filter(|r| {
                    r.case.lights == lights && matches!(r.case.geometry, Geometry::Mesh { .. })
                })
                .filter_map(|r| {
                    let result = mode(r, m)?;
                    Some(Point {
                        x: result.timing.frame_ms.median,
                        y: result.errors.interior.rmse,
                        label: r.case.geometry.name(),
                    })
                })
                .collect(),
        })
        .collect();
    Plot {
        title: format!(
            "Meshes, {lights} light(s): interior error against frame time (labels: mesh)"
        ),
        x_label: "median frame time, ms (submit to fence)".into(),
        y_label: "interior RMSE vs f64 truth".into(),
        series,
    }
}

/// A case's Gouraud, Phong and adaptive results.
fn three(r: &CaseResult) -> Option<[&case::ModeResult; 3]> {
    Some([
        mode(r, ShadingMode::Gouraud)?,
        mode(r, ShadingMode::Phong)?,
        mode(r, ShadingMode::Adaptive)?,
    ])
}

/// The section: the targets, predicted against measured error for every case, the tolerance's
/// trade, the figures.
pub fn markdown(
    rows: &[Row],
    sweep: &[(f64, Row)],
    figures: &[String],
    maps: &[(String, String)],
    setup: &str,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{HEADING}\n");
    let _ = writeln!(s, "Generated by `scripts/run.sh bench --adaptive --report`: {setup}. Errors against the f64 truth over interior pixels (the exact sphere; for the meshes, Phong evaluated exactly on the mesh, box-filtered over 4×4 rays per pixel), float frames; \"8-bit\" quantises the frame first. The criterion and its derivation: ADAPTIVE.md.\n");
    let _ = writeln!(s, "### The targets: interior RMSE within {TARGET}× Phong's at no more than {TARGET}× Gouraud's frame time\n");
    let _ = writeln!(
        s,
        "The issue's targets are the 8-light rows; the others show where the trade moves.\n"
    );
    let _ = writeln!(s, "| geometry | lights | triangles | Gouraud ms | Phong ms | adaptive ms | adaptive / Gouraud time | RMSE Gouraud / Phong / adaptive | adaptive / Phong RMSE | 8-bit: adaptive / Phong RMSE | pixels per fragment | verdict |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    let (mut met, mut eight, mut met_all, mut all) = (0, 0, 0, 0);
    for row in rows {
        let r = &row.result;
        let Some([g, p, a]) = three(r) else { continue };
        let time = a.timing.frame_ms.median / g.timing.frame_ms.median;
        let error = a.errors.interior.rmse / p.errors.interior.rmse;
        let error8 = a.errors_8bit.0.rmse / p.errors_8bit.0.rmse;
        let ok = time <= TARGET && error <= TARGET;
        all += 1;
        met_all += usize::from(ok);
        if r.case.lights == 8 {
            eight += 1;
            met += usize::from(ok);
        }
        let verdict = match (time <= TARGET, error <= TARGET) {
            (true, true) => "met",
            (false, true) => "missed: time",
            (true, false) => "missed: error",
            (false, false) => "missed: both",
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} | {:.1} | {:.1} | {time:.2} | {:.1e} / {:.1e} / {:.1e} | {error:.2} | {error8:.2} | {:.0}% | {verdict} |",
            r.case.geometry.name(),
            r.case.lights,
            r.triangles,
            g.timing.frame_ms.median,
            p.timing.frame_ms.median,
            a.timing.frame_ms.median,
            g.errors.interior.rmse,
            p.errors.interior.rmse,
            a.errors.interior.rmse,
            100.0 * row.record.promoted_pixels,
        );
    }
    let _ = writeln!(
        s,
        "\nMet in {met} of the {eight} 8-light cases ({met_all} of {all} in all).\n"
    );
    let _ = writeln!(s, "### Predicted against measured\n");
    let _ = writeln!(s, "The criterion's bound on |Gouraud − Phong| holds for every triangle shaded per vertex, so the adaptive image is within the largest such bound (predicted) of Phong's; against the truth it adds Phong's own error. Steps are 8-bit steps (1/255).\n");
    let _ = writeln!(s, "| geometry | lights | triangles per fragment | pixels per fragment | predicted max, steps | measured max vs Phong, steps | max vs truth: Phong / adaptive, steps | adaptive ms / Phong ms |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for row in rows {
        let r = &row.result;
        let Some([_, p, a]) = three(r) else { continue };
        let _ = writeln!(
            s,
            "| {} | {} | {:.0}% | {:.0}% | {} | {} | {} / {} | {:.2} |",
            r.case.geometry.name(),
            r.case.lights,
            100.0 * row.record.sort.promoted_share(),
            100.0 * row.record.promoted_pixels,
            steps(row.record.sort.predicted_max),
            steps(row.record.max_from_phong),
            steps(p.errors.interior.max_abs),
            steps(a.errors.interior.max_abs),
            a.timing.frame_ms.median / p.timing.frame_ms.median,
        );
    }
    s.push('\n');
    if let Some((_, first)) = sweep.first() {
        let _ = writeln!(
            s,
            "### The tolerance's trade ({} lights)\n",
            first.result.case.lights
        );
        let _ = writeln!(s, "The same cases rendered again at each tolerance, every mode in one renderer each time, so each row's ratios come from one run.\n");
        let _ = writeln!(s, "| geometry | tolerance, steps | adaptive / Gouraud time | adaptive / Phong RMSE | 8-bit: adaptive / Phong RMSE | pixels per fragment | predicted max, steps | measured max vs Phong, steps |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for (tolerance, row) in sweep {
            let r = &row.result;
            let Some([g, p, a]) = three(r) else { continue };
            let _ = writeln!(
                s,
                "| {} | {tolerance} | {:.2} | {:.2} | {:.2} | {:.0}% | {} | {} |",
                r.case.geometry.name(),
                a.timing.frame_ms.median / g.timing.frame_ms.median,
                a.errors.interior.rmse / p.errors.interior.rmse,
                a.errors_8bit.0.rmse / p.errors_8bit.0.rmse,
                100.0 * row.record.promoted_pixels,
                steps(row.record.sort.predicted_max),
                steps(row.record.max_from_phong),
            );
        }
        s.push('\n');
    }
    for stem in figures {
        if stem.starts_with("adaptive-meshes") {
            let _ = writeln!(s, "On the meshes' plots each mode's two points are the teapot and the bunny: the line between them only groups the mode, and the front runs across both meshes.\n");
        }
        let _ = writeln!(s, "![{stem}](assets/bench/{stem}.png)\n");
    }
    if !maps.is_empty() {
        let _ = writeln!(s, "Promotion maps at 8 lights: orange triangles were shaded per fragment, blue ones per vertex.\n");
        let _ = writeln!(
            s,
            "| {} |\n|{}",
            maps.iter()
                .map(|(n, _)| n.as_str())
                .collect::<Vec<_>>()
                .join(" | "),
            "---|".repeat(maps.len())
        );
        let cells: Vec<String> = maps
            .iter()
            .map(|(_, f)| format!("![](assets/bench/{f})"))
            .collect();
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    s
}
