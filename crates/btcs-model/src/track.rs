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
use crate::error::{Issue, KeyPath, require_mesh_size, require_positive};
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
    /// Mass of one rail pad, kg (default 0: massless pads), distributed by
    /// `pad_mass_matrix` over the rail and the sleeper.
    #[serde(default, skip_serializing_if = "is_zero")]
    #[schemars(extend("minimum" = 0))]
    pub pad_mass: f64,
    /// How a pad's mass is distributed: `consistent` (default; the two-node bar's
    /// `m/6 [[2, 1], [1, 2]]`) or `lumped` (half at each end).
    #[serde(default, skip_serializing_if = "is_default")]
    pub pad_mass_matrix: crate::layer_stack::PadMassMatrix,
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
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}
fn is_default<T: Default + PartialEq>(x: &T) -> bool {
    *x == T::default()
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
    /// This zone's own layers under the rail (every key of the `[track]` stack: `pad`,
    /// `pad_mass`, `sleeper_mass`, `ballast`, `ballast_mass`, `ballast_shear`, `subgrade`,
    /// `bed`, and on a bridge `deck_mass`), in place of the track's; default the track's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layers: Option<crate::layer_stack::LayerStack>,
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
        v.extend(self.stack().validate(&t, self.formulation, false));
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
            if let Some(l) = &z.layers {
                v.extend(l.validate(&p.key("layers"), self.formulation, z.bridge.is_some()));
            }
            if zones[..i].iter().any(|o| o.name == z.name) {
                v.push(Issue::new(p.key("name"), format!("duplicate zone name `{}`", z.name)));
            }
        }
        v.extend(controls.validate(&root.key("controls")));
        v.extend(controls.validate_zones(&root.key("controls"), &zone_extents(zones)));
        v
    }

    /// The track's own stack of layers (what every zone without `layers` has).
    pub fn stack(&self) -> crate::layer_stack::LayerStack {
        crate::layer_stack::LayerStack {
            pad: self.pad.clone(),
            pad_mass: self.pad_mass,
            sleeper_mass: self.sleeper_mass,
            ballast: self.ballast.clone(),
            ballast_mass: self.ballast_mass,
            ballast_shear: self.ballast_shear.clone(),
            subgrade: self.subgrade.clone(),
            bed: self.bed.clone(),
            deck_mass: 0.0,
        }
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
        let stacks = Stacks::new(self, zones, &extents);
        let bed = Bed { rail, gamma: &gamma, gamma_layer: &gamma_layer, decks: &decks, stacks: &stacks };
        match self.formulation {
            BedFormulation::Discrete => self.discrete_bed(&bed, &sleepers, input),
            BedFormulation::Continuous => self.continuous_bed(&bed, length, &delta, input),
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
    /// subgrade → base of its zone's stack (the layers it has), with ballast shear between
    /// neighbouring blocks and the pads' and decks' extra masses; γ(x) scales the stiffness
    /// of `gamma_layer`.
    fn discrete_bed(&self, bed: &Bed, sleepers: &[f64], input: &mut StructureInput) {
        let Bed { rail, gamma, gamma_layer, decks, stacks } = *bed;
        // Laws and layer names per stack, the track's own first (in the order they were
        // always added: a track without zone stacks assembles exactly as before them).
        let chains: Vec<Vec<(&str, usize, usize, f64)>> = stacks
            .stacks
            .iter()
            .map(|st| {
                st.chain()
                    .into_iter()
                    .map(|(n, law, m)| (n, layer_id(n, input), add_law(law, input), m))
                    .collect()
            })
            .collect();
        let shear_ids: Vec<Option<(usize, usize)>> = stacks
            .stacks
            .iter()
            .map(|st| {
                st.ballast_shear.as_ref().map(|sh| {
                    let kv: Box<dyn FoundationLaw> = Box::new(KelvinVoigt {
                        stiffness: sh.stiffness.max(f64::MIN_POSITIVE),
                        damping: sh.damping,
                    });
                    (layer_id("ballast-shear", input), add_law(kv.as_ref(), input))
                })
            })
            .collect();
        let mut previous_block: Option<usize> = None;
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
            let which = stacks.at(x);
            let (stack, chain) = (&stacks.stacks[which], &chains[which]);
            let mut upper = Attach::Beam { beam: rail, x };
            let mut block = None;
            for (k, &(name, layer_id, law_id, _)) in chain.iter().enumerate() {
                let last = k + 1 == chain.len();
                // The mass below this layer: the sleeper under the pad, the ballast block
                // under the ballast layer; the base under the last layer.
                let lower = if last {
                    base_at(decks, x)
                } else {
                    let (group, m) = if k == 0 {
                        ("sleeper", stack.sleeper_mass)
                    } else {
                        ("ballast", stack.ballast_mass)
                    };
                    input.masses.push((group.to_string(), x, m));
                    Attach::Mass(input.masses.len() - 1)
                };
                let g = if name == gamma_layer { gamma.at(x) } else { 1.0 };
                let item = ConnectionItem { law: law_id, gamma: g, weight: 1.0, layer: layer_id, x, length };
                input.connections.push(ConnectionSpec { upper, lower, item });
                if name == layer::PAD && stack.pad_mass > 0.0 {
                    self.pad_inertia(upper, lower, stack.pad_mass, input);
                }
                if let (1, Attach::Mass(mi)) = (k, lower) {
                    block = Some(mi);
                    // Ballast shear to the previous block, when both sleepers have one.
                    if let (Some((sl, sh)), Some(prev)) = (shear_ids[which], previous_block) {
                        input.connections.push(ConnectionSpec {
                            upper: Attach::Mass(prev),
                            lower: Attach::Mass(mi),
                            item: ConnectionItem { law: sh, gamma: 1.0, weight: 1.0, layer: sl, x, length },
                        });
                    }
                }
                upper = lower;
            }
            previous_block = block;
            if stack.deck_mass > 0.0 {
                input.inertias.push((base_at(decks, x), stack.deck_mass));
            }
        }
    }

    /// A pad's mass between the rail point `upper` and the body `lower` under it (the
    /// sleeper; the base when the pad is the only layer: fixed ground keeps none of it).
    fn pad_inertia(&self, upper: Attach, lower: Attach, m: f64, input: &mut StructureInput) {
        use crate::layer_stack::PadMassMatrix;
        match self.pad_mass_matrix {
            PadMassMatrix::Lumped => {
                input.inertias.push((upper, 0.5 * m));
                input.inertias.push((lower, 0.5 * m));
            }
            PadMassMatrix::Consistent => {
                // m/6 [[2, 1], [1, 2]] = m/3 on each end and m/6 coupling them.
                input.inertias.push((upper, m / 3.0));
                input.inertias.push((lower, m / 3.0));
                input.mass_links.push((upper, lower, m / 6.0));
            }
        }
    }

    /// The continuous bed: Winkler springs along the rail at 4 Gauss points per rail
    /// element, each standing for its share of the sleeper spacing δ(x), with the sleepers'
    /// mass smeared onto the rail; each point takes the `bed` and `sleeper_mass` of its
    /// zone's stack.
    fn continuous_bed(&self, bed: &Bed, length: f64, delta: &Control, input: &mut StructureInput) {
        let Bed { rail, gamma, gamma_layer, decks, stacks } = *bed;
        let laws: Vec<Option<(usize, usize)>> = stacks
            .stacks
            .iter()
            .map(|st| st.bed.as_ref().map(|bed| (layer_id(layer::BED, input), add_law(bed.as_ref(), input))))
            .collect();
        // 4-point Gauss–Legendre on each rail element: exact for the cubic × cubic
        // products of a linear bed on Hermite elements.
        let rail_nodes = mesh_positions(length, self.rail_element_length);
        for w in rail_nodes.windows(2) {
            let le = w[1] - w[0];
            for &(xi, wg) in &GAUSS_4 {
                let x = w[0] + xi * le;
                let which = stacks.at(x);
                let Some((layer_id, law_id)) = laws[which] else { continue };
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
                let sleeper_mass = stacks.stacks[which].sleeper_mass;
                if sleeper_mass > 0.0 {
                    input.inertias.push((Attach::Beam { beam: rail, x }, wg * le * sleeper_mass / d));
                }
                let deck_mass = stacks.stacks[which].deck_mass;
                if deck_mass > 0.0 {
                    input.inertias.push((base_at(decks, x), wg * le * deck_mass / d));
                }
            }
        }
    }
}

/// What both bed generators share: the rail, γ(x) and the layer it multiplies, the decks
/// `(beam, from, to)` and the layer stacks.
#[derive(Clone, Copy)]
struct Bed<'a> {
    rail: usize,
    gamma: &'a Control,
    gamma_layer: &'a str,
    decks: &'a [(usize, f64, f64)],
    stacks: &'a Stacks,
}

/// The layer stacks of a track — its own first, then each zone's that has `layers` — and
/// which one holds at each x.
struct Stacks {
    stacks: Vec<crate::layer_stack::LayerStack>,
    /// `(from, to, stack)` of the zones with their own layers, left to right.
    zones: Vec<(f64, f64, usize)>,
    /// The end of the track, m (a support there belongs to the last zone).
    end: f64,
}

impl Stacks {
    fn new(track: &TrackSpec, zones: &[ZoneSpec], extents: &[(String, f64, f64)]) -> Self {
        let mut stacks = vec![track.stack()];
        let mut own = Vec::new();
        for (z, (_, a, b)) in zones.iter().zip(extents) {
            if let Some(l) = &z.layers {
                own.push((*a, *b, stacks.len()));
                stacks.push(l.clone());
            }
        }
        Self { stacks, zones: own, end: extents.last().map_or(0.0, |e| e.2) }
    }

    /// The stack at x: that of the zone holding it (a support on a boundary belongs to the
    /// zone on its right, the track's end to the last zone).
    fn at(&self, x: f64) -> usize {
        self.zones
            .iter()
            .find(|&&(a, b, _)| x >= a && (x < b || (b >= self.end && x <= b)))
            .map_or(0, |z| z.2)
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
