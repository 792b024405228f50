//! Newmark-β (Newmark 1959): `α_m = α_f = 0`.

use btcs_model::error::{Issue, KeyPath};
use btcs_model::register_plugin;
use btcs_model::registry::kind;
use serde::{Deserialize, Serialize};

use crate::error::IntegrationError;
use crate::implicit;
use crate::scheme::ImplicitScheme;
use crate::stepper::{Integrator, StepOptions, Stepper};
use crate::system::{SecondOrderSystem, State};

/// Newmark-β scheme parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Newmark {
    /// Named variant: `average-acceleration` (β = 1/4, γ = 1/2; unconditionally stable,
    /// no numerical damping) or `linear-acceleration` (β = 1/6, γ = 1/2; stable for
    /// Δt ≤ 0.551 T_min). Overridden by explicit `beta`/`gamma`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<NewmarkVariant>,
    /// β, dimensionless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// γ, dimensionless (γ > ½ adds numerical damping but loses second-order accuracy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
}

/// Named Newmark variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum NewmarkVariant {
    /// Trapezoidal rule: β = 1/4, γ = 1/2.
    AverageAcceleration,
    /// β = 1/6, γ = 1/2.
    LinearAcceleration,
}

impl Newmark {
    /// The average-acceleration (trapezoidal) scheme.
    pub fn average_acceleration() -> Self {
        Self { variant: Some(NewmarkVariant::AverageAcceleration), beta: None, gamma: None }
    }

    /// `(β, γ)` after applying the variant and overrides.
    pub fn coefficients(&self) -> (f64, f64) {
        let (b, g) = match self.variant {
            Some(NewmarkVariant::LinearAcceleration) => (1.0 / 6.0, 0.5),
            _ => (0.25, 0.5),
        };
        (self.beta.unwrap_or(b), self.gamma.unwrap_or(g))
    }
}

#[typetag::serde(name = "newmark")]
impl Integrator for Newmark {
    fn label(&self) -> String {
        let (b, g) = self.coefficients();
        format!("newmark(beta={b}, gamma={g})")
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let (b, g) = self.coefficients();
        let mut v = Vec::new();
        if !(g.is_finite() && g >= 0.5) {
            v.push(Issue::new(
                path.key("gamma"),
                format!("γ must be ≥ 1/2 for a stable, non-amplifying scheme, got {g}"),
            ));
        }
        if !(b.is_finite() && b > 0.0) {
            v.push(Issue::new(
                path.key("beta"),
                format!("β must be > 0 (β = 0 is explicit, not supported), got {b}"),
            ));
        }
        v
    }
    fn prepare<'s>(
        &self,
        system: &'s dyn SecondOrderSystem,
        dt: f64,
        t0: f64,
        initial: State,
        options: &StepOptions,
    ) -> Result<Box<dyn Stepper + 's>, IntegrationError> {
        let (beta, gamma) = self.coefficients();
        implicit::prepare(system, dt, t0, initial, ImplicitScheme::newmark(beta, gamma), options)
    }
}

register_plugin! {
    kind: kind::INTEGRATOR,
    name: "newmark",
    ty: Newmark,
    summary: "Newmark-β (average or linear acceleration, or any β, γ); effective matrix factorised once",
    example: r#"{ type = "newmark", variant = "average-acceleration" }"#,
}
