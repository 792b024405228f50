//! The local correction of the bed's nonlinear connections (a part of the pseudo-force
//! iteration, `analysis.nonlinear_solver = "pseudo-force"`) changes the path of each step's
//! iteration, not its end: with and without it a passage must give the same histories and
//! criteria (to the iteration's tolerance), in fewer iterations and without refactorising.

mod common;

use common::Edit;

fn run(local: bool) -> btcs::Outcome {
    // The bundled study's first 0.5 s: two heavy cars at 400 km/h entering the bridge zone
    // over the reference paper's direction-dependent pads (lifting and landing ahead of and behind the
    // wheels) and tensionless ballast, with the default friction regularisation v₀ = 0.01 m/s,
    // whose stiff tangent is what the correction is for.
    let text = include_str!("../examples/paper/bridge-zone-optimise.toml")
        .edit("duration = 1.14 ", "duration = 0.5 ")
        .edit(", regularisation_velocity = 0.05", "")
        .edit(
            "[analysis]",
            &format!("[analysis]\nnonlinear_solver = \"pseudo-force\"\nlocal_correction = {local}"),
        );
    btcs::simulate(&common::parse(&text)).unwrap()
}

#[test]
fn same_passage_with_and_without_the_local_correction() {
    let (plain, local) = (run(false), run(true));
    // Tolerance: the iteration stops when the forces change by less than 1e-6 of the largest
    // force; the histories may differ by a few times that, relative to their range.
    let mut largest = (0.0f64, String::new());
    for (a, b) in plain.response.channels.iter().zip(&local.response.channels) {
        assert_eq!(a.name, b.name);
        let range = a.values.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
        let worst = a.values.iter().zip(&b.values).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-4 * range, "{}: {worst:e} against a range of {range:e}", a.name);
        if worst / range > largest.0 {
            largest = (worst / range, a.name.clone());
        }
    }
    let mut criteria = 0.0f64;
    for (a, b) in plain.criteria.iter().zip(&local.criteria) {
        let rel = (a.value - b.value).abs() / a.value.abs().max(1e-12);
        assert!(rel <= 1e-4, "{}: {} against {}", a.name, a.value, b.value);
        criteria = criteria.max(rel);
    }
    eprintln!(
        "largest history difference {:.1e} of its range ({}), criteria {criteria:.1e}",
        largest.0, largest.1
    );
    // What it is for: fewer solves, and no refactorisation where the plain iteration needs some.
    let per_step = |o: &btcs::Outcome| o.run.iterations as f64 / o.run.steps as f64;
    eprintln!(
        "solves/step {:.2} → {:.2}, refactorisations {} → {}",
        per_step(&plain),
        per_step(&local),
        plain.run.refactorisations,
        local.run.refactorisations
    );
    assert!(per_step(&local) < 0.5 * per_step(&plain));
    assert!(plain.run.refactorisations > 0 && local.run.refactorisations < plain.run.refactorisations);
}
