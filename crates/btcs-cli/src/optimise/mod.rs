//! `btcs optimise`: NSGA-II over a scenario's `[optimise]` study, evaluations in parallel,
//! a checkpoint after every generation (so `--resume` continues a killed run and ends with the
//! same result as an uninterrupted one), and the outputs: `pareto.csv`, `history.csv`, the
//! compromise design's controlling functions, figures, runs of the initial and compromise
//! designs with their own figures (before/after), and `report.md`.
//!
//! The loop, its checkpoint and the choice of the compromise are btcs-opt's
//! (`btcs_opt::study`, `btcs_opt::select`); this module binds them to a scenario and a study
//! directory, with the observers that write progress and `history.csv`.
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the study directory, its observers, the run or resume |
//! | `progress.rs` | progress per evaluation (a bar, or plain lines in a log) |
//! | `report.rs` | the final outputs: tables, before/after runs, `report.md`, published as one set |
//! | `figures.rs` | the Pareto front and the iteration history |

use std::ops::ControlFlow;
use std::path::Path;

use btcs::opt::evaluator::{Evaluator, Threads};
use btcs::opt::remember::Remembering;
use btcs::opt::search::{self, Search, SearchSettings};
use btcs::opt::study::{FileCheckpoint, HistoryRow, Observer, Study, StudyEnd, StudyError, StudyState};
use btcs::opt::{Problem, select};
use btcs::optimise::{OptimiseSpec, ScenarioProblem};

mod figures;
mod progress;
mod report;

use progress::StudyProgress;
use report::finish;
pub use report::verdicts;
use select::feasible;

fn digest(s: &btcs::Scenario) -> u64 {
    let text = serde_json::to_string(s).unwrap_or_default();
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// The file of the evaluations after the search (a screened front's, the smoothing path's).
const AFTER_SEARCH: &str = "after-search.json";

/// Writes `text` to `path` through a temporary file and a rename.
fn write_atomically(path: &Path, text: &str) -> Result<(), String> {
    btcs::opt::study::write_atomically(path, text).map_err(|e| format!("{}: {e}", path.display()))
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

/// A study's budget: passages in all (every load case of every design is one passage) or
/// wall time for this invocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Budget {
    /// Passages in all, over every invocation of the study.
    Passages(usize),
    /// Wall time of this invocation's search.
    Wall(std::time::Duration),
}

impl Budget {
    /// `480` (passages), `3000s`, `50min`, `1.5h`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        if let Ok(n) = t.parse::<usize>() {
            return if n > 0 {
                Ok(Budget::Passages(n))
            } else {
                Err("a budget of 0 passages allows nothing".into())
            };
        }
        let units = [("min", 60.0), ("h", 3600.0), ("s", 1.0)];
        for (unit, seconds) in units {
            if let Some(number) = t.strip_suffix(unit) {
                return match number.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() && v > 0.0 && v * seconds < 1e9 => {
                        Ok(Budget::Wall(std::time::Duration::from_secs_f64(v * seconds)))
                    }
                    _ => Err(format!("`{text}`: expected a positive number before `{unit}`")),
                };
            }
        }
        Err(format!("`{text}`: expected passages (`480`) or a wall time (`3000s`, `50min`, `1.5h`)"))
    }
}

/// How one invocation of a study runs.
pub struct Invocation<'a> {
    /// Continue from `DIR/checkpoint.json`.
    pub resume: bool,
    /// Stop after that many generations in this invocation (what a kill does, tidily),
    /// leaving the checkpoint.
    pub stop_after: Option<usize>,
    /// The search's budget, if any.
    pub budget: Option<Budget>,
    /// Worker threads (0: one per core).
    pub jobs: usize,
    /// No progress bar or closing line.
    pub quiet: bool,
    /// What the invocation ran, written into the study directory.
    pub provenance: btcs::output::Provenance<'a>,
}

/// The study's observers outside the algorithm: progress on the terminal or in the log, and
/// `history.csv` rewritten after every round.
struct Watch<'a> {
    progress: StudyProgress,
    problem: &'a ScenarioProblem,
    history: std::path::PathBuf,
    quiet: bool,
}

impl Observer for Watch<'_> {
    fn begin_round(&self, state: &StudyState) {
        self.progress.begin_round(state.optimizer.rounds());
    }
    fn evaluated(&self, k: usize, n: usize) {
        self.progress.evaluated(k, n);
    }
    fn end_round(&mut self, state: &StudyState, n: usize) -> Result<ControlFlow<()>, StudyError> {
        let row = state.history.last().expect("a row per round");
        let objectives = self.problem.objectives();
        self.progress.end_round(
            n,
            format!(
                "{} evaluations, {:.0} % feasible, best {}",
                row.evaluations,
                100.0 * row.feasible_fraction,
                row.best
                    .iter()
                    .zip(objectives)
                    .map(|(b, o)| format!("{} {}", o.name, b.map_or("–".into(), |v| format!("{v:.4e}"))))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
        // A failed design only counts as infeasible in the search: say why it failed.
        if !self.quiet {
            let round = state.optimizer.rounds().saturating_sub(1);
            for f in state.failures.iter().filter(|f| f.round == round) {
                eprintln!(
                    "btcs: warning: a design of generation {round} could not be evaluated: {}",
                    f.reason
                );
            }
        }
        write_atomically(&self.history, &history_csv(&state.history, self.problem))
            .map_err(StudyError::Observer)?;
        Ok(ControlFlow::Continue(()))
    }
}

/// Runs (or resumes) the study of `scenario` into `out`, its designs evaluated on `jobs`
/// threads.
pub fn optimise(
    scenario: &btcs::Scenario,
    spec: &OptimiseSpec,
    out: &Path,
    how: &Invocation,
) -> Result<(), String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(how.jobs).build().map_err(|e| e.to_string())?;
    pool.install(|| optimise_with(scenario, spec, out, how, &Threads))
}

/// Runs (or resumes) the study of `scenario` into `out` with its batches evaluated by
/// `evaluator` (threads, or MPI ranks).
pub fn optimise_with(
    scenario: &btcs::Scenario,
    spec: &OptimiseSpec,
    out: &Path,
    how: &Invocation,
    evaluator: &dyn Evaluator,
) -> Result<(), String> {
    let Invocation { resume, stop_after, budget, jobs: _, quiet, ref provenance } = *how;
    let problem = ScenarioProblem::new(scenario, spec);
    // With screening the search runs on the cheaper model, and its front on this one after it.
    let screening = problem.screening();
    let search_problem = screening.as_ref().unwrap_or(&problem);
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    // A study directory is a btcs output: later runs may replace it (out_dir.rs).
    std::fs::write(
        out.join(btcs::out_dir::MARKER),
        "written by btcs: this directory may be replaced by a later run\n",
    )
    .map_err(|e| format!("{}: {e}", out.display()))?;
    // What this invocation ran (a resumed study records the invocation that resumed it).
    provenance.write(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let checkpoint = FileCheckpoint::new(out.join("checkpoint.json"));
    let mut state = if resume {
        checkpoint.resume(digest(scenario), search_problem).map_err(|e| format!("--resume: {e}"))?
    } else {
        let settings = SearchSettings {
            population: spec.population,
            seed: spec.seed,
            // A local method starts from the design as written (with any --set applied).
            start: Some(problem.design_of(scenario)),
            weights: spec.weights.clone(),
        };
        StudyState::new(digest(scenario), search::build(&spec.algorithm, &settings)?)
    };
    let total_rounds = spec.generations + 1;
    let mut watch = Watch {
        progress: StudyProgress::new(quiet, total_rounds, state.optimizer.rounds(), state.evaluations),
        problem: search_problem,
        history: out.join("history.csv"),
        quiet,
    };
    // A design costs one passage per load case (each realisation is a case) of the model searched.
    let passages_per_design = search_problem.passages_per_design();
    let (evaluations, wall) = match budget {
        Some(Budget::Passages(p)) => (Some(p / passages_per_design), None),
        Some(Budget::Wall(w)) => (None, Some(w)),
        None => (None, None),
    };
    let end = Study::new(search_problem, evaluator)
        .rounds(total_rounds)
        .stop_after(stop_after)
        .budget(evaluations)
        .wall_budget(wall)
        .checkpoint(&checkpoint)
        .observe(&mut watch)
        .run(&mut state)
        .map_err(|e| e.to_string())?;
    watch.progress.bar.finish_and_clear();
    if end == StudyEnd::Stopped {
        if !quiet {
            eprintln!("stopped after generation {}; continue with --resume", state.optimizer.generation());
        }
        return Ok(());
    }
    if end == StudyEnd::Budget && !quiet {
        eprintln!(
            "the budget ends the search after generation {} ({} designs, {} passages); \
             results for them follow (--resume with a larger --budget goes on)",
            state.optimizer.generation(),
            state.evaluations,
            state.evaluations * passages_per_design
        );
    }
    // What follows the search runs on the full model through an evaluator that remembers each
    // outcome in `after-search.json`, so that `--resume` after a kill here repeats none of it.
    let after = Remembering::open(evaluator, out.join(AFTER_SEARCH), digest(scenario), resume);
    let finalists = match &screening {
        None => Finalists::Search,
        Some(cheap) => rerun_front(spec, &problem, cheap.passages_per_design(), &state, &after, quiet)?,
    };
    let simplified = simplify_compromise(spec, &problem, &state, &finalists, &after, quiet);
    if let (Some(e), false) = (after.write_error.lock().ok().and_then(|e| e.clone()), quiet) {
        eprintln!(
            "btcs: warning: the evaluations after the search could not be remembered for --resume: {e}"
        );
    }
    finish(scenario, spec, &problem, &state, &AfterSearch { finalists, simplified }, out, quiet)
}

/// What the outputs describe after the search: its finalists, and the smoothing path of the
/// compromise when the study asks for one.
pub(super) struct AfterSearch {
    finalists: Finalists,
    simplified: Option<btcs::opt::simplify::Simplified>,
}

/// With `[optimise.simplify]`: designs along the smoothing path of the compromise's
/// controlling functions, run on the full model (`btcs_opt::simplify`); `None` without the
/// table or without a feasible compromise (no design can then be acceptable). Its designs
/// follow from the checkpoint, so `--resume` asks for the same ones and `evaluator` (which
/// remembers) answers those already run.
fn simplify_compromise(
    spec: &OptimiseSpec,
    problem: &ScenarioProblem,
    state: &StudyState,
    finalists: &Finalists,
    evaluator: &dyn Evaluator,
    quiet: bool,
) -> Option<btcs::opt::simplify::Simplified> {
    let how = spec.simplify.as_ref()?;
    let members = finalists.members(state.optimizer.as_ref());
    let chosen = select::compromise(&members).filter(|m| feasible(m))?;
    if !quiet {
        eprintln!(
            "btcs: smoothing the compromise's functions: at most {} rounds of {} designs ({} passages each)",
            how.rounds,
            how.designs_per_round,
            problem.passages_per_design()
        );
    }
    let progress = StudyProgress::stage(quiet, "simpler designs near the compromise");
    let settings = btcs::opt::simplify::SimplifySettings {
        rounds: how.rounds,
        per_round: how.designs_per_round,
        within: spec.simplest_within,
    };
    let found = btcs::opt::simplify::simplify(
        problem,
        evaluator,
        chosen,
        &|s| problem.smoothed(&chosen.design, s),
        &|d| problem.total_variation(d),
        settings,
        &|k, n| progress.evaluated(k, n),
    );
    progress.bar.finish_and_clear();
    if !quiet {
        for t in found.trials.iter().filter(|t| t.failure.is_some()) {
            eprintln!(
                "btcs: warning: a smoothed design (s = {:.4}) could not be evaluated: {}",
                t.s,
                t.failure.as_deref().unwrap_or_default()
            );
        }
    }
    Some(found)
}

/// The designs the outputs describe.
pub(super) enum Finalists {
    /// The search's own.
    Search,
    /// After a screened search: its front run again on the full model (`full`, ranked among
    /// themselves), the same designs as screened, and the passages a cheap design cost.
    Rerun {
        full: Vec<btcs::opt::nsga2::Member>,
        screened: Vec<btcs::opt::nsga2::Member>,
        cheap_passages: usize,
    },
}

impl Finalists {
    fn members<'a>(&'a self, search: &'a dyn Search) -> Vec<&'a btcs::opt::nsga2::Member> {
        match self {
            Finalists::Search => search.members(),
            Finalists::Rerun { full, .. } => full.iter().collect(),
        }
    }
}

/// The screened search's first front run again on the full model `problem`; after a kill
/// here `--resume` asks for the same designs, and `evaluator` (which remembers) answers those
/// already run.
fn rerun_front(
    spec: &OptimiseSpec,
    problem: &ScenarioProblem,
    cheap_passages: usize,
    state: &StudyState,
    evaluator: &dyn Evaluator,
    quiet: bool,
) -> Result<Finalists, String> {
    let n = spec.screening.as_ref().map_or(0, |s| s.reevaluate);
    let picked = btcs::opt::screening::candidates(&state.optimizer.members(), n);
    if !quiet {
        eprintln!(
            "btcs: screening done; {} design(s) of its front run again on the full model ({} passages)",
            picked.len(),
            picked.len() * problem.passages_per_design()
        );
    }
    let progress = StudyProgress::stage(quiet, "the screened front on the full model");
    let (members, failures) =
        btcs::opt::screening::reevaluate(problem, evaluator, &picked, &|k, n| progress.evaluated(k, n));
    progress.bar.finish_and_clear();
    if !quiet {
        for (design, e) in &failures {
            eprintln!(
                "btcs: warning: a design of the screened front failed on the full model ({design:?}): {e}"
            );
        }
    }
    Ok(Finalists::Rerun { full: members, screened: picked.into_iter().cloned().collect(), cheap_passages })
}
