//! Controlling functions act where they should: α(x) scales the deck sections (EI α⁴, m α²),
//! γ(x) the pad stiffness, δ(x) the sleeper positions.

mod common;

use common::Edit;

use btcs::integrators::static_equilibrium;
use btcs::model::linalg::SolverChoice;
use btcs::model::{BeamSpec, Control, StructuralModel};
use common::parse;

#[test]
fn alpha_scales_frequencies_linearly() {
    // f ∝ √(EI/m) ∝ √(α⁴/α²) = α.
    let s = parse(
        r#"speed = 1.0
        [analysis]
        time_step = 1e-3
        [[structure.beams]]
        name = "deck"
        spans = [32.0, 32.0]
        continuous = false
        element_length = 0.5
        element = { type = "euler-bernoulli", youngs_modulus = 3.45e10, second_moment = 5.4735, mass_per_length = 17000.0 }"#,
    );
    let mut spec: BeamSpec = s.structure.beams[0].clone();
    let f1 = StructuralModel::assemble(std::slice::from_ref(&spec)).unwrap().natural_frequencies(2).unwrap();
    spec.section_scale = Some(Control::constant(1.2));
    let f2 = StructuralModel::assemble(&[spec.clone()]).unwrap().natural_frequencies(2).unwrap();
    for (a, b) in f1.iter().zip(&f2) {
        assert!((b / a - 1.2).abs() < 1e-9, "{b} / {a}");
    }
    // α on the second span only: the first span keeps its frequency, the second scales.
    spec.section_scale = Some(Control {
        knots: vec![0.0, 32.0],
        values: vec![1.0, 1.2],
        interpolation: btcs::model::controls::Interpolation::Constant,
        ..Control::constant(1.0)
    });
    let f3 = StructuralModel::assemble(&[spec]).unwrap().natural_frequencies(2).unwrap();
    assert!((f3[0] / f1[0] - 1.0).abs() < 1e-9 && (f3[1] / f1[0] - 1.2).abs() < 1e-9, "{f3:?}");
}

/// Static rail deflection under 100 kN at x = 30.3 m on pads of stiffness `pad_k`, with
/// `extra` (controls) and `zones` (default one 60 m embankment).
fn rail_deflection_in(extra: &str, pad_k: f64, zones: &str) -> f64 {
    let s = parse(&format!(
        r#"speed = 1.0
        [track]
        rail = {{ type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }}
        pad = {{ type = "kelvin-voigt", stiffness = {pad_k:e} }}
        {extra}
        {zones}
        [[loads]]
        type = "moving-force"
        load = 1.0e5
        start = 30.3
        [analysis]
        time_step = 1e-4
        duration = 1e-4"#
    ));
    let model = btcs::prepare(&s).unwrap().model;
    let u = static_equilibrium(&model, 0.0, SolverChoice::Auto).unwrap();
    -model.structure.beam_point_terms(0, 30.3).unwrap().iter().map(|&(d, w)| w * u[d]).sum::<f64>()
}

fn rail_deflection(extra: &str, pad_k: f64) -> f64 {
    rail_deflection_in(extra, pad_k, "[[zones]]\nname = \"e\"\nlength = 60.0")
}

#[test]
fn gamma_multiplies_the_pad_stiffness() {
    let doubled = rail_deflection("", 6.0e7);
    let gamma = rail_deflection("[controls.gamma]\nknots = [0.0]\nvalues = [2.0]", 3.0e7);
    assert!((doubled - gamma).abs() < 1e-12 * doubled, "{doubled} vs {gamma}");
    // A softer zone under the load deflects more.
    let soft = rail_deflection(
        "[controls.gamma]\nknots = [25.0, 28.0, 33.0, 36.0]\nvalues = [1.0, 0.5, 0.5, 1.0]",
        6.0e7,
    );
    assert!(soft > 1.2 * doubled);
}

#[test]
fn delta_places_the_sleepers() {
    let s = parse(
        r#"speed = 1.0
        [track]
        rail = { type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }
        sleeper_mass = 125.0
        pad = { type = "kelvin-voigt", stiffness = 6.5e7 }
        subgrade = { type = "kelvin-voigt", stiffness = 1.0e8 }
        [controls.delta]
        knots = [0.0, 60.0]
        values = [0.6, 0.5]
        [[zones]]
        name = "e"
        length = 60.0
        [analysis]
        time_step = 1e-4
        duration = 1e-4"#,
    );
    let model = btcs::prepare(&s).unwrap().model;
    let xs: Vec<f64> = model.structure.masses.iter().filter(|m| m.group == "sleeper").map(|m| m.x).collect();
    assert!((xs[0] - 0.3).abs() < 1e-12);
    let delta = s.controls.delta.as_ref().unwrap();
    for w in xs.windows(2) {
        assert!((w[1] - w[0] - delta.at(w[0])).abs() < 1e-12);
    }
    // Spacing falls from 0.6 to 0.5 m: about 60 / 0.55 sleepers.
    assert!((xs.len() as f64 - 60.0 / 0.55).abs() < 2.0, "{}", xs.len());
    // Every sleeper sits on a rail node.
    let rail = &model.structure.beams[0];
    let nodes = rail.node_positions();
    assert!(xs.iter().all(|x| nodes.iter().any(|n| (n - x).abs() < 1e-9)));
}

#[test]
fn controls_by_zone_name() {
    // γ per zone (constant over each zone) equals the same function given by knots.
    let zones = "[[zones]]\nname = \"a\"\nlength = 20.0\n[[zones]]\nname = \"b\"\nlength = 20.0\n[[zones]]\nname = \"c\"\nlength = 20.0";
    let run = |controls: &str| rail_deflection_in(controls, 6.0e7, zones);
    let by_zone = run("[controls.gamma]\nzones = [\"a\", \"b\", \"c\"]\nvalues = [1.0, 0.5, 1.0]");
    let by_knots = run(
        "[controls.gamma]\nknots = [0.0, 20.0, 40.0]\nvalues = [1.0, 0.5, 1.0]\ninterpolation = \"constant\"",
    );
    assert_eq!(by_zone, by_knots);
    let err = btcs::diagnostics::parse(
        &format!("speed = 1.0\n[track]\nrail = {{ type = \"euler-bernoulli\", youngs_modulus = 2e11, second_moment = 3e-5, mass_per_length = 60.0 }}\npad = {{ type = \"kelvin-voigt\", stiffness = 6.0e7 }}\n[controls.gamma]\nzones = [\"a\", \"bridge\"]\nvalues = [1.0, 0.5]\n{zones}\n[analysis]\ntime_step = 1e-4"),
        "z.toml",
        btcs::diagnostics::Format::Toml,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("controls.gamma.zones[1]") && err.contains("no zone named `bridge`"), "{err}");
}

/// Inconsistent bounds of a controlling function get plain, located messages (issue #13,
/// item 3): before, `lower > upper` was reported against every value as "outside the bounds
/// [Some(3.0), Some(0.3)]" and a NaN bound passed (it bounds nothing).
#[test]
fn inconsistent_bounds_are_named_plainly() {
    let crh = include_str!("../examples/train/crh-bridge-400.toml");
    let messages =
        |text: &str| match btcs::diagnostics::parse(text, "c.toml", btcs::diagnostics::Format::Toml) {
            Err(btcs::diagnostics::ScenarioError::Invalid { diagnostics, .. }) => {
                diagnostics.into_iter().map(|d| format!("{}: {}", d.key, d.message)).collect::<Vec<_>>()
            }
            other => panic!("expected diagnostics, got {other:?}"),
        };
    let swapped = messages(&crh.edit("lower = 0.3", "lower = 3.0").edit("upper = 3.0", "upper = 0.3"));
    assert_eq!(swapped, ["controls.gamma.lower: the lower bound 3 exceeds the upper bound 0.3"]);
    let nan = messages(&crh.edit("lower = 0.3", "lower = nan"));
    assert_eq!(nan, ["controls.gamma.lower: the lower bound must be a finite number"]);
    let narrow = messages(&crh.edit("upper = 3.0", "upper = 0.9"));
    assert!(
        narrow.iter().any(|m| m == "controls.gamma.values[0]: 1 lies outside the bounds [0.3, 0.9]"),
        "{narrow:?}"
    );
}
