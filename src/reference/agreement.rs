//! How closely a GPU frame matches the f64 reference of the same mode, on sampled pixels.

use glam::DVec3;

use super::Reference;
use crate::eye::EyeScene;
use crate::frame::Frame;
use crate::shading::{Evaluation, ShadingMode};

/// Outcome of comparing a frame with the reference on sampled pixels.
#[derive(Debug, Clone)]
pub struct Agreement {
    pub compared: usize,
    pub max_error: f64,
    /// Where the largest error is: pixel, reference color, GPU color.
    pub worst: Option<(u32, u32, DVec3, [f32; 4])>,
    /// Pixels the reference covers at its center but the GPU left as background.
    pub uncovered: usize,
}

/// Compare `frame` with the reference for `mode` at every `step`-th pixel, away from silhouettes
/// (the reference must hit the same draw at the pixel center and ±0.5 px around it) and, in
/// flat mode, away from triangle edges (all five points on one triangle), where rasterisation
/// decides. A non-finite GPU value counts as an infinite error.
pub fn agree(eye: &EyeScene, frame: &Frame, mode: ShadingMode, step: u32) -> Agreement {
    let reference = Reference::new(eye);
    let mut out = Agreement {
        compared: 0,
        max_error: 0.0,
        worst: None,
        uncovered: 0,
    };
    for py in (step / 2..frame.height).step_by(step as usize) {
        for px in (step / 2..frame.width).step_by(step as usize) {
            let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
            let Some(center) = reference.hit(x, y) else {
                continue;
            };
            let around = [(-0.5, 0.0), (0.5, 0.0), (0.0, -0.5), (0.0, 0.5)]
                .map(|(dx, dy)| reference.hit(x + dx, y + dy));
            let interior = around.iter().all(|h| {
                h.is_some_and(|h| {
                    h.draw == center.draw
                        && (mode.spec().evaluation != Evaluation::PerTriangle
                            || h.triangle == center.triangle)
                })
            });
            if !interior {
                continue;
            }
            let expect = reference.shade(&center, mode);
            let got = frame.pixel(px, py);
            if got[3] <= 0.5 {
                out.uncovered += 1;
            }
            let err = (0..3)
                .map(|c| {
                    let d = (got[c] as f64 - expect[c]).abs();
                    if d.is_nan() {
                        f64::INFINITY
                    } else {
                        d
                    }
                })
                .fold(0.0, f64::max);
            out.compared += 1;
            if err > out.max_error || out.worst.is_none() {
                out.max_error = out.max_error.max(err);
                out.worst = Some((px, py, expect, got));
            }
        }
    }
    out
}
