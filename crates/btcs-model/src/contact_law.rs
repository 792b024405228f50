//! Wheel–rail contact laws: the force P(δ) of the penetration (docs/vehicles.md).

use std::fmt::Debug;

use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_positive};
use crate::register_plugin;

use crate::vehicle::kinds;

/// A wheel–rail contact law (an extension point): force `P ≥ 0` (N, compression) from the
/// penetration `δ` (m, positive when the wheel presses into the rail).
#[typetag::serde(tag = "type")]
pub trait ContactLaw: Debug + DynClone + Send + Sync {
    /// `(P, dP/dδ)` at penetration `δ`.
    fn force(&self, penetration: f64) -> (f64, f64);
    /// A stiffness for the static start at the nominal wheel load `load` (N).
    fn nominal_stiffness(&self, load: f64) -> f64;
    /// Semantic checks.
    fn validate(&self, path: &KeyPath) -> Vec<Issue>;
    /// `true` for a *permanent* contact: the wheel is held on the rail (a constraint, not a
    /// spring) and [`force`](Self::force) is not used. Default: `false`.
    fn is_permanent(&self) -> bool {
        false
    }
}

dyn_clone::clone_trait_object!(ContactLaw);
crate::plugin_slot_schema!(crate::contact_law::ContactLaw, kinds::CONTACT_LAW, "ContactLaw");

/// Hertz's unilateral contact, `P = (δ/G)^{3/2}` for δ > 0, exactly 0 otherwise (lift-off).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Hertz {
    /// Contact constant G, m/N^(2/3); default from the wheel radius, 4.57e-8 R^−0.149 (conical
    /// tread).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constant: Option<f64>,
    /// Wheel radius R, m (default 0.43).
    #[serde(default = "default_radius")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wheel_radius: f64,
}

pub(crate) fn default_radius() -> f64 {
    0.43
}

impl Hertz {
    /// G, m/N^(2/3).
    pub fn g(&self) -> f64 {
        self.constant.unwrap_or(4.57e-8 * self.wheel_radius.powf(-0.149))
    }
}

#[typetag::serde(name = "hertz")]
impl ContactLaw for Hertz {
    fn force(&self, d: f64) -> (f64, f64) {
        if d > 0.0 {
            // G once: it is a power of the radius, and this runs for every wheel in every
            // Newton iteration.
            let g = self.g();
            let s = (d / g).sqrt();
            (s * s * s, 1.5 * s / g)
        } else {
            (0.0, 0.0)
        }
    }
    fn nominal_stiffness(&self, load: f64) -> f64 {
        1.5 * load.max(1.0).powf(1.0 / 3.0) / self.g()
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if let Some(g) = self.constant {
            require_positive(&mut v, path.key("constant"), g, "Hertz constant G");
        }
        require_positive(&mut v, path.key("wheel_radius"), self.wheel_radius, "wheel radius (m)");
        v
    }
}

register_plugin! {
    kind: kinds::CONTACT_LAW,
    name: "hertz",
    ty: Hertz,
    summary: "unilateral Hertz contact P = (δ/G)^1.5, zero when the wheel lifts off",
    example: r#"{ type = "hertz", wheel_radius = 0.43 }"#,
}

/// Linearised Hertz: a unilateral linear spring (P = kδ for δ > 0, else 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinearisedHertz {
    /// Contact stiffness k, N/m (1.19e9 is Hertz at 70 kN for R = 0.43 m).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub stiffness: f64,
}

#[typetag::serde(name = "linearised-hertz")]
impl ContactLaw for LinearisedHertz {
    fn force(&self, d: f64) -> (f64, f64) {
        if d > 0.0 { (self.stiffness * d, self.stiffness) } else { (0.0, 0.0) }
    }
    fn nominal_stiffness(&self, _load: f64) -> f64 {
        self.stiffness
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("stiffness"), self.stiffness, "contact stiffness (N/m)");
        v
    }
}

register_plugin! {
    kind: kinds::CONTACT_LAW,
    name: "linearised-hertz",
    ty: LinearisedHertz,
    summary: "unilateral linear contact spring P = kδ for δ > 0 (lift-off kept)",
    example: r#"{ type = "linearised-hertz", stiffness = 1.19e9 }"#,
}

/// Bilateral linear spring: the wheel never leaves the rail (verification cases).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BilateralSpring {
    /// Stiffness k, N/m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub stiffness: f64,
}

#[typetag::serde(name = "bilateral")]
impl ContactLaw for BilateralSpring {
    fn force(&self, d: f64) -> (f64, f64) {
        (self.stiffness * d, self.stiffness)
    }
    fn nominal_stiffness(&self, _load: f64) -> f64 {
        self.stiffness
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("stiffness"), self.stiffness, "contact stiffness (N/m)");
        v
    }
}

register_plugin! {
    kind: kinds::CONTACT_LAW,
    name: "bilateral",
    ty: BilateralSpring,
    summary: "bilateral linear spring P = kδ (the wheel never lifts off; verification)",
    example: r#"{ type = "bilateral", stiffness = 1.0e10 }"#,
}

/// Permanent linear contact: the wheel is held on the rail top, `u_wheel = N·u_rail + r(x)`,
/// the formulation of TTB-2D and of many vehicle–bridge papers. A constraint enforced by a
/// Lagrange multiplier — the contact force, which may pull (negative): the wheel never lifts
/// off — so the wheel's inertia and the primary suspension act on the rail through the shape
/// functions with their convective terms `2v N′ u̇` and `v² N″ u` (docs/vehicles.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Permanent {}

#[typetag::serde(name = "permanent")]
impl ContactLaw for Permanent {
    /// Not a force law: the contact force is the constraint's multiplier.
    fn force(&self, _penetration: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn nominal_stiffness(&self, _load: f64) -> f64 {
        0.0
    }
    fn validate(&self, _path: &KeyPath) -> Vec<Issue> {
        Vec::new()
    }
    fn is_permanent(&self) -> bool {
        true
    }
}

register_plugin! {
    kind: kinds::CONTACT_LAW,
    name: "permanent",
    ty: Permanent,
    summary: "permanent linear contact: the wheel held on rail + irregularity (a constraint; the force may pull)",
    example: r#"{ type = "permanent" }"#,
}
