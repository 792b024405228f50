//! Multi-fidelity screening: a search on a cheap model, its final front judged on the full one.
//!
//! A passage on a coarser time step and rail mesh, over fewer irregularity realisations, costs
//! a fraction of the full model's, and ranks designs nearly as the full model does (the values
//! differ, most in the extrema R_min and the largest bed load). So the search spends its budget
//! on the cheap model, and only the designs it ends with — its first front — are run again on
//! the full model, whose values alone are reported: a design is called feasible or Pareto-optimal
//! only on the model as written. What the screening misjudged shows in the re-evaluation: a
//! design feasible on the cheap model may fail on the full one, and the full values re-rank the
//! set.
//!
//! The full model decides only among the screened front, so a design the cheap model put
//! behind it is never reconsidered: the coarser the screening, the more a study relies on its
//! ranking being right near the front. `screening.csv` (btcs-cli) shows both values of every
//! design run again, for that judgement.

use crate::evaluator::{Done, Evaluator, scored};
use crate::nsga2::Member;
use crate::pareto::{crowding_distance, non_dominated_fronts};
use crate::select::feasible;
use crate::{EvaluationError, Problem};

/// The designs of a screened search to run again on the full model: the feasible members of
/// the first front (the whole first front when none is feasible), at most `n`, evenly spread
/// along the first objective, its two ends always among them. Sorted by that objective.
pub fn candidates<'a>(members: &[&'a Member], n: usize) -> Vec<&'a Member> {
    let front: Vec<&Member> = members.iter().copied().filter(|m| m.rank == 0).collect();
    let mut pool: Vec<&Member> = front.iter().copied().filter(|m| feasible(m)).collect();
    if pool.is_empty() {
        pool = front;
    }
    pool.sort_by(|a, b| {
        let (x, y) = (a.minimised.first(), b.minimised.first());
        x.partial_cmp(&y).unwrap_or(std::cmp::Ordering::Equal).then(a.violation.total_cmp(&b.violation))
    });
    if pool.len() <= n {
        return pool;
    }
    if n == 0 {
        return Vec::new();
    }
    // n indices spread over 0 … len − 1, the ends included (n ≥ 2 here; n = 1: the middle).
    let last = pool.len() - 1;
    let picks: Vec<usize> =
        if n == 1 { vec![last / 2] } else { (0..n).map(|k| (k * last + (n - 1) / 2) / (n - 1)).collect() };
    picks.into_iter().map(|i| pool[i]).collect()
}

/// `screened` run again on `full` through `evaluator`: members of the full model, ranked among
/// themselves (constrained non-dominated sorting, crowding), in the order given, with the
/// failures (design, reason) of any that could not be evaluated (scored as infeasible beyond
/// every other, as in a search).
pub fn reevaluate(
    full: &dyn Problem,
    evaluator: &dyn Evaluator,
    screened: &[&Member],
    done: Done,
) -> (Vec<Member>, Vec<(Vec<f64>, EvaluationError)>) {
    let designs: Vec<Vec<f64>> = screened.iter().map(|m| m.design.clone()).collect();
    let outcomes = evaluator.evaluate(full, &designs, done);
    let failures = designs
        .iter()
        .zip(&outcomes)
        .filter_map(|(d, o)| o.as_ref().err().map(|e| (d.clone(), e.clone())))
        .collect();
    let mut members: Vec<Member> = screened
        .iter()
        .zip(scored(full, outcomes))
        .map(|(m, e)| Member::new(full, m.genes.clone(), m.design.clone(), e))
        .collect();
    rank(&mut members);
    (members, failures)
}

/// Front index and crowding distance of every member among `members`.
pub fn rank(members: &mut [Member]) {
    let fronts = non_dominated_fronts(members);
    for (r, front) in fronts.iter().enumerate() {
        let crowding = crowding_distance(members, front);
        for (&i, c) in front.iter().zip(crowding) {
            members[i].rank = r;
            members[i].crowding = c;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluator::Threads;
    use crate::{Constraint, DesignVariable, Domain, Evaluation, Objective, Sense};

    /// Two objectives (x, 1 − x) and the constraint x ≥ limit: every feasible design is on
    /// the front. Designs beyond `fails_above` cannot be evaluated.
    struct Line {
        fails_above: f64,
        variables: Vec<DesignVariable>,
        objectives: Vec<Objective>,
        constraints: Vec<Constraint>,
    }

    impl Line {
        fn new(limit: f64, fails_above: f64) -> Self {
            Self {
                fails_above,
                variables: vec![DesignVariable {
                    name: "x".into(),
                    unit: String::new(),
                    domain: Domain::Continuous { lower: 0.0, upper: 1.0 },
                }],
                objectives: vec![
                    Objective { name: "f1".into(), sense: Sense::Minimise },
                    Objective { name: "f2".into(), sense: Sense::Minimise },
                ],
                constraints: vec![Constraint { name: "x".into(), limit, lower_bound: true }],
            }
        }
    }

    impl Problem for Line {
        fn variables(&self) -> &[DesignVariable] {
            &self.variables
        }
        fn objectives(&self) -> &[Objective] {
            &self.objectives
        }
        fn constraints(&self) -> &[Constraint] {
            &self.constraints
        }
        fn evaluate(&self, d: &[f64]) -> Result<Evaluation, EvaluationError> {
            if d[0] > self.fails_above {
                return Err(EvaluationError("diverged".into()));
            }
            Ok(Evaluation::new(vec![d[0], 1.0 - d[0]], vec![d[0]]))
        }
    }

    fn members(problem: &Line, xs: &[f64]) -> Vec<Member> {
        let mut m: Vec<Member> = xs
            .iter()
            .map(|&x| {
                let e = problem.evaluate(&[x]).unwrap_or_else(|e| Evaluation::failed(problem, &e));
                Member::new(problem, vec![x], vec![x], e)
            })
            .collect();
        rank(&mut m);
        m
    }

    #[test]
    fn candidates_are_the_feasible_front_spread_along_its_first_objective() {
        let cheap = Line::new(0.2, 2.0);
        let pop = members(&cheap, &[0.9, 0.1, 0.5, 0.3, 0.7, 0.4, 0.6, 0.8]);
        let refs: Vec<&Member> = pop.iter().collect();
        // 0.1 is infeasible (x < 0.2); the feasible front is 0.3 … 0.9.
        let all: Vec<f64> = candidates(&refs, 100).iter().map(|m| m.design[0]).collect();
        assert_eq!(all, vec![0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]);
        let three: Vec<f64> = candidates(&refs, 3).iter().map(|m| m.design[0]).collect();
        assert_eq!(three, vec![0.3, 0.6, 0.9], "the ends and the middle");
        let four: Vec<f64> = candidates(&refs, 4).iter().map(|m| m.design[0]).collect();
        assert_eq!(four, vec![0.3, 0.5, 0.7, 0.9]);
        assert_eq!(candidates(&refs, 1).len(), 1);
        // Nothing feasible: the first front (the least violation) stands in.
        let strict = Line::new(2.0, 2.0);
        let pop = members(&strict, &[0.1, 0.5]);
        let refs: Vec<&Member> = pop.iter().collect();
        assert_eq!(candidates(&refs, 4).iter().map(|m| m.design[0]).collect::<Vec<_>>(), vec![0.5]);
    }

    #[test]
    fn the_full_model_judges_and_ranks_the_candidates() {
        let (cheap, full) = (Line::new(0.2, 2.0), Line::new(0.45, 0.95));
        let pop = members(&cheap, &[0.3, 0.5, 0.7, 0.96]);
        let refs: Vec<&Member> = pop.iter().collect();
        let picked = candidates(&refs, 10);
        assert_eq!(picked.len(), 4, "0.96 passes the cheap model's evaluation");
        let (judged, failures) = reevaluate(&full, &Threads, &picked, &|_, _| {});
        assert_eq!(judged.len(), 4);
        // 0.3 fails the full model's constraint; 0.96 fails to evaluate.
        assert_eq!(failures.len(), 1);
        assert_eq!(failures[0].0, vec![0.96]);
        let by_x = |x: f64| judged.iter().find(|m| m.design[0] == x).unwrap();
        assert!(!feasible(by_x(0.3)) && by_x(0.3).rank > 0);
        assert!(!feasible(by_x(0.96)));
        assert!(feasible(by_x(0.5)) && by_x(0.5).rank == 0);
        assert!(feasible(by_x(0.7)) && by_x(0.7).rank == 0);
        assert_eq!(by_x(0.5).evaluation.constraints, vec![0.5], "the full model's values");
        assert!(by_x(0.5).crowding.is_infinite(), "an end of its front");
    }
}
