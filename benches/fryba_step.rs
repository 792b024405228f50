//! Per-step cost of the Frýba case (a force crossing a 25 m simply supported beam) at 200 and
//! 2000 elements, with the floor every implicit step pays — one forward/backward solve with
//! the factorised effective matrix — measured in the same run as the baseline.
//!
//! `cargo bench --bench fryba_step`; figures in BENCHMARKS.md.

use std::hint::black_box;

use btcs::integrators::{ImplicitScheme, Integrator, Newmark, State, StepOptions};
use btcs::model::linalg::{BandedLdlt, LinearSolver, SolverChoice, factorise};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

fn scenario(elements: usize) -> btcs::Scenario {
    let text = include_str!("../examples/verification/fryba.toml")
        .replace("element_length = 0.5", &format!("element_length = {}", 25.0 / elements as f64));
    btcs::diagnostics::parse(&text, "fryba.toml", btcs::diagnostics::Format::Toml).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("fryba");
    g.sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    for elements in [200usize, 2000] {
        let s = scenario(elements);
        let model = btcs::prepare(&s).unwrap().model;
        let n = model.structure.dim();
        let dt = s.analysis.time_step;
        for choice in [SolverChoice::Banded, SolverChoice::SparseCholesky] {
            let label = format!(
                "{elements}el/{}",
                if choice == SolverChoice::Banded { "banded" } else { "faer-sparse" }
            );
            let mut stepper = Newmark::average_acceleration()
                .prepare(
                    &model,
                    dt,
                    0.0,
                    State::at_rest(n),
                    &StepOptions { solver: choice, ..Default::default() },
                )
                .unwrap();
            g.bench_function(BenchmarkId::new("newmark_step", &label), |b| {
                b.iter(|| stepper.step().unwrap())
            });
            let eff = ImplicitScheme::newmark(0.25, 0.5).effective_matrix(&model, dt).unwrap();
            let mut solver = factorise(&eff, choice).unwrap();
            // A fresh right-hand side each time (repeated in-place solves drift towards
            // subnormal numbers, whose arithmetic is many times slower).
            let fresh: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
            let mut rhs = fresh.clone();
            g.bench_function(BenchmarkId::new("solve_only", &label), |b| {
                b.iter(|| {
                    rhs.copy_from_slice(&fresh);
                    solver.solve_in_place(black_box(&mut rhs));
                })
            });
            if choice == SolverChoice::Banded {
                // The same factor swept one row per link: the same-run baseline of the pairs.
                let mut one_row = BandedLdlt::new(&eff).unwrap().with_row_pairs(false);
                g.bench_function(BenchmarkId::new("solve_only", format!("{label}-one-row")), |b| {
                    b.iter(|| {
                        rhs.copy_from_slice(&fresh);
                        one_row.solve_in_place(black_box(&mut rhs));
                    })
                });
            }
        }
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
