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
    /// Reaction of a resilient layer (`layer`, default the top one: `pad` or `bed`) at the
    /// support nearest to x, N per support, positive in compression: the rail-bed load.
    BedForce,
    /// Energy dissipated in a layer (`layer`) over the whole structure since t = 0, J.
    BedEnergy,
    /// Wheel–rail contact force, N (recorded automatically for every wheel).
    ContactForce,
    /// The quasi-static displacement at the point, m (positive up): the linear structure's
    /// static response to the moving loads (at their t = 0 magnitude) and the vehicles'
    /// static wheel loads at their current positions, by reciprocity from one influence line.
    /// The reference of a dynamic amplification factor.
    StaticDisplacement,
    /// The reference paper's space–time integrals of the rail-bed load over a zone, accumulated from the
    /// start of the window to the time of the record (`measure`: d21 `load`, d22 `damping`,
    /// d23 `deviation`); the last value is the criterion. Unit N² s/m.
    BedIntegral,
}

/// Which integrand of the reference paper's D₂ vector a `bed-integral` probe accumulates, with U(x, t) the
/// rail-bed load per metre of track (N/m, positive in compression).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum BedMeasure {
    /// d21 = ∫∫ U² dx dt.
    Load,
    /// d22 = ∫∫ (c_p (ẏ_rail − ẏ_bed))² dx dt, the viscous part of U.
    Damping,
    /// d23 = ∫∫ (U − Q)² dx dt about the target `target` = Q (N/m).
    Deviation,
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
            Quantity::BedForce => "N",
            Quantity::BedEnergy => "J",
            Quantity::ContactForce => "N",
            Quantity::BedIntegral => "N^2 s/m",
            Quantity::StaticDisplacement => "m",
        }
    }
}

/// A probe as written in the scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Column name in `histories.csv` and key in `summary.json`.
    pub name: String,
    /// Beam to read (`rail`, a bridge zone's name, or an explicit beam), or a mass group
    /// (`sleeper`, `ballast`: the mass nearest to x); default the first beam.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam: Option<String>,
    /// Global x of the point, m (ignored by `bed-energy`).
    #[serde(default)]
    pub x: f64,
    /// What to record.
    pub quantity: Quantity,
    /// Layer for `bed-force` and `bed-energy`: `pad`, `ballast`, `subgrade`, `bed`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layer: Option<String>,
    /// `true`: the probe travels with the loads, at `x + v t` (e.g. under a wheel);
    /// displacement, velocity, acceleration and bed-force only. Default `false`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub follow: bool,
    /// `bed-integral`: which integral (default `load`, d21).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measure: Option<BedMeasure>,
    /// `bed-integral` with `measure = "deviation"`: the target load Q, N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<f64>,
    /// `bed-integral`: the zone `[from, to]`, m; default the bridge zone with its transitions
    /// (a track's zones without the first and the last), else the whole rail.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zone: Option<[f64; 2]>,
    /// `bed-integral`: the time window `[t_from, t_to]`, s; default from the first axle entering
    /// the zone to the last leaving it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
}

impl ProbeSpec {
    /// A probe of `quantity` named `name` with every option at its default.
    pub fn new(name: impl Into<String>, quantity: Quantity) -> Self {
        Self {
            name: name.into(),
            beam: None,
            x: 0.0,
            quantity,
            layer: None,
            follow: false,
            measure: None,
            target: None,
            zone: None,
            window: None,
        }
    }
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

/// How a compiled probe computes its value.
#[derive(Debug, Clone, PartialEq)]
pub enum ProbeKind {
    /// A linear functional of one state vector.
    Linear {
        /// State vector read.
        field: StateField,
        /// `(dof, weight)` pairs: value = Σ weight · `state[dof]`.
        terms: Vec<(usize, f64)>,
    },
    /// The reaction (per support) of one connection.
    BedForce {
        /// Connection index.
        connection: usize,
    },
    /// Energy dissipated in a layer, integrated over time by the recorder.
    BedEnergy {
        /// Layer index.
        layer: usize,
    },
    /// A beam quantity at a point moving with the loads, `x₀ + v t`.
    MovingBeam {
        /// Beam index.
        beam: usize,
        /// Position at t = 0, m.
        x0: f64,
        /// Speed, m/s.
        speed: f64,
    },
    /// A space–time integral of the rail-bed load over a zone; the recorder accumulates the
    /// spatial integral [`CompiledProbe::evaluate`] returns.
    BedIntegral {
        /// Which integrand.
        measure: BedMeasure,
        /// Q, N/m.
        target: f64,
        /// The layer's connections inside the zone.
        connections: Vec<usize>,
        /// Time window, s.
        window: [f64; 2],
    },
    /// Static displacement from an influence line: `Σ fz · φ(x_axle(t))`.
    StaticInfluence {
        /// φ: the structure's static displacements under a unit upward force at the probe
        /// point (by reciprocity, the probe's static displacement per unit force at each x).
        line: Vec<f64>,
        /// Moving axles: `(beam, x at t = 0, speed, fz)`, fz positive up.
        axles: Vec<(usize, f64, f64, f64)>,
    },
    /// Contact force of one wheel, N.
    Contact {
        /// Vehicle index.
        vehicle: usize,
        /// Wheel index.
        wheel: usize,
    },
    /// The reaction of the support of a layer nearest to a point moving with the loads.
    MovingBedForce {
        /// Position at t = 0, m.
        x0: f64,
        /// Speed, m/s.
        speed: f64,
        /// `(x, connection)` of the layer's supports, sorted by x.
        supports: Vec<(f64, usize)>,
    },
}

/// A probe compiled against an assembled structure.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledProbe {
    /// Column name.
    pub name: String,
    /// Quantity recorded.
    pub(crate) quantity: Quantity,
    /// How its value is computed.
    pub kind: ProbeKind,
    /// What its channel records (a scenario probe, or a wheel's or body's channel the model
    /// adds).
    pub(crate) channel: crate::response::ChannelKind,
    /// When the recorded point is inside the zone of interest, s (a wheel; for a body, its
    /// car); `None` for a point at rest.
    pub(crate) inside: Option<[f64; 2]>,
}

impl CompiledProbe {
    /// Compiles `spec` for loads moving at `speed` (m/s); `path` points at its table.
    pub fn compile(
        spec: &ProbeSpec,
        model: &StructuralModel,
        speed: f64,
        path: &KeyPath,
    ) -> Result<Self, Issue> {
        let mass_group = spec
            .beam
            .as_deref()
            .filter(|g| model.beam_index(g).is_none() && model.masses.iter().any(|m| m.group == *g));
        let kind = match (spec.quantity, mass_group) {
            (Quantity::ContactForce, _) => {
                return Err(Issue::new(
                    path.key("quantity"),
                    "contact forces are recorded for every wheel automatically (`<vehicle>.wheel<j>.contact`)",
                ));
            }
            (Quantity::BedForce | Quantity::BedEnergy | Quantity::BedIntegral, _) => {
                bed_kind(spec, model, speed, path)?
            }
            (_, Some(group)) => mass_kind(spec, model, group, path)?,
            (_, None) => beam_kind(spec, model, speed, path)?,
        };
        Ok(Self {
            name: spec.name.clone(),
            quantity: spec.quantity,
            kind,
            channel: crate::response::ChannelKind::Probe,
            inside: None,
        })
    }

    /// The probe's value for the given state at time `t` (`BedEnergy` gives the dissipated
    /// *power*, W, which the recorder integrates; a moving probe off its beam gives 0).
    /// Allocation-free.
    #[inline]
    pub fn evaluate(&self, structure: &StructuralModel, t: f64, u: &[f64], v: &[f64], a: &[f64]) -> f64 {
        let connections = &structure.connections;
        let field_of = |q: Quantity| match q {
            Quantity::Velocity => v,
            Quantity::Acceleration => a,
            _ => u,
        };
        match &self.kind {
            ProbeKind::Linear { field, terms } => {
                let s = match field {
                    StateField::Displacement => u,
                    StateField::Velocity => v,
                    StateField::Acceleration => a,
                };
                terms.iter().map(|&(d, w)| w * s[d]).sum()
            }
            ProbeKind::MovingBeam { beam, x0, speed } => {
                let b = &structure.beams[*beam];
                let Some((ei, xi)) = b.locate(x0 + speed * t) else { return 0.0 };
                let e = &b.elements[ei];
                let s = field_of(self.quantity);
                let n = b.element.displacement_weights(xi, e.length);
                e.dofs.iter().zip(n).map(|(d, w)| d.map_or(0.0, |d| w * s[d])).sum()
            }
            ProbeKind::MovingBedForce { x0, speed, supports } => {
                let x = x0 + speed * t;
                let i = supports.partition_point(|s| s.0 < x);
                let nearest = match (i.checked_sub(1).map(|j| supports[j]), supports.get(i)) {
                    (Some(l), Some(r)) => Some(if x - l.0 <= r.0 - x { l } else { *r }),
                    (l, r) => l.or(r.copied()),
                };
                nearest.map_or(0.0, |(_, c)| connections.reaction(c, u, v).force)
            }
            ProbeKind::BedForce { connection } => connections.reaction(*connection, u, v).force,
            ProbeKind::Contact { vehicle, wheel } => structure.contact_force_of(*vehicle, *wheel, t, u, v, a),
            ProbeKind::BedIntegral { .. } => self.bed_integrand(structure, t, |c| {
                (connections.closure(c, u, v).1, connections.reaction(c, u, v))
            }),
            ProbeKind::StaticInfluence { line, axles } => axles
                .iter()
                .map(|&(beam, x0, speed, fz)| {
                    let b = &structure.beams[beam];
                    let Some((ei, xi)) = b.locate(x0 + speed * t) else { return 0.0 };
                    let e = &b.elements[ei];
                    let n = b.element.displacement_weights(xi, e.length);
                    fz * e.dofs.iter().zip(n).map(|(d, w)| d.map_or(0.0, |d| w * line[d])).sum::<f64>()
                })
                .sum(),
            ProbeKind::BedEnergy { layer } => (0..connections.len())
                .filter(|&c| connections.items[c].layer == *layer)
                .map(|c| connections.dissipation(c, u, v))
                .sum(),
        }
    }

    /// The connections a bed integral runs over; `None` for any other probe.
    pub fn bed_integral_connections(&self) -> Option<&[usize]> {
        match &self.kind {
            ProbeKind::BedIntegral { connections, .. } => Some(connections),
            _ => None,
        }
    }

    /// Whether `t` is inside a bed integral's time window (`false` for any other probe).
    pub fn bed_integral_open(&self, t: f64) -> bool {
        matches!(&self.kind, ProbeKind::BedIntegral { window, .. } if t >= window[0] && t <= window[1])
    }

    /// A bed integral's spatial integrand at `t` (what [`Self::evaluate`] gives) from its
    /// connections' closure rates and reactions, `sample(c) = (δ̇_c, reaction_c)`: the
    /// recorder evaluates them once a step for all the integrals over one zone (the
    /// criteria d21–d23 are three). 0 outside the window and for any other probe.
    #[inline]
    pub fn bed_integrand(
        &self,
        structure: &StructuralModel,
        t: f64,
        sample: impl Fn(usize) -> (f64, crate::foundation::Reaction),
    ) -> f64 {
        let ProbeKind::BedIntegral { measure, target, connections: list, .. } = &self.kind else {
            return 0.0;
        };
        if !self.bed_integral_open(t) {
            return 0.0;
        }
        let items = &structure.connections.items;
        list.iter()
            .map(|&c| {
                let it = &items[c];
                let (rate, r) = sample(c);
                // Per metre of track: the connection's force over the length it stands for.
                let per_metre = it.weight / it.length;
                let q = match measure {
                    BedMeasure::Load => per_metre * r.force,
                    BedMeasure::Damping => per_metre * r.damping * rate,
                    BedMeasure::Deviation => per_metre * r.force - target,
                };
                q * q * it.length
            })
            .sum()
    }
}

/// A bed probe: the force, energy or space–time integral of one layer's connections.
fn bed_kind(
    spec: &ProbeSpec,
    model: &StructuralModel,
    speed: f64,
    path: &KeyPath,
) -> Result<ProbeKind, Issue> {
    let cs = &model.connections;
    let layer_name = spec.layer.clone().unwrap_or_else(|| cs.top_layer_name().to_string());
    let layer = cs.layer_index(&layer_name).ok_or_else(|| {
        Issue::new(
            path.key("layer"),
            format!("no layer `{layer_name}` in this structure; layers: {}", cs.layers.join(", ")),
        )
    })?;
    if spec.quantity == Quantity::BedEnergy {
        return Ok(ProbeKind::BedEnergy { layer });
    }
    if spec.quantity == Quantity::BedIntegral {
        let [from, to] =
            spec.zone.ok_or_else(|| Issue::new(path.key("zone"), "give the zone [from, to] (m)"))?;
        let window = spec.window.unwrap_or([0.0, f64::INFINITY]);
        if from.partial_cmp(&to) != Some(std::cmp::Ordering::Less)
            || window[0].partial_cmp(&window[1]).is_none_or(|o| o.is_gt())
        {
            return Err(Issue::new(path.key("zone"), "the zone and the window must be increasing ranges"));
        }
        let connections: Vec<usize> = (0..cs.len())
            .filter(|&c| cs.items[c].layer == layer && (from..=to).contains(&cs.items[c].x))
            .collect();
        if connections.is_empty() {
            return Err(Issue::new(
                path.key("zone"),
                format!("layer `{layer_name}` has no support in [{from}, {to}] m"),
            ));
        }
        let measure = spec.measure.unwrap_or(BedMeasure::Load);
        if measure == BedMeasure::Deviation && spec.target.is_none() {
            return Err(Issue::new(
                path.key("target"),
                "the deviation integral d23 needs the target load Q (N/m)",
            ));
        }
        return Ok(ProbeKind::BedIntegral {
            measure,
            target: spec.target.unwrap_or(0.0),
            connections,
            window,
        });
    }
    if spec.follow {
        let mut supports: Vec<(f64, usize)> =
            (0..cs.len()).filter(|&c| cs.items[c].layer == layer).map(|c| (cs.items[c].x, c)).collect();
        supports.sort_by(|a, b| a.0.total_cmp(&b.0));
        return Ok(ProbeKind::MovingBedForce { x0: spec.x, speed, supports });
    }
    let connection =
        cs.nearest(layer, spec.x).ok_or_else(|| Issue::new(path.key("x"), "no support near x"))?;
    Ok(ProbeKind::BedForce { connection })
}

/// A probe on the mass of group `group` (a sleeper, a ballast block) nearest to its x.
fn mass_kind(
    spec: &ProbeSpec,
    model: &StructuralModel,
    group: &str,
    path: &KeyPath,
) -> Result<ProbeKind, Issue> {
    if !matches!(spec.quantity, Quantity::Displacement | Quantity::Velocity | Quantity::Acceleration) {
        return Err(Issue::new(
            path.key("quantity"),
            "a mass has only displacement, velocity and acceleration",
        ));
    }
    if spec.follow {
        // It would stand at one mass all the same: say so rather than ignore it.
        return Err(Issue::new(
            path.key("follow"),
            format!(
                "a `{group}` probe reads one mass and cannot travel; `follow` applies to beam \
                     probes and to bed-force probes (`quantity = \"bed-force\"`, `layer = \"{group}\"`)"
            ),
        ));
    }
    let m = model
        .masses
        .iter()
        .filter(|m| m.group == group)
        .min_by(|a, b| (a.x - spec.x).abs().total_cmp(&(b.x - spec.x).abs()))
        .expect("group is not empty");
    Ok(ProbeKind::Linear { field: state_field(spec.quantity), terms: vec![(m.dof, 1.0)] })
}

/// A probe on a beam: at a fixed x (a linear combination of the element's DOFs) or moving
/// with the loads (`follow`).
fn beam_kind(
    spec: &ProbeSpec,
    model: &StructuralModel,
    speed: f64,
    path: &KeyPath,
) -> Result<ProbeKind, Issue> {
    let field = state_field(spec.quantity);
    let beam = match &spec.beam {
        Some(name) => model.beam_index(name).ok_or_else(|| {
            let mut known: Vec<_> = model.beams.iter().map(|b| b.name.as_str()).collect();
            for m in &model.masses {
                if !known.contains(&m.group.as_str()) {
                    known.push(&m.group);
                }
            }
            Issue::new(
                path.key("beam"),
                format!("no beam or mass group named `{name}`; known: {}", known.join(", ")),
            )
        })?,
        None => 0,
    };
    let b = model.beams.get(beam).ok_or_else(|| Issue::new(path.clone(), "the structure has no beam"))?;
    if spec.follow {
        if !matches!(spec.quantity, Quantity::Displacement | Quantity::Velocity | Quantity::Acceleration) {
            return Err(Issue::new(
                path.key("follow"),
                "a moving probe records displacement, velocity, acceleration or bed-force",
            ));
        }
        return Ok(ProbeKind::MovingBeam { beam, x0: spec.x, speed });
    }
    let (ei, xi) = b.locate(spec.x).ok_or_else(|| {
        Issue::new(
            path.key("x"),
            format!("x = {} m is off beam `{}` ([{}, {}] m)", spec.x, b.name, b.x0, b.x0 + b.length),
        )
    })?;
    let weights_at = |ei: usize, xi: f64| {
        let e = &b.elements[ei];
        let w = match spec.quantity {
            Quantity::Rotation => b.element.rotation_weights(xi, e.length),
            Quantity::BendingMoment => {
                b.element.moment_weights(xi, e.length).map(|m| m * b.alpha[ei].powi(4))
            }
            _ => b.element.displacement_weights(xi, e.length),
        };
        e.dofs.iter().zip(w).filter_map(|(d, w)| d.map(|d| (d, w))).collect::<Vec<_>>()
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
    Ok(ProbeKind::Linear { field, terms })
}

/// Which part of the state a probe of `quantity` reads.
fn state_field(quantity: Quantity) -> StateField {
    match quantity {
        Quantity::Velocity => StateField::Velocity,
        Quantity::Acceleration => StateField::Acceleration,
        _ => StateField::Displacement,
    }
}
