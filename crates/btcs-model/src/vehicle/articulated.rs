//! Articulated trainsets: N bodies on N + 1 bogies (docs/vehicles.md).

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_non_negative, require_positive};
use crate::register_plugin;

use super::{Vehicle, VehicleMatrices, kinds};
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
