//! The resumable study loop, in the manner of argmin's `Executor`: any [`Search`] is driven
//! round by round — ask a batch, hand it to an [`Evaluator`], tell the outcomes — while what
//! watches the run stays outside the algorithm: [`Observer`]s (progress, a history file, a
//! stop) and a [`Checkpointer`] that saves the whole [`StudyState`] after every round, so a
//! killed study resumes and ends with the same result as an uninterrupted one.
//!
//! ```
//! use btcs_opt::evaluator::Threads;
//! use btcs_opt::search::{self, SearchSettings};
//! use btcs_opt::study::{Study, StudyState};
//! use btcs_opt::test_problems::{TestProblem, Which};
//!
//! let problem = TestProblem::new(Which::Bnh);
//! let settings = SearchSettings { population: 8, seed: 3, ..SearchSettings::default() };
//! let mut state = StudyState::new(0, search::build("nsga2", &settings).unwrap());
//! let end = Study::new(&problem, &Threads).rounds(5).run(&mut state).unwrap();
//! assert_eq!((state.evaluations, state.history.len()), (40, 5));
//! # let _ = end;
//! ```

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::evaluator::{Evaluator, scored};
use crate::nsga2::Member;
use crate::search::Search;
use crate::select::{feasible, reference_point};
use crate::{Problem, Sense, pareto};

/// One round's summary, as the study's history records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Generations (iterations) completed after the initial round.
    pub generation: usize,
    /// Evaluations made so far.
    pub evaluations: usize,
    /// Fraction of the population that satisfies every constraint.
    pub feasible_fraction: f64,
    /// Best value of each objective among the feasible designs of the population (as
    /// reported); `None` without a feasible design.
    pub best: Vec<Option<f64>>,
    /// Constraint values of the design best in the first objective (or least infeasible).
    pub best_constraints: Vec<f64>,
    /// Hypervolume of the feasible first front (two objectives).
    pub hypervolume: Option<f64>,
}

/// A design whose evaluation failed, with the reason (kept so that it can be reported: a
/// failed design only counts as infeasible in the search).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The round it was asked in (0: the initial one).
    pub round: usize,
    /// The design (domain values).
    pub design: Vec<f64>,
    /// Why it could not be evaluated.
    pub reason: String,
}

/// Everything a study is: what a checkpoint holds.
#[derive(Serialize, Deserialize)]
pub struct StudyState {
    /// A fingerprint of what is studied (the scenario with its study, for `btcs`): a resume
    /// with another problem is refused.
    #[serde(rename = "scenario_digest")]
    pub fingerprint: u64,
    /// The search and its state.
    pub optimizer: Box<dyn Search>,
    /// One row per round.
    pub history: Vec<HistoryRow>,
    /// The search converged (e.g. pattern search: its step fell below its minimum).
    #[serde(default)]
    pub converged: bool,
    /// Evaluations made so far.
    pub evaluations: usize,
    /// Hypervolume reference point (minimisation form), fixed after the initial round (two
    /// objectives).
    pub reference: Option<Vec<f64>>,
    /// The designs whose evaluation failed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub failures: Vec<Failure>,
}

impl StudyState {
    /// A study not yet started.
    pub fn new(fingerprint: u64, optimizer: Box<dyn Search>) -> Self {
        Self {
            fingerprint,
            optimizer,
            history: Vec::new(),
            converged: false,
            evaluations: 0,
            reference: None,
            failures: Vec::new(),
        }
    }

    /// The population (or incumbent) the outputs describe.
    pub fn members(&self) -> Vec<&Member> {
        self.optimizer.members()
    }
}

/// Why a study stopped with an error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A checkpoint could not be written or read.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// Its file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A checkpoint belongs to another problem, or does not fit this one.
    #[error("checkpoint {path} {reason}")]
    Mismatch {
        /// Its file.
        path: PathBuf,
        /// How it differs.
        reason: String,
    },
    /// An observer stopped the study with an error (e.g. it could not write its file).
    #[error("{0}")]
    Observer(String),
}

/// Saves and restores a study's state (an extension point: a file, a database, an object
/// store).
pub trait Checkpointer {
    /// Saves the state, replacing any earlier one; a reader never sees a partial state.
    fn save(&self, state: &StudyState) -> Result<(), StudyError>;
    /// The saved state, if there is one.
    fn load(&self) -> Result<Option<StudyState>, StudyError>;
}

/// A checkpoint in one JSON file, written through a temporary file and a rename.
#[derive(Debug, Clone)]
pub struct FileCheckpoint {
    /// The file.
    pub path: PathBuf,
}

impl FileCheckpoint {
    /// A checkpoint at `path`.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self { path: path.into() }
    }

    /// The state saved at this path for the problem of `fingerprint`, checked to fit
    /// `problem`; an error when there is none, it is another study's or it does not fit.
    pub fn resume(&self, fingerprint: u64, problem: &dyn Problem) -> Result<StudyState, StudyError> {
        let state = self.load()?.ok_or_else(|| StudyError::Checkpoint {
            path: self.path.clone(),
            reason: "not found: there is no study to resume".into(),
        })?;
        let mismatch = |reason: String| StudyError::Mismatch { path: self.path.clone(), reason };
        if state.fingerprint != fingerprint {
            return Err(mismatch("belongs to another scenario or study".into()));
        }
        state.optimizer.fits(problem).map_err(|e| mismatch(format!("is inconsistent: {e}")))?;
        Ok(state)
    }
}

/// Writes `text` to `path` through a temporary file beside it and a rename, so that a reader
/// (or a resumed run after a kill) sees the old file or the new one, never a part.
pub fn write_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension(format!("partial-{}", std::process::id()));
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}

impl Checkpointer for FileCheckpoint {
    fn save(&self, state: &StudyState) -> Result<(), StudyError> {
        let fail = |reason: String| StudyError::Checkpoint { path: self.path.clone(), reason };
        let text = serde_json::to_string(state).map_err(|e| fail(e.to_string()))?;
        write_atomically(&self.path, &text).map_err(|e| fail(e.to_string()))
    }

    fn load(&self) -> Result<Option<StudyState>, StudyError> {
        let fail = |reason: String| StudyError::Checkpoint { path: self.path.clone(), reason };
        match std::fs::read_to_string(&self.path) {
            Ok(text) => serde_json::from_str(&text).map(Some).map_err(|e| fail(e.to_string())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(fail(e.to_string())),
        }
    }
}

/// Watches a study (an extension point): progress, logs, files, a stop. Every method has a
/// default that does nothing.
pub trait Observer: Sync {
    /// A round begins, `state.optimizer.rounds()` rounds being done.
    fn begin_round(&self, _state: &StudyState) {}
    /// The k-th of the round's n evaluations has finished (from any worker thread).
    fn evaluated(&self, _k: usize, _n: usize) {}
    /// A round of `n` evaluations ended; its row is the last of `state.history` and the state
    /// has been checkpointed. `Break` stops the study after this round.
    fn end_round(&mut self, _state: &StudyState, _n: usize) -> Result<ControlFlow<()>, StudyError> {
        Ok(ControlFlow::Continue(()))
    }
}

/// How a study's run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyEnd {
    /// Every round asked for is done.
    Finished,
    /// The search converged before.
    Converged,
    /// Stopped early (by `stop_after` or an observer); resumable.
    Stopped,
    /// The budget (evaluations or wall time) does not allow another round: the state is the
    /// result for that budget; resumable with a larger one.
    Budget,
}

/// The study loop over a problem, an evaluator, observers and a checkpoint.
pub struct Study<'a> {
    problem: &'a dyn Problem,
    evaluator: &'a dyn Evaluator,
    observers: Vec<&'a mut dyn Observer>,
    checkpoint: Option<&'a dyn Checkpointer>,
    rounds: usize,
    stop_after: Option<usize>,
    budget: Option<usize>,
    wall: Option<std::time::Duration>,
}

impl<'a> Study<'a> {
    /// A study of `problem` whose batches `evaluator` evaluates: one round unless told more.
    pub fn new(problem: &'a dyn Problem, evaluator: &'a dyn Evaluator) -> Self {
        Self {
            problem,
            evaluator,
            observers: Vec::new(),
            checkpoint: None,
            rounds: 1,
            stop_after: None,
            budget: None,
            wall: None,
        }
    }
    /// Rounds in all, the initial one included (a resumed study counts those done).
    pub fn rounds(mut self, rounds: usize) -> Self {
        self.rounds = rounds;
        self
    }
    /// Adds an observer.
    pub fn observe(mut self, observer: &'a mut dyn Observer) -> Self {
        self.observers.push(observer);
        self
    }
    /// Saves the state after every round.
    pub fn checkpoint(mut self, checkpoint: &'a dyn Checkpointer) -> Self {
        self.checkpoint = Some(checkpoint);
        self
    }
    /// Stops after this many rounds of this run (a tidy kill: the checkpoint stays).
    pub fn stop_after(mut self, rounds: Option<usize>) -> Self {
        self.stop_after = rounds;
        self
    }
    /// At most this many evaluations in all: a round is not begun once they are made, nor
    /// when the last round's size would take the count past them (rounds after the first
    /// are as large as or smaller than it for every algorithm here).
    pub fn budget(mut self, evaluations: Option<usize>) -> Self {
        self.budget = evaluations;
        self
    }
    /// At most this much wall time for this run: a round is not begun when the longest
    /// round of this run would end past it. The first round of a run always runs.
    pub fn wall_budget(mut self, wall: Option<std::time::Duration>) -> Self {
        self.wall = wall;
        self
    }

    /// Whether the budget forbids the next round, given this run's elapsed time, its
    /// longest round and the size of the last one.
    fn out_of_budget(
        &self,
        state: &StudyState,
        elapsed: std::time::Duration,
        longest: Option<std::time::Duration>,
        last_n: Option<usize>,
    ) -> bool {
        let evaluations = self
            .budget
            .is_some_and(|b| state.evaluations >= b || last_n.is_some_and(|n| state.evaluations + n > b));
        let wall = self.wall.is_some_and(|w| longest.is_some_and(|r| elapsed + r > w));
        evaluations || wall
    }

    /// Runs rounds until every round is done, the search converges or something stops it.
    pub fn run(mut self, state: &mut StudyState) -> Result<StudyEnd, StudyError> {
        let mut this_run = 0;
        let started = std::time::Instant::now();
        let (mut longest, mut last_n) = (None::<std::time::Duration>, None::<usize>);
        loop {
            if state.converged {
                return Ok(StudyEnd::Converged);
            }
            if state.optimizer.rounds() >= self.rounds {
                return Ok(StudyEnd::Finished);
            }
            if self.stop_after.is_some_and(|k| this_run >= k) {
                return Ok(StudyEnd::Stopped);
            }
            if self.out_of_budget(state, started.elapsed(), longest, last_n) {
                return Ok(StudyEnd::Budget);
            }
            let round_start = std::time::Instant::now();
            for o in &self.observers {
                o.begin_round(state);
            }
            let round = state.optimizer.rounds();
            let designs = state.optimizer.ask(self.problem);
            if designs.is_empty() {
                state.converged = true;
                self.save(state)?;
                return Ok(StudyEnd::Converged);
            }
            let observers = &self.observers;
            let outcomes = self.evaluator.evaluate(self.problem, &designs, &|k, n| {
                for o in observers {
                    o.evaluated(k, n);
                }
            });
            for (d, o) in designs.iter().zip(&outcomes) {
                if let Err(e) = o {
                    state.failures.push(Failure { round, design: d.clone(), reason: e.0.clone() });
                }
            }
            let n = designs.len();
            state.optimizer.tell(self.problem, designs, scored(self.problem, outcomes));
            state.evaluations += n;
            this_run += 1;
            last_n = Some(n);
            longest = longest.max(Some(round_start.elapsed()));
            if state.reference.is_none() && self.problem.objectives().len() == 2 {
                state.reference = Some(reference_point(&state.members(), 2));
            }
            let row = history_row(state, self.problem);
            state.history.push(row);
            self.save(state)?;
            let mut stop = false;
            for o in self.observers.iter_mut() {
                stop |= o.end_round(state, n)?.is_break();
            }
            if stop {
                return Ok(StudyEnd::Stopped);
            }
        }
    }

    fn save(&self, state: &StudyState) -> Result<(), StudyError> {
        self.checkpoint.map_or(Ok(()), |c| c.save(state))
    }
}

/// The history row of the state's current population.
pub fn history_row(state: &StudyState, problem: &dyn Problem) -> HistoryRow {
    let pop = state.members();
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
        generation: state.optimizer.generation(),
        evaluations: state.evaluations,
        feasible_fraction: ok.len() as f64 / pop.len().max(1) as f64,
        best,
        best_constraints: leader.map(|m| m.evaluation.constraints.clone()).unwrap_or_default(),
        hypervolume: state.reference.as_ref().and_then(|r| pareto::hypervolume(&front, r)),
    }
}
