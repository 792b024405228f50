//! `btcs._btcs`: the engine's entry points for the Python package (`python/btcs/`).
//!
//! The Python layer turns paths, TOML strings and dicts into a (kind, text, name) triple and
//! `set={...}` into `--set` arguments; everything else — reading, overrides, validation, the
//! run, the output directory — is the engine's own code, the same the command line runs, so
//! the numbers are the same bit for bit. Runs release the GIL; a Ctrl-C in Python stops a
//! run at its next check (every few thousand steps) without writing its output directory.

#![forbid(unsafe_code)]

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use btcs::diagnostics::{Format, ScenarioError};
use btcs::integrators::{Observer, State};
use btcs::opt::{Domain, Problem, Sense};
use btcs::optimise::ScenarioProblem;
use btcs::source::{LoadError, Source};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

/// The scenario named by the Python layer: `kind` is `path`, `toml` or `json`.
fn source<'a>(kind: &str, text: &'a str, name: &'a str) -> PyResult<Source<'a>> {
    Ok(match kind {
        "path" => Source::File(Path::new(text)),
        "toml" => Source::Text { text, name, format: Format::Toml },
        "json" => Source::Text { text, name, format: Format::Json },
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!("unknown source kind `{other}`")));
        }
    })
}

/// An instance of the exception class `name` of `btcs._errors`, built from `args`.
fn raise<'py>(py: Python<'py>, name: &str, args: impl pyo3::call::PyCallArgs<'py>) -> PyErr {
    let made = py.import("btcs._errors").and_then(|m| m.getattr(name)).and_then(|cls| cls.call1(args));
    match made {
        Ok(instance) => PyErr::from_value(instance),
        Err(e) => e,
    }
}

/// `btcs.ScenarioError` with every located problem (file, line, column, key, message).
fn scenario_error(py: Python<'_>, header: Option<String>, e: ScenarioError) -> PyErr {
    let located = match &e {
        ScenarioError::Invalid { diagnostics, .. } => diagnostics
            .iter()
            .map(|d| (d.file.clone(), d.line, d.column, d.key.clone(), d.message.clone()))
            .collect(),
        _ => Vec::new(),
    };
    let message = match header {
        Some(h) => format!("{h}\n{e}"),
        None => e.to_string(),
    };
    raise(py, "ScenarioError", (message, located))
}

fn load_error(py: Python<'_>, e: LoadError) -> PyErr {
    match e {
        LoadError::Scenario { error, rewritten_by } => {
            let header = (!rewritten_by.is_empty()).then(|| {
                format!(
                    "with set {} (the lines below are those of the document as rewritten):",
                    rewritten_by.join(", ")
                )
            });
            scenario_error(py, header, error)
        }
        e => {
            raise(py, "ScenarioError", (e.to_string(), Vec::<(String, usize, usize, String, String)>::new()))
        }
    }
}

/// `btcs.RunError` with the time, step and place where the integration stopped, when known.
fn run_error(py: Python<'_>, e: btcs::RunError) -> PyErr {
    use btcs::integrators::IntegrationError as I;
    let (time, step, location) = match &e {
        btcs::RunError::Integration(
            I::Divergence { time, step, location, .. }
            | I::Runaway { time, step, location, .. }
            | I::NotConverged { time, step, location, .. },
        ) => (Some(*time), Some(*step), Some(location.clone())),
        _ => (None, None, None),
    };
    raise(py, "RunError", (e.to_string(), time, step, location))
}

/// Loads and assembles: what `btcs check` does before it prints its line.
fn prepared<'s>(py: Python<'_>, src: &Source, s: &'s btcs::Scenario) -> PyResult<btcs::Prepared<'s>> {
    btcs::prepare(s).map_err(|e| match e {
        btcs::RunError::Invalid(issues) | btcs::RunError::Model(btcs::model::ModelError::Invalid(issues)) => {
            scenario_error(py, None, src.locate(issues))
        }
        e => run_error(py, e),
    })
}

fn load(py: Python<'_>, src: &Source, overrides: &[String]) -> PyResult<btcs::Scenario> {
    btcs::source::load(src, overrides).map_err(|e| load_error(py, e))
}

/// Stops a run when Python has a signal pending (Ctrl-C), checked every 2 048 steps.
struct Interrupt<'a> {
    stopped: &'a AtomicBool,
}

impl Observer for Interrupt<'_> {
    fn observe(&mut self, step: usize, _t: f64, _state: &State) -> ControlFlow<()> {
        if step.is_multiple_of(2048) && Python::attach(|py| py.check_signals()).is_err() {
            self.stopped.store(true, Ordering::Relaxed);
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

fn interrupted() -> PyErr {
    pyo3::exceptions::PyKeyboardInterrupt::new_err("btcs: run interrupted")
}

/// Validates a scenario as `btcs check` does; returns its key figures.
#[pyfunction]
fn check<'py>(
    py: Python<'py>,
    kind: &str,
    text: &str,
    name: &str,
    overrides: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let src = source(kind, text, name)?;
    let s = load(py, &src, &overrides)?;
    let p = prepared(py, &src, &s)?;
    let d = PyDict::new(py);
    d.set_item("beams", p.model.structure.beams.len())?;
    d.set_item("dofs", p.model.structure.dim())?;
    d.set_item("loads", s.loads.len())?;
    d.set_item("probes", s.probes.len())?;
    d.set_item("steps", p.steps)?;
    d.set_item("time_step", s.analysis.time_step)?;
    d.set_item("duration", p.duration)?;
    d.set_item("structure", s.share.describe())?;
    d.set_item("warnings", p.warnings.clone())?;
    Ok(d)
}

fn f64_bytes<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyBytes> {
    let raw: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    PyBytes::new(py, &raw)
}

/// Runs a scenario; with `out`, writes its output directory exactly as `btcs simulate --out`
/// does (with `format = "parquet"`, histories.parquet instead of histories.csv). Returns the
/// summary (JSON text), the recorded times and channels, the envelopes and their snapshots,
/// values as little-endian f64 bytes.
#[pyfunction]
#[pyo3(signature = (kind, text, name, overrides, out=None, format="csv"))]
fn simulate<'py>(
    py: Python<'py>,
    kind: &str,
    text: &str,
    name: &str,
    overrides: Vec<String>,
    out: Option<PathBuf>,
    format: &str,
) -> PyResult<Bound<'py, PyDict>> {
    if !matches!(format, "csv" | "parquet") {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "format `{format}`: expected \"csv\" or \"parquet\""
        )));
    }
    let src = source(kind, text, name)?;
    // The output directory is checked and locked before anything is read, as on the command line.
    let _lock = out.as_deref().map(|dir| lock(&src, &overrides, dir)).transpose()?;
    let s = load(py, &src, &overrides)?;
    let p = prepared(py, &src, &s)?;
    let stopped = AtomicBool::new(false);
    let outcome = match &out {
        None => {
            let mut stop = Interrupt { stopped: &stopped };
            py.detach(|| p.run(&mut stop)).map_err(|e| run_error(py, e))?
        }
        Some(dir) => {
            let provenance =
                btcs::output::Provenance { scenario: &s, source: src.file(), overrides: &overrides };
            let mut stop = Interrupt { stopped: &stopped };
            let result = py.detach(|| {
                btcs::output::run_into(p, dir, &provenance, &mut stop, |tmp, outcome| {
                    if stopped.load(Ordering::Relaxed) {
                        // Not written: an interrupted run leaves the directory as it was.
                        return Err(std::io::Error::other("interrupted"));
                    }
                    if format == "parquet" {
                        btcs::parquet::write_histories(&tmp.join("histories.parquet"), outcome)?;
                        std::fs::remove_file(tmp.join("histories.csv"))?;
                    }
                    Ok(())
                })
            });
            match result {
                Err(_) if stopped.load(Ordering::Relaxed) => return Err(interrupted()),
                Err(btcs::output::RunDirError::Run(e)) => return Err(run_error(py, e)),
                Err(e) => return Err(pyo3::exceptions::PyOSError::new_err(e.to_string())),
                Ok(o) => o,
            }
        }
    };
    if stopped.load(Ordering::Relaxed) {
        return Err(interrupted());
    }
    let d = PyDict::new(py);
    d.set_item("summary", btcs::output::summary(&outcome, &s.title).to_string())?;
    d.set_item("time", f64_bytes(py, &outcome.response.time))?;
    let channels = PyList::empty(py);
    for c in &outcome.response.channels {
        channels.append((c.name.as_str(), c.unit, f64_bytes(py, &c.values)))?;
    }
    d.set_item("channels", channels)?;
    let envelopes = PyList::empty(py);
    for e in &outcome.envelopes {
        let fields = PyDict::new(py);
        for (k, v) in
            [("x", &e.x), ("max", &e.max), ("t_max", &e.t_max), ("min", &e.min), ("t_min", &e.t_min)]
        {
            fields.set_item(k, f64_bytes(py, v))?;
        }
        envelopes.append((e.name.as_str(), e.unit, fields))?;
    }
    d.set_item("envelopes", envelopes)?;
    let snapshots = PyList::empty(py);
    for e in &outcome.envelopes {
        for snap in &e.snapshots {
            snapshots.append((
                e.name.as_str(),
                snap.requested,
                snap.time,
                f64_bytes(py, &e.x),
                f64_bytes(py, &snap.values),
            ))?;
        }
    }
    d.set_item("snapshots", snapshots)?;
    Ok(d)
}

/// `btcs static`: the static equilibrium under everything standing at t = 0; with `out`,
/// written there as the command line writes it. Returns the summary (JSON text) and the
/// three tables as columns (numbers as little-endian f64 bytes).
#[pyfunction]
#[pyo3(signature = (kind, text, name, overrides, out=None))]
fn static_state<'py>(
    py: Python<'py>,
    kind: &str,
    text: &str,
    name: &str,
    overrides: Vec<String>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let src = source(kind, text, name)?;
    let _lock = out.as_deref().map(|dir| lock(&src, &overrides, dir)).transpose()?;
    let s = load(py, &src, &overrides)?;
    let p = prepared(py, &src, &s)?;
    let outcome = match &out {
        None => py.detach(|| p.solve_static()).map_err(|e| run_error(py, e))?,
        Some(dir) => {
            let provenance =
                btcs::output::Provenance { scenario: &s, source: src.file(), overrides: &overrides };
            match py.detach(|| btcs::statics::static_into(p, dir, &provenance)) {
                Ok(o) => o,
                Err(btcs::output::RunDirError::Run(e)) => return Err(run_error(py, e)),
                Err(e) => return Err(pyo3::exceptions::PyOSError::new_err(e.to_string())),
            }
        }
    };
    let d = PyDict::new(py);
    d.set_item("summary", btcs::statics::summary(&outcome, &s.title).to_string())?;
    let pr = &outcome.profile;
    let beams = PyDict::new(py);
    let names: Vec<&str> =
        pr.beams.iter().flat_map(|b| std::iter::repeat_n(b.beam.as_str(), b.x.len())).collect();
    beams.set_item("beam", names)?;
    for (k, pick) in [
        ("x", (|b: &btcs::model::static_profile::BeamLine| &b.x) as fn(&_) -> &Vec<f64>),
        ("displacement", |b| &b.displacement),
        ("rotation", |b| &b.rotation),
        ("moment", |b| &b.moment),
    ] {
        let all: Vec<f64> = pr.beams.iter().flat_map(|b| pick(b).iter().copied()).collect();
        beams.set_item(k, f64_bytes(py, &all))?;
    }
    d.set_item("beams", beams)?;
    let layers = PyDict::new(py);
    layers.set_item("layer", pr.layers.iter().map(|l| l.layer.as_str()).collect::<Vec<_>>())?;
    for (k, pick) in [
        ("x", (|l: &btcs::model::static_profile::LayerSupport| l.x) as fn(&_) -> f64),
        ("closure", |l| l.closure),
        ("force", |l| l.force),
        ("load_per_metre", |l| l.load_per_metre),
        ("weight", |l| l.weight),
    ] {
        layers.set_item(k, f64_bytes(py, &pr.layers.iter().map(pick).collect::<Vec<_>>()))?;
    }
    d.set_item("layers", layers)?;
    let wheels = PyDict::new(py);
    wheels.set_item("vehicle", pr.wheels.iter().map(|w| w.vehicle.as_str()).collect::<Vec<_>>())?;
    wheels.set_item("wheel", pr.wheels.iter().map(|w| w.wheel).collect::<Vec<_>>())?;
    wheels.set_item("x", f64_bytes(py, &pr.wheels.iter().map(|w| w.x).collect::<Vec<_>>()))?;
    wheels.set_item("force", f64_bytes(py, &pr.wheels.iter().map(|w| w.force).collect::<Vec<_>>()))?;
    d.set_item("wheels", wheels)?;
    Ok(d)
}

/// The lock of the output directory `out`, which must not hold the run's inputs (the
/// scenario file, the CSV files of `NAME=FILE` overrides), as on the command line.
fn lock(src: &Source, overrides: &[String], out: &Path) -> PyResult<btcs::out_dir::Lock> {
    let files = src.input_files(overrides);
    let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    btcs::out_dir::Lock::acquire(out, &inputs)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))
}

/// A rayon pool of `jobs` threads (0: one per core).
fn pool(jobs: usize) -> PyResult<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// `btcs sweep`: the scenario over `speeds` (km/h) and `trains`, into `out`.
#[pyfunction]
#[pyo3(signature = (kind, text, name, overrides, speeds, trains, out, jobs=0, quiet=true))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    kind: &str,
    text: &str,
    name: &str,
    overrides: Vec<String>,
    speeds: Vec<f64>,
    trains: Vec<String>,
    out: PathBuf,
    jobs: usize,
    quiet: bool,
) -> PyResult<()> {
    let src = source(kind, text, name)?;
    let _lock = lock(&src, &overrides, &out)?;
    let s = load(py, &src, &overrides)?;
    let trains =
        btcs_cli::sweep::parse_trains(&trains.join(",")).map_err(pyo3::exceptions::PyValueError::new_err)?;
    let provenance = btcs::output::Provenance { scenario: &s, source: src.file(), overrides: &overrides };
    py.detach(|| btcs_cli::sweep::sweep(&s, &speeds, &trains, jobs, quiet, &out, &provenance)).map_err(|e| {
        raise(py, "RunError", (format!("{}: {e}", src.name()), None::<f64>, None::<usize>, None::<String>))
    })
}

/// `btcs montecarlo`: the scenario over `realisations` of its random profile, into `out`.
#[pyfunction]
#[pyo3(signature = (kind, text, name, overrides, realisations, out, seed=None, scatter=Vec::new(), jobs=0, quiet=true))]
#[allow(clippy::too_many_arguments)]
fn montecarlo(
    py: Python<'_>,
    kind: &str,
    text: &str,
    name: &str,
    overrides: Vec<String>,
    realisations: usize,
    out: PathBuf,
    seed: Option<u64>,
    scatter: Vec<String>,
    jobs: usize,
    quiet: bool,
) -> PyResult<()> {
    let src = source(kind, text, name)?;
    let _lock = lock(&src, &overrides, &out)?;
    let s = load(py, &src, &overrides)?;
    // Checked and assembled once, with located errors, before the realisations.
    prepared(py, &src, &s)?;
    let scatters = scatter
        .iter()
        .map(|a| btcs_cli::montecarlo::Scatter::parse(a))
        .collect::<Result<Vec<_>, _>>()
        .map_err(pyo3::exceptions::PyValueError::new_err)?;
    let provenance = btcs::output::Provenance { scenario: &s, source: src.file(), overrides: &overrides };
    py.detach(|| {
        btcs_cli::montecarlo::montecarlo(&s, realisations, seed, &scatters, jobs, quiet, &out, &provenance)
    })
    .map(|_| ())
    .map_err(|e| {
        raise(py, "RunError", (format!("{}: {e}", src.name()), None::<f64>, None::<usize>, None::<String>))
    })
}

/// `btcs optimise`: the scenario's `[optimise]` study, into `out` (resumable there).
#[pyfunction]
#[pyo3(signature = (kind, text, name, overrides, out, resume=false, force=false, stop_after=None, budget=None, jobs=0, quiet=true))]
#[allow(clippy::too_many_arguments)]
fn optimise(
    py: Python<'_>,
    kind: &str,
    text: &str,
    name: &str,
    overrides: Vec<String>,
    out: PathBuf,
    resume: bool,
    force: bool,
    stop_after: Option<usize>,
    budget: Option<String>,
    jobs: usize,
    quiet: bool,
) -> PyResult<()> {
    let budget = budget
        .map(|b| btcs_cli::optimise::Budget::parse(&b))
        .transpose()
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("budget: {e}")))?;
    let src = source(kind, text, name)?;
    let _lock = lock(&src, &overrides, &out)?;
    btcs_cli::optimise::prepare_study_dir(&out, resume, force)
        .map_err(pyo3::exceptions::PyOSError::new_err)?;
    let s = load(py, &src, &overrides)?;
    let Some(spec) = s.optimise.clone() else {
        return Err(raise(
            py,
            "ScenarioError",
            (
                format!("{}: no [optimise] section: nothing to optimise", src.name()),
                Vec::<(String, usize, usize, String, String)>::new(),
            ),
        ));
    };
    let provenance = btcs::output::Provenance { scenario: &s, source: src.file(), overrides: &overrides };
    let how = btcs_cli::optimise::Invocation { resume, stop_after, budget, jobs, quiet, provenance };
    py.detach(|| btcs_cli::optimise::optimise(&s, &spec, &out, &how)).map_err(|e| {
        raise(py, "RunError", (format!("{}: {e}", src.name()), None::<f64>, None::<usize>, None::<String>))
    })
}

/// A scenario's `[optimise]` study as a problem: its variables, objectives and constraints,
/// and evaluations of designs in parallel — the evaluation `btcs optimise` makes.
#[pyclass(module = "btcs._btcs", frozen)]
struct Study {
    problem: ScenarioProblem,
    pool: rayon::ThreadPool,
}

#[pymethods]
impl Study {
    #[new]
    #[pyo3(signature = (kind, text, name, overrides, jobs=0))]
    fn new(
        py: Python<'_>,
        kind: &str,
        text: &str,
        name: &str,
        overrides: Vec<String>,
        jobs: usize,
    ) -> PyResult<Self> {
        let src = source(kind, text, name)?;
        let s = load(py, &src, &overrides)?;
        let Some(spec) = s.optimise.clone() else {
            return Err(raise(
                py,
                "ScenarioError",
                (
                    format!("{}: no [optimise] section: no study to evaluate", src.name()),
                    Vec::<(String, usize, usize, String, String)>::new(),
                ),
            ));
        };
        // Assembles once so that a scenario the model refuses fails here, located.
        prepared(py, &src, &s)?;
        Ok(Self { problem: ScenarioProblem::new(&s, &spec), pool: pool(jobs)? })
    }

    /// `(name, unit, domain, lower, upper, catalogue or None)` per design variable, `domain`
    /// being `continuous`, `integer` or `catalogue`.
    #[allow(clippy::type_complexity)]
    fn variables(&self) -> Vec<(String, String, &'static str, f64, f64, Option<Vec<f64>>)> {
        self.problem
            .variables()
            .iter()
            .map(|v| {
                let (n, u) = (v.name.clone(), v.unit.clone());
                match &v.domain {
                    Domain::Continuous { lower, upper } => (n, u, "continuous", *lower, *upper, None),
                    Domain::Integer { lower, upper } => (n, u, "integer", *lower as f64, *upper as f64, None),
                    Domain::Catalogue { values } => {
                        let (lo, hi) = (values.first().copied(), values.last().copied());
                        (
                            n,
                            u,
                            "catalogue",
                            lo.unwrap_or(f64::NAN),
                            hi.unwrap_or(f64::NAN),
                            Some(values.clone()),
                        )
                    }
                }
            })
            .collect()
    }

    /// `(name, "minimise" | "maximise")` per objective.
    fn objectives(&self) -> Vec<(String, &'static str)> {
        self.problem
            .objectives()
            .iter()
            .map(|o| (o.name.clone(), if o.sense == Sense::Maximise { "maximise" } else { "minimise" }))
            .collect()
    }

    /// `(criterion, limit, "lower" | "upper")` per constraint.
    fn constraints(&self) -> Vec<(String, f64, &'static str)> {
        self.problem
            .constraints()
            .iter()
            .map(|c| (c.name.clone(), c.limit, if c.lower_bound { "lower" } else { "upper" }))
            .collect()
    }

    /// Evaluates `designs` in parallel (the GIL released); per design `(objectives,
    /// constraint values, None)` or `(None, None, error message)`. The order of the results is
    /// the designs' whatever the thread count.
    #[allow(clippy::type_complexity)]
    fn evaluate(
        &self,
        py: Python<'_>,
        designs: Vec<Vec<f64>>,
    ) -> PyResult<Vec<(Option<Vec<f64>>, Option<Vec<f64>>, Option<String>)>> {
        let n = self.problem.variables().len();
        if let Some(bad) = designs.iter().position(|d| d.len() != n) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "design {bad} has {} values; the study has {n} variables",
                designs[bad].len()
            )));
        }
        use rayon::prelude::*;
        let results: Vec<_> = py
            .detach(|| self.pool.install(|| designs.par_iter().map(|d| self.problem.evaluate(d)).collect()));
        Ok(results
            .into_iter()
            .map(|r| match r {
                Ok(e) => (Some(e.objectives), Some(e.constraints), None),
                Err(e) => (None, None, Some(e.to_string())),
            })
            .collect())
    }

    /// `design` with each value moved to its variable's domain as btcs's own optimisers
    /// do: clamped to the bounds, or the nearest catalogue value.
    fn snap(&self, design: Vec<f64>) -> Vec<f64> {
        self.problem.variables().iter().zip(design).map(|(v, x)| v.domain.nearest(x)).collect()
    }

    /// Σ|vₖ₊₁ − vₖ| over the optimised functions with `design` applied (the
    /// `total-variation` objective).
    fn total_variation(&self, design: Vec<f64>) -> f64 {
        self.problem.total_variation(&design)
    }
}

/// The train library: `(name, cars, axle positions m, each axle's load N (whole axles), description)`.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn trains() -> Vec<(String, usize, Vec<f64>, Vec<f64>, String)> {
    btcs::model::trains::library()
        .into_iter()
        .map(|t| (t.name.clone(), t.cars(), t.axles(), t.load_per_axle(), t.description.clone()))
        .collect()
}

/// The registered plugins: `(kind, name, summary, JSON Schema of the parameters, example)`.
#[pyfunction]
fn plugins() -> Vec<(String, String, String, String, String)> {
    btcs::model::registry::plugins()
        .into_iter()
        .map(|d| {
            let mut generator = schemars::SchemaGenerator::default();
            let schema = (d.schema)(&mut generator).to_value().to_string();
            (d.kind.to_string(), d.name.to_string(), d.summary.to_string(), schema, d.example.to_string())
        })
        // The optimisation stage's search algorithms, as `btcs plugins` lists them after the
        // model's plugins (their settings are `[optimise]`'s own keys: no schema of their own).
        .chain(btcs::opt::search::algorithms().into_iter().map(|a| {
            let example = format!("[optimise] algorithm = \"{}\"", a.name);
            ("algorithm".to_string(), a.name.to_string(), a.summary.to_string(), "{}".to_string(), example)
        }))
        .collect()
}

/// The JSON Schema of scenario files, as JSON text.
#[pyfunction]
fn schema() -> String {
    btcs::diagnostics::scenario_schema().to_string()
}

/// Speeds in km/h from `FROM:TO:STEP`, as `btcs sweep --speeds` reads them.
#[pyfunction]
fn parse_speeds(spec: &str) -> PyResult<Vec<f64>> {
    btcs_cli::sweep::parse_speeds(spec).map_err(pyo3::exceptions::PyValueError::new_err)
}

/// The engine's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _btcs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    btcs_cli::plugins::link_all();
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(static_state, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(optimise, m)?)?;
    m.add_function(wrap_pyfunction!(trains, m)?)?;
    m.add_function(wrap_pyfunction!(plugins, m)?)?;
    m.add_function(wrap_pyfunction!(schema, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(parse_speeds, m)?)?;
    m.add_class::<Study>()?;
    Ok(())
}
