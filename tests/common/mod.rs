//! Helpers shared by the verification tests: closed-form references and scenario builders.
#![allow(dead_code)]

use std::f64::consts::PI;

/// A linear layered track, one rail (CHN60 on Kelvin–Voigt pads every 0.6 m, 125 kg half
/// sleepers, 531.4 kg ballast blocks, ballast and subgrade), as a `[track]` table.
pub const LINEAR_TRACK: &str = r#"[track]
rail = { type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }
sleeper_mass = 125.0
ballast_mass = 531.4
pad = { type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }
ballast = { type = "kelvin-voigt", stiffness = 1.3775e8, damping = 5.88e4 }
subgrade = { type = "kelvin-voigt", stiffness = 7.75e7, damping = 3.115e4 }
"#;

/// `str::replace` for editing a bundled example in a test, failing when the pattern is not in
/// the text: an edit that silently did nothing would test the unedited file.
pub trait Edit {
    /// Every occurrence of `from` replaced by `to`; panics when there is none.
    fn edit(&self, from: &str, to: &str) -> String;
    /// The first `n` occurrences; panics when there is none.
    fn edit_n(&self, from: &str, to: &str, n: usize) -> String;
}

impl Edit for str {
    fn edit(&self, from: &str, to: &str) -> String {
        assert!(self.contains(from), "the text to edit has no `{from}`");
        self.replace(from, to)
    }
    fn edit_n(&self, from: &str, to: &str, n: usize) -> String {
        assert!(self.contains(from), "the text to edit has no `{from}`");
        self.replacen(from, to, n)
    }
}

/// A simply supported beam crossed by one constant force (Frýba's case).
#[derive(Debug, Clone, Copy)]
pub struct FrybaCase {
    /// Span, m.
    pub length: f64,
    /// Bending stiffness EI, N m².
    pub ei: f64,
    /// Mass per length, kg/m.
    pub mass: f64,
    /// Downward force, N.
    pub force: f64,
    /// Speed, m/s.
    pub speed: f64,
}

impl FrybaCase {
    /// The 25 m beam of `examples/verification/fryba.toml` at the speed giving `alpha`.
    pub fn with_speed_parameter(alpha: f64) -> Self {
        let mut c = Self { length: 25.0, ei: 2.943e10 * 2.9, mass: 2303.0, force: 1.0e5, speed: 1.0 };
        c.speed = alpha * 2.0 * c.f1() * c.length;
        c
    }

    /// Circular frequency of mode j, rad/s.
    pub fn omega(&self, j: usize) -> f64 {
        (j as f64 * PI / self.length).powi(2) * (self.ei / self.mass).sqrt()
    }

    /// First natural frequency, Hz.
    pub fn f1(&self) -> f64 {
        self.omega(1) / (2.0 * PI)
    }

    /// Static mid-span deflection under the force at mid-span, m (positive down).
    pub fn static_midspan(&self) -> f64 {
        self.force * self.length.powi(3) / (48.0 * self.ei)
    }

    /// Vertical displacement w(x, t) (positive up) from the modal series of the continuous
    /// beam, each mode solved exactly: forced phase while the force is on the span, free
    /// vibration after it has left. `modes` terms.
    pub fn series(&self, x: f64, t: f64, modes: usize) -> f64 {
        let (l, v) = (self.length, self.speed);
        let t_exit = l / v;
        let f0 = 2.0 * self.force / (self.mass * l);
        let mut w = 0.0;
        for j in 1..=modes {
            let om = self.omega(j);
            let big = j as f64 * PI * v / l;
            // q and q' of the forced solution with q(0) = q'(0) = 0.
            let forced = |t: f64| -> (f64, f64) {
                if ((om - big) / om).abs() < 1e-9 {
                    (
                        (f0 * ((om * t).sin() - om * t * (om * t).cos())) / (2.0 * om * om),
                        f0 * t * (om * t).sin() / 2.0,
                    )
                } else {
                    let c = f0 / (om * om - big * big);
                    (
                        c * ((big * t).sin() - big / om * (om * t).sin()),
                        c * big * ((big * t).cos() - (om * t).cos()),
                    )
                }
            };
            let q = if t <= t_exit {
                forced(t).0
            } else {
                let (q0, dq0) = forced(t_exit);
                let s = t - t_exit;
                q0 * (om * s).cos() + dq0 / om * (om * s).sin()
            };
            w -= q * (j as f64 * PI * x / l).sin();
        }
        w
    }

    /// A scenario of this case with a mid-span displacement probe `midspan_w`.
    pub fn scenario(&self, elements: usize, dt: f64, free_vibration: f64, integrator: &str) -> String {
        format!(
            r#"
            speed = {v:e}
            [[structure.beams]]
            name = "beam"
            length = {l:e}
            element_length = {le:e}
            element = {{ type = "euler-bernoulli", youngs_modulus = {ei:e}, second_moment = 1.0, mass_per_length = {m:e} }}
            [[loads]]
            type = "moving-force"
            load = {p:e}
            [analysis]
            time_step = {dt:e}
            free_vibration = {fv:e}
            integrator = {integrator}
            [[probes]]
            name = "midspan_w"
            x = {mid:e}
            quantity = "displacement"
            "#,
            v = self.speed,
            l = self.length,
            le = self.length / elements as f64,
            ei = self.ei,
            m = self.mass,
            p = self.force,
            mid = self.length / 2.0,
            fv = free_vibration,
        )
    }
}

/// Parses an inline TOML scenario, panicking with the located diagnostics on error.
pub fn parse(text: &str) -> btcs::Scenario {
    match btcs::diagnostics::parse(text, "inline.toml", btcs::diagnostics::Format::Toml) {
        Ok(s) => s,
        Err(e) => panic!("scenario rejected:\n{e}"),
    }
}

/// Checks a verification case's error against two bounds: the engineering tolerance (what the
/// physics and the discretisation allow, justified beside each case) and a regression bound,
/// about ten times the error measured when the case was last reviewed (VALIDATION.md). The
/// second catches a change that degrades a result long before the first would.
#[track_caller]
#[allow(dead_code)] // not every test binary that includes this module has such a case
pub fn check_error(case: &str, error: f64, tolerance: f64, regression: f64) {
    assert!(
        error.is_finite() && error < tolerance,
        "{case}: error {error:.3e} exceeds the engineering tolerance {tolerance:.1e}"
    );
    assert!(
        error < regression,
        "{case}: error {error:.3e} exceeds its regression bound {regression:.1e} (about ten times the error \
         measured at the last review, VALIDATION.md): a change has degraded this result"
    );
}

/// RMS of the difference of two equally sampled histories, relative to the RMS of `reference`.
pub fn relative_rms_error(values: &[f64], reference: &[f64]) -> f64 {
    let num: f64 = values.iter().zip(reference).map(|(a, b)| (a - b).powi(2)).sum();
    let den: f64 = reference.iter().map(|b| b * b).sum();
    (num / den).sqrt()
}

/// Outcome of [`passage_energy_balance`].
#[derive(Debug, Clone, Copy)]
pub struct EnergyBalance {
    /// Worst |E(t) − E(0) + D(t) − W(t)| over the run, divided by the energy exchanged
    /// ∫|power in| dt.
    pub error: f64,
    /// Dissipated energy D(T) divided by the energy exchanged.
    pub dissipated_share: f64,
    /// The energy exchanged, J.
    pub exchanged: f64,
}

/// Energy balance of a vehicle passage, step by step, for a scenario whose structure and
/// suspensions are linear (the contact may be any law): kinetic + strain + contact energy −
/// gravity work (E) plus the energy dissipated by the damping (D, ∫ u̇ᵀCu̇ dt) equals the work W
/// of the horizontal propulsion, whose power is Σ P V (∂w_rail/∂x + r′) at the moving contact
/// points. `contact_energy(δ)` = ∫₀^δ P(s) ds for the scenario's law. Runs Newmark average
/// acceleration (energy-conserving on linear systems) from the static equilibrium for
/// `steps` steps of `dt`; `each_step(model, t, u)` sees every state.
pub fn passage_energy_balance(
    text: &str,
    dt: f64,
    steps: usize,
    contact_energy: &dyn Fn(f64) -> f64,
    mut each_step: impl FnMut(&btcs::model::StructuralModel, f64, &[f64]),
) -> EnergyBalance {
    use btcs::integrators::{Integrator, Newmark, State, StepOptions, static_equilibrium};
    use btcs::model::linalg::quadratic_form;
    let s = parse(text);
    let model = btcs::prepare(&s).unwrap().model;
    let st = &model.structure;
    assert!(!st.connections.any_nonlinear(), "the energy functional below needs linear connections");
    let n = st.dim();
    let mut init = State::at_rest(n);
    init.u = static_equilibrium(&model, 0.0, btcs::model::linalg::SolverChoice::Auto).unwrap();
    let mut stepper =
        Newmark::average_acceleration().prepare(&model, dt, 0.0, init, &StepOptions::default()).unwrap();
    let mut fg = vec![0.0; n];
    model.external_force(0.0, &mut fg);
    let contact = st.contact.as_ref().expect("a scenario with vehicles");
    let wheels: Vec<(usize, usize)> = st
        .vehicles
        .iter()
        .enumerate()
        .flat_map(|(v, veh)| (0..veh.wheels.len()).map(move |j| (v, j)))
        .collect();
    let energy = |u: &[f64], v: &[f64], t: f64| {
        let contact: f64 =
            wheels.iter().map(|&(a, j)| contact_energy(st.penetration(a, j, t, u).unwrap())).sum();
        0.5 * quadratic_form(&st.mass, v) + 0.5 * quadratic_form(&st.stiffness, u) + contact
            - fg.iter().zip(u).map(|(f, x)| f * x).sum::<f64>()
    };
    let power_in = |u: &[f64], t: f64| {
        let mut p = 0.0;
        for &(a, j) in &wheels {
            let veh = &st.vehicles[a];
            let x = veh.start + veh.speed * t - veh.wheels[j].1;
            let b = &st.beams[veh.beam];
            let slope = match b.locate(x) {
                Some((ei, xi)) => {
                    let e = &b.elements[ei];
                    let w = b.element.rotation_weights(xi, e.length);
                    e.dofs.iter().zip(w).map(|(d, w)| d.map_or(0.0, |d| w * u[d])).sum::<f64>()
                }
                None => 0.0,
            };
            let h = 1e-6;
            let r_slope =
                (contact.irregularity.elevation(x + h) - contact.irregularity.elevation(x - h)) / (2.0 * h);
            p += st.contact_force(a, j, t, u) * veh.speed * (slope + r_slope);
        }
        p
    };
    let dissipation = |v: &[f64]| quadratic_form(&st.damping, v);
    let e0 = energy(&stepper.state().u, &stepper.state().v, 0.0);
    let (mut work, mut dissipated, mut exchanged) = (0.0, 0.0, 0.0);
    let mut last = (power_in(&stepper.state().u, 0.0), dissipation(&stepper.state().v));
    let mut worst: f64 = 0.0;
    for step in 1..=steps {
        stepper.step().unwrap();
        let t = step as f64 * dt;
        let (u, v) = (&stepper.state().u, &stepper.state().v);
        each_step(st, t, u);
        let now = (power_in(u, t), dissipation(v));
        work += 0.5 * (now.0 + last.0) * dt;
        exchanged += 0.5 * (now.0.abs() + last.0.abs()) * dt;
        dissipated += 0.5 * (now.1 + last.1) * dt;
        last = now;
        worst = worst.max((energy(u, v, t) - e0 + dissipated - work).abs());
    }
    EnergyBalance { error: worst / exchanged, dissipated_share: dissipated / exchanged, exchanged }
}

/// A 10-DOF car (CRH-like, 47.8 t body) standing with its leading wheel at `start` m on 60 m
/// of discrete track (rail, `pad`, 125 kg sleepers, `ballast`, 531.4 kg blocks, Kelvin–Voigt
/// subgrade) with a harmonic roughness of `amplitude` m over 3 m, running at `speed` m/s for
/// `duration` s with Δt = 1e-4 s: a scenario text.
pub fn car_over_track(
    pad: &str,
    ballast: &str,
    speed: f64,
    start: f64,
    amplitude: f64,
    duration: f64,
) -> String {
    let car = r#"{ type = "car", body_mass = 47800.0, body_pitch_inertia = 1.958e6, bogie_mass = 3500.0, bogie_pitch_inertia = 1715.0, wheelset_mass = 1800.0, primary_stiffness = 2.4e6, primary_damping = 2.0e4, secondary_stiffness = 0.7e6, secondary_damping = 4.0e4, bogie_distance = 17.375, axle_base = 2.5 }"#;
    format!(
        r#"speed = {speed}
        gravity = 9.81
        [track]
        rail = {{ type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }}
        rail_element_length = 0.3
        sleeper_mass = 125.0
        ballast_mass = 531.4
        pad = {pad}
        ballast = {ballast}
        subgrade = {{ type = "kelvin-voigt", stiffness = 7.75e7, damping = 3.115e4 }}
        [[zones]]
        name = "embankment"
        length = 60.0
        [[vehicles]]
        start = {start}
        vehicle = {car}
        [contact]
        irregularity = {{ type = "harmonic", amplitude = {amplitude:e}, wavelength = 3.0 }}
        [analysis]
        time_step = 1e-4
        duration = {duration}"#
    )
}

/// CHN60 rail as a beam-element table.
pub const EB_RAIL: &str = r#"{ type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }"#;

/// CHN60's bending stiffness EI, N m².
pub const EI_RAIL: f64 = 2.059e11 * 3.217e-5;

/// A straight track of `length` m with the given bed (the `[track]` keys after the rail),
/// rail element `le`, and a standing (or moving) point load `p` N starting at `x0`; `extra`
/// is spliced in at the top (e.g. `gravity = 9.81`).
pub fn track(length: f64, le: f64, rail: &str, bed: &str, p: f64, x0: f64, extra: &str) -> String {
    format!(
        r#"
        speed = 1.0
        {extra}
        [track]
        rail_element_length = {le}
        rail = {rail}
        {bed}
        [[zones]]
        name = "embankment"
        length = {length}
        [[loads]]
        type = "moving-force"
        load = {p:e}
        start = {x0}
        [analysis]
        time_step = 1e-4
        duration = 1e-4
        "#
    )
}

/// Integrates `y′ = deriv(t, y)` by classical RK4 over `steps` steps of `h` from t = 0,
/// calling `record(t, y)` at the start and after every step.
pub fn rk4(
    y: &mut [f64],
    h: f64,
    steps: usize,
    deriv: impl Fn(f64, &[f64], &mut [f64]),
    mut record: impl FnMut(f64, &[f64]),
) {
    let n = y.len();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    record(0.0, y);
    for s in 0..steps {
        let t = s as f64 * h;
        deriv(t, y, &mut k1);
        (0..n).for_each(|i| tmp[i] = y[i] + 0.5 * h * k1[i]);
        deriv(t + 0.5 * h, &tmp, &mut k2);
        (0..n).for_each(|i| tmp[i] = y[i] + 0.5 * h * k2[i]);
        deriv(t + 0.5 * h, &tmp, &mut k3);
        (0..n).for_each(|i| tmp[i] = y[i] + h * k3[i]);
        deriv(t + h, &tmp, &mut k4);
        (0..n).for_each(|i| y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        record(t + h, y);
    }
}
