//! Image files from the linear float frame: 8- and 16-bit PNG (through a colour encoding),
//! float OpenEXR and PFM (the unclamped, unquantised values), side-by-side sheets. Written
//! whole (`write`), only to regular files (`target`), with the temporary files of writes in
//! flight listed for a signal's clean-up (`inflight`); `complete` tells whether an existing
//! output is a whole image.

mod complete;
mod inflight;
mod target;
mod write;

use std::path::Path;

pub use complete::{existing, Existing};
pub use inflight::abandon_writes;
pub use target::{resolve, Identity};
pub use write::{write_atomically, write_set, TEST_PAUSE_VARIABLE};

use image::codecs::openexr::OpenExrEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageBuffer, ImageEncoder, Rgb, RgbImage};

use crate::antialias::Antialias;
use crate::color_target::ColorTarget;
use crate::encoding::Encoding;
use crate::error::{Error, Result};
use crate::frame::{AnyFrame, Frame, Frame8};
use crate::text;

/// Quantise a [0, 1] value to 8 bits (round to nearest; out-of-range clamps).
pub fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Quantise a [0, 1] value to 16 bits (round to nearest; out-of-range clamps).
pub fn to_u16(v: f32) -> u16 {
    (v.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16
}

/// The frame as 8-bit RGB, linear encoding (the model's values are the display values).
pub fn to_rgb8(frame: &Frame) -> RgbImage {
    to_rgb8_encoded(frame, Encoding::Linear)
}

/// The frame as 8-bit RGB through `encoding`.
pub fn to_rgb8_encoded(frame: &Frame, encoding: Encoding) -> RgbImage {
    RgbImage::from_fn(frame.width, frame.height, |x, y| {
        let p = frame.pixel(x, y);
        Rgb([0, 1, 2].map(|c| to_u8(encoding.encode(p[c]))))
    })
}

pub type Rgb16Image = ImageBuffer<Rgb<u16>, Vec<u16>>;

/// The frame as 16-bit RGB through `encoding`.
pub fn to_rgb16(frame: &Frame, encoding: Encoding) -> Rgb16Image {
    Rgb16Image::from_fn(frame.width, frame.height, |x, y| {
        let p = frame.pixel(x, y);
        Rgb([0, 1, 2].map(|c| to_u16(encoding.encode(p[c]))))
    })
}

/// What a frame is written as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// 8 bits per channel, through the scene's encoding.
    Png8,
    /// 16 bits per channel, through the scene's encoding.
    Png16,
    /// OpenEXR: RGBA as f32 (alpha the coverage), unclamped and unquantised (linear: no
    /// encoding), losslessly compressed.
    Exr,
    /// Portable float map: RGB as f32, unclamped and unquantised (linear: no encoding).
    Pfm,
}

impl ImageFormat {
    /// Bytes per pixel of the image converted for this format, before it is encoded (the
    /// memory budget counts them: `budget::output_texel`).
    pub fn converted_bytes(self) -> u64 {
        match self {
            ImageFormat::Png8 => 3,
            ImageFormat::Png16 => 6,
            ImageFormat::Pfm => 12,
            ImageFormat::Exr => 16,
        }
    }

    /// By the file's extension: `.exr` and `.pfm` are float, anything else PNG (16-bit with
    /// `png16`).
    pub fn for_path(path: &Path, png16: bool) -> Result<Self> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("exr" | "pfm") if png16 => Err(Error::Output {
                path: path.to_path_buf(),
                message: "a float file has no bit depth to choose: drop --png16, or write a .png"
                    .into(),
            }),
            Some("exr") => Ok(ImageFormat::Exr),
            Some("pfm") => Ok(ImageFormat::Pfm),
            _ if png16 => Ok(ImageFormat::Png16),
            _ => Ok(ImageFormat::Png8),
        }
    }

    /// The narrowest color target that writes this format as the float target would, within
    /// one step of the file's bits. An 8-bit step before sRGB encoding is up to 13 steps after
    /// it (the curve's slope at 0 is 12.92), so sRGB output renders into 16 bits. Anti-aliased
    /// renders keep the float target: a unorm target clamps each sample before the samples are
    /// averaged, and multisampling's extrapolated shading leaves [0, 1] at silhouettes (measured:
    /// Gouraud with msaa 4 then differs by up to 7 steps at 8 bits).
    pub fn color_target(self, encoding: Encoding, antialias: &Antialias) -> ColorTarget {
        if *antialias != Antialias::default() {
            return ColorTarget::Float;
        }
        match (self, encoding) {
            (ImageFormat::Png8, Encoding::Linear) => ColorTarget::Unorm8,
            (ImageFormat::Png8, Encoding::Srgb) | (ImageFormat::Png16, _) => ColorTarget::Unorm16,
            (ImageFormat::Exr | ImageFormat::Pfm, _) => ColorTarget::Float,
        }
    }

    /// The file extension (without the dot) this format is written with.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png8 | ImageFormat::Png16 => "png",
            ImageFormat::Exr => "exr",
            ImageFormat::Pfm => "pfm",
        }
    }

    /// Refuse to write this format under `path` where the name asks for another (by the same
    /// rule as `for_path`), so an `.exr` never holds PNG bytes.
    pub fn check_name(self, path: &Path) -> Result<()> {
        let named = ImageFormat::for_path(path, false)?;
        let png = |f| matches!(f, ImageFormat::Png8 | ImageFormat::Png16);
        if named == self || (png(named) && png(self)) {
            return Ok(());
        }
        Err(Error::Output {
            path: path.to_path_buf(),
            message: format!(
                "the name asks for {} but the image is {}: name it .{}",
                named.extension(),
                self.extension(),
                self.extension()
            ),
        })
    }
}

/// Write `frame` to `path` as `format` (whole, like `write_png`); refused where the name asks
/// for another format.
pub fn write_frame(
    path: &Path,
    frame: &Frame,
    format: ImageFormat,
    encoding: Encoding,
) -> Result<()> {
    write_atomically(path, &encode_frame(path, frame, format, encoding)?)
}

/// The bytes of `frame` as `format`, to be written under `path` (refused where the name asks
/// for another format).
pub fn encode_frame(
    path: &Path,
    frame: &Frame,
    format: ImageFormat,
    encoding: Encoding,
) -> Result<Vec<u8>> {
    format.check_name(path)?;
    let image_error = |e: image::ImageError| Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    Ok(match format {
        ImageFormat::Png8 => encode_png(&to_rgb8_encoded(frame, encoding)).map_err(image_error)?,
        ImageFormat::Png16 => encode_png16(&to_rgb16(frame, encoding)).map_err(image_error)?,
        ImageFormat::Exr => encode_exr(frame).map_err(image_error)?,
        ImageFormat::Pfm => encode_pfm(frame),
    })
}

/// The bytes of `frame` as `format`, to be written under `path`: [`encode_frame`] or, for the
/// 8-bit target's bytes, [`encode_frame8`] (which only an 8-bit linear PNG can hold).
pub fn encode_any(
    path: &Path,
    frame: &AnyFrame,
    format: ImageFormat,
    encoding: Encoding,
) -> Result<Vec<u8>> {
    match frame {
        AnyFrame::Float(frame) => encode_frame(path, frame, format, encoding),
        AnyFrame::Rgba8(frame) if format == ImageFormat::Png8 && encoding == Encoding::Linear => {
            encode_frame8(path, frame)
        }
        AnyFrame::Rgba8(_) => Err(Error::Internal(format!(
            "8-bit target bytes cannot be written as {} in {} encoding",
            format.extension(),
            encoding.name()
        ))),
    }
}

/// The bytes of an 8-bit `frame` as an 8-bit PNG (RGB, alpha dropped), to be written under
/// `path`: byte for byte what [`encode_frame`] writes for the same image as a float [`Frame`]
/// in linear encoding, without its float round trip. Refused for a float name.
pub fn encode_frame8(path: &Path, frame: &Frame8) -> Result<Vec<u8>> {
    ImageFormat::Png8.check_name(path)?;
    let image = RgbImage::from_raw(frame.width, frame.height, frame.rgb()).ok_or_else(|| {
        Error::Internal(format!(
            "{} bytes of RGBA for a {}×{} image",
            frame.rgba.len(),
            frame.width,
            frame.height
        ))
    })?;
    encode_png_for(path, &image)
}

/// OpenEXR of the frame's RGBA, every value as the f32 it is.
pub fn encode_exr(frame: &Frame) -> std::result::Result<Vec<u8>, image::ImageError> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    OpenExrEncoder::new(&mut bytes).write_image(
        bytemuck::cast_slice(&frame.pixels),
        frame.width,
        frame.height,
        image::ExtendedColorType::Rgba32F,
    )?;
    Ok(bytes.into_inner())
}

/// Portable float map (PF): a text header, then rows bottom to top of little-endian f32 RGB.
/// Lossless for the frame's colors; alpha (coverage) is not kept.
pub fn encode_pfm(frame: &Frame) -> Vec<u8> {
    // A negative scale marks little-endian data.
    let mut bytes = format!("PF\n{} {}\n-1.0\n", frame.width, frame.height).into_bytes();
    bytes.reserve(frame.pixels.len() * 12);
    for y in (0..frame.height).rev() {
        for x in 0..frame.width {
            for v in &frame.pixel(x, y)[..3] {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    bytes
}

/// Read a PF (RGB) portable float map, either byte order; alpha comes back as 1.
pub fn decode_pfm(bytes: &[u8]) -> std::result::Result<Frame, String> {
    // Four whitespace-separated header tokens; exactly one whitespace byte ends the last.
    let mut at = 0;
    let mut token = || -> std::result::Result<String, String> {
        while at < bytes.len() && bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        let start = at;
        while at < bytes.len() && !bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        if at >= bytes.len() {
            return Err("the header ends early".into());
        }
        let t = String::from_utf8_lossy(&bytes[start..at]).into_owned();
        at += 1;
        Ok(t)
    };
    let magic = token()?;
    if magic != "PF" {
        return Err(format!(
            "starts with {magic:?}, not PF (only RGB float maps are read)"
        ));
    }
    let number = |t: String| t.parse::<u32>().map_err(|_| format!("bad size {t:?}"));
    let width = number(token()?)?;
    let height = number(token()?)?;
    let scale: f32 = token()?.parse().map_err(|_| "bad scale".to_string())?;
    let data = &bytes[at..];
    let expected = width as usize * height as usize * 12;
    if data.len() != expected {
        return Err(format!(
            "{} data bytes for {width}×{height}, expected {expected}",
            data.len()
        ));
    }
    let value = |i: usize| {
        let b: [u8; 4] = [data[i], data[i + 1], data[i + 2], data[i + 3]];
        if scale < 0.0 {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        }
    };
    let mut pixels = vec![[0.0; 4]; width as usize * height as usize];
    for (row, y) in (0..height as usize).rev().enumerate() {
        for x in 0..width as usize {
            let i = (row * width as usize + x) * 12;
            pixels[y * width as usize + x] = [value(i), value(i + 4), value(i + 8), 1.0];
        }
    }
    Ok(Frame {
        width,
        height,
        pixels,
        timings: Default::default(),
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
    sheet_encoded(frames, Encoding::Linear)
}

/// As `sheet`, each frame through `encoding`.
pub fn sheet_encoded(frames: &[(&str, &Frame)], encoding: Encoding) -> RgbImage {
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
        let pixels = to_rgb8_encoded(f, encoding);
        image::imageops::replace(&mut out, &pixels, i64::from(x0), i64::from(LABEL_STRIP));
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

/// Encode 16-bit RGB as PNG with fast compression.
pub fn encode_png16(image: &Rgb16Image) -> std::result::Result<Vec<u8>, image::ImageError> {
    let mut bytes = Vec::new();
    // The encoder takes native-endian u16 samples and writes them big-endian, as PNG wants.
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Adaptive)
        .write_image(
            bytemuck::cast_slice(image.as_raw()),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgb16,
        )?;
    Ok(bytes)
}

/// Write `image` to `path` as PNG, through a temporary file renamed into place, so an
/// existing file is replaced whole or not at all; refused for an `.exr` or `.pfm` name.
pub fn write_png(path: &Path, image: &RgbImage) -> Result<()> {
    write_atomically(path, &encode_png_for(path, image)?)
}

/// `image` as PNG bytes, to be written under `path` (refused for a float name).
pub fn encode_png_for(path: &Path, image: &RgbImage) -> Result<Vec<u8>> {
    ImageFormat::Png8.check_name(path)?;
    encode_png(image).map_err(|e| Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_output_renders_into_the_narrowest_target_that_keeps_its_file() {
        let none = Antialias::default();
        let pick = |path: &str, png16, encoding| {
            ImageFormat::for_path(Path::new(path), png16)
                .unwrap()
                .color_target(encoding, &none)
        };
        assert_eq!(pick("a.png", false, Encoding::Linear), ColorTarget::Unorm8);
        assert_eq!(pick("a.png", false, Encoding::Srgb), ColorTarget::Unorm16);
        assert_eq!(pick("a.png", true, Encoding::Linear), ColorTarget::Unorm16);
        assert_eq!(pick("a.exr", false, Encoding::Linear), ColorTarget::Float);
        assert_eq!(pick("a.pfm", false, Encoding::Srgb), ColorTarget::Float);
        let msaa = Antialias { msaa: 4, ..none };
        let supersample = Antialias {
            supersample: 2,
            ..none
        };
        for aa in [msaa, supersample] {
            assert_eq!(
                ImageFormat::Png8.color_target(Encoding::Linear, &aa),
                ColorTarget::Float
            );
        }
    }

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
