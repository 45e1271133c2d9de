//! The display list: the shapes, in pixels, that both the SVG and the PNG renderer draw.

use super::layout::{Color, FRONT, MARKER_R, RING_R, WHITE};

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Anchor {
    Start,
    Middle,
    End,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Style {
    Title,
    Label,
    Small,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Label {
    /// Anchor point; vertically the middle of a capital letter.
    pub(super) at: (f64, f64),
    pub(super) text: String,
    pub(super) anchor: Anchor,
    pub(super) style: Style,
    pub(super) color: Color,
    /// Rotated a quarter turn anticlockwise, reading bottom to top.
    pub(super) vertical: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Shape {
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

pub(super) fn line(from: (f64, f64), to: (f64, f64), color: Color, width: f64) -> Shape {
    Shape::Line {
        from,
        to,
        color,
        width,
    }
}

pub(super) fn marker(center: (f64, f64), color: Color) -> Shape {
    Shape::Circle {
        center,
        radius: MARKER_R,
        fill: Some(color),
        stroke: Some((WHITE, 1.0)),
    }
}

pub(super) fn ring(center: (f64, f64)) -> Shape {
    Shape::Circle {
        center,
        radius: RING_R,
        fill: None,
        stroke: Some((FRONT, 1.5)),
    }
}

pub(super) fn text(at: (f64, f64), s: &str, anchor: Anchor, style: Style, color: Color) -> Shape {
    Shape::Text(Label {
        at,
        text: s.to_owned(),
        anchor,
        style,
        color,
        vertical: false,
    })
}
