//! Vehicles with their own degrees of freedom, wheel–rail contact laws and track
//! irregularities.
//!
//! A vehicle contributes a small dense block of mass, damping and stiffness (its bodies and
//! suspensions, constant) and a list of wheels. Each wheel's DOF meets the rail at
//! `x_w(t) = start + v t − offset` through a contact law `P(δ)` of the penetration
//! `δ = w_rail(x_w) + r(x_w) − w_wheel` (m, r the irregularity, positive up), acting as a
//! pseudo-force in the time step (the contact point moves, so it stays out of the factorised
//! matrix). Equations and parameter sources: `docs/vehicles.md`.

use std::fmt::Debug;

use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_non_negative, require_positive};
use crate::register_plugin;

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
    /// Recorded body points: `(name, [(local DOF, weight)])`, vertical acceleration
    /// `Σ weight · q̈` (e.g. the car body at its centre and over each bogie).
    pub body_points: Vec<(String, Vec<(usize, f64)>)>,
}

impl VehicleMatrices {
    /// Multiplies every mass, damping and stiffness by `factor` (frequencies unchanged).
    pub fn scale(&mut self, factor: f64) {
        for m in [&mut self.mass, &mut self.damping, &mut self.stiffness] {
            m.iter_mut().for_each(|x| *x *= factor);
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

/// A single mass rolling on the rail (one wheel, no suspension).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MovingMass {
    /// Mass, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub mass: f64,
}

#[typetag::serde(name = "moving-mass")]
impl Vehicle for MovingMass {
    fn matrices(&self) -> VehicleMatrices {
        let mut v = VehicleMatrices::new(1);
        v.mass[0] = self.mass;
        v.names[0] = "wheel1".into();
        v.wheels = vec![(0, 0.0)];
        v
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("mass"), self.mass, "mass (kg)");
        v
    }
}

register_plugin! {
    kind: kinds::VEHICLE,
    name: "moving-mass",
    ty: MovingMass,
    summary: "a mass rolling on the rail through the contact law (one wheel)",
    example: r#"{ type = "moving-mass", mass = 1800.0 }"#,
}

/// Quarter car: a wheel mass and a body mass joined by a spring and a dashpot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SprungMass {
    /// Body (sprung) mass, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub body_mass: f64,
    /// Wheel (unsprung) mass, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wheel_mass: f64,
    /// Suspension stiffness, N/m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub stiffness: f64,
    /// Suspension damping, N s/m.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub damping: f64,
}

#[typetag::serde(name = "sprung-mass")]
impl Vehicle for SprungMass {
    fn matrices(&self) -> VehicleMatrices {
        let mut v = VehicleMatrices::new(2);
        v.mass[0] = self.body_mass;
        v.mass[3] = self.wheel_mass;
        v.names = vec!["body.bounce".into(), "wheel1".into()];
        v.body_points = vec![("body.acceleration".into(), vec![(0, 1.0)])];
        v.add_link(&[(0, 1.0), (1, -1.0)], self.stiffness, self.damping);
        v.wheels = vec![(1, 0.0)];
        v
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("body_mass"), self.body_mass, "body mass (kg)");
        require_positive(&mut v, path.key("wheel_mass"), self.wheel_mass, "wheel mass (kg)");
        require_positive(&mut v, path.key("stiffness"), self.stiffness, "stiffness (N/m)");
        require_non_negative(&mut v, path.key("damping"), self.damping, "damping (N s/m)");
        v
    }
}

register_plugin! {
    kind: kinds::VEHICLE,
    name: "sprung-mass",
    ty: SprungMass,
    summary: "quarter car: body and wheel masses, suspension spring and dashpot",
    example: r#"{ type = "sprung-mass", body_mass = 5750.0, wheel_mass = 1.0, stiffness = 1.595e6 }"#,
}

/// The 10-DOF car: body bounce and pitch, two bogies (bounce, pitch), four wheelsets, primary
/// suspension per axle, secondary per bogie. Parameters are **whole-car** values; the model
/// runs on one rail, so half of every mass, inertia, stiffness and damping is applied (the
/// frequencies are those of the whole car, the wheel loads half the axle loads).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Car {
    /// Car-body mass, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub body_mass: f64,
    /// Car-body pitch inertia, kg m².
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub body_pitch_inertia: f64,
    /// Mass of one bogie frame, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub bogie_mass: f64,
    /// Pitch inertia of one bogie, kg m².
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub bogie_pitch_inertia: f64,
    /// Mass of one wheelset, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wheelset_mass: f64,
    /// Primary suspension stiffness per axle, N/m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub primary_stiffness: f64,
    /// Primary suspension damping per axle, N s/m.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub primary_damping: f64,
    /// Secondary suspension stiffness per bogie, N/m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub secondary_stiffness: f64,
    /// Secondary suspension damping per bogie, N s/m.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub secondary_damping: f64,
    /// Distance between the bogie centres, m (2 l_c).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub bogie_distance: f64,
    /// Axle base of a bogie, m (2 l_t).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub axle_base: f64,
}

#[typetag::serde(name = "car")]
impl Vehicle for Car {
    fn matrices(&self) -> VehicleMatrices {
        // DOFs: 0 body z, 1 body φ, 2/3 bogie 1 z/φ, 4/5 bogie 2 z/φ, 6–9 wheelsets.
        // z(a) = z + a φ at a distance a ahead of a body's centre.
        let h = 0.5; // one rail of two
        let mut v = VehicleMatrices::new(10);
        let diag = [
            self.body_mass,
            self.body_pitch_inertia,
            self.bogie_mass,
            self.bogie_pitch_inertia,
            self.bogie_mass,
            self.bogie_pitch_inertia,
            self.wheelset_mass,
            self.wheelset_mass,
            self.wheelset_mass,
            self.wheelset_mass,
        ];
        for (i, m) in diag.iter().enumerate() {
            v.mass[i * 10 + i] = h * m;
        }
        v.vertical = vec![true, false, true, false, true, false, true, true, true, true];
        v.names =
            ["body.bounce", "body.pitch", "bogie1.bounce", "bogie1.pitch", "bogie2.bounce", "bogie2.pitch"]
                .iter()
                .map(|s| s.to_string())
                .chain((1..=4).map(|j| format!("wheel{j}")))
                .collect();
        let (lc, lt) = (0.5 * self.bogie_distance, 0.5 * self.axle_base);
        for (b, a) in [(2usize, lc), (4usize, -lc)] {
            v.add_link(
                &[(0, 1.0), (1, a), (b, -1.0)],
                h * self.secondary_stiffness,
                h * self.secondary_damping,
            );
        }
        let wheels = [(2usize, lt, 6usize), (2, -lt, 7), (4, lt, 8), (4, -lt, 9)];
        for &(b, a, w) in &wheels {
            v.add_link(
                &[(b, 1.0), (b + 1, a), (w, -1.0)],
                h * self.primary_stiffness,
                h * self.primary_damping,
            );
        }
        v.body_points = vec![
            ("body.acceleration".into(), vec![(0, 1.0)]),
            ("body.acceleration.front".into(), vec![(0, 1.0), (1, lc)]),
            ("body.acceleration.rear".into(), vec![(0, 1.0), (1, -lc)]),
        ];
        // Offsets behind the leading wheel (front bogie's front axle at lc + lt).
        v.wheels = vec![(6, 0.0), (7, 2.0 * lt), (8, 2.0 * lc), (9, 2.0 * (lc + lt))];
        v
    }
    fn halves_for_one_rail(&self) -> bool {
        true
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        for (k, x) in [
            ("body_mass", self.body_mass),
            ("body_pitch_inertia", self.body_pitch_inertia),
            ("bogie_mass", self.bogie_mass),
            ("bogie_pitch_inertia", self.bogie_pitch_inertia),
            ("wheelset_mass", self.wheelset_mass),
            ("primary_stiffness", self.primary_stiffness),
            ("secondary_stiffness", self.secondary_stiffness),
            ("bogie_distance", self.bogie_distance),
            ("axle_base", self.axle_base),
        ] {
            require_positive(&mut v, path.key(k), x, k);
        }
        require_non_negative(&mut v, path.key("primary_damping"), self.primary_damping, "primary damping");
        require_non_negative(
            &mut v,
            path.key("secondary_damping"),
            self.secondary_damping,
            "secondary damping",
        );
        if self.axle_base >= self.bogie_distance {
            v.push(Issue::new(
                path.key("axle_base"),
                "the axle base must be shorter than the bogie distance",
            ));
        }
        v
    }
}

register_plugin! {
    kind: kinds::VEHICLE,
    name: "car",
    ty: Car,
    summary: "10-DOF car: body and two bogies (bounce, pitch), four wheelsets, primary and secondary suspension",
    example: r#"{ type = "car", body_mass = 47800.0, body_pitch_inertia = 1.958e6, bogie_mass = 3500.0, bogie_pitch_inertia = 1715.0, wheelset_mass = 1800.0, primary_stiffness = 2.4e6, primary_damping = 2.0e4, secondary_stiffness = 0.7e6, secondary_damping = 4.0e4, bogie_distance = 17.375, axle_base = 2.5 }"#,
}

/// An articulated trainset: `bodies` car bodies on `bodies + 1` bogies, each intermediate
/// bogie shared by the adjacent ends of two bodies (Jacobs bogies, as on TGV or Talgo-type
/// sets). Parameters are whole-vehicle values as for [`Car`] and the model runs on one rail,
/// so half of every mass, inertia, stiffness and damping is applied.
///
/// Body k (from the front) rests at its front end on bogie k and at its rear end on bogie
/// k + 1, a distance `bogie_distance` apart. An end bogie carries one body end through its
/// whole secondary suspension; a shared bogie carries two, each through half of it, so every
/// bogie's secondary stiffness is `secondary_stiffness`. The bodies' articulation is a
/// vertical spring–dashpot between adjacent body ends (`coupling_stiffness`, default 0: the
/// bodies interact only through the shared bogie); a stiff coupling approaches a hinge.
/// With one body this is exactly [`Car`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Articulated {
    /// Number of car bodies (≥ 1).
    #[schemars(extend("minimum" = 1))]
    pub bodies: usize,
    /// Mass of one car body, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub body_mass: f64,
    /// Pitch inertia of one car body, kg m².
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub body_pitch_inertia: f64,
    /// Mass of one bogie frame, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub bogie_mass: f64,
    /// Pitch inertia of one bogie, kg m².
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub bogie_pitch_inertia: f64,
    /// Mass of one wheelset, kg.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wheelset_mass: f64,
    /// Primary suspension stiffness per axle, N/m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub primary_stiffness: f64,
    /// Primary suspension damping per axle, N s/m.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub primary_damping: f64,
    /// Secondary suspension stiffness per bogie, N/m (split between the two body ends on a
    /// shared bogie).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub secondary_stiffness: f64,
    /// Secondary suspension damping per bogie, N s/m.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub secondary_damping: f64,
    /// Vertical stiffness between adjacent body ends, N/m (default 0).
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub coupling_stiffness: f64,
    /// Vertical damping between adjacent body ends, N s/m (default 0).
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub coupling_damping: f64,
    /// Distance between the two bogies under one body, m (2 l_c).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub bogie_distance: f64,
    /// Axle base of a bogie, m (2 l_t).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub axle_base: f64,
}

impl Articulated {
    /// Local DOF of body k's bounce (pitch is the next one).
    fn body(k: usize) -> usize {
        2 * k
    }
    /// Local DOF of bogie b's bounce (pitch is the next one).
    fn bogie(&self, b: usize) -> usize {
        2 * self.bodies + 2 * b
    }
    /// Local DOF of axle `a` (0 front, 1 rear) of bogie b.
    fn wheelset(&self, b: usize, a: usize) -> usize {
        2 * self.bodies + 2 * (self.bodies + 1) + 2 * b + a
    }
}

#[typetag::serde(name = "articulated")]
impl Vehicle for Articulated {
    fn matrices(&self) -> VehicleMatrices {
        let h = 0.5; // one rail of two
        let (nb, nt) = (self.bodies, self.bodies + 1);
        let n = 2 * nb + 2 * nt + 2 * nt;
        let mut v = VehicleMatrices::new(n);
        let (lc, lt) = (0.5 * self.bogie_distance, 0.5 * self.axle_base);
        let single = nb == 1;
        for k in 0..nb {
            let (z, p) = (Self::body(k), Self::body(k) + 1);
            v.mass[z * n + z] = h * self.body_mass;
            v.mass[p * n + p] = h * self.body_pitch_inertia;
            v.vertical[p] = false;
            let tag = if single { "body".to_string() } else { format!("body{}", k + 1) };
            v.names[z] = format!("{tag}.bounce");
            v.names[p] = format!("{tag}.pitch");
            v.body_points.extend([
                (format!("{tag}.acceleration"), vec![(z, 1.0)]),
                (format!("{tag}.acceleration.front"), vec![(z, 1.0), (p, lc)]),
                (format!("{tag}.acceleration.rear"), vec![(z, 1.0), (p, -lc)]),
            ]);
            // Front end on bogie k, rear end on bogie k + 1; a shared bogie gives each end half.
            for (b, a) in [(k, lc), (k + 1, -lc)] {
                let share = if b == 0 || b == nb { 1.0 } else { 0.5 };
                v.add_link(
                    &[(z, 1.0), (p, a), (self.bogie(b), -1.0)],
                    h * share * self.secondary_stiffness,
                    h * share * self.secondary_damping,
                );
            }
            if k + 1 < nb && (self.coupling_stiffness > 0.0 || self.coupling_damping > 0.0) {
                let (z2, p2) = (Self::body(k + 1), Self::body(k + 1) + 1);
                v.add_link(
                    &[(z, 1.0), (p, -lc), (z2, -1.0), (p2, -lc)],
                    h * self.coupling_stiffness,
                    h * self.coupling_damping,
                );
            }
        }
        for b in 0..nt {
            let (z, p) = (self.bogie(b), self.bogie(b) + 1);
            v.mass[z * n + z] = h * self.bogie_mass;
            v.mass[p * n + p] = h * self.bogie_pitch_inertia;
            v.vertical[p] = false;
            v.names[z] = format!("bogie{}.bounce", b + 1);
            v.names[p] = format!("bogie{}.pitch", b + 1);
            for (a, arm) in [(0usize, lt), (1, -lt)] {
                let w = self.wheelset(b, a);
                v.mass[w * n + w] = h * self.wheelset_mass;
                v.names[w] = format!("wheel{}", 2 * b + a + 1);
                v.add_link(
                    &[(z, 1.0), (p, arm), (w, -1.0)],
                    h * self.primary_stiffness,
                    h * self.primary_damping,
                );
                v.wheels.push((w, b as f64 * self.bogie_distance + a as f64 * self.axle_base));
            }
        }
        v
    }
    fn halves_for_one_rail(&self) -> bool {
        true
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if self.bodies == 0 {
            v.push(Issue::new(path.key("bodies"), "an articulated trainset needs at least one body"));
        }
        for (k, x) in [
            ("body_mass", self.body_mass),
            ("body_pitch_inertia", self.body_pitch_inertia),
            ("bogie_mass", self.bogie_mass),
            ("bogie_pitch_inertia", self.bogie_pitch_inertia),
            ("wheelset_mass", self.wheelset_mass),
            ("primary_stiffness", self.primary_stiffness),
            ("secondary_stiffness", self.secondary_stiffness),
            ("bogie_distance", self.bogie_distance),
            ("axle_base", self.axle_base),
        ] {
            require_positive(&mut v, path.key(k), x, k);
        }
        for (k, x) in [
            ("primary_damping", self.primary_damping),
            ("secondary_damping", self.secondary_damping),
            ("coupling_stiffness", self.coupling_stiffness),
            ("coupling_damping", self.coupling_damping),
        ] {
            require_non_negative(&mut v, path.key(k), x, k);
        }
        if self.axle_base >= self.bogie_distance {
            v.push(Issue::new(
                path.key("axle_base"),
                "the axle base must be shorter than the bogie distance",
            ));
        }
        v
    }
}

register_plugin! {
    kind: kinds::VEHICLE,
    name: "articulated",
    ty: Articulated,
    summary: "articulated trainset: N bodies on N + 1 bogies, intermediate bogies shared by two bodies",
    example: r#"{ type = "articulated", bodies = 3, body_mass = 28000.0, body_pitch_inertia = 1.3e6, bogie_mass = 3000.0, bogie_pitch_inertia = 2000.0, wheelset_mass = 1800.0, primary_stiffness = 2.4e6, primary_damping = 2.0e4, secondary_stiffness = 0.8e6, secondary_damping = 4.0e4, bogie_distance = 18.7, axle_base = 3.0 }"#,
}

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
}

dyn_clone::clone_trait_object!(ContactLaw);
crate::plugin_slot_schema!(crate::vehicle::ContactLaw, kinds::CONTACT_LAW, "ContactLaw");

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

fn default_radius() -> f64 {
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
            let s = (d / self.g()).sqrt();
            (s * s * s, 1.5 * s / self.g())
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

/// A vertical rail-top irregularity r(x) (an extension point), m, positive up.
#[typetag::serde(tag = "type")]
pub trait Irregularity: Debug + DynClone + Send + Sync {
    /// Elevation of the rail top at x, m.
    fn elevation(&self, x: f64) -> f64;
    /// The same irregularity drawn with another random seed (a study's load case); `None`
    /// for a deterministic one (the default), which a seed does not change.
    fn with_seed(&self, _seed: u64) -> Option<Box<dyn Irregularity>> {
        None
    }
    /// Semantic checks.
    fn validate(&self, _path: &KeyPath) -> Vec<Issue> {
        Vec::new()
    }
    /// Makes the relative file paths it reads relative to `base`, the folder of the scenario
    /// file that names them (not the working directory). Default: it reads no file.
    fn resolve_paths(&mut self, _base: &std::path::Path) {}
}

dyn_clone::clone_trait_object!(Irregularity);
crate::plugin_slot_schema!(crate::vehicle::Irregularity, kinds::IRREGULARITY, "Irregularity");

/// A perfectly smooth rail.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Smooth {}

#[typetag::serde(name = "none")]
impl Irregularity for Smooth {
    fn elevation(&self, _x: f64) -> f64 {
        0.0
    }
}

register_plugin! {
    kind: kinds::IRREGULARITY,
    name: "none",
    ty: Smooth,
    summary: "a perfectly smooth rail",
    example: r#"{ type = "none" }"#,
}

/// `r(x) = amplitude · sin(2π x / wavelength + phase)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Amplitude, m.
    pub amplitude: f64,
    /// Wavelength, m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wavelength: f64,
    /// Phase, rad.
    #[serde(default)]
    pub phase: f64,
}

#[typetag::serde(name = "harmonic")]
impl Irregularity for Harmonic {
    fn elevation(&self, x: f64) -> f64 {
        self.amplitude * (2.0 * std::f64::consts::PI * x / self.wavelength + self.phase).sin()
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("wavelength"), self.wavelength, "wavelength (m)");
        v
    }
}

register_plugin! {
    kind: kinds::IRREGULARITY,
    name: "harmonic",
    ty: Harmonic,
    summary: "sinusoidal rail profile of given amplitude and wavelength",
    example: r#"{ type = "harmonic", amplitude = 1.0e-3, wavelength = 10.0 }"#,
}

/// A local cosine dip (a joint, a settled spot): `r = −depth/2 · (1 − cos(2π(x − start)/length))`
/// on `[start, start + length]`, 0 elsewhere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Dip {
    /// Depth, m (positive: the rail top is lower).
    pub depth: f64,
    /// Length, m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub length: f64,
    /// Where the dip begins, m.
    pub start: f64,
}

#[typetag::serde(name = "dip")]
impl Irregularity for Dip {
    fn elevation(&self, x: f64) -> f64 {
        let s = x - self.start;
        if (0.0..=self.length).contains(&s) {
            -0.5 * self.depth * (1.0 - (2.0 * std::f64::consts::PI * s / self.length).cos())
        } else {
            0.0
        }
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("length"), self.length, "dip length (m)");
        v
    }
}

register_plugin! {
    kind: kinds::IRREGULARITY,
    name: "dip",
    ty: Dip,
    summary: "local cosine dip of given depth and length (joint, settlement)",
    example: r#"{ type = "dip", depth = 2.0e-3, length = 1.0, start = 100.0 }"#,
}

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
    Box::new(Hertz { constant: None, wheel_radius: default_radius() })
}

fn default_irregularity() -> Box<dyn Irregularity> {
    Box::new(Smooth {})
}

impl Default for ContactSpec {
    fn default() -> Self {
        Self { law: default_law(), irregularity: default_irregularity() }
    }
}

/// Spectra of vertical track irregularity (one-sided, in m² per rad/m, Ω in rad/m).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Spectrum {
    /// German high-speed track, low interference: A_v = 4.032e-7 m² rad/m.
    GermanLow,
    /// German high-speed track, high interference: A_v = 1.080e-6 m² rad/m.
    GermanHigh,
    /// US FRA class 1 (worst) … 6 (best).
    Fra1,
    /// FRA class 2.
    Fra2,
    /// FRA class 3.
    Fra3,
    /// FRA class 4.
    Fra4,
    /// FRA class 5.
    Fra5,
    /// FRA class 6.
    Fra6,
    /// Chinese high-speed ballastless track (TB/T 3352-2014).
    Chinese,
}

impl Spectrum {
    /// One-sided PSD S(Ω), m²/(rad/m), at Ω (rad/m).
    pub fn density(self, omega: f64) -> f64 {
        let w2 = omega * omega;
        let german = |av: f64| {
            let (wc, wr) = (0.8246f64, 0.0206f64);
            av * wc * wc / ((w2 + wr * wr) * (w2 + wc * wc))
        };
        let fra = |av_cm: f64| {
            let (k, wc) = (0.25, 0.8245f64);
            1e-4 * k * av_cm * wc * wc / (w2 * (w2 + wc * wc))
        };
        match self {
            Spectrum::GermanLow => german(4.032e-7),
            Spectrum::GermanHigh => german(1.080e-6),
            Spectrum::Fra1 => fra(1.2107),
            Spectrum::Fra2 => fra(1.0181),
            Spectrum::Fra3 => fra(0.6816),
            Spectrum::Fra4 => fra(0.5376),
            Spectrum::Fra5 => fra(0.2095),
            Spectrum::Fra6 => fra(0.0339),
            Spectrum::Chinese => {
                // S(n) = A / n^k mm²/(1/m) with n = Ω/2π; S(Ω) = S(n)/2π in m²/(rad/m).
                let n = omega / (2.0 * std::f64::consts::PI);
                let (a, k) = if n < 0.0187 {
                    (1.0544e-5, 3.3891)
                } else if n < 0.0474 {
                    (3.5588e-3, 1.9271)
                } else if n < 0.1533 {
                    (1.9784e-2, 1.3643)
                } else {
                    (3.9488e-4, 3.4516)
                };
                1e-6 * a / n.powf(k) / (2.0 * std::f64::consts::PI)
            }
        }
    }
}

/// A random profile with a given one-sided PSD, as a sum of `harmonics` cosines with
/// equally spaced wavenumbers Ωᵢ (bin centres) and random phases:
/// `r(x) = Σ √(2 Sᵢ) cos(Ωᵢ x + φᵢ)` with `Sᵢ = ∫_bin S dΩ` (Simpson inside each bin, since the
/// spectra fall steeply), so that σ² = Σ Sᵢ = ∫ S dΩ over the band. Equal spacing keeps the
/// harmonics orthogonal over any window longer than 2π/ΔΩ, so a sample's σ matches.
/// The profile is tabulated once on `[from, to]` at `step` and interpolated linearly.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RandomProfile {
    /// Spectrum.
    pub spectrum: Spectrum,
    /// Random seed (same seed, same profile).
    #[serde(default)]
    pub seed: u64,
    /// Shortest wavelength, m (default 1).
    #[serde(default = "default_lmin")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wavelength_min: f64,
    /// Longest wavelength, m (default 80).
    #[serde(default = "default_lmax")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub wavelength_max: f64,
    /// Number of harmonics (default 2000).
    #[serde(default = "default_harmonics")]
    #[schemars(extend("minimum" = 1))]
    pub harmonics: usize,
    /// Start of the tabulated range, m (default −100).
    #[serde(default = "default_from")]
    pub from: f64,
    /// End of the tabulated range, m (default 2000); outside it the profile is 0.
    #[serde(default = "default_to")]
    pub to: f64,
    /// Table step, m (default 0.05).
    #[serde(default = "default_step")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub step: f64,
    #[serde(skip)]
    #[schemars(skip)]
    table: std::sync::OnceLock<Vec<f64>>,
}

fn default_lmin() -> f64 {
    1.0
}
fn default_lmax() -> f64 {
    80.0
}
fn default_harmonics() -> usize {
    2000
}
fn default_from() -> f64 {
    -100.0
}
fn default_to() -> f64 {
    2000.0
}
fn default_step() -> f64 {
    0.05
}

impl RandomProfile {
    /// A profile with the default band, range and table.
    pub fn new(spectrum: Spectrum, seed: u64) -> Self {
        Self {
            spectrum,
            seed,
            wavelength_min: default_lmin(),
            wavelength_max: default_lmax(),
            harmonics: default_harmonics(),
            from: default_from(),
            to: default_to(),
            step: default_step(),
            table: std::sync::OnceLock::new(),
        }
    }

    /// `(Ωᵢ, amplitude, phase)` of every harmonic (deterministic for a seed: SplitMix64).
    pub fn components(&self) -> Vec<(f64, f64, f64)> {
        let (w0, w1) = (
            2.0 * std::f64::consts::PI / self.wavelength_max,
            2.0 * std::f64::consts::PI / self.wavelength_min,
        );
        let n = self.harmonics.max(1);
        let dw = (w1 - w0) / n as f64;
        let bin = |a: f64| {
            // Composite Simpson with 8 intervals over [a, a + ΔΩ].
            let h = dw / 8.0;
            (0..=8)
                .map(|k| {
                    let c = if k == 0 || k == 8 {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    c * self.spectrum.density(a + k as f64 * h)
                })
                .sum::<f64>()
                * h
                / 3.0
        };
        // SplitMix64 started one increment past the seed (the phases of every profile
        // written so far depend on it).
        use rand_xoshiro::rand_core::{Rng as _, SeedableRng};
        let mut rng = rand_xoshiro::SplitMix64::seed_from_u64(self.seed.wrapping_add(0x9E37_79B9_7F4A_7C15));
        let mut next = || rng.next_u64() as f64 / u64::MAX as f64;
        (0..n)
            .map(|i| {
                let a = w0 + i as f64 * dw;
                (a + 0.5 * dw, (2.0 * bin(a)).sqrt(), 2.0 * std::f64::consts::PI * next())
            })
            .collect()
    }

    /// Variance of the profile, σ² = Σ Sᵢ, m².
    pub fn variance(&self) -> f64 {
        self.components().iter().map(|c| 0.5 * c.1 * c.1).sum()
    }

    fn table(&self) -> &[f64] {
        self.table.get_or_init(|| {
            let m = ((self.to - self.from) / self.step).ceil().max(1.0) as usize + 1;
            let mut t = vec![0.0; m];
            // Each harmonic by rotation: cos(Ω(x+h)+φ) from cos and sin at x, no trig per
            // point. The rotation is a chain (each point waits on the last), so harmonics go
            // through it [`LANES`] at a time, side by side: the lanes' chains overlap and
            // vectorise (4× faster than one harmonic at a time; this table is built for every
            // passage of a study).
            const LANES: usize = 4;
            let components = self.components();
            for group in components.chunks(LANES) {
                let (mut amp, mut rot_s, mut rot_c, mut cx, mut sx) =
                    ([0.0; LANES], [0.0; LANES], [1.0; LANES], [0.0; LANES], [0.0; LANES]);
                for (l, &(w, a, phi)) in group.iter().enumerate() {
                    amp[l] = a;
                    (rot_s[l], rot_c[l]) = (w * self.step).sin_cos();
                    (sx[l], cx[l]) = (w * self.from + phi).sin_cos();
                }
                for v in t.iter_mut() {
                    let mut sum = [0.0; LANES];
                    for l in 0..LANES {
                        sum[l] = amp[l] * cx[l];
                        (cx[l], sx[l]) =
                            (cx[l] * rot_c[l] - sx[l] * rot_s[l], sx[l] * rot_c[l] + cx[l] * rot_s[l]);
                    }
                    *v += (sum[0] + sum[1]) + (sum[2] + sum[3]);
                }
            }
            t
        })
    }
}

impl PartialEq for RandomProfile {
    fn eq(&self, o: &Self) -> bool {
        (self.spectrum, self.seed, self.harmonics) == (o.spectrum, o.seed, o.harmonics)
            && [self.wavelength_min, self.wavelength_max, self.from, self.to, self.step]
                == [o.wavelength_min, o.wavelength_max, o.from, o.to, o.step]
    }
}

#[typetag::serde(name = "random")]
impl Irregularity for RandomProfile {
    fn with_seed(&self, seed: u64) -> Option<Box<dyn Irregularity>> {
        // A fresh table: the clone would carry the one drawn with the old seed.
        Some(Box::new(RandomProfile { seed, table: std::sync::OnceLock::new(), ..self.clone() }))
    }
    fn elevation(&self, x: f64) -> f64 {
        if !(x >= self.from && x <= self.to) {
            return 0.0;
        }
        let t = self.table();
        let p = (x - self.from) / self.step;
        let i = (p.floor() as usize).min(t.len().saturating_sub(2));
        let f = p - i as f64;
        t[i] * (1.0 - f) + t.get(i + 1).copied().unwrap_or(t[i]) * f
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("wavelength_min"), self.wavelength_min, "shortest wavelength (m)");
        if self.wavelength_max.partial_cmp(&self.wavelength_min) != Some(std::cmp::Ordering::Greater) {
            v.push(Issue::new(path.key("wavelength_max"), "must exceed wavelength_min"));
        }
        if self.to.partial_cmp(&self.from) != Some(std::cmp::Ordering::Greater) {
            v.push(Issue::new(path.key("to"), "must exceed `from`"));
        }
        require_positive(&mut v, path.key("step"), self.step, "table step (m)");
        if self.step > 0.25 * self.wavelength_min {
            v.push(Issue::new(
                path.key("step"),
                "the table step must be ≤ a quarter of the shortest wavelength",
            ));
        }
        // Sizes bounded before the table is built: points × harmonics is the work, points the
        // memory (8 bytes each).
        if !(self.from.is_finite() && self.to.is_finite()) {
            v.push(Issue::new(path.key("to"), "`from` and `to` must be finite (m)"));
        } else if self.step > 0.0 {
            let points = (self.to - self.from) / self.step;
            if points > MAX_TABLE_POINTS {
                v.push(Issue::new(
                    path.key("to"),
                    format!(
                        "[{:e}, {:e}] m at a step of {:e} m is a table of {points:.3e} points ({:.1e} GiB); at most {MAX_TABLE_POINTS:e}: \
                         narrow the range to the track or enlarge `step`",
                        self.from,
                        self.to,
                        self.step,
                        points * 8.0 / (1u64 << 30) as f64
                    ),
                ));
            } else if points * self.harmonics as f64 > MAX_TABLE_WORK {
                v.push(Issue::new(
                    path.key("harmonics"),
                    format!(
                        "{} harmonics over {points:.3e} table points is {:.3e} operations (at most {MAX_TABLE_WORK:e}, \
                         seconds): fewer harmonics or a shorter range",
                        self.harmonics,
                        points * self.harmonics as f64
                    ),
                ));
            }
        }
        v
    }
}

/// Most points of a random profile's table (80 MB).
const MAX_TABLE_POINTS: f64 = 1e7;

/// Most operations (points × harmonics) to build a random profile's table: about ten seconds.
const MAX_TABLE_WORK: f64 = 1e10;

register_plugin! {
    kind: kinds::IRREGULARITY,
    name: "random",
    ty: RandomProfile,
    summary: "random profile from a PSD (german-low/high, fra-1…6, chinese) with a seed and a wavelength band",
    example: r#"{ type = "random", spectrum = "german-low", seed = 1 }"#,
}

/// A measured rail-top profile from a CSV file of `x,z` rows (m, m; a header row is allowed),
/// interpolated linearly and 0 outside the measured range. A relative `file` is read from the
/// working directory. The file is read once, when the scenario is validated.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MeasuredProfile {
    /// CSV file with `x,z` rows, m.
    pub file: String,
    #[serde(skip)]
    #[schemars(skip)]
    points: std::sync::OnceLock<Result<Vec<(f64, f64)>, String>>,
}

impl MeasuredProfile {
    /// A profile read from `file`.
    pub fn new(file: impl Into<String>) -> Self {
        Self { file: file.into(), points: std::sync::OnceLock::new() }
    }

    fn points(&self) -> &Result<Vec<(f64, f64)>, String> {
        self.points.get_or_init(|| {
            let text = std::fs::read_to_string(&self.file)
                .map_err(|e| format!("cannot read `{}`: {e}", self.file))?;
            let mut pts = Vec::new();
            for (n, line) in text.lines().enumerate() {
                let line = line.trim();
                if line.is_empty() || line.starts_with('#') {
                    continue;
                }
                let mut cols = line.split(',').map(str::trim);
                match (cols.next().map(str::parse::<f64>), cols.next().map(str::parse::<f64>)) {
                    (Some(Ok(x)), Some(Ok(z))) if x.is_finite() && z.is_finite() => pts.push((x, z)),
                    // `NaN` and `inf` parse as numbers: a hole in a measurement, never a header.
                    (Some(Ok(_)), Some(Ok(_))) => {
                        return Err(format!(
                            "`{}` line {}: x and z must be finite numbers (m), found `{line}`",
                            self.file,
                            n + 1
                        ));
                    }
                    _ if pts.is_empty() => {} // header
                    _ => {
                        return Err(format!(
                            "`{}` line {}: expected `x,z`, found `{line}`",
                            self.file,
                            n + 1
                        ));
                    }
                }
            }
            if pts.len() < 2 || pts.windows(2).any(|w| w[1].0 <= w[0].0) {
                return Err(format!("`{}`: need at least two rows with increasing x", self.file));
            }
            Ok(pts)
        })
    }
}

#[typetag::serde(name = "measured")]
impl Irregularity for MeasuredProfile {
    fn elevation(&self, x: f64) -> f64 {
        let Ok(p) = self.points() else { return 0.0 };
        if !(x >= p[0].0 && x <= p[p.len() - 1].0) {
            return 0.0;
        }
        let i = p.partition_point(|q| q.0 <= x).clamp(1, p.len() - 1);
        let (a, b) = (p[i - 1], p[i]);
        a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        match self.points() {
            Ok(_) => vec![],
            Err(e) => vec![Issue::new(path.key("file"), e.clone())],
        }
    }
    fn resolve_paths(&mut self, base: &std::path::Path) {
        if std::path::Path::new(&self.file).is_relative() {
            self.file = base.join(&self.file).to_string_lossy().into_owned();
            self.points = std::sync::OnceLock::new();
        }
    }
}

register_plugin! {
    kind: kinds::IRREGULARITY,
    name: "measured",
    ty: MeasuredProfile,
    summary: "measured rail-top profile from a CSV file of x,z rows (m), linear between rows",
    example: r#"{ type = "measured", file = "profile.csv" }"#,
}
