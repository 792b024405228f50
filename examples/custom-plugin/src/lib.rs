//! A btcs plugin written outside the engine crates: an Euler–Bernoulli beam with a *lumped*
//! (diagonal) mass matrix.
//!
//! This crate shows the whole recipe for extending btcs. It depends on `btcs-model` only,
//! implements the [`BeamElement`] extension point, and registers itself with
//! [`btcs_model::register_plugin!`]; a scenario then selects it with
//! `element = { type = "lumped-mass-euler-bernoulli", … }`. The only other step is to link the
//! crate into the program that reads scenarios (the `btcs` binary lists its plugin crates in
//! `crates/btcs-cli/src/plugins.rs`).
//!
//! The mass is lumped by the HRZ rule (Hinton, Rock & Zienkiewicz 1976): the diagonal of the
//! consistent matrix scaled so that the translational terms add up to the element mass,
//! which gives `m le / 2` per node and a rotary inertia `m le³ / 78`. Lumped mass lowers the
//! natural frequencies slightly, where consistent mass raises them; the two bracket the exact
//! values, which the tests use.

#![forbid(unsafe_code)]

use btcs_model::element::{ElementMatrix, euler_bernoulli_stiffness};
use btcs_model::error::{Issue, KeyPath, require_positive};
use btcs_model::registry::kind;
use btcs_model::{BeamElement, register_plugin};
use serde::{Deserialize, Serialize};

/// Euler–Bernoulli beam element with HRZ-lumped mass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LumpedMassEulerBernoulli {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Second moment of area I, m⁴.
    pub second_moment: f64,
    /// Mass per unit length m, kg/m.
    pub mass_per_length: f64,
}

#[typetag::serde(name = "lumped-mass-euler-bernoulli")]
impl BeamElement for LumpedMassEulerBernoulli {
    fn stiffness(&self, le: f64) -> ElementMatrix {
        euler_bernoulli_stiffness(self.bending_stiffness(), le)
    }
    fn mass(&self, le: f64) -> ElementMatrix {
        let m = self.mass_per_length;
        let (t, r) = (m * le / 2.0, m * le.powi(3) / 78.0);
        [[t, 0.0, 0.0, 0.0], [0.0, r, 0.0, 0.0], [0.0, 0.0, t, 0.0], [0.0, 0.0, 0.0, r]]
    }
    fn mass_per_length(&self) -> f64 {
        self.mass_per_length
    }
    fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.second_moment
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("youngs_modulus"), self.youngs_modulus, "Young's modulus");
        require_positive(&mut v, path.key("second_moment"), self.second_moment, "second moment of area");
        require_positive(&mut v, path.key("mass_per_length"), self.mass_per_length, "mass per length");
        v
    }
}

register_plugin! {
    kind: kind::BEAM_ELEMENT,
    name: "lumped-mass-euler-bernoulli",
    ty: LumpedMassEulerBernoulli,
    summary: "Euler–Bernoulli beam with HRZ-lumped (diagonal) mass — example of an external plugin crate",
    example: r#"{ type = "lumped-mass-euler-bernoulli", youngs_modulus = 2.1e11, second_moment = 3.055e-5, mass_per_length = 60.21 }"#,
}

/// Call from a binary to make sure the linker keeps this crate (and its registration).
pub fn link() {}
