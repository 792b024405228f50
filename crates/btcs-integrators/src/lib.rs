//! # btcs-integrators — the time-integration stage of btcs
//!
//! * [`SecondOrderSystem`] — what is integrated (matrices and a load function), nothing more;
//! * [`Integrator`] — the extension point: a scheme's parameters, deserialised from the
//!   scenario (`type = "newmark"`, `"hht-alpha"`, `"generalised-alpha"`), that binds to a
//!   system as a [`Stepper`]; every scheme of the family is an [`ImplicitScheme`] (four
//!   numbers) stepped by one [`ImplicitStepper`], whose nonlinear equation goes to a reusable
//!   solver (the active-set solver, or the pseudo-force iteration);
//! * [`executor::run`] — the loop, reporting to [`Observer`]s (probe recording, progress).
//!
//! ```
//! use btcs_integrators::{Integrator, LinearSystem, Newmark, State, StepOptions, executor};
//! use btcs_model::linalg::sparse_from_triplets;
//! // One mass on a spring, ω = 2π rad/s, released from u = 1.
//! let k = 4.0 * std::f64::consts::PI.powi(2);
//! let sys = LinearSystem {
//!     mass: sparse_from_triplets(1, &[(0, 0, 1.0)]).unwrap(),
//!     damping: sparse_from_triplets(1, &[]).unwrap(),
//!     stiffness: sparse_from_triplets(1, &[(0, 0, k)]).unwrap(),
//!     load: None,
//! };
//! let init = State { u: vec![1.0], v: vec![0.0], a: vec![0.0] };
//! let mut stepper = Newmark::average_acceleration().prepare(&sys, 1e-3, 0.0, init, &StepOptions::default()).unwrap();
//! executor::run(stepper.as_mut(), 1000, &mut executor::NoObserver).unwrap();
//! assert!((stepper.state().u[0] - 1.0).abs() < 1e-4); // one full period later
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod constraints;
pub mod error;
pub mod executor;
pub mod guard;
pub mod implicit;
pub mod model_system;
mod nonlinear;
pub mod scheme;
pub mod schemes;
pub mod statics;
pub mod stepper;
pub mod system;

pub use error::{IntegrationError, StaticFailure};
pub use executor::{NoObserver, Observer, Observers, RunStats};
pub use guard::DivergenceGuard;
pub use implicit::{ImplicitStepper, NewmarkStepper};
pub use scheme::ImplicitScheme;
pub use schemes::generalised_alpha::GeneralisedAlpha;
pub use schemes::hht::HhtAlpha;
pub use schemes::newmark::{Newmark, NewmarkVariant};
pub use statics::static_equilibrium;
pub use stepper::{Integrator, NonlinearSolverChoice, StepOptions, StepStats, Stepper};
pub use system::{
    ConstraintTerm, FieldPoints, FieldRegion, LinearSystem, MAX_FIELD_TERMS, MAX_POINT_TERMS,
    NonlinearForces, PointConstraints, PointForces, SecondOrderSystem, State, add_point_forces,
    mechanical_energy,
};

/// The old home of the Newmark family's types, kept so that `btcs_integrators::newmark::…`
/// paths still resolve.
pub mod newmark {
    pub use crate::implicit::{ImplicitStepper, NewmarkStepper};
    pub use crate::schemes::hht::HhtAlpha;
    pub use crate::schemes::newmark::{Newmark, NewmarkVariant};
    pub use crate::stepper::{Integrator, StepOptions, Stepper};
}
