//! Sparse matrices and the linear solvers behind every implicit step.
//!
//! Matrices are stored as faer compressed-column matrices ([`SparseMatrix`]), both triangles
//! present. Two factorisations of a symmetric positive definite matrix sit behind one
//! [`LinearSolver`] trait:
//!
//! * [`BandedLdlt`] — a lean banded LDLᵀ. Beams, and track models whose degrees of freedom are
//!   numbered along x, have a narrow band; the banded solve is then the cheapest exact solve
//!   there is and allocates nothing.
//! * [`SparseCholesky`] — faer's sparse Cholesky with AMD ordering, for general patterns. The
//!   symbolic analysis and the numeric factor are computed once; every solve reuses a
//!   preallocated workspace, so it allocates nothing either.
//!
//! [`factorise`] picks between them from the band width ([`SolverChoice::Auto`]).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};
use serde::{Deserialize, Serialize};

use crate::error::ModelError;

pub mod dense;
mod pairs;
use pairs::{PairSweeps, Run};

/// Compressed-column sparse matrix with `usize` indices; symmetric matrices hold both triangles.
pub type SparseMatrix = SparseColMat<usize, f64>;

/// Builds an `n × n` sparse matrix from (row, col, value) entries; duplicates are summed.
pub fn sparse_from_triplets(n: usize, entries: &[(usize, usize, f64)]) -> Result<SparseMatrix, ModelError> {
    let t: Vec<Triplet<usize, usize, f64>> = entries.iter().map(|&(r, c, v)| Triplet::new(r, c, v)).collect();
    SparseColMat::try_new_from_triplets(n, n, &t)
        .map_err(|e| ModelError::LinearAlgebra { context: "sparse assembly".into(), message: e.to_string() })
}

/// The stored entries `(row, col, value)` of a matrix, column by column.
pub fn entries(a: &SparseMatrix) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
    let col_ptr = a.symbolic().col_ptr();
    let row_idx = a.symbolic().row_idx();
    (0..a.ncols()).flat_map(move |j| (col_ptr[j]..col_ptr[j + 1]).map(move |p| (row_idx[p], j, a.val()[p])))
}

/// `y = A x`, overwriting `y`. Allocation-free.
pub fn mul_vec(a: &SparseMatrix, x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    mul_vec_add(a, x, 1.0, y);
}

/// `y += s · A x`. Allocation-free.
pub fn mul_vec_add(a: &SparseMatrix, x: &[f64], s: f64, y: &mut [f64]) {
    let col_ptr = a.symbolic().col_ptr();
    let row_idx = a.symbolic().row_idx();
    let val = a.val();
    for (j, &xj) in x.iter().enumerate() {
        let sx = s * xj;
        if sx == 0.0 {
            continue;
        }
        for p in col_ptr[j]..col_ptr[j + 1] {
            y[row_idx[p]] += val[p] * sx;
        }
    }
}

/// `y += s · A x` for a **symmetric** `A` (both triangles stored), read column by column as
/// `yⱼ += s · Σᵢ Aᵢⱼ xᵢ`: a gather per entry of y instead of a scatter into it, so no entry
/// waits for the previous column's update (about twice as fast as [`mul_vec_add`] on the
/// track's band matrices). Allocation-free.
pub fn sym_mul_vec_add(a: &SparseMatrix, x: &[f64], s: f64, y: &mut [f64]) {
    let col_ptr = a.symbolic().col_ptr();
    let row_idx = a.symbolic().row_idx();
    let val = a.val();
    for (j, yj) in y.iter_mut().enumerate() {
        let (start, end) = (col_ptr[j], col_ptr[j + 1]);
        let dot: f64 = row_idx[start..end].iter().zip(&val[start..end]).map(|(&i, &v)| v * x[i]).sum();
        *yj += s * dot;
    }
}

/// Two symmetric matrices on one pattern (the union of theirs), for `y −= A x + B z` in one
/// pass: the step's stiffness and damping products read the indices once, each entry's two
/// values as one pair and each row's `(xᵢ, zᵢ)` as one pair, instead of two passes over two
/// patterns. Only the lower triangle is kept (column j: rows i ≥ j) and each off-diagonal
/// entry serves both of its places: the product streams from the second-level cache, so
/// halving the bytes read halves its time (docs/linear-algebra.md).
#[derive(Debug, Clone)]
pub struct SymmetricPair {
    /// `col_ptr[j]..col_ptr[j + 1]`: column j's entries on and below the diagonal.
    col_ptr: Vec<u32>,
    /// Row indices; `u32` halves their memory traffic (dimensions are bounded far below 2³²).
    row_idx: Vec<u32>,
    /// `(Aᵢⱼ, Bᵢⱼ)` of every entry of the union pattern's lower triangle.
    values: Vec<[f64; 2]>,
    /// With fused multiply-adds ([`fused_multiply_add`], decided here, outside any step).
    fused: bool,
}

impl SymmetricPair {
    /// `A` and `B` (both triangles stored, same dimension) on the union of their patterns.
    pub fn new(a: &SparseMatrix, b: &SparseMatrix) -> Result<Self, ModelError> {
        let n = a.nrows();
        let mut all: Vec<(usize, usize, f64)> =
            entries(a).chain(entries(b)).filter(|&(i, j, _)| i >= j).map(|(i, j, _)| (i, j, 0.0)).collect();
        if u32::try_from(n).is_err() || u32::try_from(all.len()).is_err() {
            return Err(ModelError::LinearAlgebra {
                context: "stiffness and damping products".into(),
                message: format!("{n} DOF exceed the 2³² rows and entries the paired product indexes"),
            });
        }
        all.sort_unstable_by_key(|&(i, j, _)| (j, i));
        all.dedup_by_key(|e| (e.0, e.1));
        let mut col_ptr = vec![0u32; n + 1];
        for &(_, j, _) in &all {
            col_ptr[j + 1] += 1;
        }
        for j in 0..n {
            col_ptr[j + 1] += col_ptr[j];
        }
        let row_idx: Vec<u32> = all.iter().map(|&(i, _, _)| i as u32).collect();
        let mut values = vec![[0.0; 2]; row_idx.len()];
        for (slot, m) in [a, b].into_iter().enumerate() {
            for (i, j, v) in entries(m).filter(|&(i, j, _)| i >= j) {
                let range = col_ptr[j] as usize..col_ptr[j + 1] as usize;
                let p = range.start
                    + row_idx[range].binary_search(&(i as u32)).expect("entry in the union pattern");
                values[p][slot] += v;
            }
        }
        Ok(Self { col_ptr, row_idx, values, fused: fused_multiply_add() })
    }

    /// `y −= A x + B z`, with `xz[i] = (xᵢ, zᵢ)`. Allocation-free.
    ///
    /// Column j gathers `Σᵢ (Aᵢⱼ xᵢ + Bᵢⱼ zᵢ)` over its rows i > j into yⱼ and scatters
    /// `Aᵢⱼ xⱼ + Bᵢⱼ zⱼ` into each yᵢ: the scattered rows lie within the band ahead of j,
    /// in the first-level cache, and none of them is yⱼ, so the two streams do not wait on
    /// each other. With fused multiply-adds where the CPU has them ([`fused_multiply_add`]).
    pub fn sub_mul_pairs(&self, xz: &[[f64; 2]], y: &mut [f64]) {
        if self.fused { self.sub_mul_pairs_fused(xz, y) } else { self.sub_mul_pairs_with::<false>(xz, y) }
    }

    #[inline(always)]
    fn sub_mul_pairs_with<const FUSED: bool>(&self, xz: &[[f64; 2]], y: &mut [f64]) {
        let n = y.len();
        let xz = &xz[..n];
        let col_ptr = &self.col_ptr[..n + 1];
        for j in 0..n {
            let (start, end) = (col_ptr[j] as usize, col_ptr[j + 1] as usize);
            let (rows, values) = (&self.row_idx[start..end], &self.values[start..end]);
            let xj = xz[j];
            // The diagonal, when stored, is the column's first entry (rows ascend from j).
            let (mut s, off) = match (rows.first(), values.first()) {
                (Some(&i), Some(v)) if i as usize == j => ([v[0] * xj[0], v[1] * xj[1]], 1),
                _ => ([0.0; 2], 0),
            };
            for (&i, v) in rows[off..].iter().zip(&values[off..]) {
                let i = i as usize;
                let xi = xz[i];
                s = [madd::<FUSED>(v[0], xi[0], s[0]), madd::<FUSED>(v[1], xi[1], s[1])];
                y[i] -= madd::<FUSED>(v[0], xj[0], v[1] * xj[1]);
            }
            y[j] -= s[0] + s[1];
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "fma,avx2")]
    fn sub_mul_pairs_fma(&self, xz: &[[f64; 2]], y: &mut [f64]) {
        self.sub_mul_pairs_with::<true>(xz, y)
    }

    #[cfg(target_arch = "x86_64")]
    #[allow(unsafe_code)]
    fn sub_mul_pairs_fused(&self, xz: &[[f64; 2]], y: &mut [f64]) {
        // SAFETY: called only when `fused` is set, which `fused_multiply_add()` does only
        // where it detected FMA3 and AVX2 at run time.
        unsafe { self.sub_mul_pairs_fma(xz, y) }
    }

    #[cfg(not(target_arch = "x86_64"))]
    fn sub_mul_pairs_fused(&self, xz: &[[f64; 2]], y: &mut [f64]) {
        if cfg!(target_arch = "aarch64") {
            self.sub_mul_pairs_with::<true>(xz, y)
        } else {
            self.sub_mul_pairs_with::<false>(xz, y)
        }
    }

    /// `y −= A x + B z`. Allocation-free, but interleaves `x` and `z` into `scratch` first;
    /// [`Self::sub_mul_pairs`] takes them paired already.
    pub fn sub_mul_vec(&self, x: &[f64], z: &[f64], scratch: &mut Vec<[f64; 2]>, y: &mut [f64]) {
        scratch.clear();
        scratch.extend(x.iter().zip(z).map(|(&a, &b)| [a, b]));
        self.sub_mul_pairs(scratch, y);
    }
}

/// `xᵀ A x` for a symmetric `A` (energies). Allocation-free.
pub fn quadratic_form(a: &SparseMatrix, x: &[f64]) -> f64 {
    let col_ptr = a.symbolic().col_ptr();
    let row_idx = a.symbolic().row_idx();
    let val = a.val();
    let mut s = 0.0;
    for (j, &xj) in x.iter().enumerate() {
        let mut cj = 0.0;
        for p in col_ptr[j]..col_ptr[j + 1] {
            cj += val[p] * x[row_idx[p]];
        }
        s += xj * cj;
    }
    s
}

/// Linear combination `Σ cᵢ Aᵢ` of matrices of the same dimension.
pub fn linear_combination(terms: &[(f64, &SparseMatrix)]) -> Result<SparseMatrix, ModelError> {
    let n = terms.first().map(|t| t.1.nrows()).unwrap_or(0);
    let mut all = Vec::new();
    for &(c, a) in terms {
        if c == 0.0 {
            continue;
        }
        all.extend(entries(a).map(|(i, j, v)| (i, j, c * v)));
    }
    sparse_from_triplets(n, &all)
}

/// Half band width: the largest `|i − j|` over stored entries.
pub fn half_bandwidth(a: &SparseMatrix) -> usize {
    entries(a).map(|(i, j, _)| i.abs_diff(j)).max().unwrap_or(0)
}

/// Solves `A x = b` in place for a factorised symmetric positive definite `A`.
pub trait LinearSolver: Send {
    /// Dimension of the system.
    fn dim(&self) -> usize;
    /// Overwrites `rhs` with the solution. Must not allocate.
    fn solve_in_place(&mut self, rhs: &mut [f64]);
    /// Short name for run reports.
    fn name(&self) -> &'static str;
}

/// Which factorisation to use.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SolverChoice {
    /// Banded LDLᵀ when the half band width is at most 64 (or small against n), else sparse Cholesky.
    #[default]
    Auto,
    /// Always the banded LDLᵀ.
    Banded,
    /// Always faer's sparse Cholesky (AMD ordering).
    SparseCholesky,
}

/// Factorises `a` with the chosen solver.
pub fn factorise(a: &SparseMatrix, choice: SolverChoice) -> Result<Box<dyn LinearSolver>, ModelError> {
    let banded = match choice {
        SolverChoice::Banded => true,
        SolverChoice::SparseCholesky => false,
        SolverChoice::Auto => {
            let b = half_bandwidth(a);
            b <= 64 || b * b <= a.nrows()
        }
    };
    if banded { Ok(Box::new(BandedLdlt::new(a)?)) } else { Ok(Box::new(SparseCholesky::new(a)?)) }
}

/// Banded LDLᵀ factor of a symmetric positive definite matrix.
///
/// Storage: row `i` holds `L[i][i−b..i]` in `lower[i·b ..(i+1)·b]` (left-padded with zeros for
/// the first rows), `1/d[i]` the reciprocal pivot. Factorisation costs `O(n b²)`, a solve `O(n b)`.
#[derive(Debug, Clone)]
pub struct BandedLdlt {
    n: usize,
    b: usize,
    lower: Vec<f64>,
    /// `upper[i·b + k] = L[i+1+k][i]`: the rows of Lᵀ (zero-padded at the end).
    upper: Vec<f64>,
    /// Reciprocal pivots 1/d[i].
    d_inv: Vec<f64>,
    /// Sweeps with fused multiply-adds ([`fused_multiply_add`]).
    fused: bool,
    /// The coefficients of the sweeps two rows per link (`pairs.rs`), for the widths with a
    /// fixed kernel and enough rows; `None`: one row per link.
    pairs: Option<PairSweeps>,
}

/// The widest band with a kernel of its own width ([`BandedLdlt::solve_dispatch`]).
const MAX_FIXED: usize = 16;

/// How many of the newest unknowns a fixed-width sweep keeps in registers (see
/// [`BandedLdlt::solve_fixed`]).
const NEWEST: usize = 4;

/// `a·b + c`, fused (one rounding, one instruction) when `FUSED`, else a multiply and an add
/// rounded apart. Only called with `FUSED = true` inside a function compiled for a CPU that
/// has the instruction ([`fused_multiply_add`]); elsewhere `mul_add` would be a library call.
#[inline(always)]
fn madd<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED { a.mul_add(b, c) } else { a * b + c }
}

/// Whether the banded sweeps and the step's paired product use fused multiply-adds: on x86-64
/// when the CPU has FMA3 and AVX2 (Intel since 2013, AMD since 2015) and the environment does
/// not set `BTCS_NO_FMA`; always on aarch64, never elsewhere. Decided once per process.
///
/// A sweep is a latency chain (row i waits for the unknown just solved) and a fused
/// multiply-add halves each link: 4 cycles instead of a multiply's 4 and an add's 4. The two
/// paths round differently, so results agree to round-off (≈ 1e-16 relative per operation),
/// not bit for bit; on one machine they are the same on every run and thread count.
/// `BTCS_NO_FMA=1` reproduces, bit for bit, a run made on a CPU without the instruction.
pub fn fused_multiply_add() -> bool {
    static FUSED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FUSED.get_or_init(|| {
        if std::env::var_os("BTCS_NO_FMA").is_some() {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
        }
        #[cfg(target_arch = "aarch64")]
        {
            true
        }
        #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
        {
            false
        }
    })
}

/// `Σ_{k<m} row[k]·x[k]` over two accumulators, `m ≤ B` known at compile time once inlined.
#[inline(always)]
fn fixed_partial_dot<const B: usize, const FUSED: bool>(
    row: &[f64; B],
    x: &[f64; B],
    from: usize,
    to: usize,
) -> f64 {
    let (mut a0, mut a1) = (0.0f64, 0.0f64);
    let mut k = from;
    while k + 1 < to {
        a0 = madd::<FUSED>(row[k], x[k], a0);
        a1 = madd::<FUSED>(row[k + 1], x[k + 1], a1);
        k += 2;
    }
    if k < to {
        a0 = madd::<FUSED>(row[k], x[k], a0);
    }
    a0 + a1
}

/// `Σ x[k]·y[k]` over four accumulators, so that the sum vectorises; the slices have the
/// same length. Always the plain multiply and add: the banded solve's separate path, the
/// one `BTCS_NO_FMA=1` reproduces bit for bit; [`dense::dot`] is the same sum, fused where the
/// CPU allows, for the nonlinear solvers.
#[inline]
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    dense::dot_with::<false>(x, y)
}

impl BandedLdlt {
    /// Factorises `a`; fails on a non-positive pivot (matrix not positive definite).
    pub fn new(a: &SparseMatrix) -> Result<Self, ModelError> {
        let n = a.nrows();
        let b = half_bandwidth(a).max(1);
        // Dense band of the lower triangle: band[i*b + (j - (i-b))] = A[i][j] for i-b <= j < i.
        let mut lower = vec![0.0; n * b];
        let mut d = vec![0.0; n];
        for (i, j, v) in entries(a) {
            if i == j {
                d[i] += v;
            } else if i > j {
                lower[i * b + (j + b - i)] += v;
            }
        }
        // Row-oriented LDLᵀ: for each row i, L[i][j] = (A[i][j] − Σ_k L[i][k] d[k] L[j][k]) / d[j].
        for i in 0..n {
            let j0 = i.saturating_sub(b);
            for j in j0..i {
                let mut s = lower[i * b + (j + b - i)];
                let k0 = j0.max(j.saturating_sub(b));
                for k in k0..j {
                    s -= lower[i * b + (k + b - i)] * d[k] * lower[j * b + (k + b - j)];
                }
                lower[i * b + (j + b - i)] = s / d[j];
            }
            let mut s = d[i];
            for k in j0..i {
                let l = lower[i * b + (k + b - i)];
                s -= l * l * d[k];
            }
            if !(s > 0.0 && s.is_finite()) {
                return Err(ModelError::LinearAlgebra {
                    context: "banded LDLᵀ factorisation".into(),
                    message: format!(
                        "pivot {s:e} at row {i}: the matrix is not positive definite \
                         (an unsupported beam, a zero mass or stiffness?)"
                    ),
                });
            }
            d[i] = s;
        }
        let d_inv = d.iter().map(|x| 1.0 / x).collect();
        // Lᵀ by rows, so that the backward sweep reads contiguous memory too.
        let mut upper = vec![0.0; n * b];
        for i in 0..n {
            for k in 0..b.min(n - 1 - i) {
                let j = i + 1 + k;
                upper[i * b + k] = lower[j * b + (i + b - j)];
            }
        }
        let pairs = (b <= MAX_FIXED && n > 2 * b + 2).then(|| PairSweeps::new(n, b, &lower, &upper));
        Ok(Self { n, b, lower, upper, d_inv, fused: fused_multiply_add(), pairs })
    }

    /// The sweeps two rows per link (`true`, the default where the band has a fixed-width
    /// kernel) or one row per link: the two agree to round-off; for comparisons and tests.
    pub fn with_row_pairs(mut self, on: bool) -> Self {
        self.pairs = if on && self.b <= MAX_FIXED && self.n > 2 * self.b + 2 {
            Some(PairSweeps::new(self.n, self.b, &self.lower, &self.upper))
        } else {
            None
        };
        self
    }

    /// Half band width of the factor.
    pub fn half_bandwidth(&self) -> usize {
        self.b
    }

    /// Both sweeps in row form, any band width: `L y = x`, then `D Lᵀ x = y` from the copy of
    /// Lᵀ's rows, so both read contiguous memory.
    fn solve_any(&self, x: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        for i in 0..n {
            let j0 = i.saturating_sub(b);
            x[i] -= dot(&self.lower[i * b + (j0 + b - i)..(i + 1) * b], &x[j0..i]);
        }
        for i in (0..n).rev() {
            let m = b.min(n - 1 - i);
            x[i] = x[i] * self.d_inv[i] - dot(&self.upper[i * b..i * b + m], &x[i + 1..i + 1 + m]);
        }
    }

    /// [`Self::solve_any`] for a band width `B` fixed at compile time.
    ///
    /// Each sweep is a chain: row i needs the unknowns just solved. What bounds it is the
    /// latency from one unknown to the next, not the arithmetic, so the row's sum is ordered
    /// by age: the older terms (read from memory, solved ≥ [`NEWEST`] rows ago) in two
    /// accumulators first, then the newest unknowns — carried in registers, never reloaded
    /// from a store just made — oldest first. The unknown of row i − k then enters k
    /// multiply-adds before the end of row i, so the chain costs one multiply-add per row
    /// (the bridge zone's solve, half band 10: 40.5 µs, 3.2 ns per row and sweep, against
    /// 65.3 µs, 5.2 ns, with the older terms summed in one tree and only the newest carried;
    /// `cargo bench --bench bridge_zone`, BENCHMARKS.md).
    #[inline(always)]
    fn solve_fixed<const B: usize, const FUSED: bool>(&self, x: &mut [f64]) {
        let n = self.n;
        if n <= 2 * B {
            return self.solve_any(x);
        }
        let r = NEWEST.min(B);
        for i in 0..B {
            x[i] -= dot(&self.lower[i * B + (B - i)..(i + 1) * B], &x[..i]);
        }
        // `recent[q]` = x[i − 1 − q].
        let mut recent = [0.0f64; NEWEST];
        for (q, v) in recent.iter_mut().enumerate().take(r) {
            *v = x[B - 1 - q];
        }
        for i in B..n {
            let row: &[f64; B] = self.lower[i * B..(i + 1) * B].try_into().expect("B entries");
            let xs: &[f64; B] = x[i - B..i].try_into().expect("B entries");
            let mut s = x[i] - fixed_partial_dot::<B, FUSED>(row, xs, 0, B - r);
            for q in (0..r).rev() {
                s = madd::<FUSED>(-row[B - 1 - q], recent[q], s);
            }
            for q in (1..r).rev() {
                recent[q] = recent[q - 1];
            }
            recent[0] = s;
            x[i] = s;
        }
        for i in (n - B..n).rev() {
            let m = n - 1 - i;
            x[i] = x[i] * self.d_inv[i] - dot(&self.upper[i * B..i * B + m], &x[i + 1..]);
        }
        // Mirrored: `upper` row i multiplies x[i+1..i+1+B], its first entry the newest.
        for (q, v) in recent.iter_mut().enumerate().take(r) {
            *v = x[n - B + q];
        }
        for i in (0..n - B).rev() {
            let row: &[f64; B] = self.upper[i * B..(i + 1) * B].try_into().expect("B entries");
            let xs: &[f64; B] = x[i + 1..i + 1 + B].try_into().expect("B entries");
            let mut s = x[i] * self.d_inv[i] - fixed_partial_dot::<B, FUSED>(row, xs, r, B);
            for q in (0..r).rev() {
                s = madd::<FUSED>(-row[q], recent[q], s);
            }
            for q in (1..r).rev() {
                recent[q] = recent[q - 1];
            }
            recent[0] = s;
            x[i] = s;
        }
    }
}

impl BandedLdlt {
    /// [`Self::solve_fixed`] two rows per link (`pairs.rs`): the rows before the first pair
    /// and after the last one at a time, every run of pairs with the kernel of its width.
    /// Inlined into the copy compiled for fused multiply-adds (elsewhere `mul_add` would be
    /// a library call).
    #[inline(always)]
    fn solve_pairs<const FUSED: bool>(&self, pairs: &PairSweeps, x: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        let x = &mut x[..n];
        macro_rules! by_width {
            ($kernel:ident, $run:expr, $($w:literal)*) => {
                match $run.width {
                    $($w => $kernel::<$w, FUSED>(b, &self.d_inv, pairs, $run, x),)*
                    w => unreachable!("a run of width {w} in a band of {b}"),
                }
            };
        }
        for i in 0..b {
            x[i] -= dot(&self.lower[i * b + (b - i)..(i + 1) * b], &x[..i]);
        }
        for run in &pairs.fwd_runs {
            by_width!(forward_run, run, 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16);
        }
        if (n - b) % 2 == 1 {
            let i = n - 1;
            x[i] -= dot(&self.lower[i * b..(i + 1) * b], &x[i - b..i]);
        }
        for i in (n - b..n).rev() {
            let m = n - 1 - i;
            x[i] = x[i] * self.d_inv[i] - dot(&self.upper[i * b..i * b + m], &x[i + 1..]);
        }
        for run in &pairs.bwd_runs {
            by_width!(backward_run, run, 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16);
        }
        if (n - b) % 2 == 1 {
            x[0] = x[0] * self.d_inv[0] - dot(&self.upper[..b], &x[1..1 + b]);
        }
    }
}

/// The forward pairs of one run, `W` unknowns back: each pair one sum of `W` two-lane
/// multiply-adds, the older unknowns from memory first, then the newest `NEWEST`, carried in
/// registers (never reloaded from a store just made), oldest first.
#[inline(always)]
fn forward_run<const W: usize, const FUSED: bool>(
    b: usize,
    _d_inv: &[f64],
    pairs: &PairSweeps,
    run: &Run,
    x: &mut [f64],
) {
    let r = NEWEST.min(W);
    // `recent[q]` = x[i − 1 − q].
    let mut recent = [0.0f64; NEWEST];
    let i0 = b + 2 * run.first;
    for (q, v) in recent.iter_mut().enumerate().take(r) {
        *v = x[i0 - 1 - q];
    }
    for p in run.first..run.end {
        let i = b + 2 * p;
        let o = run.offset + (p - run.first) * W;
        let c: &[[f64; 2]; W] = pairs.fwd[o..o + W].try_into().expect("W pairs");
        let xs: &[f64; W] = x[i - W..i].try_into().expect("W entries");
        let r0 = x[i];
        let mut s = [r0, madd::<FUSED>(-pairs.fwd_l[p], r0, x[i + 1])];
        for k in 0..W - r {
            s = madd2::<FUSED>(c[k], xs[k], s);
        }
        for q in (0..r).rev() {
            s = madd2::<FUSED>(c[W - 1 - q], recent[q], s);
        }
        shift_two(&mut recent, r, s[1], s[0]);
        x[i] = s[0];
        x[i + 1] = s[1];
    }
}

/// The backward pairs of one run, `W` unknowns ahead, mirrored from [`forward_run`].
#[inline(always)]
fn backward_run<const W: usize, const FUSED: bool>(
    b: usize,
    d_inv: &[f64],
    pairs: &PairSweeps,
    run: &Run,
    x: &mut [f64],
) {
    let n = x.len();
    let r = NEWEST.min(W);
    // `recent[q]` = x[i + 1 + q].
    let mut recent = [0.0f64; NEWEST];
    let i0 = n - b - 1 - 2 * run.first;
    for (q, v) in recent.iter_mut().enumerate().take(r) {
        *v = x[i0 + 1 + q];
    }
    for p in run.first..run.end {
        let i = n - b - 1 - 2 * p;
        let o = run.offset + (p - run.first) * W;
        let e: &[[f64; 2]; W] = pairs.bwd[o..o + W].try_into().expect("W pairs");
        let xs: &[f64; W] = x[i + 1..i + 1 + W].try_into().expect("W entries");
        let y0 = x[i] * d_inv[i];
        let mut s = [y0, madd::<FUSED>(-pairs.bwd_u[p], y0, x[i - 1] * d_inv[i - 1])];
        for k in (r..W).rev() {
            s = madd2::<FUSED>(e[k], xs[k], s);
        }
        for q in (0..r).rev() {
            s = madd2::<FUSED>(e[q], recent[q], s);
        }
        shift_two(&mut recent, r, s[1], s[0]);
        x[i] = s[0];
        x[i - 1] = s[1];
    }
}

/// `s − c·x` in both lanes (a pair's two rows), fused when `FUSED`.
#[inline(always)]
fn madd2<const FUSED: bool>(c: [f64; 2], x: f64, s: [f64; 2]) -> [f64; 2] {
    [madd::<FUSED>(-c[0], x, s[0]), madd::<FUSED>(-c[1], x, s[1])]
}

/// The register window of the newest unknowns after a pair: `newest` first, then `next`,
/// then what was there, moved on by two.
#[inline(always)]
fn shift_two(recent: &mut [f64; NEWEST], r: usize, newest: f64, next: f64) {
    for q in (2..r).rev() {
        recent[q] = recent[q - 2];
    }
    if r >= 2 {
        recent[1] = next;
    }
    recent[0] = newest;
}

impl BandedLdlt {
    /// The sweeps with the band width known at compile time for the common widths: the
    /// per-row work is only b multiply-adds, so loop and bounds-check overhead would
    /// otherwise cost as much as the arithmetic (measured: BENCHMARKS.md, "banded solve").
    #[inline(always)]
    fn solve_dispatch<const FUSED: bool>(&self, x: &mut [f64]) {
        macro_rules! fixed {
            ($($w:literal)*) => {
                match (self.b, &self.pairs) {
                    (_, Some(p)) => self.solve_pairs::<FUSED>(p, x),
                    $(($w, None) => self.solve_fixed::<$w, FUSED>(x),)*
                    _ => self.solve_any(x),
                }
            };
        }
        fixed!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
        // (the list ends at MAX_FIXED)
    }

    /// The fixed-width sweeps with fused multiply-adds, compiled for FMA3. Called only when
    /// [`fused_multiply_add`] has found the instruction on this CPU.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "fma")]
    fn solve_fused_fma(&self, x: &mut [f64]) {
        self.solve_dispatch::<true>(x)
    }

    #[cfg(target_arch = "x86_64")]
    #[allow(unsafe_code)]
    fn solve_fused(&self, x: &mut [f64]) {
        // SAFETY: `fused` is set only where `fused_multiply_add()` detected FMA3 (and AVX2)
        // at run time.
        unsafe { self.solve_fused_fma(x) }
    }

    /// aarch64 has the fused multiply-add in its base instruction set.
    #[cfg(target_arch = "aarch64")]
    fn solve_fused(&self, x: &mut [f64]) {
        self.solve_dispatch::<true>(x)
    }

    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    fn solve_fused(&self, x: &mut [f64]) {
        self.solve_dispatch::<false>(x)
    }
}

impl LinearSolver for BandedLdlt {
    fn dim(&self) -> usize {
        self.n
    }

    fn solve_in_place(&mut self, x: &mut [f64]) {
        if self.fused { self.solve_fused(x) } else { self.solve_dispatch::<false>(x) }
    }

    fn name(&self) -> &'static str {
        "banded-ldlt"
    }
}

/// faer sparse Cholesky (LLᵀ, AMD ordering) with a preallocated solve workspace.
pub struct SparseCholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    workspace: MemBuffer,
}

impl SparseCholesky {
    /// Symbolic analysis and numeric factorisation of `a`.
    pub fn new(a: &SparseMatrix) -> Result<Self, ModelError> {
        let fail = |context: &str, message: String| ModelError::LinearAlgebra {
            context: context.to_string(),
            message,
        };
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| fail("sparse Cholesky analysis", e.to_string()))?;
        let mut values = vec![0.0; symbolic.len_val()];
        let mut mem =
            MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| {
                fail("sparse Cholesky factorisation", format!("{e}: matrix not positive definite"))
            })?;
        let workspace = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        Ok(Self { symbolic, values, workspace })
    }
}

impl LinearSolver for SparseCholesky {
    fn dim(&self) -> usize {
        self.symbolic.nrows()
    }

    fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let n = rhs.len();
        let llt = LltRef::new(&self.symbolic, &self.values);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut self.workspace),
        );
    }

    fn name(&self) -> &'static str {
        "sparse-cholesky"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Symmetric, diagonally dominant: row i couples the `reach(i)` rows before it.
    fn spd_reaching(n: usize, reach: impl Fn(usize) -> usize) -> SparseMatrix {
        let mut e = Vec::new();
        for i in 0..n {
            let b = reach(i);
            e.push((i, i, 4.0 + b as f64 * 2.0 + (i % 3) as f64));
            for k in 1..=b.min(i) {
                let v = -1.0 / (k as f64 + (i % 5) as f64);
                e.push((i, i - k, v));
                e.push((i - k, i, v));
            }
        }
        sparse_from_triplets(n, &e).unwrap()
    }

    fn spd(n: usize, b: usize) -> SparseMatrix {
        spd_reaching(n, |_| b)
    }

    #[test]
    fn both_solvers_solve() {
        for &(n, b) in
            &[(1, 0), (7, 1), (50, 3), (200, 9), (15, 10), (21, 10), (300, 10), (40, 16), (120, 20)]
        {
            let a = spd(n, b);
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut rhs = vec![0.0; n];
            mul_vec(&a, &x, &mut rhs);
            for choice in [SolverChoice::Banded, SolverChoice::SparseCholesky] {
                let mut s = factorise(&a, choice).unwrap();
                let mut y = rhs.clone();
                s.solve_in_place(&mut y);
                let err = x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
                assert!(err < 1e-12, "{} n={n} b={b} err={err}", s.name());
            }
        }
    }

    #[test]
    fn fused_and_separate_sweeps_agree_at_every_width() {
        // The two arithmetic paths of the banded solve and of the paired product: the same
        // sums in the same order, rounded once or twice per multiply-add, so they agree to
        // a few units of round-off (the systems are well conditioned: |x| ≈ 1).
        for b in 1..=18 {
            let n = 40 + 7 * b;
            let a = spd(n, b);
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut rhs = vec![0.0; n];
            mul_vec(&a, &x, &mut rhs);
            let mut f = BandedLdlt::new(&a).unwrap();
            let mut plain = rhs.clone();
            f.fused = false;
            f.solve_in_place(&mut plain);
            let mut fused = rhs.clone();
            f.fused = fused_multiply_add();
            f.solve_in_place(&mut fused);
            for (y, label) in [(&plain, "separate"), (&fused, "fused")] {
                let err = x.iter().zip(y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
                assert!(err < 1e-13, "{label} b={b} err={err}");
            }
            let gap = plain.iter().zip(&fused).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
            assert!(gap < 1e-14, "b={b}: the paths differ by {gap}");
            let c = spd(n, b / 2);
            let pair = SymmetricPair::new(&a, &c).unwrap();
            let xz: Vec<[f64; 2]> = x.iter().map(|&v| [v, 1.0 - v]).collect();
            let (mut y1, mut y2) = (vec![0.5; n], vec![0.5; n]);
            pair.sub_mul_pairs_with::<false>(&xz, &mut y1);
            pair.sub_mul_pairs(&xz, &mut y2);
            let gap = y1.iter().zip(&y2).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
            assert!(gap < 1e-13, "b={b}: the products differ by {gap}");
        }
    }

    /// Both factors solve `rhs` to the unit-size solution `x` within 1e-13 and agree with each
    /// other within 1e-14, with and without fused multiply-adds.
    fn sweeps_agree(single: &BandedLdlt, paired: &BandedLdlt, x: &[f64], rhs: &[f64], label: &str) {
        for fused in [false, fused_multiply_add()] {
            let (mut s, mut p) = (single.clone(), paired.clone());
            s.fused = fused;
            p.fused = fused;
            let (mut ys, mut yp) = (rhs.to_vec(), rhs.to_vec());
            s.solve_in_place(&mut ys);
            p.solve_in_place(&mut yp);
            let err = x.iter().zip(&yp).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
            assert!(err < 1e-13, "{label} fused={fused}: error {err}");
            let gap = ys.iter().zip(&yp).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
            assert!(gap < 1e-14, "{label} fused={fused}: the sweeps differ by {gap}");
        }
    }

    #[test]
    fn paired_and_single_row_sweeps_agree() {
        // Every fixed width, an even and an odd count of paired rows, and sizes just above
        // and below where the pairs begin (n > 2b + 2).
        for b in 1..=MAX_FIXED + 1 {
            for n in [2 * b + 2, 2 * b + 3, 2 * b + 4, 40 + 7 * b, 41 + 7 * b] {
                let a = spd(n, b);
                let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
                let mut rhs = vec![0.0; n];
                mul_vec(&a, &x, &mut rhs);
                let single = BandedLdlt::new(&a).unwrap().with_row_pairs(false);
                let paired = BandedLdlt::new(&a).unwrap().with_row_pairs(true);
                assert_eq!(paired.pairs.is_some(), b <= MAX_FIXED && n > 2 * b + 2);
                sweeps_agree(&single, &paired, &x, &rhs, &format!("b={b} n={n}"));
            }
        }
    }

    /// A matrix whose rows reach back `narrow` entries, except a stretch in the middle (a
    /// bridge deck) that reaches `wide`, and one row that reaches the whole band.
    fn variable_band(n: usize, narrow: usize, wide: usize) -> SparseMatrix {
        spd_reaching(n, |i| {
            if (n / 3..n / 2).contains(&i) {
                wide
            } else if i == n - 7 {
                wide + 2
            } else {
                narrow
            }
        })
    }

    #[test]
    fn runs_of_pairs_follow_the_local_band() {
        for (n, narrow, wide) in [(400, 2, 9), (401, 3, 10), (999, 5, 12), (300, 1, 4), (257, 4, 4)] {
            let a = variable_band(n, narrow, wide);
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut rhs = vec![0.0; n];
            mul_vec(&a, &x, &mut rhs);
            let single = BandedLdlt::new(&a).unwrap().with_row_pairs(false);
            let paired = BandedLdlt::new(&a).unwrap();
            let pairs = paired.pairs.as_ref().expect("paired sweeps");
            // The narrow stretches are swept narrower than the band.
            assert!(pairs.fwd_runs.iter().any(|r| r.width < paired.half_bandwidth()) || narrow == wide);
            assert!(pairs.fwd_runs.iter().chain(&pairs.bwd_runs).all(|r| r.width <= paired.half_bandwidth()));
            sweeps_agree(&single, &paired, &x, &rhs, &format!("n={n} {narrow}/{wide}"));
        }
    }

    #[test]
    fn symmetric_product_equals_the_general_one() {
        let a = spd(60, 4);
        let x: Vec<f64> = (0..60).map(|i| (i as f64 * 0.7).cos()).collect();
        let (mut y1, mut y2) = (vec![1.0; 60], vec![1.0; 60]);
        mul_vec_add(&a, &x, -0.5, &mut y1);
        sym_mul_vec_add(&a, &x, -0.5, &mut y2);
        let err = y1.iter().zip(&y2).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(err < 1e-13, "{err}");
    }

    #[test]
    fn paired_product_equals_two_products() {
        let (a, b) = (spd(70, 4), spd(70, 2));
        let x: Vec<f64> = (0..70).map(|i| (i as f64 * 0.7).cos()).collect();
        let z: Vec<f64> = (0..70).map(|i| (i as f64 * 0.3).sin()).collect();
        let (mut y1, mut y2) = (vec![1.0; 70], vec![1.0; 70]);
        mul_vec_add(&a, &x, -1.0, &mut y1);
        mul_vec_add(&b, &z, -1.0, &mut y1);
        SymmetricPair::new(&a, &b).unwrap().sub_mul_vec(&x, &z, &mut Vec::new(), &mut y2);
        let err = y1.iter().zip(&y2).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(err < 1e-13, "{err}");
    }

    #[test]
    fn indefinite_matrix_is_reported() {
        let a = sparse_from_triplets(2, &[(0, 0, 1.0), (1, 1, -1.0)]).unwrap();
        assert!(BandedLdlt::new(&a).is_err());
        assert!(SparseCholesky::new(&a).is_err());
    }
}
