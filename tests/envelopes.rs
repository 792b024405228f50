//! Envelopes along x against closed forms and against probe histories: the quasi-static
//! moment and deflection envelopes of a simply supported span under a slow moving force, and
//! a bed-force envelope against the histories of bed-force probes at the same supports.

mod common;

use common::Edit;

use btcs::model::envelope::Envelope;

/// Frýba's 25 m span (EI = 2.943e10 × 2.9 N m², 2303 kg/m, f₁ = 15.33 Hz) in 50 elements under
/// 100 kN at v with α = v/(2 f₁ L) = 0.002: quasi-static up to O(α).
const L: f64 = 25.0;
const EI: f64 = 2.943e10 * 2.9;
const P: f64 = 1.0e5;

fn slow_force_over_span() -> String {
    let f1 = std::f64::consts::PI / (2.0 * L * L) * (EI / 2303.0f64).sqrt();
    let v = 0.002 * 2.0 * f1 * L;
    format!(
        r#"speed = {v}
        [[structure.beams]]
        name = "span"
        length = {L}
        element_length = 0.5
        element = {{ type = "euler-bernoulli", youngs_modulus = 2.943e10, second_moment = 2.9, mass_per_length = 2303.0 }}
        [[loads]]
        type = "moving-force"
        load = {P}
        [analysis]
        time_step = {dt}
        [[envelopes]]
        name = "moment"
        quantity = "bending-moment"
        [[envelopes]]
        name = "w"
        quantity = "displacement"
        range = [5.0, 20.0]"#,
        dt = 1.0 / (50.0 * f1),
    )
}

fn envelope<'a>(o: &'a btcs::Outcome, name: &str) -> &'a Envelope {
    o.envelopes.iter().find(|e| e.name == name).unwrap_or_else(|| panic!("no envelope {name}"))
}

/// Deflection at x under a downward force P at a on a pinned span, m (negative: down).
fn deflection(x: f64, a: f64) -> f64 {
    let (x, a) = if x <= a { (x, a) } else { (L - x, L - a) };
    let b = L - a;
    -P * b * x * (L * L - b * b - x * x) / (6.0 * EI * L)
}

#[test]
fn moment_and_deflection_envelopes_of_a_slow_force_in_closed_form() {
    // Quasi-static: the largest sagging moment at x is the one with the force at x,
    // P x (L − x)/L; the deepest deflection at x is the influence line's minimum over the
    // force's positions, found here by a search over 20 001 positions. Tolerance 1 % of the
    // peak (PL/4, PL³/48EI): the O(α) dynamic part — an envelope keeps the largest value over
    // time, so the free vibration the force's entry starts adds its amplitude everywhere,
    // most visibly near the supports where the static moment is small (measured 5.5e-3 of
    // PL/4 at 0.5 m, 1.4e-3 at midspan) — and the sampling of the force's position
    // (v Δt = 2 mm). Regression bounds: 7e-3 and 3e-3 (measured 5.5e-3 and 2.0e-3).
    let o = btcs::simulate(&common::parse(&slow_force_over_span())).unwrap();
    let m = envelope(&o, "moment");
    assert_eq!(m.x.len(), 51);
    assert_eq!((m.x[0], m.x[50]), (0.0, L));
    let mut worst_m = 0.0f64;
    for (k, &x) in m.x.iter().enumerate().filter(|(_, x)| **x > 0.0 && **x < L) {
        let exact = P * x * (L - x) / L;
        worst_m = worst_m.max((m.max[k] - exact).abs() / (P * L / 4.0));
        assert!(m.t_max[k] > 0.0 && m.min[k] <= m.max[k]);
    }
    let w = envelope(&o, "w");
    assert!(w.x.first().unwrap() >= &5.0 && w.x.last().unwrap() <= &20.0 && w.x.len() == 31, "{:?}", w.x);
    let peak = P * L.powi(3) / (48.0 * EI);
    let mut worst_w = 0.0f64;
    for (k, &x) in w.x.iter().enumerate() {
        let exact = (0..=20_000).map(|i| deflection(x, L * i as f64 / 20_000.0)).fold(0.0, f64::min);
        worst_w = worst_w.max((w.min[k] - exact).abs() / peak);
    }
    println!(
        "slow force: moment envelope error {worst_m:.2e} of PL/4, deflection envelope {worst_w:.2e} of PL³/48EI"
    );
    assert!(worst_m < 1e-2 && worst_w < 1e-2, "moment {worst_m:e}, deflection {worst_w:e}");
    assert!(worst_m < 7e-3 && worst_w < 3e-3, "regression: moment {worst_m:e}, deflection {worst_w:e}");
}

/// A 60 m discrete track (CHN60 on Kelvin–Voigt pads every 0.6 m, sleepers, ballast,
/// subgrade) under two 100 kN axles at 50 m/s, with pad-force probes at three supports.
fn track() -> String {
    format!("speed = 50.0\n{}{TRACK_REST}", common::LINEAR_TRACK)
}

const TRACK_REST: &str = r#"
    [[zones]]
    name = "plain"
    length = 60.0
    [[loads]]
    type = "moving-force"
    load = 1.0e5
    offsets = [0.0, 2.5]
    start = 5.0
    [analysis]
    time_step = 2.0e-4
    duration = 0.8
    [[envelopes]]
    name = "pad"
    quantity = "bed-force"
    layer = "pad"
    range = [20.0, 40.0]
    [[probes]]
    name = "pad_24"
    quantity = "bed-force"
    layer = "pad"
    x = 24.0
    [[probes]]
    name = "pad_30"
    quantity = "bed-force"
    layer = "pad"
    x = 30.0
    [[probes]]
    name = "pad_36"
    quantity = "bed-force"
    layer = "pad"
    x = 36.0"#;

#[test]
fn a_bed_force_envelope_holds_the_extremes_of_every_support_history() {
    // At a support, the envelope is the extreme of that support's pad-force history (recorded
    // every step): the same evaluation, so equal exactly, times included.
    let o = btcs::simulate(&common::parse(&track())).unwrap();
    let e = envelope(&o, "pad");
    assert_eq!(e.unit, "N");
    assert!(e.x.windows(2).all(|p| p[0] < p[1]) && e.x[0] >= 20.0 && *e.x.last().unwrap() <= 40.0);
    assert_eq!(e.x.len(), 34, "supports every 0.6 m in [20, 40] m: {:?}", e.x);
    for (probe, x) in [("pad_24", 24.0), ("pad_30", 30.0), ("pad_36", 36.0)] {
        let k = e.x.iter().position(|&s| (s - x).abs() < 0.31).unwrap();
        let h = &o.response.channel(probe).unwrap().values;
        let (max, min) = h.iter().fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), &v| (a.max(v), b.min(v)));
        let t_max = o.response.time[h.iter().position(|&v| v == max).unwrap()];
        println!(
            "{probe}: envelope max {:.1} N at t = {:.4} s (history {max:.1} N at {t_max:.4} s)",
            e.max[k], e.t_max[k]
        );
        assert_eq!((e.max[k], e.min[k], e.t_max[k]), (max, min, t_max), "{probe}");
    }
    // Two 100 kN axles on pads of 6.5e7 N/m every 0.6 m: a pad carries a share of the axle
    // load of the order of P β s / 2 (tens of kN), compressive.
    let peak = e.max.iter().copied().fold(0.0, f64::max);
    assert!(peak > 2.0e4 && peak < 6.0e4, "{peak}");
}

#[test]
fn envelopes_that_cannot_be_recorded_are_refused_at_their_key() {
    let bad = track().edit(
        "quantity = \"bed-force\"\n    layer = \"pad\"\n    range = [20.0, 40.0]",
        "quantity = \"contact-force\"",
    );
    let e =
        btcs::diagnostics::parse(&bad, "t.toml", btcs::diagnostics::Format::Toml).unwrap_err().to_string();
    assert!(e.contains("envelopes[0].quantity"), "{e}");
    let s = common::parse(&track().edit("range = [20.0, 40.0]", "range = [70.0, 80.0]"));
    let e = btcs::prepare(&s).err().expect("an empty range must be refused").to_string();
    assert!(e.contains("envelopes[0].range") && e.contains("no support"), "{e}");
    let s = common::parse(&slow_force_over_span().edit("range = [5.0, 20.0]", "beam = \"deck\""));
    let e = btcs::prepare(&s).err().expect("an unknown beam must be refused").to_string();
    assert!(e.contains("envelopes[1].beam") && e.contains("no beam named `deck`"), "{e}");
}
