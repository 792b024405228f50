//! One generation of the bundled study's evaluations on 1 and 2 threads: evaluations per
//! second and the parallel speed-up (target ≥ 1.8× on 2 threads).
//!
//! The generation is 4 designs of `examples/paper/bridge-zone-optimise.toml` with the run
//! shortened to 0.6 s (the train on the bridge; the per-step work of a full evaluation),
//! evaluated by `btcs_opt::executor::evaluate_all` inside a rayon pool of the given size.
//! `cargo bench --bench optimiser`; figures in BENCHMARKS.md.

use std::hint::black_box;

use btcs::opt::Problem;
use btcs::optimise::ScenarioProblem;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let text = include_str!("../examples/paper/bridge-zone-optimise.toml")
        .replace("duration = 1.14 ", "duration = 0.6 ");
    let s = btcs::diagnostics::parse(&text, "study.toml", btcs::diagnostics::Format::Toml).unwrap();
    let spec = s.optimise.clone().unwrap();
    let problem = ScenarioProblem::new(&s, &spec);
    let n = problem.variables().len();
    // Four designs spread over the bounds (deterministic).
    let designs: Vec<Vec<f64>> =
        (0..4).map(|k| (0..n).map(|i| 0.4 + 0.3 * ((k + i) % 5) as f64).collect()).collect();
    let mut g = c.benchmark_group("optimiser_generation");
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(BenchmarkId::new("4_evaluations", format!("{threads}_threads")), |b| {
            b.iter(|| pool.install(|| black_box(btcs::opt::executor::evaluate_all(&problem, &designs).len())))
        });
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
