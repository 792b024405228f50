//! Local correction of the field nonlinearities (the rail bed's layers) inside the
//! pseudo-force iteration of an implicit step.
//!
//! The plain iteration solves `S a = r − c′ g(u(a))` with g evaluated at the last iterate:
//! each connection's force is taken as it was, and the structure answers. Where a layer's
//! true tangent differs much from the reference in S — a lifted pad held only by its
//! fastening's regularised friction, whose tangent `F/v₀` is several times the compressed
//! pad's — that answer overshoots and the iteration oscillates or diverges, and the stepper
//! has to refactorise S with the current tangent.
//!
//! Here every field point `i` (a connection with force `hᵢ(δᵢ, δ̇ᵢ) bᵢ`, hᵢ its departure
//! from the reference) instead takes the force that is consistent with *its own* effect on
//! its closure. A change Δp of its force moves its closure by `−c_d wᵢ Δp` and its rate by
//! `−c_r wᵢ Δp`, with `wᵢ = bᵢᵀ S⁻¹ bᵢ` its compliance in S, `c_d = (1 + α) β Δt²` and
//! `c_r = (1 + α) γ Δt`. Given the iterate `(δ⁰, δ̇⁰)` obtained with the force `p_used`, the
//! corrected force solves the scalar equation
//!
//! ```text
//! p = hᵢ(δ⁰ + c_d wᵢ (p_used − p),  δ̇⁰ + c_r wᵢ (p_used − p)),
//! ```
//!
//! a nonlinear Jacobi step on the connections' compliance with the neighbours' coupling left
//! to the outer iteration. Its fixed point is the plain iteration's (at convergence
//! `p = p_used = hᵢ(δ⁰, δ̇⁰)`), so the converged step is the same; only the path is shorter.
//! With the inertia of a step of 1e-4 … 2e-4 s the structure's response to a point force is
//! confined to a fraction of a metre, so the neighbours' coupling through `W`'s off-diagonal
//! terms is weak and the Jacobi step contracts fast. The compliances cost one solve per
//! point, once, with the factorised S.

use btcs_model::linalg::LinearSolver;

use crate::system::{FieldPoints, MAX_FIELD_TERMS};

/// Most Newton iterations of one point's scalar equation.
const MAX_SCALAR_NEWTON: usize = 30;

/// The field points of a stepper: their vectors, compliances and last forces.
pub(crate) struct LocalCorrection {
    terms: Vec<[(usize, f64); MAX_FIELD_TERMS]>,
    len: Vec<usize>,
    /// `wᵢ = bᵢᵀ S⁻¹ bᵢ`.
    compliance: Vec<f64>,
    /// Force of each point in the last right-hand side.
    pub(crate) used: Vec<f64>,
    /// Their forces before that (for relaxed updates).
    previous: Vec<f64>,
    /// Every field point has its vector: the points' forces are then all of the field
    /// forces, and [`Self::evaluate`] can stand in for `add_field_forces`.
    pub(crate) complete: bool,
    /// Solves spent on the compliances (one per point with a vector).
    pub(crate) solves: usize,
}

impl LocalCorrection {
    /// Reads the field points of `system` (of `n` DOFs) and their compliances in the
    /// factorised `solver` (one solve each). `None` when the system has none.
    pub(crate) fn new(system: &dyn FieldPoints, n: usize, solver: &mut dyn LinearSolver) -> Option<Self> {
        let count = system.field_point_count();
        if count == 0 {
            return None;
        }
        let mut terms = vec![[(0usize, 0.0f64); MAX_FIELD_TERMS]; count];
        let mut len = vec![0usize; count];
        let mut compliance = vec![0.0; count];
        let mut x = vec![0.0; n];
        for i in 0..count {
            len[i] = system.field_point_terms(i, &mut terms[i]);
            if len[i] == 0 {
                continue;
            }
            x.iter_mut().for_each(|v| *v = 0.0);
            for &(d, w) in &terms[i][..len[i]] {
                x[d] += w;
            }
            solver.solve_in_place(&mut x);
            compliance[i] = terms[i][..len[i]].iter().map(|&(d, w)| w * x[d]).sum();
        }
        let complete = len.iter().all(|&l| l > 0);
        let solves = len.iter().filter(|&&l| l > 0).count();
        Some(Self {
            terms,
            len,
            compliance,
            used: vec![0.0; count],
            previous: vec![0.0; count],
            complete,
            solves,
        })
    }

    fn closure(&self, i: usize, u: &[f64], v: &[f64]) -> (f64, f64) {
        self.terms[i][..self.len[i]].iter().fold((0.0, 0.0), |(d, r), &(k, w)| (d + w * u[k], r + w * v[k]))
    }

    /// Records the forces at the iterate `(u, v)` as the ones used (the first iteration of a
    /// step, which has no solve behind it yet); given `g` (a complete set only), also writes
    /// their sum, the field forces, into it (overwritten).
    pub(crate) fn start(
        &mut self,
        system: &dyn FieldPoints,
        u: &[f64],
        v: &[f64],
        mut g: Option<&mut [f64]>,
    ) {
        debug_assert!(g.is_none() || self.complete);
        if let Some(g) = g.as_deref_mut() {
            g.iter_mut().for_each(|x| *x = 0.0);
        }
        for i in 0..self.used.len() {
            let (d, r) = self.closure(i, u, v);
            let p = if self.len[i] > 0 { system.field_point_law(i, d, r).0 } else { 0.0 };
            self.used[i] = p;
            if let Some(g) = g.as_deref_mut().filter(|_| p != 0.0) {
                for &(k, w) in &self.terms[i][..self.len[i]] {
                    g[k] += p * w;
                }
            }
        }
        self.previous.copy_from_slice(&self.used);
    }

    /// The iterate was relaxed: `a ← a_old + ρ (a_new − a_old)`; the forces it stands for
    /// are blended alike (the step is linear in them).
    pub(crate) fn relax(&mut self, rho: f64) {
        for (u, p) in self.used.iter_mut().zip(&self.previous) {
            *u = p + rho * (*u - p);
        }
    }

    /// For a complete set, both in one pass over the points: the field forces at the iterate
    /// into `exact` (what `add_field_forces` gives) and the locally corrected ones into
    /// `corrected`, which become the used ones. Both are overwritten. Allocation-free.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn evaluate(
        &mut self,
        system: &dyn FieldPoints,
        u: &[f64],
        v: &[f64],
        c_d: f64,
        c_r: f64,
        exact: &mut [f64],
        corrected: &mut [f64],
    ) {
        debug_assert!(self.complete);
        exact.iter_mut().for_each(|x| *x = 0.0);
        corrected.iter_mut().for_each(|x| *x = 0.0);
        self.each_corrected(system, u, v, c_d, c_r, |terms, plain, p| {
            if plain != 0.0 || p != 0.0 {
                for &(k, w) in terms {
                    exact[k] += plain * w;
                    corrected[k] += p * w;
                }
            }
        });
    }

    /// Replaces in `g` (the field forces at the iterate `(u, v)`, which was solved with the
    /// forces `used`) each point's plain force by its locally corrected one, and makes those
    /// the used ones; points without a vector keep their plain force. Allocation-free.
    pub(crate) fn correct(
        &mut self,
        system: &dyn FieldPoints,
        u: &[f64],
        v: &[f64],
        c_d: f64,
        c_r: f64,
        g: &mut [f64],
    ) {
        self.each_corrected(system, u, v, c_d, c_r, |terms, plain, p| {
            if p != plain {
                for &(k, w) in terms {
                    g[k] += (p - plain) * w;
                }
            }
        });
    }

    /// The one pass both use: for every point with a vector, its plain force at the iterate
    /// and its corrected force, handed to `emit` with the point's vector; the corrected force
    /// becomes the used one.
    fn each_corrected(
        &mut self,
        system: &dyn FieldPoints,
        u: &[f64],
        v: &[f64],
        c_d: f64,
        c_r: f64,
        mut emit: impl FnMut(&[(usize, f64)], f64, f64),
    ) {
        self.previous.copy_from_slice(&self.used);
        for i in 0..self.used.len() {
            if self.len[i] == 0 {
                continue;
            }
            let (d0, r0) = self.closure(i, u, v);
            let (solved, plain) = self.solve_point(system, i, d0, r0, c_d, c_r);
            let p = solved.unwrap_or(plain);
            emit(&self.terms[i][..self.len[i]], plain, p);
            self.used[i] = p;
        }
    }

    /// Newton's method on `F(p) = p − h(δ(p), δ̇(p))`, increasing in p wherever the layer's
    /// full tangent is non-negative, with halving of steps that do not reduce |F|. Returns the
    /// root (`None` if it does not settle: the plain force is used then) and the plain force
    /// `h(δ⁰, δ̇⁰)`, read off the first evaluation at `p_used`.
    fn solve_point(
        &self,
        system: &dyn FieldPoints,
        i: usize,
        d0: f64,
        r0: f64,
        c_d: f64,
        c_r: f64,
    ) -> (Option<f64>, f64) {
        let (w, p_used) = (self.compliance[i], self.used[i]);
        let eval = |p: f64| {
            let shift = w * (p_used - p);
            let (h, hd, hr) = system.field_point_law(i, d0 + c_d * shift, r0 + c_r * shift);
            (p - h, 1.0 + w * (c_d * hd + c_r * hr))
        };
        let mut p = p_used;
        let (mut f, mut df) = eval(p);
        let plain = p_used - f;
        // Settled to round-off of the forces involved (N; the floor keeps idle points cheap).
        let tolerance = |p: f64| 1e-10 * p.abs().max(p_used.abs()) + 1e-9;
        for _ in 0..MAX_SCALAR_NEWTON {
            if f.abs() <= tolerance(p) {
                return (Some(p), plain);
            }
            if !(df > 0.0 && df.is_finite()) {
                return (None, plain);
            }
            let mut step = -f / df;
            let mut accepted = false;
            for _ in 0..30 {
                let (f_new, df_new) = eval(p + step);
                if f_new.abs() < f.abs() {
                    p += step;
                    (f, df) = (f_new, df_new);
                    accepted = true;
                    break;
                }
                step *= 0.5;
            }
            if !accepted {
                return ((f.abs() <= 1e3 * tolerance(p)).then_some(p), plain);
            }
        }
        ((f.abs() <= 1e3 * tolerance(p)).then_some(p), plain)
    }
}
