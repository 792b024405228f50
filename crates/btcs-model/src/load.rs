//! Loads that move along the track at the scenario speed.
//!
//! A load is a group of axles: axle `k` sits `offsets[k]` metres behind the leading axle, which
//! is at `start` when `t = 0` and moves in +x at the speed `v`: `xₖ(t) = start + v t − offsetₖ`.
//! Each axle carries a vertical force (N, positive up). Axles off their beam carry nothing.

use std::fmt::Debug;

use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_non_negative};
use crate::register_plugin;
use crate::registry::kind;

/// A moving load (an extension point; see the module docs).
#[typetag::serde(tag = "type")]
pub trait Load: Debug + DynClone + Send + Sync {
    /// Name of the beam the load runs on; `None` = the first beam.
    fn beam(&self) -> Option<&str>;
    /// Global x of the leading axle at `t = 0`, m.
    fn start(&self) -> f64;
    /// Distances of the axles behind the leading axle, m (≥ 0).
    fn offsets(&self) -> &[f64];
    /// Vertical force of axle `axle` at time `t`, N, positive up (a weight is negative).
    fn force(&self, axle: usize, t: f64) -> f64;
    /// Semantic checks; `path` points at the load's table.
    fn validate(&self, path: &KeyPath) -> Vec<Issue>;
}

dyn_clone::clone_trait_object!(Load);
crate::plugin_slot_schema!(crate::load::Load, kind::LOAD, "Load");

fn default_offsets() -> Vec<f64> {
    vec![0.0]
}

fn validate_axles(v: &mut Vec<Issue>, path: &KeyPath, start: f64, offsets: &[f64]) {
    if !start.is_finite() {
        v.push(Issue::new(path.key("start"), "start must be finite (m)"));
    }
    if offsets.is_empty() {
        v.push(Issue::new(path.key("offsets"), "at least one axle offset is needed (m)"));
    }
    for (i, &o) in offsets.iter().enumerate() {
        require_non_negative(v, path.key("offsets").index(i), o, "axle offset behind the leading axle");
    }
}

/// Constant vertical forces: a force train.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MovingForce {
    /// Downward force of each axle, N (a 17 t axle is 1.668e5).
    pub load: f64,
    /// Axle distances behind the leading axle, m; default `[0.0]` (one axle).
    #[serde(default = "default_offsets")]
    pub offsets: Vec<f64>,
    /// Global x of the leading axle at t = 0, m; default 0.
    #[serde(default)]
    pub start: f64,
    /// Beam the forces run on; default the first beam.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam: Option<String>,
}

#[typetag::serde(name = "moving-force")]
impl Load for MovingForce {
    fn beam(&self) -> Option<&str> {
        self.beam.as_deref()
    }
    fn start(&self) -> f64 {
        self.start
    }
    fn offsets(&self) -> &[f64] {
        &self.offsets
    }
    fn force(&self, _axle: usize, _t: f64) -> f64 {
        -self.load
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if !self.load.is_finite() {
            v.push(Issue::new(path.key("load"), "load must be finite (N)"));
        }
        validate_axles(&mut v, path, self.start, &self.offsets);
        v
    }
}

register_plugin! {
    kind: kind::LOAD,
    name: "moving-force",
    ty: MovingForce,
    summary: "constant downward forces (one per axle) moving at the scenario speed",
    example: r#"{ type = "moving-force", load = 1.0e5, offsets = [0.0, 2.5] }"#,
}

/// Forces with a harmonic part, `F(t) = −(load + amplitude · sin(2π f t + phase))`: an
/// out-of-balance wheel or the classical harmonic moving load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MovingHarmonicForce {
    /// Static downward part of each axle force, N.
    #[serde(default)]
    pub load: f64,
    /// Amplitude of the harmonic downward part, N.
    pub amplitude: f64,
    /// Frequency f of the harmonic part, Hz.
    pub frequency: f64,
    /// Phase at t = 0, rad.
    #[serde(default)]
    pub phase: f64,
    /// Axle distances behind the leading axle, m; default `[0.0]`.
    #[serde(default = "default_offsets")]
    pub offsets: Vec<f64>,
    /// Global x of the leading axle at t = 0, m; default 0.
    #[serde(default)]
    pub start: f64,
    /// Beam the forces run on; default the first beam.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam: Option<String>,
}

#[typetag::serde(name = "moving-harmonic-force")]
impl Load for MovingHarmonicForce {
    fn beam(&self) -> Option<&str> {
        self.beam.as_deref()
    }
    fn start(&self) -> f64 {
        self.start
    }
    fn offsets(&self) -> &[f64] {
        &self.offsets
    }
    fn force(&self, _axle: usize, t: f64) -> f64 {
        -(self.load + self.amplitude * (2.0 * std::f64::consts::PI * self.frequency * t + self.phase).sin())
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        for (k, x) in [("load", self.load), ("amplitude", self.amplitude), ("phase", self.phase)] {
            if !x.is_finite() {
                v.push(Issue::new(path.key(k), format!("{k} must be finite")));
            }
        }
        require_non_negative(&mut v, path.key("frequency"), self.frequency, "frequency (Hz)");
        validate_axles(&mut v, path, self.start, &self.offsets);
        v
    }
}

register_plugin! {
    kind: kind::LOAD,
    name: "moving-harmonic-force",
    ty: MovingHarmonicForce,
    summary: "moving forces with a harmonic part: load + amplitude·sin(2πft + phase), downward",
    example: r#"{ type = "moving-harmonic-force", load = 0.0, amplitude = 1.0e4, frequency = 5.0 }"#,
}
