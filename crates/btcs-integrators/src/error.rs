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
    /// The scheme's parameters or the time step are unusable for this system.
    #[error("{0}")]
    Setup(String),
    /// The effective matrix could not be factorised.
    #[error(transparent)]
    Model(#[from] btcs_model::ModelError),
}
