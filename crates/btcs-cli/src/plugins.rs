//! The plugin crates linked into the `btcs` binary.
//!
//! A plugin crate registers itself through `inventory`, but the linker drops a crate that the
//! binary never names — its plugins would vanish and scenarios would fail with "unknown
//! type". Every plugin crate outside the engine is therefore named here, once.

/// Keeps every plugin crate linked.
pub fn link_all() {
    #[cfg(feature = "example-plugin")]
    btcs_example_plugin::link();
}
