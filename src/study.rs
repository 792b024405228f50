//! The optimisation study of a scenario (`[optimise]`) as data: design variables, objectives,
//! load cases, the search's settings, and their checks. It knows nothing of the scenario that
//! holds it ([`StudyContext`] carries what the checks need), so `scenario.rs` can hold a study
//! without a cycle; `optimise.rs` binds the two into an optimisation problem.

use btcs_model::ControlsSpec;
use btcs_model::error::{Issue, KeyPath, require_output_name};
use serde::{Deserialize, Serialize};

/// What a study's checks need of its scenario.
pub struct StudyContext<'a> {
    /// The controlling functions (the design variables are some of their knots).
    pub controls: &'a ControlsSpec,
    /// The criteria's names (the objectives are some of them).
    pub criteria: Vec<String>,
    /// Whether the scenario has a `[train]` for load cases to replace.
    pub has_train: bool,
    /// Whether its irregularity is random (drawn with a seed), for load cases that stand
    /// for several realisations.
    pub has_random_profile: bool,
    /// Its time step, s, which a screening model may coarsen but not refine.
    pub time_step: f64,
    /// Its largest rail element, m (`None` without a track), likewise.
    pub rail_element_length: Option<f64>,
}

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
    /// How objectives combine over the load cases (each realisation a case): `worst`
    /// (default), `mean`, or `{ percentile = p }` (the p % percentile of a minimised
    /// objective, the (100 − p) % of a maximised one: the bad side).
    #[serde(default)]
    pub aggregate: Aggregate,
    /// Constraints as chance constraints: each may fail in at most this fraction of the load
    /// cases (realisations included), e.g. 0.05; default none — every constraint in every
    /// case.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("minimum" = 0, "exclusiveMaximum" = 1))]
    pub chance: Option<f64>,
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
    /// The search algorithm, by its registered name (`btcs plugins`): `nsga2` (default: the
    /// compromise set), `parego` (Gaussian-process surrogates: a front from few designs,
    /// `population` per round after 2 × `population` to start), `pattern-search` (a
    /// constrained local refinement of the design as written, `generations` = its iteration
    /// budget), or one a linked crate registers.
    #[serde(default = "default_algorithm")]
    pub algorithm: String,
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
    /// Multi-fidelity screening: the search runs on a cheaper model (a coarser time step and
    /// rail mesh, fewer realisations), and only its final front is run again on the model as
    /// written, whose results the outputs report. Default none: every passage on the full model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub screening: Option<Screening>,
    /// A search for a technically reasonable version of the compromise (the reference paper's
    /// figures 10–11): designs along the total-variation smoothing path of its controlling
    /// functions, run on the full model, the smoothest one kept whose objectives stay within
    /// `simplest_within` of the compromise's with every constraint held. Default none: the
    /// simplest design is chosen among the designs the search evaluated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simplify: Option<Simplify>,
}

/// The search for a simpler design near the compromise (`[optimise.simplify]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Simplify {
    /// Rounds of designs, each narrowing the bracket on the path (default 3).
    #[serde(default = "default_simplify_rounds")]
    #[schemars(extend("minimum" = 1, "maximum" = 20))]
    pub rounds: usize,
    /// Designs per round, evaluated together (default 4; the count, not the thread count,
    /// fixes the result).
    #[serde(default = "default_simplify_designs")]
    #[schemars(extend("minimum" = 1, "maximum" = 64))]
    pub designs_per_round: usize,
}

impl Default for Simplify {
    fn default() -> Self {
        Self { rounds: default_simplify_rounds(), designs_per_round: default_simplify_designs() }
    }
}

fn default_simplify_rounds() -> usize {
    3
}

fn default_simplify_designs() -> usize {
    4
}

/// Most rounds of the search for a simpler design.
pub const MAX_SIMPLIFY_ROUNDS: usize = 20;
/// Most designs per round of that search.
pub const MAX_SIMPLIFY_DESIGNS: usize = 64;

/// The cheaper model a study searches on (`[optimise.screening]`); each entry left out keeps
/// the full model's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Screening {
    /// Time step of the search's passages, s: at least `[analysis] time_step`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub time_step: Option<f64>,
    /// Largest rail element of the search's passages, m: at least `[track]
    /// rail_element_length` (a discrete bed keeps a node at every sleeper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub rail_element_length: Option<f64>,
    /// At most this many realisations of each load case in the search (its first ones, same
    /// seeds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("minimum" = 1))]
    pub realisations: Option<usize>,
    /// Designs of the search's final first front run again on the full model (default 8);
    /// a larger front gives this many, spread along its first objective.
    #[serde(default = "default_reevaluate")]
    #[schemars(extend("minimum" = 1))]
    pub reevaluate: usize,
}

fn default_reevaluate() -> usize {
    8
}

/// Most designs a screening study may run again on the full model.
pub const MAX_REEVALUATE: usize = 1_000;

fn default_simplest_within() -> f64 {
    0.02
}

fn default_algorithm() -> String {
    "nsga2".into()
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
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Aggregate {
    /// The worst case (largest for a minimised objective).
    #[default]
    Worst,
    /// The mean over the cases.
    Mean,
    /// A percentile over the cases, in %: `{ percentile = 95 }` is the value a minimised
    /// objective stays below in 95 % of them (a maximised one above).
    Percentile(f64),
}

/// A load case: the scenario with its train, speed or irregularity seed replaced.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// The case stands for this many realisations of the random irregularity, drawn with
    /// seeds `seed` … `seed + k − 1` (`seed` the case's, else the scenario's); each is a case
    /// of its own (`<name>.r<j>`) for the objectives and constraints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("minimum" = 1))]
    pub realisations: Option<usize>,
}

/// Most realisations one load case may stand for.
pub const MAX_CASE_REALISATIONS: usize = 10_000;

/// `gamma`, `gamma[1..5]` or `gamma[1,3]` → the function's name and its knots (`None`: all).
pub(crate) fn parse_variable(entry: &str) -> Result<(String, Option<Vec<usize>>), String> {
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
    /// Semantic checks against what the scenario offers.
    pub fn validate(&self, scenario: &StudyContext, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if self.variables.is_empty() {
            v.push(Issue::new(
                path.key("variables"),
                "name the controlling functions to optimise (gamma, delta, alpha)",
            ));
        }
        let mut controls = scenario.controls.clone();
        let mut seen: Vec<(String, usize)> = Vec::new();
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
                    } else {
                        // One design variable per knot: a knot listed twice would be two
                        // variables of which the last one silently wins.
                        let mut twice = None;
                        for k in knots.clone().unwrap_or_else(|| (0..n).collect()) {
                            if seen.contains(&(name.clone(), k)) {
                                twice = twice.or(Some(k));
                            } else {
                                seen.push((name.clone(), k));
                            }
                        }
                        if let Some(k) = twice {
                            v.push(Issue::new(
                                at,
                                format!("knot {k} of {name} is already a design variable (listed twice)"),
                            ));
                        }
                    }
                }
            }
        }
        if self.objectives.is_empty() {
            v.push(Issue::new(path.key("objectives"), "give at least one objective"));
        }
        let names = &scenario.criteria;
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
        if !btcs_opt::search::algorithms().iter().any(|a| a.name == self.algorithm) {
            let known: Vec<&str> = btcs_opt::search::algorithms().iter().map(|a| a.name).collect();
            v.push(Issue::new(
                path.key("algorithm"),
                format!("no algorithm `{}`; registered: {}", self.algorithm, known.join(", ")),
            ));
        }
        if self.population < 4 || self.population % 2 == 1 {
            v.push(Issue::new(path.key("population"), "the population must be even and at least 4"));
        }
        if let Some(p) = self.chance
            && !(p.is_finite() && (0.0..1.0).contains(&p))
        {
            v.push(Issue::new(path.key("chance"), format!("a chance must be in [0, 1), found {p}")));
        }
        if let Aggregate::Percentile(p) = self.aggregate
            && !(p.is_finite() && (0.0..=100.0).contains(&p))
        {
            v.push(Issue::new(
                path.key("aggregate").key("percentile"),
                format!("a percentile must be in [0, 100] %, found {p}"),
            ));
        }
        for (list, cases) in [("cases", &self.cases), ("checks", &self.checks)] {
            for (i, c) in cases.iter().enumerate() {
                let Some(k) = c.realisations else { continue };
                let at = path.key(list).index(i).key("realisations");
                if k == 0 || k > MAX_CASE_REALISATIONS {
                    v.push(Issue::new(
                        at,
                        format!("expected 1 … {MAX_CASE_REALISATIONS} realisations, found {k}"),
                    ));
                } else if !scenario.has_random_profile {
                    v.push(Issue::new(
                        at,
                        "realisations need a random rail profile: [contact] irregularity = { type = \"random\", … }",
                    ));
                }
            }
        }
        if let Some(screening) = &self.screening {
            v.extend(screening.validate(scenario, &path.key("screening")));
        }
        if let Some(simplify) = &self.simplify {
            let at = path.key("simplify");
            if simplify.rounds == 0 || simplify.rounds > MAX_SIMPLIFY_ROUNDS {
                v.push(Issue::new(
                    at.key("rounds"),
                    format!("expected 1 … {MAX_SIMPLIFY_ROUNDS} rounds, found {}", simplify.rounds),
                ));
            }
            if simplify.designs_per_round == 0 || simplify.designs_per_round > MAX_SIMPLIFY_DESIGNS {
                v.push(Issue::new(
                    at.key("designs_per_round"),
                    format!(
                        "expected 1 … {MAX_SIMPLIFY_DESIGNS} designs per round, found {}",
                        simplify.designs_per_round
                    ),
                ));
            }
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
                    } else if !scenario.has_train {
                        v.push(Issue::new(at, "the scenario has no [train] to replace"));
                    }
                }
            }
        }
        v
    }
}

impl Screening {
    /// Checks against the full model: a screening model is coarser, never finer, and it must
    /// differ from the full model in something.
    fn validate(&self, scenario: &StudyContext, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if let Some(dt) = self.time_step
            && !(dt.is_finite() && dt >= scenario.time_step)
        {
            v.push(Issue::new(
                path.key("time_step"),
                format!(
                    "a screening time step must be at least the full model's {:e} s, found {dt:e}",
                    scenario.time_step
                ),
            ));
        }
        if let Some(h) = self.rail_element_length {
            match scenario.rail_element_length {
                None => v.push(Issue::new(
                    path.key("rail_element_length"),
                    "the scenario has no [track] whose rail mesh could be coarsened",
                )),
                Some(full) if !(h.is_finite() && h >= full) => v.push(Issue::new(
                    path.key("rail_element_length"),
                    format!("a screening rail element must be at least the full model's {full} m, found {h}"),
                )),
                Some(_) => {}
            }
        }
        if self.realisations == Some(0) {
            v.push(Issue::new(path.key("realisations"), "at least 1 realisation per load case"));
        }
        if self.reevaluate == 0 || self.reevaluate > MAX_REEVALUATE {
            v.push(Issue::new(
                path.key("reevaluate"),
                format!("expected 1 … {MAX_REEVALUATE} designs to run again, found {}", self.reevaluate),
            ));
        }
        if self.time_step.is_none() && self.rail_element_length.is_none() && self.realisations.is_none() {
            v.push(Issue::new(
                path.clone(),
                "a screening model needs a coarser time_step, rail_element_length or fewer realisations",
            ));
        }
        v
    }
}
