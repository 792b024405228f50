//! The generalised-α method (Chung & Hulbert 1993), set by its spectral radius ρ∞ at
//! ωΔt → ∞: second-order accurate, unconditionally stable, with the least low-frequency
//! damping for a given high-frequency damping of the family.

use btcs_model::error::{Issue, KeyPath};
use btcs_model::register_plugin;
use btcs_model::registry::kind;
use serde::{Deserialize, Serialize};

use crate::error::IntegrationError;
use crate::implicit;
use crate::scheme::ImplicitScheme;
use crate::stepper::{Integrator, StepOptions, Stepper};
use crate::system::{SecondOrderSystem, State};

/// Generalised-α parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GeneralisedAlpha {
    /// Spectral radius ρ∞ ∈ [0, 1] at ωΔt → ∞, dimensionless (default 0.9): 1 conserves
    /// energy (the trapezoidal rule), 0 annihilates the highest modes in one step.
    #[serde(default = "default_rho")]
    #[schemars(extend("minimum" = 0, "maximum" = 1))]
    pub rho_inf: f64,
}

fn default_rho() -> f64 {
    0.9
}

impl GeneralisedAlpha {
    /// The scheme's coefficients.
    pub fn scheme(&self) -> ImplicitScheme {
        ImplicitScheme::generalised_alpha(self.rho_inf)
    }
}

#[typetag::serde(name = "generalised-alpha")]
impl Integrator for GeneralisedAlpha {
    fn label(&self) -> String {
        format!("generalised-alpha(rho_inf={})", self.rho_inf)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let r = self.rho_inf;
        if r.is_finite() && (0.0..=1.0).contains(&r) {
            vec![]
        } else {
            vec![Issue::new(path.key("rho_inf"), format!("ρ∞ must lie in [0, 1], got {r}"))]
        }
    }
    fn prepare<'s>(
        &self,
        system: &'s dyn SecondOrderSystem,
        dt: f64,
        t0: f64,
        initial: State,
        options: &StepOptions,
    ) -> Result<Box<dyn Stepper + 's>, IntegrationError> {
        implicit::prepare(system, dt, t0, initial, self.scheme(), options)
    }
}

register_plugin! {
    kind: kind::INTEGRATOR,
    name: "generalised-alpha",
    ty: GeneralisedAlpha,
    summary: "generalised-α (Chung–Hulbert) set by ρ∞: second order, unconditionally stable, controlled high-frequency damping",
    example: r#"{ type = "generalised-alpha", rho_inf = 0.8 }"#,
}
