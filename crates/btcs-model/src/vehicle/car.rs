//! The 10-DOF car (docs/vehicles.md).

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_non_negative, require_positive};
use crate::register_plugin;

use super::{Vehicle, VehicleMatrices, kinds};
use crate::response::{BodyPoint, BodyPosition};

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
    /// Mass of one wheelset, kg; 0 makes each wheel a massless contact point under its
    /// primary suspension.
    #[schemars(extend("minimum" = 0))]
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
            (BodyPoint { body: None, at: BodyPosition::Centre }, vec![(0, 1.0)]),
            (BodyPoint { body: None, at: BodyPosition::Front }, vec![(0, 1.0), (1, lc)]),
            (BodyPoint { body: None, at: BodyPosition::Rear }, vec![(0, 1.0), (1, -lc)]),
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
            ("primary_stiffness", self.primary_stiffness),
            ("secondary_stiffness", self.secondary_stiffness),
            ("bogie_distance", self.bogie_distance),
            ("axle_base", self.axle_base),
        ] {
            require_positive(&mut v, path.key(k), x, k);
        }
        require_non_negative(&mut v, path.key("wheelset_mass"), self.wheelset_mass, "wheelset mass");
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
