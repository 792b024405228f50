//! Multi-body cars on the layered track: the articulated trainset against the 10-DOF car and
//! statics in closed form; energy balance and unilateral-contact invariants of 10-DOF cars
//! and articulated sets passing over a discrete track (rail, pads, sleepers, ballast,
//! subgrade) on random vehicles, speeds and irregularities.

mod common;

use btcs::model::Vehicle;
use btcs::model::vehicle::{Articulated, Car};
use proptest::prelude::*;

const G: f64 = 9.81;

fn ice3() -> Car {
    match btcs::model::trains::find("ice3").unwrap().model {
        btcs::model::trains::TrainModel::Cars(cars) => cars[0].0.clone(),
        _ => unreachable!("ice3 is a multi-body train"),
    }
}

fn articulated(c: &Car, bodies: usize) -> Articulated {
    Articulated { bodies, car: c.clone(), coupling_stiffness: 0.0, coupling_damping: 0.0 }
}

#[test]
fn an_articulated_set_of_one_body_is_the_car() {
    let car = ice3();
    assert_eq!(articulated(&car, 1).matrices(), car.matrices());
}

/// Hertz constant of the default wheel (R = 0.43 m), m/N^(2/3).
fn hertz_g() -> f64 {
    4.57e-8 * 0.43f64.powf(-0.149)
}

/// `vehicle = { type = "...", ... }`: a vehicle as an inline TOML table (its fields are
/// scalars, whose JSON spelling is valid TOML).
fn vehicle_toml(v: &dyn Vehicle) -> String {
    let serde_json::Value::Object(map) = serde_json::to_value(v).unwrap() else { unreachable!() };
    let fields: Vec<String> = map.iter().map(|(k, x)| format!("{k} = {x}")).collect();
    format!("vehicle = {{ {} }}", fields.join(", "))
}

#[test]
fn articulated_static_wheel_loads_in_closed_form() {
    // A body on two bogies is statically determinate: each end puts half its weight on its
    // bogie whatever the suspension, so an end bogie carries m_b/2, a shared one m_b; a bogie's
    // load and its own weight go half to each wheelset. One rail: half of everything.
    let c = ice3();
    let a = articulated(&c, 3);
    let text = format!(
        r#"speed = 1.0
        gravity = {G}
        [[structure.beams]]
        name = "far"
        x0 = 1000.0
        length = 10.0
        element_length = 1.0
        element = {{ type = "euler-bernoulli", youngs_modulus = 2.1e11, second_moment = 3e-5, mass_per_length = 60.0 }}
        [[vehicles]]
        start = 100.0
        {}
        [contact]
        law = {{ type = "hertz" }}
        [analysis]
        time_step = 1e-4
        duration = 1e-4"#,
        vehicle_toml(&a)
    );
    let s = common::parse(&text);
    let model = btcs::prepare(&s).unwrap().model;
    let u =
        btcs::integrators::static_equilibrium(&model, 0.0, btcs::model::linalg::SolverChoice::Auto).unwrap();
    let st = &model.structure;
    assert_eq!(st.vehicles[0].wheels.len(), 8);
    let mut worst: f64 = 0.0;
    for b in 0..4 {
        let body = if b == 0 || b == 3 { 0.5 * c.body_mass } else { c.body_mass };
        let expected = 0.5 * G * (0.5 * (body + c.bogie_mass) + c.wheelset_mass);
        for axle in 0..2 {
            let p = st.contact_force(0, 2 * b + axle, 0.0, &u);
            worst = worst.max((p - expected).abs() / expected);
        }
    }
    println!("articulated 3-body set, static wheel loads: worst relative error {worst:.2e}");
    assert!(worst < 1e-9, "{worst:e}");
}

/// A 60 m discrete track (CHN60 rail on pads every 0.6 m, sleepers, ballast with shear
/// coupling, subgrade) with the given laws and a vehicle whose leading wheel starts at 45 m.
fn car_on_track(vehicle: &str, speed: f64, bed: &str, irregularity: &str, law: &str) -> String {
    format!(
        r#"speed = {speed}
        gravity = {G}
        [track]
        formulation = "discrete"
        rail = {{ type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }}
        rail_element_length = 0.3
        sleeper_spacing = 0.6
        sleeper_mass = 125.0
        ballast_mass = 531.4
        {bed}
        [[zones]]
        name = "embankment"
        length = 60.0
        [[vehicles]]
        start = 45.0
        {vehicle}
        [contact]
        law = {law}
        irregularity = {irregularity}
        [analysis]
        time_step = 1e-4
        duration = 0.1"#
    )
}

const LINEAR_BED: &str = r#"pad = { type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }
        ballast = { type = "kelvin-voigt", stiffness = 1.3775e8, damping = 5.88e4 }
        ballast_shear = { stiffness = 7.84e7, damping = 8.0e4 }
        subgrade = { type = "kelvin-voigt", stiffness = 7.75e7, damping = 3.115e4 }"#;

const SEED_BED: &str = r#"pad = { type = "direction-dependent", stiffness = 6.5e7, damping = 7.5e4, friction = 5.0e3 }
        ballast = { type = "tensionless", stiffness = 1.3775e8, damping = 5.88e4 }
        ballast_shear = { stiffness = 7.84e7, damping = 8.0e4 }
        subgrade = { type = "kelvin-voigt", stiffness = 7.75e7, damping = 3.115e4 }"#;

/// A random car or articulated set: the ICE3 coach with every mass, stiffness and damping
/// scaled by the given factors.
fn random_vehicle(bodies: usize, mass: f64, stiffness: f64, damping: f64) -> Box<dyn Vehicle> {
    let mut c = ice3();
    c.body_mass *= mass;
    c.body_pitch_inertia *= mass;
    c.bogie_mass *= mass.sqrt();
    c.primary_stiffness *= stiffness;
    c.secondary_stiffness *= stiffness;
    c.primary_damping *= damping;
    c.secondary_damping *= damping;
    if bodies == 0 { Box::new(c) } else { Box::new(articulated(&c, bodies)) }
}

/// Hertz contact energy ∫₀^δ (s/G)^{3/2} ds = (2/5) δ^{5/2} / G^{3/2}.
fn hertz_energy(d: f64) -> f64 {
    if d > 0.0 { 0.4 * d.powf(2.5) / hertz_g().powf(1.5) } else { 0.0 }
}

fn harmonic(amp: f64, wl: f64) -> String {
    format!(r#"{{ type = "harmonic", amplitude = {amp:e}, wavelength = {wl} }}"#)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// A 10-DOF car (or an articulated set of two bodies) on Hertz contact passing over the
    /// damped discrete track with a harmonic irregularity: the energy balance closes within
    /// 0.5 % of the energy exchanged, and at every step and wheel the unilateral contact
    /// force is ≥ 0, exactly 0 when the gap is open and > 0 when it is closed.
    #[test]
    fn car_energy_balance_and_contact_over_the_layered_track(
        bodies in 0usize..3, mass in 0.6..1.4f64, stiffness in 0.5..2.0f64, damping in 0.0..2.0f64,
        speed in 30.0..90.0f64, amp in 1e-4..1.5e-3f64, wl in 2.0..20.0f64,
    ) {
        let v = random_vehicle(bodies, mass, stiffness, damping);
        let text = car_on_track(&vehicle_toml(v.as_ref()), speed, LINEAR_BED, &harmonic(amp, wl), r#"{ type = "hertz" }"#);
        let mut violations = Vec::new();
        let (mut open, mut closed) = (0usize, 0usize);
        let b = common::passage_energy_balance(&text, 1e-4, 1500, &hertz_energy, |st, t, u| {
            for j in 0..st.vehicles[0].wheels.len() {
                let (p, d) = (st.contact_force(0, j, t, u), st.penetration(0, j, t, u).unwrap());
                if p < 0.0 || (p > 0.0) != (d > 0.0) {
                    violations.push((t, j, p, d));
                }
                if d > 0.0 { closed += 1 } else { open += 1 }
            }
        });
        prop_assert!(violations.is_empty(), "{:?}", &violations[..violations.len().min(5)]);
        prop_assert!(closed > 0);
        println!("car over the linear track: bodies {bodies}, {speed:.1} m/s: energy error {:.2e}, dissipated share {:.3}, wheel-steps open {open}", b.error, b.dissipated_share);
        prop_assert!(b.error < 5e-3, "energy balance error {:e} (dissipated share {})", b.error, b.dissipated_share);
    }

    /// Over the reference paper's nonlinear bed (direction-dependent pads, tensionless ballast) and a
    /// deep short dip that makes wheels lift off at speed, the contact invariants hold at
    /// every step and wheel, through the engine's own run loop.
    #[test]
    fn car_contact_invariants_over_the_nonlinear_bed(
        bodies in 0usize..3, mass in 0.6..1.4f64, stiffness in 0.5..2.0f64,
        speed in 40.0..110.0f64, depth in 0.0..4e-3f64,
    ) {
        use btcs::integrators::{Integrator, HhtAlpha, State, StepOptions, static_equilibrium};
        let v = random_vehicle(bodies, mass, stiffness, 1.0);
        let dip = format!(r#"{{ type = "dip", depth = {depth:e}, length = 0.6, start = 47.0 }}"#);
        let text = car_on_track(&vehicle_toml(v.as_ref()), speed, SEED_BED, &dip, r#"{ type = "hertz" }"#);
        let s = common::parse(&text);
        let model = btcs::prepare(&s).unwrap().model;
        let st = &model.structure;
        let mut init = State::at_rest(st.dim());
        init.u = static_equilibrium(&model, 0.0, btcs::model::linalg::SolverChoice::Auto).unwrap();
        let mut stepper = HhtAlpha { alpha: -0.05 }.prepare(&model, 1e-4, 0.0, init, &StepOptions::default()).unwrap();
        let (mut open, mut closed) = (0usize, 0usize);
        for n in 1..=(0.02 / 1e-4) as usize + (4.0 / speed / 1e-4) as usize {
            stepper.step().unwrap();
            let t = n as f64 * 1e-4;
            let u = &stepper.state().u;
            for j in 0..st.vehicles[0].wheels.len() {
                let (p, d) = (st.contact_force(0, j, t, u), st.penetration(0, j, t, u).unwrap());
                prop_assert!(p >= 0.0);
                prop_assert_eq!(p > 0.0, d > 0.0, "t = {}, wheel {}: P = {}, δ = {}", t, j + 1, p, d);
                if d > 0.0 { closed += 1 } else { open += 1 }
            }
        }
        prop_assert!(closed > 0);
        println!("car over the nonlinear bed: bodies {bodies}, {speed:.1} m/s, dip {:.2} mm: wheel-steps open {open}, closed {closed}", depth * 1e3);
    }
}
