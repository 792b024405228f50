//! Verification against Frýba's closed-form solution for a constant force crossing a simply
//! supported Euler–Bernoulli beam (L. Frýba, *Vibration of Solids and Structures under Moving
//! Loads*, 3rd ed., Thomas Telford 1999, ch. 1), and against the beam's closed-form natural
//! frequencies. Tolerances and measured errors are recorded in VALIDATION.md.

mod common;

use common::{Edit, FrybaCase, check_error, parse, relative_rms_error};

/// Runs the FE model of `case` and returns (time, midspan_w history).
fn run(case: &FrybaCase, elements: usize, dt: f64, free: f64) -> (Vec<f64>, Vec<f64>) {
    let s = parse(&case.scenario(elements, dt, free, r#"{ type = "newmark" }"#));
    let out = btcs::simulate(&s).expect("run");
    let w = out.response.channel("midspan_w").unwrap().values.clone();
    (out.response.time, w)
}

/// Peak and RMS-curve errors of the FE solution against the 200-term series.
fn errors(alpha: f64) -> (f64, f64) {
    let case = FrybaCase::with_speed_parameter(alpha);
    let t1 = 1.0 / case.f1();
    // Mesh of 50 elements (f₃ error < 1e-6); Δt = T₁/1000 keeps the period error of the
    // trapezoidal rule, (ωΔt)²/12, below 4e-6 for mode 1; two periods of free vibration.
    let (t, w) = run(&case, 50, t1 / 1000.0, 2.0 * t1);
    let reference: Vec<f64> = t.iter().map(|&t| case.series(case.length / 2.0, t, 200)).collect();
    let peak = w.iter().cloned().fold(0.0, f64::min);
    let peak_ref = reference.iter().cloned().fold(0.0, f64::min);
    ((peak - peak_ref).abs() / peak_ref.abs(), relative_rms_error(&w, &reference))
}

#[test]
fn speed_parameter_0_10() {
    let (peak, rms) = errors(0.1);
    println!("alpha = 0.10: peak error {peak:.3e}, RMS curve error {rms:.3e}");
    // Measured 3.4e-5 and 5.9e-5.
    check_error("alpha = 0.10, peak", peak, 0.01, 3.4e-4);
    check_error("alpha = 0.10, RMS", rms, 0.02, 5.9e-4);
}

#[test]
fn speed_parameter_0_25() {
    let (peak, rms) = errors(0.25);
    println!("alpha = 0.25: peak error {peak:.3e}, RMS curve error {rms:.3e}");
    // Measured 1.9e-5 and 1.1e-4.
    check_error("alpha = 0.25, peak", peak, 0.01, 1.9e-4);
    check_error("alpha = 0.25, RMS", rms, 0.02, 1.1e-3);
}

#[test]
fn speed_parameter_0_50() {
    let (peak, rms) = errors(0.5);
    println!("alpha = 0.50: peak error {peak:.3e}, RMS curve error {rms:.3e}");
    // Measured 4.3e-6 and 1.3e-4.
    check_error("alpha = 0.50, peak", peak, 0.01, 4.3e-5);
    check_error("alpha = 0.50, RMS", rms, 0.02, 1.3e-3);
}

#[test]
fn speed_parameter_1_00_resonant_term() {
    let (peak, rms) = errors(1.0);
    println!("alpha = 1.00: peak error {peak:.3e}, RMS curve error {rms:.3e}");
    // Measured 2.3e-5 and 6.6e-5.
    check_error("alpha = 1.00, peak", peak, 0.01, 2.3e-4);
    check_error("alpha = 1.00, RMS", rms, 0.02, 6.6e-4);
}

#[test]
fn series_reference_is_self_consistent() {
    // The reference itself: quasi-static limit and continuity at exit.
    let slow = FrybaCase::with_speed_parameter(1e-4);
    let mid = slow.length / 2.0;
    let w = slow.series(mid, mid / slow.speed, 200);
    assert!((w + slow.static_midspan()).abs() / slow.static_midspan() < 2e-4, "{w}");
    let c = FrybaCase::with_speed_parameter(0.5);
    let te = c.length / c.speed;
    assert!((c.series(mid, te * (1.0 - 1e-9), 200) - c.series(mid, te * (1.0 + 1e-9), 200)).abs() < 1e-9);
}

#[test]
fn slow_crossing_gives_the_static_deflection() {
    // α = 0.002: the dynamic part is O(α) of the static one. Δt = T₁/50 is ample for a
    // response that is quasi-static.
    let case = FrybaCase::with_speed_parameter(0.002);
    let (_, w) = run(&case, 50, 1.0 / case.f1() / 50.0, 0.0);
    let peak = -w.iter().cloned().fold(0.0, f64::min);
    let err = (peak - case.static_midspan()).abs() / case.static_midspan();
    println!("v -> 0: peak {peak:.6e} m vs PL^3/48EI = {:.6e} m, error {err:.3e}", case.static_midspan());
    // Measured 2.0e-3: the O(α) dynamic part itself, not a discretisation error, so the
    // regression bound is set just above it rather than ten times it.
    check_error("v -> 0", err, 0.005, 2.5e-3);
}

#[test]
fn example_file_matches_the_series() {
    let s = btcs::diagnostics::load(
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/verification/fryba.toml").as_ref(),
    )
    .expect("example parses");
    let out = btcs::simulate(&s).unwrap();
    let case = FrybaCase { length: 25.0, ei: 2.943e10 * 2.9, mass: 2303.0, force: 1.0e5, speed: 100.0 };
    let reference = out.response.time.iter().map(|&t| case.series(12.5, t, 200)).fold(0.0, f64::min);
    let peak = out.criteria.iter().find(|c| c.name == "peak_midspan_deflection").unwrap().value;
    let err = (peak - reference.abs()).abs() / reference.abs();
    println!("fryba.toml: peak {peak:.6e} m vs series {:.6e} m, error {err:.3e}", reference.abs());
    // Measured 5.6e-5.
    check_error("fryba.toml", err, 0.01, 5.6e-4);
}

#[test]
fn a_standing_load_starts_from_its_static_deflection() {
    // 100 kN standing at mid-span of the Frýba beam (no gravity, linear): the run starts from
    // the static state, so the mid-span stays at P L³/48EI instead of vibrating about it
    // (issue #15, item 5: it was applied suddenly, swinging between 0 and twice the static
    // deflection). The load creeps at 1 mm/s, 0.5 mm over the run: its own change of the
    // deflection is second order in 0.5 mm / 25 m, a few 1e-9 of it.
    let text = |static_start: bool| {
        include_str!("../examples/verification/fryba.toml")
            .edit("speed = 100.0", "speed = 1.0e-3")
            .edit(
                "start = 0.0                          # m: enters",
                "start = 12.5 # m: stands at mid-span; was: enters",
            )
            .edit("free_vibration = 0.25", &format!("duration = 0.5\nstatic_initialisation = {static_start}"))
    };
    let case = FrybaCase { length: 25.0, ei: 2.943e10 * 2.9, mass: 2303.0, force: 1.0e5, speed: 1.0e-3 };
    let w_static = case.static_midspan();
    let midspan = |static_start: bool| {
        let out = btcs::simulate(&parse(&text(static_start))).unwrap();
        out.response.channel("midspan_w").unwrap().values.clone()
    };
    let from_static = midspan(true);
    let worst = from_static.iter().map(|w| (w + w_static).abs()).fold(0.0, f64::max) / w_static;
    println!("standing load: largest departure from P L³/48EI = {w_static:.6e} m over the run: {worst:.2e}");
    // Hermite elements give the exact nodal deflection: what remains is the creep's own
    // change; measured 2.4e-9.
    check_error("standing load from its static deflection", worst, 1e-6, 1e-8);
    // Without the static start the load is applied at once: the mid-span swings to about
    // twice the static deflection (the test can tell the two apart).
    let sudden = midspan(false);
    let peak = sudden.iter().map(|w| -w).fold(0.0, f64::max) / w_static;
    assert!(peak > 1.8, "sudden application peaks at {peak:.3} × static");
}
