//! Timing statistics for repeated measurements: median and quartiles, and the median's
//! distribution-free 95 % confidence interval (order statistics of the binomial sign test).

use vkshade::metrics::percentile;

/// Median and spread of repeated timings.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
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
