//! A rendered image as linear float RGBA, with how long it took.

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

    /// Count of non-finite channel values (NaN or ±Inf) anywhere in the image.
    pub fn non_finite_count(&self) -> usize {
        self.pixels
            .iter()
            .flatten()
            .filter(|v| !v.is_finite())
            .count()
    }
}
