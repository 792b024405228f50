//! Vehicles of one wheel: a mass rolling on the rail, and a quarter car.

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_non_negative, require_positive};
use crate::register_plugin;

use super::{Vehicle, VehicleMatrices, kinds};
use crate::response::{BodyPoint, BodyPosition};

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
    /// Wheel (unsprung) mass, kg; 0 makes the wheel a massless contact point: the suspension
    /// then acts on the rail through the contact law alone (the classical moving sprung mass).
    #[schemars(extend("minimum" = 0))]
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
        v.body_points = vec![(BodyPoint { body: None, at: BodyPosition::Centre }, vec![(0, 1.0)])];
        v.add_link(&[(0, 1.0), (1, -1.0)], self.stiffness, self.damping);
        v.wheels = vec![(1, 0.0)];
        v
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("body_mass"), self.body_mass, "body mass (kg)");
        require_non_negative(&mut v, path.key("wheel_mass"), self.wheel_mass, "wheel mass (kg)");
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
