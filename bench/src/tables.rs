//! The sweep's results as `results.csv` (csv + serde) and Markdown tables.

use std::fmt::Write as _;

use anyhow::Result;

use vkshade::antialias::Antialias;

use crate::case::{self, mode, CaseResult};
use crate::machine::Machine;

/// The anti-aliasing axis: per setting and mode, time and silhouette error beside the same
/// case without anti-aliasing.
pub fn antialias_markdown(aa_results: &[CaseResult]) -> String {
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

/// One row of `results.csv`: a case and one program (the floor or a shading mode). The field
/// names are the header and their order the columns'; the error columns are empty on the
/// floor's rows.
#[derive(serde::Serialize)]
pub struct CsvRow {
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
    /// Where the row was measured (`bench --merge` refuses shards of different machines).
    device: String,
    driver: String,
    cpu: String,
    build: String,
}

impl CsvRow {
    /// The case's columns and one program's timing; the error columns empty.
    fn timing(
        r: &CaseResult,
        program: &'static str,
        t: &case::Timing,
        ratio: f64,
        machine: &Machine,
    ) -> CsvRow {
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
            device: machine.device.clone(),
            driver: machine.driver.clone(),
            cpu: machine.cpu.clone(),
            build: machine.build.clone(),
        }
    }

    fn mode(r: &CaseResult, m: &case::ModeResult, machine: &Machine) -> CsvRow {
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
            ..CsvRow::timing(r, m.mode.name(), &m.timing, r.ratio_to_floor(m), machine)
        }
    }
}

/// `results.csv`: per case, the floor's row and one row per mode, each naming the machine.
pub fn to_csv(results: &[CaseResult], machine: &Machine) -> Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for r in results {
        writer.serialize(CsvRow::timing(r, "floor", &r.floor, 1.0, machine))?;
        for m in &r.modes {
            writer.serialize(CsvRow::mode(r, m, machine))?;
        }
    }
    Ok(writer.into_inner().map_err(|e| e.into_error())?)
}

pub fn to_markdown(results: &[CaseResult]) -> String {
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
