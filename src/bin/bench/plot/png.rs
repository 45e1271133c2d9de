//! The display list drawn pixel by pixel into an RGB image.

use image::{Rgb, RgbImage};

use vkshade::text;

use super::layout::{text_width, Color, DASH, GLYPH_H};
use super::shape::{Anchor, Label, Shape, Style};

/// An image to draw on; everything outside it is clipped away.
pub(super) struct Canvas(pub(super) RgbImage);

impl Canvas {
    pub(super) fn draw(&mut self, shape: &Shape) {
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
    pub(super) fn segment(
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
