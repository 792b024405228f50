//! The extension point of the stage and what every scheme shares: [`Integrator`] (a scheme's
//! parameters, from the scenario), [`Stepper`] (a scheme bound to a system), the settings
//! every scheme needs ([`StepOptions`]) and what a run cost ([`StepStats`]).

use std::fmt::Debug;

use btcs_model::error::{Issue, KeyPath};
use btcs_model::linalg::SolverChoice;
use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::IntegrationError;
use crate::system::{SecondOrderSystem, State};

/// How the nonlinear equation of each implicit step is solved (docs/time-integration.md).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum NonlinearSolverChoice {
    /// The contacts and the bed connections off their linear reference solved together on
    /// their exact compliance, then one solve for the whole state (`nonlinear/active_set.rs`);
    /// the pseudo-force iteration where a system's nonlinear forces are not all written as
    /// points. Default.
    #[default]
    ActiveSet,
    /// Pseudo-force iteration on the factorised effective matrix, with the contacts solved
    /// exactly, the bed corrected locally and tangent refreshes (`nonlinear/pseudo_force.rs`).
    PseudoForce,
}

/// Settings every scheme needs besides its own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOptions {
    /// Linear solver for the iteration matrix.
    pub solver: SolverChoice,
    /// Relative tolerance of the nonlinear iteration: a step has converged when the
    /// nonlinear forces are consistent with the state to `tolerance × max(|g|, |f|)`
    /// (∞-norms).
    pub tolerance: f64,
    /// Iterations allowed per step before the step is halved (and, at Δt/16, the run stops).
    pub max_iterations: usize,
    /// The nonlinear solver.
    pub nonlinear: NonlinearSolverChoice,
    /// Active-set solver only: put every bed connection into the set in every step, instead
    /// of those with a force at the last state or at the predictor. Far slower (one cluster
    /// along the whole track); for verifying that the selection loses nothing. Default false.
    pub all_connections_active: bool,
    /// Pseudo-force iteration only: correct each bed connection locally on its own
    /// compliance in every iteration (`nonlinear/local.rs`). Default true.
    pub local_correction: bool,
    /// Pseudo-force iteration only: refresh the iteration matrix with the current tangent
    /// once the change has shrunk by less than this factor in an iteration (from the
    /// `refresh_after`-th iteration on). Default 0.7.
    pub refresh_contraction: f64,
    /// Pseudo-force iteration only: first iteration at which a refresh may happen. Default 6.
    pub refresh_after: usize,
    /// Pseudo-force iteration only: under-relax the update once the change has shrunk by
    /// less than this factor (from the third iteration on). Default 0.9.
    pub relax_contraction: f64,
}

impl Default for StepOptions {
    fn default() -> Self {
        Self {
            solver: SolverChoice::Auto,
            tolerance: 1e-6,
            max_iterations: 50,
            nonlinear: NonlinearSolverChoice::ActiveSet,
            all_connections_active: false,
            local_correction: true,
            refresh_contraction: 0.7,
            refresh_after: 6,
            relax_contraction: 0.9,
        }
    }
}

/// What a stepper has done so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepStats {
    /// Steps taken.
    pub steps: usize,
    /// Forward/backward solves with a factorised matrix for the state (one per step for a
    /// linear system), the solves for compliance columns included.
    pub solves: usize,
    /// Of those, solves that computed a compliance column (contacts, bed connections).
    pub column_solves: usize,
    /// Times an iteration matrix was refactorised with the current tangent.
    pub refactorisations: usize,
    /// Steps whose nonlinear iteration did not converge and that were taken as two half
    /// steps instead (recursively).
    pub subdivided_steps: usize,
    /// Sum over steps of the nonlinear points solved together (contacts and active bed
    /// connections; active-set solver only).
    pub active_points: usize,
    /// Most nonlinear points solved together in one step (active-set solver only).
    pub most_active_points: usize,
    /// Bed connections that the selection had left out of a step and the check at the true
    /// state found off their reference (each cost one more solve; active-set solver only).
    pub missed_connections: usize,
    /// Dense factorisations of the small problems' Jacobians (the active-set solver's
    /// clusters).
    pub cluster_factorisations: usize,
    /// Newton iterations over all clusters (active-set solver only).
    pub newton_iterations: usize,
}

impl StepStats {
    /// Adds what a half-step stepper did between its `before` and `after` statistics, keeping
    /// the larger maximum.
    pub fn absorb(&mut self, before: &StepStats, after: &StepStats) {
        self.solves += after.solves - before.solves;
        self.column_solves += after.column_solves - before.column_solves;
        self.refactorisations += after.refactorisations - before.refactorisations;
        self.subdivided_steps += after.subdivided_steps - before.subdivided_steps;
        self.active_points += after.active_points - before.active_points;
        self.most_active_points = self.most_active_points.max(after.most_active_points);
        self.missed_connections += after.missed_connections - before.missed_connections;
        self.cluster_factorisations += after.cluster_factorisations - before.cluster_factorisations;
        self.newton_iterations += after.newton_iterations - before.newton_iterations;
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
btcs_model::plugin_slot_schema!(
    crate::stepper::Integrator,
    btcs_model::registry::kind::INTEGRATOR,
    "Integrator"
);

/// A scheme bound to a system: advances the state one step at a time.
pub trait Stepper {
    /// Current state.
    fn state(&self) -> &State;
    /// Current time, s.
    fn time(&self) -> f64;
    /// Advances one time step.
    fn step(&mut self) -> Result<(), IntegrationError>;
    /// Name of the linear solver in use.
    fn solver_name(&self) -> &'static str;
    /// What the stepper has done so far.
    fn stats(&self) -> StepStats;
    /// Number of steps taken.
    fn steps_taken(&self) -> usize {
        self.stats().steps
    }
}
