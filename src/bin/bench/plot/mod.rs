//! Log–log plots of error against run time: one curve per shading mode, the Pareto front over
//! all of them marked, as hand-written SVG and as a PNG drawn pixel by pixel.
//!
//! Both outputs render one display list (`Shape`s) built once by `Plot::shapes`, so the SVG and
//! the PNG show the same ticks, the same legend corner and the same label positions.
//!
//! Only points with finite, positive `x` and `y` can sit on log axes: the others are skipped
//! when plotting (they still count in [`pareto_front`], which only ignores NaN).
//!
//! Here: the data types, the Pareto front and the layout of a plot into shapes. `layout` holds
//! the axes, ticks, legend and label placement; `shape` the display list; `svg` and `png` draw it.

mod layout;
mod png;
mod shape;
mod svg;
#[cfg(test)]
mod tests;

use std::path::Path;

use image::{Rgb, RgbImage};

use vkshade::error::Result;
use vkshade::output;

use layout::{
    axis_ticks, crisp, legend_box, legend_shapes, log_range, place_label, samples, text_width,
    Axes, Box2, FRAME, FRONT, GLYPH_H, GLYPH_W, GRID_MAJOR, GRID_MINOR, MARKER_R, RING_R, TEXT,
    TICK_MAJOR, TICK_MINOR, WHITE,
};
use png::Canvas;
use shape::{line, marker, ring, text, Anchor, Shape, Style};
use svg::render_svg;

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

/// A log–log plot. Non-ASCII characters are drawn as '?' in the PNG (the bitmap font here
/// holds Basic Latin only); the SVG keeps them.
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
    pub fn to_svg(&self, width: u32, height: u32) -> String {
        let (width, height) = (width.max(1), height.max(1));
        render_svg(&self.shapes(width, height), width, height)
    }

    /// The plot drawn into an RGB image of `width` × `height` pixels (each at least 1) on white.
    pub fn to_png(&self, width: u32, height: u32) -> RgbImage {
        let (width, height) = (width.max(1), height.max(1));
        let mut canvas = Canvas(RgbImage::from_pixel(width, height, Rgb(WHITE)));
        for shape in &self.shapes(width, height) {
            canvas.draw(shape);
        }
        canvas.0
    }

    /// Write the plot at [`DEFAULT_WIDTH`] × [`DEFAULT_HEIGHT`] as SVG to `svg_path` and as PNG
    /// to `png_path`, each replaced whole or not at all.
    pub fn write(&self, svg_path: &Path, png_path: &Path) -> Result<()> {
        let svg = self.to_svg(DEFAULT_WIDTH, DEFAULT_HEIGHT);
        output::write_atomically(svg_path, svg.as_bytes())?;
        output::write_png(png_path, &self.to_png(DEFAULT_WIDTH, DEFAULT_HEIGHT))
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

    /// Where the plot frame sits and how data map into it.
    fn axes(&self, width: u32, height: u32) -> Axes {
        let (w, h) = (f64::from(width), f64::from(height));
        let pts = self.plottable();
        let all = || pts.iter().flatten();
        let (x_lo, x_hi) = log_range(all().map(|p| p.x));
        let (y_lo, y_hi) = log_range(all().map(|p| p.y));

        let top = if self.title.is_empty() { 16.0 } else { 40.0 };
        let below = TICK_MAJOR + 4.0 + GLYPH_H + if self.x_label.is_empty() { 8.0 } else { 32.0 };
        let bottom = (h - below).round().max(top + 1.0);
        let y_ppd = (bottom - top) / (y_hi - y_lo);
        let y_ticks = axis_ticks(y_lo, y_hi, y_ppd, GLYPH_H + 6.0);
        let y_label_w = y_ticks
            .iter()
            .filter_map(|t| t.label.as_ref())
            .map(|l| text_width(l))
            .fold(0.0, f64::max);
        let left_text = if self.y_label.is_empty() { 8.0 } else { 36.0 };
        let left = (left_text + y_label_w + TICK_MAJOR + 4.0).round();
        let right = (w - 24.0).round().max(left + 1.0);
        let x_ppd = (right - left) / (x_hi - x_lo);
        let x_ticks = axis_ticks(x_lo, x_hi, x_ppd, 5.0 * GLYPH_W + 14.0);
        Axes {
            left: left + 0.5,
            right: right + 0.5,
            top: top + 0.5,
            bottom: bottom + 0.5,
            x_lo,
            y_lo,
            x_ppd,
            y_ppd,
            x_ticks,
            y_ticks,
        }
    }

    /// The display list both renderers draw, back to front.
    fn shapes(&self, width: u32, height: u32) -> Vec<Shape> {
        let (w, h) = (f64::from(width), f64::from(height));
        let ax = self.axes(width, height);
        let mut out = vec![Shape::Rect {
            min: (0.0, 0.0),
            max: (w, h),
            fill: Some(WHITE),
            stroke: None,
        }];

        // Grid, frame, ticks and their labels.
        for t in &ax.x_ticks {
            let x = crisp(ax.px(t.log_value, ax.y_lo).0);
            let grid = if t.major || t.label.is_some() {
                GRID_MAJOR
            } else {
                GRID_MINOR
            };
            out.push(line((x, ax.top), (x, ax.bottom), grid, 1.0));
            let len = if t.major { TICK_MAJOR } else { TICK_MINOR };
            out.push(line((x, ax.bottom), (x, ax.bottom + len), FRAME, 1.0));
            if let Some(l) = &t.label {
                let y = ax.bottom + TICK_MAJOR + 4.0 + GLYPH_H / 2.0;
                out.push(text((x, y), l, Anchor::Middle, Style::Label, TEXT));
            }
        }
        for t in &ax.y_ticks {
            let y = crisp(ax.px(0.0, t.log_value).1);
            let grid = if t.major || t.label.is_some() {
                GRID_MAJOR
            } else {
                GRID_MINOR
            };
            out.push(line((ax.left, y), (ax.right, y), grid, 1.0));
            let len = if t.major { TICK_MAJOR } else { TICK_MINOR };
            out.push(line((ax.left - len, y), (ax.left, y), FRAME, 1.0));
            if let Some(l) = &t.label {
                let x = ax.left - TICK_MAJOR - 4.0;
                out.push(text((x, y), l, Anchor::End, Style::Label, TEXT));
            }
        }
        out.push(Shape::Rect {
            min: (ax.left, ax.top),
            max: (ax.right, ax.bottom),
            fill: None,
            stroke: Some((FRAME, 1.0)),
        });

        // Data in pixels.
        let pts = self.plottable();
        let series_px: Vec<Vec<(f64, f64)>> = pts
            .iter()
            .map(|s| s.iter().map(|p| ax.data_px(p.x, p.y)).collect())
            .collect();
        let front_px: Vec<(f64, f64)> = pareto_front(&self.series)
            .into_iter()
            .map(|(s, i)| &self.series[s].points[i])
            .filter(|p| plottable(p))
            .map(|p| ax.data_px(p.x, p.y))
            .collect();
        let mut step = Vec::with_capacity(front_px.len() * 2);
        for (k, &p) in front_px.iter().enumerate() {
            if let Some(&prev) = k.checked_sub(1).and_then(|k| front_px.get(k)) {
                step.push((p.0, prev.1));
            }
            step.push(p);
        }

        if step.len() >= 2 {
            out.push(Shape::Polyline {
                points: step.clone(),
                color: FRONT,
                width: 1.5,
                dashed: true,
            });
        }
        for (s, px) in self.series.iter().zip(&series_px) {
            if px.len() >= 2 {
                out.push(Shape::Polyline {
                    points: px.clone(),
                    color: s.color,
                    width: 2.0,
                    dashed: false,
                });
            }
        }
        for (s, px) in self.series.iter().zip(&series_px) {
            out.extend(px.iter().map(|&c| marker(c, s.color)));
        }
        out.extend(front_px.iter().map(|&c| ring(c)));

        // Legend, in the corner of the frame that hides the least data.
        let mut entries: Vec<(&str, Option<[u8; 3]>)> = self
            .series
            .iter()
            .filter(|s| !s.name.is_empty())
            .map(|s| (s.name.as_str(), Some(s.color)))
            .collect();
        if !front_px.is_empty() {
            entries.push(("Pareto front", None));
        }
        let mut obstacles: Vec<(f64, f64)> = Vec::new();
        for px in series_px.iter().chain([&step]) {
            obstacles.extend(px.iter().copied());
            for pair in px.windows(2) {
                obstacles.extend(samples(pair[0], pair[1], 6.0));
            }
        }
        let legend = (!entries.is_empty()).then(|| legend_box(&ax, &entries, &obstacles));
        if let Some(b) = &legend {
            out.extend(legend_shapes(b, &entries));
        }

        // Point labels, each where it hides the least of the markers, labels, legend and lines.
        let mut taken: Vec<Box2> = series_px
            .iter()
            .flatten()
            .map(|&(x, y)| Box2::around((x, y), MARKER_R + 1.0, MARKER_R + 1.0))
            .chain(
                front_px
                    .iter()
                    .map(|&c| Box2::around(c, RING_R + 1.0, RING_R + 1.0)),
            )
            .collect();
        taken.extend(legend.map(|b| b.rect));
        let frame = Box2 {
            min: (ax.left, ax.top),
            max: (ax.right, ax.bottom),
        };
        for ((s, pts), px) in self.series.iter().zip(&pts).zip(&series_px) {
            let color = s.color.map(|c| (f64::from(c) * 0.6) as u8);
            for (p, &c) in pts.iter().zip(px) {
                if p.label.is_empty() {
                    continue;
                }
                let (at, anchor, rect) = place_label(c, &p.label, &taken, &obstacles, &frame);
                taken.push(rect);
                out.push(text(at, &p.label, anchor, Style::Small, color));
            }
        }

        // Axis labels and title.
        if !self.x_label.is_empty() {
            let y = ax.bottom + TICK_MAJOR + 4.0 + GLYPH_H + 16.0;
            let x = (ax.left + ax.right) / 2.0;
            out.push(text(
                (x, y),
                &self.x_label,
                Anchor::Middle,
                Style::Label,
                TEXT,
            ));
        }
        if !self.y_label.is_empty() {
            let y = (ax.top + ax.bottom) / 2.0;
            let mut t = text((16.0, y), &self.y_label, Anchor::Middle, Style::Label, TEXT);
            if let Shape::Text(l) = &mut t {
                l.vertical = true;
            }
            out.push(t);
        }
        if !self.title.is_empty() {
            out.push(text(
                (w / 2.0, 20.0),
                &self.title,
                Anchor::Middle,
                Style::Title,
                TEXT,
            ));
        }
        out
    }
}

fn plottable(p: &Point) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.x > 0.0 && p.y > 0.0
}
