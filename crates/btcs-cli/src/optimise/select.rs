//! Choosing among the final designs: the compromise of the feasible first front, and the
//! design with the smoothest functions near it (the reference paper's figures 10–11).

use btcs::opt::nsga2::Member;
use btcs::optimise::ScenarioProblem;

use super::*;

/// Whether a design satisfies every constraint.
pub(super) fn feasible(m: &Member) -> bool {
    m.violation == 0.0
}

/// The compromise: among the feasible first front, the design nearest to the ideal point
/// with every objective scaled to [0, 1] over that front; the least infeasible design if none
/// is feasible.
pub(super) fn compromise(opt: &Search) -> &Member {
    let all = opt.members();
    let front: Vec<&Member> = all.iter().copied().filter(|m| m.rank == 0 && feasible(m)).collect();
    if front.is_empty() {
        return all.into_iter().min_by(|a, b| a.violation.total_cmp(&b.violation)).expect("a population");
    }
    let m = front[0].minimised.len();
    let lo: Vec<f64> =
        (0..m).map(|k| front.iter().map(|p| p.minimised[k]).fold(f64::INFINITY, f64::min)).collect();
    let hi: Vec<f64> =
        (0..m).map(|k| front.iter().map(|p| p.minimised[k]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let dist = |p: &Member| -> f64 {
        (0..m)
            .map(|k| if hi[k] > lo[k] { ((p.minimised[k] - lo[k]) / (hi[k] - lo[k])).powi(2) } else { 0.0 })
            .sum()
    };
    front.into_iter().min_by(|a, b| dist(a).total_cmp(&dist(b))).expect("non-empty")
}

/// The simplest design near the compromise: among the feasible designs whose every objective
/// (minimisation form) is within `within` (a fraction) of the compromise's, the one of least
/// total variation of its knot values — a smoother, more buildable function that costs little
/// (the reference paper's figures 10–11 compare the optimum with such a simplification).
pub(super) fn simplest<'a>(
    opt: &'a Search,
    problem: &ScenarioProblem,
    chosen: &'a Member,
    within: f64,
) -> &'a Member {
    let near =
        |m: &Member| m.minimised.iter().zip(&chosen.minimised).all(|(a, c)| *a <= c + within * c.abs());
    opt.members()
        .into_iter()
        .filter(|m| feasible(m) && near(m))
        .min_by(|a, b| problem.total_variation(&a.design).total_cmp(&problem.total_variation(&b.design)))
        .filter(|m| problem.total_variation(&m.design) < problem.total_variation(&chosen.design))
        .unwrap_or(chosen)
}
