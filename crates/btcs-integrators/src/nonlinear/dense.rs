//! Dense LU with partial pivoting for the small problems of the nonlinear solvers (a
//! cluster's Jacobian, the contacts' Newton matrix): tens of unknowns, row-major, in place.

use btcs_model::linalg::dot;

/// LU factorisation with partial pivoting of the row-major m × m `a`, in place (L below the
/// diagonal, unit diagonal implied; U on and above); the row swaps in `piv`. Returns `false`
/// for a singular matrix.
pub(crate) fn lu_factor(a: &mut [f64], piv: &mut [usize], m: usize) -> bool {
    for k in 0..m {
        let p = (k..m).max_by(|&i, &j| a[i * m + k].abs().total_cmp(&a[j * m + k].abs())).unwrap_or(k);
        piv[k] = p;
        if p != k {
            for j in 0..m {
                a.swap(k * m + j, p * m + j);
            }
        }
        let d = a[k * m + k];
        if !(d.abs() > 0.0 && d.is_finite()) {
            return false;
        }
        for i in k + 1..m {
            let f = a[i * m + k] / d;
            a[i * m + k] = f;
            if f != 0.0 {
                let (upper, lower) = a.split_at_mut(i * m);
                let pivot_row = &upper[k * m + k + 1..k * m + m];
                for (x, &y) in lower[k + 1..m].iter_mut().zip(pivot_row) {
                    *x -= f * y;
                }
            }
        }
    }
    true
}

/// Solves `A x = b` in place with the factors of [`lu_factor`].
///
/// [`lu_factor`] swaps whole rows, the multipliers already stored left of the diagonal
/// included (LAPACK's layout: `P A = L U` with L's rows in their final order), so every swap
/// goes onto `b` before the forward sweep. Applying swap k only just before column k's
/// elimination — the other layout's order — is wrong here as soon as a later step pivots:
/// the rows a later swap exchanges already carry updates made with the other's multipliers.
pub(crate) fn lu_apply(a: &[f64], piv: &[usize], b: &mut [f64], m: usize) {
    let (a, b) = (&a[..m * m], &mut b[..m]);
    for (k, &p) in piv[..m].iter().enumerate() {
        b.swap(k, p);
    }
    // L y = P b, unit diagonal, row by row: each row one contiguous dot product.
    for i in 1..m {
        let s = dot(&a[i * m..i * m + i], &b[..i]);
        b[i] -= s;
    }
    // U x = y, from the last row up.
    for k in (0..m).rev() {
        let s = dot(&a[k * m + k + 1..(k + 1) * m], &b[k + 1..]);
        b[k] = (b[k] - s) / a[k * m + k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A matrix whose partial pivoting swaps rows at several steps, not only the first.
    fn pivoting_matrix(m: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut a: Vec<f64> = (0..m * m).map(|_| next()).collect();
        // Small diagonal: no step can keep its own row as pivot by dominance.
        for k in 0..m {
            a[k * m + k] *= 1e-3;
        }
        a
    }

    #[test]
    fn solves_with_pivots_at_later_steps() {
        for (m, seed) in [(2, 1), (3, 2), (6, 3), (17, 4), (40, 5)] {
            let a0 = pivoting_matrix(m, seed);
            let x0: Vec<f64> = (0..m).map(|i| 1.0 + i as f64 * 0.25).collect();
            let b0: Vec<f64> = (0..m).map(|i| (0..m).map(|j| a0[i * m + j] * x0[j]).sum()).collect();
            let (mut a, mut piv, mut x) = (a0.clone(), vec![0; m], b0.clone());
            assert!(lu_factor(&mut a, &mut piv, m));
            if m >= 3 {
                assert!(
                    piv[1..].iter().enumerate().any(|(k, &p)| p != k + 1),
                    "m = {m}: no later swap: {piv:?}"
                );
            }
            lu_apply(&a, &piv, &mut x, m);
            let err = x.iter().zip(&x0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            // Partial pivoting keeps the growth small: the error is round-off times a modest
            // condition number (random matrices of this size: 1e2–1e4).
            assert!(err < 1e-9, "m = {m}: error {err:e}");
        }
    }

    #[test]
    fn singular_matrix_is_refused() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!lu_factor(&mut a, &mut [0; 2], 2));
    }
}
