//! The active-set solver (docs/time-integration.md, "One solve per step") changes how a
//! step's nonlinear equation is solved, never its solution: against the pseudo-force
//! iteration (an independent path through the same equation) and against itself with every
//! bed connection in the set, a passage must give the same histories and criteria to the
//! iteration's tolerance.

mod common;

use common::Edit;

use btcs::integrators::{HhtAlpha, Integrator, State, StepOptions, StepStats, static_equilibrium};
use btcs::model::linalg::SolverChoice;

/// Tolerance of the comparisons: the iteration stops when the forces agree with their laws
/// to 1e-6 of the largest force, so two solutions of the same step equation differ by a few
/// times that; 1e-4 of a history's range (the project's regression bound for a change of the
/// iteration, as for the local correction) leaves room for its accumulation over a run.
const HISTORY_TOLERANCE: f64 = 1e-4;

#[test]
fn same_passage_as_the_pseudo_force_iteration() {
    // The bundled study's first 0.5 s: two heavy cars at 400 km/h entering the bridge zone
    // over the direction-dependent pads (lifting and landing ahead of and behind the wheels)
    // and tensionless ballast, with the default friction regularisation v₀ = 0.01 m/s.
    let run = |solver: &str| {
        let text = include_str!("../examples/paper/bridge-zone-optimise.toml")
            .edit("duration = 1.14 ", "duration = 0.5 ")
            .edit(", regularisation_velocity = 0.05", "")
            .edit("[analysis]", &format!("[analysis]\nnonlinear_solver = \"{solver}\""));
        btcs::simulate(&common::parse(&text)).unwrap()
    };
    let (pseudo, active) = (run("pseudo-force"), run("active-set"));
    let mut largest = (0.0f64, String::new());
    for (a, b) in pseudo.response.channels.iter().zip(&active.response.channels) {
        assert_eq!(a.name, b.name);
        let range = a.values.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
        let worst = a.values.iter().zip(&b.values).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst <= HISTORY_TOLERANCE * range, "{}: {worst:e} against a range of {range:e}", a.name);
        if worst / range > largest.0 {
            largest = (worst / range, a.name.clone());
        }
    }
    let mut criteria = 0.0f64;
    for (a, b) in pseudo.criteria.iter().zip(&active.criteria) {
        let rel = (a.value - b.value).abs() / a.value.abs().max(1e-12);
        assert!(rel <= HISTORY_TOLERANCE, "{}: {} against {}", a.name, a.value, b.value);
        criteria = criteria.max(rel);
    }
    let per_step = |o: &btcs::Outcome| o.run.iterations as f64 / o.run.steps as f64;
    eprintln!(
        "largest history difference {:.1e} of its range ({}), criteria {criteria:.1e}; solves/step {:.2} → {:.2}, \
         {:.1} points solved together per step",
        largest.0,
        largest.1,
        per_step(&pseudo),
        per_step(&active),
        active.run.active_points,
    );
    // What it is for: fewer solves per step.
    assert!(per_step(&active) < 0.5 * per_step(&pseudo));
    assert!(active.run.active_points > 4.0, "the bed must have been in the set");
}

/// A 10-DOF car at 396 km/h over 60 m of track on the direction-dependent pads and tensionless
/// ballast, with a rough rail (1 mm over 3 m) so that pads lift and land all along.
fn car_model() -> btcs::model::Model {
    let text = common::car_over_track(
        r#"{ type = "direction-dependent", stiffness = 6.5e7, damping = 7.5e4, friction = 5.0e3 }"#,
        r#"{ type = "tensionless", stiffness = 1.3775e8, damping = 5.88e4 }"#,
        110.0,
        30.0,
        1.0e-3,
        0.2,
    );
    btcs::prepare(&common::parse(&text)).unwrap().model
}

/// Steps the car for 0.2 s; returns the displacements every 10 steps and the stats.
fn run_car(model: &btcs::model::Model, options: StepOptions) -> (Vec<Vec<f64>>, StepStats) {
    let mut initial = State::at_rest(model.structure.dim());
    initial.u = static_equilibrium(model, 0.0, SolverChoice::Auto).unwrap();
    let mut stepper = HhtAlpha { alpha: -0.05 }.prepare(model, 1e-4, 0.0, initial, &options).unwrap();
    let mut states = Vec::new();
    for k in 1..=2000 {
        stepper.step().unwrap();
        if k % 10 == 0 {
            states.push(stepper.state().u.clone());
        }
    }
    (states, stepper.stats())
}

/// The rule that picks the set (a connection joins when it has a force at the last state or
/// at the predictor; the check at the true state adds any it missed) loses nothing: the
/// passage is the one with every connection of the track in the set in every step.
#[test]
fn the_selection_loses_nothing() {
    let model = car_model();
    let (selected, stats) = run_car(&model, StepOptions::default());
    let (everything, all_stats) =
        run_car(&model, StepOptions { all_connections_active: true, ..StepOptions::default() });
    let scale = everything.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = selected
        .iter()
        .flatten()
        .zip(everything.iter().flatten())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let fields = btcs::integrators::FieldPoints::field_point_count(&model);
    let mean = stats.active_points as f64 / stats.steps as f64;
    eprintln!(
        "largest difference {:.1e} of the largest displacement; {mean:.1} of {} points in the set on average \
         (at most {}), {} connections added by the check; {:.2} against {:.2} solves/step",
        worst / scale,
        fields + 4,
        stats.most_active_points,
        stats.missed_connections,
        stats.solves as f64 / stats.steps as f64,
        all_stats.solves as f64 / all_stats.steps as f64,
    );
    assert!(worst <= 1e-6 * scale, "{:e} of the largest displacement", worst / scale);
    // The case exercises the rule: connections came and went, far fewer than all of them.
    assert!(mean > 8.0 && mean < 0.5 * (fields + 4) as f64, "{mean} points on average");
    assert_eq!(all_stats.missed_connections, 0);
    // Some steps need a further pass (42 connections joined by the check): that path, whose
    // points are no longer in id order and are re-sorted into clusters, is compared too.
    assert!(stats.missed_connections > 0);
    // Every step solves its clusters by Newton's method, factorising at least once where it
    // iterates at all, and at most once an iteration.
    assert!(stats.newton_iterations >= stats.steps, "{} iterations", stats.newton_iterations);
    assert!(stats.cluster_factorisations > 0 && stats.cluster_factorisations <= stats.newton_iterations);
}

/// A step the active-set solver cannot close within its iterations is taken in halves (each
/// half with its own factorised matrix and column store), and the passage goes on: with one
/// pass allowed per step, every step whose check finds a missed connection is halved, and the
/// run still agrees with the normal one to the accuracy of the halved steps.
#[test]
fn a_step_that_does_not_close_is_halved() {
    let model = car_model();
    let (normal, _) = run_car(&model, StepOptions::default());
    let (halved, stats) = run_car(&model, StepOptions { max_iterations: 1, ..StepOptions::default() });
    let scale = normal.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst =
        normal.iter().flatten().zip(halved.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!(
        "{} halved steps; largest difference {:.1e} of the largest displacement",
        stats.subdivided_steps,
        worst / scale
    );
    assert!(stats.subdivided_steps > 0, "the case must exercise the halving");
    // Halved steps are a finer discretisation of the same motion: O(Δt²) apart, far below
    // the motion itself.
    assert!(worst <= 1e-3 * scale, "{:e} of the largest displacement", worst / scale);
    // Regression bound beside it: measured 7.8e-5 when written.
    assert!(worst <= 2e-4 * scale, "{:e}: the halving changed", worst / scale);
}
