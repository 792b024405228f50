//! A store of compliance columns `S⁻¹ eₖ` of the factorised effective matrix, truncated to
//! where they are not negligible.
//!
//! With the inertia of a step of 1e-4 s the effective matrix is dominated by M, and the
//! response of the structure to a unit force at DOF k decays exponentially away from k (on a
//! rail by e per ≈ 0.2 m): a column is kept only between the first and the last entry above
//! [`TRUNCATION`] times its largest, so that its products with a right-hand side and its
//! entries at the other points cost the support, not n. The columns of a vehicle's DOFs stay
//! inside that vehicle (S does not couple vehicles to the track; the contacts are not in S).
//! Each column costs one solve, once per run (the store is cleared only if it would outgrow
//! [`BUDGET_VALUES`]); entries beyond the support are taken as zero, an approximation the
//! active-set solver's final check against the true state would catch.

use btcs_model::linalg::dense::dot;
use btcs_model::linalg::{LinearSolver, SparseMatrix, entries};

/// Relative size below which a column's far entries are dropped: five orders below the
/// nonlinear tolerance's default (1e-6), so the check at the true state never sees it, and
/// 28 % shorter columns than at 1e-14 (docs/time-integration.md).
pub(crate) const TRUNCATION: f64 = 1e-11;

/// Most values kept at once, to begin with (256 MiB); doubled when one step alone needs more.
const BUDGET_VALUES: usize = 1 << 25;

const NONE: usize = usize::MAX;

/// One stored column: its support `[lo, hi)` and where its values start.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Span {
    pub lo: usize,
    pub hi: usize,
    /// One past the last entry above `interaction` times the diagonal: beyond it the column
    /// couples nothing that matters.
    pub near_hi: usize,
    start: usize,
}

/// The store (see the module docs).
pub(crate) struct Columns {
    span_of: Vec<usize>,
    spans: Vec<Span>,
    values: Vec<f64>,
    scratch: Vec<f64>,
    /// `1/Sₖₖ`: the scale of DOF k's own compliance (S⁻¹ₖₖ ≈ 1/Sₖₖ where inertia dominates), so
    /// that a coupling is judged against both DOFs' scales, whatever their units.
    scale: Vec<f64>,
    /// Columns computed so far (each one solve).
    pub solves: usize,
    /// Most values kept before the store is cleared.
    budget: usize,
}

impl Columns {
    /// An empty store for a system of `n` DOFs, with room reserved for `expected` values.
    pub(crate) fn new(n: usize, expected: usize, effective: &SparseMatrix) -> Self {
        let mut scale = vec![0.0; n];
        for (i, j, v) in entries(effective) {
            if i == j && v > 0.0 {
                scale[i] = 1.0 / v;
            }
        }
        Self {
            scale,
            span_of: vec![NONE; n],
            spans: Vec::with_capacity(n.min(1 << 16)),
            values: Vec::with_capacity(expected.min(BUDGET_VALUES)),
            scratch: vec![0.0; n],
            solves: 0,
            budget: BUDGET_VALUES,
        }
    }

    /// The column of `dof`, computing it with `s` if it is not stored; its `reach` counts the
    /// entries above `interaction` times the diagonal. Returns its index and whether the store
    /// had to be cleared for it (every index obtained before is then void).
    pub(crate) fn get(&mut self, dof: usize, s: &mut dyn LinearSolver, interaction: f64) -> (usize, bool) {
        let k = self.span_of[dof];
        if k != NONE {
            return (k, false);
        }
        let n = self.scratch.len();
        let x = &mut self.scratch;
        x.iter_mut().for_each(|v| *v = 0.0);
        x[dof] = 1.0;
        s.solve_in_place(x);
        self.solves += 1;
        let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let floor = TRUNCATION * peak;
        let lo = x.iter().position(|v| v.abs() > floor).unwrap_or(dof).min(dof);
        let hi = (x.iter().rposition(|v| v.abs() > floor).unwrap_or(dof).max(dof)) + 1;
        // Near: |S⁻¹ₑₖ| above `interaction` times the geometric mean of the two DOFs'
        // compliances, a test of the coupling independent of units (a rotation's, a heavy
        // deck's and a rail's compliances differ by orders).
        let own = x[dof].abs();
        let near_hi = (dof..n)
            .rev()
            .find(|&e| x[e] * x[e] > interaction * interaction * own * self.scale[e])
            .unwrap_or(dof)
            + 1;
        let mut cleared = false;
        if self.values.len() + (hi - lo) > self.budget {
            self.clear();
            cleared = true;
        }
        let start = self.values.len();
        self.values.extend_from_slice(&self.scratch[lo..hi]);
        self.span_of[dof] = self.spans.len();
        self.spans.push(Span { lo, hi, near_hi, start });
        (self.spans.len() - 1, cleared)
    }

    fn clear(&mut self) {
        for s in &mut self.span_of {
            *s = NONE;
        }
        self.spans.clear();
        self.values.clear();
    }

    /// Doubles the budget: for a step whose own columns do not fit in it.
    pub(crate) fn grow(&mut self) {
        self.budget *= 2;
    }

    /// The support of column `k`.
    #[inline]
    pub(crate) fn span(&self, k: usize) -> Span {
        self.spans[k]
    }

    /// Column `k` as its first row and its values over the support.
    #[inline]
    pub(crate) fn values(&self, k: usize) -> (usize, &[f64]) {
        let s = self.spans[k];
        (s.lo, &self.values[s.start..s.start + (s.hi - s.lo)])
    }

    /// `colₖᵀ x` over the column's support.
    #[inline]
    pub(crate) fn dot(&self, k: usize, x: &[f64]) -> f64 {
        let s = self.spans[k];
        let col = &self.values[s.start..s.start + (s.hi - s.lo)];
        dot(col, &x[s.lo..s.hi])
    }
}
