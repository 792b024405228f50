//! `examples/track/bridge-zone.toml` runs, and its static state is what hand calculations
//! give: the deck under its own and the track's weight, the rail under the standing car.

mod common;

use common::Edit;

#[test]
fn bridge_zone_example_starts_from_a_sensible_static_state() {
    let text = include_str!("../examples/track/bridge-zone.toml").edit("duration = 1.8 ", "duration = 0.01 ");
    let s = common::parse(&text);
    let out = btcs::simulate(&s).unwrap();
    let first = |name: &str| out.response.channel(name).unwrap().values[0];
    let g = 9.81;

    // Deck mid-span of the middle span: simply supported under deck + rail + sleeper + ballast
    // weight per metre, 5qL⁴/384EI. The continuous rail and the ballast shear carry a little
    // across the piers, so a few percent less.
    let q = g * (15850.0 + 60.64 + 125.0 / 0.6 + 531.4 / 0.6);
    let ei = 3.45e10 * 5.4735;
    let w_deck = 5.0 * q * 32.0f64.powi(4) / (384.0 * ei);
    let deck = -first("deck_w_midspan2");
    println!("deck static mid-span {deck:.5e} m vs 5qL⁴/384EI = {w_deck:.5e} m");
    assert!((deck - w_deck).abs() / w_deck < 0.05);

    // Rail under the first wheel (x = 225 m, γ = 0.9): Winkler beam on the series stiffness of
    // pad, ballast and subgrade per 0.6 m; the second wheel 2.5 m behind adds its influence
    // line, the self-weight of rail, sleeper and ballast a uniform settlement.
    let (kp, kb, ks): (f64, f64, f64) = (0.9 * 6.5e7, 1.3775e8, 7.75e7);
    let k_seat = 1.0 / (1.0 / kp + 1.0 / kb + 1.0 / ks);
    let k = k_seat / 0.6;
    let beta = (k / (4.0 * 2.059e11 * 3.217e-5)).powf(0.25);
    let line = |x: f64| (-beta * x).exp() * ((beta * x).cos() + (beta * x).sin());
    let p = 8.34e4;
    let (w_top, w_ballast) = (g * (60.64 * 0.6 + 125.0), g * 531.4);
    let own = w_top / k_seat + w_ballast / ks;
    let w_rail = p * beta / (2.0 * k) * (1.0 + line(2.5)) + own;
    let rail = -first("rail_w_under_axle1");
    println!("rail static under wheel 1 {rail:.5e} m vs Winkler estimate {w_rail:.5e} m");
    assert!((rail - w_rail).abs() / w_rail < 0.05);

    // The pad under the wheel carries part of the wheel load, the rest spreads over its
    // neighbours: Winkler gives k_pad-share ≈ P β s / 2 for spacing s.
    let pad = first("pad_force_under_axle1");
    let share = p * beta * 0.6 / 2.0;
    println!("pad force under wheel 1 {pad:.1} N vs P β s / 2 = {share:.1} N");
    assert!((pad - share).abs() / share < 0.15);
    assert!(out.run.steps == 100 && out.run.dofs > 6000);
}
