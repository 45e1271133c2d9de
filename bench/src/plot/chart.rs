//! One plot drawn with plotters on any back end: log–log axes, a curve with markers per series,
//! the Pareto front as a dashed staircase with ringed points, the legend and the point labels.

use std::sync::OnceLock;

use plotters::coord::combinators::BindKeyPoints;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::labels::{along, corner, place_label, Box2};
use super::Plot;

/// The font every text is drawn in, shipped with the project (assets/fonts/README.md).
const FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../assets/fonts/DejaVuSans.ttf"
));
const FAMILY: &str = "sans-serif";
/// Narrowest span of an axis, in decades.
pub(super) const MIN_DECADES: f64 = 1.0;
const FRAME: RGBColor = RGBColor(60, 60, 60);
const MARKER_R: i32 = 4;
const RING_R: i32 = 8;
const LEGEND_ROW: f64 = 20.0;
const LEGEND_PAD: f64 = 8.0;
const LEGEND_SAMPLE: f64 = 28.0;

type Drawn<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draw `plot` over the whole of `root`. An area too small for axes stays white.
pub(super) fn draw<DB: DrawingBackend>(plot: &Plot, root: DrawingArea<DB, Shift>) -> Drawn<DB> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let registered = *REGISTERED
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    root.fill(&WHITE)?;
    let (w, h) = root.dim_in_pixel();
    if !registered || w < 160 || h < 120 {
        return root.present();
    }
    let pts = plot.plottable();
    let (x_lo, x_hi) = log_range(pts.iter().flatten().map(|p| p.x));
    let (y_lo, y_hi) = log_range(pts.iter().flatten().map(|p| p.y));
    let mut builder = ChartBuilder::on(&root);
    builder
        .margin(14)
        .x_label_area_size(if plot.x_label.is_empty() { 24 } else { 46 })
        .y_label_area_size(if plot.y_label.is_empty() { 48 } else { 70 });
    if !plot.title.is_empty() {
        builder.caption(&plot.title, (FAMILY, 17));
    }
    // Ticks for the plotting area's size less the label areas and margins, roughly.
    let (x_bold, x_light) = ticks(x_lo, x_hi, f64::from(w) - 110.0, 48.0);
    let (y_bold, y_light) = ticks(y_lo, y_hi, f64::from(h) - 110.0, 24.0);
    let x_axis = (x_lo..x_hi)
        .log_scale()
        .with_key_points(x_bold)
        .with_light_points(x_light);
    let y_axis = (y_lo..y_hi)
        .log_scale()
        .with_key_points(y_bold)
        .with_light_points(y_light);
    let mut chart = builder.build_cartesian_2d(x_axis, y_axis)?;
    chart
        .configure_mesh()
        .x_desc(&plot.x_label)
        .y_desc(&plot.y_label)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 14))
        .axis_style(FRAME)
        .bold_line_style(RGBColor(214, 214, 214))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()?;

    // The front's staircase under the curves, then curves, markers and rings.
    let front = plot.front();
    let mut step = Vec::with_capacity(front.len() * 2);
    for (k, &p) in front.iter().enumerate() {
        if k > 0 {
            step.push((p.0, front[k - 1].1));
        }
        step.push(p);
    }
    if step.len() >= 2 {
        chart.draw_series(DashedLineSeries::new(
            step.clone(),
            6,
            4,
            BLACK.stroke_width(2),
        ))?;
    }
    let rgb = |c: [u8; 3]| RGBColor(c[0], c[1], c[2]);
    for (s, pts) in plot.series.iter().zip(&pts) {
        let style = rgb(s.color).stroke_width(2);
        chart.draw_series(LineSeries::new(pts.iter().map(|p| (p.x, p.y)), style))?;
        let markers = pts.iter().map(|p| (p.x, p.y));
        chart.draw_series(markers.map(|c| Circle::new(c, MARKER_R, rgb(s.color).filled())))?;
    }
    chart.draw_series(
        front
            .iter()
            .map(|&c| Circle::new(c, RING_R, BLACK.stroke_width(2))),
    )?;

    // What the legend and the labels should not hide, in pixels.
    let px = |(x, y): (f64, f64)| {
        let (a, b) = chart.backend_coord(&(x, y));
        (f64::from(a), f64::from(b))
    };
    let series_px: Vec<Vec<(f64, f64)>> = pts
        .iter()
        .map(|s| s.iter().map(|p| px((p.x, p.y))).collect())
        .collect();
    let step_px: Vec<(f64, f64)> = step.iter().map(|&p| px(p)).collect();
    let mut obstacles = along(&step_px, 6.0);
    for s in &series_px {
        obstacles.extend(along(s, 6.0));
    }
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let frame = Box2 {
        min: (f64::from(xs.start), f64::from(ys.start)),
        max: (f64::from(xs.end), f64::from(ys.end)),
    };
    let mut taken: Vec<Box2> = series_px
        .iter()
        .flatten()
        .map(|&c| Box2::around(c, f64::from(MARKER_R + 1), f64::from(MARKER_R + 1)))
        .chain(front.iter().map(|&c| {
            let r = f64::from(RING_R + 1);
            Box2::around(px(c), r, r)
        }))
        .collect();

    let mut entries: Vec<(&str, Option<RGBColor>)> = plot
        .series
        .iter()
        .filter(|s| !s.name.is_empty())
        .map(|s| (s.name.as_str(), Some(rgb(s.color))))
        .collect();
    if !front.is_empty() {
        entries.push(("Pareto front", None));
    }
    if !entries.is_empty() {
        taken.push(legend(&root, &entries, &frame, &obstacles)?);
    }

    // Point labels, darker than their curve, each where it hides the least.
    let small = TextStyle::from((FAMILY, 12).into_font());
    for ((s, pts), px) in plot.series.iter().zip(&pts).zip(&series_px) {
        let color = RGBColor(s.color[0], s.color[1], s.color[2]);
        let dark = RGBColor(
            (f64::from(color.0) * 0.6) as u8,
            (f64::from(color.1) * 0.6) as u8,
            (f64::from(color.2) * 0.6) as u8,
        );
        for (p, &c) in pts.iter().zip(px) {
            if p.label.is_empty() {
                continue;
            }
            let (lw, lh) = root.estimate_text_size(&p.label, &small)?;
            let size = (f64::from(lw), f64::from(lh));
            let rect = place_label(c, size, f64::from(RING_R + 2), &taken, &obstacles, &frame);
            taken.push(rect);
            let at = (rect.min.0 as i32, rect.min.1 as i32);
            root.draw(&Text::new(p.label.clone(), at, small.color(&dark)))?;
        }
    }
    root.present()
}

/// The legend, boxed, in the inside corner of `frame` that hides the least; its box.
fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[(&str, Option<RGBColor>)],
    frame: &Box2,
    obstacles: &[(f64, f64)],
) -> Result<Box2, DrawingAreaErrorKind<DB::ErrorType>> {
    let style = TextStyle::from((FAMILY, 14).into_font());
    let mut names = 0.0f64;
    for (name, _) in entries {
        names = names.max(f64::from(root.estimate_text_size(name, &style)?.0));
    }
    let size = (
        LEGEND_PAD * 2.0 + LEGEND_SAMPLE + 8.0 + names,
        LEGEND_PAD * 2.0 + LEGEND_ROW * entries.len() as f64,
    );
    let b = corner(frame, size, 10.0, obstacles);
    let (min, max) = (
        (b.min.0 as i32, b.min.1 as i32),
        (b.max.0 as i32, b.max.1 as i32),
    );
    root.draw(&Rectangle::new([min, max], WHITE.filled()))?;
    root.draw(&Rectangle::new([min, max], RGBColor(150, 150, 150)))?;
    let x0 = min.0 + LEGEND_PAD as i32;
    let x1 = x0 + LEGEND_SAMPLE as i32;
    let mid = (x0 + x1) / 2;
    for (i, (name, color)) in entries.iter().enumerate() {
        let y = (b.min.1 + LEGEND_PAD + LEGEND_ROW * (i as f64 + 0.5)) as i32;
        match color {
            Some(c) => {
                root.draw(&PathElement::new([(x0, y), (x1, y)], c.stroke_width(2)))?;
                root.draw(&Circle::new((mid, y), MARKER_R, c.filled()))?;
            }
            None => {
                let dashes =
                    DashedPathElement::new([(x0, y), (x1, y)], 6, 4, BLACK.stroke_width(2));
                root.draw(&dashes)?;
                root.draw(&Circle::new((mid, y), RING_R, BLACK.stroke_width(2)))?;
            }
        }
        let left_middle = style.pos(Pos::new(HPos::Left, VPos::Center));
        root.draw(&Text::new(name.to_string(), (x1 + 8, y), left_middle))?;
    }
    Ok(b)
}

/// The range to show for `values` (all finite and positive), padded by a little in log space;
/// at least [`MIN_DECADES`] wide, and 1..10 when there are no values.
pub(super) fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .map(f64::log10)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let (lo, hi) = if lo > hi {
        (0.0, MIN_DECADES)
    } else {
        let pad = ((hi - lo) * 0.06).max(0.05);
        let (lo, hi) = (lo - pad, hi + pad);
        let mid = (lo + hi) / 2.0;
        (
            lo.min(mid - MIN_DECADES / 2.0),
            hi.max(mid + MIN_DECADES / 2.0),
        )
    };
    // Within what f64 holds, so the ends stay finite and non-zero.
    (10f64.powf(lo.max(-307.0)), 10f64.powf(hi.min(307.0)))
}

/// The labelled and the unlabelled ticks of a log axis over [lo, hi] drawn `pixels` long, where
/// labels need `gap` pixels between them: decades are labelled, or every 2nd, 3rd, 5th, 10th...
/// when they crowd; a range holding fewer than two decades also labels 2 and 5 × 10^k; the
/// other multiples 2..9 × 10^k are unlabelled ticks where there is room.
pub(super) fn ticks(lo: f64, hi: f64, pixels: f64, gap: f64) -> (Vec<f64>, Vec<f64>) {
    let (l_lo, l_hi) = (lo.log10(), hi.log10());
    let per_decade = pixels.max(1.0) / (l_hi - l_lo).max(1e-9);
    let need = (gap / per_decade).ceil().max(1.0);
    let step = [1, 2, 3, 5, 10, 20, 25, 50, 100]
        .into_iter()
        .find(|&s| f64::from(s) >= need)
        .unwrap_or(need.min(1e6) as i32);
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let (k_lo, k_hi) = (l_lo.floor() as i32, l_hi.ceil() as i32);
    let decades = (k_lo..=k_hi).filter(|&k| inside(10f64.powi(k))).count();
    let label_25 = step == 1 && decades < 2 && per_decade * 2f64.log10() >= gap;
    let minor = step == 1 && per_decade >= 40.0;
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    for k in k_lo..=k_hi {
        for m in 1..=9 {
            let v = f64::from(m) * 10f64.powi(k);
            if !inside(v) {
                continue;
            }
            if m == 1 && k.rem_euclid(step) == 0 || label_25 && (m == 2 || m == 5) {
                bold.push(v);
            } else if m == 1 || minor {
                light.push(v);
            }
        }
    }
    (bold, light)
}

/// A tick value written short: plain decimals from 0.001 to 9999, else "1e-4", "2.5e6".
pub(super) fn tick_label(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let k = v.log10().floor() as i32;
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    };
    if (-3..=3).contains(&k) {
        trim(format!("{v:.*}", (1 - k).max(0) as usize))
    } else {
        format!("{}e{k}", trim(format!("{:.1}", v / 10f64.powi(k))))
    }
}
