//! Choosing among the designs of a final population: the compromise of the feasible first
//! front, the simplest design near it (the reference paper's figures 10–11) and the
//! hypervolume reference point of a study.

use crate::nsga2::Member;

/// Whether a design satisfies every constraint.
pub fn feasible(m: &Member) -> bool {
    m.violation == 0.0
}

/// The compromise: among the feasible first front, the design nearest to the ideal point
/// with every objective scaled to [0, 1] over that front; the least infeasible design if none
/// is feasible; `None` for an empty population. Ties go to the earlier member.
pub fn compromise<'a>(members: &[&'a Member]) -> Option<&'a Member> {
    let front: Vec<&Member> = members.iter().copied().filter(|m| m.rank == 0 && feasible(m)).collect();
    if front.is_empty() {
        return members.iter().copied().min_by(|a, b| a.violation.total_cmp(&b.violation));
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
    front.into_iter().min_by(|a, b| dist(a).total_cmp(&dist(b)))
}

/// The simplest design near `chosen`: among the feasible members whose every objective
/// (minimisation form) is within `within` (a fraction) of `chosen`'s, the one of least
/// `complexity` of its design (e.g. the total variation of a controlling function's knot
/// values) — a smoother, more buildable design that costs little. `chosen` itself when no
/// such design is simpler.
pub fn simplest<'a>(
    members: &[&'a Member],
    chosen: &'a Member,
    within: f64,
    complexity: &dyn Fn(&[f64]) -> f64,
) -> &'a Member {
    let near =
        |m: &Member| m.minimised.iter().zip(&chosen.minimised).all(|(a, c)| *a <= c + within * c.abs());
    members
        .iter()
        .copied()
        .filter(|m| feasible(m) && near(m))
        .min_by(|a, b| complexity(&a.design).total_cmp(&complexity(&b.design)))
        .filter(|m| complexity(&m.design) < complexity(&chosen.design))
        .unwrap_or(chosen)
}

/// The hypervolume reference point of a study (minimisation form), fixed from its initial
/// population: in each objective the worst finite value, 10 % of the population's spread
/// beyond it (at least 0.1 % of its size, or 1e-12), so that every initial design but the
/// worst contributes. An objective with no finite value in the population gives NaN (no
/// hypervolume is then defined).
pub fn reference_point(members: &[&Member], objectives: usize) -> Vec<f64> {
    (0..objectives)
        .map(|k| {
            let (lo, hi) = members
                .iter()
                .map(|m| m.minimised[k])
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            hi + 0.1 * (hi - lo).max(hi.abs() * 1e-3).max(1e-12)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Evaluation;

    fn member(minimised: [f64; 2], violation: f64, rank: usize, design: f64) -> Member {
        Member {
            genes: vec![design],
            design: vec![design],
            evaluation: Evaluation::new(minimised.to_vec(), vec![]),
            minimised: minimised.to_vec(),
            violation,
            rank,
            crowding: 0.0,
        }
    }

    #[test]
    fn the_compromise_is_nearest_to_the_scaled_ideal_point() {
        // Front (0, 10), (4, 4), (10, 0): scaled to [0, 1]² the ideal is (0, 0); (4, 4) is at
        // 0.4² + 0.4² = 0.32, the ends at 1. A dominated feasible design and an infeasible one
        // nearer the ideal are not candidates.
        let pop = [
            member([0.0, 10.0], 0.0, 0, 1.0),
            member([4.0, 4.0], 0.0, 0, 2.0),
            member([10.0, 0.0], 0.0, 0, 3.0),
            member([5.0, 5.0], 0.0, 1, 4.0),
            member([1.0, 1.0], 2.0, 0, 5.0),
        ];
        let refs: Vec<&Member> = pop.iter().collect();
        assert_eq!(compromise(&refs).unwrap().design, vec![2.0]);
        // No feasible design: the least infeasible.
        let bad = [member([0.0, 0.0], 3.0, 0, 1.0), member([9.0, 9.0], 0.5, 1, 2.0)];
        let refs: Vec<&Member> = bad.iter().collect();
        assert_eq!(compromise(&refs).unwrap().design, vec![2.0]);
        assert!(compromise(&[]).is_none());
    }

    #[test]
    fn the_simplest_design_is_near_the_compromise_and_less_complex() {
        let pop = [
            member([4.0, 4.0], 0.0, 0, 10.0),  // the compromise, complexity 10
            member([4.05, 4.0], 0.0, 1, 3.0),  // within 2 %: simpler
            member([4.02, 4.01], 0.0, 1, 1.0), // within 2 %, simplest
            member([4.5, 4.0], 0.0, 1, 0.5),   // simpler still but 12.5 % worse
            member([4.0, 4.0], 1.0, 0, 0.1),   // infeasible
        ];
        let refs: Vec<&Member> = pop.iter().collect();
        let c = |d: &[f64]| d[0];
        assert_eq!(simplest(&refs, &pop[0], 0.02, &c).design, vec![1.0]);
        // Nothing simpler within 0.1 %: the compromise itself.
        assert!(std::ptr::eq(simplest(&refs, &pop[0], 0.001, &c), &pop[0]));
    }

    #[test]
    fn the_reference_point_lies_a_tenth_of_the_spread_beyond_the_worst() {
        let pop = [member([1.0, 20.0], 0.0, 0, 0.0), member([3.0, f64::INFINITY], 0.0, 0, 0.0)];
        let refs: Vec<&Member> = pop.iter().collect();
        // Objective 1: spread 2 → 3.2; objective 2: one finite value, spread 0 → 0.1 % of 20.
        let r = reference_point(&refs, 2);
        assert!((r[0] - 3.2).abs() < 1e-15 && (r[1] - 20.002).abs() < 1e-12, "{r:?}");
    }
}
