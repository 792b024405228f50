//! The schemes: each file is a scheme's parameters, their checks and its
//! [`ImplicitScheme`](crate::scheme::ImplicitScheme); the stepping is shared (`implicit.rs`).

pub mod generalised_alpha;
pub mod hht;
pub mod newmark;
