//! The criteria of a passage against closed forms: the reference paper's D₂ integrals (d21, d22, d23) for
//! a load moving slowly over a rail on a Winkler bed, with their discretisation convergence;
//! R_min, W_max and ΔQ/Q against the extrema of the probe histories.

mod common;

use common::{Edit, parse};

/// CHN60 rail, EI = 6.624e6 N m².
const EI: f64 = 2.059e11 * 3.217e-5;
const P: f64 = 1.0e5;
const SPEED: f64 = 20.0;

/// A 60 m rail on a continuous (or discrete) Kelvin–Voigt bed of `ks` N/m and `cs` N s/m per
/// 0.6 m support, a 100 kN force moving from x = 20 m at 20 m/s for `duration` s, with the
/// given `[[criteria]]` tables.
fn rail_run(formulation: &str, le: f64, ks: f64, cs: f64, duration: f64, criteria: &str) -> btcs::Outcome {
    let layer = if formulation == "continuous" { "bed" } else { "pad" };
    let text = format!(
        r#"speed = {SPEED}
        gravity = 9.81
        structure_weight = false
        [track]
        formulation = "{formulation}"
        rail = {{ type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }}
        rail_element_length = {le}
        sleeper_spacing = 0.6
        {layer} = {{ type = "kelvin-voigt", stiffness = {ks:e}, damping = {cs:e} }}
        [[zones]]
        name = "embankment"
        length = 60.0
        [[loads]]
        type = "moving-force"
        load = {P:e}
        start = 20.0
        {criteria}
        [analysis]
        time_step = 1e-4
        duration = {duration}
        integrator = {{ type = "hht-alpha", alpha = -0.1 }}"#
    );
    btcs::simulate(&parse(&text)).unwrap()
}

/// [`rail_run`] for 1 s with d21, d22 and d23 (target `q`) integrated over the zone
/// [10, 50] m during [0.1, 0.9] s.
fn winkler_run(formulation: &str, le: f64, ks: f64, cs: f64, q: f64) -> btcs::Outcome {
    let criteria = ["load", "damping", "deviation"]
        .map(|m| {
            let target = if m == "deviation" { format!("target = {q:e}\n") } else { String::new() };
            format!("[[criteria]]\ntype = \"bed-integral\"\nmeasure = \"{m}\"\n{target}zone = [10.0, 50.0]\nwindow = [0.1, 0.9]")
        })
        .join("\n");
    rail_run(formulation, le, ks, cs, 1.0, &criteria)
}

fn criterion(o: &btcs::Outcome, name: &str) -> f64 {
    o.criteria.iter().find(|c| c.name == name).unwrap_or_else(|| panic!("no criterion {name}")).value
}

#[test]
fn bed_integrals_of_a_slow_load_on_a_winkler_rail() {
    // Quasi-static (v = 20 m/s ≪ v_cr ≈ 780 m/s): U(ξ) = P β/2 e^{−β|ξ|}(cos βξ + sin β|ξ|)
    // with ∫U dξ = P, ∫U² dξ = 3P²β/8; the bed velocity is −v w′(ξ) with
    // ∫w′² dξ = P²β³/(4k²). Over T = 0.8 s and L = 40 m:
    // d21 = 3P²β/8 · T, d22 = c² v² P²β³/(4k²) · T, d23 = (3P²β/8 − 2QP + Q²L) · T.
    let (ks, cs, q) = (3.0e7, 2.0e4, 2.0e4);
    let (k, c) = (ks / 0.6, cs / 0.6);
    let beta = (k / (4.0 * EI)).powf(0.25);
    let (t, l) = (0.8, 40.0);
    let d21 = 3.0 * P * P * beta / 8.0 * t;
    let d22 = c * c * SPEED * SPEED * P * P * beta.powi(3) / (4.0 * k * k) * t;
    let d23 = (3.0 * P * P * beta / 8.0 - 2.0 * q * P + q * q * l) * t;
    let mut last = [f64::INFINITY; 3];
    for le in [0.3, 0.15, 0.075] {
        let o = winkler_run("continuous", le, ks, cs, q);
        let got = [criterion(&o, "d21"), criterion(&o, "d22"), criterion(&o, "d23")];
        let err = [0, 1, 2].map(|i| (got[i] - [d21, d22, d23][i]).abs() / [d21, d22, d23][i]);
        println!(
            "continuous bed, rail elements {le} m: d21 {:.5e} ({:.2e}), d22 {:.5e} ({:.2e}), d23 {:.5e} ({:.2e})",
            got[0], err[0], got[1], err[1], got[2], err[2]
        );
        if le == 0.075 {
            // Measured 7.7e-4, 1.0e-3, 3.1e-4 (the mesh's O(h²) part).
            common::check_error("d21", err[0], 0.01, 7.7e-3);
            common::check_error("d22", err[1], 0.03, 1.0e-2);
            common::check_error("d23", err[2], 0.01, 3.1e-3);
        }
        // Mesh refinement does not move d21 away from the closed form.
        assert!(err[0] <= last[0] * 1.05 + 1e-4, "{err:?} vs {last:?}");
        last = err;
    }
    println!("closed forms: d21 {d21:.5e}, d22 {d22:.5e}, d23 {d23:.5e} N² s/m");
}

#[test]
fn discrete_bed_integrals_approach_the_smeared_bed() {
    // Discrete pads every 0.6 m (U = R/0.6 per metre over each bay) against the same bed
    // smeared: the integrals differ by the discreteness of the support only.
    let (ks, cs, q) = (3.0e7, 2.0e4, 2.0e4);
    let d = winkler_run("discrete", 0.15, ks, cs, q);
    let c = winkler_run("continuous", 0.15, ks, cs, q);
    for name in ["d21", "d22", "d23"] {
        let (a, b) = (criterion(&d, name), criterion(&c, name));
        println!("{name}: discrete {a:.5e}, continuous {b:.5e} ({:+.2e})", (a - b) / b);
        assert!((a - b).abs() / b < 0.05, "{name}");
    }
}

#[test]
fn bed_integrals_over_other_zones_and_windows_are_each_what_they_are_alone() {
    // The recorder evaluates the connections of all bed integrals once a step and shares
    // them; integrals over overlapping zones with their own windows must come out exactly as
    // each does in a run of its own (the same arithmetic in the same order).
    let tables = [
        "[[criteria]]\ntype = \"bed-integral\"\nmeasure = \"load\"\nzone = [10.0, 50.0]\nwindow = [0.1, 0.4]",
        "[[criteria]]\ntype = \"bed-integral\"\nmeasure = \"damping\"\nzone = [24.0, 31.0]\nwindow = [0.2, 0.3]",
        "[[criteria]]\ntype = \"bed-integral\"\nmeasure = \"deviation\"\ntarget = 2.0e4\nzone = [5.0, 28.0]",
    ];
    let names = ["d21", "d22", "d23"];
    let run = |criteria: &str| rail_run("discrete", 0.3, 3.0e7, 2.0e4, 0.5, criteria);
    let together = run(&tables.join("\n"));
    for (table, name) in tables.iter().zip(names) {
        let alone = run(table);
        let (a, b) = (criterion(&together, name), criterion(&alone, name));
        println!("{name}: together {a:.12e}, alone {b:.12e}");
        assert!(a > 0.0 && a.is_finite(), "{name}: {a}");
        assert_eq!(a.to_bits(), b.to_bits(), "{name}: {a} together, {b} alone");
    }
}

/// A 10-DOF ICE3 coach over a 60 m discrete track with an irregular rail, with the passage
/// criteria.
const COACH_RUN: &str = r#"speed = 70.0
        gravity = 9.81
        [track]
        rail = { type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }
        rail_element_length = 0.3
        sleeper_mass = 125.0
        ballast_mass = 531.4
        pad = { type = "direction-dependent", stiffness = 6.5e7, damping = 7.5e4, friction = 5.0e3 }
        ballast = { type = "tensionless", stiffness = 1.3775e8, damping = 5.88e4 }
        subgrade = { type = "kelvin-voigt", stiffness = 7.75e7, damping = 3.115e4 }
        [[zones]]
        name = "embankment"
        length = 60.0
        [[vehicles]]
        name = "coach"
        start = 40.0
        vehicle = { type = "car", body_mass = 47800.0, body_pitch_inertia = 1.958e6, bogie_mass = 3500.0, bogie_pitch_inertia = 1715.0, wheelset_mass = 1800.0, primary_stiffness = 2.4e6, primary_damping = 2.0e4, secondary_stiffness = 0.7e6, secondary_damping = 4.0e4, bogie_distance = 17.375, axle_base = 2.5 }
        [contact]
        irregularity = { type = "dip", depth = 1.5e-3, length = 1.0, start = 44.0 }
        [[criteria]]
        type = "min-contact-force"
        [[criteria]]
        type = "min-contact-force"
        wheel = 2
        name = "R_min.wheel2"
        [[criteria]]
        type = "max-body-acceleration"
        [[criteria]]
        type = "wheel-unloading"
        [[criteria]]
        type = "bed-load-under-wheels"
        vehicle = "coach"
        statistic = "max"
        [analysis]
        time_step = 1e-4
        duration = 0.2"#;

fn car_run() -> btcs::Outcome {
    btcs::simulate(&parse(COACH_RUN)).unwrap()
}

#[test]
fn r_min_w_max_and_unloading_are_the_extrema_of_the_histories() {
    let o = car_run();
    let r = &o.response;
    let contact: Vec<_> = (1..=4).map(|j| r.channel(&format!("coach.wheel{j}.contact")).unwrap()).collect();
    let min_all = contact.iter().flat_map(|c| c.values.iter().copied()).fold(f64::INFINITY, f64::min);
    let min_2 = contact[1].values.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(criterion(&o, "R_min"), min_all);
    assert_eq!(criterion(&o, "R_min.wheel2"), min_2);
    let w = ["coach.body.acceleration", "coach.body.acceleration.front", "coach.body.acceleration.rear"]
        .iter()
        .flat_map(|n| r.channel(n).unwrap().values.iter().map(|x| x.abs()))
        .fold(0.0, f64::max);
    assert_eq!(criterion(&o, "W_max"), w);
    let dq = contact
        .iter()
        .map(|c| (c.values[0] - c.values.iter().copied().fold(f64::INFINITY, f64::min)) / c.values[0])
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(criterion(&o, "dQ/Q"), dq);
    let bed_max = (1..=4)
        .flat_map(|j| r.channel(&format!("coach.wheel{j}.bed-load")).unwrap().values.iter().copied())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(criterion(&o, "coach.bed-load.max"), bed_max);
    println!(
        "coach over a 1.5 mm dip at 70 m/s: R_min {:.0} N, W_max {:.3} m/s², ΔQ/Q {:.3}, max bed load {:.0} N",
        min_all, w, dq, bed_max
    );
    // The constraints carry the reference paper's limits.
    let rmin = o.criteria.iter().find(|c| c.name == "R_min").unwrap();
    assert_eq!(rmin.limits.lower, Some(23_814.0));
    let wmax = o.criteria.iter().find(|c| c.name == "W_max").unwrap();
    assert_eq!(wmax.limits.upper, Some(0.35));
    let summary = btcs::output::summary(&o, "car");
    let c = &summary["constraints"]["R_min"];
    assert_eq!(c["pass"].as_bool().unwrap(), min_all >= 23_814.0);
    assert!((c["margin"].as_f64().unwrap() - (min_all - 23_814.0)).abs() < 1e-9);
}

#[test]
fn dynamic_amplification_of_frybas_moving_force() {
    // One force crossing a simply supported beam: DAF = max_t w(L/2, t) / (P L³/48EI) from
    // the modal series (60 modes), against the criterion (static-displacement probe from the
    // influence line, dynamic probe) — within 1 %.
    for alpha in [0.1, 0.25, 0.5] {
        let case = common::FrybaCase::with_speed_parameter(alpha);
        let text = case.scenario(50, 1e-4, 0.0, r#"{ type = "newmark", variant = "average-acceleration" }"#)
            + "\n[[criteria]]\ntype = \"dynamic-amplification\"\nbeam = \"beam\"\nx = 12.5\n";
        let o = btcs::simulate(&parse(&text)).unwrap();
        let daf = criterion(&o, "DAF");
        let t_exit = case.length / case.speed;
        let reference = (0..=2000)
            .map(|i| -case.series(case.length / 2.0, i as f64 * t_exit / 2000.0, 60))
            .fold(0.0, f64::max)
            / case.static_midspan();
        // The static companion peaks at exactly P L³/48EI when the force is at mid-span.
        let stat = o.response.channel("criterion.DAF.w_static").unwrap();
        let peak_static = stat.values.iter().fold(0.0f64, |m, w| m.max(w.abs()));
        let e_static = (peak_static - case.static_midspan()).abs() / case.static_midspan();
        println!(
            "α = {alpha}: DAF {daf:.5} vs series {reference:.5} ({:.2e}); static peak error {e_static:.2e}",
            (daf - reference).abs() / reference
        );
        // Measured ≤ 3.8e-5 (DAF) and ≤ 5.6e-7 (the static companion's peak).
        common::check_error(&format!("α = {alpha}: DAF"), (daf - reference).abs() / reference, 0.01, 3.8e-4);
        common::check_error(&format!("α = {alpha}: static peak"), e_static, 2e-3, 5.6e-6);
    }
}

#[test]
fn bridge_frequencies_and_the_en1990_cut_off() {
    // Three 32 m simply supported spans in a row (E 3.45e10 Pa, I 5.4735 m⁴, 15 850 kg/m):
    // each span repeats f₁ = π/(2L²)√(EI/m), 4f₁, 9f₁; the cut-off is max(30, 1.5 f₁, f₃) = 9f₁.
    let text = r#"speed = 50.0
        [[structure.beams]]
        name = "bridge"
        spans = [32.0, 32.0, 32.0]
        continuous = false
        element_length = 0.8
        element = { type = "euler-bernoulli", youngs_modulus = 3.45e10, second_moment = 5.4735, mass_per_length = 15850.0 }
        [[loads]]
        type = "moving-force"
        load = 1.0e5
        [analysis]
        time_step = 1e-3
        duration = 1e-3"#;
    let model = btcs::prepare(&parse(text)).unwrap().model;
    let f1 = std::f64::consts::PI / (2.0 * 32.0f64.powi(2)) * (3.45e10 * 5.4735 / 15850.0f64).sqrt();
    let f = model.bridge_frequencies();
    println!("bridge frequencies {f:?} Hz vs f1 = {f1:.4} Hz: 1, 4, 9 ×");
    assert_eq!(f.len(), 3);
    for (got, k) in f.iter().zip([1.0, 4.0, 9.0]) {
        assert!((got - k * f1).abs() / (k * f1) < 5e-3, "{got} vs {}", k * f1);
    }
    let cut = btcs::criteria::signal::en1990_cutoff(f);
    assert!((cut - f[2]).abs() < 1e-12 && cut > 30.0);
}

/// A criterion whose value is NaN (a stand-in for a ratio over a zero reference): the run
/// must fail naming it, instead of writing `null` into summary.json (issue #13, item 3).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct NotANumber;

#[typetag::serde(name = "test-not-a-number")]
impl btcs::criteria::Criterion for NotANumber {
    fn name(&self) -> String {
        "ratio".into()
    }
    fn unit(&self, _: &btcs::model::Response) -> String {
        "1".into()
    }
    fn evaluate(&self, _: &btcs::model::Response) -> Result<f64, btcs::criteria::CriterionError> {
        Ok(f64::NAN)
    }
}

#[test]
fn a_non_finite_criterion_is_an_error_not_a_null() {
    let mut s = parse(include_str!("../examples/verification/fryba.toml"));
    s.criteria.push(Box::new(NotANumber));
    let err = btcs::simulate(&s).expect_err("NaN must not pass").to_string();
    assert!(err.contains("criterion `ratio` is NaN: not a finite number"), "{err}");
}

/// The coach of [`car_run`] over three 20 m zones (the zone of interest 20 … 40 m), its
/// leading wheel at 25 m: wheel 1 starts inside and leaves, wheel 4 enters late. The dip lies
/// at 12 m, on the left zone: the rear bogie's wheels cross it before they enter.
fn zone_run() -> btcs::Outcome {
    let three_zones = "[[zones]]\n        name = \"left\"\n        length = 20.0\n        [[zones]]\n        \
        name = \"middle\"\n        length = 20.0\n        [[zones]]\n        name = \"right\"\n        length = 20.0";
    let criteria = r#"[[criteria]]
        type = "min-contact-force"
        [[criteria]]
        type = "min-contact-force"
        window = "each-in-zone"
        name = "R_min.in-zone"
        [[criteria]]
        type = "max-body-acceleration"
        window = "each-in-zone"
        name = "W_max.in-zone"
        [[criteria]]
        type = "bed-load-under-wheels"
        vehicle = "coach"
        statistic = "max"
        window = "each-in-zone"
        name = "bed.max.in-zone"
        [analysis]"#;
    let text = COACH_RUN
        .edit("[[zones]]\n        name = \"embankment\"\n        length = 60.0", three_zones)
        .edit("start = 40.0", "start = 25.0")
        .edit("length = 1.0, start = 44.0", "length = 1.0, start = 12.0")
        .edit(
            &COACH_RUN[COACH_RUN.find("[[criteria]]").unwrap()..COACH_RUN.find("[analysis]").unwrap() + 10],
            criteria,
        )
        .edit("duration = 0.2", "duration = 0.3");
    btcs::simulate(&parse(&text)).unwrap()
}

#[test]
fn each_wheel_is_judged_while_it_is_inside_the_zone() {
    let o = zone_run();
    let r = &o.response;
    let v = 70.0;
    // Wheels 2.5 m apart in a bogie, bogies 17.375 m apart: x at t = 0 behind the leading 25 m.
    let x0 = [25.0, 22.5, 25.0 - 17.375, 25.0 - 19.875];
    let own = |x: f64| [((20.0 - x) / v).max(0.0), ((40.0 - x) / v).max(0.0)];
    let mut least = f64::INFINITY;
    let mut bed = f64::NEG_INFINITY;
    for (j, &x) in x0.iter().enumerate() {
        for (what, c) in [("contact", &mut least), ("bed-load", &mut bed)] {
            let ch = r.channel(&format!("coach.wheel{}.{what}", j + 1)).unwrap();
            let [a, b] = ch.inside.expect("a wheel's time in the zone");
            let [ea, eb] = own(x);
            assert!(
                (a - ea).abs() < 1e-12 && (b - eb).abs() < 1e-12,
                "wheel {}: [{a}, {b}] against [{ea}, {eb}]",
                j + 1
            );
            let read = r.time.iter().zip(&ch.values).filter(|(t, _)| **t >= a && **t <= b).map(|(_, f)| *f);
            *c = if what == "contact" { read.fold(*c, f64::min) } else { read.fold(*c, f64::max) };
        }
    }
    assert_eq!(criterion(&o, "R_min.in-zone"), least);
    assert_eq!(criterion(&o, "bed.max.in-zone"), bed);
    // The body is judged while its car is in the zone: from wheel 1 (inside at t = 0) to
    // wheel 4 leaving at 0.498 s, after the run: every sample.
    let body = r.channel("coach.body.acceleration").unwrap();
    assert_eq!(body.inside, Some([0.0, (40.0 - x0[3]) / v]));
    let w = ["coach.body.acceleration", "coach.body.acceleration.front", "coach.body.acceleration.rear"]
        .iter()
        .flat_map(|n| r.channel(n).unwrap().values.iter().map(|x| x.abs()))
        .fold(0.0, f64::max);
    assert_eq!(criterion(&o, "W_max.in-zone"), w);
    // Wheels 3 and 4 cross the dip at 0.06–0.11 s and enter at 0.18 and 0.21 s: their
    // forces on the left zone are not read, though the whole-car passage window holds them.
    assert!(criterion(&o, "R_min") < least - 1e3, "the dip's unloading, outside the zone, is left out");
    println!("R_min over the passage {:.0} N, each wheel in the zone {least:.0} N", criterion(&o, "R_min"));
    // summary.json says which window each channel was read over, for the figures.
    let summary = btcs::output::summary(&o, "zone");
    let each = &summary["criteria"]["R_min.in-zone"]["channel_windows"];
    assert_eq!(each["coach.wheel4.contact"][0].as_f64().unwrap(), own(x0[3])[0]);
    assert!(summary["criteria"]["R_min"].get("channel_windows").is_none());
}
