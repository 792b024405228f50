//! Natural modes of `K φ = ω² M φ` by subspace iteration.
//!
//! The lowest modes are what modal damping, frequency checks and speed-parameter estimates
//! need. Subspace iteration (Bathe) with a block of `q = max(2p, p + 8)` vectors converges for
//! mode `i` like `(λᵢ / λ_{q+1})ᵏ`, reuses one factorisation of `K + σM` (σ > 0 small, so free
//! and mechanism-free structures alike are positive definite), and is exact in one sweep when
//! `q` equals the dimension.

use nalgebra::{DMatrix, SymmetricEigen};

use crate::error::ModelError;
use crate::linalg::{SolverChoice, SparseMatrix, entries, factorise, mul_vec};

/// The lowest modes, sorted by frequency.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Squared circular frequencies ω², (rad/s)².
    pub omega_squared: Vec<f64>,
    /// Mass-normalised mode shapes (`φᵀ M φ = 1`), one vector per mode.
    pub shapes: Vec<Vec<f64>>,
}

/// Computes the `count` lowest modes of the pencil `(K, M)`.
pub fn lowest_modes(k: &SparseMatrix, m: &SparseMatrix, count: usize) -> Result<Modes, ModelError> {
    let n = k.nrows();
    let p = count.min(n);
    if p == 0 {
        return Ok(Modes { omega_squared: vec![], shapes: vec![] });
    }
    let q = (2 * p).max(p + 8).min(n);
    let diag =
        |a: &SparseMatrix| entries(a).filter(|e| e.0 == e.1).map(|e| e.2.abs()).sum::<f64>() / n as f64;
    let sigma = 1e-6 * diag(k) / diag(m).max(f64::MIN_POSITIVE);
    let shifted = crate::linalg::linear_combination(&[(1.0, k), (sigma, m)])?;
    let mut solver = factorise(&shifted, SolverChoice::Auto)?;

    // Deterministic start block: smooth and rough patterns so no low mode is missed.
    let mut x = DMatrix::<f64>::from_fn(n, q, |i, j| {
        let t = (i + 1) as f64 / (n + 1) as f64;
        ((j + 1) as f64 * std::f64::consts::PI * t).sin() + 0.01 * ((i * 7 + j * 13) % 17) as f64
    });
    let mut y = DMatrix::<f64>::zeros(n, q);
    let mut col = vec![0.0; n];
    let mut work = vec![0.0; n];
    let mut previous = vec![f64::INFINITY; p];
    let mut lambda = vec![0.0; q];
    for _iteration in 0..200 {
        for j in 0..q {
            let xj: Vec<f64> = x.column(j).iter().copied().collect();
            mul_vec(m, &xj, &mut col);
            solver.solve_in_place(&mut col);
            y.set_column(j, &nalgebra::DVector::from_column_slice(&col));
        }
        // Rayleigh–Ritz on span(Y).
        let mut kr = DMatrix::<f64>::zeros(q, q);
        let mut mr = DMatrix::<f64>::zeros(q, q);
        let mut ky = DMatrix::<f64>::zeros(n, q);
        let mut my = DMatrix::<f64>::zeros(n, q);
        for j in 0..q {
            let yj: Vec<f64> = y.column(j).iter().copied().collect();
            mul_vec(&shifted, &yj, &mut work);
            ky.set_column(j, &nalgebra::DVector::from_column_slice(&work));
            mul_vec(m, &yj, &mut work);
            my.set_column(j, &nalgebra::DVector::from_column_slice(&work));
        }
        kr.gemm_tr(1.0, &y, &ky, 0.0);
        mr.gemm_tr(1.0, &y, &my, 0.0);
        let mr = (&mr + mr.transpose()) * 0.5;
        let kr = (&kr + kr.transpose()) * 0.5;
        let chol = mr.clone().cholesky().ok_or_else(|| ModelError::LinearAlgebra {
            context: "subspace iteration".into(),
            message: "Ritz mass matrix not positive definite (zero-mass degrees of freedom?)".into(),
        })?;
        let l = chol.l();
        let linv = l.clone().try_inverse().ok_or_else(|| ModelError::LinearAlgebra {
            context: "subspace iteration".into(),
            message: "singular Ritz basis".into(),
        })?;
        let a = &linv * &kr * linv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let eig = SymmetricEigen::new(a);
        let mut order: Vec<usize> = (0..q).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let psi = DMatrix::from_fn(q, q, |r, c| eig.eigenvectors[(r, order[c])]);
        let phi = linv.transpose() * psi;
        x = &y * phi;
        for (c, &o) in order.iter().enumerate() {
            lambda[c] = eig.eigenvalues[o];
        }
        let converged = (0..p).all(|i| ((lambda[i] - previous[i]) / lambda[i]).abs() < 1e-12);
        previous.copy_from_slice(&lambda[..p]);
        if converged || q == n {
            break;
        }
    }
    let omega_squared = lambda[..p].iter().map(|l| l - sigma).collect();
    let shapes = (0..p).map(|j| x.column(j).iter().copied().collect()).collect();
    Ok(Modes { omega_squared, shapes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::sparse_from_triplets;

    #[test]
    fn spring_mass_chain() {
        // Fixed–free chain of n unit masses and unit springs: ω² = 4 sin²((2k−1)π/(2(2n+1))).
        let n = 30;
        let mut ke = Vec::new();
        let mut me = Vec::new();
        for i in 0..n {
            me.push((i, i, 1.0));
            ke.push((i, i, if i + 1 == n { 1.0 } else { 2.0 }));
            if i + 1 < n {
                ke.push((i, i + 1, -1.0));
                ke.push((i + 1, i, -1.0));
            }
        }
        let k = sparse_from_triplets(n, &ke).unwrap();
        let m = sparse_from_triplets(n, &me).unwrap();
        let modes = lowest_modes(&k, &m, 4).unwrap();
        for (j, w2) in modes.omega_squared.iter().enumerate() {
            let exact = 4.0
                * (((2 * j + 1) as f64) * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64)).sin().powi(2);
            assert!((w2 - exact).abs() < 1e-10 * exact.max(1.0), "mode {j}: {w2} vs {exact}");
        }
    }
}
