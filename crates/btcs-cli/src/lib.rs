//! The study runners and figures behind the `btcs` command line, as a library: the Python
//! package (`python/`) runs its sweeps and studies through the same code, so that both give
//! the same files. The resumable study loop itself is `btcs-opt`'s (`btcs_opt::study`); with
//! the `mpi` feature, `cluster` spreads its evaluations over the ranks of an MPI job.

#![forbid(unsafe_code)]

#[cfg(feature = "mpi")]
pub mod cluster;
pub mod montecarlo;
pub mod optimise;
pub mod plot;
pub mod plugins;
pub mod spread;
pub mod sweep;
