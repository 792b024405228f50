//! The Newton matrix of one active-set cluster, `J = I + diag(f) W`, factorised and applied.
//!
//! W = Bᵀ S⁻¹ B is symmetric positive definite and J is not symmetric, but for the rows with
//! fᵢ ≠ 0 the system `J Δp = −R` is `(D⁻¹ + W) Δp = −D⁻¹R` with D = diag(f): symmetric. Its
//! inertia is known — as many negative eigenvalues as negative fᵢ, wherever the step's tangent
//! S + B D Bᵀ is positive definite, as it is unless a law's negative slope outweighs what S
//! holds (Sylvester's law on the bordered matrix
//! `[[S, B], [Bᵀ, −D⁻¹]]`: its two Schur complements give In(D⁻¹ + W) = In(D⁻¹)) — so with the
//! rows of positive fᵢ first, LDLᵀ needs no pivoting: the leading block is positive definite
//! and its Schur complement negative definite. That is half the work of LU. Rows with fᵢ = 0
//! (a connection on its reference branch, a wheel off the rail) are the identity: Δpᵢ = −Rᵢ,
//! moved to the right-hand side of the others. Where a pivot comes out of its expected sign or
//! tiny (a tangent that is not positive definite, or round-off near it), the whole J is
//! factorised by LU with partial pivoting instead.

use btcs_model::linalg::dense::{ldl_apply, ldl_factor, lu_apply, lu_factor};

/// One cluster's factorised Newton matrix and its workspace (allocation-free once grown).
#[derive(Debug, Default)]
pub(crate) struct ClusterJacobian {
    m: usize,
    /// The scaling f each row was built with (a chord step reuses it).
    f: Vec<f64>,
    /// Symmetric form: the rows with fᵢ ≠ 0 in factor order (positive fᵢ first) and those with
    /// fᵢ = 0. Empty `order` with `lu` set: the LU form.
    order: Vec<usize>,
    zero: Vec<usize>,
    lu: bool,
    factor: Vec<f64>,
    pivots: Vec<usize>,
    diag: Vec<f64>,
    work: Vec<f64>,
}

impl ClusterJacobian {
    /// Room for clusters of up to `points` points and factors of `values` entries, so that
    /// the step loop does not allocate.
    pub(crate) fn with_capacity(points: usize, values: usize) -> Self {
        Self {
            m: 0,
            f: Vec::with_capacity(points),
            order: Vec::with_capacity(points),
            zero: Vec::with_capacity(points),
            lu: false,
            factor: Vec::with_capacity(values),
            pivots: Vec::with_capacity(points),
            diag: Vec::with_capacity(points),
            work: Vec::with_capacity(points),
        }
    }

    /// Factorises J = I + diag(f) W of the row-major m × m `w`, f given row by row. Returns
    /// `false` when J is singular or cannot be formed: a law whose slope is not finite (NaN
    /// from a law evaluated outside its domain, ∞ from one with no finite tangent) gives no
    /// Newton matrix, and the cluster must fail as a cluster that does not converge does,
    /// with its time and place, not go on with that row taken for another kind of row.
    pub(crate) fn factorise(&mut self, w: &[f64], f: impl IntoIterator<Item = f64>, m: usize) -> bool {
        self.m = m;
        self.f.clear();
        self.f.extend(f.into_iter().take(m));
        let f = &self.f;
        if !f.iter().all(|x| x.is_finite()) {
            return false;
        }
        self.order.clear();
        self.zero.clear();
        self.order.extend((0..m).filter(|&i| f[i] > 0.0));
        let positive = self.order.len();
        self.order.extend((0..m).filter(|&i| f[i] < 0.0));
        self.zero.extend((0..m).filter(|&i| f[i] == 0.0));
        let q = self.order.len();
        // D⁻¹ + W on the rows with f ≠ 0, in factor order (lower triangle and diagonal).
        self.factor.clear();
        self.factor.resize(q * q, 0.0);
        for (k, &i) in self.order.iter().enumerate() {
            for (l, &j) in self.order[..=k].iter().enumerate() {
                self.factor[k * q + l] = w[i * m + j];
            }
            self.factor[k * q + k] += 1.0 / f[i];
        }
        self.diag.clear();
        self.diag.resize(q, 0.0);
        self.lu = !ldl_factor(&mut self.factor, &mut self.diag, q, positive);
        if !self.lu {
            return true;
        }
        self.factor.clear();
        for i in 0..m {
            self.factor.extend(w[i * m..(i + 1) * m].iter().map(|&wij| f[i] * wij));
            self.factor[i * m + i] += 1.0;
        }
        self.pivots.clear();
        self.pivots.resize(m, 0);
        lu_factor(&mut self.factor, &mut self.pivots, m)
    }

    /// The scaling f the factorisation was built with.
    pub(crate) fn scaling(&self) -> &[f64] {
        &self.f
    }

    /// `step = J⁻¹ rhs` (rhs = −R) with the W the matrix was factorised with.
    pub(crate) fn solve(&mut self, w: &[f64], rhs: &[f64], step: &mut Vec<f64>) {
        let m = self.m;
        step.clear();
        step.extend_from_slice(&rhs[..m]);
        if self.lu {
            lu_apply(&self.factor, &self.pivots, step, m);
            return;
        }
        // Rows with f = 0 are already solved (Δpᵢ = −Rᵢ); the others see them through W.
        self.work.clear();
        self.work.extend(self.order.iter().map(|&i| {
            let moved: f64 = self.zero.iter().map(|&z| w[i * m + z] * rhs[z]).sum();
            rhs[i] / self.f[i] - moved
        }));
        ldl_apply(&self.factor, &mut self.work, self.order.len());
        for (&i, &x) in self.order.iter().zip(&self.work) {
            step[i] = x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// W = GᵀG/m + I/4 (positive definite), rows scaled by f of every kind: positive, negative
    /// (a law removing part of the stiffness S holds, small enough that S + BDBᵀ stays
    /// definite), zero.
    fn case(m: usize) -> (Vec<f64>, Vec<f64>) {
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let g: Vec<f64> = (0..m * m).map(|_| next()).collect();
        let mut w = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                w[i * m + j] = (0..m).map(|k| g[k * m + i] * g[k * m + j]).sum::<f64>() / m as f64;
            }
            w[i * m + i] += 0.25;
        }
        let f = (0..m)
            .map(|i| match i % 4 {
                0 => 50.0 + i as f64,
                1 => -0.05,
                2 => 0.0,
                _ => 0.3,
            })
            .collect();
        (w, f)
    }

    /// The symmetric form and the fallback both solve J Δp = rhs to round-off, J formed
    /// explicitly here.
    #[test]
    fn both_forms_solve_the_newton_system() {
        for m in [1, 2, 3, 7, 24, 61] {
            let (w, f) = case(m);
            let rhs: Vec<f64> = (0..m).map(|i| 1.0 + 0.1 * i as f64).collect();
            let mut jac = ClusterJacobian::default();
            assert!(jac.factorise(&w, f.iter().copied(), m));
            let mut step = Vec::new();
            jac.solve(&w, &rhs, &mut step);
            for i in 0..m {
                let ji: f64 = (0..m).map(|j| f[i] * w[i * m + j] * step[j]).sum::<f64>() + step[i];
                assert!(
                    (ji - rhs[i]).abs() < 1e-10 * (1.0 + rhs[i].abs()),
                    "m = {m}, row {i}: {ji} against {}",
                    rhs[i]
                );
            }
            // The symmetric form is the one taken where the inertia is as the tangent says.
            assert!(!jac.lu, "m = {m}: fell back to LU");
        }
    }

    /// A slope that is not finite gives no Newton matrix: refused, not taken for a row on its
    /// reference branch (NaN) or solved into infinities (∞).
    #[test]
    fn a_slope_that_is_not_finite_is_refused() {
        let m = 5;
        let (w, f) = case(m);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut g = f.clone();
            g[3] = bad;
            let mut jac = ClusterJacobian::default();
            assert!(!jac.factorise(&w, g.iter().copied(), m), "slope {bad} accepted");
        }
        let mut jac = ClusterJacobian::default();
        assert!(jac.factorise(&w, f.iter().copied(), m));
    }

    #[test]
    fn a_tangent_that_is_not_definite_falls_back_to_lu() {
        // f far below −1/W: D⁻¹ + W has a positive eigenvalue where f is negative, so the
        // signed LDLᵀ must refuse it and the pivoting LU answer instead.
        let m = 8;
        let (w, _) = case(m);
        let f: Vec<f64> = (0..m).map(|i| if i == 3 { -40.0 } else { 1.0 }).collect();
        let rhs: Vec<f64> = (0..m).map(|i| 1.0 - 0.2 * i as f64).collect();
        let mut jac = ClusterJacobian::default();
        assert!(jac.factorise(&w, f.iter().copied(), m));
        assert!(jac.lu);
        let mut step = Vec::new();
        jac.solve(&w, &rhs, &mut step);
        for i in 0..m {
            let ji: f64 = (0..m).map(|j| f[i] * w[i * m + j] * step[j]).sum::<f64>() + step[i];
            assert!((ji - rhs[i]).abs() < 1e-10 * (1.0 + rhs[i].abs()), "row {i}: {ji} against {}", rhs[i]);
        }
    }
}
