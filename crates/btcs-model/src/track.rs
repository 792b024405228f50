//! The layered track over its zones: rail → pads → sleepers → ballast → subgrade on the
//! embankment, or → the bridge deck on a bridge; generated into beams, point masses and
//! connections for the assembly.
//!
//! Two rail-bed formulations:
//!
//! * **discrete** — supports at the sleeper positions (spacing δ(x)), the rail meshed so that
//!   each sleeper sits on a node; each rail seat is a chain of layers with masses between:
//!   rail –pad– sleeper [–ballast– ballast block] [–subgrade–] base, optional shear springs
//!   between neighbouring ballast blocks;
//! * **continuous** — the reference paper's (Poliakov) eq. (1): the rail on a distributed bed whose reaction
//!   per metre is the per-support `bed` law divided by δ(x), integrated at four Gauss points
//!   per rail element, acting on `w_base − w_rail`; the rail carries the extra track mass
//!   `sleeper_mass / δ(x)` per metre.
//!
//! The base is fixed ground off the bridge and the deck beam at the same x on a bridge.
//! γ(x) multiplies the stiffness of one layer (`gamma_layer`), α(x) scales the deck sections.
//! Equations and parameters: `docs/track.md`.

use serde::{Deserialize, Serialize};

use crate::assembly::{Attach, ConnectionSpec, StructureInput};
use crate::beam::{BeamSpec, Damping, EndCondition};
use crate::connection::{ConnectionItem, layer};
use crate::controls::{Control, ControlsSpec};
use crate::element::{BeamElement, GAUSS_4};
use crate::error::{Issue, KeyPath, require_mesh_size, require_non_negative, require_positive};
use crate::foundation::{FoundationLaw, KelvinVoigt};

/// Rail-bed formulation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum BedFormulation {
    /// Supports at sleeper positions, with sleeper and ballast masses.
    #[default]
    Discrete,
    /// Distributed bed under the rail (reference paper, eq. 1).
    Continuous,
}

/// Shear coupling between neighbouring ballast blocks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShearCoupling {
    /// Shear stiffness between neighbouring blocks, N/m.
    #[schemars(extend("minimum" = 0))]
    pub stiffness: f64,
    /// Shear damping, N·s/m.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub damping: f64,
}

/// The track: one rail (per-rail values: half of a sleeper, one rail seat) over all zones.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// `discrete` (default) or `continuous`.
    #[serde(default)]
    pub formulation: BedFormulation,
    /// Rail section and formulation (e.g. CHN60: E = 2.059e11 Pa, I = 3.217e-5 m⁴, 60.64 kg/m).
    pub rail: Box<dyn BeamElement>,
    /// Largest rail element, m (default 0.3; discrete beds also put a node at every sleeper).
    #[serde(default = "default_rail_element")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub rail_element_length: f64,
    /// Nominal sleeper spacing δ₀, m (default 0.6); δ(x) in `[controls.delta]` overrides it.
    #[serde(default = "default_spacing")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub sleeper_spacing: f64,
    /// Sleeper mass per rail seat (half a sleeper), kg.
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub sleeper_mass: f64,
    /// Rail pad and fastening, per rail seat (discrete formulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pad: Option<Box<dyn FoundationLaw>>,
    /// Ballast layer under the sleeper, per rail seat (discrete).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast: Option<Box<dyn FoundationLaw>>,
    /// Vibrating ballast mass per rail seat, kg (discrete, with `ballast`).
    #[serde(default)]
    #[schemars(extend("minimum" = 0))]
    pub ballast_mass: f64,
    /// Shear coupling between neighbouring ballast blocks (discrete, optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast_shear: Option<ShearCoupling>,
    /// Subgrade (or ballast–deck contact on a bridge) under the ballast, per rail seat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgrade: Option<Box<dyn FoundationLaw>>,
    /// The whole rail bed as one law per support (continuous formulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bed: Option<Box<dyn FoundationLaw>>,
    /// Layer whose stiffness γ(x) multiplies: `pad`, `ballast`, `subgrade` or `bed`
    /// (default `pad` for discrete, `bed` for continuous beds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_layer: Option<String>,
    /// Rail end conditions at x = 0 and at the end of the last zone; default `free`.
    #[serde(default = "free")]
    pub rail_ends: EndCondition,
}

fn default_rail_element() -> f64 {
    0.3
}
fn default_spacing() -> f64 {
    0.6
}
fn free() -> EndCondition {
    EndCondition::Free
}

/// Deck material, for the damping of EN 1991-2 Table 6.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum DeckMaterial {
    /// Prestressed concrete: ζ = 1.0 + 0.07(20 − L) % for L < 20 m, else 1.0 %.
    PrestressedConcrete,
    /// Reinforced concrete: ζ = 1.5 + 0.07(20 − L) % for L < 20 m, else 1.5 %.
    ReinforcedConcrete,
    /// Steel or composite: ζ = 0.5 + 0.125(20 − L) % for L < 20 m, else 0.5 %.
    SteelComposite,
}

impl DeckMaterial {
    /// Lower-bound damping ratio of EN 1991-2 Table 6.6 for span `l` (m).
    pub fn en1991_damping(self, l: f64) -> f64 {
        let short = (20.0 - l).max(0.0);
        0.01 * match self {
            DeckMaterial::PrestressedConcrete => 1.0 + 0.07 * short,
            DeckMaterial::ReinforcedConcrete => 1.5 + 0.07 * short,
            DeckMaterial::SteelComposite => 0.5 + 0.125 * short,
        }
    }
}

/// A bridge zone's deck.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BridgeSpec {
    /// Span lengths, m; the zone's length is their sum.
    pub spans: Vec<f64>,
    /// `false` (default): simply supported spans in a row; `true`: continuous deck.
    #[serde(default)]
    pub continuous: bool,
    /// Deck section per track (EI and mass per rail: half the deck of a single-track bridge).
    pub element: Box<dyn BeamElement>,
    /// Deck element length, m (default: the rail element length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub element_length: Option<f64>,
    /// Damping given directly (ratio or Rayleigh coefficients).
    #[serde(default, skip_serializing_if = "Damping::is_none")]
    pub damping: Damping,
    /// Or the material, for the EN 1991-2 Table 6.6 ratio of the first span (matched at
    /// modes 1 and 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<DeckMaterial>,
}

/// A zone of the track, from left to right: embankment, transition or bridge.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ZoneSpec {
    /// Name (the deck beam of a bridge zone takes it; probes refer to it).
    pub name: String,
    /// Length, m (a bridge zone's is the sum of its spans and may be omitted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// The deck, for a bridge zone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bridge: Option<BridgeSpec>,
}

impl ZoneSpec {
    /// Length, m.
    pub fn zone_length(&self) -> f64 {
        match (&self.bridge, self.length) {
            (Some(b), _) => b.spans.iter().sum(),
            (None, Some(l)) => l,
            (None, None) => 0.0,
        }
    }
}

/// Zone extents `(name, x_start, x_end)` from left to right, starting at x = 0.
pub fn zone_extents(zones: &[ZoneSpec]) -> Vec<(String, f64, f64)> {
    let mut x = 0.0;
    zones
        .iter()
        .map(|z| {
            let a = x;
            x += z.zone_length();
            (z.name.clone(), a, x)
        })
        .collect()
}

impl TrackSpec {
    /// Semantic checks of the track, its zones and controls.
    pub fn validate(&self, zones: &[ZoneSpec], controls: &ControlsSpec) -> Vec<Issue> {
        let root = KeyPath::root();
        let t = root.key("track");
        let mut v = Vec::new();
        v.extend(self.rail.validate(&t.key("rail")));
        // Zone lengths (a bridge's from its spans) bound the rail and sleeper counts.
        let length: f64 = zones
            .iter()
            .map(|z| z.length.unwrap_or(0.0) + z.bridge.as_ref().map_or(0.0, |b| b.spans.iter().sum::<f64>()))
            .sum();
        require_mesh_size(
            &mut v,
            t.key("rail_element_length"),
            length,
            self.rail_element_length,
            "rail mesh",
        );
        require_mesh_size(&mut v, t.key("sleeper_spacing"), length, self.sleeper_spacing, "sleepers");
        require_non_negative(&mut v, t.key("sleeper_mass"), self.sleeper_mass, "sleeper mass (kg)");
        require_non_negative(&mut v, t.key("ballast_mass"), self.ballast_mass, "ballast mass (kg)");
        for (k, law) in [
            (layer::PAD, &self.pad),
            (layer::BALLAST, &self.ballast),
            (layer::SUBGRADE, &self.subgrade),
            (layer::BED, &self.bed),
        ] {
            if let Some(l) = law {
                v.extend(l.validate(&t.key(k)));
            }
        }
        match self.formulation {
            BedFormulation::Discrete => {
                if self.pad.is_none() {
                    v.push(Issue::new(t.clone(), "a discrete bed needs `pad` (the rail seat law)"));
                }
                let below_sleeper = self.ballast.is_some() || self.subgrade.is_some();
                if below_sleeper && self.sleeper_mass <= 0.0 {
                    v.push(Issue::new(
                        t.key("sleeper_mass"),
                        "a sleeper over ballast or subgrade needs a mass > 0 kg",
                    ));
                }
                if !below_sleeper && self.sleeper_mass > 0.0 {
                    v.push(Issue::new(
                        t.key("sleeper_mass"),
                        "with a pad alone the rail rests on discrete springs to the base, and there is no \
                         sleeper to carry this mass: add `ballast` or `subgrade` under it, or drop the mass",
                    ));
                }
                if self.ballast.is_some() && self.ballast_mass <= 0.0 && self.subgrade.is_some() {
                    v.push(Issue::new(
                        t.key("ballast_mass"),
                        "a ballast layer over a subgrade needs a ballast mass > 0 kg",
                    ));
                }
                if self.bed.is_some() {
                    v.push(Issue::new(
                        t.key("bed"),
                        "`bed` belongs to the continuous formulation; use pad/ballast/subgrade",
                    ));
                }
            }
            BedFormulation::Continuous => {
                if self.bed.is_none() {
                    v.push(Issue::new(
                        t.clone(),
                        "a continuous bed needs `bed` (the law of one support, smeared over δ(x))",
                    ));
                }
            }
        }
        if let Some(l) = &self.gamma_layer
            && !layer::ALL.contains(&l.as_str())
        {
            v.push(Issue::new(
                t.key("gamma_layer"),
                format!("unknown layer `{l}`; expected pad, ballast, subgrade or bed"),
            ));
        }
        if zones.is_empty() {
            v.push(Issue::new(root.key("zones"), "a track needs at least one zone"));
        }
        for (i, z) in zones.iter().enumerate() {
            let p = root.key("zones").index(i);
            match (&z.bridge, z.length) {
                (None, None) => v.push(Issue::new(p.clone(), "a zone needs `length` (m) or a `bridge`")),
                (None, Some(l)) => require_positive(&mut v, p.key("length"), l, "zone length"),
                (Some(b), len) => {
                    let bp = p.key("bridge");
                    if b.spans.is_empty() {
                        v.push(Issue::new(bp.key("spans"), "a bridge needs at least one span"));
                    }
                    for (j, &s) in b.spans.iter().enumerate() {
                        require_positive(&mut v, bp.key("spans").index(j), s, "span length");
                    }
                    if let Some(l) = len
                        && (l - z.zone_length()).abs() > 1e-9 * l.max(1.0)
                    {
                        v.push(Issue::new(
                            p.key("length"),
                            format!("length {l} m differs from the sum of the spans {} m", z.zone_length()),
                        ));
                    }
                    v.extend(b.element.validate(&bp.key("element")));
                    if b.material.is_some() && !b.damping.is_none() {
                        v.push(Issue::new(
                            bp.key("material"),
                            "give either `damping` or `material`, not both",
                        ));
                    }
                }
            }
            if zones[..i].iter().any(|o| o.name == z.name) {
                v.push(Issue::new(p.key("name"), format!("duplicate zone name `{}`", z.name)));
            }
        }
        v.extend(controls.validate(&root.key("controls")));
        v.extend(controls.validate_zones(&root.key("controls"), &zone_extents(zones)));
        v
    }

    /// The layer whose stiffness γ(x) multiplies: `gamma_layer`, or the top layer by default
    /// (`pad` on a discrete bed, `bed` on a continuous one).
    pub fn gamma_layer_name(&self) -> &str {
        self.gamma_layer.as_deref().unwrap_or(match self.formulation {
            BedFormulation::Discrete => layer::PAD,
            BedFormulation::Continuous => layer::BED,
        })
    }

    /// Sleeper positions over `[0, length]` for the spacing δ(x).
    pub fn sleeper_positions(&self, length: f64, delta: &Control) -> Vec<f64> {
        let mut xs = Vec::new();
        let mut x = 0.5 * delta.at(0.0);
        while x < length {
            xs.push(x);
            let d = delta.at(x).max(1e-3);
            x += d;
        }
        xs
    }

    /// Generates the rail, the decks, the masses and the connections into `input` (the rail
    /// first, then one deck beam per bridge zone).
    pub fn generate(&self, zones: &[ZoneSpec], controls: &ControlsSpec, input: &mut StructureInput) {
        let extents = zone_extents(zones);
        let controls = &controls.resolved(&extents);
        let length = extents.last().map_or(0.0, |e| e.2);
        let delta = controls.delta.clone().unwrap_or_else(|| Control::constant(self.sleeper_spacing));
        let gamma = controls.gamma.clone().unwrap_or_else(|| Control::constant(1.0));
        let gamma_layer = self.gamma_layer_name().to_string();
        let sleepers = match self.formulation {
            BedFormulation::Discrete => self.sleeper_positions(length, &delta),
            BedFormulation::Continuous => Vec::new(),
        };
        let rail = input.beams.len();
        input.beams.push(self.rail_beam(length, &sleepers));
        let decks = self.deck_beams(zones, &extents, controls, input);
        match self.formulation {
            BedFormulation::Discrete => {
                self.discrete_bed(rail, &sleepers, &gamma, &gamma_layer, &decks, input)
            }
            BedFormulation::Continuous => {
                self.continuous_bed(rail, length, &delta, &gamma, &gamma_layer, &decks, input)
            }
        }
    }

    /// The rail: one beam over the whole track, with nodes at the sleepers.
    fn rail_beam(&self, length: f64, sleepers: &[f64]) -> BeamSpec {
        BeamSpec {
            name: "rail".into(),
            x0: 0.0,
            spans: None,
            length: Some(length),
            element_length: self.rail_element_length,
            left_end: self.rail_ends,
            right_end: self.rail_ends,
            continuous: true,
            springs: vec![],
            damping: Damping::default(),
            element: self.rail.clone(),
            extra_nodes: sleepers.to_vec(),
            section_scale: None,
        }
    }

    /// One deck beam per bridge zone; returns `(beam, from, to)` of each.
    fn deck_beams(
        &self,
        zones: &[ZoneSpec],
        extents: &[(String, f64, f64)],
        controls: &ControlsSpec,
        input: &mut StructureInput,
    ) -> Vec<(usize, f64, f64)> {
        let mut decks: Vec<(usize, f64, f64)> = Vec::new();
        for (z, (name, a, b)) in zones.iter().zip(extents) {
            let Some(br) = &z.bridge else { continue };
            let damping = match br.material {
                Some(m) => Damping { ratio: Some(m.en1991_damping(br.spans[0])), ..Damping::default() },
                None => br.damping.clone(),
            };
            decks.push((input.beams.len(), *a, *b));
            input.beams.push(BeamSpec {
                name: name.clone(),
                x0: *a,
                spans: Some(br.spans.clone()),
                length: None,
                element_length: br.element_length.unwrap_or(self.rail_element_length),
                left_end: EndCondition::Pinned,
                right_end: EndCondition::Pinned,
                continuous: br.continuous,
                springs: vec![],
                damping,
                element: br.element.clone(),
                extra_nodes: vec![],
                section_scale: controls.alpha.clone(),
            });
        }
        decks
    }

    /// The discrete bed: under each sleeper the chain pad → sleeper → ballast → ballast block →
    /// subgrade → base (the layers the track has), with ballast shear between neighbouring
    /// blocks; γ(x) scales the stiffness of `gamma_layer`.
    fn discrete_bed(
        &self,
        rail: usize,
        sleepers: &[f64],
        gamma: &Control,
        gamma_layer: &str,
        decks: &[(usize, f64, f64)],
        input: &mut StructureInput,
    ) {
        let chain: Vec<(&str, &Box<dyn FoundationLaw>, f64)> = [
            (layer::PAD, self.pad.as_ref(), self.sleeper_mass),
            (layer::BALLAST, self.ballast.as_ref(), self.ballast_mass),
            (layer::SUBGRADE, self.subgrade.as_ref(), 0.0),
        ]
        .into_iter()
        .filter_map(|(n, l, m)| l.map(|l| (n, l, m)))
        .collect();
        let ids: Vec<(usize, usize)> =
            chain.iter().map(|(n, l, _)| (layer_id(n, input), add_law(l.as_ref(), input))).collect();
        let mut previous_blocks: Option<usize> = None;
        let shear_ids = self.ballast_shear.as_ref().map(|sh| {
            let kv: Box<dyn FoundationLaw> =
                Box::new(KelvinVoigt { stiffness: sh.stiffness.max(f64::MIN_POSITIVE), damping: sh.damping });
            (layer_id("ballast-shear", input), add_law(kv.as_ref(), input))
        });
        // Each sleeper stands for half the distance to each neighbour (its bay).
        let bay = |i: usize| {
            let left = if i > 0 {
                sleepers[i] - sleepers[i - 1]
            } else {
                sleepers.get(1).map_or(0.0, |x| x - sleepers[0])
            };
            let right = sleepers.get(i + 1).map_or(left, |x| x - sleepers[i]);
            0.5 * (left + right)
        };
        for (si, &x) in sleepers.iter().enumerate() {
            let length = bay(si);
            let mut upper = Attach::Beam { beam: rail, x };
            for (k, ((name, _, _), &(layer_id, law_id))) in chain.iter().zip(&ids).enumerate() {
                let last = k + 1 == chain.len();
                // The mass below this layer: the sleeper under the pad, the ballast block
                // under the ballast layer; the base under the last layer.
                let lower = if last {
                    base_at(decks, x)
                } else {
                    let (group, m) =
                        if k == 0 { ("sleeper", self.sleeper_mass) } else { ("ballast", self.ballast_mass) };
                    input.masses.push((group.to_string(), x, m));
                    Attach::Mass(input.masses.len() - 1)
                };
                let g = if *name == gamma_layer { gamma.at(x) } else { 1.0 };
                let item = ConnectionItem { law: law_id, gamma: g, weight: 1.0, layer: layer_id, x, length };
                input.connections.push(ConnectionSpec { upper, lower, item });
                if let (Some((sl, sh)), Attach::Mass(mi)) = (shear_ids, lower)
                    && k == 1
                {
                    if let Some(prev) = previous_blocks {
                        input.connections.push(ConnectionSpec {
                            upper: Attach::Mass(prev),
                            lower: Attach::Mass(mi),
                            item: ConnectionItem { law: sh, gamma: 1.0, weight: 1.0, layer: sl, x, length },
                        });
                    }
                    previous_blocks = Some(mi);
                }
                upper = lower;
            }
        }
    }

    /// The continuous bed: Winkler springs along the rail at 4 Gauss points per rail
    /// element, each standing for its share of the sleeper spacing δ(x), with the sleepers'
    /// mass smeared onto the rail.
    #[allow(clippy::too_many_arguments)]
    fn continuous_bed(
        &self,
        rail: usize,
        length: f64,
        delta: &Control,
        gamma: &Control,
        gamma_layer: &str,
        decks: &[(usize, f64, f64)],
        input: &mut StructureInput,
    ) {
        let Some(bed) = &self.bed else { return };
        let (layer_id, law_id) = (layer_id(layer::BED, input), add_law(bed.as_ref(), input));
        // 4-point Gauss–Legendre on each rail element: exact for the cubic × cubic
        // products of a linear bed on Hermite elements.
        let rail_nodes = mesh_positions(length, self.rail_element_length);
        for w in rail_nodes.windows(2) {
            let le = w[1] - w[0];
            for &(xi, wg) in &GAUSS_4 {
                let x = w[0] + xi * le;
                let d = delta.at(x);
                let g = if gamma_layer == layer::BED { gamma.at(x) } else { 1.0 };
                let item = ConnectionItem {
                    law: law_id,
                    gamma: g,
                    weight: wg * le / d,
                    layer: layer_id,
                    x,
                    length: wg * le,
                };
                input.connections.push(ConnectionSpec {
                    upper: Attach::Beam { beam: rail, x },
                    lower: base_at(decks, x),
                    item,
                });
                if self.sleeper_mass > 0.0 {
                    input.inertias.push((Attach::Beam { beam: rail, x }, wg * le * self.sleeper_mass / d));
                }
            }
        }
    }
}

/// Where the lowest layer at x rests: the deck of the bridge zone holding x, else the ground.
fn base_at(decks: &[(usize, f64, f64)], x: f64) -> Attach {
    decks
        .iter()
        .find(|&&(_, a, b)| x >= a && x <= b)
        .map_or(Attach::Ground, |&(beam, _, _)| Attach::Beam { beam, x })
}

/// The index of layer `name`, added when new.
fn layer_id(name: &str, input: &mut StructureInput) -> usize {
    match input.layers.iter().position(|l| l == name) {
        Some(i) => i,
        None => {
            input.layers.push(name.to_string());
            input.layers.len() - 1
        }
    }
}

/// Adds a copy of `law` to the input's laws; returns its index.
fn add_law(law: &(dyn FoundationLaw + 'static), input: &mut StructureInput) -> usize {
    input.laws.push(dyn_clone::clone_box(law));
    input.laws.len() - 1
}

/// Node positions of a uniform mesh of `[0, length]` with elements ≤ `le`, as the assembly
/// meshes a beam without extra nodes (a continuous bed puts none on the rail).
fn mesh_positions(length: f64, le: f64) -> Vec<f64> {
    let n = (length / le - 1e-9).ceil().max(1.0) as usize;
    (0..=n).map(|k| length * k as f64 / n as f64).collect()
}
