//! The sweep: which cases (geometry × lights × resolution, and the anti-aliasing axis) the
//! flags that define it ask for, and the consistency checks its results must pass. `shard`
//! runs it (all of it, or a share) and `merge` writes its CSV, tables and plots.

use anyhow::{bail, Result};

use vkshade::antialias::{Antialias, Filter};
use vkshade::shading::ShadingMode;

use crate::case::{mode, CaseResult, Geometry, RunOptions};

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

/// The flags that define a sweep. Every shard records them, so a merge rebuilds the same sweep
/// and refuses shards of different ones.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepSpec {
    pub quick: bool,
    pub frames: Option<usize>,
    pub segments: Option<Vec<u32>>,
    pub torus: Option<Vec<u32>>,
    pub no_torus: bool,
    pub lights: Option<Vec<usize>>,
    pub size: Option<Vec<(u32, u32)>>,
    pub no_meshes: bool,
    pub no_aa: bool,
    pub no_depth_prepass: bool,
    pub adaptive_tolerance: f64,
}

pub fn sweep(args: &SweepSpec) -> Sweep {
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

pub fn default_sweep(args: &SweepSpec) -> Sweep {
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
                adaptive_tolerance: args.adaptive_tolerance,
            },
            special: RunOptions {
                warmup: 1,
                frames: args.frames.unwrap_or(5),
                depth_prepass: !args.no_depth_prepass,
                adaptive_tolerance: args.adaptive_tolerance,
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
                adaptive_tolerance: args.adaptive_tolerance,
            },
            special: RunOptions {
                warmup: 5,
                frames: args.frames.unwrap_or(40),
                depth_prepass: !args.no_depth_prepass,
                adaptive_tolerance: args.adaptive_tolerance,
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
