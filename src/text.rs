//! Text drawn into RGB images with a bitmap font (Noto Sans Mono, regular), for the plots and
//! the contact sheets. Non-ASCII characters are drawn as '?': the font holds Basic Latin only.

use image::RgbImage;
use noto_sans_mono_bitmap::{get_raster, get_raster_width, FontWeight, RasterHeight};

const FONT: FontWeight = FontWeight::Regular;
/// The only raster height the crate's default features build (16 px, about a 12 px font).
const SIZE: RasterHeight = RasterHeight::Size16;

/// The advance of every character (the font is monospaced).
pub const GLYPH_WIDTH: u32 = get_raster_width(FONT, SIZE) as u32;
/// The height of one line; capitals fill its rows 4..13, descenders reach below.
pub const LINE_HEIGHT: u32 = SIZE.val() as u32;

pub fn text_width(text: &str) -> u32 {
    text.chars().count() as u32 * GLYPH_WIDTH
}

/// Calls `f(x, y, coverage)` for each inked pixel of `text` set on one line, with (0, 0) the
/// line's top left. Callers place (and the plots rotate) the pixels themselves.
pub fn for_each_pixel(text: &str, mut f: impl FnMut(i64, i64, u8)) {
    for (i, ch) in text.chars().enumerate() {
        let Some(glyph) = get_raster(ch, FONT, SIZE).or(get_raster('?', FONT, SIZE)) else {
            continue;
        };
        let x0 = i as i64 * i64::from(GLYPH_WIDTH);
        for (y, row) in glyph.rows().enumerate() {
            for (x, &alpha) in row.iter().enumerate() {
                if alpha != 0 {
                    f(x0 + x as i64, y as i64, alpha);
                }
            }
        }
    }
}

/// `text` with its line's top left at (`x`, `y`), clipped to the image.
pub fn draw_text(img: &mut RgbImage, x: i64, y: i64, text: &str, color: [u8; 3]) {
    for_each_pixel(text, |u, v, alpha| blend(img, x + u, y + v, color, alpha));
}

/// Mix `color` over the pixel with coverage `alpha` (0..=255); outside the image, nothing.
pub fn blend(img: &mut RgbImage, x: i64, y: i64, color: [u8; 3], alpha: u8) {
    let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) else {
        return;
    };
    if x < img.width() && y < img.height() {
        let a = u32::from(alpha);
        let px = img.get_pixel_mut(x, y);
        for (dst, src) in px.0.iter_mut().zip(color) {
            *dst = ((u32::from(*dst) * (255 - a) + u32::from(src) * a + 127) / 255) as u8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_within_its_width_and_line() {
        let mut img = RgbImage::new(40, 20);
        draw_text(&mut img, 2, 2, "Ag", [255, 255, 255]);
        let inked: Vec<_> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0 != [0, 0, 0])
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(!inked.is_empty());
        assert!(inked
            .iter()
            .all(|&(x, y)| (2..2 + text_width("Ag")).contains(&x)
                && (2..2 + LINE_HEIGHT).contains(&y)));
    }

    #[test]
    fn clips_at_the_edges() {
        let mut img = RgbImage::new(4, 4);
        draw_text(&mut img, -6, -6, "WWW", [255, 255, 255]);
        draw_text(&mut img, 3, 3, "WWW", [255, 255, 255]);
    }
}
