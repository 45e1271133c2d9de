//! `bench --merge DIR...`: the shards' records put back together, checked to be one sweep run
//! once over, on one kind of machine, and written as the one-process sweep writes them (CSV,
//! tables, plots, heat maps, and with `--report` BENCHMARKS.md). The one-process sweep is a
//! single shard merged here too, so the two cannot drift apart.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _, Result};

use vkshade::batch::Shard;
use vkshade::gpu::ContextOptions;
use vkshade::output;

use crate::case::CaseResult;

/// The largest heat map a merge copies from a shard (they are small PNGs).
const MAX_FIGURE_BYTES: u64 = 64 << 20;
use crate::console;
use crate::figures::{antialias_plot, error_plot};
use crate::report::write_report;
use crate::shard::{self, read_record, Plan, ShardRecord, Unit, UnitResult};
use crate::sweep::{check_antialiasing, check_consistency, SweepSpec};
use crate::tables::{antialias_markdown, to_csv, to_markdown};

/// The sweep in this process, as `bench` without a mode flag runs it: a share of it
/// (`--shard I/N`), whose record in `out` waits for a merge, or the whole of it, a single
/// shard merged at once into `out` (and with `report`, BENCHMARKS.md).
pub fn run_sweep(
    context: &ContextOptions,
    spec: &SweepSpec,
    share: Option<Shard>,
    out: &Path,
    report: bool,
) -> Result<()> {
    let plan = Plan::new(spec)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let record = shard::run_share(context, spec, &plan, share.unwrap_or(Shard::ALL), out)?;
    shard::write_record(out, &record)?;
    let Some(share) = share else {
        return write_outputs(&plan, &[(out.to_path_buf(), record)], out, report);
    };
    console::out(&format!(
        "wrote shard {share} ({} units) to {}; when every shard has run, `bench --merge` their folders",
        record.units.len(),
        out.join(shard::RECORD).display()
    ))
}

/// Reads the records in `dirs` and writes the merged outputs to `out` (with `report`,
/// BENCHMARKS.md too).
pub fn merge(dirs: &[PathBuf], out: &Path, report: bool) -> Result<()> {
    let records = dirs
        .iter()
        .map(|d| read_record(d))
        .collect::<Result<Vec<_>>>()?;
    let Some((first_dir, first)) = records.first() else {
        bail!("--merge needs at least one shard folder");
    };
    for (dir, r) in &records {
        if r.spec != first.spec || r.of != first.of {
            bail!(
                "{} and {} are shards of different sweeps ({} shards of {:?}, {} shards of {:?}): \
                 merge the shards of one `bench --shard I/N` run, with the same flags",
                first_dir.display(),
                dir.display(),
                first.of,
                first.spec,
                r.of,
                r.spec
            );
        }
        if r.machine != first.machine {
            bail!(
                "{} ran on {} but {} on {}: timings are per case, so a merged report would set \
                 one machine's times beside another's; run every shard on one kind of machine \
                 and build",
                first_dir.display(),
                first.machine.line(),
                dir.display(),
                r.machine.line()
            );
        }
    }
    let mut seen = BTreeMap::new();
    for (dir, r) in &records {
        if let Some(other) = seen.insert(r.shard, dir) {
            bail!(
                "{} and {} both hold shard {}: give each shard's folder once",
                other.display(),
                dir.display(),
                r.shard()
            );
        }
    }
    let missing: Vec<String> = (0..first.of)
        .filter(|i| !seen.contains_key(i))
        .map(|i| format!("{i}/{}", first.of))
        .collect();
    if !missing.is_empty() {
        bail!(
            "shard(s) {} missing: run `bench --shard I/N` with the same flags for each and merge \
             its folder too",
            missing.join(", ")
        );
    }
    let plan = Plan::new(&first.spec)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    write_outputs(&plan, &records, out, report)
}

/// The outputs of a sweep from its shards' records (one record for a one-process run).
pub fn write_outputs(
    plan: &Plan,
    records: &[(PathBuf, ShardRecord)],
    out: &Path,
    report: bool,
) -> Result<()> {
    let units = plan.units();
    let mut by_index: BTreeMap<usize, &UnitResult> = BTreeMap::new();
    for (dir, record) in records {
        for u in &record.units {
            let expected = units.get(u.index).map(Unit::label);
            if expected.as_deref() != Some(u.label.as_str()) || !record.shard().contains(u.index) {
                bail!(
                    "{}: unit {} is {:?}, but this sweep's unit {} is {expected:?}: the record is \
                     from another version of bench; rerun that shard",
                    dir.display(),
                    u.index,
                    u.label,
                    u.index
                );
            }
            by_index.insert(u.index, &u.result);
        }
    }
    if let Some(k) = (0..units.len()).find(|k| !by_index.contains_key(k)) {
        bail!(
            "unit {k} ({}) is in no record: was a shard's run cut short? rerun it",
            units[k].label()
        );
    }
    let case_of = |k: usize, unit: &Unit| -> Option<CaseResult> {
        match (unit, by_index[&k]) {
            (Unit::Case(c) | Unit::Antialiased(c), UnitResult::Case(r)) => Some(r.with(c)),
            _ => None,
        }
    };
    let mut results = Vec::new();
    let mut antialiased = Vec::new();
    let mut special_table = String::new();
    for (k, unit) in units.iter().enumerate() {
        match unit {
            Unit::Case(c) => results.push(
                case_of(k, unit)
                    .with_context(|| format!("unit {k} ({}) has no result", c.geometry.name()))?,
            ),
            Unit::Antialiased(_) => antialiased.extend(case_of(k, unit)),
            Unit::Specialization => {
                if let UnitResult::Specialization { table } = by_index[&k] {
                    special_table = table.clone();
                }
            }
        }
    }
    // Each anti-aliasing geometry's plain case, then its settings.
    let mut aa_results: Vec<CaseResult> = Vec::new();
    for geometry in &plan.sweep.aa_geometries {
        let name = geometry.name();
        let plain = results.iter().find(|r| {
            r.case.geometry.name() == name
                && Some(&r.case.lights) == plan.sweep.lights.first()
                && plan.sweep.resolutions.first() == Some(&(r.case.width, r.case.height))
        });
        aa_results.extend(plain.cloned());
        aa_results.extend(
            antialiased
                .iter()
                .filter(|r| r.case.geometry.name() == name)
                .cloned(),
        );
    }

    check_consistency(&results)?;
    check_antialiasing(&aa_results)?;
    let machine = &records[0].1.machine;
    let csv = out.join("results.csv");
    let all: Vec<CaseResult> = results.iter().chain(&antialiased).cloned().collect();
    output::write_atomically(&csv, &to_csv(&all, machine)?)?;
    let table = to_markdown(&results);
    output::write_atomically(&out.join("results.md"), table.as_bytes())?;
    let aa_table = antialias_markdown(&aa_results);
    output::write_atomically(&out.join("antialias.md"), aa_table.as_bytes())?;
    output::write_atomically(&out.join("specialization.md"), special_table.as_bytes())?;

    let mut figures = Vec::new();
    for &(w, h) in &plan.sweep.resolutions {
        for &lights in &plan.sweep.lights {
            let stem = format!("error-vs-time-L{lights}-{w}x{h}");
            let plot = error_plot(&results, lights, w, h);
            plot.write(
                &out.join(format!("{stem}.svg")),
                &out.join(format!("{stem}.png")),
            )?;
            figures.push(stem);
        }
    }
    let mut aa_figures = Vec::new();
    for geometry in &plan.sweep.aa_geometries {
        let stem = format!("silhouette-vs-time-{}", geometry.name());
        let plot = antialias_plot(&aa_results, &geometry.name());
        if plot.series.iter().all(|s| s.points.is_empty()) {
            continue;
        }
        plot.write(
            &out.join(format!("{stem}.svg")),
            &out.join(format!("{stem}.png")),
        )?;
        aa_figures.push(stem);
    }
    // The heat maps, from the shard that ran their case.
    for (dir, record) in records {
        for name in &record.figures {
            let (from, to) = (dir.join(name), out.join(name));
            if from != to {
                // Regular files of bounded size only, as every input (a FIFO would hang).
                let bytes = vkshade::input::read_bytes(
                    &from,
                    "a shard's heat map",
                    MAX_FIGURE_BYTES,
                    "run that shard again",
                )
                .with_context(|| format!("cannot read {}", from.display()))?;
                output::write_atomically(&to, &bytes)?;
            }
        }
    }
    let heat_case = results
        .iter()
        .find(|r| plan.is_heat_case(&r.case))
        .map(|r| r.case.geometry.name());
    console::out(&format!("{table}\n{aa_table}\n{special_table}"))?;
    console::out(&format!(
        "wrote {} and plots, heat maps in {}",
        csv.display(),
        out.display()
    ))?;
    if report {
        write_report(
            &results,
            &special_table,
            (&aa_table, &aa_figures),
            &figures,
            heat_case,
            out,
            &machine.driver,
        )?;
    }
    Ok(())
}
