//! Errors of the time-integration stage.

/// Why a time integration stopped.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum IntegrationError {
    /// The solution stopped being finite.
    #[error("numerical divergence at t = {time:.6} s (step {step}): non-finite {quantity} at {location}")]
    Divergence {
        /// Time reached, s.
        time: f64,
        /// Step number.
        step: usize,
        /// Which quantity went non-finite.
        quantity: &'static str,
        /// Subsystem and place of the first offending degree of freedom.
        location: String,
    },
    /// The solution ran away while staying finite: a DOF left its reference (static) state by
    /// more than the divergence limit.
    #[error(
        "numerical divergence at t = {time:.6} s (step {step}): {location} moved {departure:.3e} m from \
         its static position, beyond the limit of {limit} m (`analysis.divergence_limit`): a contact \
         or layer stiffer than the scheme resolves at this time step? Try a smaller time step or an \
         unconditionally stable scheme"
    )]
    Runaway {
        /// Time reached, s.
        time: f64,
        /// Step number.
        step: usize,
        /// Departure of the DOF from its reference, m.
        departure: f64,
        /// The limit, m.
        limit: f64,
        /// Subsystem and place of the DOF.
        location: String,
    },
    /// The nonlinear iteration of a step did not converge.
    #[error(
        "nonlinear iteration did not converge at t = {time:.6} s (step {step}) after {iterations} iterations: \
         force change {change:.3e} N at {location} (nonlinear layers or contact; try a smaller time step)"
    )]
    NotConverged {
        /// Time of the step, s.
        time: f64,
        /// Step number.
        step: usize,
        /// Iterations done.
        iterations: usize,
        /// Last change of the nonlinear forces, N.
        change: f64,
        /// Subsystem and place of the largest change.
        location: String,
    },
    /// The time step is not a positive, finite number.
    #[error("time step must be > 0, got {dt}")]
    InvalidTimeStep {
        /// The time step given, s.
        dt: f64,
    },
    /// A state handed to the stepper does not have the system's size.
    #[error("{what} state has the wrong dimension (system has {dofs} DOF)")]
    StateDimension {
        /// Which state (`initial`, `restart`).
        what: &'static str,
        /// The system's number of DOFs.
        dofs: usize,
    },
    /// A conditionally stable scheme at a time step beyond its stability limit.
    #[error(
        "Newmark β = {beta}, γ = {gamma} is only conditionally stable: the mesh's highest frequency \
         {frequency:.4e} Hz needs Δt ≤ {limit:.3e} s, got {dt:e} s (use average-acceleration or HHT-α, or refine Δt)"
    )]
    ConditionallyUnstable {
        /// Newmark's β.
        beta: f64,
        /// Newmark's γ.
        gamma: f64,
        /// The highest natural frequency of the system, Hz.
        frequency: f64,
        /// The largest stable time step, s.
        limit: f64,
        /// The time step given, s.
        dt: f64,
    },
    /// A conditionally stable scheme on a system with massless DOFs (their frequency is
    /// infinite, so no time step is stable).
    #[error(
        "Newmark β = {beta}, γ = {gamma} is only conditionally stable, and {location} has no mass (an \
         infinite frequency): no time step is stable; use average acceleration, HHT-α or generalised-α"
    )]
    MasslessConditionallyStable {
        /// Newmark's β.
        beta: f64,
        /// Newmark's γ.
        gamma: f64,
        /// The first massless DOF, described.
        location: String,
    },
    /// The held points' system (their multipliers) is singular: two held points on the same
    /// DOFs, or a point with nothing to hold.
    #[error(
        "the held points' constraints are dependent at t = {time:.6} s (step {step}): {location} \
         (two wheels held at the same place, or a wheel whose constraint moves nothing)"
    )]
    SingularConstraints {
        /// Time of the step, s.
        time: f64,
        /// Step number.
        step: usize,
        /// The held points, described.
        location: String,
    },
    /// The static start failed.
    #[error("static equilibrium: {0}")]
    Static(StaticFailure),
    /// A solver was handed a system it does not apply to (an error of the calling code, not
    /// of the scenario).
    #[error("{0}")]
    Misuse(&'static str),
    /// The effective matrix could not be factorised.
    #[error(transparent)]
    Model(#[from] btcs_model::ModelError),
}

/// Why the static start failed.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum StaticFailure {
    /// The stiffness cannot be factorised even with the start's contact and layer tangents:
    /// the structure is a mechanism under its load.
    #[error("the structure cannot carry its static load (a mechanism): {0}")]
    Mechanism(btcs_model::ModelError),
    /// Newton's iterates stopped being finite.
    #[error("Newton's method diverged (a non-finite displacement)")]
    Diverged,
    /// Newton's method did not reach the tolerance.
    #[error(
        "Newton's method did not converge in {iterations} iterations (last correction {correction:.3e} m, \
         largest displacement {largest:.3e} m; largest residual force {residual:.3e} N at {location})"
    )]
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// The last iteration's largest displacement correction, m.
        correction: f64,
        /// The largest displacement, m.
        largest: f64,
        /// The largest out-of-balance force before the last correction, N.
        residual: f64,
        /// Where it acts (subsystem and place).
        location: String,
    },
}
