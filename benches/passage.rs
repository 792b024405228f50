//! Full runs with vehicles on Hertz contact over the nonlinear rail bed, against the floor
//! "steps × one solve with the factorised effective matrix" of the same model, measured in
//! the same run.
//!
//! - `paper_study_passage`: one passage of the bundled study's scenario
//!   (`examples/paper/bridge-zone-optimise.toml`: 2 heavy cars, 400 km/h, 196 m zone, Δt =
//!   2e-4 s, 5 700 steps), static start and criteria included: what one evaluation of the
//!   optimisation costs.
//! - `crh8_window`: the first 0.1 s (1 000 steps) of the 8-car CRH passage
//!   (`examples/train/crh-bridge-400.toml`, 6 406 DOF), with the fastening friction
//!   regularised as written (v₀ = 0.01 m/s) and with v₀ = 0.05 m/s.
//! - `*_solve_only`: one forward/backward solve with the factorised HHT effective matrix of
//!   the same model (banded LDLᵀ).
//! - `car_linear_track`: the first 1 s (4 000 steps of 0.25 ms) of one 10-DOF car on Hertz
//!   contact over the 600 m linear track of `examples/benchmarks/car-linear-track.toml`
//!   (5 012 DOF, 100 probes): the contacts are the only nonlinearity.
//! - `*/pseudo-force`: the same runs with `nonlinear_solver = "pseudo-force"`, the iteration
//!   the active-set solver replaced, as the same-run baseline.
//! - `crh8_passage`: the whole 8-car passage (36 000 steps), only with
//!   `BTCS_BENCH_FULL_PASSAGE=1` set (ten samples of about 25 s each).
//!
//! `cargo bench --bench passage`; figures in BENCHMARKS.md. Each run prints its DOF, steps,
//! solves and refactorisations per step.

use std::hint::black_box;

use btcs::integrators::{ImplicitScheme, SecondOrderSystem};
use btcs::model::linalg::{SolverChoice, factorise};
use criterion::{Criterion, criterion_group, criterion_main};

fn parse(text: &str, name: &str) -> btcs::Scenario {
    btcs::diagnostics::parse(text, name, btcs::diagnostics::Format::Toml).unwrap()
}

/// One solve with the HHT-α (α = −0.05) effective matrix of `s`'s model, banded.
fn solve_only(c: &mut Criterion, group: &str, s: &btcs::Scenario) {
    let model = btcs::prepare(s).unwrap().model;
    let eff = ImplicitScheme::hht(-0.05).effective_matrix(&model, s.analysis.time_step).unwrap();
    let mut solver = factorise(&eff, SolverChoice::Banded).unwrap();
    // A fresh right-hand side each time (repeated in-place solves drift towards subnormals).
    let fresh: Vec<f64> = (0..model.dim()).map(|i| (i as f64).sin()).collect();
    let mut rhs = fresh.clone();
    c.benchmark_group(group).sample_size(50).bench_function("solve_only", |b| {
        b.iter(|| {
            rhs.copy_from_slice(&fresh);
            solver.solve_in_place(black_box(&mut rhs))
        })
    });
}

fn report(name: &str, s: &btcs::Scenario) {
    let r = btcs::simulate(s).unwrap().run;
    eprintln!(
        "{name}: {} DOF, {} steps, {:.2} solves/step ({:.3} for columns), {:.1} points solved together, \
         {:.3} refactorisations/step, {} halved steps, {:.3} s",
        r.dofs,
        r.steps,
        r.iterations as f64 / r.steps as f64,
        r.column_solves as f64 / r.steps as f64,
        r.active_points,
        r.refactorisations as f64 / r.steps as f64,
        r.subdivided_steps,
        r.wall_s
    );
}

/// The scenario text with the pseudo-force iteration instead of the active-set solver.
fn pseudo_force(text: &str) -> String {
    text.replace("[analysis]", "[analysis]\nnonlinear_solver = \"pseudo-force\"")
}

fn bench(c: &mut Criterion) {
    let study_text = include_str!("../examples/paper/bridge-zone-optimise.toml");
    let study = parse(study_text, "study.toml");
    let study_pf = parse(&pseudo_force(study_text), "study.toml");
    report("paper_study_passage", &study);
    report("paper_study_passage_pseudo_force", &study_pf);
    let mut group = c.benchmark_group("paper_study");
    group.sample_size(10);
    group.bench_function("passage", |b| b.iter(|| black_box(btcs::simulate(&study).unwrap().criteria.len())));
    group.bench_function("passage/pseudo-force", |b| {
        b.iter(|| black_box(btcs::simulate(&study_pf).unwrap().criteria.len()))
    });
    group.finish();
    solve_only(c, "paper_study", &study);

    let car_text = include_str!("../examples/benchmarks/car-linear-track.toml")
        .replace("duration = 14.0", "duration = 1.0");
    let car = parse(&car_text, "car.toml");
    let car_pf = parse(&pseudo_force(&car_text), "car.toml");
    report("car_linear_track", &car);
    report("car_linear_track_pseudo_force", &car_pf);
    let mut group = c.benchmark_group("car_linear_track");
    group.sample_size(10);
    group.bench_function("window", |b| b.iter(|| black_box(btcs::simulate(&car).unwrap().criteria.len())));
    group.bench_function("window/pseudo-force", |b| {
        b.iter(|| black_box(btcs::simulate(&car_pf).unwrap().criteria.len()))
    });
    group.finish();
    solve_only(c, "car_linear_track", &car);

    let crh =
        include_str!("../examples/train/crh-bridge-400.toml").replace("duration = 3.6 ", "duration = 0.1 ");
    let as_written = parse(&crh, "crh.toml");
    let softer = parse(
        &crh.replace("friction = 5.0e3 }", "friction = 5.0e3, regularisation_velocity = 0.05 }"),
        "crh.toml",
    );
    let crh_pf = parse(&pseudo_force(&crh), "crh.toml");
    report("crh8_window_v0_0.01_pseudo_force", &crh_pf);
    c.benchmark_group("crh8_window").sample_size(10).bench_function("v0_0.01/pseudo-force", |b| {
        b.iter(|| black_box(btcs::simulate(&crh_pf).unwrap().criteria.len()))
    });
    for (name, s) in [("v0_0.01", &as_written), ("v0_0.05", &softer)] {
        report(&format!("crh8_window_{name}"), s);
        c.benchmark_group("crh8_window")
            .sample_size(10)
            .bench_function(name, |b| b.iter(|| black_box(btcs::simulate(s).unwrap().criteria.len())));
    }
    solve_only(c, "crh8_window", &as_written);

    // The whole 8-car passage (36 000 steps, about a minute a run, ten samples): opt-in.
    if std::env::var_os("BTCS_BENCH_FULL_PASSAGE").is_some() {
        let full = parse(include_str!("../examples/train/crh-bridge-400.toml"), "crh.toml");
        report("crh8_passage", &full);
        c.benchmark_group("crh8_passage").sample_size(10).bench_function("v0_0.01", |b| {
            b.iter(|| black_box(btcs::simulate(&full).unwrap().criteria.len()))
        });
    }
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters backend needs system fonts, which a bare CI image lacks.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
