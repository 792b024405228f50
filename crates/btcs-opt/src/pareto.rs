//! Pareto dominance with constraints, non-dominated sorting, crowding distance and the
//! hypervolume indicator.
//!
//! Objectives here are in *minimisation form* (a maximised objective is negated before it gets
//! here). Deb's constrained domination (Deb, Pratap, Agarwal & Meyarivan 2002, §VI): a feasible
//! design dominates every infeasible one; of two infeasible designs the one with the smaller
//! total violation dominates; two feasible designs compare by Pareto dominance.

/// A point of the search: minimisation-form objectives and total constraint violation.
pub trait Scored {
    /// Objectives to minimise.
    fn objectives(&self) -> &[f64];
    /// Total constraint violation (0 = feasible).
    fn violation(&self) -> f64;
}

/// `true` when `a` Pareto-dominates `b`: no worse in every objective, better in one.
pub fn pareto_dominates(a: &[f64], b: &[f64]) -> bool {
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        better |= x < y;
    }
    better
}

/// Deb's constrained domination.
pub fn constrained_dominates(a: &dyn Scored, b: &dyn Scored) -> bool {
    match (a.violation() == 0.0, b.violation() == 0.0) {
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.violation() < b.violation(),
        (true, true) => pareto_dominates(a.objectives(), b.objectives()),
    }
}

/// Fast non-dominated sorting under constrained domination: the fronts as index lists, best
/// first (Deb et al. 2002, §III-A). O(M N²).
pub fn non_dominated_fronts<T: Scored>(points: &[T]) -> Vec<Vec<usize>> {
    let n = points.len();
    let mut dominated_by: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut count = vec![0usize; n];
    for i in 0..n {
        for j in i + 1..n {
            if constrained_dominates(&points[i], &points[j]) {
                dominated_by[i].push(j);
                count[j] += 1;
            } else if constrained_dominates(&points[j], &points[i]) {
                dominated_by[j].push(i);
                count[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| count[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominated_by[i] {
                count[j] -= 1;
                if count[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// Crowding distance of each member of `front` (same order): the normalised perimeter of the
/// cuboid spanned by its neighbours in every objective; the extremes get ∞.
pub fn crowding_distance<T: Scored>(points: &[T], front: &[usize]) -> Vec<f64> {
    let n = front.len();
    let mut d = vec![0.0; n];
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let m = points[front[0]].objectives().len();
    let mut order: Vec<usize> = (0..n).collect();
    for k in 0..m {
        let f = |i: usize| points[front[i]].objectives()[k];
        // Ties broken by position so the order (and the result) is deterministic.
        order.sort_by(|&a, &b| f(a).total_cmp(&f(b)).then(a.cmp(&b)));
        let (lo, hi) = (f(order[0]), f(order[n - 1]));
        d[order[0]] = f64::INFINITY;
        d[order[n - 1]] = f64::INFINITY;
        if hi > lo {
            for w in 1..n - 1 {
                d[order[w]] += (f(order[w + 1]) - f(order[w - 1])) / (hi - lo);
            }
        }
    }
    d
}

/// Hypervolume dominated by `points` (minimisation) up to `reference`, exact, for any number
/// of objectives; points not strictly dominating the reference are ignored. Two objectives by
/// a sweep; more by slicing (While et al.'s HSO, 2006): sorted by the first objective, each
/// slab between consecutive first-objective values holds the (d−1)-dimensional hypervolume of
/// the points before it. Exponential in the objective count, fine for the few objectives and
/// the population-sized fronts it is used on. `None` for fewer than two objectives or points
/// of another length.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> Option<f64> {
    let d = reference.len();
    if d < 2 || points.iter().any(|x| x.len() != d) {
        return None;
    }
    let inside: Vec<&[f64]> =
        points.iter().filter(|x| x.iter().zip(reference).all(|(a, r)| a < r)).map(|x| x.as_slice()).collect();
    Some(slice_volume(inside, reference))
}

fn slice_volume(mut p: Vec<&[f64]>, reference: &[f64]) -> f64 {
    if p.is_empty() {
        return 0.0;
    }
    // By the first objective (the slicing order); ties by the second, so that the 2-D sweep
    // meets the better of two points with equal f1 first.
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    if reference.len() == 2 {
        // Sweep in f1: each point improving f2 adds the strip up to the next such point.
        let mut volume = 0.0;
        let mut front: Vec<(f64, f64)> = Vec::new();
        for x in &p {
            if front.last().is_none_or(|l| x[1] < l.1) {
                front.push((x[0], x[1]));
            }
        }
        for (i, &(f1, f2)) in front.iter().enumerate() {
            let right = front.get(i + 1).map_or(reference[0], |q| q.0);
            volume += (right - f1) * (reference[1] - f2);
        }
        return volume;
    }
    let mut volume = 0.0;
    for i in 0..p.len() {
        let right = p.get(i + 1).map_or(reference[0], |q| q[0]);
        if right > p[i][0] {
            let slab: Vec<&[f64]> = p[..=i].iter().map(|x| &x[1..]).collect();
            volume += (right - p[i][0]) * slice_volume(slab, &reference[1..]);
        }
    }
    volume
}

#[cfg(test)]
mod tests {
    use super::*;

    struct P(Vec<f64>, f64);
    impl Scored for P {
        fn objectives(&self) -> &[f64] {
            &self.0
        }
        fn violation(&self) -> f64 {
            self.1
        }
    }

    #[test]
    fn fronts_crowding_and_hypervolume_of_a_small_set() {
        let pts = vec![
            P(vec![1.0, 4.0], 0.0),
            P(vec![2.0, 2.0], 0.0),
            P(vec![4.0, 1.0], 0.0),
            P(vec![3.0, 3.0], 0.0),
            P(vec![0.0, 0.0], 1.0), // infeasible: behind every feasible design
            P(vec![0.0, 0.0], 2.0),
        ];
        let f = non_dominated_fronts(&pts);
        assert_eq!(f, vec![vec![0, 1, 2], vec![3], vec![4], vec![5]]);
        let c = crowding_distance(&pts, &f[0]);
        assert!(c[0].is_infinite() && c[2].is_infinite() && (c[1] - 2.0).abs() < 1e-12);
        let hv = hypervolume(&[vec![1.0, 4.0], vec![2.0, 2.0], vec![4.0, 1.0], vec![3.0, 3.0]], &[5.0, 5.0]);
        // Strips: [1,2)×(5−4) + [2,4)×(5−2) + [4,5)×(5−1) = 1 + 6 + 4.
        assert_eq!(hv, Some(11.0));
    }

    #[test]
    fn hypervolume_in_three_objectives() {
        let r = [1.0, 1.0, 1.0];
        // One point: a box.
        assert_eq!(hypervolume(&[vec![0.5, 0.5, 0.5]], &r), Some(0.125));
        // Two overlapping boxes, by inclusion–exclusion |A| + |B| − |A ∩ B|: A = [0,1)×[.5,1)×[.5,1)
        // from (0, .5, .5), B = [.5,1)×[0,1)×[0,1) from (.5, 0, 0), A ∩ B = [.5,1)×[.5,1)×[.5,1):
        // 0.25 + 0.5 − 0.125.
        let hv = hypervolume(&[vec![0.0, 0.5, 0.5], vec![0.5, 0.0, 0.0]], &r).unwrap();
        assert!((hv - 0.625).abs() < 1e-15, "{hv}");
        // A dominated point adds nothing; one outside the reference is ignored.
        let same = hypervolume(
            &[vec![0.0, 0.5, 0.5], vec![0.5, 0.0, 0.0], vec![0.6, 0.6, 0.6], vec![0.1, 2.0, 0.0]],
            &r,
        );
        assert_eq!(same, Some(hv));
        // A three-point staircase:
        let hv = hypervolume(&[vec![0.0, 0.0, 0.5], vec![0.0, 0.5, 0.0], vec![0.5, 0.0, 0.0]], &r).unwrap();
        // Union of three boxes of 0.5 each; pairwise intersections 0.25 each; triple 0.125.
        assert!((hv - (1.5 - 0.75 + 0.125)).abs() < 1e-15, "{hv}");
    }
}
