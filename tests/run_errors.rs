//! Numerical failure stops with the time, the place and the subsystem — never a panic or a
//! silent garbage result.

mod common;

#[test]
fn divergence_names_time_beam_and_position() {
    // Forces of 2e308 N overflow to infinity as soon as the harmonic part adds to the static
    // part: the step that meets them must stop the run and say where.
    let text = include_str!("../examples/verification/fryba.toml").replace(
        "type = \"moving-force\"\nload = 1.0e5",
        "type = \"moving-harmonic-force\"\nload = 1.0e308\namplitude = 1.0e308\nfrequency = 1.0",
    );
    let s = common::parse(&text);
    let err = btcs::simulate(&s).expect_err("must not succeed").to_string();
    assert!(err.contains("numerical divergence at t = "), "{err}");
    assert!(err.contains("beam `bridge`, x = "), "{err}");
}

#[test]
fn unstable_explicit_like_scheme_is_refused_before_running() {
    let text = include_str!("../examples/verification/fryba.toml")
        .replace(r#"variant = "average-acceleration""#, r#"beta = 0.0"#);
    // β = 0 is rejected by validation with the key named.
    match btcs::diagnostics::parse(&text, "t.toml", btcs::diagnostics::Format::Toml) {
        Err(btcs::diagnostics::ScenarioError::Invalid { diagnostics, .. }) => {
            assert!(diagnostics.iter().any(|d| d.key == "analysis.integrator.beta"), "{diagnostics:?}")
        }
        other => panic!("{other:?}"),
    }
}
