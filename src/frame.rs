//! A rendered image, with how long it took: as linear float RGBA for measuring, or as the
//! 8-bit target's own bytes where the output needs no more (a linear 8-bit PNG).

/// Linear float RGBA, row-major from the top-left. Alpha is 1 where an object covers the pixel
/// and 0 on the background, so coverage is known exactly; with anti-aliasing it is the covered
/// share of the pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 4]>,
    pub timings: FrameTimings,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameTimings {
    /// GPU time between timestamps around the render pass (None where the queue has no timestamps).
    pub gpu_draw_ms: Option<f64>,
    /// Wall time from queue submit to the fence signalling (draw and copy to the readback buffer).
    pub submit_to_fence_ms: f64,
    /// Copying the pixels out of mapped memory into `pixels`.
    pub readback_ms: f64,
    /// Filtering a supersampled frame down to the scene's size, on the CPU (0 without).
    pub downsample_ms: f64,
}

impl Frame {
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    pub fn covered(&self, x: u32, y: u32) -> bool {
        self.pixel(x, y)[3] > 0.5
    }

    /// The largest difference from `other`, a frame of the same size, over every channel:
    /// alpha included, so a change of coverage counts.
    pub fn max_difference(&self, other: &Frame) -> f32 {
        self.max_difference_in(other, 4)
    }

    /// The largest difference from `other`, a frame of the same size, over the color channels
    /// (alpha left out).
    pub fn max_color_difference(&self, other: &Frame) -> f32 {
        self.max_difference_in(other, 3)
    }

    /// Over the first `channels` channels of each pixel (NaN differences are skipped, as
    /// `f32::max` skips them).
    fn max_difference_in(&self, other: &Frame, channels: usize) -> f32 {
        self.pixels
            .iter()
            .zip(&other.pixels)
            .flat_map(|(p, q)| (0..channels).map(move |c| (p[c] - q[c]).abs()))
            .fold(0.0, f32::max)
    }

    /// Count of non-finite channel values (NaN or ±Inf) anywhere in the image.
    pub fn non_finite_count(&self) -> usize {
        self.pixels
            .iter()
            .flatten()
            .filter(|v| !v.is_finite())
            .count()
    }
}

/// A rendered image as the 8-bit target holds it: RGBA bytes, row-major from the top-left, byte
/// k meaning k/255. The same values a [`Frame`] of that target holds, without the float copy:
/// at 1920×1080 decoding to float cost 2.4 ms a frame and a 33 MB allocation (BENCHMARKS.md).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame8 {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    pub timings: FrameTimings,
}

impl Frame8 {
    /// The same image as linear float RGBA (exact: k/255 quantises back to k).
    pub fn to_frame(&self) -> Frame {
        Frame {
            width: self.width,
            height: self.height,
            pixels: unorm8_to_float(&self.rgba),
            timings: self.timings,
        }
    }

    /// The RGB bytes, alpha dropped, as an 8-bit PNG holds them.
    pub fn rgb(&self) -> Vec<u8> {
        let mut rgb = Vec::with_capacity(self.rgba.len() / 4 * 3);
        for t in self.rgba.chunks_exact(4) {
            rgb.extend_from_slice(&t[..3]);
        }
        rgb
    }
}

/// A frame as read back for a file: float, or for a linear 8-bit PNG the 8-bit target's own
/// bytes ([`Renderer::render_for_file`](crate::gpu::Renderer::render_for_file)).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyFrame {
    Float(Frame),
    Rgba8(Frame8),
}

impl AnyFrame {
    pub fn timings(&self) -> FrameTimings {
        match self {
            AnyFrame::Float(f) => f.timings,
            AnyFrame::Rgba8(f) => f.timings,
        }
    }

    /// The image as linear float RGBA (exact for both).
    pub fn to_frame(&self) -> Frame {
        match self {
            AnyFrame::Float(f) => f.clone(),
            AnyFrame::Rgba8(f) => f.to_frame(),
        }
    }
}

/// 8-bit unorm RGBA texels as linear float RGBA, byte k as k/255 (which quantises back to k).
pub(crate) fn unorm8_to_float(rgba: &[u8]) -> Vec<[f32; 4]> {
    let value: [f32; 256] = std::array::from_fn(|i| i as f32 / 255.0);
    rgba.chunks_exact(4)
        .map(|t| [0, 1, 2, 3].map(|c| value[t[c] as usize]))
        .collect()
}
