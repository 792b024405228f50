//! Progress of a study per evaluation, on a terminal or in a log.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Progress of a study, per evaluation: a bar over the evaluations with its ETA on a terminal;
/// elsewhere (a cluster job's log, a pipe) a plain line at most every 5 s with the generation,
/// the evaluations done and an estimate of the time left. Called from the worker threads.
pub(super) struct StudyProgress {
    pub(super) bar: ProgressBar,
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
    /// What the plain lines name instead of the generation (a stage after the search).
    stage: Option<&'static str>,
}

impl StudyProgress {
    pub(super) fn new(quiet: bool, total_rounds: usize, rounds_done: usize, evaluations: usize) -> Self {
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
            stage: None,
        }
    }

    /// Progress of one batch after the search, its plain lines naming `stage` (e.g. the
    /// screened front run again on the full model).
    pub(super) fn stage(quiet: bool, stage: &'static str) -> Self {
        Self { stage: Some(stage), ..Self::new(quiet, 1, 0, 0) }
    }

    pub(super) fn begin_round(&self, rounds_done: usize) {
        self.round.store(rounds_done, Ordering::Relaxed);
    }

    /// Evaluation `k` of the round's `n` has finished.
    pub(super) fn evaluated(&self, k: usize, n: usize) {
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
        let at = match self.stage {
            Some(stage) => stage.to_string(),
            None => format!("generation {}/{}", round, self.total_rounds - 1),
        };
        eprintln!(
            "btcs: {at}: evaluation {k}/{n} ({} in all), {elapsed:.0} s elapsed, about {left:.0} s left",
            before + k
        );
    }

    /// The round made `n` evaluations; `summary` is its one-line result.
    pub(super) fn end_round(&self, n: usize, summary: String) {
        self.before.fetch_add(n, Ordering::Relaxed);
        self.this_run.fetch_add(n, Ordering::Relaxed);
        self.bar.set_message(summary.clone());
        if self.plain && !self.quiet {
            eprintln!("btcs: generation {} done: {summary}", self.round.load(Ordering::Relaxed));
        }
    }
}
