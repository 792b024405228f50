//! Rayleigh damping of the whole system, the track and the vehicles (`[damping]`,
//! docs/damping.md): modal ratios against ζ(ω) = a₀/2ω + a₁ω/2, scopes against each other,
//! and a coupled run against the same dampers written out.

mod common;

use std::f64::consts::PI;

use btcs::model::linalg::{SparseMatrix, entries};
use common::{Edit, parse};

/// Dense copy of a sparse matrix (both triangles are stored).
fn dense(a: &SparseMatrix) -> nalgebra::DMatrix<f64> {
    let mut d = nalgebra::DMatrix::zeros(a.nrows(), a.ncols());
    for (i, j, v) in entries(a) {
        d[(i, j)] += v;
    }
    d
}

/// The modal damping ratios `φᵀCφ / 2ω` (φ mass-normalised) of the elastic modes of
/// `(M, C, K)`, with their circular frequencies.
fn modal_ratios(
    m: &nalgebra::DMatrix<f64>,
    c: &nalgebra::DMatrix<f64>,
    k: &nalgebra::DMatrix<f64>,
) -> Vec<(f64, f64)> {
    let l = m.clone().cholesky().expect("M positive definite").l();
    let li = l.try_inverse().unwrap();
    let eig = nalgebra::SymmetricEigen::new(&li * k * li.transpose());
    let mut out = Vec::new();
    for (i, &w2) in eig.eigenvalues.iter().enumerate() {
        let phi = li.transpose() * eig.eigenvectors.column(i);
        let w = w2.max(0.0).sqrt();
        // Rigid-body modes (a free car) have no ratio.
        if w > 1.0 {
            out.push((w, (phi.transpose() * c * &phi)[(0, 0)] / (2.0 * w)));
        }
    }
    out
}

const BEAM: &str = r#"speed = 10.0
[[structure.beams]]
name = "span"
length = 20.0
element_length = 1.0
element = { type = "euler-bernoulli", youngs_modulus = 3.0e10, second_moment = 2.0, mass_per_length = 15000.0 }
[[loads]]
type = "moving-force"
load = -1.0e5
[analysis]
time_step = 1e-3
[damping]
system = { frequencies = [4.0, 60.0], ratios = [0.02, 0.03] }
"#;

#[test]
fn a_beam_under_system_rayleigh_damping_has_the_modal_ratios_of_the_formula() {
    let scenario = parse(BEAM);
    let p = btcs::prepare(&scenario).unwrap();
    let s = &p.model.structure;
    let (m, c, k) = (dense(&s.mass), dense(&s.damping), dense(&s.stiffness));
    // The coefficients through (ω₁, ζ₁), (ω₂, ζ₂), solved here by hand.
    let (w1, w2, z1, z2) = (2.0 * PI * 4.0, 2.0 * PI * 60.0, 0.02, 0.03);
    let a1 = 2.0 * (z2 * w2 - z1 * w1) / (w2 * w2 - w1 * w1);
    let a0 = 2.0 * z1 * w1 - a1 * w1 * w1;
    let ratios = modal_ratios(&m, &c, &k);
    assert!(ratios.len() >= 10);
    let mut worst: f64 = 0.0;
    for &(w, zeta) in &ratios {
        let expected = a0 / (2.0 * w) + a1 * w / 2.0;
        worst = worst.max((zeta - expected).abs() / expected);
    }
    println!("beam: {} modes, worst relative error of ζ {worst:.2e}", ratios.len());
    // Round-off only: C is a₀M + a₁K to the last digits; the dense eigenvectors of a pencil
    // whose frequencies span four decades carry ~1e-11 (measured 4.2e-11).
    common::check_error("beam, system Rayleigh, modal ζ", worst, 1e-9, 4e-10);
}

/// A 10-DOF car on a short beam, with `[damping]` as given.
fn car_scenario(damping: &str) -> String {
    format!(
        r#"speed = 50.0
        gravity = 9.81
        [[structure.beams]]
        name = "rail"
        length = 40.0
        element_length = 0.5
        element = {{ type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }}
        springs = [{{ x = 10.0, stiffness = 1e8 }}, {{ x = 20.0, stiffness = 1e8 }}, {{ x = 30.0, stiffness = 1e8 }}]
        left_end = "pinned"
        right_end = "pinned"
        [[vehicles]]
        start = 25.0
        vehicle = {{ type = "car", body_mass = 47800.0, body_pitch_inertia = 1.958e6, bogie_mass = 3500.0, bogie_pitch_inertia = 1715.0, wheelset_mass = 1800.0, primary_stiffness = 2.4e6, primary_damping = 2.0e4, secondary_stiffness = 0.7e6, secondary_damping = 4.0e4, bogie_distance = 17.375, axle_base = 2.5 }}
        [analysis]
        time_step = 1e-4
        duration = 0.01
        {damping}"#
    )
}

#[test]
fn a_car_under_vehicle_rayleigh_damping_gains_the_modal_ratios_of_the_formula() {
    let (a0, a1) = (0.8, 2.0e-3);
    let block = |text: &str| {
        let scenario = parse(text);
        let p = btcs::prepare(&scenario).unwrap();
        let s = &p.model.structure;
        let dofs = s.vehicles[0].dofs.clone();
        let pick = |a: &SparseMatrix| {
            let d = dense(a);
            nalgebra::DMatrix::from_fn(dofs.len(), dofs.len(), |i, j| d[(dofs[i], dofs[j])])
        };
        (pick(&s.mass), pick(&s.damping), pick(&s.stiffness), s.damping.clone())
    };
    let (m, c0, k, _) = block(&car_scenario(""));
    let (m1, c1, k1, _) = block(&car_scenario(&format!(
        "[damping]\nvehicles = {{ mass_coefficient = {a0}, stiffness_coefficient = {a1} }}"
    )));
    assert_eq!((&m, &k), (&m1, &k1), "Rayleigh damping changes C only");
    // The added damping, projected on the car's undamped modes (its suspension dampers make
    // the full C non-classical; the increment alone is a₀M + a₁K).
    let added = &c1 - &c0;
    let ratios = modal_ratios(&m, &added, &k);
    // Off the rail a car has four zero-energy motions: its bounce and pitch as one rigid
    // body, and each bogie pitching with its two wheelsets (the primary springs unstrained,
    // the secondary acting at the bogie's centre).
    assert_eq!(ratios.len(), 6, "10 DOFs less four zero-energy motions");
    let worst = ratios
        .iter()
        .map(|&(w, z)| (z - (a0 / (2.0 * w) + a1 * w / 2.0)).abs() / (a0 / (2.0 * w) + a1 * w / 2.0))
        .fold(0.0, f64::max);
    println!("car: modal ζ of the added damping, worst relative error {worst:.2e}");
    common::check_error("car, vehicle Rayleigh, modal ζ", worst, 1e-9, 1e-13);
    // And nothing outside the vehicle's block changed.
    let (_, _, _, full0) = block(&car_scenario(""));
    let (_, _, _, full1) = block(&car_scenario(&format!(
        "[damping]\nvehicles = {{ mass_coefficient = {a0}, stiffness_coefficient = {a1} }}"
    )));
    let (d0, d1) = (dense(&full0), dense(&full1));
    let plain = parse(&car_scenario(""));
    let dofs = &btcs::prepare(&plain).unwrap().model.structure.vehicles[0].dofs;
    for i in 0..d0.nrows() {
        for j in 0..d0.ncols() {
            if !(dofs.contains(&i) && dofs.contains(&j)) {
                assert_eq!(d0[(i, j)], d1[(i, j)], "entry ({i}, {j}) outside the car");
            }
        }
    }
}

/// A car over a linear track onto a one-span bridge, with `[damping]` and the deck's damping.
fn bridge_scenario(damping: &str, deck_damping: &str) -> String {
    let text = common::car_over_track(
        r#"{ type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }"#,
        r#"{ type = "kelvin-voigt", stiffness = 1.3775e8, damping = 5.88e4 }"#,
        60.0,
        5.0,
        0.0,
        0.02,
    );
    let zones = r#"[[zones]]
        name = "embankment"
        length = 20.0
        [[zones]]
        name = "bridge"
        bridge = { spans = [20.0], element = { type = "euler-bernoulli", youngs_modulus = 3.0e10, second_moment = 1.0, mass_per_length = 8000.0 } DECK }
        [[zones]]
        name = "far"
        length = 20.0"#
        .replace("DECK", deck_damping);
    let text = text.edit("[[zones]]\n        name = \"embankment\"\n        length = 60.0", &zones);
    format!("{text}\n{damping}")
}

#[test]
fn the_system_scope_is_the_track_vehicles_and_decks_scopes_together() {
    let (a0, a1) = (0.5, 1.5e-4);
    let coefficients = format!("{{ mass_coefficient = {a0}, stiffness_coefficient = {a1} }}");
    let c_of = |text: &str| {
        let scenario = parse(text);
        dense(&btcs::prepare(&scenario).unwrap().model.structure.damping)
    };
    let whole = c_of(&bridge_scenario(&format!("[damping]\nsystem = {coefficients}"), ""));
    let parts = c_of(&bridge_scenario(
        &format!("[damping]\ntrack = {coefficients}\nvehicles = {coefficients}"),
        &format!(", damping = {coefficients}"),
    ));
    let none = c_of(&bridge_scenario("", ""));
    let scale = whole.abs().max();
    let difference = (&whole - &parts).abs().max() / scale;
    println!("C(system) vs C(track + vehicles + deck): {difference:.2e} of max |C| = {scale:.3e}");
    common::check_error("system scope = sum of the scopes", difference, 1e-12, 1e-15);
    // It does add something everywhere a scope reaches.
    assert!((&whole - &none).abs().max() > 1e-3 * scale);
}

#[test]
fn system_stiffness_proportional_damping_equals_the_dampers_written_out() {
    // a₁ on everything: the beam's own a₁K (its springs included), a dashpot a₁k beside every
    // suspension spring of the quarter car.
    let a1 = 2.0e-3;
    let (k_spring, k_s, c_s) = (5.0e7, 6.0e5, 2.0e4);
    let text = |beam_damping: &str, suspension_damping: f64, system: &str| {
        format!(
            r#"speed = 30.0
            gravity = 9.81
            [[structure.beams]]
            name = "beam"
            length = 24.0
            element_length = 0.5
            element = {{ type = "euler-bernoulli", youngs_modulus = 2.87e9, second_moment = 2.9, mass_per_length = 2303.0 }}
            springs = [{{ x = 12.0, stiffness = {k_spring:e} }}]
            {beam_damping}
            [[vehicles]]
            vehicle = {{ type = "sprung-mass", body_mass = 5750.0, wheel_mass = 600.0, stiffness = {k_s:e}, damping = {suspension_damping:e} }}
            start = 0.5
            [contact]
            law = {{ type = "hertz" }}
            irregularity = {{ type = "harmonic", amplitude = 5e-4, wavelength = 4.0 }}
            [analysis]
            time_step = 2e-4
            duration = 0.7
            [[probes]]
            name = "mid"
            x = 8.0
            quantity = "displacement"
            {system}"#
        )
    };
    let run = |t: String| btcs::simulate(&parse(&t)).unwrap().response;
    let rayleigh = run(text("", c_s, &format!("[damping]\nsystem = {{ stiffness_coefficient = {a1} }}")));
    let written = run(text(&format!("damping = {{ stiffness_coefficient = {a1} }}"), c_s + a1 * k_s, ""));
    let undamped = run(text("", c_s, ""));
    for name in ["mid", "vehicle1.wheel1.contact", "vehicle1.body.acceleration"] {
        let (a, b, u) = (
            &rayleigh.channel(name).unwrap().values,
            &written.channel(name).unwrap().values,
            &undamped.channel(name).unwrap().values,
        );
        let e = common::relative_rms_error(a, b);
        let effect = common::relative_rms_error(u, b);
        println!("{name}: Rayleigh vs written out {e:.2e} (the damping itself changes it by {effect:.2e})");
        // Same equations, assembled in another order: round-off and the nonlinear iteration's
        // tolerance (1e-6 relative per step) only.
        common::check_error(&format!("{name}, Rayleigh = written-out dampers"), e, 1e-6, 1e-8);
        assert!(effect > 1e-3, "{name}: the damping must matter for the comparison to mean anything");
    }
}

#[test]
fn damping_scopes_are_checked() {
    let bad = BEAM.edit(
        "system = { frequencies = [4.0, 60.0], ratios = [0.02, 0.03] }",
        "system = { frequencies = [60.0, 4.0], ratios = [0.02, 0.03] }\ntrack = { stiffness_coefficient = 1e-3 }\nvehicles = { mass_coefficient = 1.0, ratios = [0.01, 0.01] }",
    );
    let err =
        btcs::diagnostics::parse(&bad, "d.toml", btcs::diagnostics::Format::Toml).unwrap_err().to_string();
    for expected in [
        "damping.system.frequencies",
        "0 < f₁ < f₂",
        "damping.track",
        "no `[track]`",
        "damping.vehicles",
        "not both",
        "no vehicles",
    ] {
        assert!(err.contains(expected), "missing `{expected}` in:\n{err}");
    }
}

#[test]
fn the_bundled_transition_example_carries_its_rayleigh_damping() {
    // examples/track/soft-to-stiff.toml: 2 % at 2 Hz and at 80 Hz on the whole system; its
    // comment gives a₀ = 0.491 1/s, a₁ = 7.76e-5 s.
    let text = include_str!("../examples/track/soft-to-stiff.toml");
    let s = parse(text);
    let c = s.damping.resolved().system;
    assert!((c.mass - 0.4904).abs() < 1e-4 && (c.stiffness - 7.764e-5).abs() < 1e-8, "{c:?}");
    for (f, z) in [(2.0, 0.02), (80.0, 0.02)] {
        assert!((c.ratio_at(2.0 * PI * f) - z).abs() < 1e-15);
    }
    let with = btcs::simulate(&s).unwrap().response;
    let plain = parse(&text.edit("system = { frequencies = [2.0, 80.0], ratios = [0.02, 0.02] }", ""));
    let without = btcs::simulate(&plain).unwrap().response;
    let (a, b) = (
        &with.channel("car.body.acceleration").unwrap().values,
        &without.channel("car.body.acceleration").unwrap().values,
    );
    let change = common::relative_rms_error(a, b);
    println!("soft-to-stiff: Rayleigh damping changes the body acceleration by {change:.2e} (RMS)");
    assert!(change > 1e-3, "{change}");
}
