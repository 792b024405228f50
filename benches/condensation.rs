//! What a smaller solve would gain (issue "Passages in seconds", item 3): the effective
//! matrix with the sleepers condensed out, measured against the full banded solve in the
//! same run.
//!
//! A sleeper couples one rail seat (its pad) and one ballast block or the ground (ballast or
//! soil), and no two sleepers couple directly, so eliminating every sleeper DOF from
//! `S x = b` is exact and cheap: `S_c = S_RR − S_RE D⁻¹ S_ER` (D the sleepers' diagonal) only
//! couples each rail seat to the block under it, inside the band; the right-hand side is
//! condensed by `b_R − S_RE D⁻¹ b_E` and the sleepers recovered by `x_E = D⁻¹(b_E − S_ER x_R)`
//! — two sparse passes around a smaller banded solve. Here both are timed, on the 600 m
//! bridge zone with ballast (and ballast shear, so the blocks stay) and on the ballastless
//! 600 m track of `examples/benchmarks/car-linear-track.toml`, where condensing the sleepers
//! leaves the rail's own band.
//!
//! `cargo bench --bench condensation`; figures in BENCHMARKS.md.

mod common;

use std::hint::black_box;

use btcs::integrators::ImplicitScheme;
use btcs::model::linalg::{BandedLdlt, LinearSolver, SparseMatrix, entries, sparse_from_triplets};
use criterion::{Criterion, criterion_group, criterion_main};

/// An eliminated DOF: its index, its diagonal and its couplings `(kept DOF, S_de)`.
type Eliminated = (usize, f64, Vec<(usize, f64)>);

/// The sleepers condensed out of `s`, with the passes that condense a right-hand side and
/// recover the sleepers.
struct Condensed {
    solver: BandedLdlt,
    /// Kept DOFs in order; `position[d]` their index in the condensed system (or usize::MAX).
    kept: Vec<usize>,
    position: Vec<usize>,
    /// Each eliminated DOF with its diagonal and its couplings `(kept DOF, S_de)`.
    eliminated: Vec<Eliminated>,
    reduced: Vec<f64>,
}

impl Condensed {
    fn new(s: &SparseMatrix, eliminate: &[usize]) -> Self {
        let n = s.nrows();
        let mut gone = vec![false; n];
        for &d in eliminate {
            gone[d] = true;
        }
        let kept: Vec<usize> = (0..n).filter(|&d| !gone[d]).collect();
        let mut position = vec![usize::MAX; n];
        for (k, &d) in kept.iter().enumerate() {
            position[d] = k;
        }
        let mut diagonal = vec![0.0; n];
        let mut couplings: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        let mut triplets = Vec::new();
        for (i, j, v) in entries(s) {
            match (gone[i], gone[j]) {
                (false, false) => triplets.push((position[i], position[j], v)),
                (true, true) if i == j => diagonal[i] += v,
                (true, true) => panic!("two eliminated DOFs {i}, {j} are coupled"),
                (true, false) => couplings[i].push((j, v)),
                (false, true) => {}
            }
        }
        let mut elim = Vec::new();
        for &e in eliminate {
            let d = diagonal[e];
            for &(a, va) in &couplings[e] {
                for &(b, vb) in &couplings[e] {
                    triplets.push((position[a], position[b], -va * vb / d));
                }
            }
            elim.push((e, d, couplings[e].clone()));
        }
        let sc = sparse_from_triplets(kept.len(), &triplets).unwrap();
        let solver = BandedLdlt::new(&sc).unwrap();
        Self { solver, reduced: vec![0.0; kept.len()], kept, position, eliminated: elim }
    }

    /// Solves `S x = b` in place through the condensed system.
    fn solve(&mut self, b: &mut [f64]) {
        for (k, &d) in self.kept.iter().enumerate() {
            self.reduced[k] = b[d];
        }
        for (e, d, cs) in &self.eliminated {
            let be = b[*e] / d;
            for &(a, v) in cs {
                self.reduced[self.position[a]] -= v * be;
            }
        }
        self.solver.solve_in_place(&mut self.reduced);
        for (k, &d) in self.kept.iter().enumerate() {
            b[d] = self.reduced[k];
        }
        for (e, d, cs) in &self.eliminated {
            let s: f64 = cs.iter().map(|&(a, v)| v * b[a]).sum();
            b[*e] = (b[*e] - s) / d;
        }
    }
}

fn compare(c: &mut Criterion, group: &str, text: &str) {
    let s = btcs::diagnostics::parse(text, "s.toml", btcs::diagnostics::Format::Toml).unwrap();
    let model = btcs::prepare(&s).unwrap().model;
    let dt = s.analysis.time_step;
    let eff = ImplicitScheme::newmark(0.25, 0.5).effective_matrix(&model, dt).unwrap();
    let sleepers: Vec<usize> =
        model.structure.masses.iter().filter(|m| m.group == "sleeper").map(|m| m.dof).collect();
    let mut full = BandedLdlt::new(&eff).unwrap();
    let mut condensed = Condensed::new(&eff, &sleepers);
    let n = eff.nrows();
    let fresh: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
    // Same answer (the elimination is exact).
    let (mut x1, mut x2) = (fresh.clone(), fresh.clone());
    full.solve_in_place(&mut x1);
    condensed.solve(&mut x2);
    let scale = x1.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let err = x1.iter().zip(&x2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
    eprintln!(
        "{group}: {n} DOF, half band {}; sleepers condensed: {} DOF, half band {}; difference {err:.1e}",
        full.half_bandwidth(),
        condensed.kept.len(),
        condensed.solver.half_bandwidth()
    );
    assert!(err < 1e-10);
    let mut rhs = fresh.clone();
    let mut g = c.benchmark_group(group);
    g.sample_size(50);
    g.bench_function("solve_full", |b| {
        b.iter(|| {
            rhs.copy_from_slice(&fresh);
            full.solve_in_place(black_box(&mut rhs))
        })
    });
    // The same factor swept one row per link: the same-run baseline of the paired sweeps.
    let mut one_row = BandedLdlt::new(&eff).unwrap().with_row_pairs(false);
    g.bench_function("solve_full_one_row", |b| {
        b.iter(|| {
            rhs.copy_from_slice(&fresh);
            one_row.solve_in_place(black_box(&mut rhs))
        })
    });
    g.bench_function("solve_sleepers_condensed", |b| {
        b.iter(|| {
            rhs.copy_from_slice(&fresh);
            condensed.solve(black_box(&mut rhs))
        })
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    let zone = common::linear_bridge_zone();
    compare(c, "condensation_bridge_zone", &zone);
    compare(c, "condensation_linear_track", include_str!("../examples/benchmarks/car-linear-track.toml"));
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters backend needs system fonts, which a bare CI image lacks.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
