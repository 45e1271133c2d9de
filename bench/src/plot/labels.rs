//! Where the legend and the point labels go, in pixels: each where it hides the least of the
//! markers, lines and labels already placed.

/// A rectangle in pixels, `min` the top left corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Box2 {
    pub min: (f64, f64),
    pub max: (f64, f64),
}

impl Box2 {
    pub fn around(c: (f64, f64), half_w: f64, half_h: f64) -> Self {
        Self {
            min: (c.0 - half_w, c.1 - half_h),
            max: (c.0 + half_w, c.1 + half_h),
        }
    }

    fn overlaps(&self, o: &Box2) -> bool {
        self.min.0 < o.max.0 && o.min.0 < self.max.0 && self.min.1 < o.max.1 && o.min.1 < self.max.1
    }

    fn contains_box(&self, o: &Box2) -> bool {
        self.contains(o.min) && self.contains(o.max)
    }

    fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.min.0 && p.0 <= self.max.0 && p.1 >= self.min.1 && p.1 <= self.max.1
    }
}

/// Points every `spacing` pixels along a polyline, its vertices included: what a label or the
/// legend should not cover.
pub(super) fn along(line: &[(f64, f64)], spacing: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = line.to_vec();
    for pair in line.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let n = ((b.0 - a.0).hypot(b.1 - a.1) / spacing).ceil().min(1e4) as usize;
        out.extend((1..n).map(|i| {
            let t = i as f64 / n as f64;
            (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)
        }));
    }
    out
}

/// The box of `size` in whichever inside corner of `frame` (inset by `inset`) covers the fewest
/// `obstacles`; ties go to top right, top left, bottom left, bottom right.
pub(super) fn corner(frame: &Box2, size: (f64, f64), inset: f64, obstacles: &[(f64, f64)]) -> Box2 {
    let (w, h) = size;
    let (l, r) = (frame.min.0 + inset, frame.max.0 - inset - w);
    let (t, b) = (frame.min.1 + inset, frame.max.1 - inset - h);
    let boxes = [(r, t), (l, t), (l, b), (r, b)].map(|(x, y)| Box2 {
        min: (x.round(), y.round()),
        max: ((x + w).round(), (y + h).round()),
    });
    let covered = |b: &Box2| {
        let grown = Box2 {
            min: (b.min.0 - inset, b.min.1 - inset),
            max: (b.max.0 + inset, b.max.1 + inset),
        };
        obstacles.iter().filter(|&&p| grown.contains(p)).count()
    };
    boxes
        .into_iter()
        .min_by_key(covered)
        .unwrap_or(Box2::around((l, t), w, h))
}

/// Where a label of `size` next to the marker at `c` goes (its top left corner): of eight spots
/// around the marker, `gap` pixels off, the first with the lowest cost, where leaving `frame`
/// costs most, overlapping a box in `taken` (markers, labels, the legend) next (as much as 50
/// line points), and covering one of `line_points` least.
pub(super) fn place_label(
    c: (f64, f64),
    size: (f64, f64),
    gap: f64,
    taken: &[Box2],
    line_points: &[(f64, f64)],
    frame: &Box2,
) -> Box2 {
    let (w, h) = size;
    let (right, left) = (c.0 + gap, c.0 - gap - w);
    let (above, below) = (c.1 - gap / 2.0 - h, c.1 + gap / 2.0);
    let (middle_x, middle_y) = (c.0 - w / 2.0, c.1 - h / 2.0);
    let spots = [
        (right, above),
        (right, below),
        (left, above),
        (left, below),
        (right, middle_y),
        (left, middle_y),
        (middle_x, c.1 - gap - h),
        (middle_x, c.1 + gap),
    ];
    let cost = |rect: &Box2| {
        50 * taken.iter().filter(|t| t.overlaps(rect)).count()
            + line_points.iter().filter(|&&p| rect.contains(p)).count()
            + if frame.contains_box(rect) { 0 } else { 10_000 }
    };
    spots
        .map(|(x, y)| Box2 {
            min: (x, y),
            max: (x + w, y + h),
        })
        .into_iter()
        .min_by_key(cost)
        .unwrap_or(Box2::around(c, w, h))
}
