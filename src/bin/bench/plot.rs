//! Log–log plots of error against run time: one curve per shading mode, the Pareto front over
//! all of them marked, as hand-written SVG and as a PNG drawn pixel by pixel.
//!
//! Both outputs render one display list (`Shape`s) built once by `Plot::shapes`, so the SVG and
//! the PNG show the same ticks, the same legend corner and the same label positions.
//!
//! Only points with finite, positive `x` and `y` can sit on log axes: the others are skipped
//! when plotting (they still count in [`pareto_front`], which only ignores NaN).

use std::fmt::Write as _;
use std::path::Path;

use image::{Rgb, RgbImage};

use vkshade::error::Result;
use vkshade::output;
use vkshade::text;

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

// ---- Layout -------------------------------------------------------------------------------

type Color = [u8; 3];
const WHITE: Color = [255, 255, 255];
const TEXT: Color = [20, 20, 20];
const FRAME: Color = [60, 60, 60];
const FRONT: Color = [0, 0, 0];
const GRID_MAJOR: Color = [215, 215, 215];
const GRID_MINOR: Color = [238, 238, 238];
const LEGEND_EDGE: Color = [150, 150, 150];

const GLYPH_W: f64 = text::GLYPH_WIDTH as f64;
const GLYPH_H: f64 = text::LINE_HEIGHT as f64;

const TICK_MAJOR: f64 = 6.0;
const TICK_MINOR: f64 = 3.0;
const MARKER_R: f64 = 4.0;
const RING_R: f64 = 7.5;
const DASH: (f64, f64) = (6.0, 4.0);
/// Log axes span at least this many decades, so one point or equal points still get ticks.
const MIN_DECADES: f64 = 1.0;

/// The frame (pixel edges, on half pixels so 1 px lines are crisp) and the data mapping.
struct Axes {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    /// log10 of the data at the left and bottom edges.
    x_lo: f64,
    y_lo: f64,
    /// Pixels per decade.
    x_ppd: f64,
    y_ppd: f64,
    x_ticks: Vec<Tick>,
    y_ticks: Vec<Tick>,
}

impl Axes {
    /// Pixel position of log10 coordinates.
    fn px(&self, log_x: f64, log_y: f64) -> (f64, f64) {
        (
            self.left + (log_x - self.x_lo) * self.x_ppd,
            self.bottom - (log_y - self.y_lo) * self.y_ppd,
        )
    }

    /// Pixel position of a (plottable) data point.
    fn data_px(&self, x: f64, y: f64) -> (f64, f64) {
        self.px(x.log10(), y.log10())
    }
}

struct Tick {
    log_value: f64,
    /// A labelled decade (10^k): a long tick and a darker grid line.
    major: bool,
    label: Option<String>,
}

/// The log10 range [lo, hi] to show for `values` (all finite and positive), padded by a little;
/// at least [`MIN_DECADES`] wide, and 1..10 when there are no values.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .map(f64::log10)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, MIN_DECADES);
    }
    let pad = ((hi - lo) * 0.06).max(0.05);
    let (lo, hi) = (lo - pad, hi + pad);
    if hi - lo < MIN_DECADES {
        let mid = (lo + hi) / 2.0;
        (mid - MIN_DECADES / 2.0, mid + MIN_DECADES / 2.0)
    } else {
        (lo, hi)
    }
}

/// Ticks for a log axis over log10 range [lo, hi] at `ppd` pixels per decade, where labels need
/// `gap` pixels between centres. Decades are labelled, or every 2nd, 3rd, 5th, 10th... when they
/// crowd (the others then get short ticks while there is room); a range holding fewer than two
/// decades also labels 2 and 5 × 10^k; minor ticks at 2..9 × 10^k appear when there is room.
fn axis_ticks(lo: f64, hi: f64, ppd: f64, gap: f64) -> Vec<Tick> {
    const EPS: f64 = 1e-9;
    let inside = |v: f64| v >= lo - EPS && v <= hi + EPS;
    let (k_lo, k_hi) = (lo.floor() as i32, hi.ceil() as i32);
    let need = (gap / ppd).ceil().max(1.0);
    let step = [1, 2, 3, 5, 10, 20, 25, 50, 100]
        .into_iter()
        .find(|&s| f64::from(s) >= need)
        .unwrap_or(need.min(1e6) as i32);
    let decades = (k_lo..=k_hi).filter(|&k| inside(f64::from(k))).count();
    let label_125 = step == 1 && decades < 2 && ppd * 2f64.log10() >= gap;
    let minor = step == 1 && ppd >= 40.0;
    let mut ticks = Vec::new();
    for k in k_lo..=k_hi {
        for m in 1..=9u8 {
            let v = f64::from(k) + f64::from(m).log10();
            if !inside(v) {
                continue;
            }
            if m == 1 {
                let labelled = k.rem_euclid(step) == 0;
                if labelled || ppd >= 8.0 {
                    ticks.push(Tick {
                        log_value: v,
                        major: labelled,
                        label: labelled.then(|| tick_label(m, k)),
                    });
                }
            } else if minor {
                let labelled = label_125 && (m == 2 || m == 5);
                ticks.push(Tick {
                    log_value: v,
                    major: false,
                    label: labelled.then(|| tick_label(m, k)),
                });
            }
        }
    }
    ticks
}

/// `m` × 10^`k` written short: plain decimals from 0.001 to 9000, else "1e-4", "5e6".
fn tick_label(m: u8, k: i32) -> String {
    match k {
        0..=3 => format!("{m}{}", "0".repeat(k as usize)),
        -3..=-1 => format!("0.{}{m}", "0".repeat((-k - 1) as usize)),
        _ => format!("{m}e{k}"),
    }
}

/// Snap to a pixel centre, so 1 px lines in the SVG are not smeared over two pixels.
fn crisp(v: f64) -> f64 {
    v.floor() + 0.5
}

fn text_width(s: &str) -> f64 {
    f64::from(text::text_width(s))
}

/// Points every `spacing` pixels along a segment (endpoints excluded).
fn samples(a: (f64, f64), b: (f64, f64), spacing: f64) -> impl Iterator<Item = (f64, f64)> {
    let n = ((b.0 - a.0).hypot(b.1 - a.1) / spacing).ceil().min(1e4) as usize;
    (1..n).map(move |i| {
        let t = i as f64 / n as f64;
        (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Box2 {
    min: (f64, f64),
    max: (f64, f64),
}

impl Box2 {
    fn around(c: (f64, f64), half_w: f64, half_h: f64) -> Self {
        Self {
            min: (c.0 - half_w, c.1 - half_h),
            max: (c.0 + half_w, c.1 + half_h),
        }
    }
    fn overlaps(&self, o: &Box2) -> bool {
        self.min.0 < o.max.0 && o.min.0 < self.max.0 && self.min.1 < o.max.1 && o.min.1 < self.max.1
    }
    fn contains_box(&self, o: &Box2) -> bool {
        o.min.0 >= self.min.0
            && o.max.0 <= self.max.0
            && o.min.1 >= self.min.1
            && o.max.1 <= self.max.1
    }
    fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.min.0 && p.0 <= self.max.0 && p.1 >= self.min.1 && p.1 <= self.max.1
    }
}

const LEGEND_ROW: f64 = 20.0;
const LEGEND_PAD: f64 = 8.0;
const LEGEND_SAMPLE: f64 = 28.0;

struct Legend {
    rect: Box2,
}

/// The legend box in whichever inside corner of the frame covers the fewest `obstacles`
/// (markers and points along the lines); ties go to top right, top left, bottom left.
fn legend_box(ax: &Axes, entries: &[(&str, Option<Color>)], obstacles: &[(f64, f64)]) -> Legend {
    let names = entries.iter().map(|e| text_width(e.0)).fold(0.0, f64::max);
    let w = LEGEND_PAD * 2.0 + LEGEND_SAMPLE + 8.0 + names;
    let h = LEGEND_PAD * 2.0 + LEGEND_ROW * entries.len() as f64;
    let inset = 10.0;
    let (l, r) = (ax.left + inset, ax.right - inset - w);
    let (t, b) = (ax.top + inset, ax.bottom - inset - h);
    let corners = [(r, t), (l, t), (l, b), (r, b)];
    let rect = corners
        .iter()
        .map(|&(x, y)| Box2 {
            min: (x.round(), y.round()),
            max: ((x + w).round(), (y + h).round()),
        })
        .min_by_key(|b| {
            let grown = Box2::around(
                ((b.min.0 + b.max.0) / 2.0, (b.min.1 + b.max.1) / 2.0),
                w / 2.0 + RING_R,
                h / 2.0 + RING_R,
            );
            obstacles.iter().filter(|&&p| grown.contains(p)).count()
        })
        .unwrap_or(Box2 {
            min: (l, t),
            max: (l + w, t + h),
        });
    Legend { rect }
}

fn legend_shapes(legend: &Legend, entries: &[(&str, Option<Color>)]) -> Vec<Shape> {
    let b = legend.rect;
    let mut out = vec![Shape::Rect {
        min: (b.min.0 + 0.5, b.min.1 + 0.5),
        max: (b.max.0 + 0.5, b.max.1 + 0.5),
        fill: Some(WHITE),
        stroke: Some((LEGEND_EDGE, 1.0)),
    }];
    let x0 = b.min.0 + LEGEND_PAD;
    for (i, (name, color)) in entries.iter().enumerate() {
        let y = (b.min.1 + LEGEND_PAD + LEGEND_ROW * (i as f64 + 0.5)).floor() + 0.5;
        let (a, z, mid) = (
            (x0, y),
            (x0 + LEGEND_SAMPLE, y),
            (x0 + LEGEND_SAMPLE / 2.0, y),
        );
        match color {
            Some(c) => {
                out.push(Shape::Polyline {
                    points: vec![a, z],
                    color: *c,
                    width: 2.0,
                    dashed: false,
                });
                out.push(marker(mid, *c));
            }
            None => {
                out.push(Shape::Polyline {
                    points: vec![a, z],
                    color: FRONT,
                    width: 1.5,
                    dashed: true,
                });
                out.push(ring(mid));
            }
        }
        let at = (x0 + LEGEND_SAMPLE + 8.0, y);
        out.push(text(at, name, Anchor::Start, Style::Label, TEXT));
    }
    out
}

/// Where the label of the marker at `c` goes: of eight spots around it, the first with the
/// lowest cost, where leaving `frame` costs most, overlapping a box in `taken` (markers, rings,
/// labels, the legend) next, and covering one of `line_points` (samples along the lines) least.
fn place_label(
    c: (f64, f64),
    label: &str,
    taken: &[Box2],
    line_points: &[(f64, f64)],
    frame: &Box2,
) -> ((f64, f64), Anchor, Box2) {
    let w = text_width(label);
    let (dx, dy) = (RING_R + 2.0, GLYPH_H / 2.0 + 2.0);
    let spots = [
        ((c.0 + dx, c.1 - dy), Anchor::Start),
        ((c.0 + dx, c.1 + dy), Anchor::Start),
        ((c.0 - dx, c.1 - dy), Anchor::End),
        ((c.0 - dx, c.1 + dy), Anchor::End),
        ((c.0 + dx, c.1), Anchor::Start),
        ((c.0 - dx, c.1), Anchor::End),
        ((c.0, c.1 - dy - 4.0), Anchor::Middle),
        ((c.0, c.1 + dy + 4.0), Anchor::Middle),
    ];
    let placed = spots.map(|(at, anchor)| {
        let x0 = match anchor {
            Anchor::Start => at.0,
            Anchor::Middle => at.0 - w / 2.0,
            Anchor::End => at.0 - w,
        };
        let rect = Box2 {
            min: (x0, at.1 - 6.0),
            max: (x0 + w, at.1 + 6.0),
        };
        let hits = 10 * taken.iter().filter(|t| t.overlaps(&rect)).count()
            + line_points.iter().filter(|&&p| rect.contains(p)).count()
            + if frame.contains_box(&rect) { 0 } else { 10_000 };
        (at, anchor, rect, hits)
    });
    let best = placed
        .iter()
        .min_by_key(|p| p.3)
        .copied()
        .unwrap_or(placed[0]);
    (best.0, best.1, best.2)
}

// ---- Display list -------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq)]
enum Anchor {
    Start,
    Middle,
    End,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Style {
    Title,
    Label,
    Small,
}

#[derive(Debug, Clone, PartialEq)]
struct Label {
    /// Anchor point; vertically the middle of a capital letter.
    at: (f64, f64),
    text: String,
    anchor: Anchor,
    style: Style,
    color: Color,
    /// Rotated a quarter turn anticlockwise, reading bottom to top.
    vertical: bool,
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Line {
        from: (f64, f64),
        to: (f64, f64),
        color: Color,
        width: f64,
    },
    Polyline {
        points: Vec<(f64, f64)>,
        color: Color,
        width: f64,
        dashed: bool,
    },
    Circle {
        center: (f64, f64),
        radius: f64,
        fill: Option<Color>,
        stroke: Option<(Color, f64)>,
    },
    Rect {
        min: (f64, f64),
        max: (f64, f64),
        fill: Option<Color>,
        stroke: Option<(Color, f64)>,
    },
    Text(Label),
}

fn line(from: (f64, f64), to: (f64, f64), color: Color, width: f64) -> Shape {
    Shape::Line {
        from,
        to,
        color,
        width,
    }
}

fn marker(center: (f64, f64), color: Color) -> Shape {
    Shape::Circle {
        center,
        radius: MARKER_R,
        fill: Some(color),
        stroke: Some((WHITE, 1.0)),
    }
}

fn ring(center: (f64, f64)) -> Shape {
    Shape::Circle {
        center,
        radius: RING_R,
        fill: None,
        stroke: Some((FRONT, 1.5)),
    }
}

fn text(at: (f64, f64), s: &str, anchor: Anchor, style: Style, color: Color) -> Shape {
    Shape::Text(Label {
        at,
        text: s.to_owned(),
        anchor,
        style,
        color,
        vertical: false,
    })
}

// ---- SVG ----------------------------------------------------------------------------------

fn render_svg(shapes: &[Shape], width: u32, height: u32) -> String {
    let mut s = String::new();
    // `write!` into a String cannot fail.
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif">"#
    );
    for shape in shapes {
        let _ = match shape {
            Shape::Line {
                from,
                to,
                color,
                width,
            } => writeln!(
                s,
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="{width}"/>"#,
                num(from.0),
                num(from.1),
                num(to.0),
                num(to.1),
                hex(*color)
            ),
            Shape::Polyline {
                points,
                color,
                width,
                dashed,
            } => {
                let pts: Vec<String> = points
                    .iter()
                    .map(|p| format!("{},{}", num(p.0), num(p.1)))
                    .collect();
                let dash = if *dashed {
                    format!(r#" stroke-dasharray="{} {}""#, DASH.0, DASH.1)
                } else {
                    String::new()
                };
                writeln!(
                    s,
                    r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{width}" stroke-linejoin="round"{dash}/>"#,
                    pts.join(" "),
                    hex(*color)
                )
            }
            Shape::Circle {
                center,
                radius,
                fill,
                stroke,
            } => writeln!(
                s,
                r#"<circle cx="{}" cy="{}" r="{radius}"{}/>"#,
                num(center.0),
                num(center.1),
                paint(*fill, *stroke)
            ),
            Shape::Rect {
                min,
                max,
                fill,
                stroke,
            } => writeln!(
                s,
                r#"<rect x="{}" y="{}" width="{}" height="{}"{}/>"#,
                num(min.0),
                num(min.1),
                num(max.0 - min.0),
                num(max.1 - min.1),
                paint(*fill, *stroke)
            ),
            Shape::Text(l) => {
                let (size, weight) = match l.style {
                    Style::Title => (16, r#" font-weight="bold""#),
                    Style::Label => (13, ""),
                    Style::Small => (11, ""),
                };
                let anchor = match l.anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                // Place the baseline so the middle of a capital sits on `at`.
                let baseline = l.at.1 + 0.36 * f64::from(size);
                let rotate = if l.vertical {
                    format!(
                        r#" transform="rotate(-90 {} {})""#,
                        num(l.at.0),
                        num(l.at.1)
                    )
                } else {
                    String::new()
                };
                writeln!(
                    s,
                    r#"<text x="{}" y="{}" font-size="{size}"{weight} text-anchor="{anchor}" fill="{}"{rotate}>{}</text>"#,
                    num(l.at.0),
                    num(baseline),
                    hex(l.color),
                    escape(&l.text)
                )
            }
        };
    }
    s.push_str("</svg>\n");
    s
}

fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

fn hex(c: Color) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn paint(fill: Option<Color>, stroke: Option<(Color, f64)>) -> String {
    let mut s = match fill {
        Some(c) => format!(r#" fill="{}""#, hex(c)),
        None => r#" fill="none""#.to_owned(),
    };
    if let Some((c, w)) = stroke {
        let _ = write!(s, r#" stroke="{}" stroke-width="{w}""#, hex(c));
    }
    s
}

/// Text as XML character data: markup characters escaped, and control characters (not
/// allowed in XML 1.0) dropped.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() && c != '\t' => {}
            c => out.push(c),
        }
    }
    out
}

// ---- PNG ----------------------------------------------------------------------------------

/// An image to draw on; everything outside it is clipped away.
struct Canvas(RgbImage);

impl Canvas {
    fn draw(&mut self, shape: &Shape) {
        match shape {
            Shape::Line {
                from,
                to,
                color,
                width,
            } => self.segment(*from, *to, *width, *color, None),
            Shape::Polyline {
                points,
                color,
                width,
                dashed,
            } => {
                let mut phase = 0.0;
                for pair in points.windows(2) {
                    let dash = dashed.then_some(&mut phase);
                    self.segment(pair[0], pair[1], *width, *color, dash);
                }
            }
            Shape::Circle {
                center,
                radius,
                fill,
                stroke,
            } => {
                if let Some(c) = fill {
                    self.disc(*center, *radius, *c);
                }
                if let Some((c, w)) = stroke {
                    self.ring(*center, *radius, *w, *c);
                }
            }
            Shape::Rect {
                min,
                max,
                fill,
                stroke,
            } => {
                if let Some(c) = fill {
                    self.fill_rect(*min, *max, *c);
                }
                if let Some((c, w)) = stroke {
                    let corners = [*min, (max.0, min.1), *max, (min.0, max.1), *min];
                    for pair in corners.windows(2) {
                        self.segment(pair[0], pair[1], *w, *c, None);
                    }
                }
            }
            Shape::Text(l) => self.text(l),
        }
    }

    fn put(&mut self, x: i64, y: i64, c: Color) {
        if let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) {
            if x < self.0.width() && y < self.0.height() {
                self.0.put_pixel(x, y, Rgb(c));
            }
        }
    }

    /// A `width`-pixel square centred on `p`.
    fn stamp(&mut self, p: (f64, f64), width: f64, c: Color) {
        let n = width.round().max(1.0) as i64;
        let x0 = (p.0 - n as f64 / 2.0).round() as i64;
        let y0 = (p.1 - n as f64 / 2.0).round() as i64;
        for dy in 0..n {
            for dx in 0..n {
                self.put(x0 + dx, y0 + dy, c);
            }
        }
    }

    /// A line by DDA: stamps at most one pixel apart, so the line has no gaps. With `dash`,
    /// draw `DASH.0` pixels on and `DASH.1` off, continuing the pattern from `*dash` (the
    /// length drawn so far along a polyline).
    fn segment(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        width: f64,
        c: Color,
        dash: Option<&mut f64>,
    ) {
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        if !len.is_finite() {
            return;
        }
        let steps = len.ceil().max(1.0) as usize;
        let phase = dash.as_deref().copied();
        for i in 0..=steps {
            let t = i as f64 / steps as f64;
            if let Some(phase) = phase {
                if (phase + t * len).rem_euclid(DASH.0 + DASH.1) >= DASH.0 {
                    continue;
                }
            }
            self.stamp((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t), width, c);
        }
        if let Some(phase) = dash {
            *phase += len;
        }
    }

    /// Pixels whose centres lie within `r` of `c` (pixel (i, j) covers [i, i+1) × [j, j+1)).
    fn disc(&mut self, c: (f64, f64), r: f64, color: Color) {
        self.pixels_near(c, r, |d| d <= r, color);
    }

    /// Pixels whose centres lie within `width / 2` of the circle of radius `r`.
    fn ring(&mut self, c: (f64, f64), r: f64, width: f64, color: Color) {
        self.pixels_near(c, r + width, |d| (d - r).abs() <= width / 2.0, color);
    }

    fn pixels_near(&mut self, c: (f64, f64), reach: f64, keep: impl Fn(f64) -> bool, color: Color) {
        let (x0, x1) = ((c.0 - reach).floor() as i64, (c.0 + reach).ceil() as i64);
        let (y0, y1) = ((c.1 - reach).floor() as i64, (c.1 + reach).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let d = (x as f64 + 0.5 - c.0).hypot(y as f64 + 0.5 - c.1);
                if keep(d) {
                    self.put(x, y, color);
                }
            }
        }
    }

    fn fill_rect(&mut self, min: (f64, f64), max: (f64, f64), c: Color) {
        let (x0, x1) = (min.0.floor().max(0.0) as i64, max.0.ceil() as i64);
        let (y0, y1) = (min.1.floor().max(0.0) as i64, max.1.ceil() as i64);
        let (x1, y1) = (
            x1.min(i64::from(self.0.width())),
            y1.min(i64::from(self.0.height())),
        );
        for y in y0..y1 {
            for x in x0..x1 {
                self.put(x, y, c);
            }
        }
    }

    /// Text from the bitmap font, each glyph's coverage blended onto what is there. The title
    /// is drawn twice, one pixel apart, as a bold face.
    fn text(&mut self, l: &Label) {
        let bold = l.style == Style::Title;
        let total = text_width(&l.text) + if bold { 1.0 } else { 0.0 };
        let start = match l.anchor {
            Anchor::Start => 0.0,
            Anchor::Middle => -total / 2.0,
            Anchor::End => -total,
        }
        .round() as i64;
        let (ax, ay) = (l.at.0.floor() as i64, l.at.1.floor() as i64);
        // Capitals fill rows 4..13 of the 16-row raster: row 8 goes on the anchor.
        let top = -(GLYPH_H as i64) / 2;
        text::for_each_pixel(&l.text, |gx, gy, alpha| {
            for b in 0..=i64::from(bold) {
                let (u, v) = (start + gx + b, top + gy);
                let (x, y) = if l.vertical {
                    (ax + v, ay - u)
                } else {
                    (ax + u, ay + v)
                };
                text::blend(&mut self.0, x, y, l.color, alpha);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point {
        Point::new(x, y, "")
    }

    fn series(name: &str, color: Color, pts: &[(f64, f64)]) -> Series {
        Series {
            name: name.to_owned(),
            color,
            points: pts
                .iter()
                .enumerate()
                .map(|(i, &(x, y))| Point::new(x, y, format!("s{}", 1 << i)))
                .collect(),
        }
    }

    const RED: Color = [220, 30, 30];
    const GREEN: Color = [20, 160, 40];
    const BLUE: Color = [30, 60, 220];

    fn demo() -> Plot {
        let modes = [
            ("flat", RED, 0.1, 0.45, 1.0),
            ("gouraud", GREEN, 0.06, 0.7, 1.4),
            ("phong", BLUE, 0.05, 0.95, 2.2),
        ];
        let series = modes
            .iter()
            .map(|&(name, color, e0, slope, cost)| {
                let pts: Vec<(f64, f64)> = (0..8)
                    .map(|i| {
                        let t = 0.5 * 1000f64.powf(f64::from(i) / 7.0);
                        let err = (e0 * (t / 0.5f64).powf(-slope)).max(1e-4);
                        ((t * cost).min(500.0), err)
                    })
                    .collect();
                series(name, color, &pts)
            })
            .collect();
        Plot {
            title: "Error against frame time".into(),
            x_label: "GPU time per frame (ms)".into(),
            y_label: "RMS error".into(),
            series,
        }
    }

    #[test]
    fn pareto_front_hand_example() {
        let a = Series {
            name: "a".into(),
            color: RED,
            points: vec![p(1.0, 10.0), p(2.0, 5.0), p(4.0, 5.0), p(8.0, 1.0)],
        };
        let b = Series {
            name: "b".into(),
            color: BLUE,
            points: vec![
                p(1.0, 10.0),     // duplicate of a[0]: neither dominates, both on the front
                p(2.0, 6.0),      // dominated by a[1]
                p(1.0, 12.0),     // same x as a[0], larger y: dominated
                p(16.0, 0.5),     // on the front
                p(f64::NAN, 0.1), // ignored
                p(3.0, 5.0),      // same y as a[1], larger x: dominated
                p(8.0, 1.0),      // duplicate of a[3]
            ],
        };
        let front = pareto_front(&[a, b]);
        assert_eq!(front, vec![(0, 0), (1, 0), (0, 1), (0, 3), (1, 6), (1, 3)]);
    }

    #[test]
    fn pareto_front_edge_cases() {
        assert!(pareto_front(&[]).is_empty());
        let empty = Series {
            name: "e".into(),
            color: RED,
            points: vec![],
        };
        assert!(pareto_front(std::slice::from_ref(&empty)).is_empty());
        let one = Series {
            name: "one".into(),
            color: RED,
            points: vec![p(3.0, 3.0)],
        };
        assert_eq!(pareto_front(&[empty, one]), vec![(1, 0)]);
        // An infinite error at the smallest time is still not dominated.
        let s = Series {
            name: "s".into(),
            color: RED,
            points: vec![p(2.0, 1.0), p(1.0, f64::INFINITY), p(3.0, 0.0)],
        };
        assert_eq!(pareto_front(&[s]), vec![(0, 1), (0, 0), (0, 2)]);
        // -0.0 and 0.0 are the same number: both points are on the front.
        let z = Series {
            name: "z".into(),
            color: RED,
            points: vec![p(-0.0, 5.0), p(-0.0, 6.0), p(0.0, 5.0)],
        };
        assert_eq!(pareto_front(&[z]), vec![(0, 0), (0, 2)]);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(1, -1), "0.1");
        assert_eq!(tick_label(1, 0), "1");
        assert_eq!(tick_label(1, 1), "10");
        assert_eq!(tick_label(1, 3), "1000");
        assert_eq!(tick_label(1, -3), "0.001");
        assert_eq!(tick_label(1, -4), "1e-4");
        assert_eq!(tick_label(2, -2), "0.02");
        assert_eq!(tick_label(5, 4), "5e4");
    }

    #[test]
    fn log_range_degenerate_inputs() {
        let (lo, hi) = log_range(std::iter::empty());
        assert!(hi - lo >= MIN_DECADES && lo.is_finite());
        let (lo, hi) = log_range([3.0].into_iter());
        assert!(hi - lo >= MIN_DECADES && lo < 3f64.log10() && hi > 3f64.log10());
        let (lo, hi) = log_range([0.02; 5].into_iter());
        assert!(hi - lo >= MIN_DECADES && lo < 0.02f64.log10() && hi > 0.02f64.log10());
        let (lo, hi) = log_range([1e-300, 1e300].into_iter());
        assert!(lo < -300.0 && hi > 300.0);
        // A one-decade range still gets at least two labelled ticks.
        let ticks = axis_ticks(lo.min(0.1), 0.1 + MIN_DECADES, 500.0, 22.0);
        assert!(ticks.iter().filter(|t| t.label.is_some()).count() >= 2);
        let ticks = axis_ticks(-0.2, 0.8, 500.0, 22.0);
        let labels: Vec<_> = ticks.iter().filter_map(|t| t.label.clone()).collect();
        assert_eq!(labels, ["1", "2", "5"]);
    }

    #[test]
    fn degenerate_plots_do_not_panic() {
        let one = series("one", RED, &[(2.0, 0.01)]);
        let equal = series("equal", GREEN, &[(5.0, 0.3); 4]);
        let bad = series(
            "bad",
            BLUE,
            &[
                (0.0, 1.0),
                (-1.0, 1.0),
                (f64::NAN, 1.0),
                (1.0, f64::INFINITY),
            ],
        );
        let empty = series("", BLUE, &[]);
        let plots = [
            Plot::default(),
            Plot {
                series: vec![empty.clone()],
                ..demo()
            },
            Plot {
                series: vec![one],
                ..demo()
            },
            Plot {
                series: vec![equal],
                ..demo()
            },
            Plot {
                series: vec![bad, empty],
                ..demo()
            },
        ];
        for plot in &plots {
            for (w, h) in [(900, 600), (1, 1), (0, 0), (40, 30), (3000, 200)] {
                let img = plot.to_png(w, h);
                assert_eq!(img.dimensions(), (w.max(1), h.max(1)));
                assert!(plot.to_svg(w, h).starts_with("<svg"));
            }
        }
    }

    /// A small well-formedness check: tags balance, attribute values are quoted, and text
    /// holds no raw '<' or bare '&'.
    fn assert_xml_ish(svg: &str) {
        let mut stack: Vec<&str> = Vec::new();
        let mut rest = svg;
        while let Some(open) = rest.find('<') {
            let text = &rest[..open];
            for (i, _) in text.match_indices('&') {
                let entity = &text[i..];
                assert!(
                    ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                        .iter()
                        .any(|e| entity.starts_with(e)),
                    "bare & in {text:?}"
                );
            }
            let close = rest[open..].find('>').expect("unclosed tag") + open;
            let tag = &rest[open + 1..close];
            assert!(!tag.contains('<'), "'<' inside tag {tag:?}");
            assert_eq!(
                tag.matches('"').count() % 2,
                0,
                "unbalanced quotes in {tag:?}"
            );
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop(), Some(name), "mismatched </{name}>");
            } else if !tag.ends_with('/') {
                stack.push(tag.split_whitespace().next().unwrap_or(""));
            }
            rest = &rest[close + 1..];
        }
        assert!(stack.is_empty(), "unclosed {stack:?}");
        assert!(rest.trim().is_empty());
    }

    #[test]
    fn svg_is_xml_with_names_and_escapes() {
        let mut plot = demo();
        plot.series[1].name = "gouraud <&> 'v2'".into();
        plot.series[0].points[2].label = "a&b".into();
        let svg = plot.to_svg(900, 600);
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert_xml_ish(&svg);
        assert!(svg.contains(">flat</text>"));
        assert!(svg.contains(">phong</text>"));
        assert!(svg.contains(">gouraud &lt;&amp;&gt; &apos;v2&apos;</text>"));
        assert!(svg.contains(">a&amp;b</text>"));
        assert!(svg.contains(">Pareto front</text>"));
        assert!(svg.contains("stroke-dasharray"));
        assert!(svg.contains("<polyline") && svg.contains("<circle") && svg.contains("<line"));
        assert!(svg.contains(">1e-4</text>") || svg.contains(">0.001</text>"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }

    #[test]
    fn png_has_size_and_series_colours_at_their_points() {
        let plot = demo();
        let (w, h) = (900, 600);
        let img = plot.to_png(w, h);
        assert_eq!(img.dimensions(), (w, h));
        let first = *img.get_pixel(0, 0);
        assert!(img.pixels().any(|p| *p != first), "uniform image");

        let ax = plot.axes(w, h);
        for s in &plot.series {
            for pt in [&s.points[0], &s.points[4]] {
                let (x, y) = ax.data_px(pt.x, pt.y);
                let (x, y) = (x as i64, y as i64);
                let found = (-3..=3).any(|dy| {
                    (-3..=3).any(|dx| {
                        let (px, py) = ((x + dx) as u32, (y + dy) as u32);
                        img.get_pixel(px, py).0 == s.color
                    })
                });
                assert!(found, "no {} pixel near ({x}, {y})", s.name);
            }
        }
        // Text is there: dark pixels in the title row.
        let title_dark = (0..w).any(|x| (12..28).any(|y| img.get_pixel(x, y).0[0] < 100));
        assert!(title_dark);
    }

    #[test]
    fn png_lines_are_continuous() {
        let mut c = Canvas(RgbImage::from_pixel(50, 50, Rgb(WHITE)));
        c.segment((2.3, 3.1), (47.8, 40.2), 1.0, [0, 0, 0], None);
        // Every column between the ends holds a drawn pixel, and consecutive drawn pixels
        // touch (8-connected).
        let mut last: Option<(i64, i64)> = None;
        for x in 2..48u32 {
            let ys: Vec<u32> = (0..50)
                .filter(|&y| c.0.get_pixel(x, y).0 == [0, 0, 0])
                .collect();
            assert!(!ys.is_empty(), "gap at column {x}");
            let (y_first, y_last) = (i64::from(ys[0]), i64::from(*ys.last().unwrap_or(&0)));
            if let Some((lx, ly)) = last {
                assert!(i64::from(x) - lx == 1 && (y_first - ly).abs() <= 1);
            }
            last = Some((i64::from(x), y_last));
        }
    }

    #[test]
    fn write_creates_both_files_and_names_a_missing_folder() {
        let dir = std::env::temp_dir().join(format!("vkshade-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (svg, png) = (dir.join("p.svg"), dir.join("p.png"));
        demo().write(&svg, &png).unwrap();
        assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let missing = dir.join("nope").join("p.svg");
        let err = demo().write(&missing, &png).unwrap_err();
        assert!(matches!(err, vkshade::Error::Write { .. }), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Writes `plot-demo.svg` and `plot-demo.png` to the temp folder for a person to look at:
    /// `cargo test --lib plot::tests::demo_files -- --ignored`.
    #[test]
    #[ignore]
    fn demo_files() {
        let dir = std::env::temp_dir();
        demo()
            .write(&dir.join("plot-demo.svg"), &dir.join("plot-demo.png"))
            .unwrap();
    }
}
