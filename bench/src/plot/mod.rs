//! Log–log plots of error against run time: one curve per shading mode, the Pareto front over
//! all of them marked, as SVG and PNG through plotters.
//!
//! Both outputs are drawn by one function (`chart::draw`) on plotters' SVG and bitmap back ends,
//! with the font shipped in `assets/fonts/`, so they show the same ticks, legend and labels.
//!
//! Only points with finite, positive `x` and `y` can sit on log axes: the others are skipped
//! when plotting (they still count in [`pareto_front`], which only ignores NaN).
//!
//! Here: the data types, the Pareto front and the two outputs. `chart` draws a plot; `labels`
//! places the legend and the point labels where they hide the least.

mod chart;
mod labels;
#[cfg(test)]
mod tests;

use std::path::Path;

use image::RgbImage;
use plotters::prelude::*;

use vkshade::error::{Error, Result};
use vkshade::output;

/// The size [`Plot::write`] draws at.
pub const DEFAULT_WIDTH: u32 = 900;
pub const DEFAULT_HEIGHT: u32 = 600;

/// One measurement: `x` is the run time (ms), `y` the error; `label` (say "s64" for a
/// tessellation level) is written next to the marker unless it is empty.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub label: String,
}

impl Point {
    #[cfg(test)]
    pub fn new(x: f64, y: f64, label: impl Into<String>) -> Self {
        Self {
            x,
            y,
            label: label.into(),
        }
    }
}

/// One curve (a shading mode): markers joined by a line in `x` order.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub color: [u8; 3],
    pub points: Vec<Point>,
}

/// A log–log plot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Indices `(series, point)` of the points on the Pareto front over all series: those that no
/// other point dominates, where `q` dominates `p` when `q.x <= p.x` and `q.y <= p.y` with one of
/// the two strictly less. Equal points do not dominate each other, so duplicates on the front
/// are all returned. Points with a NaN coordinate are ignored; infinities, zero and negative
/// values take part as the numbers they are. Sorted by `x`, then `y`, then index.
pub fn pareto_front(series: &[Series]) -> Vec<(usize, usize)> {
    let mut all: Vec<(f64, f64, usize, usize)> = series
        .iter()
        .enumerate()
        .flat_map(|(s, ser)| {
            ser.points
                .iter()
                .enumerate()
                .filter(|(_, p)| !p.x.is_nan() && !p.y.is_nan())
                // `+ 0.0` turns -0.0 into 0.0, so equal numbers sort and group as one.
                .map(move |(i, p)| (p.x + 0.0, p.y + 0.0, s, i))
        })
        .collect();
    all.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then(a.1.total_cmp(&b.1))
            .then((a.2, a.3).cmp(&(b.2, b.3)))
    });
    // Sweep in (x, y) order: a group of equal points is dominated exactly when some point
    // before the group (smaller x, or equal x and smaller y) has y <= the group's y.
    let mut front = Vec::new();
    let mut best_y: Option<f64> = None;
    let mut i = 0;
    while i < all.len() {
        let (x, y) = (all[i].0, all[i].1);
        let mut j = i + 1;
        while j < all.len() && all[j].0 == x && all[j].1 == y {
            j += 1;
        }
        if best_y.is_none_or(|b| y < b) {
            front.extend(all[i..j].iter().map(|p| (p.2, p.3)));
            best_y = Some(y);
        }
        i = j;
    }
    front
}

impl Plot {
    /// The plot as a standalone SVG document of `width` × `height` pixels.
    pub fn to_svg(&self, width: u32, height: u32) -> Result<String> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (width.max(1), height.max(1)));
            chart::draw(self, root.into_drawing_area()).map_err(drawing)?;
        }
        Ok(svg)
    }

    /// The plot drawn into an RGB image of `width` × `height` pixels (each at least 1) on white.
    pub fn to_png(&self, width: u32, height: u32) -> Result<RgbImage> {
        let (width, height) = (width.max(1), height.max(1));
        let mut rgb = vec![255u8; width as usize * height as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (width, height));
            chart::draw(self, root.into_drawing_area()).map_err(drawing)?;
        }
        RgbImage::from_raw(width, height, rgb)
            .ok_or_else(|| Error::Internal("plot buffer has the wrong size".into()))
    }

    /// Write the plot at [`DEFAULT_WIDTH`] × [`DEFAULT_HEIGHT`] as SVG to `svg_path` and as PNG
    /// to `png_path`, each replaced whole or not at all.
    pub fn write(&self, svg_path: &Path, png_path: &Path) -> Result<()> {
        let svg = self.to_svg(DEFAULT_WIDTH, DEFAULT_HEIGHT)?;
        output::write_atomically(svg_path, svg.as_bytes())?;
        output::write_png(png_path, &self.to_png(DEFAULT_WIDTH, DEFAULT_HEIGHT)?)
    }

    /// The plottable points of each series (finite, positive x and y), sorted by x; the sort
    /// is stable, so equal times keep their sweep order.
    fn plottable(&self) -> Vec<Vec<&Point>> {
        self.series
            .iter()
            .map(|s| {
                let mut pts: Vec<&Point> = s.points.iter().filter(|p| plottable(p)).collect();
                pts.sort_by(|a, b| a.x.total_cmp(&b.x));
                pts
            })
            .collect()
    }

    /// The plottable points of the Pareto front, in x order.
    fn front(&self) -> Vec<(f64, f64)> {
        pareto_front(&self.series)
            .into_iter()
            .map(|(s, i)| &self.series[s].points[i])
            .filter(|p| plottable(p))
            .map(|p| (p.x, p.y))
            .collect()
    }
}

fn plottable(p: &Point) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.x > 0.0 && p.y > 0.0
}

fn drawing(e: impl std::fmt::Display) -> Error {
    Error::Internal(format!("drawing a plot: {e}"))
}
