//! Helpers shared by the verification tests: closed-form references and scenario builders.
#![allow(dead_code)]

use std::f64::consts::PI;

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

/// RMS of the difference of two equally sampled histories, relative to the RMS of `reference`.
pub fn relative_rms_error(values: &[f64], reference: &[f64]) -> f64 {
    let num: f64 = values.iter().zip(reference).map(|(a, b)| (a - b).powi(2)).sum();
    let den: f64 = reference.iter().map(|b| b * b).sum();
    (num / den).sqrt()
}
