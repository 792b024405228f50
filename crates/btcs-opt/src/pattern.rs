//! A single-objective constrained local method: compass (pattern) search with Deb's
//! feasibility rules, in ask/tell form — for refining one compromise design and for the reference paper's
//! iteration history (criterion and R_min per iteration, its figure 6).
//!
//! Each iteration polls the 2n points incumbent ± step·(upperᵢ − lowerᵢ)·eᵢ (a catalogue or
//! integer variable moves by at least one grade), evaluated as one parallel batch. The best
//! poll replaces the incumbent if it is better — a feasible design beats an infeasible one, two
//! infeasible ones compare by total violation, two feasible ones by the objective (the first
//! objective, or Σ wₖ fₖ with explicit `weights`: the user's choice, never the default) — else
//! the step halves. The search ends when the step falls below `min_step`. Derivative-free and
//! robust to the noise-free but non-smooth criteria of a passage (extrema of histories); it
//! converges to a point where no coordinate move of the final step size improves (Kolda, Lewis
//! & Torczon 2003). argmin's derivative-free methods are unconstrained and own their loop,
//! where the engine needs batch-parallel polls, constraints and a resumable state.

use serde::{Deserialize, Serialize};

use crate::nsga2::Member;
use crate::{Domain, Evaluation, Optimizer, Problem};

/// Settings of the pattern search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PatternSettings {
    /// Starting design (domain values); `None` = the middle of every domain.
    pub start: Option<Vec<f64>>,
    /// Initial step, as a fraction of each variable's range (default 0.25).
    pub initial_step: f64,
    /// The search stops when the step falls below this fraction (default 1e-3).
    pub min_step: f64,
    /// Weights of a weighted sum of the (minimisation-form) objectives; `None` = the first
    /// objective alone.
    pub weights: Option<Vec<f64>>,
}

impl Default for PatternSettings {
    fn default() -> Self {
        Self { start: None, initial_step: 0.25, min_step: 1e-3, weights: None }
    }
}

/// The pattern search and its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PatternSearch {
    /// Settings.
    pub settings: PatternSettings,
    /// The best design so far (none before the first `tell`).
    pub incumbent: Option<Member>,
    /// Current step (fraction of each range).
    pub step: f64,
    /// Iterations completed (polls told).
    pub iteration: usize,
    pending: Vec<Vec<f64>>,
}

impl PatternSearch {
    /// A search with these settings.
    pub fn new(settings: PatternSettings) -> Self {
        let step = settings.initial_step;
        Self { settings, incumbent: None, step, iteration: 0, pending: Vec::new() }
    }

    /// Whether a state read from a checkpoint fits `problem` (the incumbent's shape, a
    /// positive step, pending designs of the right length).
    pub fn fits(&self, problem: &dyn Problem) -> Result<(), String> {
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(format!("the step must be a positive number, the checkpoint says {}", self.step));
        }
        let n = problem.variables().len();
        if self.pending.iter().any(|d| d.len() != n) {
            return Err(format!("a pending design does not have the study's {n} variables"));
        }
        self.incumbent.as_ref().map_or(Ok(()), |m| m.fits(problem))
    }

    /// The scalar objective (minimisation form) of a member.
    pub fn score(&self, m: &Member) -> f64 {
        match &self.settings.weights {
            Some(w) => w.iter().zip(&m.minimised).map(|(w, f)| w * f).sum(),
            None => m.minimised[0],
        }
    }

    /// `true` when `a` is better than `b` under the feasibility rules.
    pub fn better(&self, a: &Member, b: &Member) -> bool {
        match (a.violation == 0.0, b.violation == 0.0) {
            (true, false) => true,
            (false, true) => false,
            (false, false) => a.violation < b.violation,
            (true, true) => self.score(a) < self.score(b),
        }
    }
}

/// The neighbour of `x` one step up (`sign` = 1) or down in its domain.
fn moved(domain: &Domain, x: f64, step: f64, sign: f64) -> f64 {
    match domain {
        Domain::Continuous { lower, upper } => (x + sign * step * (upper - lower)).clamp(*lower, *upper),
        Domain::Integer { lower, upper } => {
            let d = (step * (*upper - *lower) as f64).round().max(1.0);
            (x + sign * d).clamp(*lower as f64, *upper as f64)
        }
        Domain::Catalogue { values } => {
            let i = values.iter().position(|v| *v == x).unwrap_or(0) as f64;
            let d = (step * (values.len().saturating_sub(1)) as f64).round().max(1.0);
            let j = (i + sign * d).clamp(0.0, values.len().saturating_sub(1) as f64) as usize;
            values[j]
        }
    }
}

fn middle(domain: &Domain) -> f64 {
    match domain {
        Domain::Continuous { lower, upper } => 0.5 * (lower + upper),
        Domain::Integer { lower, upper } => ((*lower + *upper) / 2) as f64,
        Domain::Catalogue { values } => values[values.len() / 2],
    }
}

impl Optimizer for PatternSearch {
    fn ask(&mut self, problem: &dyn Problem) -> Vec<Vec<f64>> {
        let vars = problem.variables();
        let designs: Vec<Vec<f64>> = match &self.incumbent {
            None => vec![match &self.settings.start {
                Some(s) => vars.iter().zip(s).map(|(v, &x)| v.domain.nearest(x)).collect(),
                None => vars.iter().map(|v| middle(&v.domain)).collect(),
            }],
            Some(_) if self.step < self.settings.min_step => vec![],
            Some(inc) => {
                let mut polls = Vec::with_capacity(2 * vars.len());
                for (i, v) in vars.iter().enumerate() {
                    for sign in [1.0, -1.0] {
                        let mut x = inc.design.clone();
                        x[i] = moved(&v.domain, x[i], self.step, sign);
                        if x != inc.design && !polls.contains(&x) {
                            polls.push(x);
                        }
                    }
                }
                if polls.is_empty() {
                    self.step = 0.0; // nothing left to move: converged
                }
                polls
            }
        };
        self.pending = designs.clone();
        designs
    }

    fn tell(&mut self, problem: &dyn Problem, designs: Vec<Vec<f64>>, evaluations: Vec<Evaluation>) {
        self.pending.clear();
        let members: Vec<Member> = designs
            .into_iter()
            .zip(evaluations)
            .map(|(d, e)| Member::new(problem, d.clone(), d, e))
            .collect();
        let mut best: Option<Member> = None;
        for m in members {
            if best.as_ref().is_none_or(|b| self.better(&m, b)) {
                best = Some(m);
            }
        }
        let Some(best) = best else { return };
        match &self.incumbent {
            None => self.incumbent = Some(best),
            Some(inc) => {
                if self.better(&best, inc) {
                    self.incumbent = Some(best);
                } else {
                    self.step *= 0.5;
                }
                self.iteration += 1;
            }
        }
    }
}
