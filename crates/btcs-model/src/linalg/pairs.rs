//! The banded sweeps two rows at a time, each stretch of rows at its own width.
//!
//! A sweep of `L y = x` is a chain: row i needs the unknown of row i − 1. Row i + 1 can be
//! freed from row i's unknown by eliminating it once, at factorisation: with `l = L[i+1][i]`,
//!
//! ```text
//! x_i     =  r_i            − Σ_{k<i} L[i][k] x_k
//! x_{i+1} = (r_{i+1} − l r_i) − Σ_{k<i} (L[i+1][k] − l L[i][k]) x_k
//! ```
//!
//! — the 2 × 2 unit block of the pair inverted into its rows. Both rows of a pair then read
//! the same older unknowns, so the pair is one sum of two-lane multiply-adds (the lanes are
//! the pair's rows, the unknown is broadcast), and the chain advances two rows per link.
//! The backward sweep `D Lᵀ x = y` pairs rows i and i − 1 the same way with `u = L[i][i−1]`.
//!
//! A pair reads only as far back as its rows reach (their first nonzero of L, which is where
//! the matrix's own rows begin: a banded factor fills in only inside that envelope). On the
//! bridge zone most rows reach 2–6 unknowns back and only the deck's reach 8–10, so the
//! pairs are grouped into *runs* of [`CHUNK`] pairs or more, each swept at the widest reach
//! among its pairs with a kernel of that width; the work then follows the local band, not the
//! widest row of the whole matrix (measured: BENCHMARKS.md, "Two rows per link").
//!
//! Rounding: the pair's second row is summed in another order and through `l r_i`, so a
//! solve agrees with the one-row sweeps to round-off (the same on every run and thread
//! count), not bit for bit.

/// Pairs per run at least: a run's kernel is chosen by a jump on its width, so runs must be
/// long enough for that to cost nothing; short enough that one deep row widens few others.
const CHUNK: usize = 32;

/// A stretch of pairs swept at one width.
#[derive(Debug, Clone, Copy)]
pub(super) struct Run {
    /// Its first pair and one past its last.
    pub first: usize,
    pub end: usize,
    /// How many unknowns back (forward sweep) or ahead (backward) each of its pairs reads.
    pub width: usize,
    /// Where its coefficients start: pair p's are `[offset + (p − first)·width ..][..width]`.
    pub offset: usize,
}

/// Coefficients of the paired sweeps of a factor with half band `b` (≥ 1) and `n > 2b` rows.
#[derive(Debug, Clone)]
pub(super) struct PairSweeps {
    /// Forward pairs: rows `b + 2p`, `b + 2p + 1`, while both exist; their runs, and per
    /// pair `[c₀[k], c₁[k]]` for the columns `i − width + k`, and `l = L[i+1][i]`.
    pub fwd_runs: Vec<Run>,
    pub fwd: Vec<[f64; 2]>,
    pub fwd_l: Vec<f64>,
    /// Backward pairs: rows `i = n − b − 1 − 2p` and `i − 1`, while `i ≥ 1`; their runs, and
    /// per pair `[e₀[k], e₁[k]]` for the columns `i + 1 + k`, and `u = L[i][i−1]`.
    pub bwd_runs: Vec<Run>,
    pub bwd: Vec<[f64; 2]>,
    pub bwd_u: Vec<f64>,
}

impl PairSweeps {
    /// From the factor's rows: `lower[i·b + k] = L[i][i−b+k]` and `upper[i·b + k] = L[i+1+k][i]`.
    pub(super) fn new(n: usize, b: usize, lower: &[f64], upper: &[f64]) -> Self {
        // How far row i of L reaches back, and column i of L reaches down.
        let reach = |i: usize| lower[i * b..(i + 1) * b].iter().position(|&v| v != 0.0).map_or(0, |k| b - k);
        let extent =
            |i: usize| upper[i * b..(i + 1) * b].iter().rposition(|&v| v != 0.0).map_or(0, |k| k + 1);

        let forward = (n - b) / 2;
        let widths: Vec<usize> = (0..forward)
            .map(|p| {
                let i = b + 2 * p;
                reach(i).max(reach(i + 1).saturating_sub(1)).max(1)
            })
            .collect();
        let fwd_runs = runs(&widths);
        let mut fwd = Vec::new();
        let mut fwd_l = Vec::with_capacity(forward);
        for run in &fwd_runs {
            let w = run.width;
            for p in run.first..run.end {
                let i = b + 2 * p;
                let l = lower[(i + 1) * b + b - 1];
                for k in 0..w {
                    let c0 = lower[i * b + b - w + k];
                    // Row i + 1's entry of the same column, where its stored band has one.
                    let own = (b - w + k).checked_sub(1).map_or(0.0, |q| lower[(i + 1) * b + q]);
                    fwd.push([c0, own - l * c0]);
                }
                fwd_l.push(l);
            }
        }

        let backward = (n - b) / 2;
        let widths: Vec<usize> = (0..backward)
            .map(|p| {
                let i = n - b - 1 - 2 * p;
                extent(i).max(extent(i - 1).saturating_sub(1)).max(1)
            })
            .collect();
        let bwd_runs = runs(&widths);
        let mut bwd = Vec::new();
        let mut bwd_u = Vec::with_capacity(backward);
        for run in &bwd_runs {
            let w = run.width;
            for p in run.first..run.end {
                let i = n - b - 1 - 2 * p;
                let u = upper[(i - 1) * b];
                for k in 0..w {
                    let e0 = upper[i * b + k];
                    let own = if k + 1 < b { upper[(i - 1) * b + k + 1] } else { 0.0 };
                    bwd.push([e0, own - u * e0]);
                }
                bwd_u.push(u);
            }
        }
        Self { fwd_runs, fwd, fwd_l, bwd_runs, bwd, bwd_u }
    }
}

/// Runs of at least [`CHUNK`] pairs (the last may be shorter), each at the widest of its
/// pairs' widths; neighbouring chunks of one width are one run.
fn runs(widths: &[usize]) -> Vec<Run> {
    let mut out: Vec<Run> = Vec::new();
    let mut offset = 0;
    for first in (0..widths.len()).step_by(CHUNK) {
        let end = (first + CHUNK).min(widths.len());
        let width = widths[first..end].iter().copied().max().unwrap_or(1);
        match out.last_mut() {
            Some(last) if last.width == width => last.end = end,
            _ => out.push(Run { first, end, width, offset }),
        }
        offset += (end - first) * width;
    }
    out
}
