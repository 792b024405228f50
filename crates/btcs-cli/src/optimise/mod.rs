//! `btcs optimise`: NSGA-II over a scenario's `[optimise]` study, evaluations in parallel,
//! a checkpoint after every generation (so `--resume` continues a killed run and ends with the
//! same result as an uninterrupted one), and the outputs: `pareto.csv`, `history.csv`, the
//! compromise design's controlling functions, figures, runs of the initial and compromise
//! designs with their own figures (before/after), and `report.md`.
//!
//! The loop is btcs-opt's executor; everything that observes it — progress, history,
//! checkpoints — lives here, outside the algorithm.
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the study loop: its directory, checkpoint, history, resume |
//! | `select.rs` | the compromise and the simplest design near it |
//! | `progress.rs` | progress per evaluation (a bar, or plain lines in a log) |
//! | `report.rs` | the final outputs: tables, before/after runs, `report.md`, published as one set |
//! | `figures.rs` | the Pareto front and the iteration history |

use std::path::Path;

use btcs::opt::nsga2::{Member, Nsga2, Nsga2Settings};
use btcs::opt::pattern::{PatternSearch, PatternSettings};
use btcs::opt::{Evaluation, Optimizer, Problem, Sense, executor, pareto};
use btcs::optimise::Algorithm;
use btcs::optimise::{OptimiseSpec, ScenarioProblem};
use serde::{Deserialize, Serialize};

mod figures;
mod progress;
mod report;
mod select;

use progress::StudyProgress;
use report::finish;
pub use report::verdicts;
use select::feasible;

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

fn history_csv(history: &[HistoryRow], problem: &ScenarioProblem) -> String {
    let header: Vec<String> = ["generation".to_string(), "evaluations".into(), "feasible_fraction".into()]
        .into_iter()
        .chain(problem.objectives().iter().map(|o| format!("best_{}", o.name)))
        .chain(problem.constraints().iter().map(|c| format!("leader_{}", c.name)))
        .chain(["hypervolume".to_string()])
        .collect();
    let written = btcs::table::to_string(|t| {
        t.row(&header)?;
        for r in history {
            t.cell(r.generation)?;
            t.cell(r.evaluations)?;
            t.cell(r.feasible_fraction)?;
            // Without a feasible design there is no best value: an empty cell.
            for b in &r.best {
                t.cell(b.map_or(String::new(), |v| v.to_string()))?;
            }
            for c in &r.best_constraints {
                t.cell(c)?;
            }
            t.cell(r.hypervolume.map_or(String::new(), |v| v.to_string()))?;
            t.end_row()?;
        }
        Ok(())
    });
    // In memory, of numbers and the study's names: it cannot fail.
    written.unwrap_or_default()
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
