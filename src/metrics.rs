//! Error measures of a rendered frame against the truth, on linear float values before any
//! quantisation, with interior and silhouette pixels (coverage from the truth) kept apart.

use crate::frame::Frame;
use crate::output;
use crate::reference::Truth;

/// Error statistics over one class of pixels. The per-pixel error is the largest absolute
/// difference over the three channels; RMSE and PSNR use every channel value.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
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

#[derive(Debug, Clone, Copy, Default, PartialEq)]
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
    ImageErrors {
        interior,
        silhouette,
        ssim: ssim(frame, truth_frame),
        false_steps: false_steps(frame, truth),
    }
}

/// The frame covers the whole pixel. Without anti-aliasing alpha is 0 or 1; with it, a pixel
/// the outline crosses has a fractional alpha and its color is part background, so it counts
/// as silhouette (alpha is an average of ones there: allow its rounding).
fn fully_covered(pixel: &[f32; 4]) -> bool {
    pixel[3] >= 0.999
}

/// The interior and silhouette statistics of `compare` alone (no SSIM, no steps).
pub fn pixel_errors(frame: &Frame, truth: &Truth) -> (ErrorStats, ErrorStats) {
    assert_eq!(
        (frame.width, frame.height),
        (truth.width, truth.height),
        "frame and truth differ in size"
    );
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
    (interior.stats(), silhouette.stats())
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
        self.pixel_errors
            .push(diff.iter().map(|d| d.abs()).fold(0.0, f64::max));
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

/// The `q` quantile of sorted values, by linear interpolation between neighbours.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// Median and spread of repeated timings.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Spread {
    pub n: usize,
    pub median: f64,
    /// 25th and 75th percentiles.
    pub p25: f64,
    pub p75: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Spread {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Spread {
                n: 0,
                median: f64::NAN,
                p25: f64::NAN,
                p75: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
            };
        }
        v.sort_by(f64::total_cmp);
        Spread {
            n: v.len(),
            median: percentile(&v, 0.5),
            p25: percentile(&v, 0.25),
            p75: percentile(&v, 0.75),
            min: v[0],
            max: v[v.len() - 1],
        }
    }
}

/// Up to this many values `median_ci_rank` sums binomial coefficients exactly in `u128`
/// (40·Σ C(n, i) ≤ 40·2^n and C(n, i)·(n − i) stay below 2^128).
const EXACT_RANK_MAX_N: usize = 120;

/// The rank `k` (1-based) of the distribution-free 95 % confidence interval for the median of
/// `n` values, [x_(k), x_(n−k+1)] in sorted order: the largest `k` with
/// P(Binomial(n, 1/2) < k) ≤ 0.025. Each value falls below the median with probability 1/2,
/// so the interval covers it with probability 1 − 2·P(B < k) ≥ 95 % whatever the
/// distribution. `None` where even the extremes do not reach 95 % (n < 6).
///
/// Exact (integers) for n ≤ 120; beyond, the tail is summed in f64, whose rounding (about
/// 1e-13) could matter only if the tail came that close to 0.025.
pub fn median_ci_rank(n: usize) -> Option<usize> {
    let k = if n <= EXACT_RANK_MAX_N {
        median_ci_rank_exact(n)
    } else {
        median_ci_rank_f64(n)
    };
    (k > 0).then_some(k)
}

fn median_ci_rank_exact(n: usize) -> usize {
    // P(B < k) ≤ 1/40  ⇔  40·Σ_{i<k} C(n, i) ≤ 2^n.
    let total = 1u128 << n;
    let (mut c, mut sum, mut k) = (1u128, 0u128, 0); // c = C(n, i)
    for i in 0..n {
        sum += c;
        if 40 * sum > total {
            break;
        }
        k = i + 1;
        c = c * (n - i) as u128 / (i + 1) as u128;
    }
    k
}

fn median_ci_rank_f64(n: usize) -> usize {
    (1..=n)
        .take_while(|&k| binomial_half_below(n, k) <= 0.025)
        .last()
        .unwrap_or(0)
}

/// P(Binomial(n, 1/2) < k), summed in f64 from ln C(n, i).
fn binomial_half_below(n: usize, k: usize) -> f64 {
    let (mut ln_c, mut tail) = (0.0, 0.0);
    for i in 0..k.min(n + 1) {
        tail += (ln_c - n as f64 * std::f64::consts::LN_2).exp();
        ln_c += ((n - i) as f64 / (i + 1) as f64).ln();
    }
    tail
}

/// The chance that [x_(k), x_(n−k+1)] of `n` values covers their median:
/// 1 − 2·P(Binomial(n, 1/2) < k).
pub fn median_ci_coverage(n: usize, k: usize) -> f64 {
    1.0 - 2.0 * binomial_half_below(n, k)
}

/// A median with its distribution-free 95 % confidence interval (see `median_ci_rank`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MedianCi {
    /// Finite values used.
    pub n: usize,
    pub median: f64,
    /// The interval's ends; NaN where `n` is too small for one (n < 6).
    pub lo: f64,
    pub hi: f64,
}

impl MedianCi {
    /// Of the finite `values` (others are left out, as in `Spread`).
    pub fn of(values: &[f64]) -> MedianCi {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let (lo, hi) = match median_ci_rank(n) {
            Some(k) => (v[k - 1], v[n - k]),
            None => (f64::NAN, f64::NAN),
        };
        MedianCi {
            n,
            median: percentile(&v, 0.5),
            lo,
            hi,
        }
    }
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

    #[test]
    fn spread_ignores_non_finite() {
        let s = Spread::of(&[3.0, 1.0, f64::NAN, 2.0]);
        assert_eq!((s.n, s.median, s.min, s.max), (3, 2.0, 1.0, 3.0));
    }

    #[test]
    fn median_ci_rank_of_known_n() {
        // n = 40: P(B ≤ 13) = 0.0192 ≤ 0.025 < P(B ≤ 14) = 0.0403, so [x_(14), x_(27)].
        assert_eq!(median_ci_rank(40), Some(14));
        assert!((median_ci_coverage(40, 14) - 0.961_522_691_7).abs() < 1e-9);
        // n = 6: 2·(1/64) ≤ 0.05 with the extremes; n = 5: 2·(1/32) > 0.05, no interval.
        assert_eq!(median_ci_rank(6), Some(1));
        assert_eq!(median_ci_rank(5), None);
        assert_eq!(median_ci_rank(0), None);
        for (n, k) in [
            (10, 2),
            (15, 4),
            (20, 6),
            (30, 10),
            (100, 40),
            (120, 49),
            (200, 86),
        ] {
            assert_eq!(median_ci_rank(n), Some(k), "n = {n}");
        }
    }

    #[test]
    fn median_ci_rank_f64_agrees_with_exact() {
        for n in 0..=EXACT_RANK_MAX_N {
            assert_eq!(median_ci_rank_f64(n), median_ci_rank_exact(n), "n = {n}");
        }
    }

    #[test]
    fn median_ci_picks_order_statistics() {
        let v: Vec<f64> = (1..=40).rev().map(f64::from).chain([f64::NAN]).collect();
        let ci = MedianCi::of(&v);
        assert_eq!((ci.n, ci.median, ci.lo, ci.hi), (40, 20.5, 14.0, 27.0));
        let few = MedianCi::of(&[1.0, 2.0, 3.0]);
        assert_eq!(few.median, 2.0);
        assert!(few.lo.is_nan() && few.hi.is_nan());
    }
}
