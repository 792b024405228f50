//! Foundation laws: the force a resilient layer (rail pad, ballast, subgrade, a smeared rail
//! bed) transmits as a function of its compression.
//!
//! Sign convention. For a layer between an *upper* body (the rail, a sleeper) and a *lower*
//! one (a sleeper, the ballast, the ground, the bridge deck) the **closure** is
//! `δ = w_lower − w_upper` (m): positive when the layer is compressed, i.e. the upper body has
//! moved down towards the lower one. The **reaction** `r` (N for a discrete support, N/m for a
//! distributed bed) is positive in compression: it pushes the upper body up and the lower body
//! down. This `r` is the reference paper's (Poliakov) "rail-bed load" `U`.
//!
//! Every law has a linear *reference* `(k₀, c₀)` that is assembled into K and C; the time
//! stepper treats only the deviation `r − (k₀δ + c₀δ̇)` as a pseudo-force, so a linear law
//! costs nothing extra and a nonlinear one never forces a refactorisation while it stays on
//! its reference branch. The multiplier `γ` (the controlling function γ(x)) scales stiffness
//! only, never damping or friction.
//!
//! A law describes **one support** (N/m, N·s/m, N). A distributed bed uses the same law with a
//! weight `length / δ(x)` per integration point (δ the sleeper spacing), which assumes that
//! the reaction is proportional to the law's parameters — true of every law here, and a
//! requirement for laws used in a continuous bed. Equations: `docs/foundation-laws.md`.

use std::fmt::Debug;

use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_non_negative, require_positive};
use crate::register_plugin;

use crate::registry::kind::FOUNDATION_LAW;

/// A law's reaction and its tangents at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reaction {
    /// Reaction r (N or N/m), positive in compression.
    pub force: f64,
    /// ∂r/∂δ (N/m or N/m²).
    pub stiffness: f64,
    /// ∂r/∂δ̇ (N·s/m or N·s/m²).
    pub damping: f64,
}

/// A region of states where a law's reaction equals its linear reference exactly:
/// `δ ≥ closure_from` and `k₀δ + c₀δ̇ > force_from` (with `(k₀, c₀)` the law's
/// [`FoundationLaw::reference`]). The time stepper's active-set solver tests it inline for the
/// thousands of bed connections far from the wheels, instead of evaluating the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceRegion {
    /// Least closure of the region, m.
    pub closure_from: f64,
    /// The reference force `k₀δ + c₀δ̇` exceeds this in the region, N (`-∞`: no condition).
    pub force_from: f64,
}

/// A foundation law (an extension point; see the module docs).
#[typetag::serde(tag = "type")]
pub trait FoundationLaw: Debug + DynClone + Send + Sync {
    /// Reaction at closure `closure` (m) and closure rate `rate` (m/s), with the stiffness
    /// multiplied by `gamma`.
    fn reaction(&self, closure: f64, rate: f64, gamma: f64) -> Reaction;
    /// Linear reference `(k₀, c₀)` assembled into K and C (normally the compression branch).
    fn reference(&self, gamma: f64) -> (f64, f64);
    /// `true` when `reaction` equals the reference everywhere (no pseudo-force needed).
    fn is_linear(&self) -> bool {
        false
    }
    /// A region where `reaction` equals the reference exactly (force and tangents), if the
    /// law knows one; `None` (the default) makes the solver evaluate the law at every state.
    /// Claiming a region the law does not honour would hide its departures from the solver:
    /// `tests/foundation_regions.rs` checks every bundled law's claim.
    fn reference_region(&self, _gamma: f64) -> Option<ReferenceRegion> {
        None
    }
    /// Power dissipated (W per support) at this state; default `c_t δ̇²` from the damping
    /// tangent, exact for viscous laws.
    fn dissipation(&self, closure: f64, rate: f64, gamma: f64) -> f64 {
        self.reaction(closure, rate, gamma).damping * rate * rate
    }
    /// Semantic checks; `path` points at the law's table.
    fn validate(&self, path: &KeyPath) -> Vec<Issue>;
}

dyn_clone::clone_trait_object!(FoundationLaw);
crate::plugin_slot_schema!(crate::foundation::FoundationLaw, FOUNDATION_LAW, "FoundationLaw");

fn check_kc(v: &mut Vec<Issue>, path: &KeyPath, k: f64, c: f64) {
    require_positive(v, path.key("stiffness"), k, "stiffness");
    require_non_negative(v, path.key("damping"), c, "damping");
}

/// Linear spring and dashpot in parallel, acting in tension and compression alike.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KelvinVoigt {
    /// Stiffness k, N/m per support.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub stiffness: f64,
    /// Viscous damping c, N·s/m per support.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub damping: f64,
}

#[typetag::serde(name = "kelvin-voigt")]
impl FoundationLaw for KelvinVoigt {
    fn reaction(&self, d: f64, rate: f64, gamma: f64) -> Reaction {
        let k = gamma * self.stiffness;
        Reaction { force: k * d + self.damping * rate, stiffness: k, damping: self.damping }
    }
    fn reference(&self, gamma: f64) -> (f64, f64) {
        (gamma * self.stiffness, self.damping)
    }
    fn is_linear(&self) -> bool {
        true
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        check_kc(&mut v, path, self.stiffness, self.damping);
        v
    }
}

register_plugin! {
    kind: FOUNDATION_LAW,
    name: "kelvin-voigt",
    ty: KelvinVoigt,
    summary: "linear spring and dashpot, r = γkδ + cδ̇, in tension and compression",
    example: r#"{ type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }"#,
}

/// Compression only: the layer transmits no tension (the body above lifts off).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Tensionless {
    /// Compression stiffness k, N/m per support.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub stiffness: f64,
    /// Viscous damping c while in contact, N·s/m per support.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub damping: f64,
}

/// Closure over which a contact's damping (and a lifted rail's friction) fades in, m. Without
/// it the reaction would jump by c·δ̇ at the instant of contact, a discontinuity that no
/// iteration can resolve; 1 µm is below the settlement of an unloaded rail seat (≈ 5 µm).
pub const CONTACT_RAMP: f64 = 1e-6;

/// Where [`contact`] is its reference: past the damping's ramp, pushing (at a force of
/// exactly 0 the force agrees, the tangents do not).
const CONTACT_REGION: ReferenceRegion = ReferenceRegion { closure_from: CONTACT_RAMP, force_from: 0.0 };

/// `max(0, kδ + c s(δ) δ̇)` for δ > 0, else 0, `s = min(1, δ/δᵣ)`, with its tangents:
/// contact that never pulls and whose reaction is continuous at δ = 0.
fn contact(k: f64, c: f64, d: f64, rate: f64) -> Reaction {
    if d <= 0.0 {
        return Reaction { force: 0.0, stiffness: 0.0, damping: 0.0 };
    }
    let (s, ds) = if d < CONTACT_RAMP { (d / CONTACT_RAMP, 1.0 / CONTACT_RAMP) } else { (1.0, 0.0) };
    let r = k * d + c * s * rate;
    if r > 0.0 {
        Reaction { force: r, stiffness: k + c * ds * rate, damping: c * s }
    } else {
        Reaction { force: 0.0, stiffness: 0.0, damping: 0.0 }
    }
}

#[typetag::serde(name = "tensionless")]
impl FoundationLaw for Tensionless {
    fn reaction(&self, d: f64, rate: f64, gamma: f64) -> Reaction {
        contact(gamma * self.stiffness, self.damping, d, rate)
    }
    fn reference(&self, gamma: f64) -> (f64, f64) {
        (gamma * self.stiffness, self.damping)
    }
    fn reference_region(&self, _gamma: f64) -> Option<ReferenceRegion> {
        Some(CONTACT_REGION)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        check_kc(&mut v, path, self.stiffness, self.damping);
        v
    }
}

register_plugin! {
    kind: FOUNDATION_LAW,
    name: "tensionless",
    ty: Tensionless,
    summary: "compression only: r = max(0, γkδ + cδ̇) while δ > 0, else 0 (lift-off)",
    example: r#"{ type = "tensionless", stiffness = 1.3775e8, damping = 5.88e4 }"#,
}

/// The reference paper's (Poliakov) direction-dependent rail bed: compressed, it reacts elastically and
/// viscously; once the rail has risen above its bed (δ ≤ 0), its further *upward* motion
/// (δ̇ < 0) meets only friction, a regularised Coulomb force `F tanh(δ̇ / v₀)` whose
/// magnitude never exceeds `F`, while its motion back down meets nothing until contact. Both
/// the contact damping and the friction fade in over 1 µm ([`CONTACT_RAMP`]) so the
/// reaction is continuous.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DirectionDependent {
    /// Compression stiffness k, N/m per support.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub stiffness: f64,
    /// Viscous damping c while compressed, N·s/m per support.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub damping: f64,
    /// Friction limit F resisting the motion of a lifted rail, N per support.
    #[schemars(extend("minimum" = 0))]
    pub friction: f64,
    /// Regularisation velocity v₀ of the Coulomb law, m/s (default 0.01): the friction force
    /// reaches 76 % of F at |δ̇| = v₀.
    #[serde(default = "default_v0")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub regularisation_velocity: f64,
}

fn default_v0() -> f64 {
    0.01
}

#[typetag::serde(name = "direction-dependent")]
impl FoundationLaw for DirectionDependent {
    fn reaction(&self, d: f64, rate: f64, gamma: f64) -> Reaction {
        if d > 0.0 {
            contact(gamma * self.stiffness, self.damping, d, rate)
        } else if rate < 0.0 {
            let t = (rate / self.regularisation_velocity).tanh();
            let (m, dm) =
                if -d < CONTACT_RAMP { (-d / CONTACT_RAMP, -1.0 / CONTACT_RAMP) } else { (1.0, 0.0) };
            Reaction {
                force: self.friction * t * m,
                stiffness: self.friction * t * dm,
                damping: self.friction * (1.0 - t * t) / self.regularisation_velocity * m,
            }
        } else {
            Reaction { force: 0.0, stiffness: 0.0, damping: 0.0 }
        }
    }
    fn reference(&self, gamma: f64) -> (f64, f64) {
        (gamma * self.stiffness, self.damping)
    }
    fn reference_region(&self, _gamma: f64) -> Option<ReferenceRegion> {
        Some(CONTACT_REGION)
    }
    fn dissipation(&self, d: f64, rate: f64, gamma: f64) -> f64 {
        if d > 0.0 {
            contact(gamma * self.stiffness, self.damping, d, rate).damping * rate * rate
        } else {
            // Friction power: the reaction times the closure rate (never negative).
            self.reaction(d, rate, gamma).force * rate
        }
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        check_kc(&mut v, path, self.stiffness, self.damping);
        require_non_negative(&mut v, path.key("friction"), self.friction, "friction limit");
        require_positive(
            &mut v,
            path.key("regularisation_velocity"),
            self.regularisation_velocity,
            "regularisation velocity",
        );
        v
    }
}

register_plugin! {
    kind: FOUNDATION_LAW,
    name: "direction-dependent",
    ty: DirectionDependent,
    summary: "the reference paper's rail bed: elastic-viscous when compressed, only friction F·tanh(δ̇/v₀) once the rail has risen off it",
    example: r#"{ type = "direction-dependent", stiffness = 6.5e7, damping = 7.5e4, friction = 5.0e3 }"#,
}

/// Different stiffness in compression and in tension (e.g. a clip that holds the rail down
/// more softly than the pad carries it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Bilinear {
    /// Stiffness in compression (δ > 0), N/m per support.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub compression_stiffness: f64,
    /// Stiffness in tension (δ < 0), N/m per support.
    #[schemars(extend("minimum" = 0))]
    pub tension_stiffness: f64,
    /// Viscous damping c, N·s/m per support.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub damping: f64,
}

#[typetag::serde(name = "bilinear")]
impl FoundationLaw for Bilinear {
    fn reaction(&self, d: f64, rate: f64, gamma: f64) -> Reaction {
        let k = gamma * if d > 0.0 { self.compression_stiffness } else { self.tension_stiffness };
        Reaction { force: k * d + self.damping * rate, stiffness: k, damping: self.damping }
    }
    fn reference(&self, gamma: f64) -> (f64, f64) {
        (gamma * self.compression_stiffness, self.damping)
    }
    fn reference_region(&self, _gamma: f64) -> Option<ReferenceRegion> {
        // δ > 0 in the law; at δ = 0 both branches give the same force (cδ̇).
        Some(ReferenceRegion { closure_from: f64::MIN_POSITIVE, force_from: f64::NEG_INFINITY })
    }
    fn is_linear(&self) -> bool {
        self.compression_stiffness == self.tension_stiffness
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(
            &mut v,
            path.key("compression_stiffness"),
            self.compression_stiffness,
            "compression stiffness",
        );
        require_non_negative(
            &mut v,
            path.key("tension_stiffness"),
            self.tension_stiffness,
            "tension stiffness",
        );
        require_non_negative(&mut v, path.key("damping"), self.damping, "damping");
        v
    }
}

register_plugin! {
    kind: FOUNDATION_LAW,
    name: "bilinear",
    ty: Bilinear,
    summary: "different stiffness in compression and tension, r = γk±δ + cδ̇",
    example: r#"{ type = "bilinear", compression_stiffness = 6.5e7, tension_stiffness = 1.0e7, damping = 7.5e4 }"#,
}
