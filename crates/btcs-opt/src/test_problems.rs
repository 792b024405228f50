//! Standard multi-objective test problems, to check an optimiser plugin against published
//! fronts and against pymoo: ZDT1, ZDT2, ZDT3 (Zitzler, Deb & Thiele 2000; 30 variables in
//! [0, 1]), and the constrained BNH (Binh & Korn 1997), TNK (Tanaka 1995) and OSY (Osyczka &
//! Kundu 1995), with the same scaling of the constraints as pymoo 0.6.2
//! (`pymoo.problems.multi`; checked on sample points), so that the two can be compared.
//! Constraints are `g(x) ≤ 0`.

use crate::{Constraint, DesignVariable, Domain, Evaluation, EvaluationError, Objective, Problem, Sense};

/// Which test problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// ZDT1: convex front f₂ = 1 − √f₁.
    Zdt1,
    /// ZDT2: concave front f₂ = 1 − f₁².
    Zdt2,
    /// ZDT3: disconnected front.
    Zdt3,
    /// BNH: two variables, two constraints.
    Bnh,
    /// TNK: two variables, two nonlinear constraints, a discontinuous front.
    Tnk,
    /// OSY: six variables, six constraints.
    Osy,
}

/// A test problem with its variables, objectives and constraints.
pub struct TestProblem {
    which: Which,
    variables: Vec<DesignVariable>,
    objectives: Vec<Objective>,
    constraints: Vec<Constraint>,
}

impl TestProblem {
    /// The problem `which` (ZDT with 30 variables).
    pub fn new(which: Which) -> Self {
        let var = |i: usize, lower: f64, upper: f64| DesignVariable {
            name: format!("x{i}"),
            unit: "1".into(),
            domain: Domain::Continuous { lower, upper },
        };
        let variables = match which {
            Which::Zdt1 | Which::Zdt2 | Which::Zdt3 => (0..30).map(|i| var(i, 0.0, 1.0)).collect(),
            Which::Bnh => vec![var(0, 0.0, 5.0), var(1, 0.0, 3.0)],
            Which::Tnk => vec![var(0, 0.0, std::f64::consts::PI), var(1, 1e-30, std::f64::consts::PI)],
            Which::Osy => [(0.0, 10.0), (0.0, 10.0), (1.0, 5.0), (0.0, 6.0), (1.0, 5.0), (0.0, 10.0)]
                .iter()
                .enumerate()
                .map(|(i, &(l, u))| var(i, l, u))
                .collect(),
        };
        let objectives =
            ["f1", "f2"].iter().map(|n| Objective { name: n.to_string(), sense: Sense::Minimise }).collect();
        let constraint_count = match which {
            Which::Bnh | Which::Tnk => 2,
            Which::Osy => 6,
            _ => 0,
        };
        let constraints = (0..constraint_count)
            .map(|i| Constraint { name: format!("g{}", i + 1), limit: 0.0, lower_bound: false })
            .collect();
        Self { which, variables, objectives, constraints }
    }
}

impl Problem for TestProblem {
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
        let zdt_g = || 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
        let (objectives, constraints) = match self.which {
            Which::Zdt1 => {
                let g = zdt_g();
                (vec![x[0], g * (1.0 - (x[0] / g).sqrt())], vec![])
            }
            Which::Zdt2 => {
                let g = zdt_g();
                (vec![x[0], g * (1.0 - (x[0] / g).powi(2))], vec![])
            }
            Which::Zdt3 => {
                let g = zdt_g();
                let h = 1.0 - (x[0] / g).sqrt() - (x[0] / g) * (10.0 * std::f64::consts::PI * x[0]).sin();
                (vec![x[0], g * h], vec![])
            }
            Which::Bnh => {
                let f1 = 4.0 * x[0] * x[0] + 4.0 * x[1] * x[1];
                let f2 = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2);
                let g1 = ((x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0) / 25.0;
                let g2 = (7.7 - (x[0] - 8.0).powi(2) - (x[1] + 3.0).powi(2)) / 7.7;
                (vec![f1, f2], vec![g1, g2])
            }
            Which::Tnk => {
                let g1 = -(x[0] * x[0] + x[1] * x[1] - 1.0 - 0.1 * (16.0 * (x[0] / x[1]).atan()).cos());
                let g2 = 2.0 * ((x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2)) - 1.0;
                (vec![x[0], x[1]], vec![g1, g2])
            }
            Which::Osy => {
                let f1 = -(25.0 * (x[0] - 2.0).powi(2)
                    + (x[1] - 2.0).powi(2)
                    + (x[2] - 1.0).powi(2)
                    + (x[3] - 4.0).powi(2)
                    + (x[4] - 1.0).powi(2));
                let f2 = x.iter().map(|v| v * v).sum::<f64>();
                let g = vec![
                    -(x[0] + x[1] - 2.0) / 2.0,
                    -(6.0 - x[0] - x[1]) / 6.0,
                    -(2.0 - x[1] + x[0]) / 2.0,
                    -(2.0 - x[0] + 3.0 * x[1]) / 2.0,
                    -(4.0 - (x[2] - 3.0).powi(2) - x[3]) / 4.0,
                    -((x[4] - 3.0).powi(2) + x[5] - 4.0) / 4.0,
                ];
                (vec![f1, f2], g)
            }
        };
        Ok(Evaluation::new(objectives, constraints))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constrained_problems_agree_with_pymoo_on_sample_points() {
        // pymoo 0.6.2: get_problem(name).evaluate(x, return_values_of=["F", "G"]).
        type Case<'a> = (Which, &'a [f64], [f64; 2], &'a [f64]);
        let cases: [Case<'_>; 3] = [
            (
                Which::Osy,
                &[1.0, 2.0, 3.0, 1.0, 2.0, 3.0],
                [-39.0, 28.0],
                &[-0.5, -0.5, -0.5, -3.5, -0.75, 0.0],
            ),
            (Which::Bnh, &[1.0, 2.0], [20.0, 25.0], &[-0.2, -8.61038961]),
            (Which::Tnk, &[0.5, 1.0], [0.5, 1.0], &[-0.20780275, -0.5]),
        ];
        for (which, x, f, g) in cases {
            let e = TestProblem::new(which).evaluate(x).unwrap();
            assert!(
                e.objectives.iter().zip(f).all(|(a, b)| (a - b).abs() < 1e-9),
                "{which:?}: {:?}",
                e.objectives
            );
            assert!(
                e.constraints.iter().zip(g).all(|(a, b)| (a - b).abs() < 1e-8),
                "{which:?}: {:?}",
                e.constraints
            );
        }
    }
}
