//! Envelopes along the track: the extremes over time of one quantity at every node of a beam
//! (displacement, velocity, acceleration, rotation, bending moment) or at every support of a
//! layer (the bed force), over a stretch `[from, to]` and a time window.
//!
//! What a designer reads along a bridge zone is rarely one history but the worst of each
//! point: the largest pad force at each sleeper, the deepest rail deflection, the largest
//! sagging and hogging moment along a span. A probe history at every node would cost a column
//! per node and record; an envelope keeps two numbers (and their times) per point, updated at
//! every step (not only the recorded ones, so `output.every` does not thin it), and writes one
//! row per point when the run ends.
//!
//! The same points also give *snapshots*: the whole profile (the rail's deflection line, the
//! pad forces along the zone) at chosen times, taken at the step nearest to each.

use serde::{Deserialize, Serialize};

use crate::assembly::StructuralModel;
use crate::error::{Issue, KeyPath};
use crate::probe::{CompiledProbe, ProbeKind, ProbeSpec, Quantity};

/// Most points one envelope may hold (every node of a 300 km rail at 0.3 m).
pub const MAX_ENVELOPE_POINTS: usize = 1_000_000;

/// Most values the snapshots of one envelope may hold (points × times): 80 MB.
pub const MAX_SNAPSHOT_VALUES: usize = 10_000_000;

/// An envelope as written in the scenario (`[[envelopes]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSpec {
    /// Name (rows of `envelopes.csv`, key in `summary.json`).
    pub name: String,
    /// `displacement`, `velocity`, `acceleration`, `rotation`, `bending-moment` (at every
    /// node of `beam`) or `bed-force` (at every support of `layer`).
    pub quantity: Quantity,
    /// Beam for the beam quantities (`rail`, a bridge zone's name, an explicit beam); default
    /// the first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam: Option<String>,
    /// Layer for `bed-force`: `pad`, `ballast`, `subgrade`, `bed`; default the top one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layer: Option<String>,
    /// Stretch `[from, to]`, m; default the whole beam or every support of the layer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
    /// Time window `[t_from, t_to]`, s; default the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
    /// Times, s, at which the whole profile is also kept (taken at the step nearest to each,
    /// whatever the window): `snapshots.csv`. Default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub snapshots: Vec<f64>,
}

/// An envelope compiled against an assembled structure: one probe per point.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledEnvelope {
    /// Name.
    pub(crate) name: String,
    /// Quantity.
    pub(crate) quantity: Quantity,
    /// `(x, probe)` per point, by x.
    pub(crate) points: Vec<(f64, CompiledProbe)>,
    /// Time window, s.
    pub(crate) window: [f64; 2],
    /// Snapshot times, s, in the order written.
    pub(crate) snapshots: Vec<f64>,
}

impl EnvelopeSpec {
    /// Semantic checks that need no structure.
    pub fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        crate::error::require_output_name(&mut v, path.key("name"), &self.name, "envelope name");
        if !matches!(
            self.quantity,
            Quantity::Displacement
                | Quantity::Velocity
                | Quantity::Acceleration
                | Quantity::Rotation
                | Quantity::BendingMoment
                | Quantity::BedForce
        ) {
            v.push(Issue::new(
                path.key("quantity"),
                "an envelope reads displacement, velocity, acceleration, rotation, bending-moment or bed-force",
            ));
        }
        for (k, &t) in self.snapshots.iter().enumerate() {
            if !(t.is_finite() && t >= 0.0) {
                v.push(Issue::new(
                    path.key("snapshots").index(k),
                    format!("a snapshot time must be ≥ 0 s, found {t}"),
                ));
            }
            if self.snapshots[..k].contains(&t) {
                v.push(Issue::new(
                    path.key("snapshots").index(k),
                    format!("snapshot time {t} s given twice"),
                ));
            }
        }
        for (key, r) in [("range", self.range), ("window", self.window)] {
            if let Some([a, b]) = r
                && !(a.is_finite() && b.is_finite() && a < b)
            {
                v.push(Issue::new(
                    path.key(key),
                    format!("must be an increasing [from, to], found [{a}, {b}]"),
                ));
            }
        }
        v
    }
}

impl CompiledEnvelope {
    /// Compiles `spec`; `path` points at its table.
    pub fn compile(spec: &EnvelopeSpec, model: &StructuralModel, path: &KeyPath) -> Result<Self, Issue> {
        let [from, to] = spec.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        let inside = |x: f64| x >= from - 1e-9 && x <= to + 1e-9;
        let probe = |x: f64| ProbeSpec {
            x,
            beam: spec.beam.clone(),
            layer: spec.layer.clone(),
            ..ProbeSpec::new(spec.name.clone(), spec.quantity)
        };
        let mut points = Vec::new();
        if spec.quantity == Quantity::BedForce {
            // Which layer, as a bed-force probe names it; then every support of it in range.
            let first = CompiledProbe::compile(&probe(0.0), model, 0.0, path)?;
            let ProbeKind::BedForce { connection } = first.kind else {
                unreachable!("a bed-force probe compiles to a support")
            };
            let cs = &model.connections;
            let layer = cs.items[connection].layer;
            let mut supports: Vec<(f64, usize)> = (0..cs.len())
                .filter(|&c| cs.items[c].layer == layer && inside(cs.items[c].x))
                .map(|c| (cs.items[c].x, c))
                .collect();
            supports.sort_by(|a, b| a.0.total_cmp(&b.0));
            bound(supports.len(), path)?;
            for (x, c) in supports {
                points.push((
                    x,
                    CompiledProbe { kind: ProbeKind::BedForce { connection: c }, ..first.clone() },
                ));
            }
        } else {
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
            let b =
                model.beams.get(beam).ok_or_else(|| Issue::new(path.clone(), "the structure has no beam"))?;
            let nodes: Vec<f64> = std::iter::once(b.x0)
                .chain(b.elements.iter().scan(b.x0, |x, e| {
                    *x += e.length;
                    Some(*x)
                }))
                .filter(|&x| inside(x))
                .collect();
            bound(nodes.len(), path)?;
            for x in nodes {
                points.push((x, CompiledProbe::compile(&probe(x.min(b.x0 + b.length)), model, 0.0, path)?));
            }
        }
        if points.is_empty() {
            return Err(Issue::new(
                path.key("range"),
                format!(
                    "no {} in [{from}, {to}] m",
                    if spec.quantity == Quantity::BedForce { "support" } else { "node" }
                ),
            ));
        }
        if points.len().saturating_mul(spec.snapshots.len()) > MAX_SNAPSHOT_VALUES {
            return Err(Issue::new(
                path.key("snapshots"),
                format!(
                    "{} snapshots of {} points would hold more than {MAX_SNAPSHOT_VALUES} values: narrow `range` \
                     or take fewer",
                    spec.snapshots.len(),
                    points.len()
                ),
            ));
        }
        Ok(Self {
            name: spec.name.clone(),
            quantity: spec.quantity,
            points,
            window: spec.window.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
            snapshots: spec.snapshots.clone(),
        })
    }

    /// The envelope's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its snapshot times, s.
    pub fn snapshot_times(&self) -> &[f64] {
        &self.snapshots
    }
}

fn bound(n: usize, path: &KeyPath) -> Result<(), Issue> {
    if n > MAX_ENVELOPE_POINTS {
        return Err(Issue::new(
            path.key("range"),
            format!("the envelope would hold {n} points (at most {MAX_ENVELOPE_POINTS}): narrow `range`"),
        ));
    }
    Ok(())
}

/// An envelope after a run: per point, the extremes over the window and when they occurred.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Envelope {
    /// Name.
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
    /// x of each point, m.
    pub x: Vec<f64>,
    /// Largest value at each point.
    pub max: Vec<f64>,
    /// Time of `max`, s.
    pub t_max: Vec<f64>,
    /// Smallest value at each point.
    pub min: Vec<f64>,
    /// Time of `min`, s.
    pub t_min: Vec<f64>,
    /// The profiles taken at the requested times, in the order requested.
    pub snapshots: Vec<Snapshot>,
}

/// The value at every point of an envelope at one time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Snapshot {
    /// The time asked for, s.
    pub requested: f64,
    /// The time of the step taken (the nearest to `requested`), s.
    pub time: f64,
    /// The value at each point (`Envelope::x`).
    pub values: Vec<f64>,
}

/// Updates envelopes at every step, without allocating.
#[derive(Debug, Clone)]
pub struct EnvelopeRecorder {
    compiled: Vec<CompiledEnvelope>,
    out: Vec<Envelope>,
    /// Half the time step: a snapshot is taken at the first step within it of its time.
    half_step: f64,
}

impl EnvelopeRecorder {
    /// A recorder for `compiled` on a run of time step `dt` (s).
    pub fn new(compiled: Vec<CompiledEnvelope>, dt: f64) -> Self {
        let out = compiled
            .iter()
            .map(|e| {
                let n = e.points.len();
                Envelope {
                    name: e.name.clone(),
                    unit: e.quantity.unit(),
                    x: e.points.iter().map(|p| p.0).collect(),
                    max: vec![f64::NEG_INFINITY; n],
                    t_max: vec![f64::NAN; n],
                    min: vec![f64::INFINITY; n],
                    t_min: vec![f64::NAN; n],
                    // Filled at their steps; allocated now so the step loop does not.
                    snapshots: e
                        .snapshots
                        .iter()
                        .map(|&t| Snapshot { requested: t, time: f64::NAN, values: Vec::with_capacity(n) })
                        .collect(),
                }
            })
            .collect();
        Self { compiled, out, half_step: 0.5 * dt }
    }

    /// `true` without envelopes (nothing to do per step).
    pub fn is_empty(&self) -> bool {
        self.compiled.is_empty()
    }

    /// Takes the state at time `t` into every envelope whose window holds `t`.
    pub fn record(&mut self, structure: &StructuralModel, t: f64, u: &[f64], v: &[f64], a: &[f64]) {
        for (e, out) in self.compiled.iter().zip(&mut self.out) {
            for snap in &mut out.snapshots {
                // The first step within half a step of the time is the nearest one.
                if snap.values.is_empty() && t >= snap.requested - self.half_step {
                    snap.time = t;
                    snap.values.extend(e.points.iter().map(|(_, p)| p.evaluate(structure, t, u, v, a)));
                }
            }
            if t < e.window[0] || t > e.window[1] {
                continue;
            }
            for (k, (_, p)) in e.points.iter().enumerate() {
                let value = p.evaluate(structure, t, u, v, a);
                if value > out.max[k] {
                    (out.max[k], out.t_max[k]) = (value, t);
                }
                if value < out.min[k] {
                    (out.min[k], out.t_min[k]) = (value, t);
                }
            }
        }
    }

    /// The envelopes.
    pub fn into_envelopes(self) -> Vec<Envelope> {
        self.out
    }
}
