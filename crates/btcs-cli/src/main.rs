//! `btcs` — the command line of the bridge–track–car system engine.

#![forbid(unsafe_code)]

use btcs_cli::spread::Spread;
use btcs_cli::{optimise, plot, plugins, sweep};

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use btcs::diagnostics::{self, ScenarioError};
use btcs::integrators::{Observer, State};
use btcs::model::registry;
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use miette::{LabeledSpan, MietteDiagnostic, NamedSource, Report};

/// Writes a line to standard output. A closed pipe (`btcs schema | head`) ends the program
/// quietly with success, as the reader asked for no more; another write error is reported.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout().lock(), $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
            eprintln!("btcs: cannot write to standard output: {e}");
            std::process::exit(1);
        }
    }};
}

/// Simulate and optimise the vertical dynamics of bridge–track–car systems.
#[derive(Parser)]
#[command(name = "btcs", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and write DIR/histories.csv and DIR/summary.json.
    Simulate {
        /// Scenario file (TOML, or JSON by extension).
        file: PathBuf,
        /// Output directory (replaced atomically when the run succeeds).
        #[arg(long, short)]
        out: PathBuf,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Override a key of the scenario, `--set analysis.time_step=1e-4` (the key path as
        /// `btcs check` names it, the value in TOML), or a controlling function from a CSV file
        /// of `x,value` rows (or a study's `function,x,value` file), `--set gamma=pads.csv`
        /// (gamma, delta or alpha). Repeatable, applied in order.
        #[arg(long = "set", value_name = "KEY=VALUE|NAME=FILE")]
        set: Vec<String>,
        /// Also draw the figures (PNG and SVG) and write DIR/report.md.
        #[arg(long)]
        plots: bool,
        /// Vehicle the figures show (default `car2`, else the first).
        #[arg(long)]
        vehicle: Option<String>,
        /// Histories as `csv` (histories.csv) or `parquet` (histories.parquet, for large
        /// runs; the CSV is still streamed while the run goes, then replaced).
        #[arg(long, value_enum, default_value_t = HistoryFormat::Csv)]
        format: HistoryFormat,
        /// Exit with status 2 when a constraint fails (the results are written all the same).
        #[arg(long)]
        strict: bool,
    },
    /// Solve the static equilibrium under everything standing at t = 0 (self-weight, loads,
    /// vehicles) and write DIR/beams.csv (deflection, rotation, moment at every node),
    /// DIR/layers.csv (every support's closure and force), DIR/wheels.csv and
    /// DIR/summary.json.
    Static {
        /// Scenario file (TOML, or JSON by extension).
        file: PathBuf,
        /// Output directory (replaced atomically when the solve succeeds).
        #[arg(long, short)]
        out: PathBuf,
        /// Override a key or a controlling function (as for `simulate`).
        #[arg(long = "set", value_name = "KEY=VALUE|NAME=FILE")]
        set: Vec<String>,
        /// No messages but warnings and errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Draw the figures of a finished run and write DIR/report.md.
    Plot {
        /// Run directory (with histories.csv and summary.json).
        dir: PathBuf,
        /// Vehicle the figures show (default `car2`, else the first).
        #[arg(long)]
        vehicle: Option<String>,
    },
    /// Run a scenario over a range of speeds (and trains) in parallel: DIR/sweep.csv, the
    /// envelope over the trains, resonance curves and report.md.
    Sweep {
        /// Scenario file.
        file: PathBuf,
        /// Speeds in km/h as FROM:TO:STEP, e.g. 200:420:5.
        #[arg(long)]
        speeds: String,
        /// Library trains replacing the scenario's [train], comma-separated; `hslm-a` is the
        /// ten HSLM-A trains of EN 1991-2.
        #[arg(long)]
        trains: Option<String>,
        /// Output directory (replaced atomically).
        #[arg(long, short)]
        out: PathBuf,
        /// Worker threads (default: one per core). Results do not depend on it.
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Override a key or a controlling function (as for `simulate`).
        #[arg(long = "set", value_name = "KEY=VALUE|NAME=FILE")]
        set: Vec<String>,
    },
    /// Optimise the scenario's controlling functions (its [optimise] study) with NSGA-II:
    /// DIR/pareto.csv, history.csv, compromise.csv, figures, before/after runs, report.md.
    Optimise {
        /// Scenario file with an [optimise] section.
        file: PathBuf,
        /// Output directory (holds the checkpoint).
        #[arg(long, short)]
        out: PathBuf,
        /// Continue from DIR/checkpoint.json.
        #[arg(long)]
        resume: bool,
        /// Start a new study in a DIR that holds one (its files are removed first); without
        /// it a fresh start over an existing study is refused.
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// Stop after this many generations in this invocation (the checkpoint stays).
        #[arg(long, value_name = "N")]
        stop_after: Option<usize>,
        /// The search's budget: passages in all (`--budget 480`) or wall time for this
        /// invocation (`--budget 50min`, `3000s`, `1.5h`). No generation begins that would
        /// pass it; the results are then written for the designs evaluated (resume with a
        /// larger budget to go on). The final runs of the initial and chosen designs come after it.
        #[arg(long, value_name = "PASSAGES|TIME", value_parser = optimise::Budget::parse)]
        budget: Option<optimise::Budget>,
        /// Override a key (`--set KEY=VALUE`) or start from a controlling function in a CSV
        /// file (`--set gamma=compromise-gamma.csv`), as for `simulate`.
        #[arg(long = "set", value_name = "KEY=VALUE|NAME=FILE")]
        set: Vec<String>,
        /// Worker threads (default: one per core). Results do not depend on it.
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run the scenario over N realisations of its random rail profile in parallel:
    /// DIR/realisations.csv, statistics.csv (mean, σ, percentiles of every criterion),
    /// constraints.csv (probability of violation with its 95 % Wilson interval),
    /// convergence.csv and figure, summary.json, report.md.
    Montecarlo {
        /// Scenario file with a `random` irregularity and criteria.
        file: PathBuf,
        /// Number of realisations.
        #[arg(long, short = 'n')]
        realisations: usize,
        /// Seed of realisation 1 (realisation k uses seed + k − 1); default the scenario's.
        #[arg(long)]
        seed: Option<u64>,
        /// A scenario key drawn anew in every realisation: `KEY=normal(MEAN, SD)` or
        /// `KEY=uniform(LOW, HIGH)`, e.g. `--scatter speed=normal(83.3,1.5)`. Repeatable.
        #[arg(long = "scatter", value_name = "KEY=DIST")]
        scatter: Vec<String>,
        /// Output directory (replaced atomically).
        #[arg(long, short)]
        out: PathBuf,
        /// Worker threads (default: one per core). Results do not depend on it.
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Override a key or a controlling function (as for `simulate`).
        #[arg(long = "set", value_name = "KEY=VALUE|NAME=FILE")]
        set: Vec<String>,
    },
    /// Validate a scenario file without running it.
    Check {
        /// Scenario file (TOML, or JSON by extension).
        file: PathBuf,
        /// Override a key or a controlling function (as for `simulate`).
        #[arg(long = "set", value_name = "KEY=VALUE|NAME=FILE")]
        set: Vec<String>,
    },
    /// List the registered plugins by kind, with their parameters and units.
    Plugins,
    /// Print the JSON Schema of scenario files.
    Schema,
    /// List the library trains with their key figures.
    Trains,
}

fn main() -> ExitCode {
    plugins::link_all();
    let cli = Cli::parse();
    // Under `mpirun` (feature `mpi`), rank 0 runs the command and the other ranks evaluate
    // what it shares out (`cluster.rs`, docs/cluster.md).
    #[cfg(feature = "mpi")]
    let master = match btcs_cli::cluster::start() {
        Ok(btcs_cli::cluster::Role::Worker(w)) => return mpi_worker(&w, cli.command),
        Ok(btcs_cli::cluster::Role::Master(m)) => Some(std::cell::RefCell::new(m)),
        Ok(btcs_cli::cluster::Role::Alone) => None,
        Err(e) => {
            eprintln!("btcs: MPI: {e}");
            return ExitCode::FAILURE;
        }
    };
    #[cfg(feature = "mpi")]
    let spread = |jobs: usize| match &master {
        Some(m) => {
            // The master's own evaluations run on the global pool, its MPI calls on this thread.
            let _ = rayon::ThreadPoolBuilder::new().num_threads(jobs).build_global();
            Spread::Ranks(m)
        }
        None => Spread::Threads(jobs),
    };
    #[cfg(not(feature = "mpi"))]
    let spread = Spread::Threads;
    let result = match cli.command {
        Command::Simulate { file, out, quiet, set, plots, vehicle, format, strict } => {
            match simulate(&file, &out, quiet, &set, plots.then_some(vehicle.as_deref()), format) {
                Ok(false) if strict => return ExitCode::from(2),
                Ok(_) => Ok(()),
                Err(e) => Err(e),
            }
        }
        Command::Static { file, out, set, quiet } => static_state(&file, &out, &set, quiet),
        Command::Plot { dir, vehicle } => plot_dir(&dir, vehicle.as_deref()),
        Command::Optimise { file, out, resume, force, stop_after, budget, set, jobs, quiet } => (|| {
            let _lock = lock_out(&out, &file, &set)?;
            optimise::prepare_study_dir(&out, resume, force).map_err(|e| vec![Report::msg(e)])?;
            let s = load(&file, &set)?;
            let spec = s.optimise.clone().ok_or_else(|| {
                vec![Report::msg(format!("{}: no [optimise] section: nothing to optimise", file.display()))]
            })?;
            let provenance = btcs::output::Provenance { scenario: &s, source: Some(&file), overrides: &set };
            let how = optimise::Invocation { resume, stop_after, budget, jobs, quiet, provenance };
            match spread(jobs) {
                #[cfg(feature = "mpi")]
                Spread::Ranks(m) => {
                    optimise::optimise_with(&s, &spec, &out, &how, &btcs_cli::cluster::MasterEvaluator(m))
                }
                _ => optimise::optimise(&s, &spec, &out, &how),
            }
            .map_err(|e| vec![Report::msg(format!("{}: {e}", file.display()))])
        })(),
        Command::Sweep { file, speeds, trains, out, jobs, quiet, set } => (|| {
            let _lock = lock_out(&out, &file, &set)?;
            let s = load(&file, &set)?;
            let (speeds, trains) = sweep_cases_args(&speeds, trains.as_deref())?;
            let provenance = btcs::output::Provenance { scenario: &s, source: Some(&file), overrides: &set };
            sweep::sweep_with(&s, &speeds, &trains, &spread(jobs), quiet, &out, &provenance)
                .map_err(|e| vec![Report::msg(format!("{}: {e}", file.display()))])
        })(),
        Command::Montecarlo { file, realisations, seed, scatter, out, jobs, quiet, set } => (|| {
            let _lock = lock_out(&out, &file, &set)?;
            let s = load(&file, &set)?;
            // Checked and assembled once before the realisations: a mistake in the file is
            // reported with its line, not N times.
            prepare(&file, &s)?;
            let provenance = btcs::output::Provenance { scenario: &s, source: Some(&file), overrides: &set };
            let scatters = scatter_args(&scatter)?;
            let study = btcs_cli::montecarlo::Study { realisations, seed, scatters: &scatters };
            btcs_cli::montecarlo::montecarlo_with(&s, &study, &spread(jobs), quiet, &out, &provenance)
                .map(|_| ())
                .map_err(|e| vec![Report::msg(format!("{}: {e}", file.display()))])
        })(),
        Command::Check { file, set } => check(&file, &set),
        Command::Plugins => {
            print_plugins();
            Ok(())
        }
        Command::Trains => {
            print_trains();
            Ok(())
        }
        Command::Schema => {
            out!("{}", serde_json::to_string_pretty(&diagnostics::scenario_schema()).unwrap_or_default());
            Ok(())
        }
    };
    exit_with(result, "")
}

type CliResult = Result<(), Vec<Report>>;

/// The exit code of a command's result, its reports written to stderr after `prefix`.
fn exit_with(result: CliResult, prefix: &str) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(reports) => {
            for r in reports {
                eprintln!("{prefix}{r:?}");
            }
            ExitCode::FAILURE
        }
    }
}

/// `--speeds` and `--trains` of a sweep.
fn sweep_cases_args(speeds: &str, trains: Option<&str>) -> Result<(Vec<f64>, Vec<String>), Vec<Report>> {
    let speeds = sweep::parse_speeds(speeds).map_err(|e| vec![Report::msg(e)])?;
    let trains = match trains {
        Some(t) => sweep::parse_trains(t).map_err(|e| vec![Report::msg(e)])?,
        None => vec![],
    };
    Ok((speeds, trains))
}

/// `--scatter` arguments of a Monte Carlo.
fn scatter_args(scatter: &[String]) -> Result<Vec<btcs_cli::montecarlo::Scatter>, Vec<Report>> {
    scatter
        .iter()
        .map(|a| btcs_cli::montecarlo::Scatter::parse(a))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| vec![Report::msg(e)])
}

/// A rank other than 0 of an MPI job: builds the same problem as rank 0 from the same files
/// and computes what rank 0 shares out, writing nothing; for a command that shares nothing,
/// waits for rank 0 to finish.
#[cfg(feature = "mpi")]
fn mpi_worker(w: &btcs_cli::cluster::Worker, command: Command) -> ExitCode {
    let pool = |jobs: usize| {
        let _ = rayon::ThreadPoolBuilder::new().num_threads(jobs).build_global();
    };
    let served: CliResult = match command {
        Command::Optimise { file, set, jobs, .. } => (|| {
            pool(jobs);
            let s = load(&file, &set)?;
            let spec = s.optimise.clone().ok_or_else(|| vec![Report::msg("no [optimise] section")])?;
            w.serve_problem(&btcs::optimise::ScenarioProblem::new(&s, &spec));
            Ok(())
        })(),
        Command::Sweep { file, speeds, trains, jobs, set, .. } => (|| {
            pool(jobs);
            let s = load(&file, &set)?;
            let (speeds, trains) = sweep_cases_args(&speeds, trains.as_deref())?;
            let cases = sweep::cases(&s, &speeds, &trains).map_err(|e| vec![Report::msg(e)])?;
            let run = |k: usize| sweep::run_case(&s, !trains.is_empty(), &cases[k]);
            w.serve(&btcs_cli::spread::task_bytes(&run));
            Ok(())
        })(),
        Command::Montecarlo { file, seed, scatter, jobs, set, .. } => (|| {
            pool(jobs);
            let s = load(&file, &set)?;
            let base = btcs_cli::montecarlo::base_seed(&s, seed).map_err(|e| vec![Report::msg(e)])?;
            let scatters = scatter_args(&scatter)?;
            let run = |k: usize| btcs_cli::montecarlo::realisation(&s, base, k + 1, &scatters);
            w.serve(&btcs_cli::spread::task_bytes(&run));
            Ok(())
        })(),
        _ => {
            w.idle();
            Ok(())
        }
    };
    // Rank 0 reads the same files and reports the same mistake; a worker says it once.
    exit_with(served, "btcs (MPI worker): ")
}

/// Reads the scenario `file` with its `--set` overrides (`btcs::source::load`).
fn load(file: &Path, overrides: &[String]) -> Result<btcs::Scenario, Vec<Report>> {
    use btcs::source::LoadError;
    btcs::source::load(&btcs::source::Source::File(file), overrides).map_err(|e| match e {
        LoadError::Scenario { error, rewritten_by } if !rewritten_by.is_empty() => {
            let mut r = vec![Report::msg(format!(
                "{} with --set {} (the lines below are those of the file as rewritten):",
                file.display(),
                rewritten_by.join(", ")
            ))];
            r.extend(scenario_reports(error));
            r
        }
        LoadError::Scenario { error, .. } => scenario_reports(error),
        LoadError::AfterOverrides { overrides, issues } => issues
            .into_iter()
            .map(|i| Report::msg(format!("after --set {}: {i}", overrides.join(", "))))
            .collect(),
        e => vec![Report::msg(e.to_string())],
    })
}

/// One miette report per located problem, each with the offending line underlined.
/// Assembles a loaded scenario; what the assembly finds wrong in the file is located in it.
fn prepare<'s>(file: &Path, s: &'s btcs::Scenario) -> Result<btcs::Prepared<'s>, Vec<Report>> {
    btcs::prepare(s).map_err(|e| match e {
        btcs::RunError::Invalid(issues) | btcs::RunError::Model(btcs::model::ModelError::Invalid(issues)) => {
            scenario_reports(diagnostics::locate(file, issues))
        }
        e => vec![Report::msg(e.to_string())],
    })
}

fn scenario_reports(e: ScenarioError) -> Vec<Report> {
    match e {
        ScenarioError::Invalid { file, source_text, diagnostics } => diagnostics
            .into_iter()
            .map(|d| {
                let mut m = MietteDiagnostic::new(d.to_string()).with_code("btcs::scenario");
                if let Some(span) = d.span.clone() {
                    let label = if d.key.is_empty() { "here".to_string() } else { format!("`{}`", d.key) };
                    m = m.with_label(LabeledSpan::at(span, label));
                }
                Report::new(m).with_source_code(NamedSource::new(file.clone(), source_text.clone()))
            })
            .collect(),
        // `Io` and any later kind: its message.
        e => vec![Report::msg(e.to_string())],
    }
}

fn check(file: &Path, overrides: &[String]) -> CliResult {
    let s = load(file, overrides)?;
    let prepared = prepare(file, &s)?;
    for w in &prepared.warnings {
        eprintln!("btcs: warning: {w}");
    }
    out!(
        "{}: ok — {} beams, {} DOF, {} loads, {} probes, {} steps of {} s; structure: {}",
        file.display(),
        prepared.model.structure.beams.len(),
        prepared.model.structure.dim(),
        s.loads.len(),
        s.probes.len(),
        prepared.steps,
        s.analysis.time_step,
        s.share.describe()
    );
    Ok(())
}

/// `btcs static`: the static equilibrium into `out`.
fn static_state(file: &Path, out: &Path, overrides: &[String], quiet: bool) -> CliResult {
    let _lock = lock_out(out, file, overrides)?;
    let s = load(file, overrides)?;
    let prepared = prepare(file, &s)?;
    for w in &prepared.warnings {
        eprintln!("btcs: warning: {w}");
    }
    let provenance = btcs::output::Provenance { scenario: &s, source: Some(file), overrides };
    let outcome = btcs::statics::static_into(prepared, out, &provenance).map_err(|e| match e {
        btcs::output::RunDirError::Run(e) => vec![Report::msg(format!("{}: {e}", file.display()))],
        e => vec![Report::msg(e.to_string())],
    })?;
    if !quiet {
        let p = &outcome.profile;
        for b in &p.beams {
            let (k, w) = b
                .displacement
                .iter()
                .enumerate()
                .fold((0, f64::INFINITY), |m, (k, &w)| if w < m.1 { (k, w) } else { m });
            eprintln!("  {}: lowest w = {:.4} mm at x = {:.3} m", b.beam, 1e3 * w, b.x[k]);
        }
        for (layer, total) in p.layer_totals() {
            eprintln!("  {layer}: carries {:.3} kN in all", 1e-3 * total);
        }
        eprintln!("static state, {} DOF, {:.2} s → {}", outcome.dofs, outcome.wall_s, out.display());
    }
    Ok(())
}

/// Figures and report of an existing run directory.
fn plot_dir(dir: &Path, vehicle: Option<&str>) -> CliResult {
    let data = plot::RunData::read(dir).map_err(|e| vec![Report::msg(e)])?;
    let n = plot::write_figures_and_report(&data, dir, vehicle).map_err(|e| vec![Report::msg(e)])?;
    eprintln!("{n} figures and report.md → {}", dir.display());
    Ok(())
}

/// Checks `--out` and takes its lock for the whole run, before anything is computed: the
/// scenario `file` and the CSV files of `--set NAME=FILE` are inputs it must not hold.
fn lock_out(out: &Path, file: &Path, overrides: &[String]) -> Result<btcs::out_dir::Lock, Vec<Report>> {
    let files = btcs::source::Source::File(file).input_files(overrides);
    let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    btcs::out_dir::Lock::acquire(out, &inputs).map_err(|e| vec![Report::msg(e.to_string())])
}

/// `plots`: `Some(vehicle)` to draw the figures into the run directory before it appears.
/// Returns whether every constraint passed.
fn simulate(
    file: &Path,
    out: &Path,
    quiet: bool,
    overrides: &[String],
    plots: Option<Option<&str>>,
    format: HistoryFormat,
) -> Result<bool, Vec<Report>> {
    let _lock = lock_out(out, file, overrides)?;
    let s = load(file, overrides)?;
    let phase = |what: &str| {
        if !quiet {
            eprintln!("btcs: {what}");
        }
    };
    phase("assembling the model");
    let prepared = prepare(file, &s)?;
    // Always, also with -q: like a failed constraint, a doubtful set-up must not look clean.
    for w in &prepared.warnings {
        eprintln!("btcs: warning: {w}");
    }
    phase(&format!(
        "{} DOF; static state, then {} steps of {} s",
        prepared.model.structure.dim(),
        prepared.steps,
        s.analysis.time_step
    ));
    let mut progress = Progress::new(prepared.steps as u64, quiet);
    let provenance = btcs::output::Provenance { scenario: &s, source: Some(file), overrides };
    let outcome = btcs::output::run_into(prepared, out, &provenance, &mut progress, |tmp, outcome| {
        if format == HistoryFormat::Parquet {
            write_parquet(tmp, outcome)?;
        }
        match plots {
            None => Ok(()),
            Some(vehicle) => {
                phase("drawing the figures");
                let data = plot::RunData::from_outcome(outcome, &s.title);
                plot::write_figures_and_report(&data, tmp, vehicle).map(|_| ()).map_err(std::io::Error::other)
            }
        }
    })
    .map_err(|e| match e {
        btcs::output::RunDirError::Run(e) => vec![Report::msg(format!("{}: {e}", file.display()))],
        e => vec![Report::msg(e.to_string())],
    })?;
    // The constraints' verdicts, always (also with -q): a failed constraint must not look
    // like a clean run.
    let verdicts = optimise::verdicts(&outcome, "FAIL");
    let feasible = outcome.criteria.iter().all(|c| c.limits.check(c.value).iter().all(|k| k.pass));
    if !quiet {
        eprintln!(
            "{} steps, {} DOF, {:.2} s → {}",
            outcome.run.steps,
            outcome.run.dofs,
            outcome.run.wall_s,
            out.display()
        );
    }
    if !verdicts.is_empty() {
        let head = if feasible { "constraints: all pass" } else { "constraints: FAILED" };
        eprintln!("{head} — {}", verdicts.join("; "));
    }
    Ok(feasible)
}

/// Replaces the streamed `histories.csv` in `dir` by `histories.parquet`.
#[cfg(feature = "parquet")]
fn write_parquet(dir: &Path, outcome: &btcs::Outcome) -> std::io::Result<()> {
    btcs::parquet::write_histories(&dir.join("histories.parquet"), outcome)?;
    std::fs::remove_file(dir.join("histories.csv"))
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(_dir: &Path, _outcome: &btcs::Outcome) -> std::io::Result<()> {
    Err(std::io::Error::other("this btcs was built without Parquet support (the `parquet` feature)"))
}

/// How the histories of a run are written.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum HistoryFormat {
    /// `histories.csv`.
    Csv,
    /// `histories.parquet`.
    Parquet,
}

/// A progress bar on stderr that appears only for runs longer than about a second; where
/// stderr is not a terminal (a cluster job's log, a pipe) plain lines instead, one per tenth
/// of the run and at most one every two seconds.
struct Progress {
    bar: ProgressBar,
    started: Instant,
    shown: bool,
    quiet: bool,
    /// Plain lines instead of a bar.
    plain: bool,
    steps: u64,
    /// The next tenth of the run to report, and when the last line was written.
    next_tenth: u64,
    last_line: Instant,
}

impl Progress {
    fn new(steps: u64, quiet: bool) -> Self {
        let bar = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps, t = {msg} ({eta} left)",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let plain = !std::io::stderr().is_terminal();
        let now = Instant::now();
        Self { bar, started: now, shown: false, quiet, plain, steps, next_tenth: 1, last_line: now }
    }

    /// One plain progress line, when the run has passed its next tenth.
    fn line(&mut self, step: usize, t: f64) {
        let done = step as u64 * 10;
        if done < self.next_tenth * self.steps.max(1) {
            return;
        }
        self.next_tenth = done / self.steps.max(1) + 1;
        let elapsed = self.started.elapsed();
        if elapsed < Duration::from_secs(1) || self.last_line.elapsed() < Duration::from_secs(2) {
            return;
        }
        self.last_line = Instant::now();
        let fraction = step as f64 / self.steps.max(1) as f64;
        let left = elapsed.as_secs_f64() * (1.0 - fraction) / fraction.max(1e-9);
        eprintln!(
            "btcs: step {step}/{} ({:.0} %), t = {t:.3} s, {:.1} s elapsed, about {left:.0} s left",
            self.steps,
            100.0 * fraction,
            elapsed.as_secs_f64()
        );
    }
}

impl Observer for Progress {
    fn finish(&mut self, _step: usize, _t: f64, _state: &State) {
        self.bar.finish_and_clear();
    }
    fn observe(&mut self, step: usize, t: f64, _state: &State) -> ControlFlow<()> {
        if step.is_multiple_of(512) && !self.quiet {
            if self.plain {
                self.line(step, t);
                return ControlFlow::Continue(());
            }
            if !self.shown && self.started.elapsed() > Duration::from_secs(1) {
                self.bar.set_draw_target(ProgressDrawTarget::stderr());
                self.shown = true;
            }
            // Only a visible bar costs a message (and its allocation).
            if self.shown {
                self.bar.set_position(step as u64);
                self.bar.set_message(format!("{t:.3} s"));
            }
        }
        ControlFlow::Continue(())
    }
}

fn print_trains() {
    out!(
        "{:<16} {:>5} {:>6} {:>10} {:>16}  description",
        "name",
        "cars",
        "axles",
        "length m",
        "axle loads kN"
    );
    for t in btcs::model::trains::library() {
        let axles = t.axles();
        let loads = t.axle_loads();
        let (lo, hi) = loads.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let load = if (hi - lo).abs() < 1.0 {
            format!("{:.1}", hi / 1e3)
        } else {
            format!("{:.1}–{:.1}", lo / 1e3, hi / 1e3)
        };
        let length = axles.last().copied().unwrap_or(0.0);
        out!(
            "{:<16} {:>5} {:>6} {:>10.3} {:>16}  {}",
            t.name,
            t.cars(),
            axles.len(),
            length,
            load,
            t.description
        );
    }
    out!(
        "\nlength: first to last axle; axle loads: the whole axle (both wheels). Multi-body trains run as\n10-DOF cars, HSLM-A trains as moving axle forces. With `share = \"one-rail\"` (the default:\nthe structure is one rail's share) half of every axle load, car mass, stiffness and damping\nreaches the model, e.g. 85 kN per HSLM wheel; with `share = \"whole-track\"` all of it."
    );
}

fn print_plugins() {
    let mut last_kind = "";
    for d in registry::plugins() {
        if d.kind != last_kind {
            out!("\n{}:", d.kind);
            last_kind = d.kind;
        }
        out!("  {:<30} {}", d.name, d.summary);
        let mut generator = schemars::SchemaGenerator::default();
        let schema = (d.schema)(&mut generator).to_value();
        let required: Vec<&str> = schema
            .get("required")
            .and_then(|r| r.as_array())
            .map(|r| r.iter().filter_map(|x| x.as_str()).collect())
            .unwrap_or_default();
        if let Some(props) = schema.get("properties").and_then(|p| p.as_object()) {
            for (k, v) in props {
                let desc = v.get("description").and_then(|x| x.as_str()).unwrap_or("");
                let opt = if required.contains(&k.as_str()) { "" } else { " (optional)" };
                out!("      {k}{opt}: {}", desc.replace('\n', " "));
            }
        }
        out!("      example: {}", d.example);
    }
    // The optimisation stage's plugins: search algorithms (`[optimise] algorithm = "…"`; their
    // settings are the section's population, seed and weights).
    out!("\nalgorithm:");
    for a in btcs::opt::search::algorithms() {
        out!("  {:<30} {}", a.name, a.summary);
        out!("      example: [optimise] algorithm = \"{}\"", a.name);
    }
}
