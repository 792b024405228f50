//! Probes: what a run records.
//!
//! A probe reads one quantity at one point of a beam. Every quantity is a linear functional of
//! the state (`w`, `θ`, `M` of the displacements; `ẇ` of the velocities; `ẅ` of the
//! accelerations), so a probe is compiled once into a handful of `(dof, weight)` pairs and
//! evaluated each recorded step without search or allocation.

use serde::{Deserialize, Serialize};

use crate::assembly::StructuralModel;
use crate::error::{Issue, KeyPath};

/// The quantity a probe records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Quantity {
    /// Vertical displacement w, m (positive up).
    Displacement,
    /// Vertical velocity ∂w/∂t, m/s.
    Velocity,
    /// Vertical acceleration ∂²w/∂t², m/s².
    Acceleration,
    /// Section rotation ∂w/∂x, rad.
    Rotation,
    /// Bending moment EI ∂²w/∂x², N·m (positive sagging).
    BendingMoment,
}

impl Quantity {
    /// SI unit of the quantity.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Displacement => "m",
            Quantity::Velocity => "m/s",
            Quantity::Acceleration => "m/s^2",
            Quantity::Rotation => "rad",
            Quantity::BendingMoment => "N m",
        }
    }
}

/// A probe as written in the scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Column name in `histories.csv` and key in `summary.json`.
    pub name: String,
    /// Beam to read; default the first beam.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam: Option<String>,
    /// Global x of the point, m.
    pub x: f64,
    /// What to record.
    pub quantity: Quantity,
}

/// Which state vector a probe reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateField {
    /// Displacements u.
    Displacement,
    /// Velocities u̇.
    Velocity,
    /// Accelerations ü.
    Acceleration,
}

/// A probe compiled against an assembled structure.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledProbe {
    /// Column name.
    pub name: String,
    /// Quantity recorded.
    pub quantity: Quantity,
    /// State vector read.
    pub field: StateField,
    /// `(dof, weight)` pairs: value = Σ weight · `state[dof]`.
    pub terms: Vec<(usize, f64)>,
}

impl CompiledProbe {
    /// Compiles `spec`; `path` points at its table for error reports.
    pub fn compile(
        spec: &ProbeSpec,
        model: &StructuralModel,
        path: &KeyPath,
    ) -> Result<Self, Issue> {
        let beam = match &spec.beam {
            Some(name) => model.beam_index(name).ok_or_else(|| {
                let known: Vec<_> = model.beams.iter().map(|b| b.name.as_str()).collect();
                Issue::new(
                    path.key("beam"),
                    format!("no beam named `{name}`; beams: {}", known.join(", ")),
                )
            })?,
            None => 0,
        };
        let b = model
            .beams
            .get(beam)
            .ok_or_else(|| Issue::new(path.clone(), "the structure has no beam"))?;
        let (ei, xi) = b.locate(spec.x).ok_or_else(|| {
            Issue::new(
                path.key("x"),
                format!(
                    "x = {} m is off beam `{}` ([{}, {}] m)",
                    spec.x,
                    b.name,
                    b.x0,
                    b.x0 + b.length
                ),
            )
        })?;
        let weights_at = |ei: usize, xi: f64| {
            let e = &b.elements[ei];
            let w = match spec.quantity {
                Quantity::Displacement | Quantity::Velocity | Quantity::Acceleration => {
                    b.element.displacement_weights(xi, e.length)
                }
                Quantity::Rotation => b.element.rotation_weights(xi, e.length),
                Quantity::BendingMoment => b.element.moment_weights(xi, e.length),
            };
            e.dofs
                .iter()
                .zip(w)
                .filter_map(|(d, w)| d.map(|d| (d, w)))
                .collect::<Vec<_>>()
        };
        let mut terms = weights_at(ei, xi);
        // Rotation and moment jump across nodes of a Hermite mesh; on a node, take the mean of
        // the two adjacent elements (the superconvergent nodal value for the moment).
        let on_left_node = xi == 0.0 && ei > 0;
        if on_left_node && matches!(spec.quantity, Quantity::Rotation | Quantity::BendingMoment) {
            let mut both = weights_at(ei - 1, 1.0);
            both.extend(terms);
            terms = both.into_iter().map(|(d, w)| (d, 0.5 * w)).collect();
        }
        let field = match spec.quantity {
            Quantity::Velocity => StateField::Velocity,
            Quantity::Acceleration => StateField::Acceleration,
            _ => StateField::Displacement,
        };
        Ok(Self {
            name: spec.name.clone(),
            quantity: spec.quantity,
            field,
            terms,
        })
    }

    /// The probe's value for the given state.
    #[inline]
    pub fn evaluate(&self, u: &[f64], v: &[f64], a: &[f64]) -> f64 {
        let s = match self.field {
            StateField::Displacement => u,
            StateField::Velocity => v,
            StateField::Acceleration => a,
        };
        self.terms.iter().map(|&(d, w)| w * s[d]).sum()
    }
}
