//! Beam finite elements.
//!
//! A beam element is a two-node element with the degrees of freedom `(w₁, θ₁, w₂, θ₂)`:
//! vertical displacement `w` (m, positive up, +z) and rotation `θ = ∂w/∂x` (rad) at each end.
//! Every formulation — Euler–Bernoulli here, Timoshenko or a lumped-mass variant in other
//! crates — supplies its local matrices and the interpolation used to distribute point loads
//! and to read probes. See `docs/beam-elements.md` for the equations.

use std::fmt::Debug;

use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath, require_positive};
use crate::register_plugin;
use crate::registry::kind;

/// A 4 × 4 element matrix in the local DOF order `(w₁, θ₁, w₂, θ₂)`.
pub type ElementMatrix = [[f64; 4]; 4];

/// A beam finite-element formulation (an extension point; see the module docs).
#[typetag::serde(tag = "type")]
pub trait BeamElement: Debug + DynClone + Send + Sync {
    /// Element stiffness matrix for an element of length `le` (m), N/m, N, N·m.
    fn stiffness(&self, le: f64) -> ElementMatrix;
    /// Element mass matrix for an element of length `le` (m), kg, kg·m, kg·m².
    fn mass(&self, le: f64) -> ElementMatrix;
    /// Mass per unit length (kg/m), for closed-form estimates and reports.
    fn mass_per_length(&self) -> f64;
    /// Bending stiffness EI (N·m²).
    fn bending_stiffness(&self) -> f64;
    /// Weights `N(ξ)` such that `w(ξ) = N · (w₁, θ₁, w₂, θ₂)`, `ξ ∈ [0, 1]`. Also the
    /// work-equivalent nodal distribution of a unit point force at `ξ`.
    fn displacement_weights(&self, xi: f64, le: f64) -> [f64; 4] {
        hermite(xi, le)
    }
    /// Weights for the first and second x-derivatives of the displacement at `ξ`
    /// (`∂w/∂x`, `∂²w/∂x²`): the convective terms of a point moving along the beam. Default:
    /// central differences of [`displacement_weights`](Self::displacement_weights) over
    /// ξ ± 10⁻³ (exact for the second derivative of a cubic, 10⁻⁷ relative for the first);
    /// the Euler–Bernoulli element's Hermite derivatives are exact.
    fn displacement_derivative_weights(&self, xi: f64, le: f64) -> ([f64; 4], [f64; 4]) {
        let h = 1e-3;
        let (m, c, p) = (
            self.displacement_weights(xi - h, le),
            self.displacement_weights(xi, le),
            self.displacement_weights(xi + h, le),
        );
        let (mut d1, mut d2) = ([0.0; 4], [0.0; 4]);
        for k in 0..4 {
            d1[k] = (p[k] - m[k]) / (2.0 * h * le);
            d2[k] = (p[k] - 2.0 * c[k] + m[k]) / (h * h * le * le);
        }
        (d1, d2)
    }
    /// Weights for the section rotation at `ξ` (rad).
    fn rotation_weights(&self, xi: f64, le: f64) -> [f64; 4] {
        hermite_slope(xi, le)
    }
    /// Weights for the bending moment at `ξ` (N·m), positive when sagging (`M = EI ∂²w/∂x²`).
    fn moment_weights(&self, xi: f64, le: f64) -> [f64; 4] {
        let ei = self.bending_stiffness();
        hermite_curvature(xi, le).map(|c| ei * c)
    }
    /// Semantic checks of the parameters; `path` points at the element's table.
    fn validate(&self, path: &KeyPath) -> Vec<Issue>;
    /// `true` for a beam that does not move at all: the assembly holds every node of a beam
    /// of this element (no degrees of freedom), so a wheel on it follows the irregularity
    /// alone. Default `false`.
    fn is_rigid(&self) -> bool {
        false
    }
}

dyn_clone::clone_trait_object!(BeamElement);
crate::plugin_slot_schema!(crate::element::BeamElement, kind::BEAM_ELEMENT, "BeamElement");

/// 4-point Gauss–Legendre rule on [0, 1] as `(ξ, weight)`: exact to degree 7, so for the
/// cubic × cubic products of Hermite elements.
pub const GAUSS_4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// Cubic Hermite shape functions at `ξ = s / le`.
pub fn hermite(xi: f64, le: f64) -> [f64; 4] {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    [1.0 - 3.0 * x2 + 2.0 * x3, le * (xi - 2.0 * x2 + x3), 3.0 * x2 - 2.0 * x3, le * (x3 - x2)]
}

/// First x-derivatives of the Hermite shape functions.
pub fn hermite_slope(xi: f64, le: f64) -> [f64; 4] {
    let x2 = xi * xi;
    [(6.0 * x2 - 6.0 * xi) / le, 1.0 - 4.0 * xi + 3.0 * x2, (6.0 * xi - 6.0 * x2) / le, 3.0 * x2 - 2.0 * xi]
}

/// Second x-derivatives (curvatures) of the Hermite shape functions.
pub fn hermite_curvature(xi: f64, le: f64) -> [f64; 4] {
    let l2 = le * le;
    [(12.0 * xi - 6.0) / l2, (6.0 * xi - 4.0) / le, (6.0 - 12.0 * xi) / l2, (6.0 * xi - 2.0) / le]
}

/// Euler–Bernoulli stiffness matrix `EI/le³ · […]`.
pub fn euler_bernoulli_stiffness(ei: f64, le: f64) -> ElementMatrix {
    let (l, l2) = (le, le * le);
    let k = ei / (le * l2);
    [
        [12.0 * k, 6.0 * l * k, -12.0 * k, 6.0 * l * k],
        [6.0 * l * k, 4.0 * l2 * k, -6.0 * l * k, 2.0 * l2 * k],
        [-12.0 * k, -6.0 * l * k, 12.0 * k, -6.0 * l * k],
        [6.0 * l * k, 2.0 * l2 * k, -6.0 * l * k, 4.0 * l2 * k],
    ]
}

/// Consistent mass matrix of the Hermite cubic, `m le / 420 · […]`.
pub fn consistent_mass(m: f64, le: f64) -> ElementMatrix {
    let (l, l2) = (le, le * le);
    let c = m * le / 420.0;
    [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
    ]
}

/// Slender beam without shear deformation or rotary inertia: Hermite cubic interpolation,
/// exact stiffness, consistent mass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EulerBernoulli {
    /// Young's modulus E, Pa.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub youngs_modulus: f64,
    /// Second moment of area I about the horizontal axis, m⁴.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub second_moment: f64,
    /// Mass per unit length m, kg/m.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub mass_per_length: f64,
}

#[typetag::serde(name = "euler-bernoulli")]
impl BeamElement for EulerBernoulli {
    fn stiffness(&self, le: f64) -> ElementMatrix {
        euler_bernoulli_stiffness(self.bending_stiffness(), le)
    }
    fn mass(&self, le: f64) -> ElementMatrix {
        consistent_mass(self.mass_per_length, le)
    }
    fn mass_per_length(&self) -> f64 {
        self.mass_per_length
    }
    fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.second_moment
    }
    fn displacement_derivative_weights(&self, xi: f64, le: f64) -> ([f64; 4], [f64; 4]) {
        (hermite_slope(xi, le), hermite_curvature(xi, le))
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        require_positive(&mut v, path.key("youngs_modulus"), self.youngs_modulus, "Young's modulus");
        require_positive(&mut v, path.key("second_moment"), self.second_moment, "second moment of area");
        require_positive(&mut v, path.key("mass_per_length"), self.mass_per_length, "mass per length");
        v
    }
}

register_plugin! {
    kind: kind::BEAM_ELEMENT,
    name: "euler-bernoulli",
    ty: EulerBernoulli,
    summary: "Euler–Bernoulli beam, Hermite cubic element with consistent mass",
    example: r#"{ type = "euler-bernoulli", youngs_modulus = 2.1e11, second_moment = 3.055e-5, mass_per_length = 60.21 }"#,
}

/// A rail (or any beam) that does not deflect: every node held, no degrees of freedom, no
/// mass. A vehicle on it meets the rail-top irregularity alone — the vehicle-only case of a
/// wheel over a rigid track.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Rigid {}

#[typetag::serde(name = "rigid")]
impl BeamElement for Rigid {
    fn stiffness(&self, _le: f64) -> ElementMatrix {
        [[0.0; 4]; 4]
    }
    fn mass(&self, _le: f64) -> ElementMatrix {
        [[0.0; 4]; 4]
    }
    fn mass_per_length(&self) -> f64 {
        0.0
    }
    fn bending_stiffness(&self) -> f64 {
        // Infinite in truth; nothing reads it, since a rigid beam has no DOF to bend.
        0.0
    }
    fn validate(&self, _path: &KeyPath) -> Vec<Issue> {
        Vec::new()
    }
    fn is_rigid(&self) -> bool {
        true
    }
}

register_plugin! {
    kind: kind::BEAM_ELEMENT,
    name: "rigid",
    ty: Rigid,
    summary: "A beam that does not deflect (every node held): a rigid rail for vehicle-only cases",
    example: r#"{ type = "rigid" }"#,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_partition_rigid_motion() {
        for &xi in &[0.0, 0.3, 0.5, 1.0] {
            let n = hermite(xi, 2.0);
            assert!((n[0] + n[2] - 1.0).abs() < 1e-15);
            // A rigid rotation w = x (θ = 1) is reproduced exactly.
            assert!((n[2] * 2.0 + n[1] + n[3] - xi * 2.0).abs() < 1e-14);
        }
    }

    #[test]
    fn consistent_mass_sums_to_element_mass() {
        let m = consistent_mass(3.0, 2.0);
        let total: f64 = [0, 2].iter().flat_map(|&i| [0, 2].map(|j| m[i][j])).sum();
        assert!((total - 6.0).abs() < 1e-12);
    }
}
