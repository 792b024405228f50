//! Errors of the time-integration stage.

/// Why a time integration stopped.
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
