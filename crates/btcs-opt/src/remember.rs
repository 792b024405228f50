//! An evaluator that remembers: every outcome written to a file as it arrives (after each chunk
//! of one design per evaluation slot), so that the work
//! a study does after its search — the re-evaluation of a screened front, the smoothing path of
//! the compromise — is not repeated by `--resume` after a kill.
//!
//! The search itself resumes from its checkpoint (`study.rs`); what follows it asks for designs
//! that are a deterministic function of the checkpoint, so a resumed run asks for the same
//! designs again, and finds them here. Entries are keyed by the design's bits and belong to one
//! study (the digest of its scenario): a file of another study is ignored. Evaluation is
//! deterministic, so a remembered outcome is the one a fresh evaluation would give, bit for bit
//! (JSON keeps every f64 exactly; non-finite values as `lossless` writes them).

use std::path::PathBuf;
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use crate::evaluator::{Done, Evaluator, Outcome};
use crate::{Evaluation, EvaluationError, Problem};

/// One remembered evaluation; a failed one keeps its reason in `evaluation.failure`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Entry {
    #[serde(with = "crate::lossless::vec")]
    design: Vec<f64>,
    evaluation: Evaluation,
}

#[derive(Debug, Serialize, Deserialize)]
struct Store {
    digest: u64,
    entries: Vec<Entry>,
}

/// Evaluates through `inner`, remembering every outcome in a file (see the module docs).
pub struct Remembering<'a> {
    inner: &'a dyn Evaluator,
    path: PathBuf,
    digest: u64,
    known: Mutex<Vec<Entry>>,
    /// Why the file could not be written, the last time it could not (the study goes on: only
    /// a later `--resume` loses the work).
    pub write_error: Mutex<Option<String>>,
}

impl<'a> Remembering<'a> {
    /// An evaluator over `inner` keeping its file at `path`. With `resume`, the outcomes the
    /// file holds for the study `digest` are known from the start; otherwise (a fresh study)
    /// none are, and the file is rewritten from scratch at the first batch.
    pub fn open(inner: &'a dyn Evaluator, path: PathBuf, digest: u64, resume: bool) -> Self {
        let known = if resume {
            std::fs::read_to_string(&path)
                .ok()
                .and_then(|t| serde_json::from_str::<Store>(&t).ok())
                .filter(|s| s.digest == digest)
                .map(|s| s.entries)
                .unwrap_or_default()
        } else {
            Vec::new()
        };
        Self { inner, path, digest, known: Mutex::new(known), write_error: Mutex::new(None) }
    }

    /// Outcomes remembered so far.
    pub fn remembered(&self) -> usize {
        self.known.lock().map_or(0, |k| k.len())
    }

    fn find(known: &[Entry], design: &[f64]) -> Option<Outcome> {
        let same = |a: &[f64]| {
            a.len() == design.len() && a.iter().zip(design).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        known.iter().find(|e| same(&e.design)).map(|e| match &e.evaluation.failure {
            Some(reason) => Err(EvaluationError(reason.clone())),
            None => Ok(e.evaluation.clone()),
        })
    }

    fn save(&self, known: &[Entry]) {
        let store = Store { digest: self.digest, entries: known.to_vec() };
        let written = serde_json::to_string(&store)
            .map_err(|e| e.to_string())
            .and_then(|text| crate::study::write_atomically(&self.path, &text).map_err(|e| e.to_string()));
        if let (Err(e), Ok(mut slot)) = (written, self.write_error.lock()) {
            *slot = Some(format!("{}: {e}", self.path.display()));
        }
    }
}

impl Evaluator for Remembering<'_> {
    fn evaluate(&self, problem: &dyn Problem, designs: &[Vec<f64>], done: Done) -> Vec<Outcome> {
        let mut known = self.known.lock().unwrap_or_else(|p| p.into_inner());
        let mut outcomes: Vec<Option<Outcome>> = designs.iter().map(|d| Self::find(&known, d)).collect();
        let hits = outcomes.iter().filter(|o| o.is_some()).count();
        let missing: Vec<usize> = (0..designs.len()).filter(|&i| outcomes[i].is_none()).collect();
        let n = designs.len();
        for k in 1..=hits {
            done(k, n);
        }
        // In chunks of one design per evaluation slot, the file rewritten after each: a kill
        // loses at most the chunk in flight. (The chunking changes when outcomes are saved,
        // never what they are.)
        let mut finished = hits;
        for chunk in missing.chunks(self.inner.slots().max(1)) {
            let asked: Vec<Vec<f64>> = chunk.iter().map(|&i| designs[i].clone()).collect();
            let fresh = self.inner.evaluate(problem, &asked, &|k, _| done(finished + k, n));
            finished += chunk.len();
            for (&i, outcome) in chunk.iter().zip(fresh) {
                let evaluation = match &outcome {
                    Ok(e) => e.clone(),
                    Err(e) => Evaluation::failed(problem, e),
                };
                known.push(Entry { design: designs[i].clone(), evaluation });
                outcomes[i] = Some(outcome);
            }
            self.save(&known);
        }
        outcomes.into_iter().map(|o| o.expect("every design answered")).collect()
    }

    fn slots(&self) -> usize {
        self.inner.slots()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;
    use crate::evaluator::Threads;
    use crate::{Constraint, DesignVariable, Domain, Objective, Sense};

    /// f = x² (and 1/x, infinite at 0); designs above 5 fail. Counts its evaluations.
    struct Counted {
        calls: AtomicUsize,
        variables: Vec<DesignVariable>,
        objectives: Vec<Objective>,
        constraints: Vec<Constraint>,
    }

    impl Counted {
        fn new() -> Self {
            Self {
                calls: AtomicUsize::new(0),
                variables: vec![DesignVariable {
                    name: "x".into(),
                    unit: String::new(),
                    domain: Domain::Continuous { lower: -10.0, upper: 10.0 },
                }],
                objectives: vec![
                    Objective { name: "f".into(), sense: Sense::Minimise },
                    Objective { name: "g".into(), sense: Sense::Minimise },
                ],
                constraints: vec![Constraint { name: "x".into(), limit: 0.0, lower_bound: true }],
            }
        }
    }

    impl Problem for Counted {
        fn variables(&self) -> &[DesignVariable] {
            &self.variables
        }
        fn objectives(&self) -> &[Objective] {
            &self.objectives
        }
        fn constraints(&self) -> &[Constraint] {
            &self.constraints
        }
        fn evaluate(&self, x: &[f64]) -> Result<Evaluation, EvaluationError> {
            self.calls.fetch_add(1, Ordering::SeqCst);
            if x[0] > 5.0 {
                return Err(EvaluationError(format!("x = {} too large", x[0])));
            }
            Ok(Evaluation::new(vec![x[0] * x[0], 1.0 / x[0]], vec![x[0]]))
        }
    }

    fn bits(o: &[Outcome]) -> Vec<String> {
        o.iter()
            .map(|o| match o {
                Ok(e) => format!(
                    "{:?}",
                    e.objectives.iter().chain(&e.constraints).map(|v| v.to_bits()).collect::<Vec<_>>()
                ),
                Err(e) => format!("error {}", e.0),
            })
            .collect()
    }

    #[test]
    fn a_resumed_evaluator_answers_from_its_file_bit_for_bit() {
        let dir = std::env::temp_dir().join(format!("btcs-remember-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("after-search.json");
        let p = Counted::new();
        let designs = vec![vec![1.0 / 3.0], vec![0.0], vec![7.0], vec![2.0]];
        let first = Remembering::open(&Threads, path.clone(), 42, false);
        let a = first.evaluate(&p, &designs, &|_, _| {});
        assert_eq!(p.calls.load(Ordering::SeqCst), 4);
        // The same designs again: from memory, in the order asked, with the progress counted.
        let seen = AtomicUsize::new(0);
        let again = first.evaluate(&p, &[designs[3].clone(), designs[0].clone()], &|k, n| {
            assert!(k <= n);
            seen.fetch_add(1, Ordering::SeqCst);
        });
        assert_eq!(p.calls.load(Ordering::SeqCst), 4, "nothing evaluated twice");
        assert_eq!(seen.load(Ordering::SeqCst), 2);
        assert_eq!(bits(&again), vec![bits(&a)[3].clone(), bits(&a)[0].clone()]);
        // A resumed run (a new process): everything from the file, infinities and the failure's
        // reason included; a new design mixed in is evaluated alone.
        let resumed = Remembering::open(&Threads, path.clone(), 42, true);
        assert_eq!(resumed.remembered(), 4);
        let mut asked = designs.clone();
        asked.insert(1, vec![3.0]);
        let b = resumed.evaluate(&p, &asked, &|_, _| {});
        assert_eq!(p.calls.load(Ordering::SeqCst), 5);
        let mut expected = bits(&a);
        expected.insert(1, bits(&[p.evaluate(&[3.0])])[0].clone());
        assert_eq!(bits(&b), expected);
        assert!(matches!(&b[3], Err(e) if e.0 == "x = 7 too large"));
        // Another study's file, or a fresh start, remembers nothing.
        assert_eq!(Remembering::open(&Threads, path.clone(), 43, true).remembered(), 0);
        assert_eq!(Remembering::open(&Threads, path.clone(), 42, false).remembered(), 0);
        // A file that cannot be read back (cut short by hand) is ignored, not an error.
        std::fs::write(&path, "{\"digest\": 42, \"entries\": [").unwrap();
        assert_eq!(Remembering::open(&Threads, path, 42, true).remembered(), 0);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
