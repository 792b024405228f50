//! Gaussian-process regression (Kriging) for surrogate-assisted search: a zero-mean process
//! on standardised targets with the squared-exponential kernel
//!
//! ```text
//! k(x, x′) = σ² (exp(−|x − x′|² / 2ℓ²) + η δ(x, x′)),
//! ```
//!
//! inputs scaled to the unit cube, the length ℓ chosen by the concentrated (profile) log
//! likelihood over a grid, σ² in closed form, η = 1e-6 a nugget that keeps the Cholesky factor
//! of near-duplicate points finite (Rasmussen & Williams 2006, §2.2 and §5.4; Jones, Schonlau
//! & Welch 1998 for the expected improvement). Small and dense: a few hundred points.

/// A fitted process.
#[derive(Debug, Clone)]
pub struct Gp {
    points: Vec<Vec<f64>>,
    /// Cholesky factor of the kernel matrix (lower, row-major), without σ².
    chol: Vec<f64>,
    /// K⁻¹ y (standardised targets).
    alpha: Vec<f64>,
    length: f64,
    variance: f64,
    mean: f64,
    scale: f64,
}

const NUGGET: f64 = 1e-6;

fn kernel(a: &[f64], b: &[f64], length: f64) -> f64 {
    let d2: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    (-0.5 * d2 / (length * length)).exp()
}

/// In-place Cholesky factorisation of the symmetric `n × n` matrix `a` (row-major, lower
/// triangle used); `false` when it is not positive definite.
fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Solves L z = b in place (L lower, row-major).
fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let s: f64 = (0..i).map(|k| l[i * n + k] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// Solves Lᵀ z = b in place.
fn backward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| l[k * n + i] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

impl Gp {
    /// Fits a process to `values` at `points` (in the unit cube); `None` with fewer than two
    /// points or no finite fit.
    pub fn fit(points: &[Vec<f64>], values: &[f64]) -> Option<Self> {
        let n = points.len();
        if n < 2 || values.len() != n {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64).sqrt();
        let scale = if sd > 0.0 && sd.is_finite() { sd } else { 1.0 };
        let y: Vec<f64> = values.iter().map(|v| (v - mean) / scale).collect();
        let dim = points[0].len().max(1) as f64;
        let mut best: Option<(f64, Self)> = None;
        // Lengths from 2 % to 200 % of the cube's diagonal scale, log-spaced.
        for k in 0..14 {
            let length = dim.sqrt() * 0.02 * 100f64.powf(k as f64 / 13.0);
            let mut chol = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..=i {
                    chol[i * n + j] =
                        kernel(&points[i], &points[j], length) + if i == j { NUGGET } else { 0.0 };
                }
            }
            if !cholesky(&mut chol, n) {
                continue;
            }
            let mut alpha = y.clone();
            forward(&chol, n, &mut alpha);
            let quad: f64 = alpha.iter().map(|a| a * a).sum();
            backward(&chol, n, &mut alpha);
            let variance = (quad / n as f64).max(1e-12);
            let log_det: f64 = (0..n).map(|i| 2.0 * chol[i * n + i].ln()).sum();
            // Concentrated log likelihood (constants dropped).
            let ll = -0.5 * (n as f64 * variance.ln() + log_det);
            if ll.is_finite() && best.as_ref().is_none_or(|(b, _)| ll > *b) {
                let gp = Self { points: points.to_vec(), chol, alpha, length, variance, mean, scale };
                best = Some((ll, gp));
            }
        }
        best.map(|(_, g)| g)
    }

    /// Predicted mean and standard deviation at `x`, in the targets' units.
    pub fn predict(&self, x: &[f64]) -> (f64, f64) {
        let n = self.points.len();
        let mut k: Vec<f64> = self.points.iter().map(|p| kernel(p, x, self.length)).collect();
        let mu: f64 = k.iter().zip(&self.alpha).map(|(a, b)| a * b).sum();
        forward(&self.chol, n, &mut k);
        let reduction: f64 = k.iter().map(|v| v * v).sum();
        let var = (self.variance * (1.0 + NUGGET - reduction)).max(0.0);
        (self.mean + self.scale * mu, self.scale * var.sqrt())
    }

    /// The fitted length scale (unit-cube coordinates).
    pub fn length(&self) -> f64 {
        self.length
    }
}

/// Standard normal density and distribution function (Φ by the complementary error function,
/// Abramowitz & Stegun 7.1.26 refined: |error| < 1.2e-7, ample for an acquisition).
pub fn normal_pdf_cdf(z: f64) -> (f64, f64) {
    let pdf = (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
    // erfc by Numerical Recipes' Chebyshev fit (erfcc), relative error < 1.2e-7.
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * x);
    let erfc = t
        * (-x * x - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    let cdf = if z >= 0.0 { 1.0 - 0.5 * erfc } else { 0.5 * erfc };
    (pdf, cdf)
}

/// Expected improvement below `best` of a prediction `(μ, s)` (minimisation).
pub fn expected_improvement(best: f64, mu: f64, s: f64) -> f64 {
    if s <= 0.0 {
        return (best - mu).max(0.0);
    }
    let z = (best - mu) / s;
    let (pdf, cdf) = normal_pdf_cdf(z);
    (best - mu) * cdf + s * pdf
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_process_interpolates_and_is_uncertain_away_from_its_points() {
        let xs: Vec<Vec<f64>> = (0..9).map(|i| vec![i as f64 / 8.0]).collect();
        let f = |x: f64| (6.0 * x).sin() + x;
        let ys: Vec<f64> = xs.iter().map(|x| f(x[0])).collect();
        let gp = Gp::fit(&xs, &ys).unwrap();
        for (x, y) in xs.iter().zip(&ys) {
            let (m, s) = gp.predict(x);
            assert!((m - y).abs() < 1e-3 && s < 1e-2, "at {x:?}: {m} vs {y}, s {s}");
        }
        // Between the points: close to the smooth function.
        let (m, _) = gp.predict(&[0.3125]);
        assert!((m - f(0.3125)).abs() < 2e-2, "{m} vs {}", f(0.3125));
        // Far outside: back to the mean with the prior's spread.
        let (_, s_far) = gp.predict(&[5.0]);
        assert!(s_far > 0.5, "{s_far}");
    }

    #[test]
    fn normal_distribution_and_expected_improvement_match_closed_forms() {
        for (z, cdf) in [(0.0, 0.5), (1.0, 0.841_344_746), (-1.96, 0.024_997_895), (3.0, 0.998_650_102)] {
            assert!((normal_pdf_cdf(z).1 - cdf).abs() < 2e-7, "Φ({z})");
        }
        // EI at μ = best is s φ(0) = s / √(2π).
        assert!(
            (expected_improvement(1.0, 1.0, 2.0) - 2.0 / (2.0 * std::f64::consts::PI).sqrt()).abs() < 1e-12
        );
        assert_eq!(expected_improvement(1.0, 3.0, 0.0), 0.0);
    }
}
