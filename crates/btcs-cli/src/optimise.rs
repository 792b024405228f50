//! `btcs optimise`: NSGA-II over a scenario's `[optimise]` study, evaluations in parallel,
//! a checkpoint after every generation (so `--resume` continues a killed run and ends with the
//! same result as an uninterrupted one), and the outputs: `pareto.csv`, `history.csv`, the
//! compromise design's controlling functions, figures, runs of the initial and compromise
//! designs with their own figures (before/after), and `report.md`.
//!
//! The loop is btcs-opt's executor; everything that observes it — progress, history,
//! checkpoints — lives here, outside the algorithm.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use btcs::opt::nsga2::{Member, Nsga2, Nsga2Settings};
use btcs::opt::pattern::{PatternSearch, PatternSettings};
use btcs::opt::{Evaluation, Optimizer, Problem, Sense, executor, pareto};
use btcs::optimise::Algorithm;
use btcs::optimise::{OptimiseSpec, ScenarioProblem};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

/// One generation's summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct HistoryRow {
    generation: usize,
    evaluations: usize,
    feasible_fraction: f64,
    /// Best value of each objective among the feasible designs of the population (as
    /// reported); `None` without a feasible design.
    best: Vec<Option<f64>>,
    /// Constraint values of the design best in the first objective (or least infeasible).
    best_constraints: Vec<f64>,
    /// Hypervolume of the feasible first front (two objectives).
    hypervolume: Option<f64>,
}

/// The search of a study, either algorithm, with what the observers need to know of it.
#[derive(Serialize, Deserialize)]
#[serde(tag = "algorithm", rename_all = "kebab-case")]
enum Search {
    Nsga2(Nsga2),
    PatternSearch(PatternSearch),
}

impl Search {
    /// The designs the outputs describe: the population, or the incumbent.
    fn members(&self) -> Vec<&Member> {
        match self {
            Search::Nsga2(o) => o.population.iter().collect(),
            Search::PatternSearch(p) => p.incumbent.iter().collect(),
        }
    }
    /// Generations (iterations) completed after the start.
    fn generation(&self) -> usize {
        match self {
            Search::Nsga2(o) => o.generation,
            Search::PatternSearch(p) => p.iteration,
        }
    }
    /// Rounds of ask/tell done, the initial one included.
    fn rounds(&self) -> usize {
        if self.members().is_empty() { 0 } else { self.generation() + 1 }
    }
    fn label(&self) -> String {
        match self {
            Search::Nsga2(o) => format!("NSGA-II, population {}", o.settings.population),
            Search::PatternSearch(p) => format!("pattern search, final step {:.2e}", p.step),
        }
    }
}

impl Optimizer for Search {
    fn ask(&mut self, problem: &dyn Problem) -> Vec<Vec<f64>> {
        match self {
            Search::Nsga2(o) => o.ask(problem),
            Search::PatternSearch(p) => p.ask(problem),
        }
    }
    fn tell(&mut self, problem: &dyn Problem, designs: Vec<Vec<f64>>, evaluations: Vec<Evaluation>) {
        match self {
            Search::Nsga2(o) => o.tell(problem, designs, evaluations),
            Search::PatternSearch(p) => p.tell(problem, designs, evaluations),
        }
    }
}

/// What a checkpoint holds.
#[derive(Serialize, Deserialize)]
struct Checkpoint {
    /// FNV-1a of the scenario as parsed: a resume with another study is refused.
    scenario_digest: u64,
    optimizer: Search,
    history: Vec<HistoryRow>,
    /// The search converged (pattern search: the step fell below its minimum).
    #[serde(default)]
    converged: bool,
    evaluations: usize,
    /// Hypervolume reference point (minimisation form), fixed after the first generation.
    reference: Option<Vec<f64>>,
}

fn digest(s: &btcs::Scenario) -> u64 {
    let text = serde_json::to_string(s).unwrap_or_default();
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// Writes `text` to `path` through a temporary file and a rename.
fn write_atomically(path: &Path, text: &str) -> Result<(), String> {
    let tmp = path.with_extension(format!("partial-{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

fn feasible(m: &Member) -> bool {
    m.violation == 0.0
}

fn history_row(
    opt: &Search,
    problem: &ScenarioProblem,
    evaluations: usize,
    reference: &Option<Vec<f64>>,
) -> HistoryRow {
    let pop = opt.members();
    let ok: Vec<&Member> = pop.iter().copied().filter(|m| feasible(m)).collect();
    let best = (0..problem.objectives().len())
        .map(|k| {
            ok.iter()
                .map(|m| m.minimised[k])
                .min_by(f64::total_cmp)
                .map(|v| if problem.objectives()[k].sense == Sense::Maximise { -v } else { v })
        })
        .collect();
    let leader = ok
        .iter()
        .min_by(|a, b| a.minimised[0].total_cmp(&b.minimised[0]))
        .copied()
        .or_else(|| pop.iter().copied().min_by(|a, b| a.violation.total_cmp(&b.violation)));
    let front: Vec<Vec<f64>> =
        pop.iter().filter(|m| m.rank == 0 && feasible(m)).map(|m| m.minimised.clone()).collect();
    HistoryRow {
        generation: opt.generation(),
        evaluations,
        feasible_fraction: ok.len() as f64 / pop.len().max(1) as f64,
        best,
        best_constraints: leader.map(|m| m.evaluation.constraints.clone()).unwrap_or_default(),
        hypervolume: reference.as_ref().and_then(|r| pareto::hypervolume(&front, r)),
    }
}

/// The compromise: among the feasible first front, the design nearest to the ideal point
/// with every objective scaled to [0, 1] over that front; the least infeasible design if none
/// is feasible.
fn compromise(opt: &Search) -> &Member {
    let all = opt.members();
    let front: Vec<&Member> = all.iter().copied().filter(|m| m.rank == 0 && feasible(m)).collect();
    if front.is_empty() {
        return all.into_iter().min_by(|a, b| a.violation.total_cmp(&b.violation)).expect("a population");
    }
    let m = front[0].minimised.len();
    let lo: Vec<f64> =
        (0..m).map(|k| front.iter().map(|p| p.minimised[k]).fold(f64::INFINITY, f64::min)).collect();
    let hi: Vec<f64> =
        (0..m).map(|k| front.iter().map(|p| p.minimised[k]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let dist = |p: &Member| -> f64 {
        (0..m)
            .map(|k| if hi[k] > lo[k] { ((p.minimised[k] - lo[k]) / (hi[k] - lo[k])).powi(2) } else { 0.0 })
            .sum()
    };
    front.into_iter().min_by(|a, b| dist(a).total_cmp(&dist(b))).expect("non-empty")
}

/// The simplest design near the compromise: among the feasible designs whose every objective
/// (minimisation form) is within `within` (a fraction) of the compromise's, the one of least
/// total variation of its knot values — a smoother, more buildable function that costs little
/// (the reference paper's figures 10–11 compare the optimum with such a simplification).
fn simplest<'a>(opt: &'a Search, problem: &ScenarioProblem, chosen: &'a Member, within: f64) -> &'a Member {
    let near =
        |m: &Member| m.minimised.iter().zip(&chosen.minimised).all(|(a, c)| *a <= c + within * c.abs());
    opt.members()
        .into_iter()
        .filter(|m| feasible(m) && near(m))
        .min_by(|a, b| problem.total_variation(&a.design).total_cmp(&problem.total_variation(&b.design)))
        .filter(|m| problem.total_variation(&m.design) < problem.total_variation(&chosen.design))
        .unwrap_or(chosen)
}

/// Makes `out` ready for a study: a fresh start over an existing study (its checkpoint) is
/// refused unless `force`, which removes the earlier study's files first, so that a new study
/// never leaves its checkpoint and history beside another one's Pareto set and report.
/// (`out` has been checked to be a btcs output or new, `out_dir.rs`.)
pub fn prepare_study_dir(out: &Path, resume: bool, force: bool) -> Result<(), String> {
    if resume || !out.join("checkpoint.json").exists() {
        return Ok(());
    }
    if !force {
        return Err(format!(
            "--out {}: holds a study (checkpoint.json): --resume to continue it, or --force to start a new one \
             (its files are removed)",
            out.display()
        ));
    }
    std::fs::remove_dir_all(out)
        .map_err(|e| format!("--out {}: cannot remove the earlier study: {e}", out.display()))
}

/// How one invocation of a study runs.
pub struct Invocation<'a> {
    /// Continue from `DIR/checkpoint.json`.
    pub resume: bool,
    /// Stop after that many generations in this invocation (what a kill does, tidily),
    /// leaving the checkpoint.
    pub stop_after: Option<usize>,
    /// Worker threads (0: one per core).
    pub jobs: usize,
    /// No progress bar or closing line.
    pub quiet: bool,
    /// What the invocation ran, written into the study directory.
    pub provenance: btcs::output::Provenance<'a>,
}

/// Runs (or resumes) the study of `scenario` into `out`.
pub fn optimise(
    scenario: &btcs::Scenario,
    spec: &OptimiseSpec,
    out: &Path,
    how: &Invocation,
) -> Result<(), String> {
    let Invocation { resume, stop_after, jobs, quiet, ref provenance } = *how;
    let problem = ScenarioProblem::new(scenario, spec);
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    // A study directory is a btcs output: later runs may replace it (out_dir.rs).
    std::fs::write(
        out.join(btcs::out_dir::MARKER),
        "written by btcs: this directory may be replaced by a later run\n",
    )
    .map_err(|e| format!("{}: {e}", out.display()))?;
    // What this invocation ran (a resumed study records the invocation that resumed it).
    provenance.write(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let ckpt_path = out.join("checkpoint.json");
    let mut state = if resume {
        let text = std::fs::read_to_string(&ckpt_path)
            .map_err(|e| format!("--resume: cannot read {}: {e}", ckpt_path.display()))?;
        let c: Checkpoint =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", ckpt_path.display()))?;
        if c.scenario_digest != digest(scenario) {
            return Err(format!("--resume: {} belongs to another scenario or study", ckpt_path.display()));
        }
        let fits = match &c.optimizer {
            Search::Nsga2(o) => o.fits(&problem),
            Search::PatternSearch(o) => o.fits(&problem),
        };
        fits.map_err(|e| format!("--resume: {} is inconsistent: {e}", ckpt_path.display()))?;
        c
    } else {
        Checkpoint {
            scenario_digest: digest(scenario),
            optimizer: match spec.algorithm {
                Algorithm::Nsga2 => Search::Nsga2(Nsga2::new(Nsga2Settings {
                    population: spec.population,
                    seed: spec.seed,
                    ..Nsga2Settings::default()
                })),
                // From the design as written (with any --set applied), refining it.
                Algorithm::PatternSearch => Search::PatternSearch(PatternSearch::new(PatternSettings {
                    start: Some(problem.design_of(scenario)),
                    weights: spec.weights.clone(),
                    ..PatternSettings::default()
                })),
            },
            converged: false,
            history: Vec::new(),
            evaluations: 0,
            reference: None,
        }
    };
    let total_rounds = spec.generations + 1;
    let done = |o: &Search| o.rounds();
    let progress = StudyProgress::new(quiet, total_rounds, done(&state.optimizer), state.evaluations);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build().map_err(|e| e.to_string())?;
    let mut this_run = 0;
    while !state.converged && done(&state.optimizer) < total_rounds && stop_after.is_none_or(|k| this_run < k)
    {
        progress.begin_round(done(&state.optimizer));
        let n = pool.install(|| {
            executor::step_reporting(&mut state.optimizer, &problem, &|k, n| progress.evaluated(k, n))
        });
        if n == 0 {
            state.converged = true;
            write_atomically(&ckpt_path, &serde_json::to_string(&state).map_err(|e| e.to_string())?)?;
            break;
        }
        state.evaluations += n;
        this_run += 1;
        if state.reference.is_none() && problem.objectives().len() == 2 {
            // The worst objective values of the initial population, 10 % beyond.
            let r: Vec<f64> = (0..2)
                .map(|k| {
                    let (lo, hi) = state
                        .optimizer
                        .members()
                        .into_iter()
                        .map(|m| m.minimised[k])
                        .filter(|v| v.is_finite())
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
                    hi + 0.1 * (hi - lo).max(hi.abs() * 1e-3).max(1e-12)
                })
                .collect();
            state.reference = Some(r);
        }
        let row = history_row(&state.optimizer, &problem, state.evaluations, &state.reference);
        progress.end_round(
            n,
            format!(
                "{} evaluations, {:.0} % feasible, best {}",
                row.evaluations,
                100.0 * row.feasible_fraction,
                row.best
                    .iter()
                    .zip(problem.objectives())
                    .map(|(b, o)| format!("{} {}", o.name, b.map_or("–".into(), |v| format!("{v:.4e}"))))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
        state.history.push(row);
        write_atomically(&ckpt_path, &serde_json::to_string(&state).map_err(|e| e.to_string())?)?;
        write_atomically(&out.join("history.csv"), &history_csv(&state.history, &problem))?;
    }
    progress.bar.finish_and_clear();
    if !state.converged && done(&state.optimizer) < total_rounds {
        if !quiet {
            eprintln!("stopped after generation {}; continue with --resume", state.optimizer.generation());
        }
        return Ok(());
    }
    finish(scenario, spec, &problem, &state, out, quiet)
}

/// Progress of a study, per evaluation: a bar over the evaluations with its ETA on a terminal;
/// elsewhere (a cluster job's log, a pipe) a plain line at most every 5 s with the generation,
/// the evaluations done and an estimate of the time left. Called from the worker threads.
struct StudyProgress {
    bar: ProgressBar,
    plain: bool,
    quiet: bool,
    started: Instant,
    total_rounds: usize,
    /// Rounds done before this one, evaluations before this one, and evaluations made by
    /// this invocation before this round (the rate of the estimate).
    round: AtomicUsize,
    before: AtomicUsize,
    this_run: AtomicUsize,
    last_line: Mutex<Instant>,
}

impl StudyProgress {
    fn new(quiet: bool, total_rounds: usize, rounds_done: usize, evaluations: usize) -> Self {
        let plain = !std::io::stderr().is_terminal();
        let target = if quiet || plain { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() };
        let bar = ProgressBar::with_draw_target(None, target);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:30} evaluation {pos}/{len} ({eta} left) {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_position(evaluations as u64);
        let now = Instant::now();
        Self {
            bar,
            plain,
            quiet,
            started: now,
            total_rounds,
            round: AtomicUsize::new(rounds_done),
            before: AtomicUsize::new(evaluations),
            this_run: AtomicUsize::new(0),
            last_line: Mutex::new(now),
        }
    }

    fn begin_round(&self, rounds_done: usize) {
        self.round.store(rounds_done, Ordering::Relaxed);
    }

    /// Evaluation `k` of the round's `n` has finished.
    fn evaluated(&self, k: usize, n: usize) {
        let (round, before) = (self.round.load(Ordering::Relaxed), self.before.load(Ordering::Relaxed));
        let total = before + n + self.total_rounds.saturating_sub(round + 1) * n;
        self.bar.set_length(total as u64);
        self.bar.set_position((before + k) as u64);
        if !self.plain || self.quiet {
            return;
        }
        let Ok(mut last) = self.last_line.lock() else { return };
        if last.elapsed() < Duration::from_secs(5) && k < n {
            return;
        }
        *last = Instant::now();
        let made = self.this_run.load(Ordering::Relaxed) + k;
        let elapsed = self.started.elapsed().as_secs_f64();
        let left = elapsed / made.max(1) as f64 * (total - before - k) as f64;
        eprintln!(
            "btcs: generation {}/{}: evaluation {k}/{n} ({} in all), {elapsed:.0} s elapsed, about {left:.0} s left",
            round,
            self.total_rounds - 1,
            before + k
        );
    }

    /// The round made `n` evaluations; `summary` is its one-line result.
    fn end_round(&self, n: usize, summary: String) {
        self.before.fetch_add(n, Ordering::Relaxed);
        self.this_run.fetch_add(n, Ordering::Relaxed);
        self.bar.set_message(summary.clone());
        if self.plain && !self.quiet {
            eprintln!("btcs: generation {} done: {summary}", self.round.load(Ordering::Relaxed));
        }
    }
}

fn history_csv(history: &[HistoryRow], problem: &ScenarioProblem) -> String {
    let mut s = String::from("generation,evaluations,feasible_fraction");
    for o in problem.objectives() {
        let _ = write!(s, ",best_{}", o.name);
    }
    for c in problem.constraints() {
        let _ = write!(s, ",leader_{}", c.name);
    }
    s.push_str(",hypervolume\n");
    for r in history {
        let _ = write!(s, "{},{},{}", r.generation, r.evaluations, r.feasible_fraction);
        for b in &r.best {
            let _ = write!(s, ",{}", b.map_or(String::new(), |v| v.to_string()));
        }
        for c in &r.best_constraints {
            let _ = write!(s, ",{c}");
        }
        let _ = writeln!(s, ",{}", r.hypervolume.map_or(String::new(), |v| v.to_string()));
    }
    s
}

/// The study's final outputs (fronts, compromise, runs, figures, report), written as one set:
/// into a staging directory first, then moved into `out` by [`publish`].
fn finish(
    scenario: &btcs::Scenario,
    spec: &OptimiseSpec,
    problem: &ScenarioProblem,
    state: &Checkpoint,
    out: &Path,
    quiet: bool,
) -> Result<(), String> {
    remove_stale_stages(out);
    if !quiet {
        let extra = spec.cases.len() + spec.checks.len();
        eprintln!(
            "btcs: search done ({} evaluations); final runs of the initial and compromise designs{} and figures",
            state.evaluations,
            if extra > 0 { format!(" over {extra} load cases and checks") } else { String::new() }
        );
    }
    let stage = out.join(format!("{STAGE_PREFIX}{}", std::process::id()));
    std::fs::create_dir(&stage).map_err(|e| format!("{}: {e}", stage.display()))?;
    if let Err(e) =
        write_results(scenario, spec, problem, state, &stage).and_then(|()| publish(&stage, out, state))
    {
        let _ = std::fs::remove_dir_all(&stage);
        return Err(e);
    }
    if !quiet {
        eprintln!("{} evaluations → {}", state.evaluations, out.display());
    }
    Ok(())
}

/// Staging directories of the final outputs: `.results-partial-<process>`.
const STAGE_PREFIX: &str = ".results-partial-";

/// The manifest of a complete set of final outputs.
const MANIFEST: &str = "results.json";

/// Removes the staging directories a killed `finish` left (the study's lock is held, so no
/// live run owns one).
fn remove_stale_stages(out: &Path) {
    for e in std::fs::read_dir(out).into_iter().flatten().flatten() {
        if e.file_name().to_string_lossy().starts_with(STAGE_PREFIX) {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// Moves every staged entry onto its namesake in `out` as one set. The previous manifest goes
/// first, so that a set caught half-moved (a kill between two renames) is not described as
/// complete; the new manifest, written last, lists the files and the generation and
/// evaluations they describe.
fn publish(stage: &Path, out: &Path, state: &Checkpoint) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let manifest = out.join(MANIFEST);
    match std::fs::remove_file(&manifest) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(io(&manifest, e)),
    }
    let mut names: Vec<String> = Vec::new();
    for e in std::fs::read_dir(stage).map_err(|e| io(stage, e))? {
        let e = e.map_err(|e| io(stage, e))?;
        names.push(e.file_name().to_string_lossy().into_owned());
    }
    names.sort();
    for name in &names {
        let (from, to) = (stage.join(name), out.join(name));
        // The namesake is the previous set's (the study directory is btcs's own and locked).
        if to.is_dir() {
            std::fs::remove_dir_all(&to).map_err(|e| io(&to, e))?;
        }
        std::fs::rename(&from, &to).map_err(|e| io(&to, e))?;
    }
    std::fs::remove_dir(stage).map_err(|e| io(stage, e))?;
    let doc = serde_json::json!({
        "complete": true,
        "generation": state.optimizer.generation(),
        "evaluations": state.evaluations,
        "files": names,
    });
    write_atomically(&manifest, &serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?)
}

fn write_results(
    scenario: &btcs::Scenario,
    spec: &OptimiseSpec,
    problem: &ScenarioProblem,
    state: &Checkpoint,
    stage: &Path,
) -> Result<(), String> {
    let opt = &state.optimizer;
    // pareto.csv: the first front, feasible or not.
    let mut csv = String::new();
    let header: Vec<String> = problem
        .variables()
        .iter()
        .map(|v| v.name.clone())
        .chain(problem.objectives().iter().map(|o| o.name.clone()))
        .chain(problem.constraints().iter().map(|c| format!("constraint_{}", c.name)))
        .chain(["violation".to_string(), "feasible".to_string()])
        .collect();
    let _ = writeln!(csv, "{}", header.join(","));
    let mut front: Vec<&Member> = opt.members().into_iter().filter(|m| m.rank == 0).collect();
    front.sort_by(|a, b| a.minimised[0].total_cmp(&b.minimised[0]));
    for m in &front {
        let cells: Vec<String> = m
            .design
            .iter()
            .chain(&m.evaluation.objectives)
            .chain(&m.evaluation.constraints)
            .map(|v| v.to_string())
            .chain([m.violation.to_string(), feasible(m).to_string()])
            .collect();
        let _ = writeln!(csv, "{}", cells.join(","));
    }
    write_atomically(&stage.join("pareto.csv"), &csv)?;
    let chosen = compromise(opt);
    // The compromise's controlling functions: x, value per knot.
    let best = problem.scenario_for(&chosen.design);
    write_atomically(&stage.join("compromise.csv"), &functions_csv(&best, None))?;
    // One `x,value` file per function, ready for `--set NAME=FILE`.
    for name in ["gamma", "delta", "alpha"] {
        if best.controls.clone().by_name(name).is_some_and(|c| c.is_some()) {
            write_atomically(
                &stage.join(format!("compromise-{name}.csv")),
                &functions_csv(&best, Some(name)),
            )?;
        }
    }
    // Before and after: the scenario as written and the compromise, each with its figures;
    // then the same pair for every check case.
    let mut runs = Vec::new();
    for (dir, s) in [("initial", scenario.clone()), ("compromise", best)] {
        runs.push((dir.to_string(), full_run(&s, &stage.join(dir))?));
    }
    // Every load case that is not the scenario as written, and every check case.
    let initial = problem.design_of(scenario);
    let mut pairs = Vec::new();
    for (kind, before, after) in [
        ("cases", problem.distinct_cases_for(&initial), problem.distinct_cases_for(&chosen.design)),
        ("checks", problem.checks_for(&initial), problem.checks_for(&chosen.design)),
    ] {
        for ((name, b), (_, a)) in before.iter().zip(&after) {
            let dir = stage.join(kind).join(name);
            pairs.push((
                kind,
                name.clone(),
                full_run(b, &dir.join("initial"))?,
                full_run(a, &dir.join("compromise"))?,
            ));
        }
    }
    crate::plot::register_font();
    let units: Vec<(String, String)> =
        runs[0].1.criteria.iter().map(|c| (c.name.clone(), c.unit.clone())).collect();
    let figs = figures(stage, problem, opt, chosen, &state.history, &units)?;
    // report.md
    let mut r = format!("# Optimisation: {}\n\n", scenario.title);
    let _ = writeln!(
        r,
        "{}, {} generations (iterations), {} evaluations; {} designs in the first front, {} feasible. Outputs: `pareto.csv`, `history.csv`, `compromise.csv`, `initial/`, `compromise/`.\n",
        opt.label(),
        opt.generation(),
        state.evaluations,
        front.len(),
        front.iter().filter(|m| feasible(m)).count()
    );
    let _ = writeln!(
        r,
        "## Compromise design (nearest to the ideal point of the feasible front)\n\nCriteria of the scenario as written (its own train, speed and irregularity) for the initial and the compromise design; the search used the worst value over the load cases (`pareto.csv`).\n\n| criterion | initial | compromise | unit |\n|---|---:|---:|---|"
    );
    criteria_table(&mut r, &runs[0].1, &runs[1].1);
    let _ = writeln!(
        r,
        "\nConstraints of the compromise over every load case: {}.\n",
        if feasible(chosen) { "all satisfied" } else { "**violated** (no feasible design found)" }
    );
    if let (Some(before), Some(after)) = (constraint_verdicts(&runs[0].1), constraint_verdicts(&runs[1].1)) {
        let _ = writeln!(r, "Scenario as written — initial design: {before}; compromise: {after}.\n");
    }
    let _ = writeln!(
        r,
        "Controlling functions of the compromise (`compromise.csv`): {}.\n",
        design_list(problem, &chosen.design)
    );
    let simple = simplest(opt, problem, chosen, spec.simplest_within);
    let _ = writeln!(
        r,
        "Simplest design within {:.0} % of the compromise in every objective (least total variation of the knot values: {:.4} against the compromise's {:.4}; `simplest.csv`): {}.\n",
        100.0 * spec.simplest_within,
        problem.total_variation(&simple.design),
        problem.total_variation(&chosen.design),
        design_list(problem, &simple.design)
    );
    write_atomically(
        &stage.join("simplest.csv"),
        &functions_csv(&problem.scenario_for(&simple.design), None),
    )?;
    for (kind, name, before, after) in &pairs {
        let heading = if *kind == "cases" {
            format!(
                "## Load case `{name}`\n\nOne of the cases the search held every constraint in (`cases/{name}/`)."
            )
        } else {
            format!(
                "## Check `{name}`\n\nRun on the initial and the compromise design after the search, not used by it (`checks/{name}/`)."
            )
        };
        let _ = writeln!(r, "{heading}\n\n| criterion | initial | compromise | unit |\n|---|---:|---:|---|");
        criteria_table(&mut r, before, after);
        let _ = writeln!(
            r,
            "\nConstraints on the compromise: {}.\n",
            constraint_verdicts(after).unwrap_or_else(|| "none defined".into())
        );
    }
    let _ = writeln!(r, "## Figures\n");
    for (file, caption) in figs {
        let _ = writeln!(r, "![{caption}]({file})\n\n*{caption}*\n");
    }
    let _ = writeln!(r, "Before/after figures of each design: `initial/report.md`, `compromise/report.md`.");
    write_atomically(&stage.join("report.md"), &r)?;
    Ok(())
}

/// Simulates `scenario` and writes its run, with figures and report, atomically to `dir`.
fn full_run(scenario: &btcs::Scenario, dir: &Path) -> Result<btcs::Outcome, String> {
    let outcome = btcs::simulate(scenario).map_err(|e| format!("{}: {e}", dir.display()))?;
    btcs::output::write_run_with(dir, &outcome, &scenario.title, |tmp| {
        btcs::output::Provenance { scenario, source: None, overrides: &[] }.write(tmp)?;
        let data = crate::plot::RunData::from_outcome(&outcome, &scenario.title);
        crate::plot::write_figures_and_report(&data, tmp, None).map(|_| ()).map_err(std::io::Error::other)
    })
    .map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(outcome)
}

/// Rows `| criterion | before | after | unit |` of two runs of the same criteria.
fn criteria_table(r: &mut String, before: &btcs::Outcome, after: &btcs::Outcome) {
    for c in &before.criteria {
        let value = after.criteria.iter().find(|d| d.name == c.name).map_or(f64::NAN, |d| d.value);
        let _ = writeln!(r, "| {} | {:.5e} | {:.5e} | {} |", c.name, c.value, value, c.unit);
    }
}

/// `R_min 3.1e4 ≥ 2.38e4 pass, …` for every limited criterion of a run; `None` without limits.
fn constraint_verdicts(outcome: &btcs::Outcome) -> Option<String> {
    let list = verdicts(outcome, "**fail**");
    (!list.is_empty()).then(|| list.join(", "))
}

/// One `NAME VALUE ≥|≤ LIMIT pass|FAIL` per limit of every criterion of a run, `fail` the
/// word for a failed one (for the report and the command line alike).
pub fn verdicts(outcome: &btcs::Outcome, fail: &str) -> Vec<String> {
    outcome
        .criteria
        .iter()
        .flat_map(|c| {
            c.limits.check(c.value).into_iter().map(move |k| {
                let op = k.kind.operator();
                let verdict = if k.pass { "pass" } else { fail };
                format!("{} {:.4e} {op} {:.4e} {verdict}", c.name, c.value, k.limit)
            })
        })
        .collect()
}

/// The controlling functions of a scenario as CSV: `function,x,value` rows for every function,
/// or, for one `function`, plain `x,value` rows (the form `--set NAME=FILE` reads).
fn functions_csv(scenario: &btcs::Scenario, function: Option<&str>) -> String {
    let mut controls = scenario.controls.clone();
    let mut csv = if function.is_none() { String::from("function,x,value\n") } else { String::new() };
    for name in ["gamma", "delta", "alpha"].into_iter().filter(|n| function.is_none_or(|f| f == *n)) {
        if let Some(Some(c)) = controls.by_name(name) {
            for (x, v) in c.knots.iter().zip(&c.values) {
                let _ = match function {
                    None => writeln!(csv, "{name},{x},{v}"),
                    Some(_) => writeln!(csv, "{x},{v}"),
                };
            }
        }
    }
    csv
}

/// `gamma[1] = 0.4394, …` for a report.
fn design_list(problem: &ScenarioProblem, design: &[f64]) -> String {
    design
        .iter()
        .zip(problem.variables())
        .map(|(v, d)| format!("{} = {v:.4}", d.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Pareto front (two objectives) and history figures.
fn figures(
    out: &Path,
    problem: &ScenarioProblem,
    opt: &Search,
    chosen: &Member,
    history: &[HistoryRow],
    units: &[(String, String)],
) -> Result<Vec<(String, String)>, String> {
    let mut made = Vec::new();
    let obj = problem.objectives();
    if obj.len() >= 2 {
        let sign = |k: usize| if obj[k].sense == Sense::Maximise { -1.0 } else { 1.0 };
        let pts: Vec<(f64, f64, bool, bool)> = opt
            .members()
            .into_iter()
            .map(|m| (sign(0) * m.minimised[0], sign(1) * m.minimised[1], feasible(m), m.rank == 0))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let c = (sign(0) * chosen.minimised[0], sign(1) * chosen.minimised[1]);
        let (png, svg) = (out.join("pareto.png"), out.join("pareto.svg"));
        pareto_chart(
            BitMapBackend::new(&png, (900, 640)).into_drawing_area(),
            &pts,
            c,
            &obj[0].name,
            &obj[1].name,
        )?;
        pareto_chart(
            SVGBackend::new(&svg, (900, 640)).into_drawing_area(),
            &pts,
            c,
            &obj[0].name,
            &obj[1].name,
        )?;
        made.push(("pareto.png".into(), format!("Final population in ({}, {}): first front feasible (blue), other feasible (grey), infeasible (red), the compromise (black ring).", obj[0].name, obj[1].name)));
    }
    let size = (900, 260 * (obj.len() + problem.constraints().len() + 1) as u32);
    let (png, svg) = (out.join("history.png"), out.join("history.svg"));
    history_chart(BitMapBackend::new(&png, size).into_drawing_area(), history, problem, units)?;
    history_chart(SVGBackend::new(&svg, size).into_drawing_area(), history, problem, units)?;
    made.push(("history.png".into(), "Per generation: the best value of each objective among the feasible designs, each constraint's value for the leading design (the best feasible one in the first objective, else the least infeasible) against its limit (dashed), and the feasible fraction of the population (reference paper, fig. 6).".into()));
    Ok(made)
}

fn pareto_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    pts: &[(f64, f64, bool, bool)],
    chosen: (f64, f64),
    xn: &str,
    yn: &str,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in pts {
        (x0, x1, y0, y1) = (x0.min(p.0), x1.max(p.0), y0.min(p.1), y1.max(p.1));
    }
    let px = 0.05 * (x1 - x0).max(x0.abs() * 1e-3).max(1e-12);
    let py = 0.05 * (y1 - y0).max(y0.abs() * 1e-3).max(1e-12);
    let mut c = ChartBuilder::on(&root)
        .caption("Final population and Pareto front", ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(90)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
        .map_err(|err| err.to_string())?;
    c.configure_mesh()
        .y_label_formatter(&crate::plot::tick)
        .x_label_formatter(&crate::plot::tick)
        .x_desc(xn)
        .y_desc(yn)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|err| err.to_string())?;
    let colour = |p: &(f64, f64, bool, bool)| {
        if !p.2 {
            RGBColor(214, 39, 40)
        } else if p.3 {
            RGBColor(31, 119, 180)
        } else {
            RGBColor(150, 150, 150)
        }
    };
    c.draw_series(pts.iter().map(|p| Circle::new((p.0, p.1), 5, colour(p).filled())))
        .map_err(|err| err.to_string())?;
    c.draw_series(std::iter::once(Circle::new(chosen, 10, BLACK.stroke_width(2))))
        .map_err(|err| err.to_string())?;
    root.present().map_err(|err| err.to_string())
}

fn history_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    history: &[HistoryRow],
    problem: &ScenarioProblem,
    units: &[(String, String)],
) -> Result<(), String> {
    // "name (unit)" for a criterion with a unit other than 1.
    let with_unit = |name: &str| match units.iter().find(|(n, _)| n == name) {
        Some((_, u)) if !u.is_empty() && u != "1" => format!("{name} ({u})"),
        _ => name.to_string(),
    };
    root.fill(&WHITE).map_err(|err| err.to_string())?;
    // Panels: each objective's best feasible value, each constraint's value for the leading
    // design with its limit, the feasible fraction.
    type Panel = (String, Vec<(f64, f64)>, Option<f64>);
    let mut panels: Vec<Panel> = Vec::new();
    for (k, o) in problem.objectives().iter().enumerate() {
        let pts = history.iter().filter_map(|h| h.best[k].map(|v| (h.generation as f64, v))).collect();
        panels.push((format!("best {}", with_unit(&o.name)), pts, None));
    }
    for (k, c) in problem.constraints().iter().enumerate() {
        let pts = history
            .iter()
            .filter_map(|h| h.best_constraints.get(k).map(|&v| (h.generation as f64, v)))
            .filter(|p| p.1.is_finite())
            .collect();
        let op = if c.lower_bound { "≥" } else { "≤" };
        let unit = units.iter().find(|(n, _)| n == &c.name).map_or("", |(_, u)| u.as_str());
        panels.push((
            format!("{} of the leading design ({op} {} {unit})", c.name, crate::plot::tick(&c.limit)),
            pts,
            Some(c.limit),
        ));
    }
    panels.push((
        "feasible fraction".into(),
        history.iter().map(|h| (h.generation as f64, h.feasible_fraction)).collect(),
        None,
    ));
    let areas = root.split_evenly((panels.len(), 1));
    let g1 = history.last().map_or(1.0, |h| h.generation.max(1) as f64);
    for (area, (name, pts, limit)) in areas.iter().zip(&panels) {
        let (lo, hi) = pts
            .iter()
            .map(|p| p.1)
            .chain(*limit)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = 0.08 * (hi - lo).max(hi.abs() * 0.02).max(1e-12);
        let mut c = ChartBuilder::on(area)
            .caption(name, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..g1, (lo - pad)..(hi + pad))
            .map_err(|err| err.to_string())?;
        c.configure_mesh()
            .y_label_formatter(&crate::plot::tick)
            .x_label_formatter(&crate::plot::tick)
            .x_desc("generation")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|err| err.to_string())?;
        if let Some(l) = limit {
            let red = RGBColor(214, 39, 40);
            c.draw_series(DashedLineSeries::new([(0.0, *l), (g1, *l)], 8, 5, red.stroke_width(2)))
                .map_err(|err| err.to_string())?;
        }
        c.draw_series(LineSeries::new(pts.iter().copied(), RGBColor(31, 119, 180).stroke_width(2)))
            .map_err(|err| err.to_string())?;
        c.draw_series(pts.iter().map(|p| Circle::new(*p, 3, RGBColor(31, 119, 180).filled())))
            .map_err(|err| err.to_string())?;
    }
    root.present().map_err(|err| err.to_string())
}
