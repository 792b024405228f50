//! ParEGO against NSGA-II on the 30-variable ZDT problems at the full study's ratio of designs:
//! ParEGO's 176 (16 + 20 rounds of 8, as `examples/paper/full-study.toml` searches) against
//! NSGA-II's 832 (32 × 26), the designs that NSGA-II's ten times the study's passages buy
//! (BENCHMARKS.md, "ParEGO against NSGA-II in 30 variables"). Feasible designs' hypervolume on
//! the reference point (1.1, 7), seeds 1–3, medians.
//!
//! `cargo run --release -p btcs-opt --example zdt_budget` (about a minute on one core).

use btcs_opt::evaluator::Threads;
use btcs_opt::pareto::hypervolume;
use btcs_opt::search::{self, SearchSettings};
use btcs_opt::select::feasible;
use btcs_opt::study::{Study, StudyState};
use btcs_opt::test_problems::{TestProblem, Which};

/// Hypervolume of every feasible design `algorithm` evaluated in `rounds` rounds.
fn hypervolume_after(
    which: Which,
    algorithm: &str,
    population: usize,
    rounds: usize,
    seed: u64,
) -> (f64, usize) {
    let problem = TestProblem::new(which);
    let settings = SearchSettings { population, seed, ..SearchSettings::default() };
    let mut state = StudyState::new(0, search::build(algorithm, &settings).expect("a known algorithm"));
    Study::new(&problem, &Threads).rounds(rounds).run(&mut state).expect("no checkpoint to fail");
    let points: Vec<Vec<f64>> =
        state.members().iter().filter(|m| feasible(m)).map(|m| m.minimised.clone()).collect();
    (hypervolume(&points, &[1.1, 7.0]).unwrap_or(0.0), state.evaluations)
}

fn main() {
    println!("problem,algorithm,designs,seed,hypervolume");
    for which in [Which::Zdt1, Which::Zdt2, Which::Zdt3] {
        for (algorithm, population, rounds) in [("parego", 8, 21), ("nsga2", 32, 26)] {
            let mut values = Vec::new();
            for seed in 1..=3 {
                let (h, designs) = hypervolume_after(which, algorithm, population, rounds, seed);
                println!("{which:?},{algorithm},{designs},{seed},{h:.4}");
                values.push(h);
            }
            values.sort_by(f64::total_cmp);
            eprintln!("{which:?} {algorithm}: median {:.4}", values[1]);
        }
    }
}
