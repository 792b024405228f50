//! NSGA-II against pymoo's NSGA-II on ZDT1–3 and the constrained BNH, TNK, OSY (hypervolume
//! after the same budget, median over five seeds, within 2 %: the numbers come from
//! `bench/pymoo/nsga2_reference.py`, committed in `tests/data/pymoo_nsga2.json`); constrained
//! domination invariants; a resumed run equals an uninterrupted one bit for bit.

use btcs_opt::executor;
use btcs_opt::nsga2::{Nsga2, Nsga2Settings};
use btcs_opt::pareto::{Scored, constrained_dominates, hypervolume, non_dominated_fronts, pareto_dominates};
use btcs_opt::test_problems::{TestProblem, Which};
use proptest::prelude::*;

fn final_hypervolume(
    which: Which,
    reference: &[f64],
    population: usize,
    generations: usize,
    seed: u64,
) -> f64 {
    let problem = TestProblem::new(which);
    let mut opt = Nsga2::new(Nsga2Settings { population, seed, ..Nsga2Settings::default() });
    // The initial population plus `generations` generations, as pymoo's n_gen counts them.
    executor::run(&mut opt, &problem, generations, |_, _, _| std::ops::ControlFlow::Continue(()));
    let front: Vec<Vec<f64>> =
        opt.front().iter().filter(|m| m.violation == 0.0).map(|m| m.minimised.clone()).collect();
    hypervolume(&front, reference).unwrap()
}

#[test]
fn hypervolume_matches_pymoo_on_the_test_problems() {
    let reference: serde_json::Value =
        serde_json::from_str(include_str!("data/pymoo_nsga2.json")).expect("committed pymoo figures");
    for (key, which) in [
        ("zdt1", Which::Zdt1),
        ("zdt2", Which::Zdt2),
        ("zdt3", Which::Zdt3),
        ("bnh", Which::Bnh),
        ("tnk", Which::Tnk),
        ("osy", Which::Osy),
    ] {
        let r = &reference[key];
        let point: Vec<f64> =
            r["reference_point"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let (pop, gens) =
            (r["population"].as_u64().unwrap() as usize, r["generations"].as_u64().unwrap() as usize);
        let mut hv: Vec<f64> =
            (1..=5).map(|seed| final_hypervolume(which, &point, pop, gens, seed)).collect();
        hv.sort_by(f64::total_cmp);
        let (ours, theirs) = (hv[2], r["median"].as_f64().unwrap());
        let rel = (ours - theirs) / theirs;
        println!("{key}: median hypervolume {ours:.6} vs pymoo {theirs:.6} ({:+.2} %)", 100.0 * rel);
        assert!(rel.abs() < 0.02, "{key}: {ours} vs {theirs}");
    }
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    let problem = TestProblem::new(Which::Osy);
    let settings = Nsga2Settings { population: 40, seed: 9, ..Nsga2Settings::default() };
    let mut straight = Nsga2::new(settings.clone());
    executor::run(&mut straight, &problem, 12, |_, _, _| std::ops::ControlFlow::Continue(()));
    // Stop after 5 rounds, keep only the serialised state, continue from it.
    let mut first = Nsga2::new(settings);
    executor::run(&mut first, &problem, 5, |_, _, _| std::ops::ControlFlow::Continue(()));
    let checkpoint = serde_json::to_string(&first).unwrap();
    drop(first);
    let mut resumed: Nsga2 = serde_json::from_str(&checkpoint).unwrap();
    executor::run(&mut resumed, &problem, 7, |_, _, _| std::ops::ControlFlow::Continue(()));
    assert_eq!(serde_json::to_string(&resumed).unwrap(), serde_json::to_string(&straight).unwrap());
    assert_eq!(resumed.generation, 11);
}

#[test]
fn a_hand_edited_checkpoint_is_an_error_not_a_panic() {
    // Issue #13, item 3: a checkpoint edited by hand (a gene removed, the population
    // truncated) must be refused by `fits` before the search touches it.
    let problem = TestProblem::new(Which::Osy);
    let mut o = Nsga2::new(Nsga2Settings { population: 8, seed: 3, ..Nsga2Settings::default() });
    executor::run(&mut o, &problem, 2, |_, _, _| std::ops::ControlFlow::Continue(()));
    assert_eq!(o.fits(&problem), Ok(()));
    let mut short_gene = o.clone();
    short_gene.population[3].genes.pop();
    let e = short_gene.fits(&problem).unwrap_err();
    assert!(e.contains("genes"), "{e}");
    let mut truncated = o.clone();
    truncated.population.truncate(5);
    assert!(truncated.fits(&problem).unwrap_err().contains("5 members for a population of 8"));
    let mut odd = o.clone();
    odd.settings.population = 7;
    assert!(odd.fits(&problem).is_err());
    // Through JSON, as a resume reads it: the edited file still parses, `fits` refuses it.
    let mut v: serde_json::Value = serde_json::to_value(&o).unwrap();
    v["population"][0]["evaluation"]["constraints"].as_array_mut().unwrap().clear();
    let edited: Nsga2 = serde_json::from_value(v).unwrap();
    assert!(edited.fits(&problem).unwrap_err().contains("constraints"));
}

struct P(Vec<f64>, f64);
impl Scored for P {
    fn objectives(&self) -> &[f64] {
        &self.0
    }
    fn violation(&self) -> f64 {
        self.1
    }
}

proptest! {
    /// A feasible design is never dominated by an infeasible one, and the first front holds no
    /// feasible design dominated by another feasible one.
    #[test]
    fn constrained_domination_invariants(points in prop::collection::vec((0.0..10.0f64, 0.0..10.0f64, prop::bool::ANY, 0.0..3.0f64), 2..60)) {
        let pts: Vec<P> = points.iter().map(|&(a, b, feasible, v)| P(vec![a, b], if feasible { 0.0 } else { v + 1e-3 })).collect();
        for a in &pts {
            for b in &pts {
                if a.1 > 0.0 && b.1 == 0.0 {
                    prop_assert!(!constrained_dominates(a, b));
                }
            }
        }
        let fronts = non_dominated_fronts(&pts);
        let first: Vec<&P> = fronts[0].iter().map(|&i| &pts[i]).collect();
        for a in first.iter().filter(|p| p.1 == 0.0) {
            for b in pts.iter().filter(|p| p.1 == 0.0) {
                prop_assert!(!pareto_dominates(&b.0, &a.0));
            }
        }
        // Any feasible design puts only feasible designs in the first front.
        if pts.iter().any(|p| p.1 == 0.0) {
            prop_assert!(first.iter().all(|p| p.1 == 0.0));
        }
        prop_assert_eq!(fronts.iter().map(Vec::len).sum::<usize>(), pts.len());
    }
}

/// min (x − 2)² + (y − 1)² subject to x ≤ 1.5, over [0, 3]²: the optimum is (1.5, 1), f = 0.25.
struct Bowl(Vec<btcs_opt::DesignVariable>, Vec<btcs_opt::Objective>, Vec<btcs_opt::Constraint>);

impl btcs_opt::Problem for Bowl {
    fn variables(&self) -> &[btcs_opt::DesignVariable] {
        &self.0
    }
    fn objectives(&self) -> &[btcs_opt::Objective] {
        &self.1
    }
    fn constraints(&self) -> &[btcs_opt::Constraint] {
        &self.2
    }
    fn evaluate(&self, x: &[f64]) -> Result<btcs_opt::Evaluation, btcs_opt::EvaluationError> {
        Ok(btcs_opt::Evaluation::new(vec![(x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)], vec![x[0]]))
    }
}

#[test]
fn pattern_search_finds_a_constrained_optimum_and_never_worsens() {
    use btcs_opt::pattern::{PatternSearch, PatternSettings};
    use btcs_opt::{Constraint, DesignVariable, Domain, Objective, Sense};
    let var = |n: &str| DesignVariable {
        name: n.into(),
        unit: "1".into(),
        domain: Domain::Continuous { lower: 0.0, upper: 3.0 },
    };
    let problem = Bowl(
        vec![var("x"), var("y")],
        vec![Objective { name: "f".into(), sense: Sense::Minimise }],
        vec![Constraint { name: "x".into(), limit: 1.5, lower_bound: false }],
    );
    // Start infeasible at (2.9, 0.1).
    let mut ps = PatternSearch::new(PatternSettings {
        start: Some(vec![2.9, 0.1]),
        min_step: 1e-6,
        ..PatternSettings::default()
    });
    let mut history: Vec<(f64, f64)> = Vec::new();
    executor::run(&mut ps, &problem, 500, |p, _, _| {
        let inc = p.incumbent.as_ref().unwrap();
        history.push((inc.violation, inc.minimised[0]));
        std::ops::ControlFlow::Continue(())
    });
    let inc = ps.incumbent.as_ref().unwrap();
    println!(
        "pattern search: {:?} f = {:.3e} after {} iterations",
        inc.design, inc.minimised[0], ps.iteration
    );
    assert!(inc.violation == 0.0);
    assert!((inc.design[0] - 1.5).abs() < 1e-5 && (inc.design[1] - 1.0).abs() < 1e-5, "{:?}", inc.design);
    assert!((inc.minimised[0] - 0.25).abs() < 1e-5);
    // The incumbent never gets worse: violation falls to 0, then the objective never rises.
    for w in history.windows(2) {
        let (a, b) = (w[0], w[1]);
        assert!(b.0 <= a.0 && (a.0 > 0.0 || b.1 <= a.1), "{a:?} → {b:?}");
    }
    // It resumes like NSGA-II: its whole state serialises.
    let copy: PatternSearch = serde_json::from_str(&serde_json::to_string(&ps).unwrap()).unwrap();
    assert_eq!(copy, ps);
}
