//! Dense LU with partial pivoting for the small problems of the nonlinear solvers (an
//! active-set cluster's Jacobian, the contacts' Newton matrix, the constraints' multipliers):
//! tens of unknowns, row-major, in place.
//!
//! The kernels, and the dot product the active-set solver's products go through, come in two
//! builds chosen once per process by [`fused_multiply_add`]: for CPUs with AVX2 and FMA3
//! (4-wide vectors, fused multiply-adds) and for the rest (the x86-64 baseline, 2-wide, plain
//! multiply and add). The clusters of the 8-car passage reach 120 points, where the
//! factorisation's m³/3 updates and the products' m² are most of the small problem's cost.
//! Both builds do the same operations in the same order; the fused one rounds a product and
//! its sum once instead of twice, so the two agree to round-off, and `BTCS_NO_FMA=1` gives the
//! plain one everywhere (docs/time-integration.md).

use super::fused_multiply_add;

/// `a·b + c`, rounded once where `FUSED` (only inside the AVX2/FMA build, where `mul_add` is
/// one instruction, not a library call).
#[inline(always)]
fn madd<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED { a.mul_add(b, c) } else { a * b + c }
}

/// Expands to a dispatcher `$name` over `$body::<FUSED>`: the AVX2/FMA build where the CPU has
/// it (x86-64, decided once), always fused on aarch64, plain elsewhere.
macro_rules! dispatch {
    ($(#[$doc:meta])* $vis:vis fn $name:ident / $fma:ident = $body:ident ($($arg:ident : $ty:ty),*) $(-> $ret:ty)?) => {
        $(#[$doc])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                if fused_multiply_add() {
                    // SAFETY: `fused_multiply_add()` is true only where AVX2 and FMA3 were
                    // detected at run time.
                    #[allow(unsafe_code)]
                    return unsafe { $fma($($arg),*) };
                }
                $body::<false>($($arg),*)
            }
            #[cfg(target_arch = "aarch64")]
            {
                if fused_multiply_add() { $body::<true>($($arg),*) } else { $body::<false>($($arg),*) }
            }
            #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
            {
                $body::<false>($($arg),*)
            }
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "fma,avx2")]
        fn $fma($($arg: $ty),*) $(-> $ret)? {
            $body::<true>($($arg),*)
        }
    };
}

dispatch! {
    /// LU factorisation with partial pivoting of the row-major m × m `a`, in place (L below
    /// the diagonal, unit diagonal implied; U on and above); the row swaps in `piv`. Returns
    /// `false` for a singular matrix.
    pub fn lu_factor / lu_factor_fma = lu_factor_with(a: &mut [f64], piv: &mut [usize], m: usize) -> bool
}

dispatch! {
    /// Solves `A x = b` in place with the factors of [`lu_factor`].
    ///
    /// [`lu_factor`] swaps whole rows, the multipliers already stored left of the diagonal
    /// included (LAPACK's layout: `P A = L U` with L's rows in their final order), so every
    /// swap goes onto `b` before the forward sweep. Applying swap k only just before column
    /// k's elimination — the other layout's order — is wrong here as soon as a later step
    /// pivots: the rows a later swap exchanges already carry updates made with the other's
    /// multipliers.
    pub fn lu_apply / lu_apply_fma = lu_apply_with(a: &[f64], piv: &[usize], b: &mut [f64], m: usize)
}

dispatch! {
    /// `xᵀy` over four accumulators (the order of [`super::dot`]), fused where the
    /// CPU allows.
    pub fn dot / dot_fma = dot_with(x: &[f64], y: &[f64]) -> f64
}

dispatch! {
    /// LDLᵀ factorisation without pivoting of the symmetric row-major m × m `a` (its lower
    /// triangle is read), in place: L below the diagonal (unit diagonal implied), D on it. For
    /// a matrix whose inertia is known: the first `positive` pivots must come out positive,
    /// the others negative, each larger than 1e-12 of its row's diagonal before elimination
    /// (`diag`: m values of scratch). Returns `false` otherwise (the caller then pivots: [`lu_factor`]). Half the work of
    /// [`lu_factor`].
    pub fn ldl_factor / ldl_factor_fma = ldl_factor_with(a: &mut [f64], diag: &mut [f64], m: usize, positive: usize) -> bool
}

dispatch! {
    /// Solves `A x = b` in place with the factors of [`ldl_factor`].
    pub fn ldl_apply / ldl_apply_fma = ldl_apply_with(a: &[f64], b: &mut [f64], m: usize)
}

/// Right-looking, as [`lu_factor`]: column k's entries below the pivot are copied into row k's
/// free upper part, so that every later row's update is one contiguous multiply-add over the
/// triangle left of its diagonal (half of LU's).
#[inline(always)]
fn ldl_factor_with<const FUSED: bool>(a: &mut [f64], diag: &mut [f64], m: usize, positive: usize) -> bool {
    let a = &mut a[..m * m];
    // The diagonal before elimination: a pivot far below its own is round-off, not a pivot.
    for (k, x) in diag[..m].iter_mut().enumerate() {
        *x = a[k * m + k].abs();
    }
    for k in 0..m {
        let d = a[k * m + k];
        let sign_ok = if k < positive { d > 0.0 } else { d < 0.0 };
        if !(sign_ok && d.is_finite() && d.abs() > 1e-12 * diag[k]) {
            return false;
        }
        for i in k + 1..m {
            a[k * m + i] = a[i * m + k];
        }
        let (upper, lower) = a.split_at_mut((k + 1) * m);
        let pivot_row = &upper[k * m..(k + 1) * m];
        for i in k + 1..m {
            let row = &mut lower[(i - k - 1) * m..(i - k) * m];
            let v = pivot_row[i];
            let l = v / d;
            row[k] = l;
            if l != 0.0 {
                for (x, &y) in row[k + 1..=i].iter_mut().zip(&pivot_row[k + 1..=i]) {
                    *x = madd::<FUSED>(-l, y, *x);
                }
            }
        }
    }
    true
}

#[inline(always)]
fn ldl_apply_with<const FUSED: bool>(a: &[f64], b: &mut [f64], m: usize) {
    let (a, b) = (&a[..m * m], &mut b[..m]);
    // L y = b, row by row.
    for i in 1..m {
        let s = dot_with::<FUSED>(&a[i * m..i * m + i], &b[..i]);
        b[i] -= s;
    }
    for i in 0..m {
        b[i] /= a[i * m + i];
    }
    // Lᵀ x = z from the last unknown up: each finished xₖ leaves row k's share on the others.
    for k in (1..m).rev() {
        let xk = b[k];
        for (x, &l) in b[..k].iter_mut().zip(&a[k * m..k * m + k]) {
            *x = madd::<FUSED>(-l, xk, *x);
        }
    }
}

#[inline(always)]
fn lu_factor_with<const FUSED: bool>(a: &mut [f64], piv: &mut [usize], m: usize) -> bool {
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
                    *x = madd::<FUSED>(-f, y, *x);
                }
            }
        }
    }
    true
}

#[inline(always)]
fn lu_apply_with<const FUSED: bool>(a: &[f64], piv: &[usize], b: &mut [f64], m: usize) {
    let (a, b) = (&a[..m * m], &mut b[..m]);
    for (k, &p) in piv[..m].iter().enumerate() {
        b.swap(k, p);
    }
    // L y = P b, unit diagonal, row by row: each row one contiguous dot product.
    for i in 1..m {
        let s = dot_with::<FUSED>(&a[i * m..i * m + i], &b[..i]);
        b[i] -= s;
    }
    // U x = y, from the last row up.
    for k in (0..m).rev() {
        let s = dot_with::<FUSED>(&a[k * m + k + 1..(k + 1) * m], &b[k + 1..]);
        b[k] = (b[k] - s) / a[k * m + k];
    }
}

#[inline(always)]
pub(super) fn dot_with<const FUSED: bool>(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let tail: f64 = xc.remainder().iter().zip(yc.remainder()).map(|(a, b)| a * b).sum();
    for (a, b) in xc.zip(yc) {
        for l in 0..4 {
            acc[l] = madd::<FUSED>(a[l], b[l], acc[l]);
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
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

    /// The fused build and the plain one do the same operations in the same order: they agree
    /// to round-off (each multiply-add rounded once instead of twice), here 1e-12 on solutions
    /// of size one with condition numbers up to 1e4.
    #[test]
    fn fused_and_plain_kernels_agree() {
        for (m, seed) in [(1, 7), (5, 8), (16, 9), (41, 10), (120, 11)] {
            let a0 = pivoting_matrix(m, seed);
            let b0: Vec<f64> = (0..m).map(|i| 1.0 - i as f64 * 0.01).collect();
            let solve = |fused: bool| {
                let (mut a, mut piv, mut x) = (a0.clone(), vec![0; m], b0.clone());
                if fused {
                    assert!(lu_factor_with::<true>(&mut a, &mut piv, m));
                    lu_apply_with::<true>(&a, &piv, &mut x, m);
                } else {
                    assert!(lu_factor_with::<false>(&mut a, &mut piv, m));
                    lu_apply_with::<false>(&a, &piv, &mut x, m);
                }
                x
            };
            let (fused, plain) = (solve(true), solve(false));
            let scale = plain.iter().fold(1.0f64, |s, x| s.max(x.abs()));
            let err = fused.iter().zip(&plain).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(err <= 1e-12 * scale, "m = {m}: fused and plain differ by {err:e}");
            // And the dispatching entry points give one of the two.
            let (mut a, mut piv, mut x) = (a0.clone(), vec![0; m], b0.clone());
            assert!(lu_factor(&mut a, &mut piv, m));
            lu_apply(&a, &piv, &mut x, m);
            assert!(x == fused || x == plain, "m = {m}: the dispatcher matches neither build");
        }
        let x: Vec<f64> = (0..23).map(|i| 0.5 + i as f64).collect();
        let y: Vec<f64> = (0..23).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let exact: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
        for d in [dot(&x, &y), dot_with::<true>(&x, &y), dot_with::<false>(&x, &y)] {
            assert!((d - exact).abs() <= 1e-14 * exact, "dot {d} against {exact}");
        }
    }

    /// A symmetric matrix of known inertia: D⁻¹ + W with W = GᵀG positive definite and D of
    /// mixed signs, the positive rows first, as the active-set solver builds it.
    fn signed_matrix(m: usize, positive: usize, seed: u64) -> Vec<f64> {
        let g = pivoting_matrix(m, seed);
        let mut a = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                a[i * m + j] = (0..m).map(|k| g[k * m + i] * g[k * m + j]).sum::<f64>() / m as f64;
            }
        }
        for i in 0..m {
            // 1/f: large positive, large negative (a stiff law leaving its reference) or small.
            let inv_f = if i < positive { 0.5 + i as f64 * 0.1 } else { -(4.0 + i as f64) };
            a[i * m + i] += inv_f;
        }
        a
    }

    #[test]
    fn ldl_solves_matrices_of_known_inertia() {
        for (m, positive, seed) in [(1, 1, 1), (1, 0, 2), (4, 2, 3), (17, 10, 4), (60, 45, 5), (60, 60, 6)] {
            let a0 = signed_matrix(m, positive, seed);
            let x0: Vec<f64> = (0..m).map(|i| 1.0 - i as f64 * 0.02).collect();
            let b0: Vec<f64> = (0..m).map(|i| (0..m).map(|j| a0[i * m + j] * x0[j]).sum()).collect();
            for fused in [false, true] {
                let (mut a, mut x) = (a0.clone(), b0.clone());
                let ok = if fused {
                    ldl_factor_with::<true>(&mut a, &mut vec![0.0; m], m, positive)
                } else {
                    ldl_factor_with::<false>(&mut a, &mut vec![0.0; m], m, positive)
                };
                assert!(ok, "m = {m}, {positive} positive: refused");
                if fused {
                    ldl_apply_with::<true>(&a, &mut x, m);
                } else {
                    ldl_apply_with::<false>(&a, &mut x, m);
                }
                let err = x.iter().zip(&x0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(err < 1e-11, "m = {m}, {positive} positive, fused {fused}: error {err:e}");
            }
        }
    }

    #[test]
    fn ldl_refuses_a_wrong_inertia() {
        // Claiming every pivot positive for a matrix with negative ones must fail, not return
        // a factor of the wrong sign.
        let m = 12;
        let mut a = signed_matrix(m, 6, 7);
        assert!(!ldl_factor(&mut a, &mut vec![0.0; m], m, m));
        // A zero pivot (a singular leading block) is refused as well.
        let mut z = vec![1.0, 1.0, 1.0, 1.0];
        assert!(!ldl_factor(&mut z, &mut [0.0; 2], 2, 2));
    }

    #[test]
    fn singular_matrix_is_refused() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!lu_factor(&mut a, &mut [0; 2], 2));
    }
}
