//! The scenario: one file that describes a complete run.
//!
//! Each section is owned by the stage that consumes it — structure, loads and probes by
//! `btcs-model`, the integrator by `btcs-integrators`, criteria by `btcs-criteria` — and this
//! type only puts them side by side. `btcs schema` prints its JSON Schema; every parameter's
//! description there carries its SI unit.

use btcs_criteria::Criterion;
use btcs_integrators::{Integrator, Newmark};
use btcs_model::error::{Issue, KeyPath, require_positive};
use btcs_model::linalg::SolverChoice;
use btcs_model::{Load, ModelSpec, ProbeSpec, StructureSpec};
use serde::{Deserialize, Serialize};

/// A complete run: structure, loads, analysis settings, probes, criteria, output options.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Free-text title, copied to the summary.
    #[serde(default)]
    pub title: String,
    /// Speed of every moving load, m/s (positive: towards +x). 100 m/s = 360 km/h.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub speed: f64,
    /// The structure: beams with their supports, springs and damping.
    pub structure: StructureSpec,
    /// Moving loads.
    #[serde(default)]
    pub loads: Vec<Box<dyn Load>>,
    /// Time integration settings.
    pub analysis: AnalysisSpec,
    /// Probes: the columns of `histories.csv`.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Criteria reported in `summary.json`.
    #[serde(default)]
    pub criteria: Vec<Box<dyn Criterion>>,
    /// Output options.
    #[serde(default)]
    pub output: OutputSpec,
}

/// Time integration settings.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Time step Δt, s.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub time_step: f64,
    /// Simulated time from t = 0, s. Default: until the last axle has left its beam, plus
    /// `free_vibration`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Free-vibration time added after the last axle has left, s (used when `duration` is
    /// not given). Default 0.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub free_vibration: f64,
    /// The time-integration scheme; default Newmark average acceleration.
    #[serde(default = "default_integrator")]
    pub integrator: Box<dyn Integrator>,
    /// Linear solver for the effective matrix: `auto` (banded when the band is narrow),
    /// `banded` or `sparse-cholesky`.
    #[serde(default)]
    pub solver: SolverChoice,
}

fn default_integrator() -> Box<dyn Integrator> {
    Box::new(Newmark::average_acceleration())
}

/// Output options.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Record every n-th step in `histories.csv` (statistics use the recorded samples); the
    /// last step is always recorded. Default 1.
    #[serde(default = "one")]
    #[schemars(extend("minimum" = 1))]
    pub every: usize,
}

fn one() -> usize {
    1
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { every: 1 }
    }
}

impl Scenario {
    /// The model stage's view of this scenario.
    pub fn model_spec(&self) -> ModelSpec<'_> {
        ModelSpec {
            structure: &self.structure,
            loads: &self.loads,
            speed: self.speed,
            probes: &self.probes,
        }
    }

    /// Every semantic problem of the scenario (empty = consistent). Parsing through
    /// [`crate::diagnostics`] runs this too and locates each problem in the file.
    pub fn validate(&self) -> Vec<Issue> {
        let root = KeyPath::root();
        let spec = self.model_spec();
        let mut v = spec.validate();
        for (i, b) in self.structure.beams.iter().enumerate() {
            v.extend(b.validate(&root.key("structure").key("beams").index(i)));
        }
        let a = root.key("analysis");
        require_positive(
            &mut v,
            a.key("time_step"),
            self.analysis.time_step,
            "time step (s)",
        );
        if let Some(d) = self.analysis.duration {
            require_positive(&mut v, a.key("duration"), d, "duration (s)");
        }
        if !(self.analysis.free_vibration.is_finite() && self.analysis.free_vibration >= 0.0) {
            v.push(Issue::new(
                a.key("free_vibration"),
                "free-vibration time must be ≥ 0 s",
            ));
        }
        v.extend(self.analysis.integrator.validate(&a.key("integrator")));
        let mut names = Vec::new();
        for (i, c) in self.criteria.iter().enumerate() {
            let p = root.key("criteria").index(i);
            v.extend(c.validate(&p));
            let n = c.name();
            if names.contains(&n) {
                v.push(Issue::new(p, format!("duplicate criterion name `{n}`")));
            }
            names.push(n);
        }
        if self.output.every == 0 {
            v.push(Issue::new(root.key("output").key("every"), "must be ≥ 1"));
        }
        v
    }
}
