//! The scenario: one file that describes a complete run.
//!
//! Each section is owned by the stage that consumes it — structure, loads and probes by
//! `btcs-model`, the integrator by `btcs-integrators`, criteria by `btcs-criteria` — and this
//! type only puts them side by side. `btcs schema` prints its JSON Schema; every parameter's
//! description there carries its SI unit.

use btcs_criteria::Criterion;
use btcs_integrators::{Integrator, Newmark, NonlinearSolverChoice};
use btcs_model::error::{Issue, KeyPath, require_output_name, require_positive};
use btcs_model::linalg::SolverChoice;
use btcs_model::{ControlsSpec, Load, ModelSpec, ProbeSpec, StructureSpec, TrackSpec, ZoneSpec};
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
    /// Gravitational acceleration g, m/s²: 9.81 puts the self-weight of every beam and mass on
    /// the structure, which then starts from its static equilibrium. Default 0 (the response
    /// to the moving loads alone, as in the classical moving-load problems).
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub gravity: f64,
    /// Apply the structure's own weight (with `gravity > 0`; default `true`). `false` loads
    /// only the vehicles, as in the classical moving-vehicle problems or for a pre-cambered
    /// deck whose self-weight deflection is built out of the rail profile.
    #[serde(default = "yes")]
    pub structure_weight: bool,
    /// What the structure stands for: `one-rail` (default; one rail's share of track and
    /// deck: library trains put half of each axle load on it, 10-DOF cars run with half of
    /// every mass, stiffness and damping) or `whole-track` (the whole deck under both rails:
    /// library trains and cars in full, each modelled wheel a wheelset whose contact acts on
    /// both wheels). Explicit `loads`, `moving-mass` and `sprung-mass` vehicles are applied
    /// as written either way.
    #[serde(default)]
    pub share: btcs_model::Share,
    /// Explicitly described beams with their supports, springs and damping.
    #[serde(default)]
    pub structure: StructureSpec,
    /// The layered track (rail, pads, sleepers, ballast, subgrade) over the zones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<TrackSpec>,
    /// Zones of the track from x = 0, left to right: embankments, transitions, bridges.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<ZoneSpec>,
    /// Controlling functions γ(x), δ(x), α(x).
    #[serde(default)]
    pub controls: ControlsSpec,
    /// Moving loads.
    #[serde(default)]
    pub loads: Vec<Box<dyn Load>>,
    /// Vehicles with their own degrees of freedom, coupled through wheel–rail contact; they
    /// move at `speed` and need `gravity`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vehicles: Vec<btcs_model::vehicle::VehicleSpec>,
    /// A train from the library (`btcs trains`): multi-body cars, or an HSLM-A force train.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train: Option<btcs_model::trains::TrainSpec>,
    /// Wheel–rail contact law and rail irregularity (used with vehicles).
    #[serde(default)]
    pub contact: btcs_model::vehicle::ContactSpec,
    /// Rayleigh damping `C += a₀M + a₁K` of the whole system, the track or the vehicles
    /// (docs/damping.md), added to the dampers the parts have.
    #[serde(default, skip_serializing_if = "btcs_model::DampingSpec::is_empty")]
    pub damping: btcs_model::DampingSpec,
    /// Time integration settings.
    pub analysis: AnalysisSpec,
    /// Probes: the columns of `histories.csv`.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Envelopes along x: the extremes over time of a quantity at every node of a beam or
    /// support of a layer (`envelopes.csv`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub envelopes: Vec<btcs_model::EnvelopeSpec>,
    /// Criteria reported in `summary.json`.
    #[serde(default)]
    pub criteria: Vec<Box<dyn Criterion>>,
    /// Output options.
    #[serde(default)]
    pub output: OutputSpec,
    /// The optimisation study (`btcs optimise`): design variables, objectives, load cases.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimise: Option<crate::study::OptimiseSpec>,
}

/// Time integration settings.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Time step Δt, s.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub time_step: f64,
    /// Simulated time from t = 0, s. Default: until the last axle of every moving load has
    /// left its beam and the leading wheel of every vehicle has reached the end of its rail,
    /// plus `free_vibration`. A wheel may not cross an end of its rail during the run.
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
    /// Relative tolerance of the nonlinear iteration in each step (default 1e-6: 0.1 N on a
    /// 100 kN wheel load).
    #[serde(default = "default_tolerance")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub tolerance: f64,
    /// Nonlinear iterations allowed per step (default 50).
    #[serde(default = "default_iterations")]
    #[schemars(extend("minimum" = 1))]
    pub max_iterations: usize,
    /// Start from the static equilibrium under the loads at t = 0 (self-weight, standing
    /// loads); default `true`. Without gravity and loads on the structure at t = 0 it is the
    /// unloaded state anyway.
    #[serde(default = "yes")]
    pub static_initialisation: bool,
    /// Correct each nonlinear bed connection locally on its own compliance in every
    /// iteration (docs/time-integration.md); default `true`. The converged steps are the
    /// same; `false` gives the plain pseudo-force iteration, for comparison.
    #[serde(default = "yes")]
    pub local_correction: bool,
    /// How the nonlinear equation of each step is solved: `active-set` (default; the
    /// contacts and the bed connections off their linear reference solved together on their
    /// exact compliance, then one solve for the state) or `pseudo-force` (the iteration on
    /// the effective matrix, with `local_correction`). Same converged steps
    /// (docs/time-integration.md).
    #[serde(default)]
    pub nonlinear_solver: NonlinearSolverChoice,
    /// Largest departure of any displacement DOF (rail, deck, sleeper, ballast, vehicle
    /// bounce) from its static state before the run is stopped as diverged, m (default 1:
    /// the bundled runs stay below 4 cm, a span at resonance included; raise it for a structure that really moves more,
    /// e.g. a long suspended span). Catches solutions that run away while staying finite.
    #[serde(default = "default_divergence_limit")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub divergence_limit: f64,
}

fn default_divergence_limit() -> f64 {
    1.0
}

fn default_tolerance() -> f64 {
    1e-6
}
fn default_iterations() -> usize {
    50
}
fn yes() -> bool {
    true
}

impl AnalysisSpec {
    /// A run with time step `dt` and every other setting at its default.
    pub fn with_time_step(dt: f64) -> Self {
        Self {
            time_step: dt,
            duration: None,
            free_vibration: 0.0,
            integrator: default_integrator(),
            solver: SolverChoice::Auto,
            tolerance: default_tolerance(),
            max_iterations: default_iterations(),
            static_initialisation: true,
            local_correction: true,
            nonlinear_solver: NonlinearSolverChoice::ActiveSet,
            divergence_limit: default_divergence_limit(),
        }
    }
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
    /// Also record every wheel's vertical displacement and velocity
    /// (`<vehicle>.wheel<j>.displacement` m, `.velocity` m/s). Default `false`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub wheels: bool,
}

fn one() -> usize {
    1
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { every: 1, wheels: false }
    }
}

impl Scenario {
    /// A scenario of loads moving at `speed` (m/s) integrated as `analysis` says, every other
    /// section empty or at its default (no gravity, one rail's share): the start of a scenario
    /// written in code, `Scenario { structure, loads, probes, ..Scenario::new(v, analysis) }`.
    pub fn new(speed: f64, analysis: AnalysisSpec) -> Self {
        Self {
            title: String::new(),
            speed,
            gravity: 0.0,
            structure_weight: true,
            share: btcs_model::Share::default(),
            structure: StructureSpec::default(),
            track: None,
            zones: Vec::new(),
            controls: ControlsSpec::default(),
            loads: Vec::new(),
            vehicles: Vec::new(),
            train: None,
            contact: btcs_model::vehicle::ContactSpec::default(),
            damping: btcs_model::DampingSpec::default(),
            analysis,
            probes: Vec::new(),
            envelopes: Vec::new(),
            criteria: Vec::new(),
            output: OutputSpec::default(),
            optimise: None,
        }
    }

    /// The model stage's view of this scenario.
    pub fn model_spec(&self) -> ModelSpec<'_> {
        ModelSpec {
            structure: &self.structure,
            loads: &self.loads,
            speed: self.speed,
            probes: &self.probes,
            track: self.track.as_ref(),
            zones: &self.zones,
            controls: &self.controls,
            gravity: self.gravity,
            structure_weight: self.structure_weight,
            vehicles: &self.vehicles,
            train: self.train.as_ref(),
            contact: &self.contact,
            share: self.share,
            envelopes: &self.envelopes,
            damping: &self.damping,
            wheel_states: self.output.wheels,
            derived_probes: self
                .criteria
                .iter()
                .enumerate()
                .flat_map(|(i, c)| {
                    let at = KeyPath::root().key("criteria").index(i);
                    c.probes().into_iter().map(move |p| (at.clone(), p))
                })
                .collect(),
        }
    }

    /// This scenario under a load case: its library train, speed (an explicit `duration`
    /// scaled so that the run covers the same distance) or random irregularity's seed
    /// replaced, as a study's cases and a speed sweep run it.
    pub fn with_case(&self, case: &crate::study::LoadCase) -> Scenario {
        let mut s = self.clone();
        if let (Some(name), Some(train)) = (&case.train, s.train.as_mut()) {
            train.name = name.clone();
        }
        if let Some(v) = case.speed {
            if let Some(d) = s.analysis.duration.as_mut() {
                *d *= self.speed / v;
            }
            s.speed = v;
        }
        if let Some(reseeded) = case.seed.and_then(|seed| s.contact.irregularity.with_seed(seed)) {
            s.contact.irregularity = reseeded;
        }
        s
    }

    /// Every semantic problem of the scenario (empty = consistent). Parsing through
    /// [`crate::diagnostics`] runs this too and locates each problem in the file.
    pub fn validate(&self) -> Vec<Issue> {
        let root = KeyPath::root();
        let spec = self.model_spec();
        let mut v = spec.validate();
        if let Some(o) = &self.optimise {
            let context = crate::study::StudyContext {
                controls: &self.controls,
                criteria: self.criteria.iter().map(|c| c.name()).collect(),
                has_train: self.train.is_some(),
                has_random_profile: self.contact.irregularity.seed().is_some(),
                time_step: self.analysis.time_step,
                rail_element_length: self.track.as_ref().map(|t| t.rail_element_length),
            };
            v.extend(o.validate(&context, &root.key("optimise")));
        }
        let a = root.key("analysis");
        require_positive(&mut v, a.key("time_step"), self.analysis.time_step, "time step (s)");
        if let Some(d) = self.analysis.duration {
            require_positive(&mut v, a.key("duration"), d, "duration (s)");
        }
        if !(self.analysis.free_vibration.is_finite() && self.analysis.free_vibration >= 0.0) {
            v.push(Issue::new(a.key("free_vibration"), "free-vibration time must be ≥ 0 s"));
        }
        require_positive(
            &mut v,
            a.key("divergence_limit"),
            self.analysis.divergence_limit,
            "divergence limit (m)",
        );
        v.extend(self.analysis.integrator.validate(&a.key("integrator")));
        let mut names = Vec::new();
        for (i, c) in self.criteria.iter().enumerate() {
            let p = root.key("criteria").index(i);
            v.extend(c.validate(&p));
            let n = c.name();
            require_output_name(&mut v, p.key("name"), &n, "criterion name");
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
