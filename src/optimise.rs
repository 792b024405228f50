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
    Aggregate, LoadCase, ObjectiveSpec, OptimiseSpec, Screening, SenseSpec, Simplify, StudyContext,
    TOTAL_VARIATION,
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
        let s = self.scenario_for(design);
        self.spec
            .cases
            .iter()
            .enumerate()
            .filter(|(_, c)| {
                c.train.is_some() || c.speed.is_some() || c.seed.is_some() || c.realisations.is_some()
            })
            .flat_map(|(i, c)| expand_case(&s, i, c, "case"))
            .collect()
    }

    /// The check cases' scenarios for `design` (see [`OptimiseSpec::checks`]).
    pub fn checks_for(&self, design: &[f64]) -> Vec<(String, Scenario)> {
        apply_cases(&self.scenario_for(design), &self.spec.checks, "check")
    }

    /// The cheaper problem a screening study searches on (`[optimise.screening]`): the same
    /// design variables, objectives and constraints, its passages on the coarser time step and
    /// rail mesh, each load case cut to its first realisations; `None` without screening.
    pub fn screening(&self) -> Option<ScenarioProblem> {
        let screening = self.spec.screening.as_ref()?;
        let mut base = self.base.clone();
        if let Some(dt) = screening.time_step {
            base.analysis.time_step = dt;
        }
        if let (Some(h), Some(track)) = (screening.rail_element_length, base.track.as_mut()) {
            track.rail_element_length = h;
        }
        let mut spec = self.spec.clone();
        spec.screening = None;
        if let Some(k) = screening.realisations {
            for case in &mut spec.cases {
                case.realisations = case.realisations.map(|r| r.min(k));
            }
        }
        Some(ScenarioProblem {
            base,
            spec,
            variables: self.variables.clone(),
            slots: self.slots.clone(),
            objectives: self.objectives.clone(),
            constraints: self.constraints.clone(),
        })
    }

    /// Passages one evaluation runs (one per load case; each realisation is a case).
    pub fn passages_per_design(&self) -> usize {
        if self.spec.cases.is_empty() {
            return 1;
        }
        self.spec.cases.iter().map(|c| c.realisations.unwrap_or(1)).sum()
    }

    /// The optimised functions, each once, in the order of their first variable.
    fn functions(&self) -> Vec<ControlFunction> {
        let mut functions: Vec<ControlFunction> = Vec::new();
        for &(f, _) in &self.slots {
            if !functions.contains(&f) {
                functions.push(f);
            }
        }
        functions
    }

    /// Σ|vₖ₊₁ − vₖ| over each optimised function's knot values with `design` applied.
    pub fn total_variation(&self, design: &[f64]) -> f64 {
        // Over every knot of each optimised function, the fixed ones included.
        let controls = self.scenario_for(design).controls;
        let functions = self.functions();
        functions
            .into_iter()
            .filter_map(|f| controls.get(f))
            .map(|c| c.values.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>())
            .sum()
    }
}

impl ScenarioProblem {
    /// The design `design` smoothed to `s` ∈ [0, 1] along the total-variation path: each
    /// optimised function's knot values (the fixed knots held) denoised with the weight
    /// s · λ_f ([`btcs_opt::simplify::tv_denoise`]), λ_f the weight that would flatten that
    /// function's values with nothing held, so one s smooths γ, δ and α alike whatever their
    /// units; then every variable snapped to its domain (the catalogue's nearest grade).
    /// s = 0 is `design` itself.
    pub fn smoothed(&self, design: &[f64], s: f64) -> Vec<f64> {
        use btcs_opt::simplify::{tv_denoise, tv_flattening_weight};
        let controls = self.scenario_for(design).controls;
        let mut out = design.to_vec();
        let functions = self.functions();
        for function in functions {
            let Some(c) = controls.get(function) else { continue };
            // Which knots are design variables, and where in the design vector.
            let mut fixed = vec![true; c.values.len()];
            for &(f, k) in &self.slots {
                if f == function && k < fixed.len() {
                    fixed[k] = false;
                }
            }
            let smooth = tv_denoise(&c.values, &fixed, s * tv_flattening_weight(&c.values));
            for (i, &(f, k)) in self.slots.iter().enumerate() {
                if f == function {
                    out[i] = self.variables[i].domain.nearest(smooth[k]);
                }
            }
        }
        out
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
        // The load cases in parallel on the current rayon pool, collected in their order: a
        // design alone (a screened front of one, a round of the smoothing path smaller than
        // the pool) keeps every core busy, and the result is the same on any thread count.
        // A failure is the first failing case in their order, whichever failed first in time.
        use rayon::prelude::*;
        let outcomes: Vec<Result<Vec<crate::pipeline::CriterionValue>, EvaluationError>> = self
            .cases_for(design)
            .into_par_iter()
            .map(|(name, s)| {
                crate::simulate(&s).map(|o| o.criteria).map_err(|e| EvaluationError(format!("{name}: {e}")))
            })
            .collect();
        let per_case = outcomes.into_iter().collect::<Result<Vec<_>, _>>()?;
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
                let vals: Vec<f64> = per_case.iter().map(|c| value(c, &o.name)).collect();
                aggregate_objective(&vals, self.spec.aggregate, o.sense)
            })
            .collect();
        let constraints = self
            .constraints
            .iter()
            .map(|c| {
                let vals: Vec<f64> = per_case.iter().map(|k| value(k, &c.name)).collect();
                aggregate_constraint(&vals, c.lower_bound, self.spec.chance)
            })
            .collect();
        Ok(Evaluation::new(objectives, constraints))
    }
}

/// `scenario` under each load case of `cases`, named by the case or `<prefix><i>`; a case
/// that stands for k realisations gives k cases `<name>.r1` … `<name>.rk`, with seeds
/// `seed` … `seed + k − 1` (the case's seed, else the scenario's profile's).
fn apply_cases(scenario: &Scenario, cases: &[LoadCase], prefix: &str) -> Vec<(String, Scenario)> {
    cases.iter().enumerate().flat_map(|(i, c)| expand_case(scenario, i, c, prefix)).collect()
}

/// Load case `i` of a list (see [`apply_cases`]).
fn expand_case(scenario: &Scenario, i: usize, c: &LoadCase, prefix: &str) -> Vec<(String, Scenario)> {
    let name = c.name.clone().unwrap_or_else(|| format!("{prefix}{}", i + 1));
    match c.realisations {
        None => vec![(name, scenario.with_case(c))],
        Some(k) => {
            let first = c.seed.or_else(|| scenario.contact.irregularity.seed()).unwrap_or(0);
            (0..k)
                .map(|j| {
                    let one = LoadCase {
                        seed: Some(first.wrapping_add(j as u64)),
                        realisations: None,
                        ..c.clone()
                    };
                    (format!("{name}.r{}", j + 1), scenario.with_case(&one))
                })
                .collect()
        }
    }
}

/// An objective's values over the load cases combined as `aggregate` says: the worst, the
/// mean, or a percentile on the bad side (p % of a minimised objective, (100 − p) % of a
/// maximised one). A NaN case makes the result NaN (a failed criterion is never hidden).
pub fn aggregate_objective(values: &[f64], aggregate: Aggregate, sense: Sense) -> f64 {
    if values.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    match (aggregate, sense) {
        (Aggregate::Mean, _) => values.iter().sum::<f64>() / values.len() as f64,
        (Aggregate::Worst, Sense::Minimise) => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        (Aggregate::Worst, Sense::Maximise) => values.iter().copied().fold(f64::INFINITY, f64::min),
        (Aggregate::Percentile(p), sense) => {
            let mut sorted = values.to_vec();
            sorted.sort_by(f64::total_cmp);
            let q = if sense == Sense::Minimise { p } else { 100.0 - p };
            btcs_criteria::ensemble::percentile(&sorted, q / 100.0)
        }
    }
}

/// A constraint's values over the load cases as one value against its limit: the worst
/// (it must hold in every case), or with a `chance` p the order statistic that stays on the
/// right side of the limit exactly when at most ⌊p·n⌋ of the n cases violate it — the
/// (⌊p·n⌋ + 1)-th smallest value of a lower-bound constraint, largest of an upper one. A NaN
/// case makes the result NaN.
pub fn aggregate_constraint(values: &[f64], lower_bound: bool, chance: Option<f64>) -> f64 {
    if values.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    if !lower_bound {
        sorted.reverse();
    }
    let allowed = chance.map_or(0, |p| (p * values.len() as f64).floor() as usize);
    sorted.get(allowed.min(sorted.len().saturating_sub(1))).copied().unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objectives_combine_as_asked() {
        let v = [3.0, 1.0, 4.0, 1.5, 9.0];
        assert_eq!(aggregate_objective(&v, Aggregate::Worst, Sense::Minimise), 9.0);
        assert_eq!(aggregate_objective(&v, Aggregate::Worst, Sense::Maximise), 1.0);
        assert!((aggregate_objective(&v, Aggregate::Mean, Sense::Minimise) - 3.7).abs() < 1e-15);
        // numpy.percentile([1, 1.5, 3, 4, 9], 75) = 4.0; the 25 % of a maximised one = 1.5.
        assert_eq!(aggregate_objective(&v, Aggregate::Percentile(75.0), Sense::Minimise), 4.0);
        assert_eq!(aggregate_objective(&v, Aggregate::Percentile(75.0), Sense::Maximise), 1.5);
        assert!(aggregate_objective(&[1.0, f64::NAN], Aggregate::Mean, Sense::Minimise).is_nan());
    }

    #[test]
    fn a_chance_constraint_allows_its_share_of_violations() {
        // R_min ≥ 20 over ten cases, two of them below.
        let r = [25.0, 19.0, 30.0, 22.0, 28.0, 15.0, 26.0, 24.0, 27.0, 29.0];
        assert_eq!(aggregate_constraint(&r, true, None), 15.0, "every case: the worst");
        // 10 %: one violation allowed — the second smallest, 19, still violates.
        assert_eq!(aggregate_constraint(&r, true, Some(0.1)), 19.0);
        // 20 %: two allowed — the third smallest, 22, satisfies.
        assert_eq!(aggregate_constraint(&r, true, Some(0.2)), 22.0);
        // An upper bound mirrors it: W_max ≤ 0.35 with the largest values counted.
        let w = [0.2, 0.4, 0.3, 0.36];
        assert_eq!(aggregate_constraint(&w, false, None), 0.4);
        assert_eq!(aggregate_constraint(&w, false, Some(0.25)), 0.36);
        assert_eq!(aggregate_constraint(&w, false, Some(0.5)), 0.3);
    }
}
