//! Articulated trainsets: N bodies on N + 1 bogies (docs/vehicles.md).

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_non_negative};
use crate::register_plugin;

use super::{Car, Vehicle, VehicleMatrices, kinds};
use crate::response::{BodyPoint, BodyPosition};

/// An articulated trainset: `bodies` car bodies on `bodies + 1` bogies, each intermediate
/// bogie shared by the adjacent ends of two bodies (Jacobs bogies, as on TGV or Talgo-type
/// sets). Parameters are whole-vehicle values as for [`Car`](super::Car) and the model runs on one rail,
/// so half of every mass, inertia, stiffness and damping is applied.
///
/// Body k (from the front) rests at its front end on bogie k and at its rear end on bogie
/// k + 1, a distance `bogie_distance` apart. An end bogie carries one body end through its
/// whole secondary suspension; a shared bogie carries two, each through half of it, so every
/// bogie's secondary stiffness is `secondary_stiffness`. The bodies' articulation is a
/// vertical spring–dashpot between adjacent body ends (`coupling_stiffness`, default 0: the
/// bodies interact only through the shared bogie); a stiff coupling approaches a hinge.
/// With one body this is exactly [`Car`](super::Car).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Articulated {
    /// Number of car bodies (≥ 1).
    #[schemars(extend("minimum" = 1))]
    pub bodies: usize,
    /// The parameters of one body, its bogies and wheelsets: the keys of a [`Car`], written
    /// beside `bodies` in the same table. `secondary_stiffness` and `secondary_damping` are
    /// per bogie (split between the two body ends on a shared bogie) and `bogie_distance` is
    /// the distance between the two bogies under one body.
    #[serde(flatten)]
    pub car: Car,
    /// Vertical stiffness between adjacent body ends, N/m (default 0).
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub coupling_stiffness: f64,
    /// Vertical damping between adjacent body ends, N s/m (default 0).
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub coupling_damping: f64,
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
        let c = &self.car;
        let (nb, nt) = (self.bodies, self.bodies + 1);
        let n = 2 * nb + 2 * nt + 2 * nt;
        let mut v = VehicleMatrices::new(n);
        let (lc, lt) = (0.5 * c.bogie_distance, 0.5 * c.axle_base);
        let single = nb == 1;
        for k in 0..nb {
            let (z, p) = (Self::body(k), Self::body(k) + 1);
            v.mass[z * n + z] = h * c.body_mass;
            v.mass[p * n + p] = h * c.body_pitch_inertia;
            v.vertical[p] = false;
            let tag = if single { "body".to_string() } else { format!("body{}", k + 1) };
            v.names[z] = format!("{tag}.bounce");
            v.names[p] = format!("{tag}.pitch");
            let body = (!single).then_some(k + 1);
            v.body_points.extend([
                (BodyPoint { body, at: BodyPosition::Centre }, vec![(z, 1.0)]),
                (BodyPoint { body, at: BodyPosition::Front }, vec![(z, 1.0), (p, lc)]),
                (BodyPoint { body, at: BodyPosition::Rear }, vec![(z, 1.0), (p, -lc)]),
            ]);
            // Front end on bogie k, rear end on bogie k + 1; a shared bogie gives each end half.
            for (b, a) in [(k, lc), (k + 1, -lc)] {
                let share = if b == 0 || b == nb { 1.0 } else { 0.5 };
                v.add_link(
                    &[(z, 1.0), (p, a), (self.bogie(b), -1.0)],
                    h * share * c.secondary_stiffness,
                    h * share * c.secondary_damping,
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
            v.mass[z * n + z] = h * c.bogie_mass;
            v.mass[p * n + p] = h * c.bogie_pitch_inertia;
            v.vertical[p] = false;
            v.names[z] = format!("bogie{}.bounce", b + 1);
            v.names[p] = format!("bogie{}.pitch", b + 1);
            for (a, arm) in [(0usize, lt), (1, -lt)] {
                let w = self.wheelset(b, a);
                v.mass[w * n + w] = h * c.wheelset_mass;
                v.names[w] = format!("wheel{}", 2 * b + a + 1);
                v.add_link(&[(z, 1.0), (p, arm), (w, -1.0)], h * c.primary_stiffness, h * c.primary_damping);
                v.wheels.push((w, b as f64 * c.bogie_distance + a as f64 * c.axle_base));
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
        // The body, bogie and wheelset keys sit in this table, so their paths are this one's.
        v.extend(self.car.validate(path));
        for (k, x) in
            [("coupling_stiffness", self.coupling_stiffness), ("coupling_damping", self.coupling_damping)]
        {
            require_non_negative(&mut v, path.key(k), x, k);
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

#[cfg(test)]
mod tests {
    use super::*;

    const CAR_KEYS: &str = r#"body_mass = 48000.0
body_pitch_inertia = 2.7e6
bogie_mass = 3200.0
bogie_pitch_inertia = 7.2e3
wheelset_mass = 2400.0
primary_stiffness = 2.08e6
secondary_stiffness = 0.8e6
bogie_distance = 17.375
axle_base = 2.5
"#;

    #[test]
    fn the_car_keys_sit_beside_bodies_and_unknown_keys_are_refused() {
        let set: Box<dyn Vehicle> =
            toml::from_str(&format!("type = \"articulated\"\nbodies = 2\n{CAR_KEYS}")).unwrap();
        let car: Box<dyn Vehicle> = toml::from_str(&format!("type = \"car\"\n{CAR_KEYS}")).unwrap();
        // Two bodies on three bogies: 4 body, 6 bogie and 6 wheelset DOFs.
        assert_eq!(set.matrices().n, 16);
        assert_eq!(car.matrices().n, 10);
        let typo = toml::from_str::<Box<dyn Vehicle>>(&format!(
            "type = \"articulated\"\nbodies = 2\ncoupling_stiffnes = 1.0\n{CAR_KEYS}"
        ));
        let message = typo.expect_err("a misspelt key is refused").to_string();
        assert!(message.contains("coupling_stiffnes"), "{message}");
    }
}
