//! The stepper every implicit scheme of the family shares.
//!
//! With the coefficients of an [`ImplicitScheme`] the step equation for the new acceleration
//! reads (`scheme.rs`)
//!
//! ```text
//! S a_{n+1} = r − (1 − α_f) g_{n+1},    S = (1 − α_m) M + (1 − α_f)(γΔt C + βΔt² K),
//! r = (1 − α_f) f_{n+1} + α_f f_n − C[(1 − α_f) ṽ + α_f v_n] − K[(1 − α_f) ũ + α_f u_n]
//!     − α_m M a_n − α_f g_n,
//! ```
//!
//! with ũ, ṽ the predictors. S is constant: it is factorised once here, and each step costs
//! the sparse products of r, one solve for a linear system, and for a nonlinear one what its
//! solver (`nonlinear/`) needs — no factorisation and no allocation. A step whose nonlinear
//! iteration does not converge is taken as two half steps (down to Δt/16).
//! Equations, accuracy and stability: `docs/time-integration.md`.

use btcs_model::linalg::{
    LinearSolver, SolverChoice, SparseMatrix, SymmetricPair, entries, factorise, mul_vec, mul_vec_add,
    sparse_from_triplets, sym_mul_vec_add,
};

use crate::constraints::{Held, HeldStep};
use crate::error::IntegrationError;
use crate::nonlinear::active_set::ActiveSet;
use crate::nonlinear::pseudo_force::PseudoForce;
use crate::nonlinear::{NonlinearSolver, StepEquation};
use crate::scheme::ImplicitScheme;
use crate::stepper::{NonlinearSolverChoice, StepOptions, StepStats, Stepper};
use crate::system::{SecondOrderSystem, State};

/// How many times a step may be halved when its nonlinear iteration does not converge
/// (Δt/16 at the deepest).
const MAX_SUBDIVISION: usize = 4;

/// An implicit scheme of the Newmark family bound to a system (see the module docs).
pub struct ImplicitStepper<'s> {
    system: &'s dyn SecondOrderSystem,
    scheme: ImplicitScheme,
    solver: Box<dyn LinearSolver>,
    options: StepOptions,
    /// The nonlinear solver, when the system has nonlinear forces.
    nonlinear: Option<Box<dyn NonlinearSolver + Send>>,
    /// The held points and their multipliers, when the system has constraints.
    held: Option<Held<'s>>,
    /// The stepper of half this time step, made on the first step that needs it.
    half: Option<Box<ImplicitStepper<'s>>>,
    /// Halvings above this stepper (0 for the user's).
    depth: usize,
    /// Whether the state is the one this stepper's nonlinear solver produced in the last step
    /// (`StepEquation::continues`): false at the start, after a restart and after a step taken
    /// in halves.
    continues: bool,
    stats: StepStats,
    dt: f64,
    t0: f64,
    t: f64,
    /// K and C on one pattern, for the step's products in one pass; `None` when C has no
    /// entries (its product is skipped).
    stiffness_damping: Option<SymmetricPair>,
    state: State,
    f_now: Vec<f64>,
    f_next: Vec<f64>,
    g_now: Vec<f64>,
    g_next: Vec<f64>,
    u_pred: Vec<f64>,
    v_pred: Vec<f64>,
    work: Vec<f64>,
    /// `((1−α_f) ũ + α_f uₙ, (1−α_f) ṽ + α_f vₙ)` per DOF, paired for the K and C product.
    kc_arg: Vec<[f64; 2]>,
    rhs: Vec<f64>,
    a_new: Vec<f64>,
}

/// Binds `scheme` to `system` as a boxed [`Stepper`]: what every scheme's
/// [`Integrator::prepare`](crate::stepper::Integrator::prepare) does.
pub fn prepare<'s>(
    system: &'s dyn SecondOrderSystem,
    dt: f64,
    t0: f64,
    initial: State,
    scheme: ImplicitScheme,
    options: &StepOptions,
) -> Result<Box<dyn Stepper + 's>, IntegrationError> {
    Ok(Box::new(ImplicitStepper::new(system, dt, t0, initial, scheme, options)?))
}

/// The old name of [`ImplicitStepper`], from when Newmark and HHT were its only schemes.
pub type NewmarkStepper<'s> = ImplicitStepper<'s>;

impl<'s> ImplicitStepper<'s> {
    /// Factorises the effective matrix, prepares the nonlinear solver and computes the
    /// initial acceleration from equilibrium at `t0`.
    pub fn new(
        system: &'s dyn SecondOrderSystem,
        dt: f64,
        t0: f64,
        mut initial: State,
        scheme: ImplicitScheme,
        options: &StepOptions,
    ) -> Result<Self, IntegrationError> {
        let choice = options.solver;
        let n = system.dim();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(IntegrationError::InvalidTimeStep { dt });
        }
        if initial.u.len() != n || initial.v.len() != n || initial.a.len() != n {
            return Err(IntegrationError::StateDimension { what: "initial", dofs: n });
        }
        let massless = massless_dofs(system.mass());
        if scheme.conditionally_stable()
            && let Some(&d) = massless.first()
        {
            return Err(IntegrationError::MasslessConditionallyStable {
                beta: scheme.beta,
                gamma: scheme.gamma,
                location: system.describe_dof(d),
            });
        }
        let s = scheme.effective_matrix(system, dt)?;
        let mut solver = factorise(&s, choice)?;

        // Initial acceleration from equilibrium: M a₀ = f(t₀) − C v₀ − K u₀ − g(u₀, v₀).
        let mut f_now = vec![0.0; n];
        system.external_force(t0, &mut f_now);
        let mut g_now = vec![0.0; n];
        if let Some(nonlinear) = system.nonlinear() {
            nonlinear.add_nonlinear_forces(t0, &initial.u, &initial.v, &mut g_now);
        }
        let mut held = match system.constraints() {
            Some(_) if system.nonlinear().is_some() => {
                return Err(IntegrationError::Misuse(
                    "held points (constraints) with nonlinear forces: the constrained step is linear",
                ));
            }
            Some(c) => Some(Held::new(c, n, t0)),
            None => None,
        };
        if let Some(h) = &mut held {
            h.project_start(&mut initial);
        }
        let mut rhs: Vec<f64> = f_now.iter().zip(&g_now).map(|(f, g)| f - g).collect();
        mul_vec_add(system.damping(), &initial.v, -1.0, &mut rhs);
        mul_vec_add(system.stiffness(), &initial.u, -1.0, &mut rhs);
        // Below round-off of the load, the start is at rest in equilibrium (a static
        // initialisation leaves exactly such residues).
        let scale = f_now.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if let Some(h) = &mut held {
            let mut mass = if massless.is_empty() {
                factorise(system.mass(), choice)?
            } else {
                factorise(&with_unit_diagonal(system.mass(), &massless)?, choice)?
            };
            let lambda = h.initial_acceleration(mass.as_mut(), t0, &massless, &mut initial, rhs.clone())?;
            h.set_initial_multipliers(&lambda);
        } else if rhs.iter().any(|&x| x.abs() > 1e-12 * scale) {
            let mut m = if massless.is_empty() {
                factorise(system.mass(), choice)?
            } else {
                // A massless DOF (a contact point without wheel mass) has an algebraic
                // equation, not an acceleration of its own: its initial acceleration is set to
                // 0 and the others' are solved from M with a unit diagonal there.
                massless.iter().for_each(|&d| rhs[d] = 0.0);
                factorise(&with_unit_diagonal(system.mass(), &massless)?, choice)?
            };
            m.solve_in_place(&mut rhs);
            initial.a.copy_from_slice(&rhs);
        } else {
            initial.a.iter_mut().for_each(|x| *x = 0.0);
        }
        if scheme.conditionally_stable() {
            check_conditional_stability(system, choice, dt, scheme.beta, scheme.gamma)?;
        }
        let mut stats = StepStats::default();
        let nonlinear: Option<Box<dyn NonlinearSolver + Send>> = if system.nonlinear().is_none() {
            None
        } else {
            let active = match options.nonlinear {
                NonlinearSolverChoice::ActiveSet => ActiveSet::new(system, &s, &initial, t0, options),
                NonlinearSolverChoice::PseudoForce => None,
            };
            match active {
                Some(a) => Some(Box::new(a)),
                None => {
                    let pseudo = PseudoForce::new(system, solver.as_mut(), s.clone(), options);
                    stats.solves += pseudo.setup_solves();
                    stats.column_solves += pseudo.setup_solves();
                    Some(Box::new(pseudo))
                }
            }
        };
        Ok(Self {
            system,
            scheme,
            solver,
            options: *options,
            nonlinear,
            held,
            half: None,
            depth: 0,
            continues: false,
            stats,
            dt,
            t0,
            t: t0,
            stiffness_damping: if system.damping().val().iter().any(|&c| c != 0.0) {
                Some(SymmetricPair::new(system.stiffness(), system.damping())?)
            } else {
                None
            },
            state: initial,
            f_now,
            f_next: vec![0.0; n],
            g_now,
            g_next: vec![0.0; n],
            u_pred: vec![0.0; n],
            v_pred: vec![0.0; n],
            work: vec![0.0; n],
            kc_arg: vec![[0.0; 2]; n],
            rhs,
            a_new: vec![0.0; n],
        })
    }

    /// The scheme's coefficients.
    pub fn scheme(&self) -> ImplicitScheme {
        self.scheme
    }

    /// Continues from `state` at time `t` as if the steps so far had reached it: the state is
    /// taken as it is (its acceleration included, not recomputed from equilibrium), the load
    /// and nonlinear forces are re-read at `t`. For resuming a run from a saved state, and for
    /// reading the scheme's amplification matrix in tests.
    pub fn restart_from(&mut self, t: f64, state: State) -> Result<(), IntegrationError> {
        let n = self.system.dim();
        if state.u.len() != n || state.v.len() != n || state.a.len() != n {
            return Err(IntegrationError::StateDimension { what: "restart", dofs: n });
        }
        self.state = state;
        self.continues = false;
        self.t0 = t;
        self.t = t;
        self.stats.steps = 0;
        self.system.external_force(t, &mut self.f_now);
        self.g_now.iter_mut().for_each(|g| *g = 0.0);
        if let Some(nonlinear) = self.system.nonlinear() {
            nonlinear.add_nonlinear_forces(t, &self.state.u, &self.state.v, &mut self.g_now);
        }
        if let (Some(held), Some(c)) = (&mut self.held, self.system.constraints()) {
            *held = Held::new(c, n, t);
            // The multipliers from each follower's own row, `λ b_f = (f − M a − C v − K u)_f`
            // (a follower belongs to its constraint alone).
            let mut r = self.f_now.clone();
            mul_vec_add(self.system.mass(), &self.state.a, -1.0, &mut r);
            mul_vec_add(self.system.damping(), &self.state.v, -1.0, &mut r);
            mul_vec_add(self.system.stiffness(), &self.state.u, -1.0, &mut r);
            let lambda: Vec<f64> = (0..held.count())
                .map(|k| match held.terms_now(k).0.first() {
                    Some(&(f, [b, _, _])) => r[f] / b,
                    None => 0.0,
                })
                .collect();
            held.set_initial_multipliers(&lambda);
        }
        Ok(())
    }
}

/// The DOFs whose row of M is zero (M is positive semi-definite, so a zero diagonal entry
/// means a zero row).
fn massless_dofs(m: &SparseMatrix) -> Vec<usize> {
    let mut diagonal = vec![0.0; m.nrows()];
    for (r, c, v) in entries(m) {
        if r == c {
            diagonal[r] += v;
        }
    }
    diagonal.iter().enumerate().filter(|&(_, &d)| d == 0.0).map(|(i, _)| i).collect()
}

/// `m` with 1 added on the diagonal at `dofs`.
fn with_unit_diagonal(m: &SparseMatrix, dofs: &[usize]) -> Result<SparseMatrix, IntegrationError> {
    let mut t: Vec<_> = entries(m).collect();
    t.extend(dofs.iter().map(|&d| (d, d, 1.0)));
    Ok(sparse_from_triplets(m.nrows(), &t)?)
}

/// For β < γ/2 the scheme is only conditionally stable: Δt ω_max ≤ 1/√(γ/2 − β). ω_max is
/// estimated by power iteration on M⁻¹K, and an unusable time step is refused up front
/// instead of diverging later.
fn check_conditional_stability(
    system: &dyn SecondOrderSystem,
    choice: SolverChoice,
    dt: f64,
    beta: f64,
    gamma: f64,
) -> Result<(), IntegrationError> {
    let n = system.dim();
    let mut m = factorise(system.mass(), choice)?;
    let mut x: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 1.0 } else { -0.7 }).collect();
    let mut y = vec![0.0; n];
    let mut lambda = 0.0;
    for _ in 0..60 {
        mul_vec(system.stiffness(), &x, &mut y);
        m.solve_in_place(&mut y);
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            return Ok(());
        }
        lambda = norm / xn;
        x.iter_mut().zip(&y).for_each(|(xi, yi)| *xi = yi / norm);
    }
    let omega_max = lambda.sqrt();
    let limit = 1.0 / (gamma / 2.0 - beta).sqrt() / omega_max;
    if dt > limit {
        return Err(IntegrationError::ConditionallyUnstable {
            beta,
            gamma,
            frequency: omega_max / (2.0 * std::f64::consts::PI),
            limit,
            dt,
        });
    }
    Ok(())
}

impl Stepper for ImplicitStepper<'_> {
    fn state(&self) -> &State {
        &self.state
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn solver_name(&self) -> &'static str {
        self.solver.name()
    }
    fn stats(&self) -> StepStats {
        self.stats
    }

    fn step(&mut self) -> Result<(), IntegrationError> {
        let dt = self.dt;
        let ImplicitScheme { alpha_m, alpha_f, .. } = self.scheme;
        let w = self.scheme.new_weight();
        let (p_u, p_v) = self.scheme.predictor(dt);
        // Time from the step count, not by accumulation, so that t has no drift.
        let t_next = self.t0 + (self.stats.steps + 1) as f64 * dt;
        self.system.external_force(t_next, &mut self.f_next);
        let st = &self.state;
        // One pass: predictors, the load terms of r, the vectors the K and C products need
        // (C's in `a_new`, free until the solve) and ‖f‖∞, the nonlinear tolerance's scale.
        // Slices of one length, bound before the loop: no bounds checks and no reloads of
        // the vectors' addresses inside it, so it vectorises.
        let n = st.u.len();
        let (u, v, a) = (&st.u[..n], &st.v[..n], &st.a[..n]);
        let (f_next, f_now) = (&self.f_next[..n], &self.f_now[..n]);
        let (u_pred, v_pred) = (&mut self.u_pred[..n], &mut self.v_pred[..n]);
        let (rhs, kc_arg) = (&mut self.rhs[..n], &mut self.kc_arg[..n]);
        let f_scale = max_abs(f_next);
        for i in 0..n {
            let up = u[i] + dt * v[i] + p_u * a[i];
            let vp = v[i] + p_v * a[i];
            u_pred[i] = up;
            v_pred[i] = vp;
            rhs[i] = w * f_next[i] + alpha_f * f_now[i];
            kc_arg[i] = [w * up + alpha_f * u[i], w * vp + alpha_f * v[i]];
        }
        // r −= K [(1−α_f) ũ + α_f uₙ] + C [(1−α_f) ṽ + α_f vₙ] + α_m M aₙ
        match &self.stiffness_damping {
            Some(kc) => kc.sub_mul_pairs(&self.kc_arg, &mut self.rhs),
            None => {
                for (w, p) in self.work.iter_mut().zip(&self.kc_arg) {
                    *w = p[0];
                }
                sym_mul_vec_add(self.system.stiffness(), &self.work, -1.0, &mut self.rhs)
            }
        }
        if alpha_m != 0.0 {
            sym_mul_vec_add(self.system.mass(), &st.a, -alpha_m, &mut self.rhs);
        }
        if let Some(nonlinear) = &mut self.nonlinear {
            if alpha_f != 0.0 {
                for (r, g) in self.rhs.iter_mut().zip(&self.g_now) {
                    *r -= alpha_f * g;
                }
            }
            let (c_u, c_v) = self.scheme.update(dt);
            let eq = StepEquation {
                t: t_next,
                step: self.stats.steps + 1,
                rhs: &self.rhs,
                u_pred: &self.u_pred,
                v_pred: &self.v_pred,
                c_u,
                c_v,
                weight: w,
                a_start: &self.state.a,
                dt,
                p_u,
                p_v,
                continues: self.continues,
                f_scale,
            };
            let result = nonlinear.solve(
                self.system,
                self.solver.as_mut(),
                &eq,
                &mut self.a_new,
                &mut self.g_next,
                &mut self.stats,
            );
            match result {
                Ok(()) => self.continues = true,
                Err(IntegrationError::NotConverged { .. }) if self.depth < MAX_SUBDIVISION => {
                    self.continues = false;
                    return self.step_in_halves(t_next);
                }
                Err(e) => return Err(e),
            }
        } else if let Some(held) = &mut self.held {
            held.sub_old_forces(alpha_f, &mut self.rhs);
            std::mem::swap(&mut self.a_new, &mut self.rhs);
            let (c_u, c_v) = self.scheme.update(dt);
            let eq = HeldStep {
                t: t_next,
                step: self.stats.steps + 1,
                u_pred: &self.u_pred,
                v_pred: &self.v_pred,
                c_u,
                c_v,
                weight: w,
            };
            held.solve(self.solver.as_mut(), &eq, &mut self.a_new, &mut self.stats)?;
        } else {
            // r is rebuilt every step: solve it in place and take it as the new acceleration.
            std::mem::swap(&mut self.a_new, &mut self.rhs);
            self.solver.solve_in_place(&mut self.a_new);
            self.stats.solves += 1;
        }
        // The update, with the finiteness check of the new acceleration in the same pass.
        let (c_u, c_v) = self.scheme.update(dt);
        let st = &mut self.state;
        let n = st.u.len();
        let (u, v, a) = (&mut st.u[..n], &mut st.v[..n], &mut st.a[..n]);
        let (a_new, u_pred, v_pred) = (&self.a_new[..n], &self.u_pred[..n], &self.v_pred[..n]);
        for i in 0..n {
            let x = a_new[i];
            a[i] = x;
            u[i] = u_pred[i] + c_u * x;
            v[i] = v_pred[i] + c_v * x;
        }
        let sum = sum(a_new);
        if !sum.is_finite() {
            let dof = self.a_new.iter().position(|x| !x.is_finite()).unwrap_or(0);
            return Err(IntegrationError::Divergence {
                time: t_next,
                step: self.stats.steps + 1,
                quantity: "acceleration",
                location: self.system.describe_dof(dof),
            });
        }
        if let Some(held) = &mut self.held {
            held.project_and_commit(&mut self.state);
        }
        std::mem::swap(&mut self.f_now, &mut self.f_next);
        if self.nonlinear.is_some() {
            std::mem::swap(&mut self.g_now, &mut self.g_next);
        }
        self.t = t_next;
        self.stats.steps += 1;
        Ok(())
    }
}

/// `max |xᵢ|` over four lanes (one chain of maxima would bound the pass; NaN is not
/// propagated, a non-finite load shows up in the acceleration's check).
fn max_abs(x: &[f64]) -> f64 {
    let mut m = [0.0f64; 4];
    let chunks = x.chunks_exact(4);
    for &v in chunks.remainder() {
        m[0] = if v.abs() > m[0] { v.abs() } else { m[0] };
    }
    for c in chunks {
        for l in 0..4 {
            m[l] = if c[l].abs() > m[l] { c[l].abs() } else { m[l] };
        }
    }
    m.into_iter().fold(0.0, |a, b| if b > a { b } else { a })
}

/// `Σ xᵢ` over four lanes: finite exactly when every xᵢ is finite (and the sum does not
/// overflow, which an acceleration near 10³⁰⁸ is as good as).
fn sum(x: &[f64]) -> f64 {
    let mut s = [0.0f64; 4];
    let chunks = x.chunks_exact(4);
    let tail: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for l in 0..4 {
            s[l] += c[l];
        }
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

impl ImplicitStepper<'_> {
    /// Takes the step to `t_next` as two steps of Δt/2 (each may halve again): the fallback
    /// when the nonlinear iteration cycles, as a unilateral contact or a bed law switching
    /// branches during an impact can make it. The half-step stepper and its factorisation
    /// are made once and kept.
    fn step_in_halves(&mut self, t_next: f64) -> Result<(), IntegrationError> {
        if self.half.is_none() {
            let mut half = ImplicitStepper::new(
                self.system,
                0.5 * self.dt,
                self.t,
                self.state.clone(),
                self.scheme,
                &self.options,
            )?;
            half.depth = self.depth + 1;
            self.half = Some(Box::new(half));
        }
        let half = self.half.as_mut().expect("made above");
        half.t0 = self.t;
        half.t = self.t;
        half.stats.steps = 0;
        half.state.u.copy_from_slice(&self.state.u);
        half.state.v.copy_from_slice(&self.state.v);
        half.state.a.copy_from_slice(&self.state.a);
        half.continues = false;
        half.f_now.copy_from_slice(&self.f_now);
        half.g_now.copy_from_slice(&self.g_now);
        let before = half.stats;
        half.step()?;
        half.step()?;
        let after = half.stats;
        self.stats.absorb(&before, &after);
        self.stats.subdivided_steps += 1;
        self.state.u.copy_from_slice(&half.state.u);
        self.state.v.copy_from_slice(&half.state.v);
        self.state.a.copy_from_slice(&half.state.a);
        self.f_now.copy_from_slice(&half.f_now);
        self.g_now.copy_from_slice(&half.g_now);
        self.t = t_next;
        self.stats.steps += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::LinearSystem;

    /// A mass m on a spring k₁ to a massless point, held by a spring k₂ to the ground:
    /// DOF 0 has mass, DOF 1 none.
    fn chain(load: f64) -> LinearSystem {
        let (m, k1, k2) = (2.0, 100.0, 300.0);
        LinearSystem {
            mass: sparse_from_triplets(2, &[(0, 0, m)]).unwrap(),
            damping: sparse_from_triplets(2, &[]).unwrap(),
            stiffness: sparse_from_triplets(2, &[(0, 0, k1), (0, 1, -k1), (1, 0, -k1), (1, 1, k1 + k2)])
                .unwrap(),
            load: Some(Box::new(move |_, f: &mut [f64]| {
                f[0] = load;
                f[1] = 0.0;
            })),
        }
    }

    #[test]
    fn a_massless_dof_starts_without_acceleration_and_moves_with_its_springs() {
        // A suddenly applied force on the mass: its initial acceleration is F/m, the massless
        // point's is set to 0; the motion is then that of m on k₁k₂/(k₁ + k₂).
        let system = chain(10.0);
        let dt = 1e-3;
        let scheme = ImplicitScheme::newmark(0.25, 0.5);
        let mut s =
            ImplicitStepper::new(&system, dt, 0.0, State::at_rest(2), scheme, &StepOptions::default())
                .unwrap();
        assert_eq!(s.state().a, vec![5.0, 0.0]);
        let (k, m, f) = (100.0 * 300.0 / 400.0, 2.0, 10.0);
        let omega = f64::sqrt(k / m);
        let steps = 1000;
        for _ in 0..steps {
            s.step().unwrap();
        }
        let t = steps as f64 * dt;
        let exact = f / k * (1.0 - (omega * t).cos());
        let u = s.state().u[0];
        // Average acceleration's phase error at ωΔt = 6e-3 over 1 s: ≈ (ωΔt)²/12 · ωt ≈ 2e-5 rad.
        assert!((u - exact).abs() < 1e-4 * f / k, "u = {u}, exact {exact}");
        // The massless point is where its springs balance: k₁(u₁ − u₀) + k₂u₁ = 0.
        assert!((s.state().u[1] - 100.0 * u / 400.0).abs() < 1e-12, "{:?}", s.state().u);
    }

    #[test]
    fn a_conditionally_stable_scheme_refuses_a_massless_dof() {
        let system = chain(10.0);
        let explicit = ImplicitScheme::newmark(0.0, 0.5);
        let err =
            ImplicitStepper::new(&system, 1e-3, 0.0, State::at_rest(2), explicit, &StepOptions::default())
                .err()
                .expect("refused");
        assert!(matches!(err, IntegrationError::MasslessConditionallyStable { .. }), "{err}");
    }
}
