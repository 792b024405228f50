//! The layers under one rail seat, from the rail down: the track's own stack (`[track]`) and
//! the stack a zone may have instead (`[zones.layers]`, e.g. a ballasted deck whose ballast
//! rests on the deck with no subgrade).
//!
//! A discrete rail seat is the chain rail –pad– sleeper [–ballast– block] [–subgrade–] base,
//! each layer present or not, with the pad's own mass split over its two ends and optional
//! extra mass on a deck (the ballast a deck carries as dead weight). A continuous bed is the
//! `bed` law per support. Which stack a support takes is decided by its x: the zone holding
//! it, a support exactly on a zone boundary belonging to the zone on the right.

use serde::{Deserialize, Serialize};

use crate::connection::layer;
use crate::error::{Issue, KeyPath, require_non_negative};
use crate::foundation::FoundationLaw;
use crate::track::{BedFormulation, ShearCoupling};

/// How a rail pad's mass is distributed over the rail and the sleeper.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum PadMassMatrix {
    /// The consistent mass of a two-node bar: `m/6 [[2, 1], [1, 2]]` on (rail, sleeper).
    #[default]
    Consistent,
    /// Half at each end: `m/2` on the rail, `m/2` on the sleeper.
    Lumped,
}

/// The layers of one rail seat (per rail: half a sleeper, one pad).
#[derive(Debug, Clone, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LayerStack {
    /// Rail pad and fastening, rail to sleeper (discrete formulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pad: Option<Box<dyn FoundationLaw>>,
    /// Mass of one pad, kg (default 0): half on the rail and half on the sleeper, or the
    /// consistent two-node mass (`[track] pad_mass_matrix`).
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub pad_mass: f64,
    /// Sleeper mass per rail seat (half a sleeper), kg.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub sleeper_mass: f64,
    /// Ballast layer under the sleeper.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast: Option<Box<dyn FoundationLaw>>,
    /// Vibrating ballast mass per rail seat, kg (with `ballast` over a `subgrade`).
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub ballast_mass: f64,
    /// Shear coupling between neighbouring ballast blocks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast_shear: Option<ShearCoupling>,
    /// Subgrade (or ballast–deck contact on a bridge) under the ballast.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgrade: Option<Box<dyn FoundationLaw>>,
    /// The whole bed as one law per support (continuous formulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bed: Option<Box<dyn FoundationLaw>>,
    /// Mass per rail seat carried by the deck at each support, kg (a bridge zone's layers
    /// only): e.g. the ballast of a deck whose ballast is not modelled as vibrating blocks.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub deck_mass: f64,
}

impl LayerStack {
    /// The layers of the chain that are present, from the top: `(name, law, mass below it)`.
    /// The mass below the pad is the sleeper, below the ballast its block; the last layer
    /// rests on the base.
    pub fn chain(&self) -> Vec<(&'static str, &(dyn FoundationLaw + 'static), f64)> {
        [
            (layer::PAD, self.pad.as_deref(), self.sleeper_mass),
            (layer::BALLAST, self.ballast.as_deref(), self.ballast_mass),
            (layer::SUBGRADE, self.subgrade.as_deref(), 0.0),
        ]
        .into_iter()
        .filter_map(|(n, l, m)| l.map(|l| (n, l, m)))
        .collect()
    }

    /// Semantic checks of a stack at `path` for `formulation`; `on_deck` says whether every
    /// support of it rests on a deck (a bridge zone's layers).
    pub fn validate(&self, path: &KeyPath, formulation: BedFormulation, on_deck: bool) -> Vec<Issue> {
        let mut v = Vec::new();
        for (k, m) in [
            ("sleeper_mass", self.sleeper_mass),
            ("ballast_mass", self.ballast_mass),
            ("pad_mass", self.pad_mass),
            ("deck_mass", self.deck_mass),
        ] {
            require_non_negative(&mut v, path.key(k), m, "mass (kg)");
        }
        for (k, law) in [
            (layer::PAD, &self.pad),
            (layer::BALLAST, &self.ballast),
            (layer::SUBGRADE, &self.subgrade),
            (layer::BED, &self.bed),
        ] {
            if let Some(l) = law {
                v.extend(l.validate(&path.key(k)));
            }
        }
        if self.deck_mass > 0.0 && !on_deck {
            v.push(Issue::new(
                path.key("deck_mass"),
                "a deck mass needs a deck below: give it in the `layers` of a bridge zone",
            ));
        }
        match formulation {
            BedFormulation::Discrete => self.validate_discrete(path, &mut v),
            BedFormulation::Continuous => {
                if self.bed.is_none() {
                    v.push(Issue::new(
                        path.clone(),
                        "a continuous bed needs `bed` (the law of one support, smeared over δ(x))",
                    ));
                }
                for (k, present) in [
                    (layer::PAD, self.pad.is_some()),
                    (layer::BALLAST, self.ballast.is_some()),
                    (layer::SUBGRADE, self.subgrade.is_some()),
                    ("pad_mass", self.pad_mass > 0.0),
                    ("ballast_mass", self.ballast_mass > 0.0),
                    ("ballast_shear", self.ballast_shear.is_some()),
                ] {
                    if present {
                        v.push(Issue::new(
                            path.key(k),
                            format!(
                                "`{k}` belongs to the discrete formulation; a continuous bed has `bed` only"
                            ),
                        ));
                    }
                }
            }
        }
        v
    }

    fn validate_discrete(&self, path: &KeyPath, v: &mut Vec<Issue>) {
        if self.pad.is_none() {
            v.push(Issue::new(path.clone(), "a discrete bed needs `pad` (the rail seat law)"));
        }
        let below_sleeper = self.ballast.is_some() || self.subgrade.is_some();
        if below_sleeper && self.sleeper_mass <= 0.0 {
            v.push(Issue::new(
                path.key("sleeper_mass"),
                "a sleeper over ballast or subgrade needs a mass > 0 kg",
            ));
        }
        if !below_sleeper && self.sleeper_mass > 0.0 {
            v.push(Issue::new(
                path.key("sleeper_mass"),
                "with a pad alone the rail rests on discrete springs to the base, and there is no \
                 sleeper to carry this mass: add `ballast` or `subgrade` under it, or drop the mass",
            ));
        }
        if self.ballast.is_some() && self.ballast_mass <= 0.0 && self.subgrade.is_some() {
            v.push(Issue::new(
                path.key("ballast_mass"),
                "a ballast layer over a subgrade needs a ballast mass > 0 kg",
            ));
        }
        if self.ballast_mass > 0.0 && !(self.ballast.is_some() && self.subgrade.is_some()) {
            v.push(Issue::new(
                path.key("ballast_mass"),
                "a vibrating ballast block sits between `ballast` and `subgrade`; without both there is \
                 no block to carry this mass (on a deck, `deck_mass` puts it on the deck)",
            ));
        }
        if self.ballast_shear.is_some() && !(self.ballast.is_some() && self.subgrade.is_some()) {
            v.push(Issue::new(
                path.key("ballast_shear"),
                "ballast shear couples ballast blocks: it needs `ballast` over a `subgrade`",
            ));
        }
        if self.bed.is_some() {
            v.push(Issue::new(
                path.key("bed"),
                "`bed` belongs to the continuous formulation; use pad/ballast/subgrade",
            ));
        }
    }
}
