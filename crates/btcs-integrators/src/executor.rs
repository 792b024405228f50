//! The executor: runs any [`Stepper`] for a number of steps and reports to an [`Observer`].
//!
//! As in argmin, the loop that drives a method is kept apart from the method: recording,
//! progress display and cancellation are observers, so a scheme only knows how to take one
//! step and an observer only sees states.

use std::ops::ControlFlow;
use std::time::Instant;

use crate::error::IntegrationError;
use crate::stepper::Stepper;
use crate::system::State;

/// Watches a run: called with the initial state (step 0) and after every step.
pub trait Observer {
    /// Sees step `step` at time `t`. Returning `Break` stops the run early (not an error).
    fn observe(&mut self, step: usize, t: f64, state: &State) -> ControlFlow<()>;
    /// Called once after the last step.
    fn finish(&mut self, _step: usize, _t: f64, _state: &State) {}
}

/// An observer that does nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _: usize, _: f64, _: &State) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// Several observers, called in order; the first `Break` stops the run.
pub struct Observers<'a, 'b>(pub &'a mut [&'b mut dyn Observer]);

impl Observer for Observers<'_, '_> {
    fn observe(&mut self, step: usize, t: f64, state: &State) -> ControlFlow<()> {
        for o in self.0.iter_mut() {
            o.observe(step, t, state)?;
        }
        ControlFlow::Continue(())
    }
    fn finish(&mut self, step: usize, t: f64, state: &State) {
        for o in self.0.iter_mut() {
            o.finish(step, t, state);
        }
    }
}

/// What a run cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunStats {
    /// Steps taken.
    pub steps: usize,
    /// Wall-clock time of the step loop, s.
    pub wall_s: f64,
}

/// Advances `stepper` by `steps` steps, reporting to `observer`.
pub fn run(
    stepper: &mut dyn Stepper,
    steps: usize,
    observer: &mut dyn Observer,
) -> Result<RunStats, IntegrationError> {
    let start = Instant::now();
    let mut taken = 0;
    if observer.observe(stepper.steps_taken(), stepper.time(), stepper.state()).is_continue() {
        for _ in 0..steps {
            stepper.step()?;
            taken += 1;
            if observer.observe(stepper.steps_taken(), stepper.time(), stepper.state()).is_break() {
                break;
            }
        }
    }
    observer.finish(stepper.steps_taken(), stepper.time(), stepper.state());
    Ok(RunStats { steps: taken, wall_s: start.elapsed().as_secs_f64() })
}
