//! A scenario's optimisation study (`[optimise]`) as a [`btcs_opt::Problem`]: the design
//! vector is the knot values of the chosen controlling functions, an evaluation runs the
//! scenario once per load case, the objectives are criteria aggregated over the cases (worst
//! case by default), and every criterion with limits is a constraint required in every case.
//!
//! The reference paper's point is kept: objectives are never summed into one goal; the optimiser sees
//! them side by side and returns the compromise set. `total-variation` (Σ|vₖ₊₁ − vₖ| over the
//! design variables of each function) is available as an objective to prefer technically
//! reasonable, smooth functions; a `catalogue` on a control restricts its values to graded,
//! mass-produced parts.

use btcs_model::controls::ControlFunction;
use btcs_opt::{Constraint, DesignVariable, Domain, Evaluation, EvaluationError, Objective, Problem, Sense};

use crate::scenario::Scenario;
use crate::study::parse_variable;
pub use crate::study::{
    Aggregate, Algorithm, LoadCase, ObjectiveSpec, OptimiseSpec, SenseSpec, StudyContext, TOTAL_VARIATION,
};

/// A scenario bound to its study.
pub struct ScenarioProblem {
    base: Scenario,
    spec: OptimiseSpec,
    variables: Vec<DesignVariable>,
    /// Per variable: (function, knot index).
    slots: Vec<(ControlFunction, usize)>,
    objectives: Vec<Objective>,
    constraints: Vec<Constraint>,
}

impl ScenarioProblem {
    /// Binds `scenario` to `spec` (validate first).
    pub fn new(scenario: &Scenario, spec: &OptimiseSpec) -> Self {
        let mut variables = Vec::new();
        let mut slots = Vec::new();
        for entry in &spec.variables {
            // The study was validated: every entry names a function the scenario sets.
            let Ok((name, knots)) = parse_variable(entry) else { continue };
            let Some(function) = ControlFunction::from_key(&name) else { continue };
            if let Some(c) = scenario.controls.get(function) {
                let domain = match &c.catalogue {
                    Some(values) => {
                        let mut v = values.clone();
                        v.sort_by(f64::total_cmp);
                        Domain::Catalogue { values: v }
                    }
                    None => {
                        Domain::Continuous { lower: c.lower.unwrap_or(0.0), upper: c.upper.unwrap_or(1.0) }
                    }
                };
                for k in knots.unwrap_or_else(|| (0..c.values.len()).collect()) {
                    variables.push(DesignVariable {
                        name: format!("{function}[{k}]"),
                        unit: function.unit().into(),
                        domain: domain.clone(),
                    });
                    slots.push((function, k));
                }
            }
        }
        let objectives = spec
            .objectives
            .iter()
            .map(|o| Objective {
                name: o.criterion.clone(),
                sense: if o.sense == SenseSpec::Maximise { Sense::Maximise } else { Sense::Minimise },
            })
            .collect();
        let mut constraints = Vec::new();
        for c in &scenario.criteria {
            let l = c.limits();
            if let Some(lo) = l.lower {
                constraints.push(Constraint { name: c.name(), limit: lo, lower_bound: true });
            }
            if let Some(hi) = l.upper {
                constraints.push(Constraint { name: c.name(), limit: hi, lower_bound: false });
            }
        }
        Self { base: scenario.clone(), spec: spec.clone(), variables, slots, objectives, constraints }
    }

    /// The design vector of a scenario's controlling functions (the design as written).
    pub fn design_of(&self, scenario: &Scenario) -> Vec<f64> {
        self.slots
            .iter()
            .map(|&(function, k)| scenario.controls.get(function).map_or(f64::NAN, |c| c.values[k]))
            .collect()
    }

    /// The scenario with the controlling functions of `design`.
    pub fn scenario_for(&self, design: &[f64]) -> Scenario {
        let mut s = self.base.clone();
        for (&(function, k), &x) in self.slots.iter().zip(design) {
            if let Some(c) = s.controls.slot(function) {
                c.values[k] = x;
            }
        }
        s
    }

    /// The load cases' scenarios for `design`, with their names.
    pub fn cases_for(&self, design: &[f64]) -> Vec<(String, Scenario)> {
        let s = self.scenario_for(design);
        if self.spec.cases.is_empty() {
            return vec![("case1".into(), s)];
        }
        apply_cases(&s, &self.spec.cases, "case")
    }

    /// The load cases that differ from the scenario as written (a case that replaces nothing
    /// is the scenario itself), for `design`.
    pub fn distinct_cases_for(&self, design: &[f64]) -> Vec<(String, Scenario)> {
        if self.spec.cases.is_empty() {
            return Vec::new();
        }
        let replaces =
            self.spec.cases.iter().map(|c| c.train.is_some() || c.speed.is_some() || c.seed.is_some());
        self.cases_for(design).into_iter().zip(replaces).filter_map(|(case, r)| r.then_some(case)).collect()
    }

    /// The check cases' scenarios for `design` (see [`OptimiseSpec::checks`]).
    pub fn checks_for(&self, design: &[f64]) -> Vec<(String, Scenario)> {
        apply_cases(&self.scenario_for(design), &self.spec.checks, "check")
    }

    /// Σ|vₖ₊₁ − vₖ| over each optimised function's knot values with `design` applied.
    pub fn total_variation(&self, design: &[f64]) -> f64 {
        // Over every knot of each optimised function, the fixed ones included.
        let controls = self.scenario_for(design).controls;
        let mut functions: Vec<ControlFunction> = self.slots.iter().map(|&(f, _)| f).collect();
        functions.dedup();
        functions
            .into_iter()
            .filter_map(|f| controls.get(f))
            .map(|c| c.values.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>())
            .sum()
    }
}

impl Problem for ScenarioProblem {
    fn variables(&self) -> &[DesignVariable] {
        &self.variables
    }
    fn objectives(&self) -> &[Objective] {
        &self.objectives
    }
    fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }
    fn evaluate(&self, design: &[f64]) -> Result<Evaluation, EvaluationError> {
        let mut per_case: Vec<Vec<crate::pipeline::CriterionValue>> = Vec::new();
        for (name, s) in self.cases_for(design) {
            let o = crate::simulate(&s).map_err(|e| EvaluationError(format!("{name}: {e}")))?;
            per_case.push(o.criteria);
        }
        let value = |case: &[crate::pipeline::CriterionValue], name: &str| {
            case.iter().find(|c| c.name == name).map_or(f64::NAN, |c| c.value)
        };
        let objectives = self
            .objectives
            .iter()
            .map(|o| {
                if o.name == TOTAL_VARIATION {
                    return self.total_variation(design);
                }
                let vals = per_case.iter().map(|c| value(c, &o.name));
                match (self.spec.aggregate, o.sense) {
                    (Aggregate::Mean, _) => vals.sum::<f64>() / per_case.len() as f64,
                    (Aggregate::Worst, Sense::Minimise) => vals.fold(f64::NEG_INFINITY, f64::max),
                    (Aggregate::Worst, Sense::Maximise) => vals.fold(f64::INFINITY, f64::min),
                }
            })
            .collect();
        // Constraints hold in every case: the worst value over the cases.
        let constraints = self
            .constraints
            .iter()
            .map(|c| {
                let vals = per_case.iter().map(|k| value(k, &c.name));
                if c.lower_bound {
                    vals.fold(f64::INFINITY, f64::min)
                } else {
                    vals.fold(f64::NEG_INFINITY, f64::max)
                }
            })
            .collect();
        Ok(Evaluation { objectives, constraints })
    }
}

/// `scenario` under each load case of `cases`, named by the case or `<prefix><i>`.
fn apply_cases(scenario: &Scenario, cases: &[LoadCase], prefix: &str) -> Vec<(String, Scenario)> {
    cases
        .iter()
        .enumerate()
        .map(|(i, c)| (c.name.clone().unwrap_or_else(|| format!("{prefix}{}", i + 1)), scenario.with_case(c)))
        .collect()
}
