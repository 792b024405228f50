//! Point constraints held by Lagrange multipliers in the linear step: a wheel held on its rail
//! (permanent contact).
//!
//! The constraint forces `λₖ bₖ` join the step equation of `implicit.rs` like any force at
//! the new time, and each constraint is held at the level of accelerations (index 1), where
//! it is linear in the unknown: with `u = ũ + c_u a`, `u̇ = ṽ + c_v a`,
//!
//! ```text
//! S a = r − w Σₖ λₖ bₖ,                        w = 1 − α_f,
//! δ̈ₖ = bₖᵀa + 2ḃₖᵀu̇ + b̈ₖᵀu + s̈ₖ = 0   ⇔   cₖᵀa = hₖ,
//! cₖ = bₖ + 2 c_v ḃₖ + c_u b̈ₖ,   hₖ = −(2ḃₖᵀṽ + b̈ₖᵀũ + s̈ₖ).
//! ```
//!
//! With `y = S⁻¹r` the multipliers solve the small dense system `w (Cᵀ S⁻¹ B) λ = Cᵀy − h`,
//! whose entries need only the columns `S⁻¹e_d` of the DOFs under the points (computed once
//! per DOF and kept while a point stays near it); then `a = S⁻¹(r − w Bλ)`: two solves a
//! step. `cₖ ≠ bₖ` — the convective terms of a point moving along the rail make the system
//! unsymmetric, hence LU. Held at the acceleration level alone, δ would drift by the scheme's
//! truncation error; after each step the follower (the first term's DOF, the wheel) is set so
//! that `δ = δ̇ = 0` hold exactly. Displacement-level multipliers (index 3) would need no
//! projection but make λ alternate step by step under the trapezoidal rule.
//! Theory: docs/time-integration.md ("Held points").

use btcs_model::linalg::LinearSolver;

use crate::error::IntegrationError;
use crate::stepper::StepStats;
use crate::system::{ConstraintTerm, MAX_POINT_TERMS, PointConstraints, State};
use btcs_model::linalg::dense::{lu_apply, lu_factor};

/// No column in this slot / no slot for this DOF.
const NONE: u32 = u32::MAX;

/// The columns `S⁻¹e_d` of the DOFs under the points, in a fixed pool of slots (no allocation
/// in the step): a DOF's column is solved the first time a point reaches it, and its slot is
/// reused, least recently used first, once no point needs it.
struct Columns {
    n: usize,
    slot_of: Vec<u32>,
    dof_of: Vec<usize>,
    used: Vec<u64>,
    data: Vec<f64>,
}

impl Columns {
    fn new(n: usize, slots: usize) -> Self {
        Self {
            n,
            slot_of: vec![NONE; n],
            dof_of: vec![usize::MAX; slots],
            used: vec![0; slots],
            data: vec![0.0; n * slots],
        }
    }

    /// The slot of DOF `d`'s column, solving it if it is not kept; `clock` marks it in use.
    fn slot(&mut self, d: usize, clock: u64, solver: &mut dyn LinearSolver, stats: &mut StepStats) -> usize {
        let s = self.slot_of[d];
        if s != NONE {
            self.used[s as usize] = clock;
            return s as usize;
        }
        // The pool holds twice the DOFs one step can need, so the least recently used slot is
        // never one this step has marked.
        let s = (0..self.used.len()).min_by_key(|&k| self.used[k]).unwrap_or(0);
        if self.dof_of[s] != usize::MAX {
            self.slot_of[self.dof_of[s]] = NONE;
        }
        self.dof_of[s] = d;
        self.slot_of[d] = s as u32;
        self.used[s] = clock;
        let col = &mut self.data[s * self.n..(s + 1) * self.n];
        col.iter_mut().for_each(|x| *x = 0.0);
        col[d] = 1.0;
        solver.solve_in_place(col);
        stats.solves += 1;
        stats.column_solves += 1;
        s
    }

    fn entry(&self, slot: usize, d: usize) -> f64 {
        self.data[slot * self.n + d]
    }
}

/// The constraints of one system at one instant.
#[derive(Clone)]
struct Instant {
    terms: Vec<[ConstraintTerm; MAX_POINT_TERMS]>,
    lens: Vec<usize>,
    sources: Vec<[f64; 3]>,
}

impl Instant {
    fn new(count: usize) -> Self {
        Self {
            terms: vec![[(0, [0.0; 3]); MAX_POINT_TERMS]; count],
            lens: vec![0; count],
            sources: vec![[0.0; 3]; count],
        }
    }

    fn read(&mut self, constraints: &dyn PointConstraints, t: f64) {
        for k in 0..self.lens.len() {
            let (len, s) = constraints.constraint_terms(k, t, &mut self.terms[k]);
            self.lens[k] = len;
            self.sources[k] = s;
        }
    }

    fn terms(&self, k: usize) -> &[ConstraintTerm] {
        &self.terms[k][..self.lens[k]]
    }

    /// `out −= scale Σₖ λₖ bₖ`.
    fn sub_forces(&self, lambda: &[f64], scale: f64, out: &mut [f64]) {
        for (k, &l) in lambda.iter().enumerate() {
            for &(d, [w, _, _]) in self.terms(k) {
                out[d] -= scale * l * w;
            }
        }
    }
}

/// The held points of a system and the work space of their step.
pub(crate) struct Held<'s> {
    constraints: &'s dyn PointConstraints,
    now: Instant,
    next: Instant,
    lambda_now: Vec<f64>,
    lambda: Vec<f64>,
    matrix: Vec<f64>,
    pivots: Vec<usize>,
    small: Vec<f64>,
    columns: Columns,
    clock: u64,
    rhs: Vec<f64>,
}

/// What the stepper hands over for one step.
pub(crate) struct HeldStep<'a> {
    pub t: f64,
    pub step: usize,
    pub u_pred: &'a [f64],
    pub v_pred: &'a [f64],
    pub c_u: f64,
    pub c_v: f64,
    pub weight: f64,
}

impl<'s> Held<'s> {
    /// Reads the constraints at `t0`; `n` is the system's dimension.
    pub(crate) fn new(constraints: &'s dyn PointConstraints, n: usize, t0: f64) -> Self {
        let count = constraints.constraint_count();
        let mut now = Instant::new(count);
        now.read(constraints, t0);
        Self {
            constraints,
            next: now.clone(),
            now,
            lambda_now: vec![0.0; count],
            lambda: vec![0.0; count],
            matrix: vec![0.0; count * count],
            pivots: vec![0; count],
            small: vec![0.0; count],
            columns: Columns::new(n, 2 * MAX_POINT_TERMS * count.max(1)),
            clock: 0,
            rhs: vec![0.0; n],
        }
    }

    /// Sets the multipliers at the start, `λ₀` (from the initial acceleration).
    pub(crate) fn set_initial_multipliers(&mut self, lambda: &[f64]) {
        self.lambda_now.copy_from_slice(lambda);
    }

    /// `r −= α_f Σ λₖ(tₙ) bₖ(tₙ)`: the old constraint forces' share of the step equation.
    pub(crate) fn sub_old_forces(&self, alpha_f: f64, rhs: &mut [f64]) {
        if alpha_f != 0.0 {
            self.now.sub_forces(&self.lambda_now, alpha_f, rhs);
        }
    }

    /// Solves the step: on entry `a` holds `r`; on return the new acceleration.
    pub(crate) fn solve(
        &mut self,
        solver: &mut dyn LinearSolver,
        eq: &HeldStep<'_>,
        a: &mut [f64],
        stats: &mut StepStats,
    ) -> Result<(), IntegrationError> {
        self.next.read(self.constraints, eq.t);
        self.rhs.copy_from_slice(a);
        solver.solve_in_place(a);
        stats.solves += 1;
        self.clock += 1;
        let m = self.lambda.len();
        // The columns of every term's DOF, marked in use before any is evicted.
        for k in 0..m {
            for &(d, _) in self.next.terms(k) {
                self.columns.slot(d, self.clock, solver, stats);
            }
        }
        for j in 0..m {
            let (mut cy, mut h) = (0.0, self.next.sources[j][2]);
            for &(d, [b, b1, b2]) in self.next.terms(j) {
                let c = b + 2.0 * eq.c_v * b1 + eq.c_u * b2;
                cy += c * a[d];
                h += 2.0 * b1 * eq.v_pred[d] + b2 * eq.u_pred[d];
            }
            self.small[j] = cy + h;
            for k in 0..m {
                let mut x = 0.0;
                for &(e, [be, _, _]) in self.next.terms(k) {
                    let slot = self.columns.slot(e, self.clock, solver, stats);
                    for &(d, [b, b1, b2]) in self.next.terms(j) {
                        x += (b + 2.0 * eq.c_v * b1 + eq.c_u * b2) * be * self.columns.entry(slot, d);
                    }
                }
                self.matrix[j * m + k] = eq.weight * x;
            }
        }
        if !lu_factor(&mut self.matrix, &mut self.pivots, m) {
            return Err(self.singular(eq.t, eq.step));
        }
        lu_apply(&self.matrix, &self.pivots, &mut self.small, m);
        self.lambda.copy_from_slice(&self.small);
        a.copy_from_slice(&self.rhs);
        self.next.sub_forces(&self.lambda, eq.weight, a);
        solver.solve_in_place(a);
        stats.solves += 1;
        Ok(())
    }

    /// Sets each follower so that its constraint holds exactly at the new state
    /// (`δ = 0`, then `δ̇ = 0`), and makes the new instant the current one.
    pub(crate) fn project_and_commit(&mut self, state: &mut State) {
        let n = &self.next;
        for k in 0..n.lens.len() {
            let terms = n.terms(k);
            let Some(&(f, [bf, _, _])) = terms.first() else { continue };
            let [s, s1, _] = n.sources[k];
            let delta: f64 = s + terms.iter().map(|&(d, [b, _, _])| b * state.u[d]).sum::<f64>();
            state.u[f] -= delta / bf;
            let rate: f64 =
                s1 + terms.iter().map(|&(d, [b, b1, _])| b * state.v[d] + b1 * state.u[d]).sum::<f64>();
            state.v[f] -= rate / bf;
        }
        std::mem::swap(&mut self.now, &mut self.next);
        self.lambda_now.copy_from_slice(&self.lambda);
    }

    /// Projects the start state (as after a step) without moving to a new instant.
    pub(crate) fn project_start(&mut self, state: &mut State) {
        self.next = self.now.clone();
        self.lambda.copy_from_slice(&self.lambda_now);
        self.project_and_commit(state);
    }

    fn singular(&self, t: f64, step: usize) -> IntegrationError {
        IntegrationError::SingularConstraints {
            time: t,
            step,
            location: (0..self.lambda.len()).map(|k| self.describe(k, t)).collect::<Vec<_>>().join("; "),
        }
    }

    /// The terms of constraint `k` at the current instant.
    pub(crate) fn terms_now(&self, k: usize) -> (&[ConstraintTerm], [f64; 3]) {
        (self.now.terms(k), self.now.sources[k])
    }

    /// The initial acceleration from equilibrium and `δ̈ₖ = bₖᵀa + 2ḃₖᵀv + b̈ₖᵀu + s̈ₖ = 0` at
    /// `t₀`, written into `state.a`; returns the multipliers λ₀. `rhs` is `f − C v − K u` and
    /// `mass` the factorised M with a unit diagonal at the `massless` DOFs (sorted). A
    /// massless follower's row is the balance of its forces alone, `λₖ b_f = rhs_f`, so its
    /// multiplier is known first and its acceleration follows from its constraint once the
    /// others are solved; the rest is one saddle-point problem on M.
    pub(crate) fn initial_acceleration(
        &self,
        mass: &mut dyn LinearSolver,
        t0: f64,
        massless: &[usize],
        state: &mut State,
        mut rhs: Vec<f64>,
    ) -> Result<Vec<f64>, IntegrationError> {
        let m = self.count();
        let mut lambda = vec![0.0; m];
        let (mut b, mut h, mut massive) = (Vec::new(), Vec::new(), Vec::new());
        let convective = |k: usize, u: &[f64], v: &[f64]| {
            let (terms, [_, _, s2]) = self.terms_now(k);
            s2 + terms.iter().map(|&(d, [_, b1, b2])| 2.0 * b1 * v[d] + b2 * u[d]).sum::<f64>()
        };
        for (k, l) in lambda.iter_mut().enumerate() {
            let (terms, _) = self.terms_now(k);
            let Some(&(f, [bf, _, _])) = terms.first() else { continue };
            if massless.binary_search(&f).is_ok() {
                *l = rhs[f] / bf;
                for &(d, [w, _, _]) in terms {
                    rhs[d] -= *l * w;
                }
            } else {
                b.push(terms.iter().map(|&(d, [w, _, _])| (d, w)).collect::<Vec<_>>());
                h.push(-convective(k, &state.u, &state.v));
                massive.push(k);
            }
        }
        massless.iter().for_each(|&d| rhs[d] = 0.0);
        // At t₀ the constraint rows are the force directions themselves (c = b).
        let solved = solve_saddle(mass, &b, &b, &h, &mut rhs).ok_or_else(|| {
            IntegrationError::SingularConstraints {
                time: t0,
                step: 0,
                location: (0..m).map(|k| self.describe(k, t0)).collect::<Vec<_>>().join("; "),
            }
        })?;
        for (i, &k) in massive.iter().enumerate() {
            lambda[k] = solved[i];
        }
        state.a.copy_from_slice(&rhs);
        for k in 0..m {
            let (terms, _) = self.terms_now(k);
            let Some(&(f, [bf, _, _])) = terms.first() else { continue };
            if massless.binary_search(&f).is_ok() {
                let rest: f64 = terms[1..].iter().map(|&(d, [w, _, _])| w * state.a[d]).sum();
                state.a[f] = -(rest + convective(k, &state.u, &state.v)) / bf;
            }
        }
        Ok(lambda)
    }

    /// Constraint `k` described at time `t`, for error reports.
    pub(crate) fn describe(&self, k: usize, t: f64) -> String {
        self.constraints.describe_constraint(k, t)
    }

    /// Number of constraints.
    pub(crate) fn count(&self) -> usize {
        self.lambda.len()
    }
}

/// Solves `A x = f − Σ λₖ bₖ`, `Gx = h` for x and λ where A is factorised in `solver` and
/// each constraint row `gₖ` is given as `(dof, weight)` pairs: `x = A⁻¹(f − Bλ)` with
/// `(G A⁻¹ B) λ = G A⁻¹ f − h`. `b` and `g` are the constraints' force and row terms; on entry
/// `x` holds f. One solve per constraint, two for x (the start of a run, the static
/// equilibrium: not in the step loop, so it may allocate).
pub(crate) fn solve_saddle(
    solver: &mut dyn LinearSolver,
    b: &[Vec<(usize, f64)>],
    g: &[Vec<(usize, f64)>],
    h: &[f64],
    x: &mut [f64],
) -> Option<Vec<f64>> {
    let (n, m) = (x.len(), b.len());
    let f = x.to_vec();
    solver.solve_in_place(x);
    let mut a = vec![0.0; m * m];
    let mut z = vec![0.0; n];
    for k in 0..m {
        z.iter_mut().for_each(|v| *v = 0.0);
        for &(d, w) in &b[k] {
            z[d] += w;
        }
        solver.solve_in_place(&mut z);
        for j in 0..m {
            a[j * m + k] = g[j].iter().map(|&(d, w)| w * z[d]).sum();
        }
    }
    let mut lambda: Vec<f64> =
        (0..m).map(|j| g[j].iter().map(|&(d, w)| w * x[d]).sum::<f64>() - h[j]).collect();
    let mut piv = vec![0; m];
    if !lu_factor(&mut a, &mut piv, m) {
        return None;
    }
    lu_apply(&a, &piv, &mut lambda, m);
    x.copy_from_slice(&f);
    for k in 0..m {
        for &(d, w) in &b[k] {
            x[d] -= lambda[k] * w;
        }
    }
    solver.solve_in_place(x);
    Some(lambda)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::implicit::ImplicitStepper;
    use crate::scheme::ImplicitScheme;
    use crate::stepper::{StepOptions, Stepper};
    use crate::system::{LinearSystem, SecondOrderSystem};
    use btcs_model::linalg::{SparseMatrix, sparse_from_triplets};

    /// Two masses on their own springs to the ground, held together (`u₀ = u₁`): one mass
    /// m₀ + m₁ on k₀ + k₁.
    struct Pair(LinearSystem);

    impl SecondOrderSystem for Pair {
        fn dim(&self) -> usize {
            2
        }
        fn mass(&self) -> &SparseMatrix {
            &self.0.mass
        }
        fn damping(&self) -> &SparseMatrix {
            &self.0.damping
        }
        fn stiffness(&self) -> &SparseMatrix {
            &self.0.stiffness
        }
        fn external_force(&self, _t: f64, out: &mut [f64]) {
            out.iter_mut().for_each(|x| *x = 0.0);
        }
        fn constraints(&self) -> Option<&dyn PointConstraints> {
            Some(self)
        }
    }

    impl PointConstraints for Pair {
        fn constraint_count(&self) -> usize {
            1
        }
        fn constraint_terms(
            &self,
            _i: usize,
            _t: f64,
            terms: &mut [ConstraintTerm; MAX_POINT_TERMS],
        ) -> (usize, [f64; 3]) {
            terms[0] = (1, [-1.0, 0.0, 0.0]);
            terms[1] = (0, [1.0, 0.0, 0.0]);
            (2, [0.0; 3])
        }
    }

    #[test]
    fn two_held_masses_move_as_one() {
        let (m0, m1, k0, k1) = (1.0, 3.0, 10.0, 60.0);
        let pair = Pair(LinearSystem {
            mass: sparse_from_triplets(2, &[(0, 0, m0), (1, 1, m1)]).unwrap(),
            damping: sparse_from_triplets(2, &[]).unwrap(),
            stiffness: sparse_from_triplets(2, &[(0, 0, k0), (1, 1, k1)]).unwrap(),
            load: None,
        });
        let omega = f64::sqrt((k0 + k1) / (m0 + m1));
        let dt = 1e-3;
        // The trapezoidal rule's own solution, `cos(ω̃ t)` with tan(ω̃Δt/2) = ωΔt/2, to
        // round-off; generalised-α within its period error, (ωΔt)²/12 · ωt ≈ 1e-5.
        let trapezoidal = 2.0 / dt * (omega * dt / 2.0).atan();
        for (scheme, rate, tolerance) in [
            (ImplicitScheme::newmark(0.25, 0.5), trapezoidal, 1e-12),
            (ImplicitScheme::generalised_alpha(0.8), omega, 1e-4),
        ] {
            let start = State { u: vec![1.0, 1.0], v: vec![0.0; 2], a: vec![0.0; 2] };
            let mut s = ImplicitStepper::new(&pair, dt, 0.0, start, scheme, &StepOptions::default()).unwrap();
            // Alone they would start at −k/m = −10 and −20 m/s²; held, both at −ω² = −17.5.
            assert!(
                (s.state().a[0] + omega * omega).abs() < 1e-12
                    && (s.state().a[1] - s.state().a[0]).abs() < 1e-12
            );
            let steps = 2000;
            for _ in 0..steps {
                s.step().unwrap();
            }
            let exact = (rate * steps as f64 * dt).cos();
            let u = &s.state().u;
            assert_eq!(u[0], u[1], "the follower is set onto its leader");
            assert!((u[0] - exact).abs() < tolerance, "{scheme:?}: u = {u:?}, exact {exact}");
        }
    }
}
