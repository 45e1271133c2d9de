//! The sweep split into units of work (its cases, its anti-aliasing settings, the
//! specialisation comparison), a share of them run on one device, and the record a share
//! leaves (`shard.toml`) for `bench --merge`. Unit k belongs to shard k mod N, as images do in
//! `render --batch --shard`: every process computes the same split from the flags alone.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _, Result};
use indicatif::{ProgressBar, ProgressStyle};

use vkshade::antialias::Antialias;
use vkshade::batch::Shard;
use vkshade::gpu::{msaa_sample_counts, Context, ContextOptions};
use vkshade::output;
use vkshade::reference::Truth;

use crate::case::{self, Case, CaseResult, Geometry, ModeResult, Timing};
use crate::console::note;
use crate::machine::{self, Machine};
use crate::project;
use crate::specialization::specialization_table;
use crate::sweep::{sweep, Sweep, SweepSpec};

/// The record's name in a shard's folder.
pub const RECORD: &str = "shard.toml";
/// Bumped when the record's fields change, so an old record is refused, not misread.
const FORMAT: u32 = 1;

/// The sweep and the cases it runs, in the order every shard numbers them.
pub struct Plan {
    pub sweep: Sweep,
    /// Geometry × lights × resolution, without anti-aliasing.
    pub cases: Vec<Case>,
    /// Each anti-aliasing setting on each of the sweep's anti-aliasing geometries (at the
    /// first light count and resolution); each is compared with its plain case in `cases`.
    pub antialiased: Vec<Case>,
}

/// One unit of work.
pub enum Unit<'a> {
    Case(&'a Case),
    Antialiased(&'a Case),
    Specialization,
}

impl Unit<'_> {
    /// What the record calls it; a merge checks the labels match, so records of another
    /// sweep (or another build's sweep) are never paired with the wrong case.
    pub fn label(&self) -> String {
        match self {
            Unit::Case(c) | Unit::Antialiased(c) => format!(
                "{} L{} {}x{} aa={}",
                c.geometry.name(),
                c.lights,
                c.width,
                c.height,
                c.antialias.label()
            ),
            Unit::Specialization => "specialization".into(),
        }
    }
}

impl Plan {
    pub fn new(spec: &SweepSpec) -> Result<Plan> {
        let sweep = sweep(spec);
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
        let models = project::root().join("assets/models");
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
        let mut antialiased = Vec::new();
        if let (Some(&lights), Some(&(width, height))) =
            (sweep.lights.first(), sweep.resolutions.first())
        {
            for geometry in &sweep.aa_geometries {
                for &antialias in &sweep.aa {
                    antialiased.push(Case {
                        geometry: geometry.clone(),
                        lights,
                        width,
                        height,
                        antialias,
                    });
                }
            }
        }
        Ok(Plan {
            sweep,
            cases,
            antialiased,
        })
    }

    /// Every unit, in the order shards number them.
    pub fn units(&self) -> Vec<Unit<'_>> {
        self.cases
            .iter()
            .map(Unit::Case)
            .chain(self.antialiased.iter().map(Unit::Antialiased))
            .chain(std::iter::once(Unit::Specialization))
            .collect()
    }

    /// The case the heat maps show: a coarse sphere, the most lights, the first resolution.
    pub fn is_heat_case(&self, case: &Case) -> bool {
        let sweep = &self.sweep;
        let coarse = sweep.segments.get(1).or(sweep.segments.first());
        matches!(case.geometry, Geometry::Sphere { segments } if Some(&segments) == coarse)
            && case.lights == *sweep.lights.last().unwrap_or(&1)
            && sweep.resolutions.first() == Some(&(case.width, case.height))
            && case.antialias == Antialias::default()
    }
}

/// A case's measured results, without the case (the plan has it).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CaseRecord {
    pub triangles: usize,
    pub floor: Timing,
    pub modes: Vec<ModeResult>,
}

impl CaseRecord {
    pub fn of(result: CaseResult) -> CaseRecord {
        CaseRecord {
            triangles: result.triangles,
            floor: result.floor,
            modes: result.modes,
        }
    }

    pub fn with(&self, case: &Case) -> CaseResult {
        CaseResult {
            case: case.clone(),
            triangles: self.triangles,
            floor: self.floor,
            modes: self.modes.clone(),
        }
    }
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub enum UnitResult {
    Case(Box<CaseRecord>),
    /// An anti-aliasing setting the device does not offer, and why.
    Skipped {
        why: String,
    },
    /// The specialisation comparison's Markdown table.
    Specialization {
        table: String,
    },
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct UnitRecord {
    pub index: usize,
    pub label: String,
    pub result: UnitResult,
}

/// What `bench --shard I/N` leaves in its folder.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ShardRecord {
    pub format: u32,
    pub shard: u32,
    pub of: u32,
    pub spec: SweepSpec,
    pub machine: Machine,
    /// The heat maps and renders this share wrote beside the record (the shard that ran the
    /// heat-map case), by file name.
    pub figures: Vec<String>,
    pub units: Vec<UnitRecord>,
}

impl ShardRecord {
    pub fn shard(&self) -> Shard {
        Shard {
            index: self.shard,
            count: self.of,
        }
    }
}

/// Runs this process's share of the plan's units on the device `context` asks for; the heat
/// maps go to `out`.
pub fn run_share(
    context: &ContextOptions,
    spec: &SweepSpec,
    plan: &Plan,
    share: Shard,
    out: &Path,
) -> Result<ShardRecord> {
    let units = plan.units();
    let mine: Vec<(usize, &Unit)> = units
        .iter()
        .enumerate()
        .filter(|(k, _)| share.contains(*k))
        .collect();
    let ctx = Context::new(context)?;
    let (driver, driver_info) = ctx.driver_info();
    eprintln!(
        "device: {} ({driver}, {driver_info}); shard {share}: {} of {} units",
        ctx.device_name(),
        mine.len(),
        units.len()
    );
    let progress = ProgressBar::new(mine.len() as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed_precise} eta {eta} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // The sphere's and torus's truth is the exact surface: one per (shape, lights, resolution),
    // whatever the tessellation.
    let mut analytic_truths: HashMap<(&str, usize, u32, u32), Truth> = HashMap::new();
    let offered = msaa_sample_counts(&ctx);
    let mut records = Vec::new();
    let mut figures = Vec::new();
    for (done, (index, unit)) in mine.iter().enumerate() {
        let label = unit.label();
        progress.set_message(label.clone());
        let result = match unit {
            Unit::Case(case) | Unit::Antialiased(case) => {
                if !offered.contains(&case.antialias.msaa) {
                    let why = format!("this device offers {offered:?} samples per pixel");
                    eprintln!("SKIPPED {}: {why}", case.antialias.label());
                    UnitResult::Skipped { why }
                } else {
                    let mesh_truth;
                    let truth = match case.geometry.analytic() {
                        Some(shape) => &*analytic_truths
                            .entry((shape, case.lights, case.width, case.height))
                            .or_insert_with(|| case::truth(case, plan.sweep.truth_samples)),
                        None => {
                            mesh_truth = case::truth(case, plan.sweep.truth_samples);
                            &mesh_truth
                        }
                    };
                    let (result, images) = case::run_case(&ctx, case, truth, &plan.sweep.run)?;
                    if plan.is_heat_case(case) {
                        figures = write_heat_maps(case, &truth.to_frame(), &images, out)?;
                    }
                    UnitResult::Case(Box::new(CaseRecord::of(result)))
                }
            }
            Unit::Specialization => UnitResult::Specialization {
                table: specialization_table(&ctx, &plan.sweep, &machine::driver_line(&ctx))?,
            },
        };
        note(&format!("unit {}/{}: {label}", done + 1, mine.len()));
        records.push(UnitRecord {
            index: *index,
            label,
            result,
        });
        progress.inc(1);
    }
    progress.finish_and_clear();
    let report = ctx.validation_report();
    if !report.is_clean() {
        bail!("validation layer: {}", report.messages.join("\n"));
    }
    Ok(ShardRecord {
        format: FORMAT,
        shard: share.index,
        of: share.count,
        spec: spec.clone(),
        machine: Machine::of(&ctx),
        figures,
        units: records,
    })
}

/// The heat-map case's error heat maps and renders, beside the truth's render; returns the
/// file names.
fn write_heat_maps(
    case: &Case,
    truth_frame: &vkshade::frame::Frame,
    images: &case::Images,
    out: &Path,
) -> Result<Vec<String>> {
    let name = case.geometry.name();
    let mut written = Vec::new();
    for (mode, frame) in &images.frames {
        let heat = format!("heat-{name}-{}.png", mode.name());
        output::write_png(
            &out.join(&heat),
            &output::heat_map(frame, truth_frame, 8.0 / 255.0),
        )?;
        let render = format!("render-{name}-{}.png", mode.name());
        output::write_png(&out.join(&render), &output::to_rgb8(frame))?;
        written.extend([heat, render]);
    }
    let truth = format!("render-{name}-truth.png");
    output::write_png(&out.join(&truth), &output::to_rgb8(truth_frame))?;
    written.push(truth);
    Ok(written)
}

pub fn write_record(dir: &Path, record: &ShardRecord) -> Result<()> {
    let text = toml::to_string(record).context("cannot serialise the shard's record")?;
    output::write_atomically(&dir.join(RECORD), text.as_bytes())?;
    Ok(())
}

/// The largest shard record a merge reads (the full sweep's is a few MB).
pub const MAX_RECORD_BYTES: u64 = 256 << 20;

/// A shard's record from its folder, with a fix in the error where it is missing or foreign.
pub fn read_record(dir: &Path) -> Result<(PathBuf, ShardRecord)> {
    let path = dir.join(RECORD);
    // A regular file of bounded size only: a FIFO there would wait for a writer for ever.
    let text = vkshade::input::read_text(
        &path,
        "a shard record",
        MAX_RECORD_BYTES,
        "a record of a sweep is far smaller: give the --out folder of a `bench --shard I/N` run",
    )
    .with_context(|| {
        format!(
            "{}: cannot read it: give the --out folder of a `bench --shard I/N` run",
            path.display()
        )
    })?;
    #[derive(serde::Deserialize)]
    struct Format {
        format: Option<u32>,
    }
    let format = toml::from_str::<Format>(&text).ok().and_then(|f| f.format);
    if format != Some(FORMAT) {
        bail!(
            "{}: record format {format:?}, this bench reads format {FORMAT}: rerun that shard with this bench",
            path.display()
        );
    }
    let record: ShardRecord =
        toml::from_str(&text).with_context(|| format!("{}: not a shard record", path.display()))?;
    Ok((dir.to_path_buf(), record))
}
