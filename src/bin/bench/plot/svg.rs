//! The display list written as a standalone SVG document.

use std::fmt::Write as _;

use super::layout::{Color, DASH};
use super::shape::{Anchor, Shape, Style};

pub(super) fn render_svg(shapes: &[Shape], width: u32, height: u32) -> String {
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
