//! The 600 m bridge zone of `examples/track/bridge-zone.toml` with linear layers
//! (Kelvin–Voigt pad and ballast): assembly, factorisation, and one time step under 32 moving
//! forces (eight 4-axle cars), against the floor of one forward/backward solve with the
//! factorised effective matrix, measured in the same run.
//!
//! `cargo bench --bench bridge_zone`; figures in BENCHMARKS.md.

mod common;

use std::hint::black_box;

use btcs::integrators::{ImplicitScheme, Integrator, Newmark, State, StepOptions};
use btcs::model::linalg::{BandedLdlt, LinearSolver, SolverChoice, factorise};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

fn linear_zone() -> btcs::Scenario {
    let eight_cars: Vec<String> =
        (0..8).flat_map(|c| [0.0, 2.5, 17.5, 20.0].map(|o| format!("{:.1}", o + 25.0 * c as f64))).collect();
    let text = common::linear_bridge_zone()
        .replace("offsets = [0.0, 2.5, 17.5, 20.0]", &format!("offsets = [{}]", eight_cars.join(", ")))
        .replace("start = 225.0", "start = 300.0");
    btcs::diagnostics::parse(&text, "bridge-zone.toml", btcs::diagnostics::Format::Toml).unwrap()
}

fn bench(c: &mut Criterion) {
    let s = linear_zone();
    let mut g = c.benchmark_group("bridge_zone");
    g.sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    g.bench_function("assemble", |b| b.iter(|| black_box(btcs::prepare(&s).unwrap().model.structure.dim())));
    let model = btcs::prepare(&s).unwrap().model;
    let n = model.structure.dim();
    let dt = s.analysis.time_step;
    let eff = ImplicitScheme::newmark(0.25, 0.5).effective_matrix(&model, dt).unwrap();
    for choice in [SolverChoice::Banded, SolverChoice::SparseCholesky] {
        let name = if choice == SolverChoice::Banded { "banded" } else { "faer-sparse" };
        g.bench_function(BenchmarkId::new("factorise", name), |b| {
            b.iter(|| black_box(factorise(&eff, choice).unwrap()))
        });
        let mut solver = factorise(&eff, choice).unwrap();
        // A fresh right-hand side each time: solving in place over and over would drive the
        // vector towards under- or overflow, and subnormal arithmetic is many times slower.
        let fresh: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut rhs = fresh.clone();
        g.bench_function(BenchmarkId::new("solve_only", name), |b| {
            b.iter(|| {
                rhs.copy_from_slice(&fresh);
                solver.solve_in_place(black_box(&mut rhs))
            })
        });
        if choice == SolverChoice::Banded {
            // The same factor swept one row per link: the same-run baseline of the pairs.
            let mut one_row = BandedLdlt::new(&eff).unwrap().with_row_pairs(false);
            g.bench_function(BenchmarkId::new("solve_only", "banded-one-row"), |b| {
                b.iter(|| {
                    rhs.copy_from_slice(&fresh);
                    one_row.solve_in_place(black_box(&mut rhs))
                })
            });
        }
        let options = StepOptions { solver: choice, ..StepOptions::default() };
        let mut stepper =
            Newmark::average_acceleration().prepare(&model, dt, 0.0, State::at_rest(n), &options).unwrap();
        g.bench_function(BenchmarkId::new("newmark_step_32_forces", name), |b| {
            b.iter(|| stepper.step().unwrap())
        });
        eprintln!("{name}: {n} DOF, {} steps taken", stepper.steps_taken());
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters backend needs system fonts, which a bare CI image lacks.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
