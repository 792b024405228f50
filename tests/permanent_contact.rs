//! Permanent linear contact (`law = { type = "permanent" }`): the wheel held on rail +
//! irregularity by a multiplier, against independent solutions computed here — a base-excited
//! body on a rigid rail (closed form), the sprung mass with wheel mass over a harmonic
//! profile crossing a simply supported beam (modal ODEs with the wheel's inertia on the modes
//! and its convective terms, RK4), the moving sprung mass without wheel mass (modal), and the
//! stiff bilateral spring as its stiffness grows (issue #15).

mod common;

use std::f64::consts::PI;

use common::{parse, rk4};

/// The classical sprung-mass bridge (Yang & Wu 2001): L = 25 m, EI = 2.87e9 · 2.9 N·m²,
/// 2303 kg/m; body 5750 kg on 1595 kN/m at 100 km/h; here with a 1000 kg wheel over a 1 mm
/// harmonic profile of 5 m wavelength, so that the wheel's inertia and the profile's
/// curvature matter (`m v² r″` ≈ 1.2 kN).
const L: f64 = 25.0;
const EI: f64 = 2.87e9 * 2.9;
const MB: f64 = 2303.0;
const BODY: f64 = 5750.0;
const K: f64 = 1.595e6;
const G: f64 = 9.81;
const AMP: f64 = 1.0e-3;
const WAVE: f64 = 5.0;
const V: f64 = 100.0 / 3.6;
/// Stiffness-proportional damping of the span, s: ζₙ = A1 ωₙ/2, 5 % at 265 Hz and 0.05 % in
/// the first mode. Without it the span's high modes, set ringing by the held mass, keep
/// ringing undamped, and a time step's period error dephases them from the reference's
/// within a few hundred cycles (measured: the contact force's history then differs by 4.5 %
/// at Δt = 1e-4 s and 3.2 % at 2.5e-5 s, the deflection and the body by 1e-5).
const A1: f64 = 3.0e-5;

/// r(x), r″(x) of the harmonic profile of amplitude `amp`.
fn profile(amp: f64, x: f64) -> (f64, f64) {
    let k = 2.0 * PI / WAVE;
    (amp * (k * x).sin(), -amp * k * k * (k * x).sin())
}

/// Modal reference of the held wheel: body z and `modes` modes qᵢ of the simple span; the
/// wheel is at `w = Σ φᵢ(x) qᵢ + r(x)`, x = V t, so its acceleration
/// `ẅ = Σ (φᵢ q̈ᵢ + 2V φᵢ′ q̇ᵢ + V² φᵢ″ qᵢ) + V² r″` carries the modes' accelerations: the
/// modal equations `q̈ᵢ + ωᵢ² qᵢ = −(2/mL) φᵢ R` with the contact force
/// `R = m_w (ẅ + g) − K (z − w)` are solved for q̈ by Sherman–Morrison. Returns (t, mid-span
/// deflection, body acceleration, contact force).
fn held_reference(wheel: f64, amp: f64, modes: usize, h: f64) -> Vec<[f64; 4]> {
    let om: Vec<f64> = (1..=modes).map(|n| (n as f64 * PI / L).powi(2) * (EI / MB).sqrt()).collect();
    let n = 2 + 2 * modes;
    let mut y = vec![0.0; n];
    y[0] = profile(amp, 0.0).0 - BODY * G / K; // static over the support at x = 0
    let alpha = 2.0 / (MB * L);
    // (d, R): the state's derivative and the contact force.
    let eval = |t: f64, y: &[f64], d: &mut [f64]| -> f64 {
        let x = V * t;
        let on = (0.0..=L).contains(&x);
        let (r, r2) = profile(amp, x);
        let (mut w, mut conv, mut phi_sq) = (r, V * V * r2, 0.0);
        let mut phi = vec![0.0; modes];
        for i in 0..modes {
            if on {
                let k = (i + 1) as f64 * PI / L;
                phi[i] = (k * x).sin();
                w += phi[i] * y[2 + i];
                conv += 2.0 * V * k * (k * x).cos() * y[2 + modes + i] - V * V * k * k * phi[i] * y[2 + i];
                phi_sq += phi[i] * phi[i];
            }
        }
        let spring = K * (y[0] - w); // the suspension's pull on the wheel, up
        // q̈ = b − α m_w φ (φᵀq̈) with bᵢ = −ωᵢ²qᵢ − α φᵢ (m_w (conv + g) − spring).
        let b: Vec<f64> = (0..modes)
            .map(|i| {
                -om[i] * om[i] * (y[2 + i] + A1 * y[2 + modes + i])
                    - alpha * phi[i] * (wheel * (conv + G) - spring)
            })
            .collect();
        let phi_b: f64 = (0..modes).map(|i| phi[i] * b[i]).sum();
        let phi_qdd = phi_b / (1.0 + alpha * wheel * phi_sq);
        d[0] = y[1];
        d[1] = -spring / BODY - G;
        for i in 0..modes {
            d[2 + i] = y[2 + modes + i];
            d[2 + modes + i] = b[i] - alpha * wheel * phi[i] * phi_qdd;
        }
        wheel * (phi_qdd + conv + G) - spring
    };
    let steps = (L / V / h).round() as usize;
    let mid = |y: &[f64]| (0..modes).map(|i| y[2 + i] * ((i + 1) as f64 * PI * 0.5).sin()).sum::<f64>();
    let mut out = Vec::with_capacity(steps + 1);
    let mut d = vec![0.0; n];
    rk4(
        &mut y,
        h,
        steps,
        |t, y, d| {
            eval(t, y, d);
        },
        |t, y| {
            let r = eval(t, y, &mut d);
            out.push([t, mid(y), d[1], r]);
        },
    );
    out
}

/// The scenario of the sprung mass crossing the span with a wheel of `wheel` kg, the given
/// contact law and integrator.
fn crossing(wheel: f64, law: &str, integrator: &str) -> String {
    format!(
        r#"speed = {V}
        gravity = {G}
        structure_weight = false
        [[structure.beams]]
        name = "beam"
        length = {L}
        element_length = 0.25
        element = {{ type = "euler-bernoulli", youngs_modulus = 2.87e9, second_moment = 2.9, mass_per_length = {MB} }}
        damping = {{ stiffness_coefficient = {A1:e} }}
        [[vehicles]]
        vehicle = {{ type = "sprung-mass", body_mass = {BODY}, wheel_mass = {wheel:?}, stiffness = {K:e} }}
        start = 0.0
        [contact]
        law = {law}
        irregularity = {{ type = "harmonic", amplitude = {AMP:e}, wavelength = {WAVE} }}
        [analysis]
        time_step = 1e-4
        duration = {}
        integrator = {integrator}
        [[probes]]
        name = "mid"
        x = 12.5
        quantity = "displacement""#,
        L / V
    )
}

/// (mid-span deflection, body acceleration, contact force) of a run.
fn histories(text: &str) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let out = btcs::simulate(&parse(text)).unwrap();
    let ch = |n: &str| out.response.channel(n).unwrap().values.clone();
    (ch("mid"), ch("vehicle1.body.acceleration"), ch("vehicle1.wheel1.contact"))
}

/// The centred moving average of `x` over `2 half + 1` samples (fewer at the ends).
fn moving_average(x: &[f64], half: usize) -> Vec<f64> {
    (0..x.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(x.len()));
            x[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// Relative errors of the peak deflection, the peak body acceleration and the contact
/// force's history (RMS of the difference over the RMS of its departure from the weight),
/// the contact forces of both solutions averaged over `2 half + 1` samples first.
fn errors(
    run: &(Vec<f64>, Vec<f64>, Vec<f64>),
    reference: &[[f64; 4]],
    weight: f64,
    half: usize,
    case: &str,
) -> [f64; 3] {
    let (w, acc, p) = run;
    assert_eq!(w.len(), reference.len(), "{case}: one sample a step in both");
    let peak =
        |x: &mut dyn Iterator<Item = f64>| x.fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
    let (fe_w, ref_w) = (peak(&mut w.iter().copied()), peak(&mut reference.iter().map(|r| r[1])));
    let (fe_a, ref_a) = (peak(&mut acc.iter().copied()), peak(&mut reference.iter().map(|r| r[2])));
    let p_ref = moving_average(&reference.iter().map(|r| r[3]).collect::<Vec<_>>(), half);
    let p = moving_average(p, half);
    let num: f64 = p.iter().zip(&p_ref).map(|(a, r)| (a - r).powi(2)).sum();
    let den: f64 = p_ref.iter().map(|r| (r - weight).powi(2)).sum();
    let e = [(fe_w - ref_w).abs() / ref_w.abs(), (fe_a - ref_a).abs() / ref_a.abs(), (num / den).sqrt()];
    println!(
        "{case}: peak deflection {fe_w:.5e} vs {ref_w:.5e} ({:.2e}); body acceleration {fe_a:.4} vs {ref_a:.4} ({:.2e}); contact force history ({half}-sample average) {:.2e}",
        e[0], e[1], e[2]
    );
    e
}

#[test]
fn a_held_wheel_with_mass_crossing_a_span_matches_the_modal_solution() {
    let wheel = 1000.0;
    let reference = held_reference(wheel, AMP, 40, 1e-5);
    // The reference samples every 1e-5 s; keep one a run step (1e-4 s).
    let reference: Vec<[f64; 4]> = reference.into_iter().step_by(10).collect();
    let weight = (BODY + wheel) * G;
    let newmark = histories(&crossing(wheel, r#"{ type = "permanent" }"#, r#"{ type = "newmark" }"#));
    let e = errors(&newmark, &reference, weight, 0, "held wheel, average acceleration");
    // Measured 2.2e-6, 2.3e-6 and 6.6e-4 (the span damped as A1 says; 40 modes, RK4 at 1e-5 s).
    common::check_error("held wheel: peak deflection", e[0], 0.01, 2e-5);
    common::check_error("held wheel: peak body acceleration", e[1], 0.01, 2e-5);
    common::check_error("held wheel: contact force history", e[2], 0.01, 2e-3);
    // The static start holds the vehicle's whole weight on the wheel.
    assert!((newmark.2[0] - weight).abs() < 1e-6 * weight, "P(0) = {} N, weight {weight} N", newmark.2[0]);
    let alpha = histories(&crossing(
        wheel,
        r#"{ type = "permanent" }"#,
        r#"{ type = "generalised-alpha", rho_inf = 0.8 }"#,
    ));
    let e = errors(&alpha, &reference, weight, 0, "held wheel, generalised-α ρ∞ = 0.8");
    // Measured 8.4e-6, 1.1e-6 and 4.8e-4.
    common::check_error("held wheel (generalised-α): peak deflection", e[0], 0.01, 5e-5);
    common::check_error("held wheel (generalised-α): peak body acceleration", e[1], 0.01, 2e-5);
    common::check_error("held wheel (generalised-α): contact force history", e[2], 0.01, 2e-3);
}

/// On a smooth rail, so that both start alike: a spring's static start leaves the wheel at
/// rest, while a held wheel over a sloped profile starts with the profile's velocity `v r′`
/// (the spring's wheel then rings on it, undamped — 5× the force's deviation at 1e9 N/m,
/// measured).
#[test]
fn a_stiffening_bilateral_spring_tends_to_the_held_wheel() {
    let wheel = 1000.0;
    let smooth = |law: &str| {
        histories(
            &crossing(wheel, law, r#"{ type = "newmark" }"#).replace("amplitude = 1e-3", "amplitude = 0.0"),
        )
    };
    let held = smooth(r#"{ type = "permanent" }"#);
    let scale = |x: &[f64], m: f64| x.iter().map(|p| (p - m) * (p - m)).sum::<f64>().sqrt();
    let weight = (BODY + wheel) * G;
    let gap = |k: f64| {
        let spring = smooth(&format!(r#"{{ type = "bilateral", stiffness = {k:e} }}"#));
        let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
        let g = [
            diff(&spring.0, &held.0) / scale(&held.0, 0.0),
            diff(&spring.1, &held.1) / scale(&held.1, 0.0),
            diff(&spring.2, &held.2) / scale(&held.2, weight),
        ];
        println!(
            "bilateral {k:e} N/m off the held wheel: deflection {:.2e}, body acceleration {:.2e}, contact force {:.2e}",
            g[0], g[1], g[2]
        );
        g
    };
    let (soft, stiff) = (gap(1e9), gap(1e10));
    for (i, what) in ["deflection", "body acceleration", "contact force"].iter().enumerate() {
        assert!(
            stiff[i] < 0.01,
            "{what}: a 1e10 N/m spring is within 1 % of the held wheel: {:.3e}",
            stiff[i]
        );
        assert!(
            stiff[i] < 0.5 * soft[i],
            "{what}: the gap closes as the spring stiffens: {:.3e} → {:.3e}",
            soft[i],
            stiff[i]
        );
    }
}

/// The moving sprung mass without wheel mass, held on the beam: the body on its suspension
/// alone, directly on the modes (the massless point of `tests/vehicles.rs` with an infinitely
/// stiff contact), and no profile.
#[test]
fn a_held_massless_point_is_the_moving_sprung_mass() {
    let text = crossing(0.0, r#"{ type = "permanent" }"#, r#"{ type = "newmark" }"#)
        .replace("amplitude = 1e-3", "amplitude = 0.0");
    let run = histories(&text);
    let flat = held_reference(0.0, 0.0, 40, 1e-5);
    let flat: Vec<[f64; 4]> = flat.into_iter().step_by(10).collect();
    let e = errors(&run, &flat, BODY * G, 0, "held massless point");
    // Measured 9.7e-7, 8.1e-6 and 1.8e-5.
    common::check_error("held massless point: peak deflection", e[0], 0.01, 1e-5);
    common::check_error("held massless point: peak body acceleration", e[1], 0.01, 5e-5);
    common::check_error("held massless point: contact force history", e[2], 0.01, 1e-4);
}

/// On a rigid rail the held wheel follows the profile exactly and the body is a base-excited
/// oscillator: `z = −g/ω² + A ω²/(ω² − Ω²) (sin Ωt − (Ω/ω) sin ωt)` from rest on its spring,
/// and the contact force is `m_w (g + r̈) + m_b (g + z̈)`.
#[test]
fn a_held_wheel_on_a_rigid_rail_follows_the_profile_and_drives_the_body() {
    let (wheel, v, duration) = (800.0, 40.0, 1.0);
    let text = format!(
        r#"speed = {v}
        gravity = {G}
        [[structure.beams]]
        name = "rail"
        length = 60.0
        element_length = 1.0
        element = {{ type = "rigid" }}
        [[vehicles]]
        vehicle = {{ type = "sprung-mass", body_mass = {BODY}, wheel_mass = {wheel:?}, stiffness = {K:e} }}
        start = 0.0
        [contact]
        law = {{ type = "permanent" }}
        irregularity = {{ type = "harmonic", amplitude = {AMP:e}, wavelength = {WAVE} }}
        [analysis]
        time_step = 1e-4
        duration = {duration}
        [output]
        wheels = true"#
    );
    let out = btcs::simulate(&parse(&text)).unwrap();
    let ch = |n: &str| out.response.channel(n).unwrap().values.clone();
    let (t, p, acc, w) = (
        out.response.time.clone(),
        ch("vehicle1.wheel1.contact"),
        ch("vehicle1.body.acceleration"),
        ch("vehicle1.wheel1.displacement"),
    );
    let omega = (K / BODY).sqrt();
    let big = 2.0 * PI * v / WAVE;
    let gain = AMP * omega * omega / (omega * omega - big * big);
    let z_acc = |t: f64| gain * (-big * big * (big * t).sin() + big * omega * (omega * t).sin());
    let wheel_err = t.iter().zip(&w).map(|(&t, &w)| (w - AMP * (big * t).sin()).abs()).fold(0.0, f64::max);
    assert!(wheel_err < 1e-15, "the wheel is on the profile to round-off: {wheel_err:.2e} m");
    let acc_ref: Vec<f64> = t.iter().map(|&t| z_acc(t)).collect();
    let p_ref: Vec<f64> =
        t.iter().map(|&t| wheel * (G - big * big * AMP * (big * t).sin()) + BODY * (G + z_acc(t))).collect();
    let e_acc = common::relative_rms_error(&acc, &acc_ref);
    let dev: Vec<f64> = p_ref.iter().map(|x| x - (BODY + wheel) * G).collect();
    let e_p = common::relative_rms_error(&p.iter().map(|x| x - (BODY + wheel) * G).collect::<Vec<_>>(), &dev);
    println!("rigid rail: body acceleration {e_acc:.2e}, contact force {e_p:.2e}");
    // The time step's phase error, (ΩΔt)²/12 per radian at ΩΔt = 5e-3: about 1e-6 over the
    // run; measured 1.2e-6 and 3.5e-6.
    common::check_error("held wheel on a rigid rail: body acceleration", e_acc, 1e-3, 1e-5);
    common::check_error("held wheel on a rigid rail: contact force", e_p, 1e-3, 2e-5);
}

#[test]
fn a_held_wheel_needs_a_linear_track() {
    let text = r#"speed = 30.0
        gravity = 9.81
        [track]
        rail_element_length = 0.5
        rail = { type = "euler-bernoulli", youngs_modulus = 2.1e11, second_moment = 3.055e-5, mass_per_length = 60.0 }
        formulation = "continuous"
        bed = { type = "tensionless", stiffness = 3.0e7 }
        [[zones]]
        name = "embankment"
        length = 20.0
        [[vehicles]]
        vehicle = { type = "moving-mass", mass = 1000.0 }
        start = 2.0
        [contact]
        law = { type = "permanent" }
        [analysis]
        time_step = 1e-4
        duration = 0.1"#;
    let s = btcs::diagnostics::parse(text, "inline.toml", btcs::diagnostics::Format::Toml);
    let err = match s {
        Ok(s) => match btcs::prepare(&s) {
            Ok(_) => panic!("a held wheel over a tensionless bed was accepted"),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    };
    assert!(err.contains("contact.law") && err.contains("nonlinear"), "{err}");
}
