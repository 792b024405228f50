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

use btcs_opt::{Constraint, DesignVariable, Domain, Evaluation, EvaluationError, Objective, Problem, Sense};
use serde::{Deserialize, Serialize};

use crate::scenario::Scenario;
use btcs_model::error::{Issue, KeyPath, require_output_name};

/// The pseudo-criterion of smoothness.
pub const TOTAL_VARIATION: &str = "total-variation";

/// The optimisation study of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OptimiseSpec {
    /// Controlling functions whose knot values are the design variables: `gamma`, `delta`,
    /// `alpha` (each needs `lower` and `upper`, or a `catalogue`), every knot, or some knots
    /// only — `gamma[1..5]` (knots 1 to 4) or `gamma[1,3]` — the others keep their values
    /// (e.g. γ = 1 fixed at the ends of a transition).
    pub variables: Vec<String>,
    /// Objectives: names of the scenario's criteria (or `total-variation`).
    pub objectives: Vec<ObjectiveSpec>,
    /// How objectives combine over the load cases: `worst` (default) or `mean`.
    #[serde(default)]
    pub aggregate: Aggregate,
    /// Load cases; default one, the scenario as written.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<LoadCase>,
    /// Check cases: run on the design as written and on the chosen design only, after the
    /// search, and reported with their constraints — e.g. a lighter train on a design found
    /// for a heavy one (the reference paper checks the CRH380 on the track optimised for its
    /// "perspective" train). They cost two runs each, not one per evaluation.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub checks: Vec<LoadCase>,
    /// NSGA-II population (even, default 16).
    #[serde(default = "default_population")]
    #[schemars(extend("minimum" = 4))]
    pub population: usize,
    /// Generations after the initial population (default 10).
    #[serde(default = "default_generations")]
    pub generations: usize,
    /// Random seed of the search (default 1).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// `nsga2` (default: the compromise set) or `pattern-search` (a constrained local
    /// refinement of the design as written, `generations` = its iteration budget).
    #[serde(default)]
    pub algorithm: Algorithm,
    /// Pattern search only: weights of a weighted sum of the objectives (in minimisation
    /// form); default the first objective alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
    /// The "simplest" design reported beside the compromise is the feasible one of least total
    /// variation whose every objective is within this fraction of the compromise's (default
    /// 0.02).
    #[serde(default = "default_simplest_within")]
    #[schemars(extend("minimum" = 0))]
    pub simplest_within: f64,
}

fn default_simplest_within() -> f64 {
    0.02
}

/// The search algorithm of a study.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// NSGA-II: the set of compromise designs.
    #[default]
    Nsga2,
    /// Compass search with feasibility rules: one design refined.
    PatternSearch,
}

fn default_population() -> usize {
    16
}
fn default_generations() -> usize {
    10
}
fn default_seed() -> u64 {
    1
}

/// One objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// Criterion name (as reported in `summary.json`), or `total-variation`.
    pub criterion: String,
    /// `minimise` (default) or `maximise`.
    #[serde(default = "minimise")]
    pub sense: SenseSpec,
}

fn minimise() -> SenseSpec {
    SenseSpec::Minimise
}

/// Sense of an objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SenseSpec {
    /// Smaller is better.
    Minimise,
    /// Larger is better.
    Maximise,
}

/// How objectives combine over load cases.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Aggregate {
    /// The worst case (largest for a minimised objective).
    #[default]
    Worst,
    /// The mean over the cases.
    Mean,
}

/// A load case: the scenario with its train, speed or irregularity seed replaced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LoadCase {
    /// Name in reports; default `case<i>`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Library train replacing the scenario's `[train]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train: Option<String>,
    /// Speed, m/s (an explicit `duration` is scaled to cover the same distance).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub speed: Option<f64>,
    /// Seed of a `random` irregularity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// `gamma`, `gamma[1..5]` or `gamma[1,3]` → the function's name and its knots (`None`: all).
fn parse_variable(entry: &str) -> Result<(String, Option<Vec<usize>>), String> {
    let Some((name, rest)) = entry.split_once('[') else { return Ok((entry.trim().to_string(), None)) };
    let inner =
        rest.strip_suffix(']').ok_or_else(|| format!("`{entry}`: expected NAME[i..j] or NAME[i,j,…]"))?;
    let index =
        |t: &str| t.trim().parse::<usize>().map_err(|_| format!("`{entry}`: `{t}` is not a knot index"));
    let knots = match inner.split_once("..") {
        Some((a, b)) => (index(a)?..index(b)?).collect(),
        None => inner.split(',').map(index).collect::<Result<Vec<_>, _>>()?,
    };
    Ok((name.trim().to_string(), Some(knots)))
}

impl OptimiseSpec {
    /// Semantic checks against the scenario.
    pub fn validate(&self, scenario: &Scenario, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if self.variables.is_empty() {
            v.push(Issue::new(
                path.key("variables"),
                "name the controlling functions to optimise (gamma, delta, alpha)",
            ));
        }
        let mut controls = scenario.controls.clone();
        for (i, entry) in self.variables.iter().enumerate() {
            let at = path.key("variables").index(i);
            let (name, knots) = match parse_variable(entry) {
                Ok(p) => p,
                Err(e) => {
                    v.push(Issue::new(at, e));
                    continue;
                }
            };
            match controls.by_name(&name) {
                None => v.push(Issue::new(
                    at,
                    format!("unknown controlling function `{name}`; known: gamma, delta, alpha"),
                )),
                Some(None) => {
                    v.push(Issue::new(at, format!("the scenario defines no [controls.{name}] to optimise")))
                }
                Some(Some(c)) => {
                    if c.catalogue.is_none() && (c.lower.is_none() || c.upper.is_none()) {
                        v.push(Issue::new(at.clone(), format!("[controls.{name}] needs `lower` and `upper` (or a `catalogue`) to be a design variable")));
                    }
                    let n = c.values.len();
                    if let Some(k) = knots.as_ref().and_then(|k| k.iter().find(|&&k| k >= n)) {
                        v.push(Issue::new(
                            at,
                            format!(
                                "[controls.{name}] has {n} knots (0 … {}); no knot {k}",
                                n.saturating_sub(1)
                            ),
                        ));
                    } else if knots.as_ref().is_some_and(|k| k.is_empty()) {
                        v.push(Issue::new(at, "the knot list is empty"));
                    }
                }
            }
        }
        if self.objectives.is_empty() {
            v.push(Issue::new(path.key("objectives"), "give at least one objective"));
        }
        let names: Vec<String> = scenario.criteria.iter().map(|c| c.name()).collect();
        for (i, o) in self.objectives.iter().enumerate() {
            if o.criterion != TOTAL_VARIATION && !names.contains(&o.criterion) {
                v.push(Issue::new(
                    path.key("objectives").index(i).key("criterion"),
                    format!(
                        "no criterion `{}` in [[criteria]]; defined: {}, {TOTAL_VARIATION}",
                        o.criterion,
                        names.join(", ")
                    ),
                ));
            }
        }
        if let Some(w) = &self.weights
            && w.len() != self.objectives.len()
        {
            v.push(Issue::new(
                path.key("weights"),
                format!("give one weight per objective ({})", self.objectives.len()),
            ));
        }
        if self.population < 4 || self.population % 2 == 1 {
            v.push(Issue::new(path.key("population"), "the population must be even and at least 4"));
        }
        for (list, cases) in [("cases", &self.cases), ("checks", &self.checks)] {
            let mut seen = Vec::new();
            for (i, c) in cases.iter().enumerate() {
                if let Some(n) = &c.name {
                    let at = path.key(list).index(i).key("name");
                    require_output_name(&mut v, at.clone(), n, "load-case name");
                    // It also names the case's run directory `cases/NAME/`.
                    if n.contains(['/', '\\']) || n == "." || n == ".." {
                        v.push(Issue::new(
                            at.clone(),
                            format!("load-case name `{n}` names the directory `{list}/{n}/`: no slashes, not `.` or `..`"),
                        ));
                    }
                    if seen.contains(&n) {
                        v.push(Issue::new(
                            at,
                            format!("duplicate name `{n}`: each case writes its own `{list}/{n}/`"),
                        ));
                    }
                    seen.push(n);
                }
                if let Some(t) = &c.train {
                    let at = path.key(list).index(i).key("train");
                    if btcs_model::trains::find(t).is_none() {
                        v.push(Issue::new(at, format!("unknown train `{t}` (see `btcs trains`)")));
                    } else if scenario.train.is_none() {
                        v.push(Issue::new(at, "the scenario has no [train] to replace"));
                    }
                }
            }
        }
        v
    }
}

/// A scenario bound to its study.
pub struct ScenarioProblem {
    base: Scenario,
    spec: OptimiseSpec,
    variables: Vec<DesignVariable>,
    /// Per variable: (function, knot index).
    slots: Vec<(String, usize)>,
    objectives: Vec<Objective>,
    constraints: Vec<Constraint>,
}

impl ScenarioProblem {
    /// Binds `scenario` to `spec` (validate first).
    pub fn new(scenario: &Scenario, spec: &OptimiseSpec) -> Self {
        let mut variables = Vec::new();
        let mut slots = Vec::new();
        let mut controls = scenario.controls.clone();
        for entry in &spec.variables {
            let Ok((name, knots)) = parse_variable(entry) else { continue };
            let name = &name;
            if let Some(Some(c)) = controls.by_name(name) {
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
                let unit = if name == "delta" { "m" } else { "1" };
                for k in knots.unwrap_or_else(|| (0..c.values.len()).collect()) {
                    variables.push(DesignVariable {
                        name: format!("{name}[{k}]"),
                        unit: unit.into(),
                        domain: domain.clone(),
                    });
                    slots.push((name.clone(), k));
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
        let mut controls = scenario.controls.clone();
        self.slots
            .iter()
            .map(|(name, k)| match controls.by_name(name) {
                Some(Some(c)) => c.values[*k],
                _ => f64::NAN,
            })
            .collect()
    }

    /// The scenario with the controlling functions of `design`.
    pub fn scenario_for(&self, design: &[f64]) -> Scenario {
        let mut s = self.base.clone();
        for ((name, k), &x) in self.slots.iter().zip(design) {
            if let Some(Some(c)) = s.controls.by_name(name) {
                c.values[*k] = x;
            }
        }
        s
    }

    /// The load cases' scenarios for `design`, with their names.
    pub fn cases_for(&self, design: &[f64]) -> Result<Vec<(String, Scenario)>, EvaluationError> {
        let s = self.scenario_for(design);
        if self.spec.cases.is_empty() {
            return Ok(vec![("case1".into(), s)]);
        }
        apply_cases(&s, &self.spec.cases, "case")
    }

    /// The load cases that differ from the scenario as written (a case that replaces nothing
    /// is the scenario itself), for `design`.
    pub fn distinct_cases_for(&self, design: &[f64]) -> Result<Vec<(String, Scenario)>, EvaluationError> {
        if self.spec.cases.is_empty() {
            return Ok(Vec::new());
        }
        let replaces =
            self.spec.cases.iter().map(|c| c.train.is_some() || c.speed.is_some() || c.seed.is_some());
        Ok(self
            .cases_for(design)?
            .into_iter()
            .zip(replaces)
            .filter_map(|(case, r)| r.then_some(case))
            .collect())
    }

    /// The check cases' scenarios for `design` (see [`OptimiseSpec::checks`]).
    pub fn checks_for(&self, design: &[f64]) -> Result<Vec<(String, Scenario)>, EvaluationError> {
        apply_cases(&self.scenario_for(design), &self.spec.checks, "check")
    }

    /// Σ|vₖ₊₁ − vₖ| over each optimised function's knot values with `design` applied.
    pub fn total_variation(&self, design: &[f64]) -> f64 {
        // Over every knot of each optimised function, the fixed ones included.
        let mut controls = self.scenario_for(design).controls;
        let mut names: Vec<&str> = self.slots.iter().map(|(n, _)| n.as_str()).collect();
        names.dedup();
        names
            .into_iter()
            .filter_map(|n| controls.by_name(n).and_then(|c| c.as_ref().map(|c| c.values.clone())))
            .map(|v| v.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>())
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
        for (name, s) in self.cases_for(design)? {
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
fn apply_cases(
    scenario: &Scenario,
    cases: &[LoadCase],
    prefix: &str,
) -> Result<Vec<(String, Scenario)>, EvaluationError> {
    cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut sc = scenario.clone();
            if let Some(t) = &c.train
                && let Some(tr) = sc.train.as_mut()
            {
                tr.name = t.clone();
            }
            if let Some(v) = c.speed {
                if let Some(d) = sc.analysis.duration.as_mut() {
                    *d *= scenario.speed / v;
                }
                sc.speed = v;
            }
            if let Some(seed) = c.seed {
                // A `random` irregularity's seed, through its serialised form.
                let mut value = serde_json::to_value(&sc.contact.irregularity)
                    .map_err(|e| EvaluationError(e.to_string()))?;
                if value.get("type").and_then(|t| t.as_str()) == Some("random") {
                    value["seed"] = seed.into();
                    sc.contact.irregularity =
                        serde_json::from_value(value).map_err(|e| EvaluationError(e.to_string()))?;
                }
            }
            Ok((c.name.clone().unwrap_or_else(|| format!("{prefix}{}", i + 1)), sc))
        })
        .collect()
}
