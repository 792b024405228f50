//! One description of every implicit one-step scheme of the Newmark family.
//!
//! Newmark-β, HHT-α and the generalised-α method of Chung & Hulbert (1993) differ only in
//! four numbers. In the generalised-α form the equilibrium is written at intermediate points,
//!
//! ```text
//! M a_{n+1−α_m} + C v_{n+1−α_f} + K u_{n+1−α_f} + g_{n+1−α_f} = f_{n+1−α_f},
//! x_{n+1−α} = (1 − α) x_{n+1} + α x_n,
//! u_{n+1} = u_n + Δt v_n + Δt² [(½ − β) a_n + β a_{n+1}],
//! v_{n+1} = v_n + Δt [(1 − γ) a_n + γ a_{n+1}].
//! ```
//!
//! Newmark is `α_m = α_f = 0`; HHT-α (parameter α ≤ 0) is `α_m = 0, α_f = −α`. A scheme file
//! (`schemes/`) supplies its [`ImplicitScheme`]; the stepper (`implicit.rs`) and the nonlinear
//! solvers (`nonlinear/`) read only the coefficients derived here, so a new member of the
//! family is a page of parameters and checks.

/// The four parameters of a scheme in generalised-α form (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitScheme {
    /// Weight α_m of the old acceleration in the inertia term.
    pub alpha_m: f64,
    /// Weight α_f of the old state in the elastic, viscous, nonlinear and external forces.
    pub alpha_f: f64,
    /// Newmark β.
    pub beta: f64,
    /// Newmark γ.
    pub gamma: f64,
}

impl ImplicitScheme {
    /// Newmark-β with the given β, γ.
    pub fn newmark(beta: f64, gamma: f64) -> Self {
        Self { alpha_m: 0.0, alpha_f: 0.0, beta, gamma }
    }

    /// HHT-α with α ∈ [−1/3, 0]: β = (1 − α)²/4, γ = ½ − α.
    pub fn hht(alpha: f64) -> Self {
        Self { alpha_m: 0.0, alpha_f: -alpha, beta: (1.0 - alpha).powi(2) / 4.0, gamma: 0.5 - alpha }
    }

    /// Generalised-α with spectral radius ρ∞ ∈ [0, 1] at ωΔt → ∞ (Chung & Hulbert 1993, eq. 25
    /// and 17): α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1), γ = ½ − α_m + α_f,
    /// β = ¼ (1 − α_m + α_f)². Second-order accurate and unconditionally stable for every ρ∞;
    /// ρ∞ = 1 is the trapezoidal rule.
    pub fn generalised_alpha(rho_inf: f64) -> Self {
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        Self { alpha_m, alpha_f, beta: 0.25 * (1.0 - alpha_m + alpha_f).powi(2), gamma }
    }

    /// The effective matrix `S = m M + c C + k K` as `(m, c, k)`:
    /// `(1 − α_m, (1 − α_f) γ Δt, (1 − α_f) β Δt²)`.
    pub fn effective(&self, dt: f64) -> (f64, f64, f64) {
        let w = 1.0 - self.alpha_f;
        (1.0 - self.alpha_m, w * self.gamma * dt, w * self.beta * dt * dt)
    }

    /// The effective matrix S of `system` at time step `dt` (the matrix the stepper
    /// factorises once; benches and tests that time or check its solve build it here too).
    pub fn effective_matrix(
        &self,
        system: &dyn crate::system::SecondOrderSystem,
        dt: f64,
    ) -> Result<btcs_model::linalg::SparseMatrix, btcs_model::ModelError> {
        let (cm, cc, ck) = self.effective(dt);
        btcs_model::linalg::linear_combination(&[
            (cm, system.mass()),
            (cc, system.damping()),
            (ck, system.stiffness()),
        ])
    }

    /// Weight `1 − α_f` of the new forces (elastic, viscous, nonlinear, external).
    pub fn new_weight(&self) -> f64 {
        1.0 - self.alpha_f
    }

    /// How the new state follows from the new acceleration: `u = ũ + c_u a`, `v = ṽ + c_v a`,
    /// returned as `(c_u, c_v) = (β Δt², γ Δt)`.
    pub fn update(&self, dt: f64) -> (f64, f64) {
        (self.beta * dt * dt, self.gamma * dt)
    }

    /// The predictor's weights of the old acceleration: `ũ = u + Δt v + p_u a`,
    /// `ṽ = v + p_v a`, returned as `(p_u, p_v) = ((½ − β) Δt², (1 − γ) Δt)`.
    pub fn predictor(&self, dt: f64) -> (f64, f64) {
        ((0.5 - self.beta) * dt * dt, (1.0 - self.gamma) * dt)
    }

    /// `true` when β < γ/2: the scheme is then only conditionally stable.
    pub fn conditionally_stable(&self) -> bool {
        self.beta < self.gamma / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_family_in_one_form() {
        // HHT is generalised-α with α_m = 0; generalised-α at ρ∞ = 1 is the trapezoidal rule.
        let h = ImplicitScheme::hht(-0.1);
        assert_eq!((h.alpha_m, h.alpha_f), (0.0, 0.1));
        assert!((h.beta - 1.21 / 4.0).abs() < 1e-15 && (h.gamma - 0.6).abs() < 1e-15);
        let g = ImplicitScheme::generalised_alpha(1.0);
        assert!((g.alpha_m - 0.5).abs() < 1e-15 && (g.alpha_f - 0.5).abs() < 1e-15);
        assert!((g.beta - 0.25).abs() < 1e-15 && (g.gamma - 0.5).abs() < 1e-15);
        // Chung & Hulbert's second-order condition γ = ½ − α_m + α_f holds for every ρ∞.
        for rho in [0.0, 0.3, 0.8] {
            let s = ImplicitScheme::generalised_alpha(rho);
            assert!((s.gamma - (0.5 - s.alpha_m + s.alpha_f)).abs() < 1e-15);
        }
    }
}
