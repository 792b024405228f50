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
    LinearSolver, SolverChoice, factorise, linear_combination, mul_vec, mul_vec_add,
};
use btcs_model::register_plugin;
use btcs_model::registry::kind;
use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::IntegrationError;
use crate::system::{SecondOrderSystem, State};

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
        solver: SolverChoice,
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
}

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
        Self {
            variant: Some(NewmarkVariant::AverageAcceleration),
            beta: None,
            gamma: None,
        }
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
        solver: SolverChoice,
    ) -> Result<Box<dyn Stepper + 's>, IntegrationError> {
        let (beta, gamma) = self.coefficients();
        Ok(Box::new(NewmarkStepper::new(
            system, dt, t0, initial, 0.0, beta, gamma, solver,
        )?))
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
            vec![Issue::new(
                path.key("alpha"),
                format!("α must lie in [−1/3, 0], got {a}"),
            )]
        }
    }
    fn prepare<'s>(
        &self,
        system: &'s dyn SecondOrderSystem,
        dt: f64,
        t0: f64,
        initial: State,
        solver: SolverChoice,
    ) -> Result<Box<dyn Stepper + 's>, IntegrationError> {
        let a = self.alpha;
        let beta = (1.0 - a) * (1.0 - a) / 4.0;
        let gamma = 0.5 - a;
        Ok(Box::new(NewmarkStepper::new(
            system, dt, t0, initial, a, beta, gamma, solver,
        )?))
    }
}

register_plugin! {
    kind: kind::INTEGRATOR,
    name: "hht-alpha",
    ty: HhtAlpha,
    summary: "Hilber–Hughes–Taylor α: second order, unconditionally stable, damps high frequencies",
    example: r#"{ type = "hht-alpha", alpha = -0.1 }"#,
}

/// The generalised Newmark/HHT stepper for linear systems (see the module docs).
pub struct NewmarkStepper<'s> {
    system: &'s dyn SecondOrderSystem,
    solver: Box<dyn LinearSolver>,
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
        choice: SolverChoice,
    ) -> Result<Self, IntegrationError> {
        let n = system.dim();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(IntegrationError::Setup(format!(
                "time step must be > 0, got {dt}"
            )));
        }
        if initial.u.len() != n || initial.v.len() != n || initial.a.len() != n {
            return Err(IntegrationError::Setup(format!(
                "initial state has the wrong dimension (system has {n} DOF)"
            )));
        }
        let c1 = (1.0 + alpha) * gamma * dt;
        let c2 = (1.0 + alpha) * beta * dt * dt;
        let s = linear_combination(&[
            (1.0, system.mass()),
            (c1, system.damping()),
            (c2, system.stiffness()),
        ])?;
        let solver = factorise(&s, choice)?;

        // Initial acceleration from equilibrium: M a₀ = f(t₀) − C v₀ − K u₀.
        let mut f_now = vec![0.0; n];
        system.external_force(t0, &mut f_now);
        let mut rhs = f_now.clone();
        mul_vec_add(system.damping(), &initial.v, -1.0, &mut rhs);
        mul_vec_add(system.stiffness(), &initial.u, -1.0, &mut rhs);
        if rhs.iter().any(|&x| x != 0.0) {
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
    let mut x: Vec<f64> = (0..n)
        .map(|i| if i % 2 == 0 { 1.0 } else { -0.7 })
        .collect();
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
            mul_vec_add(self.system.damping(), &self.work, -1.0, &mut self.rhs);
        }
        for i in 0..st.u.len() {
            self.work[i] = (1.0 + a_hht) * self.u_pred[i] - a_hht * st.u[i];
        }
        mul_vec_add(self.system.stiffness(), &self.work, -1.0, &mut self.rhs);
        self.solver.solve_in_place(&mut self.rhs);
        if !self.rhs.iter().sum::<f64>().is_finite() {
            let dof = self.rhs.iter().position(|x| !x.is_finite()).unwrap_or(0);
            return Err(IntegrationError::Divergence {
                time: t_next,
                step: self.steps + 1,
                quantity: "acceleration",
                location: self.system.describe_dof(dof),
            });
        }
        let (bu, gv) = (beta * dt * dt, gamma * dt);
        for i in 0..st.u.len() {
            let a = self.rhs[i];
            st.a[i] = a;
            st.u[i] = self.u_pred[i] + bu * a;
            st.v[i] = self.v_pred[i] + gv * a;
        }
        std::mem::swap(&mut self.f_now, &mut self.f_next);
        self.t = t_next;
        self.steps += 1;
        Ok(())
    }
}
