//! Vehicles and wheel–rail contact against independent solutions computed here: a sprung
//! mass crossing a simply supported beam (modal ODEs, RK4), a wheel over a cosine dip on a
//! rigid rail with Hertz contact and lift-off (ODE, RK4), contact-force invariants.

mod common;

use common::Edit;

use std::f64::consts::PI;

use common::{parse, rk4};
use proptest::prelude::*;

/// Classical sprung-mass case (Yang & Wu 2001): L = 25 m, E = 2.87e9 Pa, I = 2.9 m⁴,
/// m = 2303 kg/m, body 5750 kg on 1595 kN/m, 100 km/h. The wheel is 50 kg on a bilateral
/// 1e9 N/m contact spring (the same two-body system is integrated in both solutions).
const L: f64 = 25.0;
const EI: f64 = 2.87e9 * 2.9;
const MB: f64 = 2303.0;
const BODY: f64 = 5750.0;
const WHEEL: f64 = 50.0;
const K: f64 = 1.595e6;
const KC: f64 = 1.0e9;
const G: f64 = 9.81;

/// Modal reference: body, wheel and `modes` beam modes, RK4 with step `h`. Returns
/// (time, mid-span deflection relative to the start, body acceleration).
fn modal_reference(v: f64, modes: usize, h: f64) -> Vec<(f64, f64, f64)> {
    let om: Vec<f64> = (1..=modes).map(|n| (n as f64 * PI / L).powi(2) * (EI / MB).sqrt()).collect();
    let n = 4 + 2 * modes;
    // Static start at x = 0 (over the support): wheel and body settle on their springs.
    let mut y = vec![0.0; n];
    y[2] = -(BODY + WHEEL) * G / KC;
    y[0] = y[2] - BODY * G / K;
    let deriv = |t: f64, y: &[f64], d: &mut [f64]| {
        let x = v * t;
        let on = (0.0..=L).contains(&x);
        let w_x: f64 =
            if on { (0..modes).map(|i| y[4 + i] * ((i + 1) as f64 * PI * x / L).sin()).sum() } else { 0.0 };
        let p = KC * (w_x - y[2]); // upward on the wheel
        d[0] = y[1];
        d[1] = (-K * (y[0] - y[2])) / BODY - G;
        d[2] = y[3];
        d[3] = (K * (y[0] - y[2]) + p) / WHEEL - G;
        for i in 0..modes {
            let phi = if on { ((i + 1) as f64 * PI * x / L).sin() } else { 0.0 };
            d[4 + i] = y[4 + modes + i];
            d[4 + modes + i] = -om[i] * om[i] * y[4 + i] - 2.0 / (MB * L) * p * phi;
        }
    };
    let steps = (L / v / h).round() as usize;
    let mid = |y: &[f64]| (0..modes).map(|i| y[4 + i] * ((i + 1) as f64 * PI * 0.5).sin()).sum::<f64>();
    let body_acc = |y: &[f64]| -K * (y[0] - y[2]) / BODY - G;
    let mut out = Vec::with_capacity(steps + 1);
    rk4(&mut y, h, steps, deriv, |t, y| out.push((t, mid(y), body_acc(y))));
    out
}

/// The sprung mass with wheel mass `wheel` (kg) crossing the beam at 100 km/h, against the
/// modal `reference` (time, mid-span deflection, body acceleration): the relative errors of
/// the peak mid-span deflection and of the peak body acceleration.
fn sprung_mass_errors(wheel: f64, reference: &[(f64, f64, f64)], case: &str) -> (f64, f64) {
    let v = 100.0 / 3.6;
    let text = format!(
        r#"speed = {v}
        gravity = {G}
        structure_weight = false
        [[structure.beams]]
        name = "beam"
        length = {L}
        element_length = 0.5
        element = {{ type = "euler-bernoulli", youngs_modulus = 2.87e9, second_moment = 2.9, mass_per_length = {MB} }}
        [[vehicles]]
        vehicle = {{ type = "sprung-mass", body_mass = {BODY}, wheel_mass = {wheel:?}, stiffness = {K:e} }}
        start = 0.0
        [contact]
        law = {{ type = "bilateral", stiffness = {KC:e} }}
        [analysis]
        time_step = 1e-4
        duration = {}
        [[probes]]
        name = "mid"
        x = 12.5
        quantity = "displacement""#,
        L / v
    );
    let out = btcs::simulate(&parse(&text)).unwrap();
    let w = &out.response.channel("mid").unwrap().values;
    let acc = &out.response.channel("vehicle1.body.acceleration").unwrap().values;
    let w0 = w[0]; // zero: the vehicle stands over the support and the beam carries no weight
    let fe_peak = w.iter().map(|x| x - w0).fold(0.0, f64::min);
    let fe_acc = acc.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let ref_peak = reference.iter().map(|r| r.1).fold(0.0, f64::min);
    let ref_acc = reference.iter().fold(0.0f64, |m, r| m.max(r.2.abs()));
    let (e_w, e_a) = ((fe_peak - ref_peak).abs() / ref_peak.abs(), (fe_acc - ref_acc).abs() / ref_acc);
    println!(
        "{case}: peak mid-span {fe_peak:.5e} vs modal {ref_peak:.5e} m ({e_w:.2e}); peak body acceleration {fe_acc:.4} vs {ref_acc:.4} m/s² ({e_a:.2e})"
    );
    (e_w, e_a)
}

#[test]
fn sprung_mass_crossing_a_simply_supported_beam() {
    let (e_w, e_a) = sprung_mass_errors(WHEEL, &modal_reference(100.0 / 3.6, 24, 2e-5), "sprung mass");
    // Measured 4.1e-6 and 4.8e-5.
    common::check_error("sprung mass, peak mid-span deflection", e_w, 0.01, 4.1e-5);
    common::check_error("sprung mass, peak body acceleration", e_a, 0.03, 4.8e-4);
}

/// Modal reference of the classical moving sprung mass without wheel mass: the body on its
/// suspension K in series with the contact spring KC (a massless point between two springs:
/// K_eff = K KC / (K + KC)) directly on the beam, RK4 with step `h`. Returns (time, mid-span
/// deflection, body acceleration).
fn massless_point_reference(v: f64, modes: usize, h: f64) -> Vec<(f64, f64, f64)> {
    let om: Vec<f64> = (1..=modes).map(|n| (n as f64 * PI / L).powi(2) * (EI / MB).sqrt()).collect();
    let k_eff = K * KC / (K + KC);
    let n = 2 + 2 * modes;
    let mut y = vec![0.0; n];
    y[0] = -BODY * G / k_eff; // static on the support at x = 0
    let deriv = |t: f64, y: &[f64], d: &mut [f64]| {
        let x = v * t;
        let on = (0.0..=L).contains(&x);
        let w_x: f64 =
            if on { (0..modes).map(|i| y[2 + i] * ((i + 1) as f64 * PI * x / L).sin()).sum() } else { 0.0 };
        let p = k_eff * (w_x - y[0]); // upward on the body
        d[0] = y[1];
        d[1] = p / BODY - G;
        for i in 0..modes {
            let phi = if on { ((i + 1) as f64 * PI * x / L).sin() } else { 0.0 };
            d[2 + i] = y[2 + modes + i];
            d[2 + modes + i] = -om[i] * om[i] * y[2 + i] - 2.0 / (MB * L) * p * phi;
        }
    };
    let steps = (L / v / h).round() as usize;
    let mid = |y: &[f64]| (0..modes).map(|i| y[2 + i] * ((i + 1) as f64 * PI * 0.5).sin()).sum::<f64>();
    let body_acc = |t: f64, y: &[f64]| {
        let mut d = vec![0.0; n];
        deriv(t, y, &mut d);
        d[1]
    };
    let mut out = Vec::with_capacity(steps + 1);
    rk4(&mut y, h, steps, deriv, |t, y| out.push((t, mid(y), body_acc(t, y))));
    out
}

/// A massless contact point (`wheel_mass = 0`): the suspension acts on the rail through the
/// contact spring alone, against the moving sprung mass without wheel mass (issue #15).
#[test]
fn a_massless_contact_point_is_the_moving_sprung_mass() {
    let reference = massless_point_reference(100.0 / 3.6, 24, 2e-5);
    let (e_w, e_a) = sprung_mass_errors(0.0, &reference, "massless contact point");
    // Measured 4.95e-6 and 1.21e-5.
    common::check_error("massless contact point, peak mid-span deflection", e_w, 0.01, 5e-5);
    common::check_error("massless contact point, peak body acceleration", e_a, 0.03, 1.2e-4);
}

/// A 1800 kg wheel (its weight the only load) with Hertz contact (G for R = 0.43 m) over a
/// cosine dip on a rigid rail, integrated with RK4: contact force history.
fn dip_reference(v: f64, depth: f64, length: f64, x0: f64, h: f64, t_end: f64) -> Vec<(f64, f64)> {
    let (m, g_h) = (1800.0, 4.57e-8 * 0.43f64.powf(-0.149));
    let r = |x: f64| {
        let s = x - x0;
        if (0.0..=length).contains(&s) { -0.5 * depth * (1.0 - (2.0 * PI * s / length).cos()) } else { 0.0 }
    };
    let p_of = |d: f64| if d > 0.0 { (d / g_h).powf(1.5) } else { 0.0 };
    let mut y = [-(m * G * g_h.powf(1.5)).powf(2.0 / 3.0) * 0.0 - g_h * (m * G).powf(2.0 / 3.0), 0.0];
    let f = |t: f64, y: [f64; 2]| [y[1], p_of(r(v * t) - y[0]) / m - G];
    let mut out = vec![(0.0, p_of(r(0.0) - y[0]))];
    let steps = (t_end / h).round() as usize;
    for s in 0..steps {
        let t = s as f64 * h;
        let k1 = f(t, y);
        let k2 = f(t + h / 2.0, [y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]]);
        let k3 = f(t + h / 2.0, [y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]]);
        let k4 = f(t + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
        for i in 0..2 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out.push((t + h, p_of(r(v * (t + h)) - y[0])));
    }
    out
}

/// The only beam, far from the wheel's path: the wheel runs on rigid rail.
const FAR_BEAM: &str = r#"[[structure.beams]]
name = "far"
x0 = 1000.0
length = 10.0
element_length = 1.0
element = { type = "euler-bernoulli", youngs_modulus = 2.1e11, second_moment = 3e-5, mass_per_length = 60.0 }"#;

fn dip_run(v: f64, depth: f64) -> (Vec<f64>, Vec<f64>) {
    // The wheel runs from x = 0 over rigid rail (the only beam lies far away at x ≥ 1000 m).
    let length = 1.0;
    let text = format!(
        r#"speed = {v}
        gravity = {G}
        {FAR_BEAM}
        [[vehicles]]
        vehicle = {{ type = "moving-mass", mass = 1800.0 }}
        start = 0.0
        [contact]
        law = {{ type = "hertz", wheel_radius = 0.43 }}
        irregularity = {{ type = "dip", depth = {depth:e}, length = {length}, start = 2.0 }}
        [analysis]
        time_step = 2e-6
        duration = {}"#,
        5.0 / v
    );
    let out = btcs::simulate(&parse(&text)).unwrap();
    (out.response.time.clone(), out.response.channel("vehicle1.wheel1.contact").unwrap().values.clone())
}

#[test]
fn wheel_over_a_dip_lifts_off_above_the_threshold_only() {
    // Rigid-contact threshold: the rail drops away faster than gravity when
    // (d/2)(2πv/l)² > g; at v = 30 m/s and l = 1 m that is d > 0.55 mm.
    let v = 30.0;
    for (depth, lifts) in [(0.2e-3, false), (2.0e-3, true)] {
        let (t, p) = dip_run(v, depth);
        let reference = dip_reference(v, depth, 1.0, 2.0, 2e-7, 5.0 / v);
        let airborne = p.iter().filter(|&&x| x == 0.0).count();
        let ref_airborne = reference.iter().filter(|r| r.1 == 0.0).count();
        println!(
            "dip {depth:e} m at {v} m/s: airborne samples {airborne} ({:.2} ms), reference {:.2} ms",
            airborne as f64 * 2e-3,
            ref_airborne as f64 * 2e-4
        );
        assert_eq!(airborne > 0, lifts);
        assert!(p.iter().all(|&x| x >= 0.0));
        // Same airborne time (to 2 %, or 0.05 ms) and same peak force after landing (5 %).
        let (a, b) = (airborne as f64 * 2e-6, ref_airborne as f64 * 2e-7);
        assert!((a - b).abs() <= (0.02 * b).max(5e-5), "airborne {a} vs {b}");
        let peak = p.iter().cloned().fold(0.0, f64::max);
        let ref_peak = reference.iter().map(|r| r.1).fold(0.0, f64::max);
        let err = (peak - ref_peak).abs() / ref_peak;
        println!("  peak contact force {peak:.1} N vs reference {ref_peak:.1} N ({err:.2e})");
        // Measured ≤ 9.1e-7 (the 2 mm dip's landing, 660 449.5 N against 660 450.1 N).
        common::check_error("peak contact force", err, 0.05, 1e-5);
        assert_eq!(t.len(), p.len());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// On random vehicles, speeds and harmonic irregularities, unilateral Hertz contact force
    /// is never negative, exactly zero whenever the gap is open (δ ≤ 0) and positive whenever it
    /// is closed, at every step.
    #[test]
    fn contact_force_vanishes_exactly_when_the_gap_opens(body in 500.0..5000.0f64, k in 1e5..2e6f64, v in 10.0..80.0f64, amp in 0.0..3e-3f64, wl in 0.5..5.0f64) {
        use btcs::integrators::{Integrator, Newmark, State, StepOptions, static_equilibrium};
        let text = format!(
            r#"speed = {v}
            gravity = 9.81
            {FAR_BEAM}
            [[vehicles]]
            vehicle = {{ type = "sprung-mass", body_mass = {body}, wheel_mass = 500.0, stiffness = {k:e}, damping = 1.0e3 }}
            [contact]
            irregularity = {{ type = "harmonic", amplitude = {amp:e}, wavelength = {wl} }}
            [analysis]
            time_step = 1e-5
            duration = 0.05"#
        );
        let s = parse(&text);
        let model = btcs::prepare(&s).unwrap().model;
        let st = &model.structure;
        let mut init = State::at_rest(st.dim());
        init.u = static_equilibrium(&model, 0.0, btcs::model::linalg::SolverChoice::Auto).unwrap();
        let mut stepper = Newmark::average_acceleration().prepare(&model, 1e-5, 0.0, init, &StepOptions::default()).unwrap();
        let veh = &st.vehicles[0];
        let irregularity = &st.contact.as_ref().unwrap().irregularity;
        let (mut open, mut closed) = (0usize, 0usize);
        for n in 1..=5000 {
            stepper.step().unwrap();
            let t = n as f64 * 1e-5;
            let u = &stepper.state().u;
            // Rigid rail here: δ = r(x) − w_wheel.
            let gap_closed = irregularity.elevation(veh.start + v * t) - u[veh.wheels[0].0] > 0.0;
            let p = st.contact_force(0, 0, t, u);
            prop_assert!(p >= 0.0);
            prop_assert_eq!(p > 0.0, gap_closed, "t = {}: P = {}", t, p);
            if gap_closed { closed += 1 } else { open += 1 }
        }
        prop_assert!(closed > 0);
        let _ = open;
    }

    /// The energy balance closes on random vehicles, speeds, damping and irregularities.
    #[test]
    fn energy_balance_on_random_passages(body in 1000.0..8000.0f64, k in 3e5..3e6f64, damping in 0.0..2e5f64, v in 15.0..60.0f64, amp in 2e-4..2e-3f64) {
        let (err, _) = energy_balance_of(body, k, damping, v, amp, 1e-4);
        prop_assert!(err < 5e-3, "{err:e}");
    }
}

/// ∫ S(Ω) dΩ over the band by composite Simpson on a fine grid (independent of the
/// generator's own sum).
fn band_variance(s: btcs::model::vehicle::Spectrum, lmin: f64, lmax: f64) -> f64 {
    let (a, b) = (2.0 * PI / lmax, 2.0 * PI / lmin);
    let n = 200_000;
    let h = (b - a) / n as f64;
    let mut sum = s.density(a) + s.density(b);
    for i in 1..n {
        sum += s.density(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

#[test]
fn random_profiles_have_the_variance_of_their_spectrum() {
    use btcs::model::Irregularity;
    use btcs::model::vehicle::{RandomProfile, Spectrum};
    for (spectrum, seed) in
        [(Spectrum::GermanLow, 1), (Spectrum::GermanHigh, 7), (Spectrum::Fra5, 3), (Spectrum::Chinese, 11)]
    {
        let p = RandomProfile::new(spectrum, seed);
        // The default table covers [−100, 2000] m: sample 0 … 2000 m.
        let xs: Vec<f64> = (0..40_000).map(|i| i as f64 * 0.05).collect();
        let r: Vec<f64> = xs.iter().map(|&x| p.elevation(x)).collect();
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        let sigma = (r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / r.len() as f64).sqrt();
        let expected = band_variance(spectrum, 1.0, 80.0).sqrt();
        let err = (sigma - expected).abs() / expected;
        println!(
            "{spectrum:?} seed {seed}: σ = {sigma:.4e} m over 2000 m, √∫S = {expected:.4e} m ({err:.2e}); generator √Σ = {:.4e}",
            p.variance().sqrt()
        );
        assert!(err < 0.03);
        // Same seed, same profile; another seed, another profile.
        assert_eq!(RandomProfile::new(spectrum, seed).elevation(123.4), p.elevation(123.4));
        assert_ne!(RandomProfile::new(spectrum, seed + 1).elevation(123.4), p.elevation(123.4));
    }
}

#[test]
fn car_frequencies_against_decoupled_estimates_and_the_eigen_solution() {
    use btcs::model::Vehicle;
    use btcs::model::vehicle::Car;
    // The library's ICE3 coach (parameters in docs/vehicles.md).
    let car: Car = match btcs::model::trains::find("ice3").unwrap().model {
        btcs::model::trains::TrainModel::Cars(cars) => cars[0].0.clone(),
        _ => unreachable!("ice3 is a multi-body train"),
    };
    assert_eq!((car.body_mass, car.secondary_stiffness, car.primary_stiffness), (47_800.0, 0.7e6, 2.4e6));
    let m = car.matrices();
    // Wheelsets held on a rigid rail: the first six DOFs.
    let sub = |a: &[f64]| nalgebra::DMatrix::from_fn(6, 6, |i, j| a[i * 10 + j]);
    let (mm, kk) = (sub(&m.mass), sub(&m.stiffness));
    let l = mm.clone().cholesky().unwrap().l();
    let li = l.try_inverse().unwrap();
    let eig = nalgebra::SymmetricEigen::new(&li * &kk * li.transpose());
    let mut f: Vec<f64> = eig.eigenvalues.iter().map(|w2| w2.sqrt() / (2.0 * PI)).collect();
    f.sort_by(f64::total_cmp);
    // The engine's own modal solver on the same matrices.
    let trip = |a: &nalgebra::DMatrix<f64>| {
        let mut e = vec![];
        for i in 0..6 {
            for j in 0..6 {
                if a[(i, j)] != 0.0 {
                    e.push((i, j, a[(i, j)]));
                }
            }
        }
        btcs::model::linalg::sparse_from_triplets(6, &e).unwrap()
    };
    let modes = btcs::model::modes::lowest_modes(&trip(&kk), &trip(&mm), 6).unwrap();
    for (a, w2) in f.iter().zip(&modes.omega_squared) {
        assert!((a - w2.sqrt() / (2.0 * PI)).abs() < 1e-6 * a);
    }
    let (ks, kp, lc, lt) = (0.7e6, 2.4e6, 17.375 / 2.0, 1.25);
    let kb = 1.0 / (1.0 / ks + 1.0 / (2.0 * kp));
    let est = |k: f64, m: f64| (k / m).sqrt() / (2.0 * PI);
    let body_bounce = est(2.0 * kb, 47_800.0);
    let body_pitch = est(2.0 * kb * lc * lc, 1.958e6);
    let bogie_bounce = est(ks + 2.0 * kp, 3_500.0);
    let bogie_pitch = est(2.0 * kp * lt * lt, 1_715.0);
    println!(
        "car eigen frequencies {f:?} Hz; decoupled: body bounce {body_bounce:.3}, pitch {body_pitch:.3}, bogie bounce {bogie_bounce:.3}, pitch {bogie_pitch:.3} Hz"
    );
    let near = |x: f64| f.iter().map(|y| (y - x).abs() / x).fold(f64::INFINITY, f64::min);
    for (name, x) in [
        ("body bounce", body_bounce),
        ("body pitch", body_pitch),
        ("bogie bounce", bogie_bounce),
        ("bogie pitch", bogie_pitch),
    ] {
        let e = near(x);
        println!("  {name}: nearest eigenfrequency within {:.2} %", 100.0 * e);
        assert!(e < 0.05, "{name}");
    }
}

#[test]
fn measured_profile_from_csv() {
    use btcs::model::Irregularity;
    use btcs::model::vehicle::{Dip, MeasuredProfile};
    let dir = std::env::temp_dir().join(format!("btcs-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("dip.csv");
    let dip = Dip { depth: 2e-3, length: 1.0, start: 2.0 };
    let mut text = String::from("x,z\n");
    for i in 0..=400 {
        let x = i as f64 * 0.01;
        text.push_str(&format!("{x},{}\n", dip.elevation(x)));
    }
    std::fs::write(&file, text).unwrap();
    let m = MeasuredProfile::new(file.to_string_lossy());
    assert!(m.validate(&btcs::model::KeyPath::root()).is_empty());
    // Linear interpolation between rows 0.01 m apart errs by at most h² r''/8 ≈ 4.9e-7 m here.
    for x in [1.0, 2.0, 2.25, 2.5, 2.505, 3.0, 3.7] {
        assert!((m.elevation(x) - dip.elevation(x)).abs() <= 5e-7, "x = {x}");
    }
    assert_eq!(m.elevation(-1.0), 0.0);
    // A missing file is a located validation error, not a panic.
    let text = format!(
        "speed = 30.0\ngravity = 9.81\n{FAR_BEAM}\n[[vehicles]]\nvehicle = {{ type = \"moving-mass\", mass = 1800.0 }}\n[contact]\nirregularity = {{ type = \"measured\", file = \"{}\" }}\n[analysis]\ntime_step = 1e-4",
        dir.join("missing.csv").display()
    );
    let err =
        btcs::diagnostics::parse(&text, "m.toml", btcs::diagnostics::Format::Toml).unwrap_err().to_string();
    assert!(err.contains("contact.irregularity.file") && err.contains("cannot read"), "{err}");
    // A hole in the measurement (`NaN`, `inf` parse as numbers) is named with its line, not
    // met later as a non-finite rail elevation (issue #13, item 3).
    let holes = dir.join("holes.csv");
    std::fs::write(&holes, "x,z\n0.0,0.0\n0.5,NaN\n1.0,0.0\n").unwrap();
    let m = MeasuredProfile::new(holes.to_string_lossy());
    let issues = m.validate(&btcs::model::KeyPath::root());
    assert!(issues.len() == 1 && issues[0].message.contains("line 3: x and z must be finite"), "{issues:?}");
    let _ = std::fs::remove_dir_all(dir);
}

/// A measured profile named by a relative path is read beside the scenario file, not from
/// the working directory (issue #13, item 3): a scenario and its CSV copied together work from
/// anywhere.
#[test]
fn a_relative_profile_path_is_read_beside_its_scenario() {
    let dir = std::env::temp_dir().join(format!("btcs-relative-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("bump.csv"), "x,z\n0.0,0.0\n1.0,0.001\n2.0,0.0\n").unwrap();
    let text = format!(
        "speed = 30.0\ngravity = 9.81\n{FAR_BEAM}\n[[vehicles]]\nvehicle = {{ type = \"moving-mass\", mass = 1800.0 }}\n[contact]\nirregularity = {{ type = \"measured\", file = \"bump.csv\" }}\n[analysis]\ntime_step = 1e-4\nduration = 0.01"
    );
    let file = dir.join("scenario.toml");
    std::fs::write(&file, &text).unwrap();
    // The working directory of a test is the package root, which holds no bump.csv.
    assert!(!std::path::Path::new("bump.csv").exists());
    let s = btcs::diagnostics::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert!((s.contact.irregularity.elevation(1.0) - 0.001).abs() < 1e-15);
    // The same text parsed without a folder still reads from the working directory.
    let err = btcs::diagnostics::parse(&text, "scenario.toml", btcs::diagnostics::Format::Toml).unwrap_err();
    assert!(err.to_string().contains("cannot read `bump.csv`"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn moving_force_limit_of_the_vehicle_model() {
    // A 1000 kg moving mass on a very stiff bilateral contact over a beam 57 000 times its
    // mass per metre of span (mass ratio 0.17 %): the beam's response is that of a moving
    // 9.81 kN force.
    let (v, m) = (40.0, 1000.0);
    let beam = "[[structure.beams]]\nname = \"b\"\nlength = 25.0\nelement_length = 0.5\nelement = { type = \"euler-bernoulli\", youngs_modulus = 2.943e10, second_moment = 2.9, mass_per_length = 23030.0 }";
    let common = format!(
        "speed = {v}\n{beam}\n[analysis]\ntime_step = 1e-4\nduration = {}\n[[probes]]\nname = \"mid\"\nx = 12.5\nquantity = \"displacement\"",
        25.0 / v
    );
    let vehicle = parse(&format!(
        "gravity = {G}\nstructure_weight = false\n{common}\n[[vehicles]]\nvehicle = {{ type = \"moving-mass\", mass = {m} }}\n[contact]\nlaw = {{ type = \"bilateral\", stiffness = 1.0e10 }}"
    ));
    let force = parse(&format!("{common}\n[[loads]]\ntype = \"moving-force\"\nload = {}", m * G));
    let peak = |s: &btcs::Scenario| {
        let out = btcs::simulate(s).unwrap();
        let w = out.response.channel("mid").unwrap().values.clone();
        w.iter().map(|x| x - w[0]).fold(0.0, f64::min)
    };
    let (pv, pf) = (peak(&vehicle), peak(&force));
    let err = (pv - pf).abs() / pf.abs();
    println!("moving-force limit: vehicle {pv:.5e} m, force train {pf:.5e} m ({err:.2e})");
    // Measured 3.7e-4 (the mass ratio, 0.17 %, makes the two differ physically by that much).
    common::check_error("moving-force limit", err, 0.01, 3.7e-3);
}

/// Energy balance of a vehicle–beam passage over an irregular rail, step by step:
/// kinetic + strain + contact + gravity potential + dissipated = work of the horizontal
/// propulsion, whose power is Σ P V (∂w_rail/∂x + r′) at the moving contact points.
fn energy_balance(damping: f64, dt: f64) -> (f64, f64) {
    energy_balance_of(5750.0, 1.595e6, damping, 30.0, 1.0e-3, dt)
}

/// As [`energy_balance`] for a given body mass (kg), suspension stiffness (N/m) and damping
/// (N s/m), speed (m/s) and irregularity amplitude (m).
fn energy_balance_of(body: f64, k: f64, damping: f64, speed: f64, amp: f64, dt: f64) -> (f64, f64) {
    let text = format!(
        r#"speed = {speed}
        gravity = {G}
        structure_weight = false
        [[structure.beams]]
        name = "beam"
        length = 25.0
        element_length = 0.5
        element = {{ type = "euler-bernoulli", youngs_modulus = 2.87e9, second_moment = 2.9, mass_per_length = 2303.0 }}
        [[vehicles]]
        vehicle = {{ type = "sprung-mass", body_mass = {body}, wheel_mass = 500.0, stiffness = {k:e}, damping = {damping:e} }}
        [contact]
        law = {{ type = "bilateral", stiffness = 1.0e9 }}
        irregularity = {{ type = "harmonic", amplitude = {amp:e}, wavelength = 5.0 }}
        [analysis]
        time_step = {dt:e}
        duration = {}"#,
        24.0 / speed
    );
    let k_c = 1.0e9;
    let steps = (24.0 / speed / dt).round() as usize;
    let b = common::passage_energy_balance(&text, dt, steps, &|d| 0.5 * k_c * d * d, |_, _, _| {});
    (b.error, b.dissipated_share)
}

#[test]
fn energy_balance_of_a_passage() {
    // Undamped: the balance closes to integrator accuracy (second order in Δt).
    let (e1, _) = energy_balance(0.0, 1e-4);
    let (e2, _) = energy_balance(0.0, 5e-5);
    println!("undamped energy balance error / energy exchanged: {e1:.2e} (Δt = 1e-4 s), {e2:.2e} (5e-5 s)");
    assert!(e1 < 5e-3 && e2 < e1 / 3.0);
    // Damped suspension: the balance holds to 0.5 % of the energy exchanged, while leaving
    // the dissipated part out would break it by several percent.
    let (e3, share) = energy_balance(2.0e5, 1e-4);
    println!("damped: error {e3:.2e}, dissipated / exchanged {share:.3}");
    assert!(e3 < 5e-3 && share > 0.02 && share > 100.0 * e3);
}

#[test]
fn a_load_case_reseeds_a_random_profile_as_the_file_would() {
    // `Scenario::with_case` sets a random irregularity's seed through `Irregularity::with_seed`
    // (before: a JSON round trip); the profile must be the one a file with that seed gives,
    // even when the original's table was already drawn.
    let text = include_str!("../examples/optimise/pad-transition.toml");
    let s = common::parse(text);
    let original: Vec<f64> = (0..50).map(|i| s.contact.irregularity.elevation(i as f64 * 2.1)).collect();
    let case = btcs::optimise::LoadCase { seed: Some(2), ..Default::default() };
    let reseeded = s.with_case(&case);
    let from_file = common::parse(&text.edit("seed = 1, wavelength_min", "seed = 2, wavelength_min"));
    let mut differs = false;
    for (i, before) in original.iter().enumerate() {
        let x = i as f64 * 2.1;
        let (a, b) =
            (reseeded.contact.irregularity.elevation(x), from_file.contact.irregularity.elevation(x));
        assert_eq!(a.to_bits(), b.to_bits(), "x = {x}");
        differs |= a != *before;
    }
    assert!(differs, "the new seed must give another profile");
    // A deterministic irregularity is left as it is.
    let fryba = common::parse(include_str!("../examples/verification/fryba.toml"));
    assert!(fryba.contact.irregularity.with_seed(3).is_none());
}

#[test]
fn a_contact_the_time_step_does_not_resolve_is_warned_about() {
    // A 1000 kg wheel on a bilateral 1e11 N/m contact: f = √(k/m)/2π = 1591.5 Hz, ωΔt = 1.0 at
    // Δt = 1e-4 s (issue #15, item 7: the contact force alternated by ±41 kN step by step
    // under average acceleration). At Δt = 1e-5 s, ωΔt = 0.1: resolved, no warning.
    let text = |dt: f64| {
        format!(
            "speed = 40.0\ngravity = 9.81\n[[structure.beams]]\nname = \"b\"\nlength = 25.0\nelement_length = 0.5\nelement = {{ type = \"euler-bernoulli\", youngs_modulus = 2.943e10, second_moment = 2.9, mass_per_length = 2303.0 }}\n[[vehicles]]\nvehicle = {{ type = \"moving-mass\", mass = 1000.0 }}\n[contact]\nlaw = {{ type = \"bilateral\", stiffness = 1.0e11 }}\n[analysis]\ntime_step = {dt:e}\nduration = 0.01"
        )
    };
    let s = parse(&text(1e-4));
    let prepared = btcs::prepare(&s).unwrap();
    let unresolved = prepared.model.structure.unresolved_contacts(1e-4);
    assert_eq!(unresolved.len(), 1);
    let f = (1e11f64 / 1000.0).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((unresolved[0].frequency - f).abs() < 1e-9 * f, "{unresolved:?}");
    assert!((unresolved[0].omega_dt - 1.0).abs() < 1e-12, "{unresolved:?}");
    assert_eq!(prepared.warnings.len(), 1);
    assert!(
        prepared.warnings[0].contains("1592 Hz") && prepared.warnings[0].contains("ωΔt = 1.00"),
        "{}",
        prepared.warnings[0]
    );
    // summary.json carries it.
    let out = prepared.run(&mut btcs::integrators::NoObserver).unwrap();
    let summary = btcs::output::summary(&out, "t");
    assert_eq!(summary["warnings"].as_array().map(Vec::len), Some(1));
    // Resolved at a tenth of the step; the study's Hertz contacts at 2e-4 s are resolved too.
    assert!(btcs::prepare(&parse(&text(1e-5))).unwrap().warnings.is_empty());
    let study = btcs::diagnostics::load(
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/paper/bridge-zone-optimise.toml").as_ref(),
    )
    .unwrap();
    let p = btcs::prepare(&study).unwrap();
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    assert!(
        btcs::output::summary(&p.run(&mut btcs::integrators::NoObserver).unwrap(), "t")
            .get("warnings")
            .is_none()
    );
}

#[test]
fn a_rigid_rail_carries_a_vehicle_over_the_irregularity_alone() {
    // `element = { type = "rigid" }`: a rail with no degrees of freedom. The wheel over the
    // dip meets exactly what it met off every beam before (the far-beam set-up of dip_run):
    // the same histories, bit for bit, and nothing of the rail in the model.
    let (v, depth) = (30.0, 1.0e-3);
    let (t_far, p_far) = dip_run(v, depth);
    let text = format!(
        r#"speed = {v}
        gravity = {G}
        [[structure.beams]]
        name = "rail"
        length = 10.0
        element_length = 1.0
        element = {{ type = "rigid" }}
        [[vehicles]]
        vehicle = {{ type = "moving-mass", mass = 1800.0 }}
        start = 0.0
        [contact]
        law = {{ type = "hertz", wheel_radius = 0.43 }}
        irregularity = {{ type = "dip", depth = {depth:e}, length = 1.0, start = 2.0 }}
        [analysis]
        time_step = 2e-6
        duration = {}"#,
        5.0 / v
    );
    let s = parse(&text);
    let model = btcs::prepare(&s).unwrap().model;
    assert_eq!(model.structure.dim(), 1, "the wheel alone");
    assert!(model.structure.beams[0].supports.is_empty());
    let out = btcs::simulate(&s).unwrap();
    assert_eq!(out.response.time, t_far);
    let e =
        common::relative_rms_error(&out.response.channel("vehicle1.wheel1.contact").unwrap().values, &p_far);
    println!("rigid rail vs off every beam: {e:.2e}");
    // The same wheel equation; the far beam's own (decoupled, self-weighted) DOFs enter only
    // the iteration's convergence norms, within its 1e-6 tolerance.
    common::check_error("rigid rail = no rail", e, 1e-6, 2e-12);
}

#[test]
fn a_constant_force_on_a_vehicle_adds_to_its_weight() {
    // A quarter car whose `force` is minus its weight runs exactly as under twice the
    // gravity (the structure's weight off in both): the force is distributed like the
    // weight. And at rest its wheel carries weight − force.
    let (body, wheel) = (5750.0, 600.0);
    let w = G * (body + wheel);
    let text = |g: f64, force: f64| {
        format!(
            r#"speed = 20.0
            gravity = {g}
            structure_weight = false
            [[structure.beams]]
            name = "beam"
            length = 20.0
            element_length = 0.5
            element = {{ type = "euler-bernoulli", youngs_modulus = 2.87e9, second_moment = 2.9, mass_per_length = 2303.0 }}
            [[vehicles]]
            vehicle = {{ type = "sprung-mass", body_mass = {body}, wheel_mass = {wheel}, stiffness = 1.595e6, damping = 1.0e4 }}
            start = 1.0
            force = {force:e}
            [contact]
            law = {{ type = "hertz" }}
            irregularity = {{ type = "harmonic", amplitude = 3e-4, wavelength = 3.0 }}
            [analysis]
            time_step = 2e-4
            duration = 0.8"#
        )
    };
    let pushed = btcs::simulate(&parse(&text(G, -w))).unwrap().response;
    let heavy = btcs::simulate(&parse(&text(2.0 * G, 0.0))).unwrap().response;
    for name in ["vehicle1.wheel1.contact", "vehicle1.body.acceleration"] {
        let (a, b) = (&pushed.channel(name).unwrap().values, &heavy.channel(name).unwrap().values);
        let e = common::relative_rms_error(a, b);
        println!("{name}: force = −W vs 2g: {e:.2e}");
        // The same equations with the load summed in another order, and the nonlinear
        // iteration's 1e-6 tolerance.
        common::check_error(&format!("{name}, constant force"), e, 1e-6, 1e-8);
    }
    let at_rest = btcs::statics::static_analysis(&parse(&text(G, 2.0e4))).unwrap();
    let p = at_rest.profile.wheels[0].force;
    assert!((p - (w - 2.0e4)).abs() < 1e-6 * w, "{p} vs {}", w - 2.0e4);
}
