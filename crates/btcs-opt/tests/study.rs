//! The study loop (`btcs_opt::study`) with a mock optimiser and evaluator, and a real study
//! killed and resumed.

use std::ops::ControlFlow;
use std::sync::Mutex;

use btcs_opt::evaluator::{Done, Evaluator, Outcome, Threads};
use btcs_opt::nsga2::Member;
use btcs_opt::search::{self, Search, SearchSettings};
use btcs_opt::study::{Checkpointer, FileCheckpoint, Observer, Study, StudyEnd, StudyError, StudyState};
use btcs_opt::test_problems::{TestProblem, Which};
use btcs_opt::{Evaluation, EvaluationError, Optimizer, Problem};
use serde::{Deserialize, Serialize};

/// Asks two designs per round, `[round, 0]` and `[round, 1]`, for three rounds, then nothing
/// (converged); keeps the last batch told as its population.
#[derive(Serialize, Deserialize, Default)]
struct Mock {
    round: usize,
    told: Vec<Member>,
}

impl Optimizer for Mock {
    fn ask(&mut self, _: &dyn Problem) -> Vec<Vec<f64>> {
        if self.round == 3 {
            vec![]
        } else {
            vec![vec![self.round as f64, 0.0], vec![self.round as f64, 1.0]]
        }
    }
    fn tell(&mut self, problem: &dyn Problem, designs: Vec<Vec<f64>>, evaluations: Vec<Evaluation>) {
        self.told = designs
            .into_iter()
            .zip(evaluations)
            .map(|(d, e)| Member::new(problem, d.clone(), d, e))
            .collect();
        self.round += 1;
    }
}

#[typetag::serde(name = "mock")]
impl Search for Mock {
    fn members(&self) -> Vec<&Member> {
        self.told.iter().collect()
    }
    fn generation(&self) -> usize {
        self.round.saturating_sub(1)
    }
    fn label(&self) -> String {
        "mock".into()
    }
    fn fits(&self, _: &dyn Problem) -> Result<(), String> {
        Ok(())
    }
}

/// Evaluates in reverse order (as a distributed evaluator might finish), failing `[1, 1]`.
struct Backwards {
    batches: Mutex<Vec<usize>>,
}

impl Evaluator for Backwards {
    fn evaluate(&self, problem: &dyn Problem, designs: &[Vec<f64>], done: Done) -> Vec<Outcome> {
        self.batches.lock().unwrap().push(designs.len());
        let mut out: Vec<Option<Outcome>> = vec![None; designs.len()];
        for (k, i) in (0..designs.len()).rev().enumerate() {
            out[i] = Some(if designs[i] == [1.0, 1.0] {
                Err(EvaluationError("the wheel left the beam at x = 3 m".into()))
            } else {
                problem.evaluate(&designs[i])
            });
            done(k + 1, designs.len());
        }
        out.into_iter().map(Option::unwrap).collect()
    }
    fn slots(&self) -> usize {
        1
    }
}

#[derive(Default)]
struct Log {
    events: Mutex<Vec<String>>,
    stop_at: Option<usize>,
}

impl Observer for Log {
    fn begin_round(&self, state: &StudyState) {
        self.events.lock().unwrap().push(format!("begin {}", state.optimizer.rounds()));
    }
    fn evaluated(&self, k: usize, n: usize) {
        self.events.lock().unwrap().push(format!("{k}/{n}"));
    }
    fn end_round(&mut self, state: &StudyState, n: usize) -> Result<ControlFlow<()>, StudyError> {
        self.events.lock().unwrap().push(format!("end {n} ({} in all)", state.evaluations));
        Ok(if self.stop_at == Some(state.optimizer.rounds()) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        })
    }
}

#[derive(Default)]
struct Memory(Mutex<Vec<String>>);

impl Checkpointer for Memory {
    fn save(&self, state: &StudyState) -> Result<(), StudyError> {
        self.0.lock().unwrap().push(serde_json::to_string(state).unwrap());
        Ok(())
    }
    fn load(&self) -> Result<Option<StudyState>, StudyError> {
        Ok(self.0.lock().unwrap().last().map(|t| serde_json::from_str(t).unwrap()))
    }
}

#[test]
fn the_loop_asks_evaluates_tells_observes_and_checkpoints_in_order() {
    let problem = TestProblem::new(Which::Bnh);
    let evaluator = Backwards { batches: Mutex::new(vec![]) };
    let (mut log, store) = (Log::default(), Memory::default());
    let mut state = StudyState::new(7, Box::new(Mock::default()));
    let end = Study::new(&problem, &evaluator)
        .rounds(10)
        .observe(&mut log)
        .checkpoint(&store)
        .run(&mut state)
        .unwrap();
    // Three rounds of two, then an empty ask: converged, with a checkpoint saying so.
    assert_eq!(end, StudyEnd::Converged);
    assert_eq!(*evaluator.batches.lock().unwrap(), [2, 2, 2]);
    assert_eq!(
        *log.events.lock().unwrap(),
        [
            "begin 0",
            "1/2",
            "2/2",
            "end 2 (2 in all)",
            "begin 1",
            "1/2",
            "2/2",
            "end 2 (4 in all)",
            "begin 2",
            "1/2",
            "2/2",
            "end 2 (6 in all)",
            "begin 3"
        ]
    );
    assert_eq!(store.0.lock().unwrap().len(), 4);
    let saved = store.load().unwrap().unwrap();
    assert!(saved.converged && saved.evaluations == 6 && saved.history.len() == 3 && saved.fingerprint == 7);
    // The outcomes came back in reverse but are told in the designs' order; the failure keeps
    // its reason, in the state and on the member.
    let told = state.members();
    assert_eq!(told.iter().map(|m| m.design[1]).collect::<Vec<_>>(), [0.0, 1.0]);
    assert_eq!(state.failures.len(), 1);
    assert_eq!((state.failures[0].round, state.failures[0].design.clone()), (1, vec![1.0, 1.0]));
    assert!(state.failures[0].reason.contains("left the beam"));
    let failed = &saved.history[1];
    assert!(failed.feasible_fraction < 1.0);
    let member_failure = serde_json::to_string(&saved.failures).unwrap();
    assert!(member_failure.contains("x = 3 m"), "{member_failure}");
    // Evaluation values of the good designs are the problem's own.
    assert_eq!(told[0].evaluation, problem.evaluate(&[2.0, 0.0]).unwrap());
}

#[test]
fn an_observer_or_a_budget_stops_the_study_resumably() {
    let problem = TestProblem::new(Which::Bnh);
    let mut log = Log { stop_at: Some(2), ..Log::default() };
    let mut state = StudyState::new(0, Box::new(Mock::default()));
    let end = Study::new(&problem, &Threads).rounds(10).observe(&mut log).run(&mut state).unwrap();
    assert_eq!((end, state.evaluations), (StudyEnd::Stopped, 4));
    let end = Study::new(&problem, &Threads).rounds(10).budget(Some(4)).run(&mut state).unwrap();
    assert_eq!((end, state.evaluations), (StudyEnd::Budget, 4));
    // Rounds of 2: a budget of 5 allows one more (6 would pass it), then stops.
    let mut fresh = StudyState::new(0, Box::new(Mock::default()));
    let end = Study::new(&problem, &Threads).rounds(10).budget(Some(5)).run(&mut fresh).unwrap();
    assert_eq!((end, fresh.evaluations), (StudyEnd::Budget, 4));
    // A wall budget shorter than a round: the first round runs, no second one begins.
    let mut timed = StudyState::new(0, Box::new(Mock::default()));
    let wall = Some(std::time::Duration::from_nanos(1));
    let end = Study::new(&problem, &Threads).rounds(10).wall_budget(wall).run(&mut timed).unwrap();
    assert_eq!((end, timed.evaluations), (StudyEnd::Budget, 2));
    let end = Study::new(&problem, &Threads).rounds(10).run(&mut state).unwrap();
    assert_eq!((end, state.evaluations), (StudyEnd::Converged, 6));
}

#[test]
fn a_killed_study_resumed_ends_as_the_uninterrupted_one() {
    let dir = std::env::temp_dir().join(format!("btcs-opt-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let problem = TestProblem::new(Which::Tnk);
    let settings = SearchSettings { population: 12, seed: 5, ..SearchSettings::default() };
    let whole = FileCheckpoint::new(dir.join("whole.json"));
    let mut state = StudyState::new(1, search::build("nsga2", &settings).unwrap());
    Study::new(&problem, &Threads).rounds(6).checkpoint(&whole).run(&mut state).unwrap();

    let parts = FileCheckpoint::new(dir.join("parts.json"));
    let mut first = StudyState::new(1, search::build("nsga2", &settings).unwrap());
    let end = Study::new(&problem, &Threads)
        .rounds(6)
        .stop_after(Some(2))
        .checkpoint(&parts)
        .run(&mut first)
        .unwrap();
    assert_eq!(end, StudyEnd::Stopped);
    drop(first);
    // Another fingerprint is refused; the right one resumes to the same bytes.
    assert!(matches!(parts.resume(2, &problem), Err(StudyError::Mismatch { .. })));
    let mut resumed = parts.resume(1, &problem).unwrap();
    assert_eq!(
        Study::new(&problem, &Threads).rounds(6).checkpoint(&parts).run(&mut resumed).unwrap(),
        StudyEnd::Finished
    );
    let read = |p: &FileCheckpoint| std::fs::read_to_string(&p.path).unwrap();
    assert_eq!(read(&whole), read(&parts));
    // A checkpoint of another problem's shape does not fit.
    let other = TestProblem::new(Which::Osy);
    assert!(matches!(parts.resume(1, &other), Err(StudyError::Mismatch { .. })));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn algorithms_are_found_by_name_and_an_unknown_name_lists_them() {
    let names: Vec<&str> = search::algorithms().iter().map(|a| a.name).collect();
    assert!(names.contains(&"nsga2") && names.contains(&"pattern-search"), "{names:?}");
    let err = search::build("simplex", &SearchSettings::default()).err().unwrap();
    assert!(err.contains("unknown algorithm `simplex`"), "{err}");
    // The message lists every registered algorithm, in the registry's order.
    assert!(err.ends_with(&format!("known: {}", names.join(", "))), "{err}");
}
