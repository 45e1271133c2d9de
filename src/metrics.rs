//! Error measures of a rendered frame against the truth, on linear float values before any
//! quantisation, with interior and silhouette pixels (coverage from the truth) kept apart.

use crate::frame::Frame;
use crate::output;
use crate::reference::Truth;

/// Error statistics over one class of pixels. The per-pixel error is the largest absolute
/// difference over the three channels; RMSE and PSNR use every channel value.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ErrorStats {
    pub pixels: usize,
    pub rmse: f64,
    pub max_abs: f64,
    pub p99: f64,
    /// 20·log10(1 / RMSE), for a signal range of 1; infinite when RMSE is 0.
    pub psnr_db: f64,
    /// Share of pixels whose error exceeds one 8-bit step (1/255).
    pub over_1_255: f64,
    /// Share of pixels whose error exceeds 8/255.
    pub over_8_255: f64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImageErrors {
    /// Pixels the truth covers fully (every subsample hits an object) and the frame covers fully
    /// too (alpha 1): the shading error.
    pub interior: ErrorStats,
    /// Every other pixel that either covers at all: edges the truth covers partly (rasterisation
    /// and anti-aliasing) and pixels where the tessellated silhouette departs from the true one.
    pub silhouette: ErrorStats,
    /// Structural similarity (mean SSIM over 8×8 windows, smallest over R, G, B) of the two
    /// 8-bit images, whole frame: 1 is identical.
    pub ssim: f64,
    /// Share of neighbouring interior pixel pairs (right and down) where the image steps by
    /// more than 2/255 in luminance but the truth changes by less than 1/255: the edges flat
    /// shading draws between facets, which the eye exaggerates into Mach bands.
    pub false_steps: f64,
}

/// Errors of `frame` against `truth` (same size). Pixels neither covers are left out: they are
/// background in both.
pub fn compare(frame: &Frame, truth: &Truth) -> ImageErrors {
    compare_prepared(frame, truth, &truth.to_frame())
}

/// As `compare`, with the truth already converted to a frame (`truth.to_frame()`), so a
/// caller comparing several frames with one truth converts it once.
pub fn compare_prepared(frame: &Frame, truth: &Truth, truth_frame: &Frame) -> ImageErrors {
    assert_eq!(
        (frame.width, frame.height),
        (truth.width, truth.height),
        "frame and truth differ in size"
    );
    let (interior, silhouette) = pixel_errors(frame, truth);
    if non_finite_pixels(frame) > 0 {
        // Not a measure of shading: every figure says so (SSIM and the steps of 8-bit
        // conversions would read a NaN as some color).
        return ImageErrors {
            interior,
            silhouette,
            ssim: f64::NAN,
            false_steps: f64::NAN,
        };
    }
    ImageErrors {
        interior,
        silhouette,
        ssim: ssim(frame, truth_frame),
        false_steps: false_steps(frame, truth),
    }
}

/// Pixels of `frame` with a NaN or infinite channel, alpha included.
pub fn non_finite_pixels(frame: &Frame) -> usize {
    frame
        .pixels
        .iter()
        .filter(|p| p.iter().any(|v| !v.is_finite()))
        .count()
}

/// The frame covers the whole pixel. Without anti-aliasing alpha is 0 or 1; with it, a pixel
/// the outline crosses has a fractional alpha and its color is part background, so it counts
/// as silhouette (alpha is an average of ones there: allow its rounding).
fn fully_covered(pixel: &[f32; 4]) -> bool {
    pixel[3] >= 0.999
}

/// The interior and silhouette statistics of `compare` alone (no SSIM, no steps). A frame
/// with a NaN or infinite value anywhere (`non_finite_pixels`) has every measure NaN, the
/// pixel counts kept: where it is, the shading is undefined, never exact.
pub fn pixel_errors(frame: &Frame, truth: &Truth) -> (ErrorStats, ErrorStats) {
    assert_eq!(
        (frame.width, frame.height),
        (truth.width, truth.height),
        "frame and truth differ in size"
    );
    let poisoned = non_finite_pixels(frame) > 0;
    let mut interior = Accumulator::default();
    let mut silhouette = Accumulator::default();
    for (i, (got, want)) in frame.pixels.iter().zip(&truth.color).enumerate() {
        let coverage = truth.coverage[i];
        let class = if coverage >= 1.0 && fully_covered(got) {
            &mut interior
        } else if coverage > 0.0 || got[3] > 0.0 {
            &mut silhouette
        } else {
            continue;
        };
        class.add(std::array::from_fn(|c| got[c] as f64 - want[c]));
    }
    let (interior, silhouette) = (interior.stats(), silhouette.stats());
    if poisoned {
        return (interior.undefined(), silhouette.undefined());
    }
    (interior, silhouette)
}

impl ErrorStats {
    /// Every measure NaN, the pixel count kept.
    fn undefined(self) -> ErrorStats {
        ErrorStats {
            pixels: self.pixels,
            rmse: f64::NAN,
            max_abs: f64::NAN,
            p99: f64::NAN,
            psnr_db: f64::NAN,
            over_1_255: f64::NAN,
            over_8_255: f64::NAN,
        }
    }
}

/// The frame as an 8-bit linear PNG holds it (clamped, rounded to k/255), alpha kept: compared
/// with the truth, it shows what quantisation adds to the float frame's error.
pub fn quantised(frame: &Frame) -> Frame {
    let q = |v: f32| f32::from(output::to_u8(v)) / 255.0;
    Frame {
        width: frame.width,
        height: frame.height,
        pixels: frame
            .pixels
            .iter()
            .map(|p| [q(p[0]), q(p[1]), q(p[2]), p[3]])
            .collect(),
        timings: frame.timings,
    }
}

/// The share of the squared 8-bit error that quantisation adds: 1 − RMSE_float² / RMSE_8bit²
/// (0 where quantisation changes nothing, near 1 where it is nearly all the error).
pub fn quantisation_share(float: &ErrorStats, eight_bit: &ErrorStats) -> f64 {
    if eight_bit.rmse > 0.0 {
        (1.0 - (float.rmse / eight_bit.rmse).powi(2)).max(0.0)
    } else {
        0.0
    }
}

fn luminance(c: [f64; 3]) -> f64 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// See `ImageErrors::false_steps`.
pub fn false_steps(frame: &Frame, truth: &Truth) -> f64 {
    let (w, h) = (frame.width as usize, frame.height as usize);
    let interior = |i: usize| truth.coverage[i] >= 1.0 && fully_covered(&frame.pixels[i]);
    let lum_frame = |i: usize| luminance(std::array::from_fn(|c| frame.pixels[i][c] as f64));
    let (mut pairs, mut steps) = (0usize, 0usize);
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let neighbours = [(x + 1 < w).then_some(i + 1), (y + 1 < h).then_some(i + w)];
            for j in neighbours.into_iter().flatten() {
                if interior(i) && interior(j) {
                    pairs += 1;
                    let image_step = (lum_frame(i) - lum_frame(j)).abs();
                    let truth_step = (luminance(truth.color[i]) - luminance(truth.color[j])).abs();
                    if image_step > 2.0 / 255.0 && truth_step < 1.0 / 255.0 {
                        steps += 1;
                    }
                }
            }
        }
    }
    if pairs == 0 {
        0.0
    } else {
        steps as f64 / pairs as f64
    }
}

/// SSIM through image-compare: pure Rust, no C++ to build (ꟻLIP, through nv-flip, needs its C++
/// library compiled), and the standard structural measure readers know.
pub fn ssim(a: &Frame, b: &Frame) -> f64 {
    image_compare::rgb_similarity_structure(
        &image_compare::Algorithm::MSSIMSimple,
        &output::to_rgb8(a),
        &output::to_rgb8(b),
    )
    .map(|s| s.score)
    .unwrap_or(f64::NAN)
}

#[derive(Default)]
struct Accumulator {
    squared_sum: f64,
    pixel_errors: Vec<f64>,
}

impl Accumulator {
    fn add(&mut self, diff: [f64; 3]) {
        self.squared_sum += diff.iter().map(|d| d * d).sum::<f64>();
        // f64::max would drop a NaN and call the pixel exact.
        let worst = diff.iter().map(|d| d.abs()).fold(0.0, |m: f64, d| {
            if m.is_nan() || d.is_nan() {
                f64::NAN
            } else {
                m.max(d)
            }
        });
        self.pixel_errors.push(worst);
    }

    fn stats(mut self) -> ErrorStats {
        let n = self.pixel_errors.len();
        if n == 0 {
            return ErrorStats::default();
        }
        self.pixel_errors.sort_by(f64::total_cmp);
        let rmse = (self.squared_sum / (3 * n) as f64).sqrt();
        let share = |t: f64| self.pixel_errors.iter().filter(|&&e| e > t).count() as f64 / n as f64;
        ErrorStats {
            pixels: n,
            rmse,
            max_abs: self.pixel_errors[n - 1],
            p99: percentile(&self.pixel_errors, 0.99),
            psnr_db: -20.0 * rmse.log10(),
            over_1_255: share(1.0 / 255.0),
            over_8_255: share(8.0 / 255.0),
        }
    }
}

/// The `q` quantile of sorted values, by linear interpolation between neighbours (Hyndman and
/// Fan's type 7, NumPy's and R's default). Not statrs: its `quantile` is type 8, which moves
/// every p99 in the benchmark's tables (0.99 of 0..=4 is 4 there, 3.96 here), and it works on
/// its own copy of the data, which here is every pixel's error, already sorted.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_interpolates() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 0.5), 2.0);
        assert_eq!(percentile(&v, 0.25), 1.0);
        assert!((percentile(&v, 0.99) - 3.96).abs() < 1e-12);
    }

    /// A 2×2 frame of `pixel` against a truth that covers every pixel with gray.
    fn against_gray(pixel: [f32; 4]) -> ImageErrors {
        let frame = Frame {
            width: 2,
            height: 2,
            pixels: vec![pixel; 4],
            timings: Default::default(),
        };
        let truth = Truth {
            width: 2,
            height: 2,
            color: vec![[0.5; 3]; 4],
            coverage: vec![1.0; 4],
        };
        compare(&frame, &truth)
    }

    fn every_measure(e: &ImageErrors) -> Vec<f64> {
        let mut all = vec![e.ssim, e.false_steps];
        for s in [e.interior, e.silhouette] {
            all.extend([
                s.rmse,
                s.max_abs,
                s.p99,
                s.psnr_db,
                s.over_1_255,
                s.over_8_255,
            ]);
        }
        all
    }

    /// NaN or infinity anywhere in the frame makes every measure NaN, never 0 (which reads as
    /// exact): all-NaN pixels, NaN colors with real coverage, an infinite channel.
    #[test]
    fn a_non_finite_frame_has_no_measure() {
        for pixel in [
            [f32::NAN; 4],
            [f32::NAN, f32::NAN, f32::NAN, 1.0],
            [0.5, f32::INFINITY, 0.5, 1.0],
            [0.5, 0.5, 0.5, f32::NAN],
        ] {
            let e = against_gray(pixel);
            assert!(
                every_measure(&e).iter().all(|m| m.is_nan()),
                "{pixel:?}: {e:?}"
            );
            assert_eq!(e.interior.pixels + e.silhouette.pixels, 4, "{pixel:?}");
        }
        // The control: the same frame with a finite color is measured.
        let e = against_gray([0.5, 0.5, 0.5, 1.0]);
        assert_eq!((e.interior.pixels, e.interior.max_abs), (4, 0.0));
    }

    /// One NaN channel in a pixel is that pixel's error, not 0.
    #[test]
    fn a_nan_channel_is_the_pixels_error() {
        let mut a = Accumulator::default();
        a.add([0.1, f64::NAN, 0.0]);
        assert!(a.pixel_errors[0].is_nan());
        let mut b = Accumulator::default();
        b.add([f64::NAN, 0.1, 0.0]);
        assert!(b.pixel_errors[0].is_nan());
    }

    #[test]
    fn stats_of_known_errors() {
        let mut a = Accumulator::default();
        a.add([0.0, 0.0, 0.0]);
        a.add([0.1, -0.2, 0.0]);
        let s = a.stats();
        assert_eq!(s.pixels, 2);
        assert!((s.rmse - (0.05f64 / 6.0).sqrt()).abs() < 1e-12);
        assert!((s.max_abs - 0.2).abs() < 1e-12);
        assert_eq!(s.over_1_255, 0.5);
        assert_eq!(s.over_8_255, 0.5);
    }

    #[test]
    fn quantised_rounds_to_eight_bit_steps() {
        let f = Frame {
            width: 2,
            height: 1,
            pixels: vec![[0.5, 1.7, -0.2, 1.0], [0.1, 0.002, 0.998, 0.0]],
            timings: Default::default(),
        };
        let q = quantised(&f);
        assert_eq!(q.pixels[0], [128.0 / 255.0, 1.0, 0.0, 1.0]);
        assert_eq!(q.pixels[1], [26.0 / 255.0, 1.0 / 255.0, 254.0 / 255.0, 0.0]);
        let stats = |rmse| ErrorStats {
            rmse,
            ..Default::default()
        };
        assert!((quantisation_share(&stats(0.6), &stats(1.0)) - 0.64).abs() < 1e-12);
        assert_eq!(quantisation_share(&stats(1.0), &stats(0.9)), 0.0);
    }
}
