//! A plugin from a crate outside the engine (`examples/custom-plugin`), selected from a
//! scenario file: it is registered, parsed, validated and run like a built-in one.

mod common;

use common::Edit;

use common::FrybaCase;

#[test]
fn lumped_mass_plugin_runs_from_a_scenario_file() {
    btcs_example_plugin::link();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/custom-plugin/scenario.toml");
    let s = btcs::diagnostics::load(path.as_ref()).expect("scenario with the external plugin parses");
    let out = btcs::simulate(&s).unwrap();
    let case = FrybaCase { length: 25.0, ei: 2.943e10 * 2.9, mass: 2303.0, force: 1.0e5, speed: 100.0 };
    let w = &out.response.channel("midspan_w").unwrap().values;
    let peak = w.iter().cloned().fold(0.0, f64::min);
    let reference = out.response.time.iter().map(|&t| case.series(12.5, t, 200)).fold(0.0, f64::min);
    assert!((peak - reference).abs() / reference.abs() < 0.01, "{peak} vs {reference}");

    // Lumped mass under-estimates and consistent mass over-estimates the frequencies.
    let lumped = btcs::prepare(&s).unwrap().model.structure.natural_frequencies(3).unwrap();
    let consistent_text =
        std::fs::read_to_string(path).unwrap().edit("lumped-mass-euler-bernoulli", "euler-bernoulli");
    let c = btcs::diagnostics::parse(&consistent_text, "c.toml", btcs::diagnostics::Format::Toml).unwrap();
    let consistent = btcs::prepare(&c).unwrap().model.structure.natural_frequencies(3).unwrap();
    for j in 0..3 {
        let exact = case.omega(j + 1) / (2.0 * std::f64::consts::PI);
        assert!(
            lumped[j] < exact && exact < consistent[j],
            "mode {}: {} < {exact} < {}",
            j + 1,
            lumped[j],
            consistent[j]
        );
    }
}
