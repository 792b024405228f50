//! # btcs — bridge–track–car system dynamics
//!
//! The facade of the btcs engine: it re-exports the stage crates and puts them in a row.
//!
//! | stage | crate | extension points |
//! |---|---|---|
//! | model assembly | [`model`] (`btcs-model`) | [`model::BeamElement`], [`model::Load`] |
//! | time integration | [`integrators`] (`btcs-integrators`) | [`integrators::Integrator`] |
//! | criteria | [`criteria`] (`btcs-criteria`) | [`criteria::Criterion`] |
//! | optimisation | [`opt`] (`btcs-opt`) | [`opt::Problem`], [`opt::Optimizer`] |
//!
//! A [`Scenario`] (one TOML or JSON file, see [`diagnostics::load`]) describes a run;
//! [`simulate`] runs it; [`output::write_run`] writes the output contract.
//!
//! ```no_run
//! let scenario = btcs::diagnostics::load("examples/verification/fryba.toml".as_ref())?;
//! let outcome = btcs::simulate(&scenario)?;
//! btcs::output::write_run("out/fryba".as_ref(), &outcome, &scenario.title)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod diagnostics;
pub mod optimise;
pub mod out_dir;
pub mod output;
pub mod overrides;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod pipeline;
pub mod scenario;
mod schema_check;
pub mod source;
pub mod statics;
pub mod study;
pub mod table;

pub use btcs_criteria as criteria;
pub use btcs_integrators as integrators;
pub use btcs_model as model;
pub use btcs_opt as opt;
pub use pipeline::{Outcome, Prepared, RecordSink, RunError, prepare, simulate};
pub use scenario::{AnalysisSpec, OutputSpec, Scenario};
