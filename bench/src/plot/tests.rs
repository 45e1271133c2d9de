//! Unit tests of the plots: the Pareto front, ticks, label placement, degenerate plots and
//! both outputs.

use super::chart::{log_range, tick_label, MIN_DECADES};
use super::labels::{place_label, Box2};
use super::{pareto_front, Plot, Point, Series};

type Color = [u8; 3];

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
    assert_eq!(tick_label(0.1), "0.1");
    assert_eq!(tick_label(1.0), "1");
    assert_eq!(tick_label(10.0), "10");
    assert_eq!(tick_label(1000.0), "1000");
    assert_eq!(tick_label(0.001), "0.001");
    assert_eq!(tick_label(1e-4), "1e-4");
    assert_eq!(tick_label(0.02), "0.02");
    assert_eq!(tick_label(5e4), "5e4");
    assert_eq!(tick_label(2.5e6), "2.5e6");
    assert_eq!(tick_label(f64::NAN), "");
}

#[test]
fn log_range_degenerate_inputs() {
    let decades = |(lo, hi): (f64, f64)| hi.log10() - lo.log10();
    let r = log_range(std::iter::empty());
    assert!(decades(r) >= MIN_DECADES && r.0 > 0.0 && r.1.is_finite());
    let r = log_range([3.0].into_iter());
    assert!(decades(r) >= MIN_DECADES - 1e-9 && r.0 < 3.0 && r.1 > 3.0);
    let r = log_range([0.02; 5].into_iter());
    assert!(decades(r) >= MIN_DECADES - 1e-9 && r.0 < 0.02 && r.1 > 0.02);
    let r = log_range([1e-300, 1e300].into_iter());
    assert!(r.0 <= 1e-300 && r.1 >= 1e300 && r.0 > 0.0 && r.1.is_finite());
}

#[test]
fn labels_avoid_what_is_taken_and_stay_inside() {
    let frame = Box2 {
        min: (0.0, 0.0),
        max: (200.0, 100.0),
    };
    // Free space: the first spot, right of the marker and above it.
    let free = place_label((100.0, 50.0), (20.0, 10.0), 10.0, &[], &[], &frame);
    assert_eq!(free.min, (110.0, 35.0));
    // That spot taken: another one, which overlaps nothing.
    let taken = [free];
    let other = place_label((100.0, 50.0), (20.0, 10.0), 10.0, &taken, &[], &frame);
    assert_ne!(other, free);
    assert!(other.max.0 <= free.min.0 || other.min.1 >= free.max.1);
    // At the frame's right edge the label goes left.
    let edge = place_label((195.0, 50.0), (20.0, 10.0), 10.0, &[], &[], &frame);
    assert!(edge.max.0 <= 200.0 && edge.min.0 >= 0.0, "{edge:?}");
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
            let img = plot.to_png(w, h).unwrap();
            assert_eq!(img.dimensions(), (w.max(1), h.max(1)));
            assert!(plot.to_svg(w, h).unwrap().starts_with("<svg"));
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
    let svg = plot.to_svg(900, 600).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(svg.trim_end().ends_with("</svg>"));
    assert_xml_ish(&svg);
    // Each text element's content, without the line breaks plotters writes around it.
    let texts: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim()))
        .collect();
    for expected in [
        "flat",
        "phong",
        "gouraud &lt;&amp;&gt; &apos;v2&apos;",
        "a&amp;b",
        "Pareto front",
    ] {
        assert!(
            texts.contains(&expected),
            "no text {expected:?} in {texts:?}"
        );
    }
    assert!(
        texts.contains(&"1e-4") || texts.contains(&"0.001"),
        "{texts:?}"
    );
    assert!(svg.contains("<polyline") && svg.contains("<circle") && svg.contains("<line"));
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
}

#[test]
fn png_has_size_series_colours_and_text() {
    let plot = demo();
    let (w, h) = (900, 600);
    let img = plot.to_png(w, h).unwrap();
    assert_eq!(img.dimensions(), (w, h));
    // Each curve and its markers are drawn in the series' colour.
    for s in &plot.series {
        let n = img.pixels().filter(|p| p.0 == s.color).count();
        assert!(n > 200, "{} has {n} pixels of its colour", s.name);
    }
    // Text is there: dark pixels in the title row.
    let title_dark = (0..w).any(|x| (8..30).any(|y| img.get_pixel(x, y).0[0] < 100));
    assert!(title_dark);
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
/// `cargo test --bin bench plot::tests::demo_files -- --ignored`.
#[test]
#[ignore]
fn demo_files() {
    let dir = std::env::temp_dir();
    demo()
        .write(&dir.join("plot-demo.svg"), &dir.join("plot-demo.png"))
        .unwrap();
}
