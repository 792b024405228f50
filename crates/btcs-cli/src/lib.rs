//! The study runners and figures behind the `btcs` command line, as a library: the Python
//! package (`python/`) runs its sweeps and studies through the same code, so that both give
//! the same files. (The resumable study loop moves into `btcs-opt` with the MPI work; until
//! then it lives here.)

#![forbid(unsafe_code)]

pub mod montecarlo;
pub mod optimise;
pub mod plot;
pub mod plugins;
pub mod sweep;
