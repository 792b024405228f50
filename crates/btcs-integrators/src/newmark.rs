//! The Newmark family: Newmark-β and Hilber–Hughes–Taylor (HHT-α).
//!
//! One stepper, [`NewmarkStepper`], implements the HHT-α form of the equilibrium at
//! `t_{n+1+α} = t_{n+1} + α Δt` (α ∈ [−1/3, 0]; α = 0 is Newmark):
//!
//! ```text
//! M a_{n+1} + (1+α)(C v_{n+1} + K u_{n+1}) − α (C v_n + K u_n) = (1+α) f_{n+1} − α f_n
//! u_{n+1} = u_n + Δt v_n + Δt² [(½ − β) a_n + β a_{n+1}]
//! v_{n+1} = v_n + Δt [(1 − γ) a_n + γ a_{n+1}]
//! ```
//!
//! Solved for `a_{n+1}` with the effective matrix `S = M + (1+α)(γΔt C + βΔt² K)`, which is
//! constant for a linear system: it is factorised once in [`Integrator::prepare`] and each step
//! costs two sparse products and one triangular solve pair, with no allocation.
//! Equations, accuracy and stability are in `docs/time-integration.md`.

use std::fmt::Debug;

use btcs_model::error::{Issue, KeyPath};
use btcs_model::linalg::{
    LinearSolver, SolverChoice, SparseMatrix, factorise, linear_combination, mul_vec, mul_vec_add,
    sym_mul_vec_add,
};
use btcs_model::register_plugin;
use btcs_model::registry::kind;
use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::IntegrationError;
use crate::local::LocalCorrection;
use crate::points::PointSolver;
use crate::system::{SecondOrderSystem, State, add_point_forces};

/// Settings every scheme needs besides its own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOptions {
    /// Linear solver for the iteration matrix.
    pub solver: SolverChoice,
    /// Relative tolerance of the nonlinear iteration: a step has converged when the
    /// nonlinear forces change by less than `tolerance × max(|g|, |f|)` (∞-norms).
    pub tolerance: f64,
    /// Iterations allowed per step before the run stops with an error.
    pub max_iterations: usize,
    /// Correct each field nonlinearity (bed connection) locally on its own compliance in
    /// every iteration (`local.rs`): same converged step, fewer iterations. Default true.
    pub local_correction: bool,
}

impl Default for StepOptions {
    fn default() -> Self {
        Self { solver: SolverChoice::Auto, tolerance: 1e-6, max_iterations: 50, local_correction: true }
    }
}

/// A time-integration scheme (an extension point).
#[typetag::serde(tag = "type")]
pub trait Integrator: Debug + DynClone + Send + Sync {
    /// Short description with parameters, for run reports (`"newmark(β=0.25, γ=0.5)"`).
    fn label(&self) -> String;
    /// Semantic checks; `path` points at the integrator's table.
    fn validate(&self, path: &KeyPath) -> Vec<Issue>;
    /// Binds the scheme to a system and time step: factorises what can be factorised once and
    /// computes the initial acceleration from equilibrium at `t0`.
    fn prepare<'s>(
        &self,
        system: &'s dyn SecondOrderSystem,
        dt: f64,
        t0: f64,
        initial: State,
        options: &StepOptions,
    ) -> Result<Box<dyn Stepper + 's>, IntegrationError>;
}

dyn_clone::clone_trait_object!(Integrator);
btcs_model::plugin_slot_schema!(crate::newmark::Integrator, kind::INTEGRATOR, "Integrator");

/// A scheme bound to a system: advances the state one step at a time.
pub trait Stepper {
    /// Current state.
    fn state(&self) -> &State;
    /// Current time, s.
    fn time(&self) -> f64;
    /// Number of steps taken.
    fn steps_taken(&self) -> usize;
    /// Advances one time step.
    fn step(&mut self) -> Result<(), IntegrationError>;
    /// Name of the linear solver in use.
    fn solver_name(&self) -> &'static str;
    /// Total nonlinear iterations (solves) so far; equals the step count for linear systems.
    fn iterations(&self) -> usize {
        self.steps_taken()
    }
    /// Times the iteration matrix was refactorised with the current tangent.
    fn refactorisations(&self) -> usize {
        0
    }
    /// Steps whose nonlinear iteration did not converge and that were taken as two half
    /// steps instead (recursively).
    fn subdivided_steps(&self) -> usize {
        0
    }
}

/// How many times a step may be halved when its nonlinear iteration does not converge
/// (Δt/16 at the deepest).
const MAX_SUBDIVISION: usize = 4;

/// Newmark-β scheme parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Newmark {
    /// Named variant: `average-acceleration` (β = 1/4, γ = 1/2; unconditionally stable,
    /// no numerical damping) or `linear-acceleration` (β = 1/6, γ = 1/2; stable for
    /// Δt ≤ 0.551 T_min). Overridden by explicit `beta`/`gamma`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<NewmarkVariant>,
    /// β, dimensionless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// γ, dimensionless (γ > ½ adds numerical damping but loses second-order accuracy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
}

/// Named Newmark variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum NewmarkVariant {
    /// Trapezoidal rule: β = 1/4, γ = 1/2.
    AverageAcceleration,
    /// β = 1/6, γ = 1/2.
    LinearAcceleration,
}

impl Newmark {
    /// The average-acceleration (trapezoidal) scheme.
    pub fn average_acceleration() -> Self {
        Self { variant: Some(NewmarkVariant::AverageAcceleration), beta: None, gamma: None }
    }

    /// `(β, γ)` after applying the variant and overrides.
    pub fn coefficients(&self) -> (f64, f64) {
        let (b, g) = match self.variant {
            Some(NewmarkVariant::LinearAcceleration) => (1.0 / 6.0, 0.5),
            _ => (0.25, 0.5),
        };
        (self.beta.unwrap_or(b), self.gamma.unwrap_or(g))
    }
}

#[typetag::serde(name = "newmark")]
impl Integrator for Newmark {
    fn label(&self) -> String {
        let (b, g) = self.coefficients();
        format!("newmark(beta={b}, gamma={g})")
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let (b, g) = self.coefficients();
        let mut v = Vec::new();
        if !(g.is_finite() && g >= 0.5) {
            v.push(Issue::new(
                path.key("gamma"),
                format!("γ must be ≥ 1/2 for a stable, non-amplifying scheme, got {g}"),
            ));
        }
        if !(b.is_finite() && b > 0.0) {
            v.push(Issue::new(
                path.key("beta"),
                format!("β must be > 0 (β = 0 is explicit, not supported), got {b}"),
            ));
        }
        v
    }
    fn prepare<'s>(
        &self,
        system: &'s dyn SecondOrderSystem,
        dt: f64,
        t0: f64,
        initial: State,
        options: &StepOptions,
    ) -> Result<Box<dyn Stepper + 's>, IntegrationError> {
        let (beta, gamma) = self.coefficients();
        Ok(Box::new(NewmarkStepper::new(system, dt, t0, initial, 0.0, beta, gamma, options)?))
    }
}

register_plugin! {
    kind: kind::INTEGRATOR,
    name: "newmark",
    ty: Newmark,
    summary: "Newmark-β (average or linear acceleration, or any β, γ); effective matrix factorised once",
    example: r#"{ type = "newmark", variant = "average-acceleration" }"#,
}

/// HHT-α scheme parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HhtAlpha {
    /// α ∈ [−1/3, 0], dimensionless; more negative damps high frequencies more. Default −0.05.
    /// β = (1 − α)²/4 and γ = ½ − α follow (second-order accurate, unconditionally stable).
    #[serde(default = "default_alpha")]
    pub alpha: f64,
}

fn default_alpha() -> f64 {
    -0.05
}

#[typetag::serde(name = "hht-alpha")]
impl Integrator for HhtAlpha {
    fn label(&self) -> String {
        format!("hht-alpha(alpha={})", self.alpha)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let a = self.alpha;
        if a.is_finite() && (-1.0 / 3.0..=0.0).contains(&a) {
            vec![]
        } else {
            vec![Issue::new(path.key("alpha"), format!("α must lie in [−1/3, 0], got {a}"))]
        }
    }
    fn prepare<'s>(
        &self,
        system: &'s dyn SecondOrderSystem,
        dt: f64,
        t0: f64,
        initial: State,
        options: &StepOptions,
    ) -> Result<Box<dyn Stepper + 's>, IntegrationError> {
        let a = self.alpha;
        let beta = (1.0 - a) * (1.0 - a) / 4.0;
        let gamma = 0.5 - a;
        Ok(Box::new(NewmarkStepper::new(system, dt, t0, initial, a, beta, gamma, options)?))
    }
}

register_plugin! {
    kind: kind::INTEGRATOR,
    name: "hht-alpha",
    ty: HhtAlpha,
    summary: "Hilber–Hughes–Taylor α: second order, unconditionally stable, damps high frequencies",
    example: r#"{ type = "hht-alpha", alpha = -0.1 }"#,
}

/// A refreshed iteration matrix `S + ΔS` (factorised) and the triplets of `ΔS`.
type Refreshed = (Box<dyn LinearSolver>, Vec<(usize, usize, f64)>);

/// The generalised Newmark/HHT stepper (see the module docs).
pub struct NewmarkStepper<'s> {
    system: &'s dyn SecondOrderSystem,
    solver: Box<dyn LinearSolver>,
    options: StepOptions,
    /// The effective matrix S (reference tangent), kept for refreshes.
    effective: SparseMatrix,
    /// A refreshed iteration matrix `S + ΔS(tangent)` and its correction triplets, if any.
    refreshed: Option<Refreshed>,
    nonlinear: bool,
    /// The point nonlinearities (wheel–rail contacts), solved exactly in each iteration.
    points: Option<PointSolver>,
    /// The field points (bed connections), corrected locally in each iteration.
    local: Option<LocalCorrection>,
    /// The stepper of half this time step, made on the first step that needs it.
    half: Option<Box<NewmarkStepper<'s>>>,
    /// Halvings above this stepper (0 for the user's).
    depth: usize,
    subdivided: usize,
    iterations: usize,
    refactorisations: usize,
    g_now: Vec<f64>,
    g_iter: Vec<f64>,
    g_last: Vec<f64>,
    /// The locally corrected field forces of the current iterate.
    g_corrected: Vec<f64>,
    rhs_lin: Vec<f64>,
    a_iter: Vec<f64>,
    u_iter: Vec<f64>,
    v_iter: Vec<f64>,
    dt: f64,
    alpha: f64,
    beta: f64,
    gamma: f64,
    t0: f64,
    t: f64,
    steps: usize,
    /// `false` when C has no entries: its product is skipped.
    damped: bool,
    state: State,
    f_now: Vec<f64>,
    f_next: Vec<f64>,
    u_pred: Vec<f64>,
    v_pred: Vec<f64>,
    work: Vec<f64>,
    rhs: Vec<f64>,
}

impl<'s> NewmarkStepper<'s> {
    /// Factorises the effective matrix and the initial equilibrium.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        system: &'s dyn SecondOrderSystem,
        dt: f64,
        t0: f64,
        mut initial: State,
        alpha: f64,
        beta: f64,
        gamma: f64,
        options: &StepOptions,
    ) -> Result<Self, IntegrationError> {
        let choice = options.solver;
        let n = system.dim();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(IntegrationError::Setup(format!("time step must be > 0, got {dt}")));
        }
        if initial.u.len() != n || initial.v.len() != n || initial.a.len() != n {
            return Err(IntegrationError::Setup(format!(
                "initial state has the wrong dimension (system has {n} DOF)"
            )));
        }
        let c1 = (1.0 + alpha) * gamma * dt;
        let c2 = (1.0 + alpha) * beta * dt * dt;
        let s =
            linear_combination(&[(1.0, system.mass()), (c1, system.damping()), (c2, system.stiffness())])?;
        let mut solver = factorise(&s, choice)?;
        let nonlinear = system.has_nonlinear_forces();
        let local = if nonlinear && options.local_correction {
            LocalCorrection::new(system, solver.as_mut())
        } else {
            None
        };

        // Initial acceleration from equilibrium: M a₀ = f(t₀) − C v₀ − K u₀ − g(u₀, v₀).
        let mut f_now = vec![0.0; n];
        system.external_force(t0, &mut f_now);
        let mut g_now = vec![0.0; n];
        if nonlinear {
            system.add_nonlinear_forces(t0, &initial.u, &initial.v, &mut g_now);
        }
        let mut rhs: Vec<f64> = f_now.iter().zip(&g_now).map(|(f, g)| f - g).collect();
        mul_vec_add(system.damping(), &initial.v, -1.0, &mut rhs);
        mul_vec_add(system.stiffness(), &initial.u, -1.0, &mut rhs);
        // Below round-off of the load, the start is at rest in equilibrium (a static
        // initialisation leaves exactly such residues).
        let scale = f_now.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if rhs.iter().any(|&x| x.abs() > 1e-12 * scale) {
            let mut m = factorise(system.mass(), choice)?;
            m.solve_in_place(&mut rhs);
            initial.a.copy_from_slice(&rhs);
        } else {
            initial.a.iter_mut().for_each(|x| *x = 0.0);
        }
        if beta < gamma / 2.0 {
            check_conditional_stability(system, choice, dt, beta, gamma)?;
        }
        Ok(Self {
            system,
            solver,
            options: *options,
            effective: s,
            refreshed: None,
            nonlinear,
            points: (system.point_count() > 0).then(|| PointSolver::new(system.point_count(), n)),
            local,
            half: None,
            depth: 0,
            subdivided: 0,
            iterations: 0,
            refactorisations: 0,
            g_now,
            g_iter: vec![0.0; n],
            g_last: vec![0.0; n],
            g_corrected: vec![0.0; n],
            rhs_lin: vec![0.0; n],
            a_iter: vec![0.0; n],
            u_iter: vec![0.0; n],
            v_iter: vec![0.0; n],
            dt,
            alpha,
            beta,
            gamma,
            t0,
            t: t0,
            steps: 0,
            damped: system.damping().val().iter().any(|&c| c != 0.0),
            state: initial,
            f_now,
            f_next: vec![0.0; n],
            u_pred: vec![0.0; n],
            v_pred: vec![0.0; n],
            work: vec![0.0; n],
            rhs,
        })
    }
}

/// For β < γ/2 the scheme is only conditionally stable: Δt ω_max ≤ 1/√(γ/2 − β). ω_max is
/// estimated by power iteration on M⁻¹K, and an unusable time step is refused up front
/// instead of diverging later.
fn check_conditional_stability(
    system: &dyn SecondOrderSystem,
    choice: SolverChoice,
    dt: f64,
    beta: f64,
    gamma: f64,
) -> Result<(), IntegrationError> {
    let n = system.dim();
    let mut m = factorise(system.mass(), choice)?;
    let mut x: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 1.0 } else { -0.7 }).collect();
    let mut y = vec![0.0; n];
    let mut lambda = 0.0;
    for _ in 0..60 {
        mul_vec(system.stiffness(), &x, &mut y);
        m.solve_in_place(&mut y);
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            return Ok(());
        }
        lambda = norm / xn;
        x.iter_mut().zip(&y).for_each(|(xi, yi)| *xi = yi / norm);
    }
    let omega_max = lambda.sqrt();
    let limit = 1.0 / (gamma / 2.0 - beta).sqrt() / omega_max;
    if dt > limit {
        return Err(IntegrationError::Setup(format!(
            "Newmark β = {beta}, γ = {gamma} is only conditionally stable: the mesh's highest frequency \
             {:.4e} Hz needs Δt ≤ {limit:.3e} s, got {dt:e} s (use average-acceleration or HHT-α, or refine Δt)",
            omega_max / (2.0 * std::f64::consts::PI)
        )));
    }
    Ok(())
}

impl Stepper for NewmarkStepper<'_> {
    fn state(&self) -> &State {
        &self.state
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn steps_taken(&self) -> usize {
        self.steps
    }
    fn solver_name(&self) -> &'static str {
        self.solver.name()
    }

    fn step(&mut self) -> Result<(), IntegrationError> {
        let (dt, a_hht, beta, gamma) = (self.dt, self.alpha, self.beta, self.gamma);
        // Time from the step count, not by accumulation, so that t has no drift.
        let t_next = self.t0 + (self.steps + 1) as f64 * dt;
        self.system.external_force(t_next, &mut self.f_next);
        let st = &mut self.state;
        let (ca, cb) = (dt * dt * (0.5 - beta), dt * (1.0 - gamma));
        for i in 0..st.u.len() {
            self.u_pred[i] = st.u[i] + dt * st.v[i] + ca * st.a[i];
            self.v_pred[i] = st.v[i] + cb * st.a[i];
            self.rhs[i] = (1.0 + a_hht) * self.f_next[i] - a_hht * self.f_now[i];
        }
        // rhs −= C [(1+α) ṽ − α vₙ] + K [(1+α) ũ − α uₙ]
        if self.damped {
            for i in 0..st.u.len() {
                self.work[i] = (1.0 + a_hht) * self.v_pred[i] - a_hht * st.v[i];
            }
            sym_mul_vec_add(self.system.damping(), &self.work, -1.0, &mut self.rhs);
        }
        for i in 0..st.u.len() {
            self.work[i] = (1.0 + a_hht) * self.u_pred[i] - a_hht * st.u[i];
        }
        sym_mul_vec_add(self.system.stiffness(), &self.work, -1.0, &mut self.rhs);
        if self.nonlinear {
            match self.iterate_nonlinear(t_next) {
                Ok(()) => {}
                Err(IntegrationError::NotConverged { .. }) if self.depth < MAX_SUBDIVISION => {
                    return self.step_in_halves(t_next);
                }
                Err(e) => return Err(e),
            }
        } else {
            self.solver.solve_in_place(&mut self.rhs);
            self.iterations += 1;
        }
        if !self.rhs.iter().sum::<f64>().is_finite() {
            let dof = self.rhs.iter().position(|x| !x.is_finite()).unwrap_or(0);
            return Err(IntegrationError::Divergence {
                time: t_next,
                step: self.steps + 1,
                quantity: "acceleration",
                location: self.system.describe_dof(dof),
            });
        }
        let st = &mut self.state;
        let (bu, gv) = (beta * dt * dt, gamma * dt);
        for i in 0..st.u.len() {
            let a = self.rhs[i];
            st.a[i] = a;
            st.u[i] = self.u_pred[i] + bu * a;
            st.v[i] = self.v_pred[i] + gv * a;
        }
        std::mem::swap(&mut self.f_now, &mut self.f_next);
        if self.nonlinear {
            // g at the converged state is the last evaluated one.
            std::mem::swap(&mut self.g_now, &mut self.g_iter);
        }
        self.t = t_next;
        self.steps += 1;
        Ok(())
    }

    fn iterations(&self) -> usize {
        self.iterations
    }

    fn refactorisations(&self) -> usize {
        self.refactorisations
    }

    fn subdivided_steps(&self) -> usize {
        self.subdivided
    }
}

impl NewmarkStepper<'_> {
    /// Takes the step to `t_next` as two steps of Δt/2 (each may halve again): the fallback
    /// when the nonlinear iteration cycles, as a unilateral contact or a bed law switching
    /// branches during an impact can make it. The half-step stepper and its factorisation
    /// are made once and kept.
    fn step_in_halves(&mut self, t_next: f64) -> Result<(), IntegrationError> {
        if self.half.is_none() {
            let mut half = NewmarkStepper::new(
                self.system,
                0.5 * self.dt,
                self.t,
                self.state.clone(),
                self.alpha,
                self.beta,
                self.gamma,
                &self.options,
            )?;
            half.depth = self.depth + 1;
            self.half = Some(Box::new(half));
        }
        let half = self.half.as_mut().expect("made above");
        half.t0 = self.t;
        half.t = self.t;
        half.steps = 0;
        half.state.u.copy_from_slice(&self.state.u);
        half.state.v.copy_from_slice(&self.state.v);
        half.state.a.copy_from_slice(&self.state.a);
        half.f_now.copy_from_slice(&self.f_now);
        half.g_now.copy_from_slice(&self.g_now);
        let before = (half.iterations, half.refactorisations, half.subdivided);
        half.step()?;
        half.step()?;
        self.iterations += half.iterations - before.0;
        self.refactorisations += half.refactorisations - before.1;
        self.subdivided += 1 + half.subdivided - before.2;
        self.state.u.copy_from_slice(&half.state.u);
        self.state.v.copy_from_slice(&half.state.v);
        self.state.a.copy_from_slice(&half.state.a);
        self.f_now.copy_from_slice(&half.f_now);
        self.g_now.copy_from_slice(&half.g_now);
        self.t = t_next;
        self.steps += 1;
        Ok(())
    }

    /// Solves `S a = r_lin − (1+α) g(u(a), v(a)) + α gₙ` by pseudo-force iteration on the
    /// factorised S, refreshing the iteration matrix with the current tangent when the
    /// iteration contracts slowly (modified Newton). On return `self.rhs` holds `aₙ₊₁` and
    /// `self.g_iter` the nonlinear forces of that state. Allocation-free unless a refresh
    /// happens.
    fn iterate_nonlinear(&mut self, t_next: f64) -> Result<(), IntegrationError> {
        let (dt, a_hht, beta, gamma) = (self.dt, self.alpha, self.beta, self.gamma);
        let (bu, gv) = (beta * dt * dt, gamma * dt);
        // A point force's reach into its own closure and rate per unit compliance.
        let (c_d, c_r) = ((1.0 + a_hht) * bu, (1.0 + a_hht) * gv);
        let n = self.rhs.len();
        self.rhs_lin.copy_from_slice(&self.rhs);
        self.a_iter.copy_from_slice(&self.state.a);
        let f_scale = self.f_next.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut last_change = f64::INFINITY;
        let mut last_refresh: Option<usize> = None;
        // Relaxation of the update: 1 until the change stops shrinking (a cycle between the
        // branches of a nonsmooth law), then halved each time it fails to shrink again and
        // doubled back while it shrinks fast.
        let mut relaxation = 1.0f64;
        for k in 0..=self.options.max_iterations {
            for i in 0..n {
                self.u_iter[i] = self.u_pred[i] + bu * self.a_iter[i];
                self.v_iter[i] = self.v_pred[i] + gv * self.a_iter[i];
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
                    local.start(self.system, &self.u_iter, &self.v_iter, Some(&mut self.g_iter));
                }
                (Some(local), true, _) => {
                    let (u, v) = (&self.u_iter, &self.v_iter);
                    local.evaluate(self.system, u, v, c_d, c_r, &mut self.g_iter, &mut self.g_corrected);
                    corrected = true;
                }
                _ => {
                    self.g_iter.iter_mut().for_each(|x| *x = 0.0);
                    self.system.add_field_forces(t_next, &self.u_iter, &self.v_iter, &mut self.g_iter);
                    if k == 0 && self.refreshed.is_some() && self.g_iter.iter().all(|&g| g == 0.0) {
                        // Every layer is back on its reference branch: S itself is exact again.
                        self.refreshed = None;
                    }
                    if k == 0 && self.refreshed.is_none() {
                        if let Some(local) = &mut self.local {
                            local.start(self.system, &self.u_iter, &self.v_iter, None);
                        }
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
                    let (point_change, at) = points.inconsistency(self.system, t_next, &self.u_iter);
                    if point_change > change {
                        change = point_change;
                        point_worst = Some(at);
                    }
                }
                if change <= self.options.tolerance * g_max.max(f_scale) {
                    self.rhs.copy_from_slice(&self.a_iter);
                    if self.points.is_some() {
                        add_point_forces(self.system, t_next, &self.u_iter, &mut self.g_iter);
                    }
                    return Ok(());
                }
                if k == self.options.max_iterations {
                    return Err(IntegrationError::NotConverged {
                        time: t_next,
                        step: self.steps + 1,
                        iterations: k,
                        change,
                        location: match point_worst {
                            Some(p) => self.system.describe_point(p, t_next),
                            None => self.system.describe_dof(worst),
                        },
                    });
                }
                // Slow contraction: refresh the iteration matrix with the current tangent (full
                // Newton at worst), at most every other iteration.
                if k >= 6 && change > 0.7 * last_change && last_refresh.is_none_or(|r| k >= r + 4) {
                    self.refresh(t_next)?;
                    last_refresh = Some(k);
                }
                if k >= 3 && change > 0.9 * last_change {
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
                    local.correct(self.system, &self.u_iter, &self.v_iter, c_d, c_r, &mut self.g_iter);
                }
            }
            // r = r_lin − (1+α) g + α gₙ (+ ΔS a when the matrix was refreshed)
            for i in 0..n {
                self.rhs[i] = self.rhs_lin[i] - (1.0 + a_hht) * self.g_iter[i] + a_hht * self.g_now[i];
            }
            // The iteration matrix: S, or S refreshed with the bed's tangent.
            let (iteration, corrections) = match &mut self.refreshed {
                Some((solver, corrections)) => (Some(solver), Some(corrections)),
                None => (None, None),
            };
            if let Some(corrections) = corrections {
                for &(i, j, c) in corrections.iter() {
                    self.rhs[i] += c * self.a_iter[j];
                }
            }
            match &mut self.points {
                None => {
                    iteration.unwrap_or(&mut self.solver).solve_in_place(&mut self.rhs);
                    self.iterations += 1;
                }
                Some(points) => {
                    // y = S⁻¹(r − (1+α) Σ P b) with the current point forces as pseudo-forces;
                    // the points' own problem on their compliance W (from the base S, whose
                    // columns stay valid) gives the new forces; a = y − (1+α) S⁻¹B ΔP, from
                    // the pooled columns when few forces changed, else by one more solve.
                    if k == 0 {
                        points.begin_step(self.system, self.solver.as_mut(), t_next, &self.u_pred);
                    }
                    let before = points.column_solves;
                    self.work.copy_from_slice(&self.rhs);
                    points.add_pseudo_forces(&mut self.rhs, 1.0 + a_hht);
                    match iteration {
                        Some(s) => s.solve_in_place(&mut self.rhs),
                        None => self.solver.solve_in_place(&mut self.rhs),
                    }
                    self.iterations += 1;
                    if let Err(i) = points.solve(self.system, &self.rhs, bu, 1.0 + a_hht) {
                        return Err(IntegrationError::NotConverged {
                            time: t_next,
                            step: self.steps + 1,
                            iterations: k,
                            change: f64::NAN,
                            location: self.system.describe_point(i, t_next),
                        });
                    }
                    let threshold = 0.1 * self.options.tolerance * f_scale;
                    let exact = self.refreshed.is_none();
                    if !(exact && points.correct(&mut self.rhs, 1.0 + a_hht, threshold)) {
                        self.rhs.copy_from_slice(&self.work);
                        points.add_pseudo_forces(&mut self.rhs, 1.0 + a_hht);
                        match &mut self.refreshed {
                            Some((s, _)) => s.solve_in_place(&mut self.rhs),
                            None => self.solver.solve_in_place(&mut self.rhs),
                        }
                        self.iterations += 1;
                    }
                    self.iterations += points.column_solves - before;
                }
            }
            std::mem::swap(&mut self.g_last, &mut self.g_iter);
            if relaxation == 1.0 {
                self.a_iter.copy_from_slice(&self.rhs);
            } else {
                for (a, &new) in self.a_iter.iter_mut().zip(self.rhs.iter()) {
                    *a += relaxation * (new - *a);
                }
                if let Some(local) = &mut self.local {
                    local.relax(relaxation);
                }
            }
            if !self.a_iter.iter().sum::<f64>().is_finite() {
                self.rhs.copy_from_slice(&self.a_iter);
                return Ok(()); // reported as divergence by the caller
            }
        }
        Ok(())
    }

    /// Refactorises `S + (1+α)(βΔt² ∂g/∂u + γΔt ∂g/∂u̇)` at the current iterate.
    fn refresh(&mut self, t: f64) -> Result<(), IntegrationError> {
        let (dt, a_hht) = (self.dt, self.alpha);
        let mut tangent = Vec::new();
        self.system.field_tangent(t, &self.u_iter, &self.v_iter, &mut tangent);
        let corrections: Vec<(usize, usize, f64)> = tangent
            .iter()
            .map(|&(i, j, dk, dc)| (i, j, (1.0 + a_hht) * (self.beta * dt * dt * dk + self.gamma * dt * dc)))
            .collect();
        if corrections.is_empty() {
            self.refreshed = None;
            return Ok(());
        }
        let mut entries: Vec<(usize, usize, f64)> = btcs_model::linalg::entries(&self.effective).collect();
        entries.extend(corrections.iter().copied());
        let matrix = btcs_model::linalg::sparse_from_triplets(self.rhs.len(), &entries)?;
        let solver = factorise(&matrix, self.options.solver)?;
        self.refreshed = Some((solver, corrections));
        self.refactorisations += 1;
        Ok(())
    }
}
