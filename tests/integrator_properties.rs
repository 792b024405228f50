//! Property tests of the time integrators on random undamped linear systems
//! `M ü + K u = 0` (proptest): energy conservation of the trapezoidal rule, energy decay of
//! HHT-α, and second-order convergence of both against the exact modal solution.

use btcs::integrators::{HhtAlpha, Integrator, LinearSystem, Newmark, State, StepOptions, mechanical_energy};
use btcs::model::linalg::sparse_from_triplets;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

/// A random symmetric positive definite system with its exact modal decomposition.
#[derive(Debug, Clone)]
struct RandomSystem {
    m: DMatrix<f64>,
    k: DMatrix<f64>,
    u0: DVector<f64>,
    v0: DVector<f64>,
}

fn random_system() -> impl Strategy<Value = RandomSystem> {
    (1usize..=5).prop_flat_map(|n| {
        (
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n),
            prop::collection::vec(-1.0..1.0f64, n),
            0.0..3.0f64,
        )
            .prop_map(move |(a, b, u, v, log_k)| {
                let a = DMatrix::from_vec(n, n, a);
                let b = DMatrix::from_vec(n, n, b);
                let k = (a.transpose() * &a + DMatrix::identity(n, n) * 0.1) * 10f64.powf(log_k);
                let m = b.transpose() * &b + DMatrix::identity(n, n) * 0.5;
                RandomSystem { m, k, u0: DVector::from_vec(u), v0: DVector::from_vec(v) }
            })
    })
}

fn sparse(a: &DMatrix<f64>) -> btcs::model::linalg::SparseMatrix {
    let mut e = Vec::new();
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            e.push((i, j, a[(i, j)]));
        }
    }
    sparse_from_triplets(a.nrows(), &e).unwrap()
}

impl RandomSystem {
    fn linear_system(&self) -> LinearSystem {
        let n = self.m.nrows();
        LinearSystem {
            mass: sparse(&self.m),
            damping: sparse_from_triplets(n, &[]).unwrap(),
            stiffness: sparse(&self.k),
            load: None,
        }
    }

    /// Circular frequencies and M-orthonormal mode shapes.
    fn modes(&self) -> (Vec<f64>, DMatrix<f64>) {
        let l = self.m.clone().cholesky().unwrap().l();
        let linv = l.try_inverse().unwrap();
        let a = &linv * &self.k * linv.transpose();
        let eig = nalgebra::SymmetricEigen::new((&a + a.transpose()) * 0.5);
        let phi = linv.transpose() * eig.eigenvectors;
        (eig.eigenvalues.iter().map(|l| l.sqrt()).collect(), phi)
    }

    fn exact(&self, t: f64) -> DVector<f64> {
        let (w, phi) = self.modes();
        let eta0 = phi.transpose() * &self.m * &self.u0;
        let deta0 = phi.transpose() * &self.m * &self.v0;
        let eta =
            DVector::from_fn(w.len(), |i, _| eta0[i] * (w[i] * t).cos() + deta0[i] / w[i] * (w[i] * t).sin());
        phi * eta
    }

    fn initial(&self) -> State {
        let n = self.m.nrows();
        State { u: self.u0.iter().copied().collect(), v: self.v0.iter().copied().collect(), a: vec![0.0; n] }
    }

    fn omega_max(&self) -> f64 {
        self.modes().0.iter().copied().fold(0.0, f64::max)
    }
}

/// Largest error against the exact solution over the run, sampled every `stride` steps
/// (a single instant can sit near a zero of the dominant phase error and mislead).
fn max_error(sys: &RandomSystem, scheme: &dyn Integrator, dt: f64, steps: usize, stride: usize) -> f64 {
    let ls = sys.linear_system();
    let mut s = scheme.prepare(&ls, dt, 0.0, sys.initial(), &StepOptions::default()).unwrap();
    let mut worst: f64 = 0.0;
    for n in 1..=steps {
        s.step().unwrap();
        if n % stride == 0 {
            let exact = sys.exact(n as f64 * dt);
            worst = worst.max((DVector::from_vec(s.state().u.clone()) - exact).norm());
        }
    }
    worst
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// The trapezoidal rule conserves ½u̇ᵀMu̇ + ½uᵀKu exactly for undamped linear systems;
    /// only round-off remains, here bounded by 1e-9 relative over 10 000 steps for any step
    /// size (ω_max Δt from 0.01 to 10: the scheme is unconditionally stable).
    #[test]
    fn average_acceleration_conserves_energy(sys in random_system(), log_wdt in -2.0..1.0f64) {
        let ls = sys.linear_system();
        let dt = 10f64.powf(log_wdt) / sys.omega_max();
        let mut s = Newmark::average_acceleration().prepare(&ls, dt, 0.0, sys.initial(), &StepOptions::default()).unwrap();
        let e0 = mechanical_energy(&ls, s.state());
        let mut worst: f64 = 0.0;
        for _ in 0..10_000 {
            s.step().unwrap();
            worst = worst.max((mechanical_energy(&ls, s.state()) - e0).abs() / e0);
        }
        prop_assert!(worst < 1e-9, "relative energy drift {worst:e}");
    }

    /// HHT-α with α < 0 dissipates. Its discrete energy ½u̇ᵀMu̇ + ½uᵀKu is not monotone
    /// step by step (it oscillates within a period while its envelope decays, and the first
    /// step from an equilibrium start can raise it in modes with ωΔt > 1, by 16 % for
    /// ωΔt = 10, α = −0.2 — see docs/time-integration.md), so the property checked is the
    /// envelope: after the first step the energy never exceeds max(E₀, E₁), and it ends
    /// below E₀.
    #[test]
    fn hht_alpha_never_increases_energy(sys in random_system(), log_wdt in -1.0..1.0f64, alpha in -1.0/3.0..-0.02f64) {
        let ls = sys.linear_system();
        let dt = 10f64.powf(log_wdt) / sys.omega_max();
        let mut s = HhtAlpha { alpha }.prepare(&ls, dt, 0.0, sys.initial(), &StepOptions::default()).unwrap();
        let e0 = mechanical_energy(&ls, s.state());
        s.step().unwrap();
        let bound = e0.max(mechanical_energy(&ls, s.state()));
        let mut highest: f64 = 0.0;
        for _ in 1..10_000 {
            s.step().unwrap();
            highest = highest.max(mechanical_energy(&ls, s.state()) / bound - 1.0);
        }
        prop_assert!(highest <= 1e-12, "energy rose to {:e} above max(E₀, E₁)", highest);
        prop_assert!(mechanical_energy(&ls, s.state()) < e0);
    }

    /// Halving Δt divides the error at a fixed time by ≈ 4 (second order), for Newmark
    /// average acceleration and for HHT-α.
    #[test]
    fn second_order_convergence(sys in random_system(), alpha in -0.3..-0.01f64) {
        let w = sys.omega_max();
        // ω_max Δt = 0.015 and 0.0075: the asymptotic range, where O(Δt³) terms (larger for
        // strongly negative α) no longer disturb the ratio.
        let t_end = 3.0 / w;
        for scheme in [&Newmark::average_acceleration() as &dyn Integrator, &HhtAlpha { alpha }] {
            let (e1, e2) = (max_error(&sys, scheme, t_end / 200.0, 200, 10), max_error(&sys, scheme, t_end / 400.0, 400, 20));
            let ratio = e1 / e2;
            prop_assert!((3.7..4.3).contains(&ratio), "{}: error ratio {ratio} ({e1:e} → {e2:e})", scheme.label());
        }
    }
}
