//! Timoshenko beam element: shear deformation and rotary inertia.
//!
//! Two nodes with `(w₁, ψ₁, w₂, ψ₂)`, ψ the rotation of the section (no longer ∂w/∂x). The
//! interpolation is the *interdependent* one (Friedman & Kosmatka 1993): w cubic and ψ
//! quadratic, tied by the homogeneous static equations `EI ψ'' + κGA (w' − ψ) = 0`,
//! `w'' = ψ'`, i.e. `ψ = w' + (EI/κGA) w'''`. Stiffness and mass follow by exact Gauss integration of
//!
//! ```text
//! K = ∫ EI ψ'ᵀψ' + κGA (w' − ψ)ᵀ(w' − ψ) dx,   M = ∫ m N_wᵀN_w + ρI N_ψᵀN_ψ dx.
//! ```
//!
//! The element is exact in statics for end loads and reduces to the Euler–Bernoulli element as
//! κGA → ∞ (Φ = 12EI/(κGAl²) → 0). See `docs/beam-elements.md`.

use nalgebra::{Matrix4, Vector4};
use serde::{Deserialize, Serialize};

use crate::element::{BeamElement, ElementMatrix, GAUSS_4};
use crate::error::{Issue, KeyPath, require_positive};
use crate::register_plugin;
use crate::registry::kind;

/// Timoshenko beam with interdependent interpolation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Timoshenko {
    /// Young's modulus E, Pa.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub youngs_modulus: f64,
    /// Second moment of area I, m⁴.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub second_moment: f64,
    /// Mass per unit length m, kg/m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub mass_per_length: f64,
    /// Cross-section area A, m² (for the shear stiffness κGA and the rotary inertia m I/A).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub area: f64,
    /// Shear modulus G, Pa.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub shear_modulus: f64,
    /// Shear correction factor κ, dimensionless (≈ 0.38 for a UIC60 rail, 5/6 for a rectangle).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub shear_factor: f64,
    /// Include the rotary inertia ρI of the sections (default `true`).
    #[serde(default = "yes")]
    pub rotary_inertia: bool,
}

fn yes() -> bool {
    true
}

impl Timoshenko {
    fn shear_stiffness(&self) -> f64 {
        self.shear_factor * self.shear_modulus * self.area
    }

    /// Coefficients `c` with `w(x) = Σₖ c[k]·(a₀..a₃)ₖ` as functions of the nodal DOFs:
    /// column j of the returned matrix holds `(a₀..a₃)` for a unit value of DOF j.
    fn coefficients(&self, le: f64) -> Matrix4<f64> {
        let r = self.bending_stiffness() / self.shear_stiffness();
        // DOF values from (a₀, a₁, a₂, a₃): w(0), ψ(0), w(l), ψ(l) with ψ = a₁ + 2a₂x + 3a₃x² + 6 r a₃.
        let a = Matrix4::new(
            1.0,
            0.0,
            0.0,
            0.0, //
            0.0,
            1.0,
            0.0,
            6.0 * r, //
            1.0,
            le,
            le * le,
            le * le * le, //
            0.0,
            1.0,
            2.0 * le,
            3.0 * le * le + 6.0 * r,
        );
        a.try_inverse().expect("the interdependent interpolation is always invertible")
    }

    /// `(N_w, N_ψ, N_ψ', γ)` at x = ξ·l: displacement, rotation, curvature and shear-strain
    /// weights.
    fn weights(&self, xi: f64, le: f64) -> ([f64; 4], [f64; 4], [f64; 4], [f64; 4]) {
        let c = self.coefficients(le);
        let r = self.bending_stiffness() / self.shear_stiffness();
        let x = xi * le;
        let pw = Vector4::new(1.0, x, x * x, x * x * x);
        let pp = Vector4::new(0.0, 1.0, 2.0 * x, 3.0 * x * x + 6.0 * r);
        let pc = Vector4::new(0.0, 0.0, 2.0, 6.0 * x);
        let pg = Vector4::new(0.0, 0.0, 0.0, -6.0 * r); // γ = w' − ψ = −6 r a₃
        let row = |p: Vector4<f64>| {
            let v = c.transpose() * p;
            [v[0], v[1], v[2], v[3]]
        };
        (row(pw), row(pp), row(pc), row(pg))
    }
}

#[typetag::serde(name = "timoshenko")]
impl BeamElement for Timoshenko {
    fn stiffness(&self, le: f64) -> ElementMatrix {
        let (ei, gs) = (self.bending_stiffness(), self.shear_stiffness());
        let mut k = [[0.0; 4]; 4];
        for &(xi, wg) in &GAUSS_4 {
            let (_, _, curv, shear) = self.weights(xi, le);
            for i in 0..4 {
                for j in 0..4 {
                    k[i][j] += wg * le * (ei * curv[i] * curv[j] + gs * shear[i] * shear[j]);
                }
            }
        }
        k
    }
    fn mass(&self, le: f64) -> ElementMatrix {
        let rho_i =
            if self.rotary_inertia { self.mass_per_length * self.second_moment / self.area } else { 0.0 };
        let mut m = [[0.0; 4]; 4];
        for &(xi, wg) in &GAUSS_4 {
            let (nw, np, _, _) = self.weights(xi, le);
            for i in 0..4 {
                for j in 0..4 {
                    m[i][j] += wg * le * (self.mass_per_length * nw[i] * nw[j] + rho_i * np[i] * np[j]);
                }
            }
        }
        m
    }
    fn mass_per_length(&self) -> f64 {
        self.mass_per_length
    }
    fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.second_moment
    }
    fn displacement_weights(&self, xi: f64, le: f64) -> [f64; 4] {
        self.weights(xi, le).0
    }
    fn rotation_weights(&self, xi: f64, le: f64) -> [f64; 4] {
        self.weights(xi, le).1
    }
    fn moment_weights(&self, xi: f64, le: f64) -> [f64; 4] {
        let ei = self.bending_stiffness();
        self.weights(xi, le).2.map(|c| ei * c)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        for (k, x) in [
            ("youngs_modulus", self.youngs_modulus),
            ("second_moment", self.second_moment),
            ("mass_per_length", self.mass_per_length),
            ("area", self.area),
            ("shear_modulus", self.shear_modulus),
            ("shear_factor", self.shear_factor),
        ] {
            require_positive(&mut v, path.key(k), x, k);
        }
        v
    }
}

register_plugin! {
    kind: kind::BEAM_ELEMENT,
    name: "timoshenko",
    ty: Timoshenko,
    summary: "Timoshenko beam (shear deformation, rotary inertia), interdependent interpolation",
    example: r#"{ type = "timoshenko", youngs_modulus = 2.1e11, second_moment = 3.055e-5, mass_per_length = 60.21, area = 7.69e-3, shear_modulus = 7.7e10, shear_factor = 0.38 }"#,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::{consistent_mass, euler_bernoulli_stiffness};

    fn rail(shear: f64) -> Timoshenko {
        Timoshenko {
            youngs_modulus: 2.1e11,
            second_moment: 3.055e-5,
            mass_per_length: 60.21,
            area: 7.69e-3,
            shear_modulus: 7.7e10 * shear,
            shear_factor: 0.38,
            rotary_inertia: false,
        }
    }

    #[test]
    fn stiffness_matches_the_closed_form() {
        // K = EI/((1+Φ) l³) [12, 6l, −12, 6l; 6l, (4+Φ)l², −6l, (2−Φ)l²; …]
        let t = rail(1.0);
        let l = 0.3;
        let ei = t.bending_stiffness();
        let phi = 12.0 * ei / (t.shear_stiffness() * l * l);
        let c = ei / ((1.0 + phi) * l * l * l);
        let exact = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, (4.0 + phi) * l * l, -6.0 * l, (2.0 - phi) * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, (2.0 - phi) * l * l, -6.0 * l, (4.0 + phi) * l * l],
        ];
        let k = t.stiffness(l);
        for i in 0..4 {
            for j in 0..4 {
                assert!(
                    (k[i][j] - c * exact[i][j]).abs() < 1e-9 * c * 12.0,
                    "{i}{j}: {} vs {}",
                    k[i][j],
                    c * exact[i][j]
                );
            }
        }
    }

    #[test]
    fn stiff_shear_recovers_euler_bernoulli() {
        let t = rail(1e9);
        let l = 0.6;
        let (k, m) = (t.stiffness(l), t.mass(l));
        let (ke, me) =
            (euler_bernoulli_stiffness(t.bending_stiffness(), l), consistent_mass(t.mass_per_length, l));
        for i in 0..4 {
            for j in 0..4 {
                assert!((k[i][j] - ke[i][j]).abs() < 1e-6 * ke[0][0], "K{i}{j}");
                assert!((m[i][j] - me[i][j]).abs() < 1e-6 * me[0][0], "M{i}{j}");
            }
        }
    }
}
