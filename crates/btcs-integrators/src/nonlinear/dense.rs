//! Dense LU with partial pivoting for the small problems of the nonlinear solvers (a
//! cluster's Jacobian, the contacts' Newton matrix): tens of unknowns, row-major, in place.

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
pub(crate) fn lu_apply(a: &[f64], piv: &[usize], b: &mut [f64], m: usize) {
    for k in 0..m {
        b.swap(k, piv[k]);
        let bk = b[k];
        if bk != 0.0 {
            for i in k + 1..m {
                b[i] -= a[i * m + k] * bk;
            }
        }
    }
    for k in (0..m).rev() {
        let s: f64 = (k + 1..m).map(|j| a[k * m + j] * b[j]).sum();
        b[k] = (b[k] - s) / a[k * m + k];
    }
}
