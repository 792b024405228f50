//! The loop that drives any [`Optimizer`], kept outside the algorithms as in argmin: ask a
//! batch, evaluate it (in parallel), tell the evaluations, report to an observer — which may
//! log, draw progress, checkpoint the optimiser's state or stop the run. The resumable study
//! loop with its observers and checkpoints, on any [`crate::evaluator::Evaluator`], is
//! [`crate::study`].

use std::ops::ControlFlow;

use crate::evaluator::{Evaluator, Threads, scored};
use crate::{Evaluation, Optimizer, Problem};

/// Evaluates `designs` in parallel on rayon's pool; results in the designs' order, so they do
/// not depend on the thread count. A design whose evaluation fails is scored as infeasible
/// beyond any other (NaN objectives and constraints: infinite violation), its reason kept in
/// [`Evaluation::failure`].
pub fn evaluate_all(problem: &dyn Problem, designs: &[Vec<f64>]) -> Vec<Evaluation> {
    evaluate_all_reporting(problem, designs, &|_, _| {})
}

/// As [`evaluate_all`], calling `done(k, n)` as each of the `n` evaluations completes (`k`
/// of them so far, in completion order, from the worker that finished it): progress for a
/// long batch. The results are the same and in the same order.
pub fn evaluate_all_reporting(
    problem: &dyn Problem,
    designs: &[Vec<f64>],
    done: &(dyn Fn(usize, usize) + Sync),
) -> Vec<Evaluation> {
    scored(problem, Threads.evaluate(problem, designs, done))
}

/// One ask–evaluate–tell round; returns the number of designs evaluated (0: converged).
pub fn step<O: Optimizer + ?Sized>(optimizer: &mut O, problem: &dyn Problem) -> usize {
    step_with(optimizer, problem, &Threads, &|_, _| {})
}

/// As [`step`], with the batch evaluated by `evaluator`, reporting each completed evaluation.
pub fn step_with<O: Optimizer + ?Sized>(
    optimizer: &mut O,
    problem: &dyn Problem,
    evaluator: &dyn Evaluator,
    done: &(dyn Fn(usize, usize) + Sync),
) -> usize {
    let designs = optimizer.ask(problem);
    if designs.is_empty() {
        return 0;
    }
    let evaluations = scored(problem, evaluator.evaluate(problem, &designs, done));
    let n = designs.len();
    optimizer.tell(problem, designs, evaluations);
    n
}

/// Runs `rounds` rounds (or until the optimiser converges or `observe` breaks), calling
/// `observe(optimizer, round, evaluations so far)` after each. Returns the evaluations made.
pub fn run<O: Optimizer + ?Sized>(
    optimizer: &mut O,
    problem: &dyn Problem,
    rounds: usize,
    mut observe: impl FnMut(&O, usize, usize) -> ControlFlow<()>,
) -> usize {
    let mut evaluations = 0;
    for round in 0..rounds {
        let n = step(optimizer, problem);
        if n == 0 {
            break;
        }
        evaluations += n;
        if observe(optimizer, round, evaluations).is_break() {
            break;
        }
    }
    evaluations
}
