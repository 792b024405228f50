//! A technically reasonable version of a chosen design (the reference paper's figures 10–11).
//!
//! Because the criteria are integrals over a passage, many controlling functions reach nearly
//! the same values, and the one a search returns zig-zags from knot to knot: pads graded up and
//! down every few metres, which no track builder would lay. The reference paper (Poliakov)
//! "manages the optimisation process" towards a reasonable function that costs next to nothing.
//! Here that is a one-parameter search on the chosen design:
//!
//! 1. A *smoothing path* s ∈ [0, 1] ↦ design (supplied by the problem layer, which knows which
//!    variables form one function): s = 0 is the chosen design, larger s removes more of its
//!    variation. [`tv_denoise`] gives the standard path — the total-variation (ROF) denoising of
//!    each function's knot values, whose result is piecewise constant with fewer, smaller steps
//!    as the weight grows (fewer changes of pad grade), snapped to the admissible values.
//! 2. A design on the path is *accepted* when it satisfies every constraint and each of its
//!    objectives is within a fraction `within` of the chosen design's (the rule of
//!    [`crate::select::simplest`]).
//! 3. Rounds of a fixed number of designs bracket the largest accepted s: the first round
//!    spreads its designs over (0, 1], each later one over the interval between the largest
//!    accepted s and the nearest rejected s above it. The batch size is a setting, never the
//!    thread count, so the result does not depend on how many threads or ranks evaluate it.
//! 4. The result is the accepted design of least complexity (total variation), or the chosen
//!    design when none is simpler.
//!
//! Each design costs a full evaluation (every load case), so a few rounds of a few designs is
//! the budget: 3 rounds of 4 narrow the bracket to 1/80 of the path for 12 evaluations at most.
//! The search does not claim the simplest design of all within the tolerance — only the
//! simplest it found along one good direction.

use crate::evaluator::{Done, Evaluator, scored};
use crate::nsga2::Member;
use crate::select::feasible;
use crate::{DesignVariable, Domain, Problem};

/// Settings of the search for a simpler design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplifySettings {
    /// Rounds of evaluations (each narrows the bracket).
    pub rounds: usize,
    /// Designs evaluated together in each round.
    pub per_round: usize,
    /// A design is acceptable when every objective (minimisation form) is at most the chosen
    /// design's plus this fraction of its magnitude, and every constraint holds.
    pub within: f64,
}

/// One design tried on the smoothing path.
#[derive(Debug, Clone)]
pub struct Trial {
    /// Where on the path, 0 … 1.
    pub s: f64,
    /// The design and its evaluation (a failed evaluation is infeasible).
    pub member: Member,
    /// Its complexity (e.g. total variation of the knot values).
    pub complexity: f64,
    /// Feasible and within the tolerance of the chosen design.
    pub accepted: bool,
    /// Why it could not be evaluated, if it could not.
    pub failure: Option<String>,
}

/// What the search found.
#[derive(Debug, Clone)]
pub struct Simplified {
    /// Every design evaluated, in the order tried (a design the path repeats is evaluated once,
    /// at its first s).
    pub trials: Vec<Trial>,
    /// The accepted trial of least complexity, if it is simpler than the chosen design.
    pub best: Option<usize>,
}

/// Whether `m` is feasible and every objective is within `within` of `chosen`'s.
pub fn acceptable(m: &Member, chosen: &Member, within: f64) -> bool {
    feasible(m) && m.minimised.iter().zip(&chosen.minimised).all(|(a, c)| *a <= c + within * c.abs())
}

/// Searches the path `path` from `chosen` (an evaluated design of `problem`, s = 0) for the
/// simplest acceptable design, evaluating through `evaluator`; `complexity` measures a design.
pub fn simplify(
    problem: &dyn Problem,
    evaluator: &dyn Evaluator,
    chosen: &Member,
    path: &dyn Fn(f64) -> Vec<f64>,
    complexity: &dyn Fn(&[f64]) -> f64,
    settings: SimplifySettings,
    done: Done,
) -> Simplified {
    let mut trials: Vec<Trial> = Vec::new();
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    let n = settings.per_round.max(1);
    let mut lo = 0.0;
    for round in 0..settings.rounds {
        // The nearest rejected s above the largest accepted one (none while s = 1 is untried,
        // or once it is accepted).
        let rejected_above =
            trials.iter().filter(|t| !t.accepted && t.s > lo).map(|t| t.s).fold(f64::NAN, f64::min);
        let points: Vec<f64> = if rejected_above.is_nan() {
            if round > 0 {
                break; // s = 1 was accepted: nothing smoother on this path.
            }
            (1..=n).map(|i| i as f64 / n as f64).collect()
        } else {
            let hi = rejected_above;
            (1..=n).map(|i| lo + (hi - lo) * i as f64 / (n + 1) as f64).collect()
        };
        // Designs the path gives again (snapping to catalogue values makes plateaus) are not
        // evaluated again.
        let mut fresh: Vec<(f64, Vec<f64>)> = Vec::new();
        for s in points {
            let d = path(s);
            let known = same(&d, &chosen.design)
                || trials.iter().any(|t| same(&t.member.design, &d))
                || fresh.iter().any(|(_, f)| same(f, &d));
            if !known {
                fresh.push((s, d));
            }
        }
        if fresh.is_empty() {
            break;
        }
        let designs: Vec<Vec<f64>> = fresh.iter().map(|(_, d)| d.clone()).collect();
        let outcomes = evaluator.evaluate(problem, &designs, done);
        let failures: Vec<Option<String>> =
            outcomes.iter().map(|o| o.as_ref().err().map(|e| e.0.clone())).collect();
        for (((s, design), evaluation), failure) in
            fresh.into_iter().zip(scored(problem, outcomes)).zip(failures)
        {
            let genes = genes_of(problem.variables(), &design);
            let member = Member::new(problem, genes, design, evaluation);
            let accepted = failure.is_none() && acceptable(&member, chosen, settings.within);
            let complexity = complexity(&member.design);
            trials.push(Trial { s, member, complexity, accepted, failure });
        }
        lo = trials.iter().filter(|t| t.accepted).map(|t| t.s).fold(lo, f64::max);
    }
    let reference = complexity(&chosen.design);
    let best = trials
        .iter()
        .enumerate()
        .filter(|(_, t)| t.accepted && t.complexity < reference)
        .min_by(|(_, a), (_, b)| a.complexity.total_cmp(&b.complexity).then(b.s.total_cmp(&a.s)))
        .map(|(i, _)| i);
    Simplified { trials, best }
}

/// A design's search coordinates: a catalogue value's index, other values as they are.
fn genes_of(variables: &[DesignVariable], design: &[f64]) -> Vec<f64> {
    variables
        .iter()
        .zip(design)
        .map(|(v, &x)| match &v.domain {
            Domain::Catalogue { values } => values.iter().position(|&c| c == x).map_or(x, |i| i as f64),
            _ => x,
        })
        .collect()
}

/// Total-variation denoising of a sequence (Rudin–Osher–Fatemi in one dimension):
///
/// u = argmin ½ Σᵢ (uᵢ − vᵢ)² + λ Σᵢ |uᵢ₊₁ − uᵢ|, with uᵢ = vᵢ where `fixed[i]`.
///
/// The result is piecewise constant: as λ grows its steps shrink and merge, and its total
/// variation never grows (for λ ≥ ‖cumulative sums of v − v̄‖∞ and nothing fixed, every
/// value is the mean). Solved on the dual, min ½ pᵀ D C Dᵀ p − pᵀ D v over |pⱼ| ≤ λ (D the
/// difference operator, C the identity with zeros at the fixed entries; u = v − C Dᵀ p), a
/// strictly convex quadratic on a box with a tridiagonal matrix, by cyclic coordinate descent
/// (Gauss–Seidel with projection) until no dual value moves by more than 1e-14 λ — exact to
/// round-off for the knot counts of a controlling function (tens to a few hundred).
pub fn tv_denoise(values: &[f64], fixed: &[bool], lambda: f64) -> Vec<f64> {
    let n = values.len();
    // λ ≤ 0 or NaN: nothing to smooth.
    if n < 2 || lambda.is_nan() || lambda <= 0.0 {
        return values.to_vec();
    }
    // A value without a flag is free.
    let c: Vec<f64> = (0..n).map(|i| if fixed.get(i) == Some(&true) { 0.0 } else { 1.0 }).collect();
    let dv: Vec<f64> = values.windows(2).map(|w| w[1] - w[0]).collect();
    // Row j of A = D C Dᵀ: A_jj = c_j + c_{j+1}, A_{j,j±1} = −c (the shared value's weight).
    let mut p = vec![0.0; n - 1];
    let tolerance = 1e-14 * lambda;
    for _ in 0..1_000_000 {
        let mut moved: f64 = 0.0;
        for j in 0..n - 1 {
            let diagonal = c[j] + c[j + 1];
            if diagonal == 0.0 {
                continue; // both ends fixed: this difference is not free.
            }
            let mut r = dv[j];
            if j > 0 {
                r += c[j] * p[j - 1];
            }
            if j + 2 < n {
                r += c[j + 1] * p[j + 1];
            }
            let new = (r / diagonal).clamp(-lambda, lambda);
            moved = moved.max((new - p[j]).abs());
            p[j] = new;
        }
        if moved <= tolerance {
            break;
        }
    }
    // u = v − C Dᵀ p, with (Dᵀ p)ᵢ = p_{i−1} − p_i.
    (0..n)
        .map(|i| {
            let left = if i > 0 { p[i - 1] } else { 0.0 };
            let right = if i + 1 < n { p[i] } else { 0.0 };
            values[i] - c[i] * (left - right)
        })
        .collect()
}

/// The weight λ beyond which [`tv_denoise`] with nothing fixed makes `values` constant: the
/// largest magnitude of the cumulative sums of the deviations from the mean. A scale for the
/// path s ↦ λ = s · this.
pub fn tv_flattening_weight(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let mut sum = 0.0;
    let mut largest: f64 = 0.0;
    for v in &values[..values.len() - 1] {
        sum += v - mean;
        largest = largest.max(sum.abs());
    }
    largest
}

/// Σ|uᵢ₊₁ − uᵢ|.
pub fn total_variation(values: &[f64]) -> f64 {
    values.windows(2).map(|w| (w[1] - w[0]).abs()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluator::Threads;
    use crate::{Constraint, Evaluation, EvaluationError, Objective, Sense};

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn denoising_matches_its_closed_forms() {
        // Two values: u = (λ, 1 − λ) until they meet at ½.
        assert!(close(&tv_denoise(&[0.0, 1.0], &[false, false], 0.2), &[0.2, 0.8], 1e-14));
        assert!(close(&tv_denoise(&[0.0, 1.0], &[false, false], 0.7), &[0.5, 0.5], 1e-14));
        // A step of two on two: each side moves by λ/2 (its dual value spread over two).
        let u = tv_denoise(&[0.0, 0.0, 1.0, 1.0], &[false; 4], 0.4);
        assert!(close(&u, &[0.2, 0.2, 0.8, 0.8], 1e-13), "{u:?}");
        // A dip between two fixed ends: ½(u − 0.3)² + 2λ|1 − u| gives u = 0.3 + 2λ up to 1.
        let u = tv_denoise(&[1.0, 0.3, 1.0], &[true, false, true], 0.1);
        assert!(close(&u, &[1.0, 0.5, 1.0], 1e-14), "{u:?}");
        let u = tv_denoise(&[1.0, 0.3, 1.0], &[true, false, true], 0.5);
        assert!(close(&u, &[1.0, 1.0, 1.0], 1e-14), "{u:?}");
        // λ = 0 and nothing to smooth: unchanged.
        assert_eq!(tv_denoise(&[3.0, 1.0], &[false, false], 0.0), vec![3.0, 1.0]);
        assert_eq!(tv_denoise(&[3.0], &[false], 1.0), vec![3.0]);
    }

    /// A zig-zag of 23 values, its ends fixed at 1 (a γ(x) of the full study's shape).
    fn zigzag() -> (Vec<f64>, Vec<bool>) {
        let v: Vec<f64> = (0..23)
            .map(|i| if i == 0 || i == 22 { 1.0 } else { 0.5 + 0.3 * ((i * 7 % 5) as f64 / 4.0) })
            .collect();
        let mut fixed = vec![false; 23];
        fixed[0] = true;
        fixed[22] = true;
        (v, fixed)
    }

    #[test]
    fn denoising_is_optimal_and_its_variation_falls_with_the_weight() {
        let (v, fixed) = zigzag();
        let objective = |u: &[f64], lambda: f64| {
            0.5 * u.iter().zip(&v).map(|(a, b)| (a - b).powi(2)).sum::<f64>() + lambda * total_variation(u)
        };
        let mut last = total_variation(&v);
        for lambda in [0.01, 0.03, 0.1, 0.3, 1.0, 3.0] {
            let u = tv_denoise(&v, &fixed, lambda);
            assert!(u[0] == 1.0 && u[22] == 1.0, "the fixed ends stay");
            // No single-value or pair move of the free values lowers the objective (convex:
            // a local minimum of this kind, together with the dual's exactness, is global).
            let f = objective(&u, lambda);
            for i in 1..22 {
                for h in [1e-6, -1e-6] {
                    let mut w = u.clone();
                    w[i] += h;
                    assert!(objective(&w, lambda) >= f - 1e-15, "λ {lambda}, value {i}, step {h}");
                    if i < 21 {
                        w[i + 1] += h;
                        assert!(objective(&w, lambda) >= f - 1e-15, "λ {lambda}, pair {i}");
                    }
                }
            }
            let tv = total_variation(&u);
            assert!(tv <= last + 1e-12, "λ {lambda}: {tv} after {last}");
            last = tv;
        }
        // Large enough, the whole sequence sits at the fixed ends' value.
        assert!(close(&tv_denoise(&v, &fixed, 10.0), &[1.0; 23], 1e-12));
        // Free ends: the weight that flattens everything to the mean.
        let free = vec![false; 23];
        let lambda = tv_flattening_weight(&v);
        let mean = v.iter().sum::<f64>() / 23.0;
        assert!(close(&tv_denoise(&v, &free, lambda * 1.0001), &[mean; 23], 1e-12));
        assert!(total_variation(&tv_denoise(&v, &free, lambda * 0.9)) > 1e-6);
    }

    /// f₁ = Σ(xᵢ − tᵢ)² against a zig-zag target, f₂ = Σxᵢ², and x₀ ≥ `limit`: smoothing the
    /// target costs f₁, the tolerance decides how much.
    struct Fit {
        target: Vec<f64>,
        variables: Vec<DesignVariable>,
        objectives: Vec<Objective>,
        constraints: Vec<Constraint>,
    }

    impl Fit {
        fn new(limit: f64) -> Self {
            let target = vec![1.0, 0.2, 0.9, 0.3, 0.8];
            let variables = (0..5)
                .map(|i| DesignVariable {
                    name: format!("x[{i}]"),
                    unit: String::new(),
                    domain: Domain::Continuous { lower: 0.0, upper: 2.0 },
                })
                .collect();
            Self {
                target,
                variables,
                objectives: vec![
                    Objective { name: "f1".into(), sense: Sense::Minimise },
                    Objective { name: "f2".into(), sense: Sense::Minimise },
                ],
                constraints: vec![Constraint { name: "x0".into(), limit, lower_bound: true }],
            }
        }
    }

    impl Problem for Fit {
        fn variables(&self) -> &[DesignVariable] {
            &self.variables
        }
        fn objectives(&self) -> &[Objective] {
            &self.objectives
        }
        fn constraints(&self) -> &[Constraint] {
            &self.constraints
        }
        fn evaluate(&self, x: &[f64]) -> Result<Evaluation, EvaluationError> {
            if x[1] > 1.9 {
                return Err(EvaluationError("x₁ too large".into()));
            }
            let f1 = 1.0 + x.iter().zip(&self.target).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
            let f2 = x.iter().map(|a| a * a).sum::<f64>();
            Ok(Evaluation::new(vec![f1, f2], vec![x[0]]))
        }
    }

    fn chosen(p: &Fit) -> Member {
        let e = p.evaluate(&p.target).unwrap();
        Member::new(p, p.target.clone(), p.target.clone(), e)
    }

    #[test]
    fn the_simplest_acceptable_design_on_the_path_is_found() {
        let p = Fit::new(0.0);
        let chosen = chosen(&p);
        let free = vec![false; 5];
        let scale = tv_flattening_weight(&p.target);
        let path = |s: f64| tv_denoise(&p.target, &free, s * scale);
        let settings = SimplifySettings { rounds: 3, per_round: 4, within: 0.1 };
        let found = simplify(&p, &Threads, &chosen, &path, &|d| total_variation(d), settings, &|_, _| {});
        let best = &found.trials[found.best.expect("a simpler design")];
        assert!(best.accepted && best.complexity < total_variation(&p.target));
        // Accepted designs cost at most 10 % in f₁ (f₂ falls as the values gather to the mean).
        assert!(best.member.minimised[0] <= 1.1 * chosen.minimised[0]);
        // The bracket: 4 designs over (0, 1], then 4 inside the bracket twice (no repeats here).
        assert_eq!(found.trials.len(), 12);
        // The best is the accepted trial of largest s on this monotone path, and no rejected
        // trial lies below it.
        let largest = found.trials.iter().filter(|t| t.accepted).map(|t| t.s).fold(0.0, f64::max);
        assert_eq!(best.s, largest);
        assert!(found.trials.iter().all(|t| t.accepted || t.s > best.s));
        // Within 1 %, f₁ = 1 + ‖u − t‖² limits s more tightly than within 10 %.
        let tight = SimplifySettings { within: 0.01, ..settings };
        let found_tight = simplify(&p, &Threads, &chosen, &path, &|d| total_variation(d), tight, &|_, _| {});
        let s_tight = found_tight.best.map_or(0.0, |i| found_tight.trials[i].s);
        assert!(s_tight < best.s, "{s_tight} against {}", best.s);
    }

    #[test]
    fn infeasible_or_failed_designs_are_never_chosen() {
        // The constraint x₀ ≥ 0.95 rules out any move of x₀ = 1 below 0.95.
        let p = Fit::new(0.95);
        let chosen = chosen(&p);
        let free = vec![false; 5];
        let scale = tv_flattening_weight(&p.target);
        let path = |s: f64| tv_denoise(&p.target, &free, s * scale);
        let settings = SimplifySettings { rounds: 3, per_round: 2, within: 1.0 };
        let found = simplify(&p, &Threads, &chosen, &path, &|d| total_variation(d), settings, &|_, _| {});
        for t in &found.trials {
            assert_eq!(t.accepted, t.member.design[0] >= 0.95, "s {}", t.s);
        }
        if let Some(i) = found.best {
            assert!(found.trials[i].member.design[0] >= 0.95);
        }
        // A path into designs that fail: recorded with the reason, rejected.
        let failing = |s: f64| vec![1.0, 0.2 + 2.0 * s, 0.9, 0.3, 0.8];
        let found = simplify(&Fit::new(0.0), &Threads, &chosen, &failing, &|d| d[1], settings, &|_, _| {});
        assert!(found.trials.iter().any(|t| t.failure.is_some() && !t.accepted));
        // Nothing simpler than the chosen design (its complexity x₁ only grows): no best.
        assert!(found.best.is_none());
    }

    #[test]
    fn a_path_that_repeats_itself_is_evaluated_once_per_design() {
        let p = Fit::new(0.0);
        let chosen = chosen(&p);
        // Snapped to halves, the path is a few distinct designs: s = 0.75 and s = 1 both give
        // every value 0.5.
        let step = |s: f64| -> Vec<f64> {
            p.target.iter().map(|t| ((t + s * (0.64 - t)) * 2.0).round() / 2.0).collect()
        };
        let settings = SimplifySettings { rounds: 4, per_round: 4, within: 1.0 };
        let found = simplify(&p, &Threads, &chosen, &step, &|d| total_variation(d), settings, &|_, _| {});
        for (i, a) in found.trials.iter().enumerate() {
            for b in &found.trials[i + 1..] {
                assert_ne!(a.member.design, b.member.design);
            }
        }
        assert_eq!(found.trials.iter().map(|t| t.s).collect::<Vec<_>>(), vec![0.25, 0.5, 0.75]);
        // With a tolerance of 100 % the flat design is accepted in the first round, at the
        // first s that gives it, and the search ends there.
        let best = &found.trials[found.best.unwrap()];
        assert_eq!((best.s, best.complexity), (0.75, 0.0));
    }
}
