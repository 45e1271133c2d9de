//! What the adaptive mode decided in a frame, as a user reads it: how many triangles (and
//! pixels) were shaded per fragment, the bound the criterion promised for the rest, and a
//! promotion map (which triangles went to Phong's list, over the image).

use image::{Rgb, RgbImage};
use rayon::prelude::*;

use crate::frame::Frame;
use crate::reference::Reference;

/// How the adaptive mode's compute pass sorted one triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleSort {
    /// The criterion's bound on |Gouraud − Phong| inside it, in color units (1 = 255 steps);
    /// very large where the criterion does not cover the triangle. For a triangle shaded per
    /// fragment, the pass stops adding lights once the bound passes the tolerance: the value
    /// is then a part of the bound, above the tolerance.
    pub bound: f32,
    /// Shaded per fragment (Phong's list), not per vertex.
    pub per_fragment: bool,
}

/// The sort as glsl/adaptive.comp writes it, one vec4 per triangle (x: the bound, y: 1 where
/// shaded per fragment), from `Renderer::triangle_values` after an adaptive frame.
pub fn sort(values: &[Vec<[f32; 4]>]) -> Vec<Vec<TriangleSort>> {
    values
        .iter()
        .map(|object| {
            object
                .iter()
                .map(|v| TriangleSort {
                    bound: v[0],
                    per_fragment: v[1] != 0.0,
                })
                .collect()
        })
        .collect()
}

/// A frame's sort, summed up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SortSummary {
    pub triangles: usize,
    /// Triangles shaded per fragment.
    pub promoted: usize,
    /// The largest bound among the triangles shaded per vertex, in color units: what the
    /// criterion predicts for |adaptive − Phong| (0 where none is shaded per vertex).
    pub predicted_max: f64,
}

impl SortSummary {
    pub fn of(sort: &[Vec<TriangleSort>]) -> SortSummary {
        let all = || sort.iter().flatten();
        SortSummary {
            triangles: all().count(),
            promoted: all().filter(|t| t.per_fragment).count(),
            predicted_max: all()
                .filter(|t| !t.per_fragment)
                .map(|t| f64::from(t.bound))
                .fold(0.0, f64::max),
        }
    }

    /// The share of triangles shaded per fragment.
    pub fn promoted_share(&self) -> f64 {
        self.promoted as f64 / self.triangles.max(1) as f64
    }
}

/// Per pixel (row-major, at pixel centers): whether the triangle seen there was shaded per
/// fragment; None where no object is hit.
pub fn promoted_pixels(
    reference: &Reference,
    sort: &[Vec<TriangleSort>],
    width: u32,
    height: u32,
) -> Vec<Option<bool>> {
    (0..height)
        .into_par_iter()
        .flat_map_iter(|y| {
            (0..width).map(move |x| {
                reference
                    .hit(x as f64 + 0.5, y as f64 + 0.5)
                    .map(|h| sort[h.draw][h.triangle].per_fragment)
            })
        })
        .collect()
}

/// The promotion map: each covered pixel of `frame` in its brightness, tinted orange where its
/// triangle was shaded per fragment and blue where per vertex; the background dark.
pub fn promotion_map(frame: &Frame, promoted: &[Option<bool>]) -> RgbImage {
    let mut image = RgbImage::new(frame.width, frame.height);
    for (i, (pixel, p)) in image.pixels_mut().zip(promoted).enumerate() {
        let c = frame.pixels[i];
        let luma = (0.3 * c[0] + 0.59 * c[1] + 0.11 * c[2]).clamp(0.0, 1.0);
        // Brightness from 35% to 100%, so dark regions still show their class.
        let k = 0.35 + 0.65 * luma;
        let tint = match p {
            Some(true) => [1.0, 0.55, 0.1],
            Some(false) => [0.25, 0.5, 1.0],
            None => [0.08, 0.08, 0.08],
        };
        let k = if p.is_some() { k } else { 1.0 };
        *pixel = Rgb(tint.map(|t| (t * k * 255.0).round() as u8));
    }
    image
}
