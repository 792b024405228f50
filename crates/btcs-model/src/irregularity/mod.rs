//! Vertical rail-top irregularities r(x): the extension point and the deterministic shapes;
//! random profiles from a spectrum in `random.rs`, measured ones in `measured.rs`
//! (docs/vehicles.md).

use std::fmt::Debug;

use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_positive};
use crate::register_plugin;

use crate::vehicle::kinds;

mod measured;
mod random;

pub use measured::MeasuredProfile;
pub use random::{RandomProfile, Spectrum};

/// A vertical rail-top irregularity r(x) (an extension point), m, positive up.
#[typetag::serde(tag = "type")]
pub trait Irregularity: Debug + DynClone + Send + Sync {
    /// Elevation of the rail top at x, m.
    fn elevation(&self, x: f64) -> f64;
    /// Slope r′(x) of the rail top (dimensionless). A wheel held on the rail (permanent
    /// contact) follows r with velocity v r′ and acceleration v² r″. Default: the central
    /// difference of [`elevation`](Self::elevation) over ±[`DERIVATIVE_STEP`].
    fn slope(&self, x: f64) -> f64 {
        let h = DERIVATIVE_STEP;
        (self.elevation(x + h) - self.elevation(x - h)) / (2.0 * h)
    }
    /// Curvature r″(x) of the rail top, 1/m. Default: the second central difference of
    /// [`elevation`](Self::elevation) over ±[`DERIVATIVE_STEP`].
    fn curvature(&self, x: f64) -> f64 {
        let h = DERIVATIVE_STEP;
        (self.elevation(x + h) - 2.0 * self.elevation(x) + self.elevation(x - h)) / (h * h)
    }
    /// The same irregularity drawn with another random seed (a study's load case); `None`
    /// for a deterministic one (the default), which a seed does not change.
    fn with_seed(&self, _seed: u64) -> Option<Box<dyn Irregularity>> {
        None
    }
    /// The random seed it is drawn with; `None` for a deterministic irregularity.
    fn seed(&self) -> Option<u64> {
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

/// Step of the default central differences of [`Irregularity::slope`] and
/// [`Irregularity::curvature`], m: a centimetre, well below the shortest wavelength a rail
/// profile is given for (about 1 m) and far above round-off.
pub const DERIVATIVE_STEP: f64 = 0.01;

dyn_clone::clone_trait_object!(Irregularity);
crate::plugin_slot_schema!(crate::irregularity::Irregularity, kinds::IRREGULARITY, "Irregularity");

/// A perfectly smooth rail.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Smooth {}

#[typetag::serde(name = "none")]
impl Irregularity for Smooth {
    fn elevation(&self, _x: f64) -> f64 {
        0.0
    }
    fn slope(&self, _x: f64) -> f64 {
        0.0
    }
    fn curvature(&self, _x: f64) -> f64 {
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
    fn slope(&self, x: f64) -> f64 {
        let k = 2.0 * std::f64::consts::PI / self.wavelength;
        self.amplitude * k * (k * x + self.phase).cos()
    }
    fn curvature(&self, x: f64) -> f64 {
        let k = 2.0 * std::f64::consts::PI / self.wavelength;
        -self.amplitude * k * k * (k * x + self.phase).sin()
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
    fn slope(&self, x: f64) -> f64 {
        let s = x - self.start;
        let k = 2.0 * std::f64::consts::PI / self.length;
        if (0.0..=self.length).contains(&s) { -0.5 * self.depth * k * (k * s).sin() } else { 0.0 }
    }
    /// Jumps by ±2π²·depth/length² at the dip's ends (its slope is continuous there).
    fn curvature(&self, x: f64) -> f64 {
        let s = x - self.start;
        let k = 2.0 * std::f64::consts::PI / self.length;
        if (0.0..=self.length).contains(&s) { -0.5 * self.depth * k * k * (k * s).cos() } else { 0.0 }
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
