//! Pseudo-force iteration on the factorised effective matrix (modified Newton).
//!
//! `a⁰ = aₙ`, then `S aᵏ⁺¹ = r − c′ g(aᵏ)` until the nonlinear forces change by less than
//! `tolerance × max(‖g‖∞, ‖f‖∞)`. The wheel–rail contacts (point nonlinearities) are solved
//! exactly on their compliance inside each iteration (`points.rs`); the bed connections are
//! corrected locally on their own compliance (`local.rs`); a slowly contracting iteration
//! refreshes the iteration matrix with the current tangent; a cycling one is under-relaxed.
//! This is the general path: it needs of the system only `add_field_forces` and
//! `field_tangent`. Equations and tuning: `docs/time-integration.md`.

use btcs_model::linalg::{LinearSolver, SparseMatrix, entries, factorise, sparse_from_triplets};

use super::local::LocalCorrection;
use super::points::PointSolver;
use super::{NonlinearSolver, StepEquation, views};
use crate::error::IntegrationError;
use crate::stepper::{StepOptions, StepStats};
use crate::system::{NonlinearForces, SecondOrderSystem, add_point_forces};

/// A refreshed iteration matrix `S + ΔS` (factorised) and the triplets of `ΔS`.
type Refreshed = (Box<dyn LinearSolver>, Vec<(usize, usize, f64)>);

/// The pseudo-force solver and its workspace.
pub(crate) struct PseudoForce {
    options: StepOptions,
    /// The effective matrix S, kept for refreshes.
    effective: SparseMatrix,
    refreshed: Option<Refreshed>,
    points: Option<PointSolver>,
    local: Option<LocalCorrection>,
    g_iter: Vec<f64>,
    g_last: Vec<f64>,
    g_corrected: Vec<f64>,
    a_iter: Vec<f64>,
    u_iter: Vec<f64>,
    v_iter: Vec<f64>,
    work: Vec<f64>,
}

impl PseudoForce {
    /// Solves spent when it was made (the local correction's compliances).
    pub(crate) fn setup_solves(&self) -> usize {
        self.local.as_ref().map_or(0, |l| l.solves)
    }

    /// Workspace for `system`; the local correction's compliances are computed with `s`.
    pub(crate) fn new(
        system: &dyn SecondOrderSystem,
        s: &mut dyn LinearSolver,
        effective: SparseMatrix,
        options: &StepOptions,
    ) -> Self {
        let n = system.dim();
        let (points, fields) = views(system);
        let local = if options.local_correction { LocalCorrection::new(fields, n, s) } else { None };
        Self {
            options: *options,
            effective,
            refreshed: None,
            points: (points.point_count() > 0).then(|| PointSolver::new(points.point_count(), n)),
            local,
            g_iter: vec![0.0; n],
            g_last: vec![0.0; n],
            g_corrected: vec![0.0; n],
            a_iter: vec![0.0; n],
            u_iter: vec![0.0; n],
            v_iter: vec![0.0; n],
            work: vec![0.0; n],
        }
    }

    /// Refactorises `S + c′(c_u ∂g/∂u + c_v ∂g/∂u̇)` at the current iterate.
    fn refresh(
        &mut self,
        forces: &dyn NonlinearForces,
        eq: &StepEquation,
        stats: &mut StepStats,
    ) -> Result<(), IntegrationError> {
        let mut tangent = Vec::new();
        forces.field_tangent(eq.t, &self.u_iter, &self.v_iter, &mut tangent);
        let corrections: Vec<(usize, usize, f64)> =
            tangent.iter().map(|&(i, j, dk, dc)| (i, j, eq.weight * (eq.c_u * dk + eq.c_v * dc))).collect();
        if corrections.is_empty() {
            self.refreshed = None;
            return Ok(());
        }
        let mut all: Vec<(usize, usize, f64)> = entries(&self.effective).collect();
        all.extend(corrections.iter().copied());
        let matrix = sparse_from_triplets(self.a_iter.len(), &all)?;
        let solver = factorise(&matrix, self.options.solver)?;
        self.refreshed = Some((solver, corrections));
        stats.refactorisations += 1;
        Ok(())
    }
}

impl NonlinearSolver for PseudoForce {
    fn solve(
        &mut self,
        system: &dyn SecondOrderSystem,
        base: &mut dyn LinearSolver,
        eq: &StepEquation,
        a: &mut [f64],
        g: &mut [f64],
        stats: &mut StepStats,
    ) -> Result<(), IntegrationError> {
        let (c_u, c_v, w) = (eq.c_u, eq.c_v, eq.weight);
        let Some(forces) = system.nonlinear() else {
            return Err(IntegrationError::Misuse("a nonlinear solver for a system without nonlinear forces"));
        };
        let (point_view, fields) = views(system);
        // A point force's reach into its own closure and rate per unit compliance.
        let (c_d, c_r) = (w * c_u, w * c_v);
        let n = a.len();
        self.a_iter.copy_from_slice(eq.a_start);
        let mut last_change = f64::INFINITY;
        let mut last_refresh: Option<usize> = None;
        // Relaxation of the update: 1 until the change stops shrinking (a cycle between the
        // branches of a nonsmooth law), then halved each time it fails to shrink again and
        // doubled back while it shrinks fast.
        let mut relaxation = 1.0f64;
        let opts = self.options;
        for k in 0..=opts.max_iterations {
            for i in 0..n {
                self.u_iter[i] = eq.u_pred[i] + c_u * self.a_iter[i];
                self.v_iter[i] = eq.v_pred[i] + c_v * self.a_iter[i];
            }
            if k == 0 && self.local.is_some() {
                // A refreshed matrix was the last resort of an earlier step; the local
                // correction, which works on S, is this step's way through the bed again.
                self.refreshed = None;
            }
            // The field forces at the iterate. With the local correction on S and every bed
            // connection a field point, they come out of the correction's own pass over the
            // points (with the corrected forces beside them), else from the system.
            let local_pass = self.refreshed.is_none() && self.local.as_ref().is_some_and(|l| l.complete);
            let mut corrected = false;
            match (&mut self.local, local_pass, k) {
                (Some(local), true, 0) => {
                    local.start(fields, &self.u_iter, &self.v_iter, Some(&mut self.g_iter));
                }
                (Some(local), true, _) => {
                    let (u, v) = (&self.u_iter, &self.v_iter);
                    local.evaluate(fields, u, v, c_d, c_r, &mut self.g_iter, &mut self.g_corrected);
                    corrected = true;
                }
                _ => {
                    self.g_iter.iter_mut().for_each(|x| *x = 0.0);
                    forces.add_field_forces(eq.t, &self.u_iter, &self.v_iter, &mut self.g_iter);
                    if k == 0 && self.refreshed.is_some() && self.g_iter.iter().all(|&g| g == 0.0) {
                        // Every layer is back on its reference branch: S itself is exact again.
                        self.refreshed = None;
                    }
                    if k == 0
                        && self.refreshed.is_none()
                        && let Some(local) = &mut self.local
                    {
                        local.start(fields, &self.u_iter, &self.v_iter, None);
                    }
                }
            }
            if k > 0 {
                let (mut change, mut worst, mut g_max) = (0.0f64, 0usize, 0.0f64);
                let mut point_worst = None;
                for i in 0..n {
                    let d = (self.g_iter[i] - self.g_last[i]).abs();
                    if d > change {
                        change = d;
                        worst = i;
                    }
                    g_max = g_max.max(self.g_iter[i].abs());
                }
                if let Some(points) = &self.points {
                    // With a refreshed matrix the points' compliance (from S) is approximate:
                    // their forces must also have settled.
                    let (point_change, at) = points.inconsistency(point_view, eq.t, &self.u_iter);
                    if point_change > change {
                        change = point_change;
                        point_worst = Some(at);
                    }
                }
                if change <= opts.tolerance * g_max.max(eq.f_scale) {
                    a.copy_from_slice(&self.a_iter);
                    if self.points.is_some() {
                        add_point_forces(point_view, eq.t, &self.u_iter, &mut self.g_iter);
                    }
                    g.copy_from_slice(&self.g_iter);
                    return Ok(());
                }
                if k == opts.max_iterations {
                    return Err(IntegrationError::NotConverged {
                        time: eq.t,
                        step: eq.step,
                        iterations: k,
                        change,
                        location: match point_worst {
                            Some(p) => point_view.describe_point(p, eq.t),
                            None => system.describe_dof(worst),
                        },
                    });
                }
                // Slow contraction: refresh the iteration matrix with the current tangent (full
                // Newton at worst), at most every fourth iteration.
                if k >= opts.refresh_after
                    && change > opts.refresh_contraction * last_change
                    && last_refresh.is_none_or(|r| k >= r + 4)
                {
                    self.refresh(forces, eq, stats)?;
                    last_refresh = Some(k);
                }
                if k >= 3 && change > opts.relax_contraction * last_change {
                    relaxation = (0.5 * relaxation).max(1.0 / 64.0);
                } else if change < 0.5 * last_change {
                    relaxation = (2.0 * relaxation).min(1.0);
                }
                last_change = change;
            }
            // Each bed force made consistent with its own effect on its closure (the compliances
            // are those of S: not with a refreshed matrix).
            if k > 0 && self.refreshed.is_none() {
                if corrected {
                    std::mem::swap(&mut self.g_iter, &mut self.g_corrected);
                } else if let Some(local) = &mut self.local {
                    local.correct(fields, &self.u_iter, &self.v_iter, c_d, c_r, &mut self.g_iter);
                }
            }
            // r′ = r − c′ g (+ ΔS a when the matrix was refreshed)
            for ((ai, &r), &gi) in a.iter_mut().zip(eq.rhs).zip(&self.g_iter) {
                *ai = r - w * gi;
            }
            if let Some((_, corrections)) = &self.refreshed {
                for &(i, j, c) in corrections.iter() {
                    a[i] += c * self.a_iter[j];
                }
            }
            match &mut self.points {
                None => {
                    match &mut self.refreshed {
                        Some((s, _)) => s.solve_in_place(a),
                        None => base.solve_in_place(a),
                    }
                    stats.solves += 1;
                }
                Some(points) => {
                    // y = S⁻¹(r − c′ Σ P b) with the current point forces as pseudo-forces;
                    // the points' own problem on their compliance W (from the base S, whose
                    // columns stay valid) gives the new forces; a = y − c′ S⁻¹B ΔP, from
                    // the pooled columns when few forces changed, else by one more solve.
                    let before = points.column_solves;
                    if k == 0 {
                        points.begin_step(point_view, base, eq.t, eq.u_pred);
                    }
                    self.work.copy_from_slice(a);
                    points.add_pseudo_forces(a, w);
                    match &mut self.refreshed {
                        Some((s, _)) => s.solve_in_place(a),
                        None => base.solve_in_place(a),
                    }
                    stats.solves += 1;
                    if let Err(i) = points.solve(point_view, a, c_u, w) {
                        return Err(IntegrationError::NotConverged {
                            time: eq.t,
                            step: eq.step,
                            iterations: k,
                            change: f64::NAN,
                            location: point_view.describe_point(i, eq.t),
                        });
                    }
                    let threshold = 0.1 * opts.tolerance * eq.f_scale;
                    let exact = self.refreshed.is_none();
                    if !(exact && points.correct(a, w, threshold)) {
                        a.copy_from_slice(&self.work);
                        points.add_pseudo_forces(a, w);
                        match &mut self.refreshed {
                            Some((s, _)) => s.solve_in_place(a),
                            None => base.solve_in_place(a),
                        }
                        stats.solves += 1;
                    }
                    let columns = points.column_solves - before;
                    stats.solves += columns;
                    stats.column_solves += columns;
                }
            }
            std::mem::swap(&mut self.g_last, &mut self.g_iter);
            if relaxation == 1.0 {
                self.a_iter.copy_from_slice(a);
            } else {
                for (ai, &new) in self.a_iter.iter_mut().zip(a.iter()) {
                    *ai += relaxation * (new - *ai);
                }
                if let Some(local) = &mut self.local {
                    local.relax(relaxation);
                }
            }
            if !self.a_iter.iter().sum::<f64>().is_finite() {
                a.copy_from_slice(&self.a_iter);
                return Ok(()); // reported as divergence by the caller
            }
        }
        Ok(())
    }
}
