//! Layout in pixels: the palette and sizes, the log axes and their ticks, the legend box and
//! where point labels go.

use vkshade::text;

use super::shape::{marker, ring, text, Anchor, Shape, Style};

pub(super) type Color = [u8; 3];
pub(super) const WHITE: Color = [255, 255, 255];
pub(super) const TEXT: Color = [20, 20, 20];
pub(super) const FRAME: Color = [60, 60, 60];
pub(super) const FRONT: Color = [0, 0, 0];
pub(super) const GRID_MAJOR: Color = [215, 215, 215];
pub(super) const GRID_MINOR: Color = [238, 238, 238];
const LEGEND_EDGE: Color = [150, 150, 150];

pub(super) const GLYPH_W: f64 = text::GLYPH_WIDTH as f64;
pub(super) const GLYPH_H: f64 = text::LINE_HEIGHT as f64;

pub(super) const TICK_MAJOR: f64 = 6.0;
pub(super) const TICK_MINOR: f64 = 3.0;
pub(super) const MARKER_R: f64 = 4.0;
pub(super) const RING_R: f64 = 7.5;
pub(super) const DASH: (f64, f64) = (6.0, 4.0);
/// Log axes span at least this many decades, so one point or equal points still get ticks.
pub(super) const MIN_DECADES: f64 = 1.0;

/// The frame (pixel edges, on half pixels so 1 px lines are crisp) and the data mapping.
pub(super) struct Axes {
    pub(super) left: f64,
    pub(super) right: f64,
    pub(super) top: f64,
    pub(super) bottom: f64,
    /// log10 of the data at the left and bottom edges.
    pub(super) x_lo: f64,
    pub(super) y_lo: f64,
    /// Pixels per decade.
    pub(super) x_ppd: f64,
    pub(super) y_ppd: f64,
    pub(super) x_ticks: Vec<Tick>,
    pub(super) y_ticks: Vec<Tick>,
}

impl Axes {
    /// Pixel position of log10 coordinates.
    pub(super) fn px(&self, log_x: f64, log_y: f64) -> (f64, f64) {
        (
            self.left + (log_x - self.x_lo) * self.x_ppd,
            self.bottom - (log_y - self.y_lo) * self.y_ppd,
        )
    }

    /// Pixel position of a (plottable) data point.
    pub(super) fn data_px(&self, x: f64, y: f64) -> (f64, f64) {
        self.px(x.log10(), y.log10())
    }
}

pub(super) struct Tick {
    pub(super) log_value: f64,
    /// A labelled decade (10^k): a long tick and a darker grid line.
    pub(super) major: bool,
    pub(super) label: Option<String>,
}

/// The log10 range [lo, hi] to show for `values` (all finite and positive), padded by a little;
/// at least [`MIN_DECADES`] wide, and 1..10 when there are no values.
pub(super) fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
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
pub(super) fn axis_ticks(lo: f64, hi: f64, ppd: f64, gap: f64) -> Vec<Tick> {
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
pub(super) fn tick_label(m: u8, k: i32) -> String {
    match k {
        0..=3 => format!("{m}{}", "0".repeat(k as usize)),
        -3..=-1 => format!("0.{}{m}", "0".repeat((-k - 1) as usize)),
        _ => format!("{m}e{k}"),
    }
}

/// Snap to a pixel centre, so 1 px lines in the SVG are not smeared over two pixels.
pub(super) fn crisp(v: f64) -> f64 {
    v.floor() + 0.5
}

pub(super) fn text_width(s: &str) -> f64 {
    f64::from(text::text_width(s))
}

/// Points every `spacing` pixels along a segment (endpoints excluded).
pub(super) fn samples(
    a: (f64, f64),
    b: (f64, f64),
    spacing: f64,
) -> impl Iterator<Item = (f64, f64)> {
    let n = ((b.0 - a.0).hypot(b.1 - a.1) / spacing).ceil().min(1e4) as usize;
    (1..n).map(move |i| {
        let t = i as f64 / n as f64;
        (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Box2 {
    pub(super) min: (f64, f64),
    pub(super) max: (f64, f64),
}

impl Box2 {
    pub(super) fn around(c: (f64, f64), half_w: f64, half_h: f64) -> Self {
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

pub(super) struct Legend {
    pub(super) rect: Box2,
}

/// The legend box in whichever inside corner of the frame covers the fewest `obstacles`
/// (markers and points along the lines); ties go to top right, top left, bottom left.
pub(super) fn legend_box(
    ax: &Axes,
    entries: &[(&str, Option<Color>)],
    obstacles: &[(f64, f64)],
) -> Legend {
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

pub(super) fn legend_shapes(legend: &Legend, entries: &[(&str, Option<Color>)]) -> Vec<Shape> {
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
pub(super) fn place_label(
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
