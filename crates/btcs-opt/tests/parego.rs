//! ParEGO against NSGA-II at equal evaluation budgets on the constrained test problems: the
//! sample-efficient search must reach a larger hypervolume when designs are few (the regime of
//! a study whose every design costs passages).

use btcs_opt::evaluator::Threads;
use btcs_opt::pareto::hypervolume;
use btcs_opt::search::{self, SearchSettings};
use btcs_opt::select::feasible;
use btcs_opt::study::{Study, StudyState};
use btcs_opt::test_problems::{TestProblem, Which};

/// Hypervolume of the feasible first front after `rounds` rounds of `algorithm`.
fn final_hypervolume(
    which: Which,
    algorithm: &str,
    population: usize,
    rounds: usize,
    seed: u64,
    reference: &[f64],
) -> (f64, usize) {
    let problem = TestProblem::new(which);
    let settings = SearchSettings { population, seed, ..SearchSettings::default() };
    let mut state = StudyState::new(0, search::build(algorithm, &settings).unwrap());
    Study::new(&problem, &Threads).rounds(rounds).run(&mut state).unwrap();
    let front: Vec<Vec<f64>> =
        state.members().iter().filter(|m| m.rank == 0 && feasible(m)).map(|m| m.minimised.clone()).collect();
    (hypervolume(&front, reference).unwrap_or(0.0), state.evaluations)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn parego_beats_nsga2_at_equal_small_budgets() {
    // 64 evaluations: ParEGO 16 initial + 6 rounds of 8; NSGA-II 8 × 8 rounds; medians over
    // seeds 1–3. Measured (2026-12-15): BNH 5157.9 against 4612.5 (NSGA-II with ten times the
    // budget: 4958.7), TNK 0.561 against 0.210 (0.604), OSY 10484 against 2559 (12605), ZDT1
    // (reference (1.1, 7)) 4.247 against 3.855 (5.632). Required: at least 5 % more at the
    // same budget on every problem (the smallest margin measured is ZDT1's 10 %), and on BNH
    // more than NSGA-II with ten times the budget.
    for (which, reference) in [
        (Which::Bnh, vec![140.0, 50.0]),
        (Which::Tnk, vec![1.2, 1.2]),
        (Which::Osy, vec![0.0, 80.0]),
        (Which::Zdt1, vec![1.1, 7.0]),
    ] {
        let mut p = Vec::new();
        let mut n = Vec::new();
        for seed in 1..=3 {
            let (hp, ep) = final_hypervolume(which, "parego", 8, 7, seed, &reference);
            let (hn, en) = final_hypervolume(which, "nsga2", 8, 8, seed, &reference);
            assert_eq!((ep, en), (64, 64));
            p.push(hp);
            n.push(hn);
        }
        let (mp, mn) = (median(p.clone()), median(n.clone()));
        println!("{which:?}: ParEGO {p:?} (median {mp:.4}), NSGA-II {n:?} (median {mn:.4})");
        assert!(mp > 1.05 * mn, "{which:?}: ParEGO {mp} not 5 % above NSGA-II {mn}");
        if which == Which::Bnh {
            let ten = median(
                (1..=3).map(|seed| final_hypervolume(which, "nsga2", 16, 40, seed, &reference).0).collect(),
            );
            assert!(mp > ten, "BNH: ParEGO at 64 evaluations {mp} ≤ NSGA-II at 640 {ten}");
        }
    }
}

#[test]
fn a_parego_study_resumes_bit_for_bit_and_fills_its_batches() {
    use btcs_opt::study::FileCheckpoint;
    let dir = std::env::temp_dir().join(format!("btcs-parego-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let problem = TestProblem::new(Which::Bnh);
    let settings = SearchSettings { population: 6, seed: 9, ..SearchSettings::default() };
    let (whole, parts) =
        (FileCheckpoint::new(dir.join("whole.json")), FileCheckpoint::new(dir.join("parts.json")));
    let mut a = StudyState::new(0, search::build("parego", &settings).unwrap());
    Study::new(&problem, &Threads).rounds(4).checkpoint(&whole).run(&mut a).unwrap();
    // 12 initial designs, then 6 per round, all distinct.
    assert_eq!(a.evaluations, 12 + 3 * 6);
    let designs: Vec<&Vec<f64>> = a.members().iter().map(|m| &m.design).collect();
    for (i, d) in designs.iter().enumerate() {
        assert!(designs[..i].iter().all(|e| e != d), "design {i} repeated");
    }
    let mut b = StudyState::new(0, search::build("parego", &settings).unwrap());
    Study::new(&problem, &Threads).rounds(4).stop_after(Some(2)).checkpoint(&parts).run(&mut b).unwrap();
    let mut b = parts.resume(0, &problem).unwrap();
    Study::new(&problem, &Threads).rounds(4).checkpoint(&parts).run(&mut b).unwrap();
    assert_eq!(std::fs::read(&whole.path).unwrap(), std::fs::read(&parts.path).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}
