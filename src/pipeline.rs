//! The pipeline: scenario → model assembly → time integration → response → criteria.

use btcs_criteria::{CriterionError, Span};
use btcs_integrators::model_system::ModelRecorder;
use btcs_integrators::{
    DivergenceGuard, IntegrationError, Observer, Observers, State, StepOptions, Stepper, executor,
};
use btcs_model::error::{Issue, KeyPath, ModelError};
use btcs_model::probe::ProbeKind;
use btcs_model::{Model, ProbeRecorder, Response};
use serde::Serialize;

use crate::scenario::Scenario;

/// Why a run failed.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario is inconsistent.
    #[error("invalid scenario: {}", .0.iter().map(|i| i.to_string()).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<Issue>),
    /// Model assembly failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Time integration failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// A criterion could not be evaluated.
    #[error(transparent)]
    Criterion(#[from] CriterionError),
    /// The histories could not be streamed to their sink (a full disk).
    #[error("cannot write the histories as the run goes: {0}")]
    Output(#[from] std::io::Error),
}

/// Takes the recorded histories as the run makes them (`btcs simulate` streams them to the
/// staging directory's `histories.csv`, so that a killed run leaves a readable prefix).
pub trait RecordSink {
    /// Once, before the first record: the channels of `response`.
    fn begin(&mut self, response: &Response) -> std::io::Result<()>;
    /// Record `i` of `response`: its time and every channel's value there.
    fn record(&mut self, response: &Response, i: usize) -> std::io::Result<()>;
    /// After the last record.
    fn end(&mut self) -> std::io::Result<()>;
}

/// The recorder with a sink: after every step the records it added go to the sink; a sink
/// error stops the run (reported by [`Prepared::run_streaming`]).
struct Streamed<'r, 'm> {
    inner: ModelRecorder<'m>,
    sink: Option<&'r mut dyn RecordSink>,
    written: usize,
    error: Option<std::io::Error>,
}

impl Streamed<'_, '_> {
    fn pass_on(&mut self) {
        let (Some(sink), None) = (self.sink.as_deref_mut(), &self.error) else { return };
        let r = self.inner.recorder.response();
        let result = (|| {
            if self.written == 0 && !r.time.is_empty() {
                sink.begin(r)?;
            }
            for i in self.written..r.time.len() {
                sink.record(r, i)?;
            }
            Ok(())
        })();
        self.written = r.time.len();
        self.error = result.err();
    }
}

/// Updates the envelopes at every step.
struct Envelopes<'m> {
    model: &'m Model,
    recorder: btcs_model::envelope::EnvelopeRecorder,
}

impl Observer for Envelopes<'_> {
    fn observe(&mut self, _step: usize, t: f64, s: &State) -> std::ops::ControlFlow<()> {
        if !self.recorder.is_empty() {
            self.recorder.record(&self.model.structure, t, &s.u, &s.v, &s.a);
        }
        std::ops::ControlFlow::Continue(())
    }
}

impl Observer for Streamed<'_, '_> {
    fn observe(&mut self, step: usize, t: f64, s: &State) -> std::ops::ControlFlow<()> {
        self.inner.observe(step, t, s)?;
        self.pass_on();
        if self.error.is_some() {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    }
    fn finish(&mut self, step: usize, t: f64, s: &State) {
        self.inner.finish(step, t, s);
        self.pass_on();
        if let (Some(sink), None) = (self.sink.as_deref_mut(), &self.error) {
            self.error = sink.end().err();
        }
    }
}

/// What a run was: size, step, scheme, cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunInfo {
    /// Degrees of freedom.
    pub dofs: usize,
    /// Time steps taken.
    pub steps: usize,
    /// Time step, s.
    pub dt: f64,
    /// Simulated duration, s.
    pub duration: f64,
    /// Integrator with its parameters.
    pub integrator: String,
    /// Linear solver used for the effective matrix.
    pub solver: String,
    /// Linear solves over the run: one per step for a linear system; with nonlinear forces
    /// those of the nonlinear solver, the compliance columns included.
    pub iterations: usize,
    /// Of those, the solves that computed compliance columns (once per DOF a contact or an
    /// active bed connection touches).
    pub column_solves: usize,
    /// Nonlinear points (contacts and active bed connections) solved together, on average
    /// per step (0 with the pseudo-force iteration or without nonlinear forces).
    pub active_points: f64,
    /// Refactorisations of the iteration matrix with the current tangent.
    pub refactorisations: usize,
    /// Dense factorisations of the active-set solver's cluster Jacobians over the run.
    pub cluster_factorisations: usize,
    /// Newton iterations of the active-set solver's clusters, summed over clusters and steps.
    pub newton_iterations: usize,
    /// Steps taken in halves because their nonlinear iteration did not converge.
    pub subdivided_steps: usize,
    /// Largest departure of a displacement DOF from its static state seen over the run
    /// (every 10 steps), m: its margin to `analysis.divergence_limit`.
    pub largest_departure: f64,
    /// Wall-clock time of assembly, factorisation and stepping, s.
    pub wall_s: f64,
}

/// The value of one criterion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriterionValue {
    /// Name (key in `summary.json`).
    pub name: String,
    /// Value.
    pub value: f64,
    /// SI unit.
    pub unit: String,
    /// Its limits, if it is a constraint.
    pub limits: btcs_criteria::Limits,
    /// Its plugin type (`max-body-acceleration`, …).
    pub kind: String,
    /// What it read: channels, time window, low-pass cutoff (for reports and figures).
    pub basis: btcs_criteria::Basis,
}

/// Where things are: what reports and plots need to put the histories in space.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Layout {
    /// Every vehicle (and moving-load train): its wheels run at
    /// `x = start + speed·t − offset`.
    pub vehicles: Vec<VehicleLayout>,
    /// Track zones `(name, from, to)`, m.
    pub zones: Vec<(String, f64, f64)>,
    /// The zone the bed criteria integrate over by default, m.
    pub zone_of_interest: Option<[f64; 2]>,
    /// The passage window (the train inside that zone), s: the default time window of the
    /// criteria.
    pub passage: Option<[f64; 2]>,
    /// The layer γ(x) multiplies (`pad`, `ballast`, `subgrade`, `bed`), with a track.
    pub gamma_layer: Option<String>,
    /// The controlling functions as built, at every support of `gamma_layer` (the top layer
    /// without a track's): x (m), γ, and δ (the support's bay, m).
    pub supports: Vec<[f64; 3]>,
    /// The bridge section scale α at every deck element centre: x (m), α.
    pub sections: Vec<[f64; 2]>,
    /// What the structure stands for (`one-rail`, `whole-track`): whether the forces and
    /// library loads are one rail's share or the whole track's.
    pub share: btcs_model::Share,
}

/// One vehicle's kinematics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleLayout {
    /// Name (`car2`).
    pub name: String,
    /// x of the leading wheel at t = 0, m.
    pub start: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Wheel offsets behind the leading wheel, m.
    pub wheels: Vec<f64>,
}

impl Layout {
    pub(crate) fn of(model: &Model, scenario: &Scenario) -> Self {
        let st = &model.structure;
        let cs = &st.connections;
        // The supports of the layer γ applies to: γ of another layer is 1 everywhere.
        let gamma_layer = scenario.track.as_ref().map(|t| t.gamma_layer_name().to_string());
        let shown = gamma_layer.as_deref().and_then(|l| cs.layer_index(l)).or_else(|| cs.top_layer());
        let mut supports: Vec<[f64; 3]> = cs
            .items
            .iter()
            .filter(|it| Some(it.layer) == shown)
            .map(|it| [it.x, it.gamma, it.length / it.weight])
            .collect();
        supports.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let sections = st
            .beams
            .iter()
            .filter(|b| b.name != "rail")
            .flat_map(|b| b.elements.iter().zip(&b.alpha).map(|(e, a)| [e.x_start + 0.5 * e.length, *a]))
            .collect();
        Self {
            vehicles: st
                .vehicles
                .iter()
                .map(|v| VehicleLayout {
                    name: v.name.clone(),
                    start: v.start,
                    speed: v.speed,
                    wheels: v.wheels.iter().map(|w| w.1).collect(),
                })
                .collect(),
            zones: btcs_model::track::zone_extents(&scenario.zones),
            zone_of_interest: scenario.model_spec().default_zone(),
            passage: model.passage,
            gamma_layer,
            supports,
            sections,
            share: scenario.share,
        }
    }
}

/// Everything a run produces.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Where the vehicles, zones and controlling functions are.
    pub layout: Layout,
    /// Probe histories.
    pub response: Response,
    /// Envelopes along x, in scenario order.
    pub envelopes: Vec<btcs_model::envelope::Envelope>,
    /// Criterion values, in scenario order.
    pub criteria: Vec<CriterionValue>,
    /// Run description.
    pub run: RunInfo,
    /// What the set-up found doubtful but not wrong (e.g. a contact oscillation the time step
    /// does not resolve), as sentences; also in `summary.json` when there are any.
    pub warnings: Vec<String>,
}

/// A scenario assembled and ready to integrate: the number of steps is known, so a caller can
/// size a progress display before [`Prepared::run`].
pub struct Prepared<'a> {
    scenario: &'a Scenario,
    /// The assembled model.
    pub model: Model,
    /// Number of time steps the run will take.
    pub steps: usize,
    /// Simulated duration, s.
    pub duration: f64,
    /// What the set-up found doubtful but not wrong, as sentences (`btcs check` and
    /// `btcs simulate` print them).
    pub warnings: Vec<String>,
    started: std::time::Instant,
}

/// Validates and assembles a scenario.
pub fn prepare(scenario: &Scenario) -> Result<Prepared<'_>, RunError> {
    let started = std::time::Instant::now();
    let issues = scenario.validate();
    if !issues.is_empty() {
        return Err(RunError::Invalid(issues));
    }
    let model = scenario.model_spec().build()?;
    let dt = scenario.analysis.time_step;
    let duration =
        scenario.analysis.duration.unwrap_or_else(|| model.exit_time() + scenario.analysis.free_vibration);
    if let Some(message) = model.wheels_off_rail(duration) {
        return Err(RunError::Invalid(vec![Issue::new(
            KeyPath::root().key("analysis").key("duration"),
            message,
        )]));
    }
    // What the assembled model shows wrong in the file, all of it in one report.
    let mut issues = Vec::new();
    unknown_probes(scenario, &model, &mut issues);
    windows_outside_the_run(scenario, &model, duration, &mut issues);
    moving_probes_off_their_beam(scenario, &model, duration, &mut issues);
    loads_off_their_beam(scenario, &model, duration, &mut issues);
    vehicles_beyond_their_rail(scenario, &model, &mut issues);
    if !issues.is_empty() {
        return Err(RunError::Invalid(issues));
    }
    let steps = bounded_steps(scenario, &model, duration, dt)?;
    let warnings = model.structure.unresolved_contacts(dt).iter().map(|c| c.to_string()).collect();
    Ok(Prepared { scenario, model, steps, duration, warnings, started })
}

/// Every probe a criterion reads by name must be recorded (a probe of the scenario, or a
/// channel the model records by itself, such as a wheel's contact force): otherwise the run
/// would fail only after the whole integration.
fn unknown_probes(scenario: &Scenario, model: &Model, issues: &mut Vec<Issue>) {
    let known: Vec<&str> = model.probes.iter().map(|p| p.name.as_str()).collect();
    for (i, c) in scenario.criteria.iter().enumerate() {
        for (path, name) in c.reads(&KeyPath::root().key("criteria").index(i)) {
            if !known.contains(&name.as_str()) {
                issues.push(Issue::new(
                    path,
                    format!("no probe named `{name}` is recorded; the probes are: {}", known.join(", ")),
                ));
            }
        }
    }
}

/// Every criterion's time window must meet the run: a window after its end (or a passage
/// the train does not reach in it) would give an empty history — or a zero integral, a
/// "perfect" design — after the whole integration.
fn windows_outside_the_run(scenario: &Scenario, model: &Model, duration: f64, issues: &mut Vec<Issue>) {
    let mut on_passage = Vec::new();
    for (i, c) in scenario.criteria.iter().enumerate() {
        match c.span() {
            Span::Window([a, b]) if b < 0.0 || a > duration => issues.push(Issue::new(
                KeyPath::root().key("criteria").index(i).key("window"),
                format!("the window [{a}, {b}] s lies outside the run [0, {duration}] s"),
            )),
            Span::Passage => on_passage.push(format!("`{}`", c.name())),
            _ => {}
        }
    }
    for (i, e) in scenario.envelopes.iter().enumerate() {
        for (k, &t) in e.snapshots.iter().enumerate() {
            if t > duration + 0.5 * scenario.analysis.time_step {
                issues.push(Issue::new(
                    KeyPath::root().key("envelopes").index(i).key("snapshots").index(k),
                    format!("the snapshot at {t} s lies after the end of the run ({duration} s)"),
                ));
            }
        }
    }
    if let Some([enter, _]) = model.passage.filter(|p| p[0] >= duration && !on_passage.is_empty()) {
        issues.push(Issue::new(
            KeyPath::root().key("analysis").key("duration"),
            format!(
                "the run ends at {duration} s, before the train enters the zone of interest at t = {enter:.4} s: \
                 the criteria {} read the passage and would see nothing",
                on_passage.join(", ")
            ),
        ));
    }
}

/// A probe that travels with the loads must stay on its beam for the whole run: beyond it
/// it would record zeros that look like a quiet structure.
fn moving_probes_off_their_beam(scenario: &Scenario, model: &Model, duration: f64, issues: &mut Vec<Issue>) {
    for p in &model.probes {
        let ProbeKind::MovingBeam { beam, x0, speed } = p.kind else { continue };
        let b = &model.structure.beams[beam];
        let (lo, hi) = (b.x0, b.x0 + b.length);
        let x_end = x0 + speed * duration;
        if x0.min(x_end) < lo - 1e-9 * b.length || x0.max(x_end) > hi + 1e-9 * b.length {
            let i = scenario.probes.iter().position(|s| s.name == p.name).unwrap_or(0);
            let when = if x0 < lo || x0 > hi {
                "from the start".to_string()
            } else {
                let edge = if speed > 0.0 { hi } else { lo };
                format!("from t = {:.4} s", (edge - x0) / speed)
            };
            issues.push(Issue::new(
                KeyPath::root().key("probes").index(i).key("x"),
                format!(
                    "the moving probe `{}` runs from x = {x0} m to {x_end:.3} m, off beam `{}` ([{lo}, {hi}] m) \
                     {when}, before the run ends at {duration} s: it would record zeros; start it elsewhere or \
                     shorten the run",
                    p.name, b.name
                ),
            ));
        }
    }
}

/// A moving load none of whose axles is ever on its beam during the run puts nothing on the
/// structure: a run of zeros that looks like a quiet structure (a start beyond the beam's end,
/// a sign slip). Vehicles are not held to this: off its beam a wheel runs on rigid rail, which
/// the verification cases use on purpose.
fn loads_off_their_beam(scenario: &Scenario, model: &Model, duration: f64, issues: &mut Vec<Issue>) {
    for (i, bl) in model.loads.iter().enumerate() {
        let b = &model.structure.beams[bl.beam];
        let (lo, hi) = (b.x0, b.x0 + b.length);
        let travel = model.speed * duration;
        let reaches = bl.load.offsets().iter().any(|off| {
            let from = bl.load.start() - off;
            from <= hi && from + travel >= lo
        });
        if !reaches {
            let key = if i < scenario.loads.len() {
                KeyPath::root().key("loads").index(i).key("start")
            } else {
                KeyPath::root().key("train").key("start")
            };
            let start = bl.load.start();
            issues.push(Issue::new(
                key,
                format!(
                    "no axle of this load is on beam `{}` ([{lo}, {hi}] m) during the run: the leading axle \
                     goes from x = {start} m to {:.3} m in {duration} s, so the load would put nothing on the \
                     structure; start it before the beam's end",
                    b.name,
                    start + travel
                ),
            ));
        }
    }
}

/// A vehicle whose every wheel starts past the end of its rail, moving on, never meets the
/// structure: a start beyond the track (a vehicle short of its beam stays allowed — off its
/// beam a wheel runs on rigid rail, which the verification cases use on purpose).
fn vehicles_beyond_their_rail(scenario: &Scenario, model: &Model, issues: &mut Vec<Issue>) {
    for (i, v) in model.structure.vehicles.iter().enumerate() {
        let b = &model.structure.beams[v.beam];
        let end = b.x0 + b.length;
        let rear = v.wheels.iter().map(|w| v.start - w.1).fold(f64::INFINITY, f64::min);
        if v.speed > 0.0 && rear > end {
            let key = if i < scenario.vehicles.len() {
                KeyPath::root().key("vehicles").index(i).key("start")
            } else {
                KeyPath::root().key("train").key("start")
            };
            issues.push(Issue::new(
                key,
                format!(
                    "every wheel of vehicle `{}` starts beyond the end of its rail `{}` (x = {end} m; its last \
                     wheel at {rear:.3} m) and moves away from it: it would never meet the structure",
                    v.name, b.name
                ),
            ));
        }
    }
}

/// A criterion's value, refused when it is not a finite number.
fn finite(criterion: String, value: f64) -> Result<f64, CriterionError> {
    if value.is_finite() { Ok(value) } else { Err(CriterionError::NonFinite { criterion, value }) }
}

/// Most time steps a run may take: 1e9 steps of even a one-DOF model take hours.
pub const MAX_STEPS: f64 = 1e9;

/// Most memory the recorded histories may take, bytes (16 GiB).
pub const MAX_RECORD_BYTES: f64 = 16.0 * (1u64 << 30) as f64;

/// The number of steps of a run, refused with the key to change when it is not a number, is
/// zero while a duration was asked for, exceeds [`MAX_STEPS`], or the histories it records
/// would exceed [`MAX_RECORD_BYTES`] — before anything is allocated for the run.
fn bounded_steps(scenario: &Scenario, model: &Model, duration: f64, dt: f64) -> Result<usize, RunError> {
    let at = |key: &str, message: String| {
        RunError::Invalid(vec![Issue::new(KeyPath::root().key("analysis").key(key), message)])
    };
    let ratio = duration / dt;
    if !ratio.is_finite() || ratio > MAX_STEPS {
        return Err(at(
            "duration",
            format!(
                "the run would take {ratio:.3e} steps of {dt:e} s over {duration:e} s; at most {MAX_STEPS:e} are allowed: \
                 shorten `analysis.duration` or enlarge `analysis.time_step`"
            ),
        ));
    }
    if scenario.analysis.duration.is_some() && duration > 0.0 && dt > duration {
        return Err(at("time_step", format!("the time step {dt:e} s exceeds the duration {duration:e} s")));
    }
    let steps = (ratio - 1e-9).ceil().max(0.0) as usize;
    let records = (steps / scenario.output.every.max(1) + 2) as f64;
    let bytes = records * (model.probes.len() + 1) as f64 * 8.0;
    if bytes > MAX_RECORD_BYTES {
        return Err(RunError::Invalid(vec![Issue::new(
            KeyPath::root().key("output").key("every"),
            format!(
                "recording {} probes at {records:.3e} instants would take {:.1} GiB (at most {:.0} GiB): record every n-th step",
                model.probes.len(),
                bytes / (1u64 << 30) as f64,
                MAX_RECORD_BYTES / (1u64 << 30) as f64
            ),
        )]));
    }
    Ok(steps)
}

impl Prepared<'_> {
    /// The scenario this run was prepared from.
    pub fn scenario(&self) -> &Scenario {
        self.scenario
    }

    /// Seconds since the preparation began (assembly included).
    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Integrates, records the probes, evaluates the criteria. `observer` sees every step
    /// (progress display, cancellation); pass [`btcs_integrators::NoObserver`] for none.
    pub fn run(self, observer: &mut dyn Observer) -> Result<Outcome, RunError> {
        self.run_streaming(observer, None)
    }

    /// As [`run`](Self::run), handing every record to `sink` as it is made.
    pub fn run_streaming(
        self,
        observer: &mut dyn Observer,
        sink: Option<&mut dyn RecordSink>,
    ) -> Result<Outcome, RunError> {
        let s = self.scenario;
        let dt = s.analysis.time_step;
        let n = self.model.structure.dim();
        let options = StepOptions {
            solver: s.analysis.solver,
            tolerance: s.analysis.tolerance,
            max_iterations: s.analysis.max_iterations,
            local_correction: s.analysis.local_correction,
            nonlinear: s.analysis.nonlinear_solver,
            ..StepOptions::default()
        };
        let mut initial = State::at_rest(n);
        // The static start whenever the state at rest is not the equilibrium: self-weight, a
        // nonlinear part (contact, layers), or a load standing on the structure at t = 0
        // (applied suddenly otherwise, it would set the structure vibrating about its static
        // deflection).
        let standing = {
            let mut f0 = vec![0.0; n];
            btcs_integrators::SecondOrderSystem::external_force(&self.model, 0.0, &mut f0);
            f0.iter().any(|&f| f != 0.0)
        };
        if s.analysis.static_initialisation
            && (self.model.self_weight.is_some() || self.model.nonlinear || standing)
        {
            initial.u = btcs_integrators::static_equilibrium(&self.model, 0.0, s.analysis.solver)?;
        }
        let mut stepper: Box<dyn Stepper + '_> =
            s.analysis.integrator.prepare(&self.model, dt, 0.0, initial, &options)?;
        let recorder = ProbeRecorder::new(self.model.probes.clone(), self.steps, s.output.every);
        let mut recorder =
            Streamed { inner: ModelRecorder { model: &self.model, recorder }, sink, written: 0, error: None };
        // Every displacement DOF watched against its static state (docs/time-integration.md).
        let translations = self
            .model
            .structure
            .dofs
            .iter()
            .enumerate()
            .filter(|(_, l)| l.component == btcs_model::assembly::Component::Displacement)
            .map(|(k, _)| k)
            .collect();
        let mut guard =
            DivergenceGuard::new(&self.model, &stepper.state().u, translations, s.analysis.divergence_limit);
        let mut envelopes = Envelopes {
            model: &self.model,
            recorder: btcs_model::envelope::EnvelopeRecorder::new(self.model.envelopes.clone(), dt),
        };
        let stats = {
            let mut observers: [&mut dyn Observer; 4] = [&mut guard, &mut recorder, &mut envelopes, observer];
            executor::run(stepper.as_mut(), self.steps, &mut Observers(&mut observers))?
        };
        guard.verdict()?;
        if let Some(e) = recorder.error.take() {
            return Err(RunError::Output(e));
        }
        let step_stats = stepper.stats();
        let solver = stepper.solver_name().to_string();
        drop(stepper);
        let mut response = recorder.inner.recorder.into_response();
        response.window = self.model.passage;
        if s.criteria.iter().any(|c| c.needs_bridge_frequencies()) {
            response.bridge_frequencies = self.model.bridge_frequencies().to_vec();
        }
        let mut criteria = Vec::new();
        for c in &s.criteria {
            // The plugin type through the serialised form (typetag's tag).
            let kind = serde_json::to_value(c)
                .ok()
                .and_then(|v| v["type"].as_str().map(String::from))
                .unwrap_or_default();
            criteria.push(CriterionValue {
                name: c.name(),
                value: finite(c.name(), c.evaluate(&response)?)?,
                unit: c.unit(&response),
                limits: c.limits(),
                kind,
                basis: c.basis(&response),
            });
        }
        Ok(Outcome {
            layout: Layout::of(&self.model, s),
            response,
            envelopes: envelopes.recorder.into_envelopes(),
            criteria,
            run: RunInfo {
                dofs: n,
                steps: stats.steps,
                dt,
                duration: self.duration,
                integrator: s.analysis.integrator.label(),
                solver,
                iterations: step_stats.solves,
                column_solves: step_stats.column_solves,
                active_points: step_stats.active_points as f64 / step_stats.steps.max(1) as f64,
                refactorisations: step_stats.refactorisations,
                cluster_factorisations: step_stats.cluster_factorisations,
                newton_iterations: step_stats.newton_iterations,
                subdivided_steps: step_stats.subdivided_steps,
                largest_departure: guard.largest_departure(),
                wall_s: self.started.elapsed().as_secs_f64(),
            },
            warnings: self.warnings,
        })
    }
}

/// Runs a scenario end to end without observers.
///
/// ```
/// let scenario = btcs::diagnostics::parse(r#"
///     speed = 50.0
///     [[structure.beams]]
///     name = "span"
///     length = 20.0
///     element_length = 1.0
///     element = { type = "euler-bernoulli", youngs_modulus = 3.0e10, second_moment = 2.0, mass_per_length = 10000.0 }
///     [[loads]]
///     type = "moving-force"
///     load = 1.0e5
///     [analysis]
///     time_step = 1.0e-3
///     [[probes]]
///     name = "mid"
///     x = 10.0
///     quantity = "displacement"
/// "#, "inline.toml", btcs::diagnostics::Format::Toml).unwrap();
/// let outcome = btcs::simulate(&scenario).unwrap();
/// let w = &outcome.response.channel("mid").unwrap().values;
/// let peak = w.iter().cloned().fold(0.0, f64::min);
/// let static_w = -1.0e5 * 20.0f64.powi(3) / (48.0 * 3.0e10 * 2.0);
/// assert!(peak < 0.9 * static_w); // deflects downward, by more than 90 % of the static value
/// ```
pub fn simulate(scenario: &Scenario) -> Result<Outcome, RunError> {
    prepare(scenario)?.run(&mut btcs_integrators::NoObserver)
}
