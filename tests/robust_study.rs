//! Robust studies: a load case standing for several irregularity realisations, constraints
//! in every realisation or as chance constraints, objectives as a percentile over them.

mod common;

use btcs::opt::Problem;
use btcs::optimise::ScenarioProblem;
use common::{Edit, parse};

/// The pad-transition study, shortened, with `cases` and extra `[optimise]` keys.
fn study(cases: &str, extra: &str) -> btcs::Scenario {
    let text = include_str!("../examples/optimise/pad-transition.toml")
        .edit("duration = 0.85", "duration = 0.3")
        .edit(
            "cases = [{ name = \"seed1\", seed = 1 }, { name = \"seed2\", seed = 2 }]",
            &format!("cases = {cases}\n{extra}"),
        );
    parse(&text)
}

#[test]
fn a_case_of_realisations_is_every_realisation_and_constraints_hold_in_each() {
    let s = study("[{ name = \"rough\", seed = 4, realisations = 3 }]", "");
    let spec = s.optimise.clone().unwrap();
    let problem = ScenarioProblem::new(&s, &spec);
    let design = problem.design_of(&s);
    let cases = problem.cases_for(&design);
    let names: Vec<&str> = cases.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(names, ["rough.r1", "rough.r2", "rough.r3"]);
    let seeds: Vec<Option<u64>> = cases.iter().map(|c| c.1.contact.irregularity.seed()).collect();
    assert_eq!(seeds, [Some(4), Some(5), Some(6)]);
    // Each realisation run on its own, then the study's evaluation.
    let r_min: Vec<f64> = cases
        .iter()
        .map(|(_, c)| btcs::simulate(c).unwrap().criteria.iter().find(|k| k.name == "R_min").unwrap().value)
        .collect();
    let e = problem.evaluate(&design).unwrap();
    let k = problem.constraints().iter().position(|c| c.name == "R_min").unwrap();
    assert_eq!(
        e.constraints[k],
        r_min.iter().copied().fold(f64::INFINITY, f64::min),
        "the worst realisation"
    );
    // The same study with a chance of 1/3: one realisation of three may fail, so the value
    // against the limit is the second smallest.
    let chancy = study("[{ name = \"rough\", seed = 4, realisations = 3 }]", "chance = 0.34");
    let problem = ScenarioProblem::new(&chancy, chancy.optimise.as_ref().unwrap());
    let e = problem.evaluate(&design).unwrap();
    let mut sorted = r_min.clone();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(e.constraints[k], sorted[1]);
    // The objectives at their 50 % percentile: the median realisation's d23.
    let median = study("[{ name = \"rough\", seed = 4, realisations = 3 }]", "").optimise.unwrap();
    let spec =
        btcs::optimise::OptimiseSpec { aggregate: btcs::optimise::Aggregate::Percentile(50.0), ..median };
    let problem = ScenarioProblem::new(&s, &spec);
    let d23: Vec<f64> = cases
        .iter()
        .map(|(_, c)| btcs::simulate(c).unwrap().criteria.iter().find(|k| k.name == "d23").unwrap().value)
        .collect();
    let mut d = d23.clone();
    d.sort_by(f64::total_cmp);
    assert_eq!(problem.evaluate(&design).unwrap().objectives[0], d[1]);
}

#[test]
fn robust_keys_are_checked() {
    let cases = "cases = [{ name = \"seed1\", seed = 1 }, { name = \"seed2\", seed = 2 }]";
    let pad = include_str!("../examples/optimise/pad-transition.toml");
    let err = |text: &str| {
        btcs::diagnostics::parse(text, "r.toml", btcs::diagnostics::Format::Toml).unwrap_err().to_string()
    };
    let e = err(&pad.edit(cases, "cases = [{ realisations = 0 }]"));
    assert!(e.contains("optimise.cases[0].realisations"), "{e}");
    let e = err(&pad.edit(cases, "chance = 1.5"));
    assert!(e.contains("optimise.chance"), "{e}");
    let e = err(&pad.edit("aggregate = \"worst\"", "aggregate = { percentile = 120.0 }"));
    assert!(e.contains("optimise.aggregate.percentile") && e.contains("[0, 100]"), "{e}");
    // Realisations of a deterministic profile are refused.
    let smooth = include_str!("../examples/optimise/pad-transition.toml")
        .edit("cases = [{ name = \"seed1\", seed = 1 }, { name = \"seed2\", seed = 2 }]", "cases = [{ realisations = 2 }]")
        .edit("irregularity = { type = \"random\", spectrum = \"german-low\", seed = 1, wavelength_min = 1.0, wavelength_max = 30.0, from = -10.0, to = 120.0 }", "irregularity = { type = \"none\" }");
    let err =
        btcs::diagnostics::parse(&smooth, "r.toml", btcs::diagnostics::Format::Toml).unwrap_err().to_string();
    assert!(err.contains("realisations need a random rail profile"), "{err}");
}

#[test]
fn a_screening_problem_is_the_study_on_its_cheaper_model() {
    let s = study("[{ name = \"rough\", seed = 4, realisations = 3 }, { name = \"smooth\" }]", "");
    let mut spec = s.optimise.clone().unwrap();
    spec.screening = Some(btcs::optimise::Screening {
        time_step: Some(4e-4),
        rail_element_length: None,
        realisations: Some(2),
        reevaluate: 8,
    });
    let problem = ScenarioProblem::new(&s, &spec);
    let design = problem.design_of(&s);
    assert_eq!(problem.passages_per_design(), problem.cases_for(&design).len());
    assert_eq!(problem.passages_per_design(), 4);
    let cheap = problem.screening().expect("a screening model");
    assert!(cheap.screening().is_none(), "the cheap model is not screened again");
    let cases = cheap.cases_for(&design);
    let names: Vec<&str> = cases.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(names, ["rough.r1", "rough.r2", "smooth"], "the first realisations, same seeds");
    assert_eq!(cases[1].1.contact.irregularity.seed(), Some(5));
    assert_eq!(cheap.passages_per_design(), 3);
    assert!(cases.iter().all(|(_, c)| c.analysis.time_step == 4e-4));
    assert!(problem.cases_for(&design).iter().all(|(_, c)| c.analysis.time_step == s.analysis.time_step));
    // Same variables, objectives and constraints: a design means the same on both.
    assert_eq!(cheap.variables(), problem.variables());
    assert_eq!(cheap.objectives(), problem.objectives());
    assert_eq!(cheap.constraints(), problem.constraints());
    assert_eq!(cheap.scenario_for(&design).controls, problem.scenario_for(&design).controls);
}
