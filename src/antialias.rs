//! Anti-aliasing settings (multisampling, supersampling) and the supersampling filter that
//! brings a k×-larger frame down to the asked-for size.

use rayon::prelude::*;
use serde::Deserialize;

use crate::frame::Frame;

/// How a supersampled frame is filtered down.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Filter {
    /// The mean of the k×k samples inside the pixel (what the benchmark's truth uses).
    #[default]
    Box,
    /// A tent (triangle) of radius one output pixel: weights fall linearly from the pixel's
    /// centre to its neighbours' centres, so it reaches into them (softer, less ringing of
    /// fine detail, slightly blurred).
    Tent,
}

impl Filter {
    pub fn name(self) -> &'static str {
        match self {
            Filter::Box => "box",
            Filter::Tent => "tent",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        [Filter::Box, Filter::Tent]
            .into_iter()
            .find(|f| f.name() == name)
    }
}

/// What the renderer does against aliasing. Both may be combined: a k× target with `msaa`
/// samples per pixel, resolved, then filtered down.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Antialias {
    /// Samples per pixel of the color and depth attachments (1: off), resolved to one.
    pub msaa: u32,
    /// Render k× wider and higher, then filter down (1: off).
    pub supersample: u32,
    pub filter: Filter,
}

impl Default for Antialias {
    fn default() -> Self {
        Antialias {
            msaa: 1,
            supersample: 1,
            filter: Filter::Box,
        }
    }
}

use crate::values::MAX_MSAA;
/// Largest supersampling factor: 8× already means 64 shaded samples per pixel.
pub use crate::values::MAX_SUPERSAMPLE;

impl Antialias {
    /// A short name for tables: "none", "msaa4", "ss2-box", "msaa4+ss2-tent".
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        if self.msaa > 1 {
            parts.push(format!("msaa{}", self.msaa));
        }
        if self.supersample > 1 {
            parts.push(format!("ss{}-{}", self.supersample, self.filter.name()));
        }
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join("+")
        }
    }
}

/// A sample count Vulkan can name (a power of two up to 64); whether the device offers it is
/// checked when the renderer is made. The error says what to use.
pub fn check_msaa(n: i64) -> Result<u32, String> {
    if (1..=i64::from(MAX_MSAA)).contains(&n) && (n as u32).is_power_of_two() {
        Ok(n as u32)
    } else {
        Err(format!(
            "{n} is not a sample count: use 1 (off), 2, 4, 8, 16, 32 or {MAX_MSAA} (the device offers a subset; lavapipe 1 and 4)"
        ))
    }
}

pub fn check_supersample(k: i64) -> Result<u32, String> {
    if (1..=i64::from(MAX_SUPERSAMPLE)).contains(&k) {
        Ok(k as u32)
    } else {
        Err(format!(
            "{k} is out of range: use 1 (off) to {MAX_SUPERSAMPLE} (the target is k× wider and higher)"
        ))
    }
}

/// `frame`, rendered `k`× wider and higher, filtered down by `k` (its size must divide).
/// Alpha (coverage) is filtered like the colors, so it becomes the covered share.
pub fn downsample(frame: &Frame, k: u32, filter: Filter) -> Frame {
    if k <= 1 {
        return frame.clone();
    }
    let (w, h) = (frame.width / k, frame.height / k);
    // Per output column (and row, the same), the source indices and weights of one axis.
    let taps = |n: u32, size: u32| -> Vec<Vec<(u32, f32)>> {
        (0..n).map(|x| axis_taps(x, k, size, filter)).collect()
    };
    let (columns, rows) = (taps(w, frame.width), taps(h, frame.height));
    let mut pixels = vec![[0.0f32; 4]; (w * h) as usize];
    pixels
        .par_chunks_mut(w as usize)
        .zip(&rows)
        .for_each(|(out_row, row_taps)| {
            for (out, column_taps) in out_row.iter_mut().zip(&columns) {
                let mut sum = [0.0f32; 4];
                for &(sy, wy) in row_taps {
                    for &(sx, wx) in column_taps {
                        let p = frame.pixel(sx, sy);
                        for c in 0..4 {
                            sum[c] += wx * wy * p[c];
                        }
                    }
                }
                *out = sum;
            }
        });
    Frame {
        width: w,
        height: h,
        pixels,
        timings: frame.timings,
    }
}

/// Source pixels along one axis for output pixel `x`, with weights that sum to 1.
fn axis_taps(x: u32, k: u32, size: u32, filter: Filter) -> Vec<(u32, f32)> {
    let taps: Vec<(u32, f32)> = match filter {
        Filter::Box => (x * k..(x + 1) * k).map(|s| (s, 1.0)).collect(),
        Filter::Tent => {
            // Weight 1 − |d|/k, d the distance (in source pixels) from the output pixel's
            // centre; it reaches k − 1 source pixels into each neighbour. Samples past the
            // image edge are left out and the rest renormalised.
            let centre = (x as f32 + 0.5) * k as f32;
            let lo = (x * k).saturating_sub(k - 1);
            let hi = ((x + 1) * k + k - 1).min(size);
            (lo..hi)
                .map(|s| (s, 1.0 - ((s as f32 + 0.5) - centre).abs() / k as f32))
                .filter(|&(_, w)| w > 0.0)
                .collect()
        }
    };
    let total: f32 = taps.iter().map(|t| t.1).sum();
    taps.into_iter().map(|(s, w)| (s, w / total)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(width: u32, height: u32, f: impl Fn(u32, u32) -> [f32; 4]) -> Frame {
        Frame {
            width,
            height,
            pixels: (0..height)
                .flat_map(|y| (0..width).map(move |x| (x, y)))
                .map(|(x, y)| f(x, y))
                .collect(),
            timings: Default::default(),
        }
    }

    #[test]
    fn box_is_the_block_mean() {
        let f = frame(4, 2, |x, y| [x as f32, y as f32, 1.0, (x % 2) as f32]);
        let d = downsample(&f, 2, Filter::Box);
        assert_eq!((d.width, d.height), (2, 1));
        assert_eq!(d.pixel(0, 0), [0.5, 0.5, 1.0, 0.5]);
        assert_eq!(d.pixel(1, 0), [2.5, 0.5, 1.0, 0.5]);
    }

    #[test]
    fn filters_keep_a_constant_and_weights_sum_to_one() {
        let f = frame(12, 9, |_, _| [0.25, 0.5, 0.75, 1.0]);
        for filter in [Filter::Box, Filter::Tent] {
            for k in [1, 2, 3] {
                let d = downsample(&f, k, filter);
                assert_eq!((d.width, d.height), (12 / k, 9 / k));
                for p in &d.pixels {
                    for (c, want) in p.iter().zip([0.25, 0.5, 0.75, 1.0]) {
                        assert!((c - want).abs() < 1e-6, "{filter:?} k={k}: {p:?}");
                    }
                }
                for x in 0..12 / k {
                    let total: f32 = axis_taps(x, k, 12, filter).iter().map(|t| t.1).sum();
                    assert!((total - 1.0).abs() < 1e-6);
                }
            }
        }
    }

    #[test]
    fn tent_reaches_into_neighbours() {
        // k = 2: output pixel 1's centre lies at source 3.0; pixels 2 and 3 are 0.5 from it
        // (weight 3/4 before normalising), the neighbours' pixels 1 and 4 are 1.5 from it (1/4).
        let taps = axis_taps(1, 2, 8, Filter::Tent);
        let weights: Vec<(u32, f32)> = taps.iter().map(|&(s, w)| (s, w * 2.0)).collect();
        assert_eq!(weights, vec![(1, 0.25), (2, 0.75), (3, 0.75), (4, 0.25)]);
        // k = 1 is the identity.
        assert_eq!(axis_taps(3, 1, 8, Filter::Tent), vec![(3, 1.0)]);
    }

    #[test]
    fn checks_name_the_allowed_values() {
        assert_eq!(check_msaa(4), Ok(4));
        assert!(check_msaa(3).unwrap_err().contains("1 (off), 2, 4"));
        assert!(check_msaa(0).is_err() && check_msaa(128).is_err());
        assert_eq!(check_supersample(2), Ok(2));
        assert!(check_supersample(0).unwrap_err().contains("1 (off) to 8"));
        assert!(check_supersample(9).is_err());
    }

    #[test]
    fn labels() {
        let aa = |msaa, supersample, filter| Antialias {
            msaa,
            supersample,
            filter,
        };
        assert_eq!(aa(1, 1, Filter::Box).label(), "none");
        assert_eq!(aa(4, 1, Filter::Box).label(), "msaa4");
        assert_eq!(aa(4, 2, Filter::Tent).label(), "msaa4+ss2-tent");
    }
}
