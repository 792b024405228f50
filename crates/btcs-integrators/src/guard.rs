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
