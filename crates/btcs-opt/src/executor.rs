//! The loop that drives any [`Optimizer`], kept outside the algorithms as in argmin: ask a
//! batch, evaluate it (in parallel), tell the evaluations, report to an observer — which may
//! log, draw progress, checkpoint the optimiser's state or stop the run.

use std::ops::ControlFlow;

use rayon::prelude::*;

use crate::{Evaluation, Optimizer, Problem};

/// Evaluates `designs` in parallel on rayon's pool; results in the designs' order, so they do
/// not depend on the thread count. A design whose evaluation fails is scored as infeasible
/// beyond any other (NaN objectives and constraints: infinite violation).
pub fn evaluate_all(problem: &dyn Problem, designs: &[Vec<f64>]) -> Vec<Evaluation> {
    let (n_obj, n_con) = (problem.objectives().len(), problem.constraints().len());
    designs
        .par_iter()
        .map(|d| {
            problem.evaluate(d).unwrap_or_else(|_| Evaluation {
                objectives: vec![f64::NAN; n_obj],
                constraints: vec![f64::NAN; n_con.max(1)],
            })
        })
        .collect()
}

/// One ask–evaluate–tell round; returns the number of designs evaluated (0: converged).
pub fn step<O: Optimizer + ?Sized>(optimizer: &mut O, problem: &dyn Problem) -> usize {
    let designs = optimizer.ask(problem);
    if designs.is_empty() {
        return 0;
    }
    let evaluations = evaluate_all(problem, &designs);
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
