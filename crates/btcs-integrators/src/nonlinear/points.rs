//! Exact solution of the point nonlinearities (wheel–rail contacts) inside an implicit step.
//!
//! In a Newmark/HHT step the unknown is the new acceleration `a`, with `u = ũ + βΔt² a`. The
//! step equation with point forces `gᵢ = fᵢ(δᵢ) bᵢ` reads
//!
//! ```text
//! S a = r − c′ Σⱼ fⱼ(δⱼ) bⱼ,      δᵢ = bᵢᵀũ + sᵢ + βΔt² bᵢᵀa,      c′ = 1 + α,
//! ```
//!
//! with `S` the factorised effective matrix. Writing `a = a_free − c′ Σⱼ Pⱼ S⁻¹bⱼ` with
//! `a_free = S⁻¹ r` turns it into a system of the size of the number of points only:
//!
//! ```text
//! δ = δ_free − c W f(δ),      W = Bᵀ S⁻¹ B,      c = (1 + α) β Δt²,
//! ```
//!
//! `W` being the points' compliance (symmetric positive definite) and every `fᵢ` monotone, so
//! Newton's method with a backtracking line search on |R| converges from any start — even
//! through a unilateral law's switch between contact and lift-off, where a fixed-point
//! (pseudo-force) iteration on `S` alone oscillates. `W` is assembled from the columns
//! `S⁻¹eₖ` of the DOFs the points touch, kept in a fixed pool reused while a wheel stays on a
//! rail element (and by the following wheels). In practice the stepper solves
//! `S y = r − c′ B P_used` with the current forces as pseudo-forces, finds the new forces from
//! the small problem, and corrects `a = y − c′ S⁻¹B ΔP` from the pooled columns when few forces
//! changed (else by one more solve): one or two solves per iteration plus one per DOF newly
//! reached — no factorisation and, after construction, no allocation.

use btcs_model::linalg::LinearSolver;

use crate::system::{MAX_POINT_TERMS, PointForces};
use btcs_model::linalg::dense::{lu_apply, lu_factor};

/// Most points whose force change is applied from the pooled columns (five axpys each)
/// rather than by one more solve with S.
const MAX_COLUMN_CORRECTIONS: usize = 4;

/// Most Newton iterations of the point problem in one step.
const MAX_NEWTON: usize = 60;

/// State and workspace of the point problem of a stepper.
pub(crate) struct PointSolver {
    count: usize,
    n: usize,
    terms: Vec<[(usize, f64); MAX_POINT_TERMS]>,
    len: Vec<usize>,
    /// `sᵢ + bᵢᵀũ`: the closure under the predictor.
    delta_predicted: Vec<f64>,
    /// The closure the points would have without their own forces.
    delta_free: Vec<f64>,
    /// The forces the last `y` was solved with.
    used: Vec<f64>,
    /// Current closure and force of each point.
    delta: Vec<f64>,
    force: Vec<f64>,
    slope: Vec<f64>,
    residual: Vec<f64>,
    trial: Vec<f64>,
    trial_force: Vec<f64>,
    /// `W`, row-major, and the Newton matrix.
    compliance: Vec<f64>,
    jacobian: Vec<f64>,
    step: Vec<f64>,
    pivots: Vec<usize>,
    /// Column pool: `columns[s·n ..]` is `S⁻¹ e_{dof_of[s]}`.
    columns: Vec<f64>,
    dof_of: Vec<usize>,
    last_use: Vec<u64>,
    slot_of: Vec<usize>,
    clock: u64,
    /// Columns computed so far (each one solve).
    pub(crate) column_solves: usize,
}

const NONE: usize = usize::MAX;

impl PointSolver {
    /// Workspace for the `count` points of a system of `n` DOFs. The pool holds enough
    /// columns for every point's DOFs at once plus room for reuse by following wheels, within
    /// about 256 MiB.
    pub(crate) fn new(count: usize, n: usize) -> Self {
        let needed = count * MAX_POINT_TERMS;
        let budget = (256usize << 20) / (8 * n.max(1));
        let slots = (needed * 8 + 16).min(budget.max(needed + 1)).min(n.max(1) + needed);
        Self {
            count,
            n,
            terms: vec![[(0, 0.0); MAX_POINT_TERMS]; count],
            len: vec![0; count],
            delta_predicted: vec![0.0; count],
            delta_free: vec![0.0; count],
            used: vec![0.0; count],
            delta: vec![0.0; count],
            force: vec![0.0; count],
            slope: vec![0.0; count],
            residual: vec![0.0; count],
            trial: vec![0.0; count],
            trial_force: vec![0.0; count],
            compliance: vec![0.0; count * count],
            jacobian: vec![0.0; count * count],
            step: vec![0.0; count],
            pivots: vec![0; count],
            columns: vec![0.0; slots * n],
            dof_of: vec![NONE; slots],
            last_use: vec![0; slots],
            slot_of: vec![NONE; n],
            clock: 0,
            column_solves: 0,
        }
    }

    /// Starts a step: reads every point's vector at time `t` and its closure under the
    /// predictor `ũ`, makes sure the pool holds the columns of every DOF the points touch
    /// (solving with `solver`, the base matrix S, for the missing ones) and assembles W.
    pub(crate) fn begin_step(
        &mut self,
        system: &dyn PointForces,
        solver: &mut dyn LinearSolver,
        t: f64,
        u_pred: &[f64],
    ) {
        let m = self.count;
        for i in 0..m {
            let (len, s) = system.point_terms(i, t, &mut self.terms[i]);
            self.len[i] = len;
            self.delta_predicted[i] = s + self.dot(i, u_pred);
        }
        for j in 0..m {
            for l in 0..self.len[j] {
                let (dof, _) = self.terms[j][l];
                self.column(dof, solver);
            }
        }
        // W_ij = Σ_k Σ_l w_ik w_jl (S⁻¹)_{d_ik, d_jl}.
        for i in 0..m {
            for j in 0..m {
                let mut w = 0.0;
                for &(dj, wj) in &self.terms[j][..self.len[j]] {
                    let col = &self.columns[self.slot_of[dj] * self.n..];
                    w += wj * self.terms[i][..self.len[i]].iter().map(|&(di, wi)| wi * col[di]).sum::<f64>();
                }
                self.compliance[i * m + j] = w;
            }
        }
    }

    fn dot(&self, i: usize, x: &[f64]) -> f64 {
        self.terms[i][..self.len[i]].iter().map(|&(d, w)| w * x[d]).sum()
    }

    /// Subtracts `c′ Σ Pⱼ bⱼ` with the current forces from `rhs`.
    pub(crate) fn add_pseudo_forces(&self, rhs: &mut [f64], c_prime: f64) {
        for j in 0..self.count {
            let p = self.force[j];
            if p != 0.0 {
                for &(d, w) in &self.terms[j][..self.len[j]] {
                    rhs[d] -= c_prime * p * w;
                }
            }
        }
    }

    /// Corrects `a = y − c′ Σⱼ ΔPⱼ S⁻¹bⱼ` from the pooled columns for the points whose force
    /// changed by more than `threshold` in the last [`solve`](Self::solve) (smaller changes are
    /// left to the next iteration's pseudo-force). Returns `false`, doing nothing, when more
    /// than a few changed: one more solve is then cheaper than the column updates.
    pub(crate) fn correct(&self, a: &mut [f64], c_prime: f64, threshold: f64) -> bool {
        let changed = (0..self.count).filter(|&j| (self.force[j] - self.used[j]).abs() > threshold);
        if changed.clone().count() > MAX_COLUMN_CORRECTIONS {
            return false;
        }
        for j in changed {
            let dp = c_prime * (self.force[j] - self.used[j]);
            for &(d, w) in &self.terms[j][..self.len[j]] {
                let col = &self.columns[self.slot_of[d] * self.n..(self.slot_of[d] + 1) * self.n];
                for (ai, ci) in a.iter_mut().zip(col) {
                    *ai -= dp * w * ci;
                }
            }
        }
        true
    }

    /// The slot holding `S⁻¹ e_dof`, computing it (one solve) if it is not in the pool.
    fn column(&mut self, dof: usize, solver: &mut dyn LinearSolver) -> usize {
        self.clock += 1;
        let s = self.slot_of[dof];
        if s != NONE {
            self.last_use[s] = self.clock;
            return s;
        }
        // Least recently used slot; the ones of this step are never evicted because the
        // pool holds every point's DOFs at once.
        let s = (0..self.dof_of.len()).min_by_key(|&s| self.last_use[s]).expect("a non-empty pool");
        if self.dof_of[s] != NONE {
            self.slot_of[self.dof_of[s]] = NONE;
        }
        let col = &mut self.columns[s * self.n..(s + 1) * self.n];
        col.iter_mut().for_each(|x| *x = 0.0);
        col[dof] = 1.0;
        solver.solve_in_place(col);
        self.column_solves += 1;
        self.dof_of[s] = dof;
        self.slot_of[dof] = s;
        self.last_use[s] = self.clock;
        s
    }

    /// Solves the point problem given `y`, the acceleration solved with the current forces as
    /// pseudo-forces (`S y = r − c′ Σ Pⱼ bⱼ`): the new forces are in `self.force`, the ones
    /// `y` used in `self.used`. `bu` = βΔt², `c_prime` = 1 + α. Returns `Err(point)` when
    /// Newton's method fails.
    pub(crate) fn solve(
        &mut self,
        system: &dyn PointForces,
        y: &[f64],
        bu: f64,
        c_prime: f64,
    ) -> Result<(), usize> {
        let m = self.count;
        let c = c_prime * bu;
        self.used.copy_from_slice(&self.force);
        // δ_free: the closures with no point force, δ(y) + c W P_used.
        for i in 0..m {
            let wp: f64 = (0..m).map(|j| self.compliance[i * m + j] * self.used[j]).sum();
            self.delta_free[i] = self.delta_predicted[i] + bu * self.dot(i, y) + c * wp;
        }
        // Start from the forces y used: δ = δ(y).
        for i in 0..m {
            self.delta[i] = self.delta_predicted[i] + bu * self.dot(i, y);
        }
        let mut norm = self.residual_at(system, c, false);
        let scale = self.delta_free.iter().fold(1e-9f64, |s, d| s.max(d.abs()));
        let mut converged = false;
        for _ in 0..MAX_NEWTON {
            if norm <= 1e-12 * scale {
                converged = true;
                break;
            }
            // J = I + c W diag(f′); J Δ = −R.
            for i in 0..m {
                for j in 0..m {
                    self.jacobian[i * m + j] =
                        c * self.compliance[i * m + j] * self.slope[j] + if i == j { 1.0 } else { 0.0 };
                }
                self.step[i] = -self.residual[i];
            }
            if !lu_factor(&mut self.jacobian, &mut self.pivots, m) {
                break;
            }
            lu_apply(&self.jacobian, &self.pivots, &mut self.step, m);
            // Backtracking on |R|: halve until the residual decreases.
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..40 {
                for i in 0..m {
                    self.trial[i] = self.delta[i] + lambda * self.step[i];
                }
                let trial_norm = self.residual_at(system, c, true);
                if trial_norm < norm || trial_norm <= 1e-12 * scale {
                    std::mem::swap(&mut self.delta, &mut self.trial);
                    norm = self.residual_at(system, c, false);
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        if !converged && norm > 1e-9 * scale {
            let worst = (0..m).max_by(|&a, &b| self.residual[a].abs().total_cmp(&self.residual[b].abs()));
            return Err(worst.unwrap_or(0));
        }
        Ok(())
    }

    /// The largest difference between the forces of the last solution and the laws at `u`,
    /// and the point where it is: zero when the compliance used was exact.
    pub(crate) fn inconsistency(&self, system: &dyn PointForces, t: f64, u: &[f64]) -> (f64, usize) {
        let mut terms = [(0usize, 0.0f64); MAX_POINT_TERMS];
        let (mut worst, mut at) = (0.0f64, 0usize);
        for i in 0..self.count {
            let (len, s) = system.point_terms(i, t, &mut terms);
            let delta = s + terms[..len].iter().map(|&(d, w)| w * u[d]).sum::<f64>();
            let d = (system.point_law(i, delta).0 - self.force[i]).abs();
            if d > worst {
                (worst, at) = (d, i);
            }
        }
        (worst, at)
    }

    /// `R = δ − δ_free + c W f(δ)` at `self.delta` (or `self.trial`), updating the forces and
    /// slopes there; returns max |Rᵢ|.
    fn residual_at(&mut self, system: &dyn PointForces, c: f64, trial: bool) -> f64 {
        let m = self.count;
        let x = if trial { &self.trial } else { &self.delta };
        for (i, &xi) in x.iter().enumerate() {
            let (f, df) = system.point_law(i, xi);
            self.trial_force[i] = f;
            if !trial {
                self.slope[i] = df;
            }
        }
        let mut norm = 0.0f64;
        for (i, &xi) in x.iter().enumerate() {
            let wp: f64 = (0..m).map(|j| self.compliance[i * m + j] * self.trial_force[j]).sum();
            let r = xi - self.delta_free[i] + c * wp;
            if !trial {
                self.residual[i] = r;
            }
            norm = norm.max(r.abs());
        }
        if !trial {
            self.force.copy_from_slice(&self.trial_force);
        }
        norm
    }
}
