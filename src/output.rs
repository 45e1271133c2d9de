//! Image files: 8-bit PNG from the linear float frame, side-by-side sheets, written atomically.

use std::io::Write;
use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder, RgbImage};

use crate::error::{Error, Result};
use crate::frame::Frame;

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

/// Frames side by side, left to right, with a gap of background grey between them.
pub fn sheet(frames: &[&Frame]) -> RgbImage {
    const GAP: u32 = 4;
    let width =
        frames.iter().map(|f| f.width).sum::<u32>() + GAP * frames.len().saturating_sub(1) as u32;
    let height = frames.iter().map(|f| f.height).max().unwrap_or(1);
    let mut out = RgbImage::from_pixel(width.max(1), height, image::Rgb([40, 40, 40]));
    let mut x0 = 0;
    for f in frames {
        image::imageops::replace(&mut out, &to_rgb8(f), x0 as i64, 0);
        x0 += f.width + GAP;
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
