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

/// 10 000 steps of `scheme` on `sys` at ω_maxΔt = 10^`log_wdt`: the largest energy relative to
/// max(E₀, E₁) minus one after the first step, the final energy and E₀.
fn energy_envelope(sys: &RandomSystem, scheme: &dyn Integrator, log_wdt: f64) -> (f64, f64, f64) {
    let ls = sys.linear_system();
    let dt = 10f64.powf(log_wdt) / sys.omega_max();
    let mut s = scheme.prepare(&ls, dt, 0.0, sys.initial(), &StepOptions::default()).unwrap();
    let e0 = mechanical_energy(&ls, s.state());
    s.step().unwrap();
    let bound = e0.max(mechanical_energy(&ls, s.state()));
    let mut highest: f64 = 0.0;
    for _ in 1..10_000 {
        s.step().unwrap();
        highest = highest.max(mechanical_energy(&ls, s.state()) / bound - 1.0);
    }
    (highest, mechanical_energy(&ls, s.state()), e0)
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
        let (highest, last, e0) = energy_envelope(&sys, &HhtAlpha { alpha }, log_wdt);
        prop_assert!(highest <= 1e-12, "energy rose to {:e} above max(E₀, E₁)", highest);
        prop_assert!(last < e0);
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

// ---------------------------------------------------------------------------------------
// Generalised-α (Chung & Hulbert 1993) and the one stepper behind the whole family.
// ---------------------------------------------------------------------------------------

use btcs::integrators::{GeneralisedAlpha, ImplicitScheme, ImplicitStepper};

/// The amplification matrix of one step on `ü + ω² u = 0`, read off the stepper itself in
/// the scaled state `(u, Δt u̇, Δt² ü)`: column k is the step from the k-th unit state.
fn amplification(scheme: ImplicitScheme, omega_dt: f64) -> nalgebra::Matrix3<f64> {
    let dt = 1.0;
    let ls = LinearSystem {
        mass: sparse_from_triplets(1, &[(0, 0, 1.0)]).unwrap(),
        damping: sparse_from_triplets(1, &[]).unwrap(),
        stiffness: sparse_from_triplets(1, &[(0, 0, omega_dt * omega_dt)]).unwrap(),
        load: None,
    };
    let mut s =
        ImplicitStepper::new(&ls, dt, 0.0, State::at_rest(1), scheme, &StepOptions::default()).unwrap();
    let mut a = nalgebra::Matrix3::zeros();
    for k in 0..3 {
        let mut x = [0.0; 3];
        x[k] = 1.0;
        s.restart_from(0.0, State { u: vec![x[0]], v: vec![x[1] / dt], a: vec![x[2] / (dt * dt)] }).unwrap();
        btcs::integrators::Stepper::step(&mut s).unwrap();
        let st = btcs::integrators::Stepper::state(&s);
        a[(0, k)] = st.u[0];
        a[(1, k)] = st.v[0] * dt;
        a[(2, k)] = st.a[0] * dt * dt;
    }
    a
}

fn spectral_radius(a: nalgebra::Matrix3<f64>) -> f64 {
    a.complex_eigenvalues().iter().map(|l| l.norm()).fold(0.0, f64::max)
}

/// The characteristic polynomial `λ³ − I₁λ² + I₂λ − I₃` of an amplification matrix, as its
/// invariants `(I₁, I₂, I₃)` (trace, sum of principal minors, determinant): well-conditioned
/// functions of the matrix, unlike the eigenvalues of a multiple root.
fn invariants(a: nalgebra::Matrix3<f64>) -> [f64; 3] {
    let minor = |i: usize, j: usize| a[(i, i)] * a[(j, j)] - a[(i, j)] * a[(j, i)];
    [a.trace(), minor(0, 1) + minor(0, 2) + minor(1, 2), a.determinant()]
}

/// The defining property of generalised-α: at ωΔt → ∞ all three roots of its amplification
/// matrix meet at −ρ∞ (Chung & Hulbert's choice of α_m, α_f), so its spectral radius there is
/// the ρ∞ it is set by. A triple root's eigenvalues are numerically ill-conditioned (a
/// perturbation ε moves them by ε^⅓), so the characteristic polynomial is compared with
/// (λ + ρ∞)³ instead, coefficient by coefficient within 1e-6, at ωΔt = 1e6 (the limit is
/// reached to O((ωΔt)⁻²)). At finite ωΔt the spectral radius never exceeds 1
/// (unconditional stability; 1e-9 allows for the eigenvalue round-off near the unit circle).
#[test]
fn generalised_alpha_has_the_spectral_radius_it_is_set_by() {
    for rho in [0.0, 0.25, 0.5, 0.8, 0.9, 1.0] {
        let scheme = GeneralisedAlpha { rho_inf: rho }.scheme();
        let [i1, i2, i3] = invariants(amplification(scheme, 1e6));
        let expected = [-3.0 * rho, 3.0 * rho * rho, -rho * rho * rho];
        for (got, want) in [i1, i2, i3].iter().zip(expected) {
            assert!(
                (got - want).abs() < 1e-6,
                "ρ∞ = {rho}: invariants {:?}, expected {expected:?}",
                [i1, i2, i3]
            );
        }
        for log_wdt in [-2.0, -1.0, 0.0, 0.5, 1.0, 2.0, 3.0] {
            let r = spectral_radius(amplification(scheme, 10f64.powf(log_wdt)));
            assert!(r <= 1.0 + 1e-9, "ρ∞ = {rho}, ωΔt = 1e{log_wdt}: spectral radius {r}");
        }
    }
    // HHT-α read the same way: its spectral radius at ωΔt → ∞ is (1 + α)/(1 − α), 0.9/1.1
    // for α = −0.1 (a double root, better conditioned: read at ωΔt = 1e9).
    let r = spectral_radius(amplification(ImplicitScheme::hht(-0.1), 1e9));
    assert!((r - 0.9 / 1.1).abs() < 1e-6, "HHT α = −0.1: {r}");
}

/// An independent dense implementation of the generalised-α equations (Chung & Hulbert
/// 1993, eqs. 2–6, solved for a_{n+1} with nalgebra's LU), with damping and a load: the
/// engine's sparse stepper must agree with it to round-off for Newmark, HHT-α and
/// generalised-α alike.
#[allow(clippy::too_many_arguments)]
fn dense_reference(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    f: &dyn Fn(f64) -> DVector<f64>,
    s: ImplicitScheme,
    dt: f64,
    u0: &DVector<f64>,
    steps: usize,
) -> Vec<DVector<f64>> {
    let (am, af, b, g) = (s.alpha_m, s.alpha_f, s.beta, s.gamma);
    let a0 = m.clone().lu().solve(&(f(0.0) - c * DVector::zeros(u0.len()) - k * u0)).unwrap();
    let (mut u, mut v, mut a) = (u0.clone(), DVector::zeros(u0.len()), a0);
    let lhs = m * (1.0 - am) + c * ((1.0 - af) * g * dt) + k * ((1.0 - af) * b * dt * dt);
    let lu = lhs.lu();
    let mut out = Vec::new();
    for n in 0..steps {
        let (t0, t1) = (n as f64 * dt, (n + 1) as f64 * dt);
        let up = &u + &v * dt + &a * ((0.5 - b) * dt * dt);
        let vp = &v + &a * ((1.0 - g) * dt);
        let rhs = f(t1) * (1.0 - af) + f(t0) * af
            - m * &a * am
            - c * (&vp * (1.0 - af) + &v * af)
            - k * (&up * (1.0 - af) + &u * af);
        let a1 = lu.solve(&rhs).unwrap();
        u = up + &a1 * (b * dt * dt);
        v = vp + &a1 * (g * dt);
        a = a1;
        out.push(u.clone());
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    /// Newmark, HHT-α and generalised-α, damped and loaded: the stepper against the dense
    /// reference above, to 1e-12 of the largest displacement over 500 steps.
    #[test]
    fn the_stepper_solves_the_family_equations(sys in random_system(), rho in 0.0..1.0f64, alpha in -0.3..0.0f64, log_wdt in -2.0..1.0f64) {
        let n = sys.m.nrows();
        let c = &sys.m * 0.3 + &sys.k * 0.002;
        let dt = 10f64.powf(log_wdt) / sys.omega_max();
        let ls = LinearSystem {
            mass: sparse(&sys.m),
            damping: sparse(&c),
            stiffness: sparse(&sys.k),
            load: Some(Box::new(move |t: f64, out: &mut [f64]| {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = (1.0 + i as f64) * (3.0 * t + i as f64).sin();
                }
            })),
        };
        let f = |t: f64| DVector::from_fn(n, |i, _| (1.0 + i as f64) * (3.0 * t + i as f64).sin());
        for scheme in [ImplicitScheme::newmark(0.25, 0.5), ImplicitScheme::hht(alpha), ImplicitScheme::generalised_alpha(rho)] {
            let reference = dense_reference(&sys.m, &c, &sys.k, &f, scheme, dt, &sys.u0, 500);
            let init = State { u: sys.u0.iter().copied().collect(), v: vec![0.0; n], a: vec![0.0; n] };
            let mut s = ImplicitStepper::new(&ls, dt, 0.0, init, scheme, &StepOptions::default()).unwrap();
            let scale = reference.iter().map(|u| u.amax()).fold(1e-300, f64::max);
            for (step, r) in reference.iter().enumerate() {
                btcs::integrators::Stepper::step(&mut s).unwrap();
                let u = DVector::from_vec(btcs::integrators::Stepper::state(&s).u.clone());
                let err = (u - r).amax() / scale;
                prop_assert!(err < 1e-12, "{scheme:?} step {step}: {err:e}");
            }
        }
    }

    /// Generalised-α is second order for every ρ∞: halving Δt divides the error by ≈ 4.
    #[test]
    fn generalised_alpha_is_second_order(sys in random_system(), rho in 0.0..1.0f64) {
        let w = sys.omega_max();
        let t_end = 3.0 / w;
        let scheme = GeneralisedAlpha { rho_inf: rho };
        let (e1, e2) = (max_error(&sys, &scheme, t_end / 200.0, 200, 10), max_error(&sys, &scheme, t_end / 400.0, 400, 20));
        let ratio = e1 / e2;
        prop_assert!((3.7..4.3).contains(&ratio), "ρ∞ = {rho}: error ratio {ratio} ({e1:e} → {e2:e})");
    }

    /// Generalised-α dissipates like HHT-α: after the first step its energy never exceeds
    /// max(E₀, E₁), and it ends below E₀ (ρ∞ < 1).
    #[test]
    fn generalised_alpha_never_increases_energy(sys in random_system(), log_wdt in -1.0..1.0f64, rho in 0.0..0.95f64) {
        let (highest, last, e0) = energy_envelope(&sys, &GeneralisedAlpha { rho_inf: rho }, log_wdt);
        prop_assert!(highest <= 1e-12, "energy rose to {:e} above max(E₀, E₁)", highest);
        prop_assert!(last < e0);
    }
}
