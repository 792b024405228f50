//! A state along the whole structure — every beam node's deflection, slope and moment, every
//! layer support's closure and force, every wheel's load — as `btcs static` writes it for
//! the static equilibrium.
//!
//! The values are those a probe of the same quantity would record at that point
//! ([`CompiledProbe`]): the moment at a node is the mean of its two elements', the force of a
//! support is its layer law's reaction (with the Rayleigh dashpot, zero at rest).

use serde::Serialize;

use crate::error::{Issue, KeyPath};
use crate::model::Model;
use crate::probe::{CompiledProbe, ProbeSpec, Quantity};

/// One beam's line: its nodes and the values there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BeamLine {
    /// Beam name.
    pub beam: String,
    /// Node positions, m.
    pub x: Vec<f64>,
    /// Vertical displacement, m (positive up).
    pub displacement: Vec<f64>,
    /// Section rotation ∂w/∂x, rad.
    pub rotation: Vec<f64>,
    /// Bending moment, N·m (positive sagging).
    pub moment: Vec<f64>,
}

/// One support of a resilient layer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LayerSupport {
    /// Layer name (`pad`, `ballast`, `subgrade`, `bed`, …).
    pub layer: String,
    /// Position, m.
    pub x: f64,
    /// Closure δ (compression of the layer), m.
    pub closure: f64,
    /// Reaction per support, N (positive in compression).
    pub force: f64,
    /// The load per metre of track it carries, N/m (`weight · force / length`).
    pub load_per_metre: f64,
    /// Its share of the layer's total force (the support's weight: 1 for a discrete support,
    /// a quadrature share of δ(x) for a distributed bed), so that `Σ weight · force` is the
    /// load the layer carries.
    pub weight: f64,
}

/// One wheel's contact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelLoad {
    /// Vehicle name.
    pub vehicle: String,
    /// Wheel, 1-based.
    pub wheel: usize,
    /// Position, m.
    pub x: f64,
    /// Contact force, N.
    pub force: f64,
}

/// The whole state along the structure at one time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticProfile {
    /// Every beam, in model order.
    pub beams: Vec<BeamLine>,
    /// Every layer support, by layer (in the order the layers were made) then x.
    pub layers: Vec<LayerSupport>,
    /// Every wheel, by vehicle then wheel.
    pub wheels: Vec<WheelLoad>,
}

impl StaticProfile {
    /// The profile of state `u` (at rest: zero velocities and accelerations) at time `t`.
    pub fn of(model: &Model, t: f64, u: &[f64]) -> Result<Self, Issue> {
        let s = &model.structure;
        let zero = vec![0.0; u.len()];
        let at = KeyPath::root();
        let mut beams = Vec::with_capacity(s.beams.len());
        for b in &s.beams {
            let x = b.node_positions();
            let mut line = BeamLine {
                beam: b.name.clone(),
                displacement: Vec::with_capacity(x.len()),
                rotation: Vec::with_capacity(x.len()),
                moment: Vec::with_capacity(x.len()),
                x,
            };
            for &xi in &line.x {
                for (quantity, out) in [
                    (Quantity::Displacement, &mut line.displacement),
                    (Quantity::Rotation, &mut line.rotation),
                    (Quantity::BendingMoment, &mut line.moment),
                ] {
                    let spec =
                        ProbeSpec { beam: Some(b.name.clone()), x: xi, ..ProbeSpec::new("static", quantity) };
                    let probe = CompiledProbe::compile(&spec, s, model.speed, &at)?;
                    out.push(probe.evaluate(s, t, u, &zero, &zero));
                }
            }
            beams.push(line);
        }
        let cs = &s.connections;
        let mut order: Vec<usize> = (0..cs.len()).collect();
        order.sort_by(|&a, &b| {
            let (ia, ib) = (&cs.items[a], &cs.items[b]);
            ia.layer.cmp(&ib.layer).then(ia.x.total_cmp(&ib.x))
        });
        let layers = order
            .into_iter()
            .map(|c| {
                let it = &cs.items[c];
                let (closure, _) = cs.closure(c, u, &zero);
                let force = cs.reaction(c, u, &zero).force;
                LayerSupport {
                    layer: cs.layers[it.layer].clone(),
                    x: it.x,
                    closure,
                    force,
                    load_per_metre: it.weight * force / it.length,
                    weight: it.weight,
                }
            })
            .collect();
        let mut wheels = Vec::new();
        for (v, veh) in s.vehicles.iter().enumerate() {
            for (j, &(_, offset)) in veh.wheels.iter().enumerate() {
                wheels.push(WheelLoad {
                    vehicle: veh.name.clone(),
                    wheel: j + 1,
                    x: veh.start + veh.speed * t - offset,
                    force: s.contact_force_of(v, j, t, u, &zero, &zero),
                });
            }
        }
        Ok(Self { beams, layers, wheels })
    }

    /// The load each layer carries, `Σ weight · force` over its supports, N, by layer name in
    /// the order of [`StaticProfile::layers`].
    pub fn layer_totals(&self) -> Vec<(String, f64)> {
        let mut out: Vec<(String, f64)> = Vec::new();
        for l in &self.layers {
            match out.last_mut() {
                Some((name, total)) if *name == l.layer => *total += l.weight * l.force,
                _ => out.push((l.layer.clone(), l.weight * l.force)),
            }
        }
        out
    }
}
