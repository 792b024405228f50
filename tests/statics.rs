//! The static analysis (`btcs static`, `btcs::statics`): Winkler's closed form on a fine mesh,
//! the tensionless bed's contact length, and the equilibrium of a whole track with a car.

mod common;

use std::f64::consts::PI;

use common::parse;

use common::{EB_RAIL, EI_RAIL, track};

/// A rail of `length` m at `le` m elements on a continuous bed `bed` (a law table), a force
/// `p` N standing at `x0` m, no gravity.
fn rail_on_bed(length: f64, le: f64, bed: &str, p: f64, x0: f64) -> String {
    track(length, le, EB_RAIL, &format!("formulation = \"continuous\"\nbed = {bed}"), p, x0, "")
}

#[test]
fn a_rail_on_a_winkler_bed_at_fine_elements_gives_the_closed_form() {
    // 40 m of rail at 0.02 m elements (2 001 nodes), 3e7 N/m per support every 0.6 m:
    // k = 5e7 N/m², β = (k/4EI)^¼ = 1.17 1/m; w₀ = Pβ/2k, M₀ = P/4β under the load
    // (Hetényi 1946), the ends 20 m = 23/β away (e^{-βx} ≈ 7e-11).
    let (ks, spacing, p) = (3.0e7, 0.6, 1.0e5);
    let k = ks / spacing;
    let beta = (k / (4.0 * EI_RAIL)).powf(0.25);
    let text =
        rail_on_bed(40.0, 0.02, &format!("{{ type = \"kelvin-voigt\", stiffness = {ks:e} }}"), p, 20.0);
    let out = btcs::statics::static_analysis(&parse(&text)).unwrap();
    let rail = &out.profile.beams[0];
    assert_eq!(rail.beam, "rail");
    assert_eq!(rail.x.len(), 2001);
    let mid = rail.x.iter().position(|&x| (x - 20.0).abs() < 1e-9).unwrap();
    let (w0, m0) = (-rail.displacement[mid], rail.moment[mid]);
    let (exact_w, exact_m) = (p * beta / (2.0 * k), p / (4.0 * beta));
    let (ew, em) = ((w0 - exact_w).abs() / exact_w, (m0 - exact_m).abs() / exact_m);
    println!("w₀ {w0:.6e} vs {exact_w:.6e} ({ew:.2e}); M₀ {m0:.6e} vs {exact_m:.6e} N m ({em:.2e})");
    // The whole line, at every node: w(x) = w₀ e^{-β|ξ|}(cos β|ξ| + sin β|ξ|).
    let worst = rail
        .x
        .iter()
        .zip(&rail.displacement)
        .map(|(&x, &w)| {
            let b = beta * (x - 20.0).abs();
            (w + exact_w * (-b).exp() * (b.cos() + b.sin())).abs()
        })
        .fold(0.0, f64::max)
        / exact_w;
    println!("deflection line: worst node error {worst:.2e} of w₀");
    // Cubic elements of 0.02 m ≈ 1/270 of the wavelength 2π/β: the discretisation error of
    // w is far below round-off, which sets the floor here — EI/le³ = 8e11 N/m against a bed
    // share of 1e6 N/m makes K u cancel ~1e6-fold (measured 3.6e-9 for w, 3.1e-9 for the
    // balance; the same with a step of iterative refinement). The moment, a second
    // derivative averaged over the two elements at the node, carries O(le): 9.2e-5.
    common::check_error("Winkler w₀ (0.02 m elements)", ew, 1e-4, 4e-8);
    common::check_error("Winkler line (0.02 m elements)", worst, 1e-4, 4e-8);
    common::check_error("Winkler M₀ (0.02 m elements)", em, 1e-3, 4e-4);
    // Equilibrium: the bed carries the load, all of it.
    let totals = out.profile.layer_totals();
    assert_eq!(totals.len(), 1);
    let balance = (totals[0].1 - p).abs() / p;
    println!("bed total {:.9e} N vs P {p:e} ({balance:.1e})", totals[0].1);
    common::check_error("bed carries P", balance, 1e-6, 4e-8);
}

#[test]
fn a_tensionless_bed_lifts_beyond_its_contact_length() {
    // A weightless rail on a tensionless Winkler bed under P touches it over |ξ| < π/2β
    // (the lifted parts straight and unloaded; tests/track.rs checks the length against the
    // closed form as the mesh is refined): beyond, every support must report zero force.
    let (ks, spacing, p) = (3.0e7, 0.6, 2.0e5);
    let k = ks / spacing;
    let beta = (k / (4.0 * EI_RAIL)).powf(0.25);
    let text = rail_on_bed(40.0, 0.04, &format!("{{ type = \"tensionless\", stiffness = {ks:e} }}"), p, 20.0);
    let out = btcs::statics::static_analysis(&parse(&text)).unwrap();
    let first_open = out
        .profile
        .layers
        .iter()
        .filter(|l| l.x > 20.0)
        .find(|l| l.force == 0.0)
        .map(|l| l.x - 20.0)
        .expect("the bed lifts somewhere");
    let last_closed = out
        .profile
        .layers
        .iter()
        .filter(|l| l.x > 20.0 && l.x - 20.0 < first_open)
        .map(|l| l.x - 20.0)
        .fold(0.0, f64::max);
    println!(
        "tensionless bed: contact to {last_closed:.4} m, open from {first_open:.4} m; π/2β = {:.4} m, 3π/4β = {:.4} m",
        PI / (2.0 * beta),
        3.0 * PI / (4.0 * beta)
    );
    // The Gauss points bracket the contact edge, within an element of the closed form.
    assert!(last_closed < first_open && first_open - last_closed < 0.04);
    assert!((last_closed - PI / (2.0 * beta)).abs() < 0.04, "{last_closed} vs {}", PI / (2.0 * beta));
    assert!(out.profile.layers.iter().all(|l| l.force >= 0.0 && (l.force > 0.0) == (l.closure > 0.0)));
    // The iteration stops at its round-off floor (updates below 1e-6 of the largest
    // displacement that no longer halve: a Gauss point at the contact edge toggling), which
    // leaves that point's force out of balance: measured 9.1e-8 of P.
    let balance = (out.profile.layer_totals()[0].1 - p).abs() / p;
    common::check_error("tensionless bed carries P", balance, 1e-6, 1e-6);
}

#[test]
fn a_car_on_the_track_stands_on_its_weight_and_the_tracks() {
    // examples/track/soft-to-stiff.toml at rest: the subgrade carries to the ground the
    // weight of the rail, sleepers, ballast blocks and the car (one rail's half), exactly.
    let s = parse(include_str!("../examples/track/soft-to-stiff.toml"));
    let out = btcs::statics::static_analysis(&s).unwrap();
    let p = btcs::prepare(&s).unwrap();
    let weight = -p
        .model
        .self_weight
        .as_ref()
        .unwrap()
        .iter()
        .zip(&p.model.structure.dofs)
        .filter(|(_, l)| l.component == btcs::model::assembly::Component::Displacement)
        .map(|(f, _)| f)
        .sum::<f64>();
    let totals = out.profile.layer_totals();
    let subgrade = totals.iter().find(|t| t.0 == "subgrade").unwrap().1;
    let balance = (subgrade - weight).abs() / weight;
    println!("subgrade carries {subgrade:.6e} N, the weight is {weight:.6e} N ({balance:.1e})");
    common::check_error("subgrade carries everything", balance, 1e-9, 4e-14);
    // The four wheels carry the car's weight (half of 48 + 2·3.2 + 4·2.4 t).
    let car = 0.5 * 9.81 * (48_000.0 + 2.0 * 3_200.0 + 4.0 * 2_400.0);
    let wheels: f64 = out.profile.wheels.iter().map(|w| w.force).sum();
    assert_eq!(out.profile.wheels.len(), 4);
    common::check_error("wheels carry the car", (wheels - car).abs() / car, 1e-9, 1e-11);
    // The pads carry the car and the rail; the ballast also the sleepers.
    let pad = totals.iter().find(|t| t.0 == "pad").unwrap().1;
    let rail_weight = 9.81 * 60.64 * 100.0;
    common::check_error("pads carry car + rail", (pad - car - rail_weight).abs() / pad, 1e-9, 1e-11);
}

#[test]
fn the_static_run_directory_holds_its_tables() {
    let dir = std::env::temp_dir().join(format!("btcs-static-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let text = include_str!("../examples/track/soft-to-stiff.toml");
    let s = parse(text);
    let p = btcs::prepare(&s).unwrap();
    let provenance = btcs::output::Provenance { scenario: &s, source: None, overrides: &[] };
    let out = btcs::statics::static_into(p, &dir, &provenance).unwrap();
    for f in ["beams.csv", "layers.csv", "wheels.csv", "summary.json", "provenance.json", ".btcs-output"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["analysis"], "static");
    let rail_min = summary["beams"]["rail"]["min"].as_f64().unwrap();
    let from_profile = out.profile.beams[0].displacement.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(rail_min, from_profile);
    assert_eq!(
        summary["layers"]["pad"]["supports"],
        out.profile.layers.iter().filter(|l| l.layer == "pad").count()
    );
    let rows = std::fs::read_to_string(dir.join("beams.csv")).unwrap().lines().count();
    assert_eq!(rows, 1 + out.profile.beams.iter().map(|b| b.x.len()).sum::<usize>());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sleeper_the_tangent_nearly_loses_is_set_down_not_thrown_away() {
    // A design of the full study (γ at 23 knots, δ, α per span) whose plain Newton iteration
    // diverged: at its sixth iterate a sleeper near x = 283.3 m had lifted off pad and
    // ballast, K's reference stiffness and the open connections' −k_ref cancelled to
    // round-off, and the step threw it 4e10 m (VALIDATION.md, "Static equilibrium"). The
    // guarded step redoes it on the reference stiffness; equilibrium follows.
    let mut s = parse(include_str!("../examples/paper/full-study.toml"));
    let free = [
        1.2, 1.8, 0.6, 0.5, 0.7, 0.5, 0.3, 0.5, 2.5, 1.4, 0.8, 1.6, 1.8, 1.8, 0.3, 0.4, 1.2, 0.3, 1.4, 0.4,
        1.8,
    ];
    use btcs::model::controls::ControlFunction;
    let gamma = s.controls.slot(ControlFunction::Gamma).as_mut().unwrap();
    gamma.values[1..22].copy_from_slice(&free);
    let delta = s.controls.slot(ControlFunction::Delta).as_mut().unwrap();
    delta.values[1..4].copy_from_slice(&[0.6282855452491306, 0.603498435561597, 0.6297450909092227]);
    let alpha = s.controls.slot(ControlFunction::Alpha).as_mut().unwrap();
    alpha.values.copy_from_slice(&[1.017845748514115, 0.9231157367888669, 1.0460473605821536]);
    let out = btcs::statics::static_analysis(&s).unwrap();
    // The pads carry the rail (60.64 kg/m over 600 m) and the standing train, whose wheels
    // carry its weight.
    let wheels: f64 = out.profile.wheels.iter().map(|w| w.force).sum();
    let rail = 9.81 * 60.64 * 600.0;
    let pad = out.profile.layer_totals().iter().find(|t| t.0 == "pad").unwrap().1;
    let largest = out.profile.beams.iter().flat_map(|b| &b.displacement).fold(0.0f64, |m, w| m.max(w.abs()));
    println!(
        "pads {pad:.6e} N, wheels + rail {:.6e} N ({:.1e}); largest deflection {largest:.3e} m",
        wheels + rail,
        (pad - wheels - rail).abs() / pad
    );
    common::check_error("pads carry the rail and the train", (pad - wheels - rail).abs() / pad, 1e-6, 1e-12);
    assert!(largest < 0.1, "a settled track, not a thrown sleeper: {largest} m");
}
