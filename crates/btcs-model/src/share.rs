//! What the modelled structure stands for: one rail's share of the track and deck, or the
//! whole track (the deck under both rails).
//!
//! btcs models one vertical plane. A railway track has two rails, so a model either carries
//! one rail's share of everything (the layered track of `track.rs` is described so: half a
//! sleeper per rail seat, one rail) or the whole cross-section (an EN 1991-2 deck with its
//! full mass and stiffness). The loads must follow the structure, or deflections and
//! accelerations are off by exactly 2 with no warning. [`Share`] states the choice once and
//! every library load follows it:
//!
//! | | `one-rail` (default) | `whole-track` |
//! |---|---|---|
//! | library train, HSLM force | ½ axle load per modelled wheel | the full axle load |
//! | 10-DOF cars (whole-car values) | ½ of every mass, inertia, stiffness, damping | in full |
//! | contact of a modelled wheel | one wheel: P(δ) | a wheelset, two wheels: 2 P(δ) |
//! | explicit `loads`, `moving-mass`, `sprung-mass` | as written | as written |
//!
//! Doubling a one-rail model (structure, cars and contacts) gives the whole-track model with
//! the same displacements and accelerations and twice the forces: the equations of motion
//! are the one-rail ones multiplied by 2 (`tests/share.rs` checks exactly this).

use serde::{Deserialize, Serialize};

/// What the structure of a scenario represents.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Share {
    /// One rail's share of the track and deck: library trains put half of each axle load on
    /// the model, 10-DOF cars run with half of every mass, stiffness and damping.
    #[default]
    OneRail,
    /// The whole track and deck under both rails: library trains and cars in full, and each
    /// modelled wheel is a wheelset whose contact acts on both its wheels.
    WholeTrack,
}

impl Share {
    /// Fraction of a library train's axle load (both wheels of the axle) one modelled wheel
    /// carries.
    pub fn of_axle_load(self) -> f64 {
        match self {
            Share::OneRail => 0.5,
            Share::WholeTrack => 1.0,
        }
    }

    /// Real wheels one modelled wheel–rail contact stands for (its force is this many times
    /// the contact law's).
    pub fn wheels_per_contact(self) -> f64 {
        match self {
            Share::OneRail => 1.0,
            Share::WholeTrack => 2.0,
        }
    }

    /// Factor on the matrices of a vehicle whose parameters are whole-vehicle values that it
    /// halves for one rail ([`crate::Vehicle::halves_for_one_rail`]): the share of the axle
    /// load over the half the vehicle applies.
    pub fn whole_vehicle_factor(self) -> f64 {
        self.of_axle_load() / 0.5
    }

    /// The scenario spelling (`one-rail`, `whole-track`).
    pub fn name(self) -> &'static str {
        match self {
            Share::OneRail => "one-rail",
            Share::WholeTrack => "whole-track",
        }
    }

    /// One line for reports and captions.
    pub fn describe(self) -> &'static str {
        match self {
            Share::OneRail => "one rail's share: half of each library axle load and car",
            Share::WholeTrack => "whole track: library axle loads and cars in full",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_follow_the_share() {
        assert_eq!(Share::default(), Share::OneRail);
        assert_eq!((Share::OneRail.of_axle_load(), Share::WholeTrack.of_axle_load()), (0.5, 1.0));
        assert_eq!((Share::OneRail.wheels_per_contact(), Share::WholeTrack.wheels_per_contact()), (1.0, 2.0));
        assert_eq!(
            (Share::OneRail.whole_vehicle_factor(), Share::WholeTrack.whole_vehicle_factor()),
            (1.0, 2.0)
        );
    }
}
