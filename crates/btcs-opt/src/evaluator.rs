//! Who evaluates a batch of designs: the threads of this process ([`Threads`]), or — behind
//! the same trait — the ranks of an MPI job (`btcs-cli`'s `mpi` feature). The study loop
//! ([`crate::study`]) hands every batch to an [`Evaluator`] and never learns which.
//!
//! Every evaluator returns the outcomes in the designs' order, whatever order they finished
//! in, so a study's results do not depend on the number of threads or processes.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::{Evaluation, EvaluationError, Problem};

/// The outcome of evaluating one design.
pub type Outcome = Result<Evaluation, EvaluationError>;

/// Progress callback of a batch: `done(k, n)` as the k-th of n evaluations completes (in
/// completion order, possibly from a worker thread).
pub type Done<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Evaluates batches of designs of a problem (an extension point: threads, MPI ranks, a job
/// queue).
pub trait Evaluator {
    /// The outcome of every design of `designs`, in their order, calling `done` as each
    /// completes.
    fn evaluate(&self, problem: &dyn Problem, designs: &[Vec<f64>], done: Done) -> Vec<Outcome>;

    /// Evaluation slots working at once (threads, or ranks × threads), for progress and
    /// reports.
    fn slots(&self) -> usize;
}

/// Evaluation on the threads of the current rayon pool (install a pool of the wanted size
/// around the call to choose the count).
#[derive(Debug, Clone, Copy, Default)]
pub struct Threads;

impl Evaluator for Threads {
    fn evaluate(&self, problem: &dyn Problem, designs: &[Vec<f64>], done: Done) -> Vec<Outcome> {
        let finished = AtomicUsize::new(0);
        designs
            .par_iter()
            .map(|d| {
                let outcome = problem.evaluate(d);
                done(finished.fetch_add(1, Ordering::Relaxed) + 1, designs.len());
                outcome
            })
            .collect()
    }

    fn slots(&self) -> usize {
        rayon::current_num_threads()
    }
}

/// The evaluations an optimiser is told: a failed design scored as infeasible beyond any
/// other, keeping its reason ([`Evaluation::failed`]).
pub fn scored(problem: &dyn Problem, outcomes: Vec<Outcome>) -> Vec<Evaluation> {
    outcomes.into_iter().map(|o| o.unwrap_or_else(|e| Evaluation::failed(problem, &e))).collect()
}
