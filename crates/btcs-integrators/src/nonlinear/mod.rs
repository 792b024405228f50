//! The nonlinear equation of an implicit step and the solvers for it.
//!
//! Every scheme of the family (`scheme.rs`) hands its step to a solver here in one form,
//!
//! ```text
//! S a = r − c′ g(u, v),      u = ũ + c_u a,   v = ṽ + c_v a,
//! ```
//!
//! with `S` the factorised effective matrix, `r` the linear right-hand side (the history of
//! the nonlinear forces, `−α_f gₙ`, included), `c′ = 1 − α_f` and `g` the nonlinear forces
//! (the contacts and the bed layers' departures from their linear reference). As in diffsol,
//! the method supplies only its equation; the solver is reusable and owns its workspace:
//!
//! * [`active_set::ActiveSet`] — the contacts and the bed connections off their reference
//!   solved together on their exact compliance, then one solve for the state;
//! * [`pseudo_force::PseudoForce`] — pseudo-force iteration on S (contacts exact, bed
//!   corrected locally, tangent refreshes), for systems whose forces are not all points.

pub(crate) mod active_set;
mod cluster_jacobian;
mod columns;
pub(crate) mod local;
pub(crate) mod points;
pub(crate) mod pseudo_force;

use btcs_model::linalg::LinearSolver;

use crate::error::IntegrationError;
use crate::stepper::StepStats;
use crate::system::{FieldPoints, NoFieldPoints, NoPoints, PointForces, SecondOrderSystem};

/// One step's equation, as the scheme hands it over (see the module docs).
pub(crate) struct StepEquation<'a> {
    /// Time of the new state, s.
    pub t: f64,
    /// Number of the step being taken (for error reports).
    pub step: usize,
    /// The linear right-hand side r.
    pub rhs: &'a [f64],
    /// Predictors ũ, ṽ.
    pub u_pred: &'a [f64],
    /// ṽ.
    pub v_pred: &'a [f64],
    /// `u = ũ + c_u a`.
    pub c_u: f64,
    /// `v = ṽ + c_v a`.
    pub c_v: f64,
    /// c′ = 1 − α_f, the weight of the new nonlinear forces.
    pub weight: f64,
    /// The last step's acceleration: where an iteration starts.
    pub a_start: &'a [f64],
    /// The step Δt and the predictor's coefficients, `ũ = uₙ + Δt vₙ + p_u aₙ`,
    /// `ṽ = vₙ + p_v aₙ`: what is linear in the last state follows from its values there.
    pub dt: f64,
    pub p_u: f64,
    pub p_v: f64,
    /// Whether the last state (uₙ, vₙ, aₙ = `a_start`) is the one this solver's previous
    /// solve of this stepper produced — not a restart, a start, or a step taken in halves by
    /// another stepper — so that what the solver kept of it holds.
    pub continues: bool,
    /// `‖f‖∞` of the new external load, N: the scale of the tolerance.
    pub f_scale: f64,
}

/// A solver of [`StepEquation`]s.
pub(crate) trait NonlinearSolver {
    /// Solves `eq` with the factorised effective matrix `s`: the new acceleration into `a`,
    /// the nonlinear forces of the new state into `g` (both overwritten). Allocation-free in
    /// the steady state.
    fn solve(
        &mut self,
        system: &dyn SecondOrderSystem,
        s: &mut dyn LinearSolver,
        eq: &StepEquation,
        a: &mut [f64],
        g: &mut [f64],
        stats: &mut StepStats,
    ) -> Result<(), IntegrationError>;
}

/// The point and field views of a system's nonlinear forces, empty where it has none.
pub(crate) fn views(system: &dyn SecondOrderSystem) -> (&dyn PointForces, &dyn FieldPoints) {
    let forces = system.nonlinear();
    (
        forces.and_then(|g| g.points()).unwrap_or(&NoPoints),
        forces.and_then(|g| g.field_points()).unwrap_or(&NoFieldPoints),
    )
}
