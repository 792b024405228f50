//! A guard against runaway solutions that stay finite.
//!
//! A scheme driven past its stability limit, or an iteration that settles on a wrong state,
//! does not always overflow: a slightly unstable contact grows by a few per cent a step and a
//! run of a few thousand steps ends with deflections of 10²⁸⁰ m and every number finite. The
//! guard watches the departure of the chosen DOFs (the translations) from a reference state
//! (the static start) and stops the run, with time, step and place, once one exceeds a limit
//! no physical passage reaches (`analysis.divergence_limit`, 1 m by default: the bundled
//! runs stay below 4 cm of their static state, a span at resonance included:
//! docs/time-integration.md).

use std::ops::ControlFlow;

use crate::error::IntegrationError;
use crate::executor::Observer;
use crate::system::{SecondOrderSystem, State};

/// Steps between two checks: the scan costs a pass over the watched DOFs; a runaway that
/// grows by even 1 % a step takes hundreds of steps to pass any sensible limit.
const EVERY: usize = 10;

/// The guard, an [`Observer`] (see the module docs). After the run, [`Self::verdict`] says
/// whether it stopped it.
pub struct DivergenceGuard<'s> {
    system: &'s dyn SecondOrderSystem,
    reference: Vec<f64>,
    watched: Vec<usize>,
    limit: f64,
    largest: f64,
    tripped: Option<IntegrationError>,
}

impl<'s> DivergenceGuard<'s> {
    /// A guard of the DOFs `watched` against departures from `reference` beyond `limit`
    /// (in the DOFs' unit, m for translations).
    pub fn new(
        system: &'s dyn SecondOrderSystem,
        reference: &[f64],
        watched: Vec<usize>,
        limit: f64,
    ) -> Self {
        Self { system, reference: reference.to_vec(), watched, limit, largest: 0.0, tripped: None }
    }

    /// The largest departure seen at the checks, m: the margin of a run to its limit.
    pub fn largest_departure(&self) -> f64 {
        self.largest
    }

    /// `Err` with the time, step and place where the run was stopped; `Ok` if it was not.
    pub fn verdict(&mut self) -> Result<(), IntegrationError> {
        self.tripped.take().map_or(Ok(()), Err)
    }

    fn scan(&mut self, step: usize, t: f64, state: &State) -> ControlFlow<()> {
        let (mut worst, mut at) = (0.0f64, usize::MAX);
        for &k in &self.watched {
            let d = (state.u[k] - self.reference[k]).abs();
            // NaN is left to the stepper's own check, which names the quantity.
            if d > worst {
                (worst, at) = (d, k);
            }
        }
        self.largest = self.largest.max(worst);
        if worst > self.limit {
            self.tripped = Some(IntegrationError::Runaway {
                time: t,
                step,
                departure: state.u[at] - self.reference[at],
                limit: self.limit,
                location: self.system.describe_dof(at),
            });
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

impl Observer for DivergenceGuard<'_> {
    fn observe(&mut self, step: usize, t: f64, state: &State) -> ControlFlow<()> {
        if step.is_multiple_of(EVERY) { self.scan(step, t, state) } else { ControlFlow::Continue(()) }
    }
    fn finish(&mut self, step: usize, t: f64, state: &State) {
        if self.tripped.is_none() {
            let _ = self.scan(step, t, state);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use btcs_model::linalg::{SparseMatrix, sparse_from_triplets};

    /// Two unit masses on unit springs; only the guard's reading of the state matters here.
    struct Two(SparseMatrix);

    impl SecondOrderSystem for Two {
        fn dim(&self) -> usize {
            2
        }
        fn mass(&self) -> &SparseMatrix {
            &self.0
        }
        fn damping(&self) -> &SparseMatrix {
            &self.0
        }
        fn stiffness(&self) -> &SparseMatrix {
            &self.0
        }
        fn external_force(&self, _t: f64, out: &mut [f64]) {
            out.fill(0.0);
        }
        fn describe_dof(&self, dof: usize) -> String {
            format!("mass {dof}")
        }
    }

    fn state(u: [f64; 2]) -> State {
        State { u: u.to_vec(), ..State::at_rest(2) }
    }

    #[test]
    fn the_guard_stops_a_departure_past_its_limit_and_only_then() {
        let system = Two(sparse_from_triplets(2, &[(0, 0, 1.0), (1, 1, 1.0)]).unwrap());
        // Only DOF 1 is watched, from a reference of (0, 0.5), limit 1.
        let mut guard = DivergenceGuard::new(&system, &[0.0, 0.5], vec![1], 1.0);
        // Within the limit (and DOF 0, unwatched, far off): the run goes on.
        assert!(guard.observe(0, 0.0, &state([50.0, 1.4])).is_continue());
        // Between checks nothing is read, even past the limit.
        assert!(guard.observe(5, 0.005, &state([0.0, 9.0])).is_continue());
        assert!((guard.largest_departure() - 0.9).abs() < 1e-15);
        assert!(guard.verdict().is_ok());
        // At the next check, 1.2 m beyond its reference: stopped, with the time, step and place.
        assert!(guard.observe(10, 0.01, &state([0.0, -0.7])).is_break());
        match guard.verdict() {
            Err(IntegrationError::Runaway { time, step, departure, limit, location }) => {
                assert_eq!((time, step, limit, location.as_str()), (0.01, 10, 1.0, "mass 1"));
                assert!((departure + 1.2).abs() < 1e-12, "{departure}");
            }
            other => panic!("expected a runaway, got {other:?}"),
        }
        // The verdict is taken once.
        assert!(guard.verdict().is_ok());
    }
}
