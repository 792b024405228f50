//! The optional outputs: every wheel's displacement and velocity (`[output] wheels`), profiles
//! along x at chosen times (`snapshots` of an envelope), and the layout's γ shown for the
//! layer it multiplies.

mod common;

use common::{Edit, FrybaCase, parse};

const G: f64 = 9.81;

#[test]
fn a_wheel_follows_the_rail_through_its_contact_law() {
    // A quarter car on stiff linear contact over a beam with a harmonic profile. With
    // P = k δ and δ = w_rail(x_w) + r(x_w) − w_wheel, the recorded wheel displacement must be
    // w_rail + r − P/k at every step (w_rail read by a probe riding under the wheel).
    let (k, amplitude, wavelength, start) = (2.0e9, 3.0e-4, 2.5, 1.0);
    let v = 40.0;
    let text = format!(
        r#"speed = {v}
        gravity = {G}
        [[structure.beams]]
        name = "beam"
        length = 20.0
        element_length = 0.25
        element = {{ type = "euler-bernoulli", youngs_modulus = 2.87e9, second_moment = 2.9, mass_per_length = 2303.0 }}
        [[vehicles]]
        vehicle = {{ type = "sprung-mass", body_mass = 5750.0, wheel_mass = 600.0, stiffness = 1.595e6, damping = 1.0e4 }}
        start = {start}
        [contact]
        law = {{ type = "bilateral", stiffness = {k:e} }}
        irregularity = {{ type = "harmonic", amplitude = {amplitude:e}, wavelength = {wavelength} }}
        [analysis]
        time_step = 2e-4
        duration = 0.4
        [output]
        wheels = true
        [[probes]]
        name = "rail_under_wheel"
        x = {start}
        follow = true
        quantity = "displacement""#
    );
    let out = btcs::simulate(&parse(&text)).unwrap();
    let r = &out.response;
    let ch = |n: &str| &r.channel(n).unwrap_or_else(|| panic!("no channel `{n}`")).values;
    let (w, wv, p, rail) = (
        ch("vehicle1.wheel1.displacement"),
        ch("vehicle1.wheel1.velocity"),
        ch("vehicle1.wheel1.contact"),
        ch("rail_under_wheel"),
    );
    assert_eq!(r.channel("vehicle1.wheel1.displacement").unwrap().unit, "m");
    assert_eq!(r.channel("vehicle1.wheel1.velocity").unwrap().unit, "m/s");
    let profile = |x: f64| amplitude * (2.0 * std::f64::consts::PI * x / wavelength).sin();
    let mut worst: f64 = 0.0;
    for (i, &t) in r.time.iter().enumerate() {
        let expected = rail[i] + profile(start + v * t) - p[i] / k;
        worst = worst.max((w[i] - expected).abs());
    }
    let scale = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    println!("wheel displacement vs w_rail + r − P/k: {:.2e} of {scale:.3e} m", worst / scale);
    // An identity of the contact law: round-off only.
    common::check_error("wheel displacement identity", worst / scale, 1e-9, 1e-14);
    // Average acceleration integrates velocity by the trapezoidal rule, exactly:
    // u₊ − u = Δt (v + v₊)/2 at every step.
    let dt = 2e-4;
    let mut worst_v: f64 = 0.0;
    for i in 0..r.time.len() - 1 {
        let lhs = w[i + 1] - w[i];
        let rhs = 0.5 * dt * (wv[i] + wv[i + 1]);
        worst_v = worst_v.max((lhs - rhs).abs());
    }
    let vscale = wv.iter().fold(0.0f64, |m, x| m.max(x.abs())) * dt;
    println!("wheel velocity vs the trapezoidal rule: {:.2e}", worst_v / vscale);
    common::check_error("wheel velocity identity", worst_v / vscale, 1e-9, 1e-12);
    // Without the option there are none.
    let plain = btcs::simulate(&parse(&text.edit("wheels = true", "wheels = false"))).unwrap();
    assert!(plain.response.channel("vehicle1.wheel1.displacement").is_none());
    // And the names read back to their kind (what plots and Python rely on).
    assert_eq!(
        btcs::model::ChannelKind::of_name("vehicle1.wheel1.velocity", &["vehicle1"]),
        btcs::model::ChannelKind::WheelVelocity { vehicle: "vehicle1".into(), wheel: 1 }
    );
}

#[test]
fn a_snapshot_of_the_deflection_line_matches_the_modal_series() {
    // Frýba's case at 100 m/s: the deflection line at two instants against the series
    // solution at every node.
    let case = FrybaCase { length: 25.0, ei: 2.943e10 * 2.9, mass: 2303.0, force: 1.0e5, speed: 100.0 };
    let text = format!(
        "{}\n[[envelopes]]\nname = \"deflection\"\nbeam = \"bridge\"\nquantity = \"displacement\"\nsnapshots = [0.1, 0.18755]\n",
        include_str!("../examples/verification/fryba.toml")
    );
    let out = btcs::simulate(&parse(&text)).unwrap();
    let e = &out.envelopes[0];
    assert_eq!(e.snapshots.len(), 2);
    let dt = 1e-4;
    for snap in &e.snapshots {
        // The step nearest to the requested time.
        assert!((snap.time - snap.requested).abs() <= 0.5 * dt + 1e-12, "{snap:?}");
        assert_eq!(snap.values.len(), e.x.len());
        let peak = e.x.iter().map(|&x| case.series(x, snap.time, 200).abs()).fold(0.0, f64::max);
        let worst =
            e.x.iter()
                .zip(&snap.values)
                .map(|(&x, &w)| (w - case.series(x, snap.time, 200)).abs())
                .fold(0.0, f64::max);
        println!(
            "snapshot at {:.5} s: worst node error {:.2e} of the peak {peak:.4e} m",
            snap.time,
            worst / peak
        );
        // The mesh's and the time step's error, as for the mid-span history (tests/fryba.rs);
        // measured 7.1e-5 and 1.9e-4 (the second after the force has passed mid-span).
        common::check_error(&format!("snapshot at {} s", snap.requested), worst / peak, 0.01, 2e-3);
    }
    // A snapshot is the state of that step: the mid-span node equals the probe's history there.
    let mid = e.x.iter().position(|&x| (x - 12.5).abs() < 1e-9).unwrap();
    let history = &out.response.channel("midspan_w").unwrap().values;
    let step = out.response.time.iter().position(|&t| t == e.snapshots[0].time).unwrap();
    assert_eq!(e.snapshots[0].values[mid], history[step]);
}

#[test]
fn snapshots_outside_the_run_are_refused_before_it() {
    let text = format!(
        "{}\n[[envelopes]]\nname = \"deflection\"\nquantity = \"displacement\"\nsnapshots = [0.1, 5.0, -1.0]\n",
        include_str!("../examples/verification/fryba.toml")
    );
    let err = match btcs::diagnostics::parse(&text, "s.toml", btcs::diagnostics::Format::Toml) {
        Err(e) => e.to_string(),
        Ok(s) => btcs::prepare(&s).err().expect("refused").to_string(),
    };
    assert!(err.contains("envelopes[0].snapshots[2]") && err.contains("≥ 0 s"), "{err}");
    let text = text.edit(", -1.0]", "]");
    let s = parse(&text);
    let err = btcs::prepare(&s).err().expect("refused").to_string();
    assert!(err.contains("envelopes[0].snapshots[1]") && err.contains("after the end of the run"), "{err}");
}

#[test]
fn the_layout_shows_gamma_for_the_layer_it_multiplies() {
    // examples/track/soft-to-stiff.toml multiplies the subgrade, 1 → 5 across the transition.
    let s = parse(include_str!("../examples/track/soft-to-stiff.toml"));
    let out = btcs::simulate(&s).unwrap();
    assert_eq!(out.layout.gamma_layer.as_deref(), Some("subgrade"));
    let gamma = |x: f64| {
        out.layout.supports.iter().min_by(|a, b| (a[0] - x).abs().total_cmp(&(b[0] - x).abs())).unwrap()[1]
    };
    assert_eq!((gamma(10.0), gamma(80.0)), (1.0, 5.0));
    assert!((gamma(47.5) - 3.0).abs() < 0.1, "{}", gamma(47.5));
}
