//! The plugin registry: every registered example deserialises into its extension point and
//! passes the scenario schema, and the engine's plugins (and the example crate's) are there.

use btcs::criteria::Criterion;
use btcs::integrators::Integrator;
use btcs::model::registry::{kind, plugins};
use btcs::model::{BeamElement, FoundationLaw, Load};

fn deserialise(kind: &str, example: &str) -> Result<String, String> {
    let text = format!("x = {example}");
    #[derive(serde::Deserialize)]
    struct Wrap<T> {
        x: T,
    }
    fn read<T: serde::de::DeserializeOwned + std::fmt::Debug>(t: &str) -> Result<String, String> {
        toml::from_str::<Wrap<T>>(t).map(|w| format!("{:?}", w.x)).map_err(|e| e.to_string())
    }
    match kind {
        kind::BEAM_ELEMENT => read::<Box<dyn BeamElement>>(&text),
        kind::LOAD => read::<Box<dyn Load>>(&text),
        kind::INTEGRATOR => read::<Box<dyn Integrator>>(&text),
        kind::CRITERION => read::<Box<dyn Criterion>>(&text),
        kind::FOUNDATION_LAW => read::<Box<dyn FoundationLaw>>(&text),
        btcs::model::vehicle::kinds::VEHICLE => read::<Box<dyn btcs::model::Vehicle>>(&text),
        btcs::model::vehicle::kinds::CONTACT_LAW => read::<Box<dyn btcs::model::ContactLaw>>(&text),
        btcs::model::vehicle::kinds::IRREGULARITY => read::<Box<dyn btcs::model::Irregularity>>(&text),
        other => Err(format!("no test deserialiser for plugin kind `{other}`: add it here")),
    }
}

#[test]
fn every_example_deserialises_and_matches_its_name() {
    btcs_example_plugin::link();
    let all = plugins();
    assert!(all.len() >= 6);
    for d in all {
        let parsed =
            deserialise(d.kind, d.example).unwrap_or_else(|e| panic!("{} `{}`: {e}", d.kind, d.name));
        let table: toml::Value =
            toml::from_str::<toml::Table>(&format!("x = {}", d.example)).unwrap()["x"].clone();
        assert_eq!(table["type"].as_str(), Some(d.name), "example of `{}` selects another plugin", d.name);
        assert!(!parsed.is_empty());
    }
}

#[test]
fn engine_and_external_plugins_are_registered() {
    btcs_example_plugin::link();
    let names: Vec<(&str, &str)> = plugins().iter().map(|d| (d.kind, d.name)).collect();
    for expected in [
        (kind::BEAM_ELEMENT, "euler-bernoulli"),
        (kind::BEAM_ELEMENT, "lumped-mass-euler-bernoulli"),
        (kind::LOAD, "moving-force"),
        (kind::LOAD, "moving-harmonic-force"),
        (kind::INTEGRATOR, "newmark"),
        (kind::INTEGRATOR, "hht-alpha"),
        (kind::CRITERION, "probe-statistic"),
        (kind::FOUNDATION_LAW, "kelvin-voigt"),
        (kind::FOUNDATION_LAW, "tensionless"),
        (kind::FOUNDATION_LAW, "direction-dependent"),
        (kind::FOUNDATION_LAW, "bilinear"),
    ] {
        assert!(names.contains(&expected), "{expected:?} missing from {names:?}");
    }
    let mut sorted = names.clone();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len(), "duplicate plugin names");
}

#[test]
fn schema_lists_every_plugin_with_units() {
    let schema = btcs::diagnostics::scenario_schema().to_string();
    for name in [
        "euler-bernoulli",
        "moving-force",
        "moving-harmonic-force",
        "newmark",
        "hht-alpha",
        "probe-statistic",
    ] {
        assert!(schema.contains(&format!("\"const\":\"{name}\"")), "{name} not in schema");
    }
    for unit in ["Pa", "m⁴", "kg/m", "m/s", "N"] {
        assert!(schema.contains(unit), "unit {unit} missing from descriptions");
    }
}
