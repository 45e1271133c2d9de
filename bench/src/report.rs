//! BENCHMARKS.md and STABILITY.md: the reports written from measured results, and the
//! section splicing that lets one run replace its own section.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Context as _, Result};

use vkshade::output;
use vkshade::shading::ShadingMode;

use crate::case::{self, CaseResult, Geometry};
use crate::specialization::write_specialization_report;
use crate::tables::to_markdown;
use crate::{context, cpu_model, stability, Args};

/// `--specialization --report` and `--batch-cost --report`: put this run's section in place of
/// BENCHMARKS.md's section under `heading`, leaving the rest of the full sweep's report as it was.
pub fn splice_report_section(heading: &str, section: &str) -> Result<()> {
    let path = crate::project::root().join("BENCHMARKS.md");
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
pub fn replace_section(text: &str, heading: &str, section: &str) -> Option<String> {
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

/// The stability cases, each in every mode, against the f64 reference: STABILITY.md.
pub fn run_stability(args: &Args) -> Result<()> {
    let ctx = context(args)?;
    let (driver, driver_info) = ctx.driver_info();
    let device = format!("{} ({driver}, {driver_info})", ctx.device_name());
    let cases = stability::cases();
    eprintln!("device: {device}; {} stability cases", cases.len());
    let mut results = Vec::new();
    let mut failed = 0;
    for case in cases {
        let outcomes = stability::run(&ctx, &case)?;
        for o in &outcomes {
            let pass = o.passes(stability::BOUND);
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
    let text = stability::report(&results, &device);
    let path = crate::project::root().join("STABILITY.md");
    output::write_atomically(&path, text.as_bytes())?;
    eprintln!("wrote {}", path.display());
    if failed > 0 {
        bail!("{failed} case/mode results exceed the bound or are not finite (see STABILITY.md)");
    }
    Ok(())
}

pub fn write_report(
    results: &[CaseResult],
    special_table: &str,
    (aa_table, aa_figures): (&str, &[String]),
    figures: &[String],
    heat: Option<String>,
    out: &Path,
    driver: &str,
) -> Result<()> {
    let assets = crate::project::root().join("assets/bench");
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
        &crate::project::root().join("BENCHMARKS.md"),
        text.as_bytes(),
    )?;
    eprintln!("wrote BENCHMARKS.md and assets/bench/");
    Ok(())
}

pub fn report_text(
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
    s.push_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/bench/reading.md"
    )));
    s.push('\n');
    s.push_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/bench/analysis.md"
    )));
    s.push('\n');
    s.push_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/bench/batch.md"
    )));
    s.push('\n');
    s.push_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/bench/peers.md"
    )));
    s.push('\n');
    s.push_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/bench/adaptive.md"
    )));
    s.push('\n');
    s.push_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/bench/adaptive-verdicts.md"
    )));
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
        s.push_str(include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../assets/bench/antialiasing.md"
        )));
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
pub fn budgets(results: &[CaseResult]) -> String {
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
pub fn quantisation(results: &[CaseResult]) -> String {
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

pub fn mode(r: &CaseResult, m: ShadingMode) -> Option<&case::ModeResult> {
    r.modes.iter().find(|x| x.mode == m)
}

/// The seeds' claims, each checked on every case, and the targets as ratios to the floor.
pub fn findings(results: &[CaseResult]) -> String {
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
