//! Track–bridge structure against closed forms: rail on a Winkler bed (static point load,
//! moving load at 0.5 v_cr), discrete supports versus the smeared bed, nonlinear laws,
//! lifted zones under mesh refinement, bridge frequencies with and without track,
//! Timoshenko versus Euler–Bernoulli.

mod common;

use common::Edit;

use std::f64::consts::PI;

use btcs::integrators::static_equilibrium;
use btcs::model::Model;
use btcs::model::foundation::{Bilinear, DirectionDependent, FoundationLaw, KelvinVoigt, Tensionless};
use btcs::model::linalg::SolverChoice;
use common::parse;
use common::{EB_RAIL, EI_RAIL, track};
use proptest::prelude::*;

fn static_model(text: &str) -> (Model, Vec<f64>) {
    let s = parse(text);
    let model = btcs::prepare(&s).unwrap().model;
    let u = static_equilibrium(&model, 0.0, SolverChoice::Auto).unwrap();
    (model, u)
}

fn rail_w(model: &Model, u: &[f64], x: f64) -> f64 {
    model.structure.beam_point_terms(0, x).unwrap().iter().map(|&(d, w)| w * u[d]).sum()
}

#[test]
fn winkler_beam_under_a_static_point_load() {
    // Continuous bed: 3e7 N/m per support at 0.6 m → k = 5e7 N/m²; β = (k/4EI)^¼.
    let (ks, spacing, p): (f64, f64, f64) = (3.0e7, 0.6, 1.0e5);
    let k = ks / spacing;
    let beta = (k / (4.0 * EI_RAIL)).powf(0.25);
    let bed =
        format!("formulation = \"continuous\"\nbed = {{ type = \"kelvin-voigt\", stiffness = {ks:e} }}");
    let (model, u) = static_model(&track(60.0, 0.1, EB_RAIL, &bed, p, 30.0, ""));
    let w0 = -rail_w(&model, &u, 30.0);
    let exact_w = p * beta / (2.0 * k);
    // Moment under the load from the probe machinery (mean of the two elements at the node).
    let probe = btcs::model::probe::CompiledProbe::compile(
        &btcs::model::ProbeSpec {
            beam: Some("rail".into()),
            x: 30.0,
            ..btcs::model::ProbeSpec::new("m", btcs::model::Quantity::BendingMoment)
        },
        &model.structure,
        1.0,
        &btcs::model::KeyPath::root(),
    )
    .unwrap();
    let m0 = probe.evaluate(&model.structure, 0.0, &u, &u, &u);
    let exact_m = p / (4.0 * beta);
    // First zero crossing of the deflection to the right of the load.
    let mut x = 30.0;
    while rail_w(&model, &u, x + 0.001) < 0.0 {
        x += 0.001;
    }
    let zero = x - 30.0;
    let exact_zero = 3.0 * PI / (4.0 * beta);
    let (ew, em, ez) = (
        (w0 - exact_w).abs() / exact_w,
        (m0 - exact_m).abs() / exact_m,
        (zero - exact_zero).abs() / exact_zero,
    );
    println!(
        "Winkler: w0 {w0:.5e} vs {exact_w:.5e} ({ew:.2e}); M0 {m0:.5e} vs {exact_m:.5e} ({em:.2e}); zero {zero:.4} vs {exact_zero:.4} m ({ez:.2e})"
    );
    // Measured 7.9e-7, 2.3e-3 (the moment is the mean of two elements' end values) and
    // 1.5e-4 (the zero is searched on a 1 mm grid: its regression bound is that grid).
    common::check_error("Winkler, deflection under the load", ew, 0.01, 7.9e-6);
    common::check_error("Winkler, moment under the load", em, 0.01, 5e-3);
    common::check_error("Winkler, first zero", ez, 0.02, 1e-3 / exact_zero + 1.5e-4);
}

#[test]
fn discrete_supports_versus_the_smeared_bed() {
    let (ks, p) = (3.0e7, 1.0e5);
    let cont =
        format!("formulation = \"continuous\"\nbed = {{ type = \"kelvin-voigt\", stiffness = {ks:e} }}");
    let disc = format!("pad = {{ type = \"kelvin-voigt\", stiffness = {ks:e} }}");
    let (mc, uc) = static_model(&track(60.0, 0.1, EB_RAIL, &cont, p, 30.3, ""));
    let wc = -rail_w(&mc, &uc, 30.3);
    // Sleepers at 0.3, 0.9, …: 30.3 is on a sleeper, 30.0 midway between two.
    let (md, ud) = static_model(&track(60.0, 0.1, EB_RAIL, &disc, p, 30.3, ""));
    let on_sleeper = -rail_w(&md, &ud, 30.3);
    let (md2, ud2) = static_model(&track(60.0, 0.1, EB_RAIL, &disc, p, 30.0, ""));
    let mid_bay = -rail_w(&md2, &ud2, 30.0);
    let (d1, d2) = ((on_sleeper - wc) / wc, (mid_bay - wc) / wc);
    println!("discrete vs continuous: on a sleeper {d1:+.3e}, mid-bay {d2:+.3e} (continuous w = {wc:.5e} m)");
    assert!(d1.abs() < 0.03 && d2.abs() < 0.03);
    // The discrete rail is softer between sleepers than over one.
    assert!(mid_bay > on_sleeper);
}

#[test]
fn moving_load_at_half_the_critical_speed() {
    // EI = 6.4e6 N m², m = 300 kg/m, k = 5e7 N/m²: v_cr = (4EIk/m²)^¼ = 345.3 m/s.
    let (ei, m, k, p): (f64, f64, f64, f64) = (6.4e6, 300.0, 5.0e7, 1.0e5);
    let v_cr = (4.0 * ei * k / (m * m)).powf(0.25);
    let v = 0.5 * v_cr;
    let beta = (k / (4.0 * ei)).powf(0.25);
    let w_static = p * beta / (2.0 * k);
    let exact = w_static / (1.0 - 0.25f64).sqrt();
    // ζ ≈ 0.5 % of the bed's own frequency: light, so the undamped closed form applies.
    let c = 0.01 * (k * m).sqrt() * 0.6;
    let rail = format!(
        "{{ type = \"euler-bernoulli\", youngs_modulus = {ei:e}, second_moment = 1.0, mass_per_length = {m} }}"
    );
    let bed = format!(
        "formulation = \"continuous\"\nbed = {{ type = \"kelvin-voigt\", stiffness = {:e}, damping = {c:e} }}",
        k * 0.6
    );
    // The load appears abruptly at x = 5 m; its start transient has died out 145 m later
    // (at 60 m the peak is still 3.6 % low).
    let text =
        track(240.0, 0.1, &rail, &bed, p, 5.0, "").edit("speed = 1.0", &format!("speed = {v:e}")).edit(
            "time_step = 1e-4\n        duration = 1e-4",
            &format!("time_step = 5e-5\n        duration = {}", 155.0 / v),
        ) + "\n[[probes]]\nname = \"w150\"\nbeam = \"rail\"\nx = 150.0\nquantity = \"displacement\"\n";
    let s = parse(&text);
    let out = btcs::simulate(&s).unwrap();
    let peak = -out.response.channel("w150").unwrap().values.iter().cloned().fold(0.0, f64::min);
    let err = (peak - exact).abs() / exact;
    println!(
        "v = 0.5 v_cr = {v:.1} m/s: peak {peak:.5e} m vs w_static/√(1−¼) = {exact:.5e} m, error {err:.2e}"
    );
    // Measured 2.0e-3 (damping ≈ 0.5 % and the start transient's rest).
    common::check_error("moving load at 0.5 v_cr", err, 0.02, 5e-3);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Tensionless: never a tensile reaction, and zero whenever the layer is open.
    #[test]
    fn tensionless_is_never_tensile(d in -1e-2..1e-2f64, rate in -1.0..1.0f64, k in 1e6..1e9f64, c in 0.0..1e5f64, g in 0.1..3.0f64) {
        let r = Tensionless { stiffness: k, damping: c }.reaction(d, rate, g);
        prop_assert!(r.force >= 0.0);
        if d <= 0.0 { prop_assert_eq!(r.force, 0.0); }
    }

    /// Direction-dependent bed: once the rail has risen above its bed, the resistance never
    /// exceeds the friction limit; compressed, it never pulls.
    #[test]
    fn direction_dependent_upward_motion_meets_at_most_friction(d in -1e-2..1e-2f64, rate in -2.0..2.0f64, f in 0.0..1e4f64, k in 1e6..1e9f64) {
        let law = DirectionDependent { stiffness: k, damping: 5e4, friction: f, regularisation_velocity: 0.01 };
        let r = law.reaction(d, rate, 1.0);
        if d <= 0.0 {
            prop_assert!(r.force.abs() <= f * (1.0 + 1e-12));
            // Friction opposes the relative motion: upward motion of the rail (δ̇ < 0) is resisted downward (r ≤ 0).
            prop_assert!(r.force * rate >= 0.0);
        } else {
            prop_assert!(r.force >= 0.0);
        }
        prop_assert!(law.dissipation(d, rate, 1.0) >= 0.0);
    }

    /// Bilinear and Kelvin–Voigt laws are continuous at δ = 0 and their reference is the
    /// compression branch.
    #[test]
    fn bilinear_and_kelvin_voigt_branches(d in -1e-3..1e-3f64, rate in -1.0..1.0f64) {
        let b = Bilinear { compression_stiffness: 6e7, tension_stiffness: 1e7, damping: 1e3 };
        let r = b.reaction(d, rate, 1.0);
        let k = if d > 0.0 { 6e7 } else { 1e7 };
        prop_assert!((r.force - (k * d + 1e3 * rate)).abs() <= 1e-9 * r.force.abs().max(1.0));
        let kv = KelvinVoigt { stiffness: 6e7, damping: 1e3 };
        prop_assert!((kv.reaction(d, rate, 2.0).force - (1.2e8 * d + 1e3 * rate)).abs() <= 1e-6);
        prop_assert!(kv.is_linear() && !b.is_linear());
    }

    /// Each law's reference region (`FoundationLaw::reference_region`, which the active-set
    /// solver tests instead of calling the law) holds: inside it the reaction *is* the
    /// reference, force and tangents, bit for bit; and it is tight — just outside its closure
    /// bound (or with the reference force ≤ its bound) the law departs for some state.
    #[test]
    fn reference_regions_hold_and_are_tight(d in -1e-3..1e-3f64, rate in -1.0..1.0f64, k in 1e6..1e9f64, c in 0.0..1e5f64, g in 0.3..3.0f64) {
        let laws: [Box<dyn FoundationLaw>; 4] = [
            Box::new(Tensionless { stiffness: k, damping: c }),
            Box::new(DirectionDependent { stiffness: k, damping: c, friction: 5e3, regularisation_velocity: 0.01 }),
            Box::new(Bilinear { compression_stiffness: k, tension_stiffness: 0.2 * k, damping: c }),
            Box::new(KelvinVoigt { stiffness: k, damping: c }),
        ];
        for law in &laws {
            let Some(region) = law.reference_region(g) else {
                prop_assert!(law.is_linear(), "{law:?}: a nonlinear bundled law states a region");
                continue;
            };
            let (k0, c0) = law.reference(g);
            let inside = d >= region.closure_from && k0 * d + c0 * rate > region.force_from;
            let r = law.reaction(d, rate, g);
            if inside {
                prop_assert_eq!(r.force, k0 * d + c0 * rate, "{:?} at δ = {}, δ̇ = {}", law, d, rate);
                prop_assert_eq!((r.stiffness, r.damping), (k0, c0));
            }
            // Tight: an open layer (δ < 0, below every bundled region) departs.
            let open = law.reaction(-1e-4, 0.0, g);
            prop_assert!(open.force != -1e-4 * k0, "{law:?}: no departure below its region");
        }
    }
}

/// Extent of the contact zone around the load: the first x to the right of the load where
/// the rail has risen to its unloaded bed level (closure 0), found on a 1 mm grid.
fn contact_half_length(le: f64) -> f64 {
    let bed = "formulation = \"continuous\"\nbed = { type = \"tensionless\", stiffness = 3.0e7 }";
    let text = track(40.0, le, EB_RAIL, bed, 2.0e5, 20.0, "gravity = 9.81");
    let s = parse(&text);
    let model = btcs::prepare(&s).unwrap().model;
    let u = match static_equilibrium(&model, 0.0, SolverChoice::Auto) {
        Ok(u) => u,
        Err(e) => panic!("element length {le}: {e}"),
    };
    let mut x = 20.0;
    while rail_w(&model, &u, x) < 0.0 {
        x += 0.001;
    }
    x - 20.0
}

#[test]
fn lifted_zone_converges_under_mesh_refinement() {
    // 200 kN on a rail (with its self-weight) on a tensionless bed: the rail lifts off beyond
    // a contact zone around the load, whose extent converges as the mesh is refined.
    let a: Vec<f64> = [0.4, 0.2, 0.1, 0.05].iter().map(|&le| contact_half_length(le)).collect();
    println!("contact half-length vs element length 0.4/0.2/0.1/0.05 m: {a:?}");
    let d: Vec<f64> = a.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    assert!(d[2] <= d[1] && d[1] <= d[0] && d[2] < 0.01 * a[3], "{a:?}");
    // Linear theory would lift off beyond 3π/(4β) = 2.0 m only in the absence of weight;
    // the contact zone must be of that order.
    assert!(a[3] > 1.0 && a[3] < 4.0);
}

#[test]
fn bridge_frequencies_alone_and_with_track() {
    let deck = r#"{ type = "euler-bernoulli", youngs_modulus = 3.45e10, second_moment = 5.4735, mass_per_length = 17000.0 }"#;
    // Three 32 m simply supported spans (half of a single-track deck per rail).
    let alone = parse(&format!(
        r#"speed = 1.0
        [analysis]
        time_step = 1e-3
        [[structure.beams]]
        name = "deck"
        spans = [32.0, 32.0, 32.0]
        continuous = false
        element_length = 0.5
        element = {deck}"#
    ));
    let f_alone = btcs::prepare(&alone).unwrap().model.structure.natural_frequencies(3).unwrap();
    let exact = PI / (2.0 * 32.0f64.powi(2)) * (3.45e10 * 5.4735 / 17000.0f64).sqrt();
    for f in &f_alone {
        assert!((f - exact).abs() / exact < 1e-3, "{f} vs {exact}");
    }
    let with_track = parse(&format!(
        r#"speed = 1.0
        [analysis]
        time_step = 1e-3
        [track]
        rail = {EB_RAIL}
        sleeper_mass = 125.0
        pad = {{ type = "kelvin-voigt", stiffness = 6.5e7 }}
        ballast = {{ type = "kelvin-voigt", stiffness = 1.3775e8 }}
        ballast_mass = 531.4
        subgrade = {{ type = "kelvin-voigt", stiffness = 7.75e7 }}
        [[zones]]
        name = "left"
        length = 30.0
        [[zones]]
        name = "bridge"
        bridge = {{ spans = [32.0, 32.0, 32.0], element = {deck}, element_length = 0.6 }}
        [[zones]]
        name = "right"
        length = 30.0"#
    ));
    let f_track = btcs::prepare(&with_track).unwrap().model.structure.natural_frequencies(1).unwrap()[0];
    let shift = f_track / exact - 1.0;
    println!(
        "deck alone f1 = {exact:.4} Hz (FE {:.4}); with track {f_track:.4} Hz ({:+.2} %)",
        f_alone[0],
        100.0 * shift
    );
    // The ballast and sleepers add about 6 % to the deck mass (−3 % on f) and the continuous
    // rail couples the spans: the first frequency moves down by a few percent.
    assert!(shift < 0.0 && shift > -0.10, "{shift}");
}

#[test]
fn timoshenko_matches_euler_bernoulli_when_slender_and_departs_at_short_wavelengths() {
    let timo = r#"{ type = "timoshenko", youngs_modulus = 2.1e11, second_moment = 3.055e-5, mass_per_length = 60.21, area = 7.69e-3, shear_modulus = 7.7e10, shear_factor = 0.38 }"#;
    let eb = r#"{ type = "euler-bernoulli", youngs_modulus = 2.1e11, second_moment = 3.055e-5, mass_per_length = 60.21 }"#;
    let beam = |elem: &str, l: f64, le: f64| {
        parse(&format!(
            "speed = 1.0\n[analysis]\ntime_step = 1e-3\n[[structure.beams]]\nname = \"r\"\nlength = {l}\nelement_length = {le}\nelement = {elem}"
        ))
    };
    // Static: 10 m simply supported rail, mid-span load.
    let static_w = |elem: &str| {
        let s = beam(elem, 10.0, 0.1);
        let m = btcs::prepare(&s).unwrap().model;
        let mut f = vec![0.0; m.structure.dim()];
        m.structure.add_point_force(0, 5.0, -1.0e4, &mut f);
        let mut solver = btcs::model::linalg::factorise(&m.structure.stiffness, SolverChoice::Auto).unwrap();
        solver.solve_in_place(&mut f);
        m.structure.beam_point_terms(0, 5.0).unwrap().iter().map(|&(d, w)| w * f[d]).sum::<f64>()
    };
    let (wt, we) = (static_w(timo), static_w(eb));
    let ds = (wt - we).abs() / we.abs();
    println!("slender static: Timoshenko {wt:.6e}, Euler–Bernoulli {we:.6e} m ({ds:.2e})");
    // The shear deflection itself (measured 0.34 %), physics rather than error: kept within
    // 2 % of its value as its regression bound.
    assert!(ds < 0.005);
    assert!((ds - 3.4e-3).abs() < 0.02 * 3.4e-3 + 5e-5, "shear deflection share {ds:.4e}: it was 3.4e-3");
    // Frequencies of a 2 m simply supported rail segment: the closed form of the Timoshenko
    // beam, det [κGAk² − mω², −κGAk; −κGAk, EIk² + κGA − ρIω²] = 0, k = nπ/L.
    let (e, i, m, a, g, kap) = (2.1e11, 3.055e-5, 60.21, 7.69e-3, 7.7e10, 0.38);
    let (ei, gs, ri) = (e * i, kap * g * a, m * i / a);
    let l = 2.0;
    let ft = btcs::prepare(&beam(timo, l, 0.02)).unwrap().model.structure.natural_frequencies(6).unwrap();
    let fe = btcs::prepare(&beam(eb, l, 0.02)).unwrap().model.structure.natural_frequencies(6).unwrap();
    for n in [1usize, 3, 6] {
        let k = n as f64 * PI / l;
        // (gs k² − m w)(ei k² + gs − ri w) − gs² k² = 0 in w = ω²: lower root.
        let (qa, qb, qc) = (m * ri, -(m * (ei * k * k + gs) + ri * gs * k * k), gs * k * k * ei * k * k);
        let w = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let exact = w.sqrt() / (2.0 * PI);
        let eb_exact = k * k * (ei / m).sqrt() / (2.0 * PI);
        let err = (ft[n - 1] - exact).abs() / exact;
        println!(
            "L = 2 m mode {n}: Timoshenko FE {:.2} Hz, closed form {exact:.2} Hz ({err:.1e}); Euler–Bernoulli {:.2} Hz ({:+.1} %)",
            ft[n - 1],
            fe[n - 1],
            100.0 * (eb_exact / exact - 1.0)
        );
        // Measured 2.7e-6, 1.3e-4, 1.0e-3 for modes 1, 3, 6: bounds ten times those, for mode 6
        // 4e-3 (ten times would pass the tolerance itself).
        let bound = match n {
            1 => 2.7e-5,
            3 => 1.3e-3,
            _ => 4e-3,
        };
        common::check_error(&format!("Timoshenko mode {n}"), err, 0.005, bound);
    }
    // At mode 6 (wavelength 0.67 m) shear and rotary inertia matter: EB is ≥ 10 % too stiff.
    assert!(fe[5] > 1.10 * ft[5]);
}

/// A weightless infinite beam on a tensionless Winkler bed under a point load P (EI, k per
/// metre): in the contact zone |x| < a, EI y'''' + k y = 0 (y down), with y'(0) = 0 and
/// EI y'''(0⁺) = P/2 by symmetry (half the load on each side, y down); beyond it the beam is unloaded, so at x = a the deflection
/// (the bed's level), the moment and the shear vanish. Four constants and a from five
/// conditions: the constants solve y'(0), y'''(0), y(a), y''(a) exactly, and a is the root of
/// y'''(a) = 0 by bisection. Returns (a, y(0)).
// Indexed loops: the 4 × 4 elimination reads and writes two rows of one array.
#[allow(clippy::needless_range_loop)]
fn tensionless_point_load(p: f64, ei: f64, k: f64) -> (f64, f64) {
    let beta = (k / (4.0 * ei)).powf(0.25);
    // Derivative `n` of the four solutions e^{±βx}(cos βx, sin βx) at x, from the complex
    // exponentials e^{(±1 + i)βx}.
    let basis = |x: f64, n: i32| -> [f64; 4] {
        let mut out = [0.0; 4];
        for (j, s) in [1.0f64, -1.0].iter().enumerate() {
            let (re, im) = (s * beta, beta);
            let (mut pr, mut pi) = (1.0, 0.0);
            for _ in 0..n {
                (pr, pi) = (pr * re - pi * im, pr * im + pi * re);
            }
            let e = (s * beta * x).exp();
            let (er, ei_) = (e * (beta * x).cos(), e * (beta * x).sin());
            out[2 * j] = pr * er - pi * ei_;
            out[2 * j + 1] = pr * ei_ + pi * er;
        }
        out
    };
    let solve = |a: f64| -> [f64; 4] {
        let mut m = [basis(0.0, 1), basis(0.0, 3), basis(a, 0), basis(a, 2)];
        let mut rhs = [0.0, p / (2.0 * ei), 0.0, 0.0];
        for c in 0..4 {
            let piv = (c..4).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs())).unwrap();
            m.swap(c, piv);
            rhs.swap(c, piv);
            for r in c + 1..4 {
                let f = m[r][c] / m[c][c];
                for q in c..4 {
                    m[r][q] -= f * m[c][q];
                }
                rhs[r] -= f * rhs[c];
            }
        }
        let mut x = [0.0; 4];
        for c in (0..4).rev() {
            x[c] = (rhs[c] - (c + 1..4).map(|q| m[c][q] * x[q]).sum::<f64>()) / m[c][c];
        }
        x
    };
    let eval =
        |coef: &[f64; 4], x: f64, n: i32| basis(x, n).iter().zip(coef).map(|(b, c)| b * c).sum::<f64>();
    let shear_at_end = |a: f64| eval(&solve(a), a, 3);
    let (mut lo, mut hi) = (0.3 / beta, 3.0 / beta);
    assert!(shear_at_end(lo).signum() != shear_at_end(hi).signum(), "no root bracketed");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if shear_at_end(mid).signum() == shear_at_end(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let a = 0.5 * (lo + hi);
    (a, eval(&solve(a), 0.0, 0))
}

#[test]
fn static_equilibrium_converges_at_the_round_off_floor() {
    // A weightless rail on a tensionless bed under a standing 200 kN: Newton finds the contact
    // pattern in a few iterations and then stalls at the round-off floor of the solve, some
    // 1e-9 … 1e-8 of the deflection for these meshes (issue #15, item 5) — it must stop there
    // as converged, with the lifted zone of the weighted case's order, not fail after 60
    // iterations.
    let bed = "formulation = \"continuous\"\nbed = { type = \"tensionless\", stiffness = 3.0e7 }";
    for (length, le) in [(20.0, 0.1), (8.0, 0.04), (40.0, 0.02)] {
        let s = parse(&track(length, le, EB_RAIL, bed, 2.0e5, length / 2.0, ""));
        let model = btcs::prepare(&s).unwrap().model;
        let u = match static_equilibrium(&model, 0.0, SolverChoice::Auto) {
            Ok(u) => u,
            Err(e) => panic!("{length} m rail at {le} m: {e}"),
        };
        let mid = length / 2.0;
        let w = -rail_w(&model, &u, mid);
        // Contact ends where the rail rises back to the bed's level (y = 0), on a grid of a
        // tenth of an element.
        let mut x = mid;
        while -rail_w(&model, &u, x) > 0.0 {
            x += 0.1 * le;
        }
        let (a_ref, w_ref) = tensionless_point_load(2.0e5, EI_RAIL, 3.0e7 / 0.6);
        let (ew, ea) = ((w - w_ref).abs() / w_ref.abs(), (x - mid - a_ref).abs() / a_ref);
        assert!(w_ref > 0.0, "the reference deflects down: {w_ref}");
        println!(
            "{length} m at {le} m: w under the load {w:.6e} m vs {w_ref:.6e} m ({ew:.1e}); contact half-length {:.4} m vs {a_ref:.4} m ({ea:.1e})",
            x - mid
        );
        // The bed is springs at four Gauss points per element: the contact edge is resolved
        // to about one element, so 1 % on w0 and two elements on a. Measured: w0 within 1.5e-5
        // (all three meshes), a within one element; regression bound 1e-4 on w0.
        common::check_error("tensionless point load, w0", ew, 0.01, 1e-4);
        assert!((x - mid - a_ref).abs() < 2.0 * le + 1e-9, "{} vs {a_ref}", x - mid);
    }
}
