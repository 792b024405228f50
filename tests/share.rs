//! The one-rail convention made explicit (`share`): a whole-track model is the one-rail model
//! doubled, so it has the same displacements and accelerations and twice the forces; library
//! axle loads follow the share, checked against the static deflection in closed form.

mod common;

use common::Edit;

use btcs::Outcome;

/// A 60 m pinned beam with bending stiffness `ei` and mass `m` per metre, its midspan
/// displacement and acceleration recorded, under one ICE 3 coach on Hertz contact over a
/// harmonic irregularity at 70 m/s.
fn car_over_span(share: &str, ei: f64, m: f64) -> String {
    format!(
        r#"speed = 70.0
        gravity = 9.81
        share = "{share}"
        [[structure.beams]]
        name = "span"
        length = 60.0
        element_length = 0.5
        left_end = "pinned"
        right_end = "pinned"
        damping = {{ ratio = 0.02 }}
        element = {{ type = "euler-bernoulli", youngs_modulus = 1.0, second_moment = {ei:e}, mass_per_length = {m:e} }}
        [train]
        name = "ice3"
        cars = 1
        start = 21.0
        [contact]
        law = {{ type = "hertz" }}
        irregularity = {{ type = "harmonic", amplitude = 5e-4, wavelength = 3.0 }}
        [analysis]
        time_step = 2e-4
        duration = 0.5
        [[probes]]
        name = "mid_w"
        x = 30.0
        quantity = "displacement"
        [[probes]]
        name = "mid_a"
        x = 30.0
        quantity = "acceleration""#
    )
}

fn channel<'a>(o: &'a Outcome, name: &str) -> &'a [f64] {
    let c = o.response.channels.iter().find(|c| c.name == name);
    &c.unwrap_or_else(|| panic!("no channel {name}")).values
}

/// max |a − k b| / max |k b|.
fn relative_difference(a: &[f64], b: &[f64], k: f64) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max((k * x).abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - k * y).abs())) / scale
}

#[test]
fn a_whole_track_model_is_the_one_rail_model_doubled() {
    // One rail: the coach at half of every mass, stiffness and damping on a span of (EI, m).
    // Whole track: the coach in full, each wheel a wheelset (twice the Hertz force at the same
    // penetration), on (2 EI, 2 m). Every term of the equations of motion doubles, so
    // displacements and accelerations agree to the iteration's tolerance (1e-6 relative force)
    // and forces double. Tolerance 1e-6: the nonlinear iteration's own (its convergence test
    // has absolute floors, so the two runs stop at slightly different iterates); measured
    // 2.7e-7 (the midspan acceleration), kept as a 5e-7 regression bound.
    let (ei, m) = (2.0e11, 8000.0);
    let one = btcs::simulate(&common::parse(&car_over_span("one-rail", ei, m))).unwrap();
    let whole = btcs::simulate(&common::parse(&car_over_span("whole-track", 2.0 * ei, 2.0 * m))).unwrap();
    let mut worst = 0.0f64;
    for name in ["mid_w", "mid_a", "car1.body.acceleration"] {
        let d = relative_difference(channel(&whole, name), channel(&one, name), 1.0);
        println!("{name}: whole-track vs one-rail, relative difference {d:.2e}");
        worst = worst.max(d);
    }
    for j in 1..=4 {
        let name = format!("car1.wheel{j}.contact");
        let d = relative_difference(channel(&whole, &name), channel(&one, &name), 2.0);
        println!("{name}: whole-track vs 2 × one-rail, relative difference {d:.2e}");
        worst = worst.max(d);
    }
    assert!(worst < 5e-7, "worst relative difference {worst:e}");
    // The run starts from the static state, where a whole-track wheelset carries the axle
    // load (a car on two bogies is statically determinate); the one-rail wheel half of it.
    let axle = btcs::model::trains::find("ice3").unwrap().axle_loads()[0];
    for (o, share) in [(&whole, 1.0), (&one, 0.5)] {
        let p0 = channel(o, "car1.wheel1.contact")[0];
        assert!((p0 - share * axle).abs() < 1e-6 * axle, "static wheel force {p0} N, axle load {axle} N");
    }
}

/// HSLM-A1 over the 20 m span of `examples/verification/hslm-resonance.toml` with a
/// static-displacement probe at midspan.
fn hslm(share: &str) -> String {
    include_str!("../examples/verification/hslm-resonance.toml")
        .edit("share = \"whole-track\"", &format!("share = \"{share}\""))
        .edit("free_vibration = 0.5", "free_vibration = 0.0")
        .edit("quantity = \"displacement\"", "quantity = \"static-displacement\"")
}

#[test]
fn library_axle_loads_follow_the_share_in_closed_form() {
    // Static midspan deflection of a pinned span under axle loads P at a: Σ P a (3L² − 4a²)
    // / (48 EI), a measured from the nearer support. Cubic Hermite elements with a node at
    // midspan give this influence line exactly, so the tolerance is round-off (1e-9 of the
    // peak).
    let (l, ei) = (20.0, 1.0376e10);
    let train = btcs::model::trains::find("hslm-a1").unwrap();
    let (p, axles) = (train.axle_loads()[0], train.axles());
    for (share, fraction) in [("one-rail", 0.5), ("whole-track", 1.0)] {
        let o = btcs::simulate(&common::parse(&hslm(share))).unwrap();
        assert_eq!(o.layout.share.name(), share);
        let w = channel(&o, "midspan_w");
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        for (t, w) in o.response.time.iter().zip(w) {
            let exact: f64 = axles
                .iter()
                .map(|off| 72.0 * t - off)
                .filter(|x| (0.0..=l).contains(x))
                .map(|x| {
                    let a = x.min(l - x);
                    -fraction * p * a * (3.0 * l * l - 4.0 * a * a) / (48.0 * ei)
                })
                .sum();
            worst = worst.max((w - exact).abs());
            peak = peak.max(exact.abs());
        }
        println!("{share}: static midspan deflection peak {:.3} mm, worst error {worst:.2e} m", peak * 1e3);
        assert!(worst < 1e-9 * peak, "{share}: error {worst:e} m against a peak of {peak:e} m");
        let expected_peak = if share == "one-rail" { 4.70e-3 } else { 9.40e-3 };
        assert!((peak - expected_peak).abs() < 0.01e-3, "{share}: peak {peak:e} m");
    }
}

#[test]
fn a_per_rail_track_cannot_be_declared_the_whole_track() {
    let text = include_str!("../examples/track/bridge-zone.toml").edit_n(
        "speed =",
        "share = \"whole-track\"\nspeed =",
        1,
    );
    let e = btcs::diagnostics::parse(&text, "zone.toml", btcs::diagnostics::Format::Toml).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("share") && text.contains("per rail"), "{text}");
}
