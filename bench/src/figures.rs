//! The error-against-time and silhouette-against-time plots of the sweep.

use vkshade::shading::ShadingMode;

use crate::case::{CaseResult, Geometry};
use crate::plot::{Plot, Point, Series};

/// Silhouette RMSE against frame time (with the downsampling), one curve per mode over the
/// anti-aliasing settings of one geometry.
pub fn antialias_plot(aa_results: &[CaseResult], geometry: &str) -> Plot {
    let series = mode_colors()
        .map(|(mode, color)| Series {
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

/// Each lit mode (the ones the sweep measures) with its plot color, from the mode table.
pub fn mode_colors() -> impl Iterator<Item = (ShadingMode, [u8; 3])> {
    ShadingMode::LIT.into_iter().map(|m| (m, m.spec().color))
}

/// Interior RMSE against median frame time over the sphere tessellations, one curve per mode.
pub fn error_plot(results: &[CaseResult], lights: usize, w: u32, h: u32) -> Plot {
    let series = mode_colors()
        .map(|(mode, color)| Series {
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
