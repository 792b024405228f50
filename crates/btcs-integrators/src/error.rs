//! Errors of the time-integration stage.

/// Why a time integration stopped.
#[derive(Debug, thiserror::Error)]
pub enum IntegrationError {
    /// The solution stopped being finite.
    #[error(
        "numerical divergence at t = {time:.6} s (step {step}): non-finite {quantity} at {location}"
    )]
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
    /// The scheme's parameters or the time step are unusable for this system.
    #[error("{0}")]
    Setup(String),
    /// The effective matrix could not be factorised.
    #[error(transparent)]
    Model(#[from] btcs_model::ModelError),
}
