//! Image files: 8-bit PNG from the linear float frame, side-by-side sheets, written atomically.

use std::io::Write;
use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder, RgbImage};

use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::text;

/// Quantise a linear [0, 1] value to 8 bits (round to nearest; out-of-range clamps).
pub fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// The frame as 8-bit RGB (the model's values are display values: no transfer curve).
pub fn to_rgb8(frame: &Frame) -> RgbImage {
    RgbImage::from_fn(frame.width, frame.height, |x, y| {
        let p = frame.pixel(x, y);
        image::Rgb([to_u8(p[0]), to_u8(p[1]), to_u8(p[2])])
    })
}

/// Gap of background between the frames of a sheet.
const SHEET_GAP: u32 = 4;
/// Height of the label strip above each frame of a sheet: a line of text, 4 px above and below.
const LABEL_STRIP: u32 = text::LINE_HEIGHT + 8;
const SHEET_BACKGROUND: [u8; 3] = [40, 40, 40];
const LABEL_COLOR: [u8; 3] = [230, 230, 230];

/// Frames side by side, left to right, with a gap of background grey between them, each under
/// its label (centred, or from the left edge where the frame is narrower than the label).
pub fn sheet(frames: &[(&str, &Frame)]) -> RgbImage {
    let width = frames.iter().map(|(_, f)| f.width).sum::<u32>()
        + SHEET_GAP * frames.len().saturating_sub(1) as u32;
    let height = LABEL_STRIP + frames.iter().map(|(_, f)| f.height).max().unwrap_or(1);
    let mut out = RgbImage::from_pixel(width.max(1), height, image::Rgb(SHEET_BACKGROUND));
    let mut x0 = 0;
    for (label, f) in frames {
        // Drawn in a strip of the frame's own width, so a long label is cut off there rather
        // than running into its neighbour's.
        let mut strip = RgbImage::from_pixel(f.width, LABEL_STRIP, image::Rgb(SHEET_BACKGROUND));
        let x = (i64::from(f.width) - i64::from(text::text_width(label))).max(0) / 2;
        text::draw_text(&mut strip, x, 4, label, LABEL_COLOR);
        image::imageops::replace(&mut out, &strip, i64::from(x0), 0);
        image::imageops::replace(&mut out, &to_rgb8(f), i64::from(x0), i64::from(LABEL_STRIP));
        x0 += f.width + SHEET_GAP;
    }
    out
}

/// Per-pixel error of `a` against `b` as a heat map: black is equal, then blue, green, yellow
/// and red at `full_scale` (the largest channel difference) or more.
pub fn heat_map(a: &Frame, b: &Frame, full_scale: f32) -> RgbImage {
    RgbImage::from_fn(a.width, a.height, |x, y| {
        let (p, q) = (a.pixel(x, y), b.pixel(x, y));
        let err = (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0, f32::max);
        let t = (err / full_scale).clamp(0.0, 1.0);
        let ramp = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
        ];
        let s = t * 4.0;
        let i = (s as usize).min(3);
        let f = s - i as f32;
        let c: [f32; 3] = std::array::from_fn(|k| ramp[i][k] * (1.0 - f) + ramp[i + 1][k] * f);
        image::Rgb(c.map(to_u8))
    })
}

/// Encode as PNG with fast compression (encoding must not dominate a frame).
pub fn encode_png(image: &RgbImage) -> std::result::Result<Vec<u8>, image::ImageError> {
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Adaptive)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgb8,
        )?;
    Ok(bytes)
}

/// Write `image` to `path` as PNG, through a temporary file renamed into place, so an
/// existing file is replaced whole or not at all.
pub fn write_png(path: &Path, image: &RgbImage) -> Result<()> {
    let bytes = encode_png(image).map_err(|e| Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomically(path, &bytes)
}

pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let err = |source| Error::Write {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(Error::Write {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("folder {} does not exist: create it first", dir.display()),
            ),
        });
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame whose every pixel differs, so a misplaced copy shows.
    fn gradient(width: u32, height: u32) -> Frame {
        Frame {
            width,
            height,
            pixels: (0..width * height)
                .map(|i| {
                    [
                        (i % width) as f32 / 255.0,
                        (i / width) as f32 / 255.0,
                        0.5,
                        1.0,
                    ]
                })
                .collect(),
            timings: Default::default(),
        }
    }

    #[test]
    fn sheet_puts_labels_over_frames_side_by_side() {
        let (a, b) = (gradient(80, 40), gradient(96, 50));
        let out = sheet(&[("flat", &a), ("gouraud", &b)]);
        assert_eq!(out.dimensions(), (80 + SHEET_GAP + 96, LABEL_STRIP + 50));

        // Each strip holds text in the label colour's neighbourhood, within its frame's columns.
        let light = |x0: u32, w: u32| {
            (x0..x0 + w)
                .flat_map(|x| (0..LABEL_STRIP).map(move |y| (x, y)))
                .filter(|&(x, y)| out.get_pixel(x, y).0.iter().all(|&c| c > 180))
                .count()
        };
        assert!(light(0, 80) > 20, "no label over the first frame");
        assert!(
            light(80 + SHEET_GAP, 96) > 20,
            "no label over the second frame"
        );
        assert_eq!(light(80, SHEET_GAP), 0, "label in the gap");

        let x1 = 80 + SHEET_GAP;
        for (x, y) in [(0, 0), (79, 39), (13, 27)] {
            assert_eq!(
                out.get_pixel(x, LABEL_STRIP + y),
                to_rgb8(&a).get_pixel(x, y)
            );
        }
        for (x, y) in [(0, 0), (95, 49), (40, 7)] {
            assert_eq!(
                out.get_pixel(x1 + x, LABEL_STRIP + y),
                to_rgb8(&b).get_pixel(x, y)
            );
        }
        // Below the shorter frame, background.
        assert_eq!(out.get_pixel(5, LABEL_STRIP + 45).0, SHEET_BACKGROUND);
    }

    #[test]
    fn long_label_stays_over_its_frame() {
        let (a, b) = (gradient(20, 10), gradient(20, 10));
        let out = sheet(&[("a very long label", &a), ("b", &b)]);
        // The gap holds background only, the label is cut at its frame's edge.
        for y in 0..LABEL_STRIP {
            for x in 20..20 + SHEET_GAP {
                assert_eq!(out.get_pixel(x, y).0, SHEET_BACKGROUND);
            }
        }
    }
}
