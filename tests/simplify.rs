//! The smoothing path of a study's design (`[optimise.simplify]`, the reference paper's
//! figures 10–11): each optimised function denoised on its own knots, the fixed knots held,
//! snapped to its admissible values.

mod common;

use btcs::opt::Problem;
use btcs::opt::simplify::{total_variation, tv_denoise, tv_flattening_weight};
use btcs::optimise::ScenarioProblem;
use common::parse;

/// The full study: γ at 23 knots (its two ends fixed, from the catalogue), δ at 5 (ends
/// fixed, 0.5 … 0.65 m), α one value per span (all three free).
fn full_study() -> (btcs::Scenario, ScenarioProblem) {
    let s = parse(include_str!("../examples/paper/full-study.toml"));
    let problem = ScenarioProblem::new(&s, s.optimise.as_ref().unwrap());
    (s, problem)
}

/// A zig-zag design: γ alternating between grades, δ and α up and down.
fn zigzag(problem: &ScenarioProblem) -> Vec<f64> {
    let grades = [0.3, 2.0, 0.5, 1.6, 0.4, 3.0, 0.8];
    problem
        .variables()
        .iter()
        .enumerate()
        .map(|(i, v)| match &v.name[..5] {
            "gamma" => grades[i % grades.len()],
            "delta" => [0.5, 0.65, 0.52][i % 3],
            _ => [0.85, 1.15, 0.9][i % 3],
        })
        .collect()
}

#[test]
fn each_function_is_smoothed_on_its_own_knots_with_the_fixed_ones_held() {
    let (_, problem) = full_study();
    let design = zigzag(&problem);
    assert_eq!(problem.smoothed(&design, 0.0), design, "s = 0 is the design itself");
    let controls = problem.scenario_for(&design).controls;
    let names: Vec<&str> = problem.variables().iter().map(|v| v.name.as_str()).collect();
    for s in [0.05, 0.2, 0.5, 1.0] {
        let smooth = problem.smoothed(&design, s);
        // By hand: each function's whole knot vector (fixed knots included), denoised with its
        // own flattening weight, the free knots snapped as the variables' domains say.
        for (key, lo, fixed_ends) in [("gamma", 0, true), ("delta", 0, true), ("alpha", 0, false)] {
            let function = btcs::model::controls::ControlFunction::from_key(key).unwrap();
            let c = controls.get(function).unwrap();
            let n = c.values.len();
            let fixed: Vec<bool> = (0..n).map(|k| fixed_ends && (k == 0 || k == n - 1)).collect();
            let expected = tv_denoise(&c.values, &fixed, s * tv_flattening_weight(&c.values));
            for (k, e) in expected.iter().enumerate().skip(lo) {
                let name = format!("{key}[{k}]");
                match names.iter().position(|v| *v == name) {
                    Some(i) => {
                        let snapped = problem.variables()[i].domain.nearest(*e);
                        assert_eq!(smooth[i], snapped, "s {s}: {name}");
                    }
                    None => assert!(fixed[k], "{name} is a variable or a fixed knot"),
                }
            }
        }
        // γ stays in its catalogue, δ and α in their bounds.
        let back = problem.scenario_for(&smooth).controls;
        for (i, v) in problem.variables().iter().enumerate() {
            assert_eq!(v.domain.nearest(smooth[i]), smooth[i], "{} = {} admissible", v.name, smooth[i]);
        }
        let tv = |c: &btcs::model::controls::ControlsSpec| {
            ["gamma", "delta", "alpha"]
                .iter()
                .map(|k| {
                    total_variation(
                        &c.get(btcs::model::controls::ControlFunction::from_key(k).unwrap()).unwrap().values,
                    )
                })
                .sum::<f64>()
        };
        assert!((tv(&back) - problem.total_variation(&smooth)).abs() < 1e-12);
        assert!(problem.total_variation(&smooth) < problem.total_variation(&design), "s {s}");
    }
    // Far enough along, γ's free knots settle at the grade of its fixed ends' level.
    let flat = problem.smoothed(&design, 1.0);
    let gamma: Vec<f64> =
        flat.iter().zip(&names).filter(|(_, n)| n.starts_with("gamma")).map(|(v, _)| *v).collect();
    let distinct = gamma.windows(2).filter(|w| w[0] != w[1]).count();
    assert!(distinct <= 2, "γ at s = 1 changes grade {distinct} times: {gamma:?}");
}

#[test]
fn a_function_split_over_two_entries_counts_once_and_a_knot_listed_twice_is_refused() {
    use common::Edit;
    let text = include_str!("../examples/paper/full-study.toml");
    let listed = "variables = [\"gamma[1..22]\", \"delta[1..4]\", \"alpha\"]";
    // γ's knots in two entries around δ's: the same variables, the same total variation.
    let split = parse(
        &text.edit(listed, "variables = [\"gamma[1..10]\", \"delta[1..4]\", \"gamma[10..22]\", \"alpha\"]"),
    );
    let (_, problem) = full_study();
    let other = ScenarioProblem::new(&split, split.optimise.as_ref().unwrap());
    let design = zigzag(&problem);
    // The same knot values in the other order of variables.
    let names = |p: &ScenarioProblem| p.variables().iter().map(|v| v.name.clone()).collect::<Vec<_>>();
    let (a, b) = (names(&problem), names(&other));
    let reordered: Vec<f64> = b.iter().map(|n| design[a.iter().position(|m| m == n).unwrap()]).collect();
    assert_eq!(problem.scenario_for(&design).controls, other.scenario_for(&reordered).controls);
    assert_eq!(problem.total_variation(&design), other.total_variation(&reordered));
    let smooth = other.smoothed(&reordered, 0.5);
    let back: Vec<f64> = a.iter().map(|n| smooth[b.iter().position(|m| m == n).unwrap()]).collect();
    assert_eq!(back, problem.smoothed(&design, 0.5), "each function smoothed once");
    // A knot in two entries would be two variables, the last silently winning.
    let twice = text.edit(listed, "variables = [\"gamma[1..22]\", \"delta[1..4]\", \"gamma[3]\", \"alpha\"]");
    let e =
        btcs::diagnostics::parse(&twice, "t.toml", btcs::diagnostics::Format::Toml).unwrap_err().to_string();
    assert!(
        e.contains("optimise.variables[2]") && e.contains("knot 3 of gamma is already a design variable"),
        "{e}"
    );
}
