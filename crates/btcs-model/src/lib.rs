//! # btcs-model — the model stage of btcs
//!
//! From descriptions (plain, serde-deserialisable structs) to an assembled linear structure
//! `M ü + C u̇ + K u = f(t)` with its moving loads and probes:
//!
//! * [`registry`] — the plugin registry every extension point reports to;
//! * [`element`] — beam finite elements ([`BeamElement`], [`EulerBernoulli`]);
//! * [`beam`], [`assembly`] — beams, supports, springs, damping; meshing and sparse assembly;
//! * [`rayleigh`] — Rayleigh damping of the track, the vehicles or the whole system;
//! * [`load`] — moving loads ([`Load`], [`MovingForce`], [`MovingHarmonicForce`]);
//! * [`probe`], [`response`] — what a run records, and the recorded histories;
//! * [`envelope`] — extremes over time along x (per node or support);
//! * [`linalg`], [`modes`] — sparse/banded solvers and natural modes.
//!
//! Units are SI throughout; z (and every displacement) is positive upward, x runs along the
//! track.
//!
//! ```
//! use btcs_model::{BeamSpec, EulerBernoulli, StructuralModel};
//! let beam: BeamSpec = toml::from_str(r#"
//!     name = "span"
//!     length = 25.0
//!     element_length = 1.0
//!     element = { type = "euler-bernoulli", youngs_modulus = 2.943e10, second_moment = 2.9, mass_per_length = 2303.0 }
//! "#).unwrap();
//! let model = StructuralModel::assemble(&[beam]).unwrap();
//! let f1 = model.natural_frequencies(1).unwrap()[0];
//! let exact = std::f64::consts::PI / (2.0 * 25.0f64.powi(2)) * (2.943e10 * 2.9 / 2303.0f64).sqrt();
//! assert!((f1 - exact).abs() / exact < 1e-4);
//! ```

// `deny`, not `forbid`: one call in `linalg` enters the fused-multiply-add sweep after the CPU
// was found to have the instruction; it carries its own `allow` and SAFETY note.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod assembly;
pub mod beam;
pub mod connection;
pub mod contact;
pub mod contact_law;
pub mod controls;
mod csv_input;
pub mod element;
pub mod envelope;
pub mod error;
pub mod foundation;
pub mod irregularity;
pub mod layer_stack;
pub mod linalg;
pub mod load;
pub mod model;
pub mod modes;
pub mod probe;
pub mod rayleigh;
pub mod registry;
pub mod response;
pub mod share;
pub mod static_profile;
pub mod timoshenko;
pub mod track;
pub mod trains;
pub mod vehicle;

pub use assembly::{MeshedBeam, StructuralModel, StructureInput};
pub use beam::{BeamSpec, Damping, EndCondition, PointSpring};
pub use controls::{Control, ControlsSpec};
pub use element::{BeamElement, EulerBernoulli};
pub use envelope::EnvelopeSpec;
pub use error::{Issue, KeyPath, ModelError};
pub use foundation::{FoundationLaw, ReferenceRegion};
pub use load::{Load, MovingForce, MovingHarmonicForce};
pub use model::{Model, ModelSpec, StructureSpec};
pub use probe::{ProbeSpec, Quantity};
pub use rayleigh::{DampingSpec, RayleighSpec};
pub use response::{BodyPoint, BodyPosition, Channel, ChannelKind, ProbeRecorder, Response};
pub use share::Share;
pub use timoshenko::Timoshenko;
pub use track::{BridgeSpec, TrackSpec, ZoneSpec};
pub use vehicle::{ContactLaw, Irregularity, Vehicle};

/// Re-exported so downstream plugin crates use the same versions as the registry.
pub use {inventory, schemars, typetag};
