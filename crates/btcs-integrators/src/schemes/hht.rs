//! Hilber–Hughes–Taylor α (Hilber, Hughes & Taylor 1977): `α_m = 0`, `α_f = −α`.

use btcs_model::error::{Issue, KeyPath};
use btcs_model::register_plugin;
use btcs_model::registry::kind;
use serde::{Deserialize, Serialize};

use crate::error::IntegrationError;
use crate::implicit;
use crate::scheme::ImplicitScheme;
use crate::stepper::{Integrator, StepOptions, Stepper};
use crate::system::{SecondOrderSystem, State};

/// HHT-α scheme parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HhtAlpha {
    /// α ∈ [−1/3, 0], dimensionless; more negative damps high frequencies more. Default −0.05.
    /// β = (1 − α)²/4 and γ = ½ − α follow (second-order accurate, unconditionally stable).
    #[serde(default = "default_alpha")]
    pub alpha: f64,
}

fn default_alpha() -> f64 {
    -0.05
}

#[typetag::serde(name = "hht-alpha")]
impl Integrator for HhtAlpha {
    fn label(&self) -> String {
        format!("hht-alpha(alpha={})", self.alpha)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let a = self.alpha;
        if a.is_finite() && (-1.0 / 3.0..=0.0).contains(&a) {
            vec![]
        } else {
            vec![Issue::new(path.key("alpha"), format!("α must lie in [−1/3, 0], got {a}"))]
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
        implicit::prepare(system, dt, t0, initial, ImplicitScheme::hht(self.alpha), options)
    }
}

register_plugin! {
    kind: kind::INTEGRATOR,
    name: "hht-alpha",
    ty: HhtAlpha,
    summary: "Hilber–Hughes–Taylor α: second order, unconditionally stable, damps high frequencies",
    example: r#"{ type = "hht-alpha", alpha = -0.1 }"#,
}
