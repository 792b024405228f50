//! What the benches share.

/// `examples/track/bridge-zone.toml` with linear layers: Kelvin–Voigt pads and ballast
/// instead of the direction-dependent pads and the tensionless ballast.
pub fn linear_bridge_zone() -> String {
    include_str!("../../examples/track/bridge-zone.toml")
        .replace(
            r#"pad = { type = "direction-dependent", stiffness = 6.5e7, damping = 7.5e4, friction = 5.0e3 }"#,
            r#"pad = { type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }"#,
        )
        .replace(
            r#"type = "tensionless", stiffness = 1.3775e8"#,
            r#"type = "kelvin-voigt", stiffness = 1.3775e8"#,
        )
}
