//! Rayleigh damping `C += a₀ M + a₁ K` of whole parts of the coupled system: the track (rail,
//! layers and track masses), every vehicle, or everything at once.
//!
//! A beam's own damping ([`crate::beam::Damping`]) is fitted to the beam's modes; the scopes
//! here act on what no single beam owns — the rail pads, sleepers and ballast between the
//! rail and the ground or the deck, the vehicles' bodies and suspensions, or the whole
//! assembled system as the peer codes TTB-2D and many vehicle–bridge papers apply it. The
//! coefficients are given directly or by two target ratios at two frequencies:
//!
//! ```text
//! ζ(ω) = a₀/(2ω) + a₁ω/2,   ζ(ωᵢ) = ζᵢ (i = 1, 2)
//! a₀ = 2ω₁ω₂ (ζ₁ω₂ − ζ₂ω₁) / (ω₂² − ω₁²),   a₁ = 2 (ζ₂ω₂ − ζ₁ω₁) / (ω₂² − ω₁²).
//! ```
//!
//! K is the *reference* (linear) stiffness: a nonlinear layer contributes `a₁ k₀` with `k₀`
//! its law's reference stiffness ([`crate::FoundationLaw::reference`]), a linear dashpot that
//! also acts while a tensionless layer is open. The wheel–rail contact is not in K (it is a
//! pseudo-force) and gets no Rayleigh damping. Equations and sources: `docs/damping.md`.

use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_non_negative};

/// Rayleigh coefficients `(a₀, a₁)` as resolved: `C += a₀ M + a₁ K`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Coefficients {
    /// Mass coefficient a₀, 1/s.
    pub mass: f64,
    /// Stiffness coefficient a₁, s.
    pub stiffness: f64,
}

impl Coefficients {
    /// `true` when both are zero (nothing to add).
    pub fn is_zero(&self) -> bool {
        self.mass == 0.0 && self.stiffness == 0.0
    }

    /// The modal damping ratio these coefficients give at circular frequency `omega` (rad/s).
    pub fn ratio_at(&self, omega: f64) -> f64 {
        self.mass / (2.0 * omega) + self.stiffness * omega / 2.0
    }

    /// The coefficients that give ratio `ζᵢ` at circular frequency `ωᵢ` for both i, or `None`
    /// when the frequencies coincide.
    pub fn through(omega: [f64; 2], ratio: [f64; 2]) -> Option<Self> {
        let ([w1, w2], [z1, z2]) = (omega, ratio);
        let d = w2 * w2 - w1 * w1;
        (d != 0.0).then(|| Self {
            mass: 2.0 * w1 * w2 * (z1 * w2 - z2 * w1) / d,
            stiffness: 2.0 * (z2 * w2 - z1 * w1) / d,
        })
    }
}

/// Rayleigh damping of one scope, as written: either `mass_coefficient` and/or
/// `stiffness_coefficient`, or `frequencies` with `ratios`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RayleighSpec {
    /// Mass coefficient a₀, 1/s (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("minimum" = 0))]
    pub mass_coefficient: Option<f64>,
    /// Stiffness coefficient a₁, s (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("minimum" = 0))]
    pub stiffness_coefficient: Option<f64>,
    /// Two frequencies f₁ < f₂, Hz, at which `ratios` are met exactly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequencies: Option<[f64; 2]>,
    /// Damping ratios ζ₁, ζ₂ at `frequencies`, dimensionless (0.02 = 2 %).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratios: Option<[f64; 2]>,
}

impl RayleighSpec {
    /// The coefficients, or zero where the description is incomplete (validation reports it).
    pub fn coefficients(&self) -> Coefficients {
        match (self.frequencies, self.ratios) {
            (Some(f), Some(z)) => {
                let w = f.map(|f| 2.0 * std::f64::consts::PI * f);
                Coefficients::through(w, z).unwrap_or_default()
            }
            _ => Coefficients {
                mass: self.mass_coefficient.unwrap_or(0.0),
                stiffness: self.stiffness_coefficient.unwrap_or(0.0),
            },
        }
    }

    /// Semantic checks; `path` points at this table.
    pub fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        let by_coefficients = self.mass_coefficient.is_some() || self.stiffness_coefficient.is_some();
        let by_ratios = self.frequencies.is_some() || self.ratios.is_some();
        if by_coefficients && by_ratios {
            v.push(Issue::new(
                path.clone(),
                "give either the coefficients (`mass_coefficient`, `stiffness_coefficient`) or \
                 `frequencies` with `ratios`, not both",
            ));
            return v;
        }
        for (k, c) in [
            ("mass_coefficient", self.mass_coefficient),
            ("stiffness_coefficient", self.stiffness_coefficient),
        ] {
            if let Some(c) = c {
                require_non_negative(&mut v, path.key(k), c, "Rayleigh coefficient");
            }
        }
        match (self.frequencies, self.ratios) {
            (None, None) => {}
            (Some(_), None) => v.push(Issue::new(path.key("ratios"), "`frequencies` need `ratios` [ζ₁, ζ₂]")),
            (None, Some(_)) => {
                v.push(Issue::new(path.key("frequencies"), "`ratios` need `frequencies` [f₁, f₂] (Hz)"))
            }
            (Some([f1, f2]), Some([z1, z2])) => {
                if !(f1.is_finite() && f2.is_finite() && f1 > 0.0 && f2 > f1) {
                    v.push(Issue::new(
                        path.key("frequencies"),
                        format!("need two frequencies 0 < f₁ < f₂ (Hz), got [{f1}, {f2}]"),
                    ));
                    return v;
                }
                let mut ratios_ok = true;
                for (i, z) in [z1, z2].into_iter().enumerate() {
                    if !(z.is_finite() && (0.0..1.0).contains(&z)) {
                        v.push(Issue::new(
                            path.key("ratios").index(i),
                            format!("a damping ratio must be in [0, 1), got {z}"),
                        ));
                        ratios_ok = false;
                    }
                }
                // a₀ ≥ 0 needs ζ₂/ζ₁ ≤ f₂/f₁, a₁ ≥ 0 needs ζ₂/ζ₁ ≥ f₁/f₂: outside that
                // wedge the fit would add negative damping somewhere.
                let c = self.coefficients();
                if ratios_ok && (c.mass < 0.0 || c.stiffness < 0.0) {
                    let which = if c.mass < 0.0 { "a₀" } else { "a₁" };
                    v.push(Issue::new(
                        path.key("ratios"),
                        format!(
                            "ratios [{z1}, {z2}] at [{f1}, {f2}] Hz give a negative {which} ({:.4e}, {:.4e}): \
                             ζ₂/ζ₁ must lie between f₁/f₂ = {:.4} and f₂/f₁ = {:.4}",
                            c.mass,
                            c.stiffness,
                            f1 / f2,
                            f2 / f1
                        ),
                    ));
                }
            }
        }
        v
    }
}

/// The scenario's `[damping]` section: Rayleigh damping by scope, each added to whatever
/// damping the parts already have (dashpots, a beam's own Rayleigh damping).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// The whole coupled system: `C += a₀ M + a₁ K` over every beam, mass, layer and
    /// vehicle (the contact excepted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub system: Option<RayleighSpec>,
    /// The generated track: the rail (a₀ M + a₁ K of its elements), the sleeper and
    /// ballast masses and the track mass smeared on the rail (a₀ m), and every layer
    /// (a₁ k₀: a dashpot beside each pad, ballast, subgrade or bed spring). Needs `[track]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<RayleighSpec>,
    /// Every vehicle, the cars of a library train included: `C += a₀ M + a₁ K` of its
    /// bodies and suspensions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicles: Option<RayleighSpec>,
}

impl DampingSpec {
    /// `true` when no scope is given.
    pub fn is_empty(&self) -> bool {
        self.system.is_none() && self.track.is_none() && self.vehicles.is_none()
    }

    /// The resolved coefficients of each scope (zero where absent).
    pub fn resolved(&self) -> Scopes {
        let c = |s: &Option<RayleighSpec>| s.as_ref().map(RayleighSpec::coefficients).unwrap_or_default();
        Scopes { system: c(&self.system), track: c(&self.track), vehicles: c(&self.vehicles) }
    }

    /// Semantic checks; `has_track` and `has_vehicles` say whether the scopes have anything
    /// to act on (a scope with nothing to damp is a mistake worth naming).
    pub fn validate(&self, path: &KeyPath, has_track: bool, has_vehicles: bool) -> Vec<Issue> {
        let mut v = Vec::new();
        for (k, s) in [("system", &self.system), ("track", &self.track), ("vehicles", &self.vehicles)] {
            if let Some(s) = s {
                v.extend(s.validate(&path.key(k)));
            }
        }
        if self.track.is_some() && !has_track {
            v.push(Issue::new(path.key("track"), "there is no `[track]` to damp"));
        }
        if self.vehicles.is_some() && !has_vehicles {
            v.push(Issue::new(
                path.key("vehicles"),
                "there are no vehicles (`[[vehicles]]` or a train of cars) to damp",
            ));
        }
        v
    }
}

/// Resolved Rayleigh coefficients of each scope, as the assembly applies them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Scopes {
    /// The whole system.
    pub system: Coefficients,
    /// The track's rail, masses and layers.
    pub track: Coefficients,
    /// Every vehicle.
    pub vehicles: Coefficients,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_ratios_are_met_at_their_frequencies() {
        let (w, z) = ([6.0, 190.0], [0.02, 0.05]);
        let c = Coefficients::through(w, z).unwrap();
        for i in 0..2 {
            assert!((c.ratio_at(w[i]) - z[i]).abs() < 1e-15, "{i}: {}", c.ratio_at(w[i]));
        }
        // Equal ratios: the familiar 2ζω₁ω₂/(ω₁+ω₂), 2ζ/(ω₁+ω₂).
        let c = Coefficients::through([10.0, 30.0], [0.02, 0.02]).unwrap();
        assert!((c.mass - 2.0 * 0.02 * 300.0 / 40.0).abs() < 1e-15);
        assert!((c.stiffness - 2.0 * 0.02 / 40.0).abs() < 1e-17);
        assert!(Coefficients::through([5.0, 5.0], z).is_none());
    }

    #[test]
    fn ratios_that_need_negative_damping_are_refused() {
        let spec =
            RayleighSpec { frequencies: Some([1.0, 10.0]), ratios: Some([0.01, 0.2]), ..Default::default() };
        let issues = spec.validate(&KeyPath::root().key("damping").key("system"));
        assert_eq!(issues.len(), 1, "{issues:?}");
        assert!(issues[0].message.contains("negative a₀"), "{}", issues[0].message);
        let both =
            RayleighSpec { mass_coefficient: Some(1.0), ratios: Some([0.01, 0.01]), ..Default::default() };
        assert!(!both.validate(&KeyPath::root()).is_empty());
    }
}
