//! Statistics of a criterion over an ensemble of passages (Monte Carlo over irregularity
//! realisations): mean, standard deviation, percentiles, and the probability of violating a
//! constraint with its confidence interval.
//!
//! Percentiles interpolate linearly between order statistics (Hyndman & Fan 1996, definition
//! 7 — numpy's and R's default): the p-quantile of sorted x₀ ≤ … ≤ x_{n−1} is
//! `x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋₊₁ − x_⌊h⌋)` with h = (n − 1) p. The probability of violation is
//! k/n with the Wilson score interval (Wilson 1927), which unlike the normal approximation
//! stays inside [0, 1] and is honest at k = 0 — the usual case of a safe design, where it
//! still bounds the probability from above by about 3.8/n at 95 %.

use serde::Serialize;

/// z of the two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The statistics of one criterion over the ensemble.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnsembleSummary {
    /// Number of samples.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (divisor n − 1; 0 for one sample).
    pub std: f64,
    /// Standard error of the mean, `std/√n`.
    pub standard_error: f64,
    /// Smallest value.
    pub min: f64,
    /// 5 % percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95 % percentile.
    pub p95: f64,
    /// 99 % percentile.
    pub p99: f64,
    /// Largest value.
    pub max: f64,
}

/// The p-quantile (0 ≤ p ≤ 1) of `sorted` (ascending, not empty), Hyndman–Fan definition 7.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The statistics of `values`; `None` when there are none or one is not finite.
pub fn summarise(values: &[f64]) -> Option<EnsembleSummary> {
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    let var =
        if n > 1 { values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let std = var.sqrt();
    Some(EnsembleSummary {
        n,
        mean,
        std,
        standard_error: std / (n as f64).sqrt(),
        min: sorted[0],
        p5: percentile(&sorted, 0.05),
        p50: percentile(&sorted, 0.50),
        p95: percentile(&sorted, 0.95),
        p99: percentile(&sorted, 0.99),
        max: sorted[n - 1],
    })
}

/// The Wilson score interval `(low, high)` of a proportion `k` of `n` (n > 0) at the normal
/// quantile `z` (e.g. [`Z95`]).
pub fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = z * z;
    let denominator = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denominator;
    let half = z / denominator * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt();
    // At k = 0 (k = n) the lower (upper) end is 0 (1) exactly; round-off would leave 1e-17.
    let low = if k == 0 { 0.0 } else { (centre - half).max(0.0) };
    let high = if k == n { 1.0 } else { (centre + half).min(1.0) };
    (low, high)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        // numpy.percentile([1, 2, 3, 4, 10], [5, 50, 95, 99]) = [1.2, 3.0, 8.8, 9.76].
        let s = summarise(&[4.0, 1.0, 10.0, 3.0, 2.0]).unwrap();
        for (got, want) in [(s.p5, 1.2), (s.p50, 3.0), (s.p95, 8.8), (s.p99, 9.76)] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert_eq!((s.min, s.max, s.mean), (1.0, 10.0, 4.0));
        // Sample variance: Σ(x − 4)² / 4 = (0 + 9 + 36 + 1 + 4)/4 = 12.5.
        assert!((s.std - 12.5f64.sqrt()).abs() < 1e-12);
        assert!((s.standard_error - (12.5f64 / 5.0).sqrt()).abs() < 1e-12);
        assert_eq!(summarise(&[7.0]).unwrap().std, 0.0);
        assert!(summarise(&[]).is_none() && summarise(&[1.0, f64::NAN]).is_none());
    }

    #[test]
    fn wilson_interval_matches_the_textbook() {
        // 10 of 100 at 95 %: [0.05523, 0.17437] (Newcombe 1998, method 3).
        let (lo, hi) = wilson(10, 100, Z95);
        assert!((lo - 0.055_229).abs() < 1e-5 && (hi - 0.174_366).abs() < 1e-5, "{lo} {hi}");
        // None of 20: [0, 0.1611]; all of 20: [0.8389, 1].
        let (lo, hi) = wilson(0, 20, Z95);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.161_13).abs() < 1e-4, "{hi}");
        let (lo, hi) = wilson(20, 20, Z95);
        assert!((lo - 0.838_87).abs() < 1e-4 && hi == 1.0, "{lo}");
    }
}
