//! Vehicles with their own degrees of freedom: the extension point, its assembled matrices,
//! the vehicles of the engine, and the scenario's vehicle and contact sections.
//!
//! A vehicle contributes a small dense block of mass, damping and stiffness (its bodies and
//! suspensions, constant) and a list of wheels. Each wheel's DOF meets the rail at
//! `x_w(t) = start + v t − offset` through a contact law `P(δ)` of the penetration
//! `δ = w_rail(x_w) + r(x_w) − w_wheel` (m, r the irregularity, positive up), acting as a
//! pseudo-force in the time step (the contact point moves, so it stays out of the factorised
//! matrix). Equations and parameter sources: `docs/vehicles.md`.

//!
//! | file | what |
//! |---|---|
//! | `point.rs` | a moving mass and a quarter car (sprung mass) |
//! | `car.rs` | the 10-DOF car |
//! | `articulated.rs` | articulated trainsets (Jacobs bogies) |
//!
//! The contact laws are in [`crate::contact_law`], the irregularities in
//! [`crate::irregularity`]; both are re-exported here, where they were before.

use std::fmt::Debug;

use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath};

mod articulated;
mod car;
mod point;

pub use crate::contact_law::{BilateralSpring, ContactLaw, Hertz, LinearisedHertz, Permanent};
pub use crate::irregularity::{
    Dip, Harmonic, Irregularity, MeasuredProfile, RandomProfile, Smooth, Spectrum,
};
pub use articulated::Articulated;
pub use car::Car;
pub use point::{MovingMass, SprungMass};

/// Registry kinds of this module.
pub mod kinds {
    /// Vehicles ([`super::Vehicle`]).
    pub const VEHICLE: &str = "vehicle";
    /// Wheel–rail contact laws ([`super::ContactLaw`]).
    pub const CONTACT_LAW: &str = "contact-law";
    /// Track irregularities ([`super::Irregularity`]).
    pub const IRREGULARITY: &str = "irregularity";
}

/// A vehicle's assembled description, in its local DOF order.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleMatrices {
    /// Number of DOFs.
    pub n: usize,
    /// Mass matrix, row-major n × n (kg, kg m²).
    pub mass: Vec<f64>,
    /// Damping matrix, row-major.
    pub damping: Vec<f64>,
    /// Stiffness matrix, row-major.
    pub stiffness: Vec<f64>,
    /// `true` for vertical translations (they carry weight), `false` for rotations.
    pub vertical: Vec<bool>,
    /// DOF names (`body.bounce`, `wheel1`, …).
    pub names: Vec<String>,
    /// Wheels: `(local DOF, distance behind the leading wheel, m)`.
    pub wheels: Vec<(usize, f64)>,
    /// Recorded body points: `(point, [(local DOF, weight)])`, vertical acceleration
    /// `Σ weight · q̈` (e.g. the car body at its centre and over each bogie); each becomes
    /// the channel `<vehicle>.<point.suffix()>`.
    pub body_points: Vec<(crate::response::BodyPoint, Vec<(usize, f64)>)>,
}

impl VehicleMatrices {
    /// Multiplies every mass, damping and stiffness by `factor` (frequencies unchanged).
    pub fn scale(&mut self, factor: f64) {
        for m in [&mut self.mass, &mut self.damping, &mut self.stiffness] {
            m.iter_mut().for_each(|x| *x *= factor);
        }
    }

    /// Adds Rayleigh damping `a₀ M + a₁ K` of the vehicle's bodies and suspensions to its
    /// damping matrix.
    pub fn add_rayleigh(&mut self, c: crate::rayleigh::Coefficients) {
        for ((d, m), k) in self.damping.iter_mut().zip(&self.mass).zip(&self.stiffness) {
            *d += c.mass * m + c.stiffness * k;
        }
    }

    fn new(n: usize) -> Self {
        Self {
            n,
            mass: vec![0.0; n * n],
            damping: vec![0.0; n * n],
            stiffness: vec![0.0; n * n],
            vertical: vec![true; n],
            names: vec![String::new(); n],
            wheels: vec![],
            body_points: vec![],
        }
    }

    /// Adds a spring–dashpot whose elongation is `Σ bᵢ qᵢ`.
    fn add_link(&mut self, b: &[(usize, f64)], k: f64, c: f64) {
        for &(i, bi) in b {
            for &(j, bj) in b {
                self.stiffness[i * self.n + j] += k * bi * bj;
                self.damping[i * self.n + j] += c * bi * bj;
            }
        }
    }

    /// Total weight carried by the wheels, N, for gravity `g`.
    pub fn weight(&self, g: f64) -> f64 {
        (0..self.n).filter(|&i| self.vertical[i]).map(|i| g * self.mass[i * self.n + i]).sum()
    }
}

/// A vehicle (an extension point).
#[typetag::serde(tag = "type")]
pub trait Vehicle: Debug + DynClone + Send + Sync {
    /// Its matrices and wheels.
    fn matrices(&self) -> VehicleMatrices;
    /// Semantic checks; `path` points at the vehicle's table.
    fn validate(&self, path: &KeyPath) -> Vec<Issue>;
    /// `true` when the parameters are whole-vehicle values that [`Vehicle::matrices`] halves
    /// for one rail (the 10-DOF car); a whole-track model ([`crate::share::Share`]) then
    /// doubles them back. Default `false`: the parameters are applied as written.
    fn halves_for_one_rail(&self) -> bool {
        false
    }
}

dyn_clone::clone_trait_object!(Vehicle);
crate::plugin_slot_schema!(crate::vehicle::Vehicle, kinds::VEHICLE, "Vehicle");

/// A vehicle in a scenario: which one, where its leading wheel starts, which beam it runs on.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Name for output columns (`<name>.wheel1.contact`); default `vehicle<i>` (1-based).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The vehicle model.
    pub vehicle: Box<dyn Vehicle>,
    /// x of the leading wheel at t = 0, m; it moves at the scenario speed.
    #[serde(default)]
    pub start: f64,
    /// Beam the wheels run on; default the first beam (`rail` with a track).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam: Option<String>,
    /// A constant vertical force on the vehicle besides its weight, N (positive up:
    /// `-2.0e4` adds 20 kN to its load), distributed over its bodies like the weight (in
    /// proportion to each vertical DOF's mass). Applied as written, whatever the `share`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub force: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Wheel–rail contact settings.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Contact law; default Hertz with R = 0.43 m.
    #[serde(default = "default_law")]
    pub law: Box<dyn ContactLaw>,
    /// Rail-top irregularity; default none.
    #[serde(default = "default_irregularity")]
    pub irregularity: Box<dyn Irregularity>,
}

fn default_law() -> Box<dyn ContactLaw> {
    Box::new(Hertz { constant: None, wheel_radius: crate::contact_law::default_radius() })
}

fn default_irregularity() -> Box<dyn Irregularity> {
    Box::new(Smooth {})
}

impl Default for ContactSpec {
    fn default() -> Self {
        Self { law: default_law(), irregularity: default_irregularity() }
    }
}
