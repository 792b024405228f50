//! A complete model: the assembled structure, its moving loads and its probes.

use serde::{Deserialize, Serialize};

use crate::assembly::{StructuralModel, StructureInput};
use crate::beam::BeamSpec;
use crate::controls::ControlsSpec;
use crate::error::{Issue, KeyPath, ModelError, require_positive};
use crate::load::Load;
use crate::probe::{CompiledProbe, ProbeSpec};
use crate::track::{TrackSpec, ZoneSpec};

/// The structure section of a scenario: explicitly described beams.
#[derive(Debug, Clone, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StructureSpec {
    /// The beams; each is meshed and assembled on its own degrees of freedom.
    #[serde(default)]
    pub beams: Vec<BeamSpec>,
}

/// Everything the model stage needs: structure, loads, their speed, probes.
#[derive(Debug, Clone)]
pub struct ModelSpec<'a> {
    /// The structure.
    pub structure: &'a StructureSpec,
    /// Moving loads.
    pub loads: &'a [Box<dyn Load>],
    /// Speed of every load, m/s, in +x.
    pub speed: f64,
    /// Probes to record.
    pub probes: &'a [ProbeSpec],
    /// The layered track over its zones, if any.
    pub track: Option<&'a TrackSpec>,
    /// Zones of the track, left to right from x = 0.
    pub zones: &'a [ZoneSpec],
    /// Controlling functions γ(x), δ(x), α(x).
    pub controls: &'a ControlsSpec,
    /// Gravitational acceleration, m/s² (0: no self-weight).
    pub gravity: f64,
    /// Whether the structure's own weight is applied (with `gravity > 0`); vehicles always
    /// carry theirs.
    pub structure_weight: bool,
    /// Vehicles with their own DOFs.
    pub vehicles: &'a [crate::vehicle::VehicleSpec],
    /// A train from the library.
    pub train: Option<&'a crate::trains::TrainSpec>,
    /// Wheel–rail contact.
    pub contact: &'a crate::vehicle::ContactSpec,
    /// What the structure stands for: one rail's share or the whole track; library trains
    /// and whole-vehicle cars follow it ([`crate::share`]).
    pub share: crate::Share,
    /// Envelopes along x to record.
    pub envelopes: &'a [crate::envelope::EnvelopeSpec],
    /// Rayleigh damping of the track, the vehicles or the whole system.
    pub damping: &'a crate::rayleigh::DampingSpec,
    /// Record every wheel's displacement and velocity (`<vehicle>.wheel<j>.displacement`,
    /// `.velocity`) besides its contact force.
    pub wheel_states: bool,
    /// Probes that later stages need (a criterion's space–time integral), each with the key
    /// path of what asked for it, for error reports. Recorded after `probes`.
    pub derived_probes: Vec<(KeyPath, ProbeSpec)>,
}

/// A load bound to the beam it runs on.
#[derive(Debug, Clone)]
pub struct BoundLoad {
    /// The load.
    pub load: Box<dyn Load>,
    /// Index of its beam.
    pub beam: usize,
}

/// An assembled model, ready to integrate.
#[derive(Debug, Clone)]
pub struct Model {
    /// Mass, damping, stiffness and mesh.
    pub structure: StructuralModel,
    /// The loads on their beams.
    pub loads: Vec<BoundLoad>,
    /// Speed of the loads, m/s.
    pub speed: f64,
    /// The compiled probes.
    pub probes: Vec<CompiledProbe>,
    /// The compiled envelopes along x.
    pub envelopes: Vec<crate::envelope::CompiledEnvelope>,
    /// Self-weight load vector (N), when gravity is on.
    pub self_weight: Option<Vec<f64>>,
    /// The vehicles' constant forces besides their weight, `(dof, N)` (`[[vehicles]] force`).
    pub vehicle_forces: Vec<(usize, f64)>,
    /// `true` when some connection law is nonlinear.
    pub nonlinear: bool,
    /// From the first axle entering the zone of interest (the bridge zone with its
    /// transitions) to the last leaving it, s; `None` without moving loads or vehicles.
    pub passage: Option<[f64; 2]>,
    /// The three lowest distinct natural frequencies of the bridge, computed on first use
    /// ([`Model::bridge_frequencies`]).
    bridge_frequencies: std::sync::OnceLock<Vec<f64>>,
    /// Indices of the structure's nonlinear connections (the integrator's field points).
    pub nonlinear_connections: Vec<usize>,
    /// Whether the rail is a generated track (then it is not part of the bridge).
    has_track: bool,
}

impl ModelSpec<'_> {
    /// Checks loads, speed and probes (beams are checked by the assembly).
    pub fn validate(&self) -> Vec<Issue> {
        let root = KeyPath::root();
        let mut v = Vec::new();
        require_positive(&mut v, root.key("speed"), self.speed, "speed (m/s)");
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            v.push(Issue::new(root.key("gravity"), "gravity must be ≥ 0 m/s²"));
        }
        // Each beam once, here (the assembly checks again only what it is handed directly).
        for (i, b) in self.structure.beams.iter().enumerate() {
            v.extend(b.validate(&root.key("structure").key("beams").index(i)));
        }
        if self.structure.beams.is_empty() && self.track.is_none() {
            v.push(Issue::new(
                root.key("structure").key("beams"),
                "the structure needs at least one beam or a track",
            ));
        }
        if let Some(t) = self.track {
            v.extend(t.validate(self.zones, self.controls));
        } else if !self.zones.is_empty() {
            v.push(Issue::new(root.key("zones"), "zones need a [track]"));
        }
        let generated = self.generated_names();
        let mut names: Vec<&str> = generated.iter().map(String::as_str).collect();
        names.extend(self.structure.beams.iter().map(|b| b.name.as_str()));
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                v.push(Issue::new(
                    root.key("structure").key("beams").index(i).key("name"),
                    format!("duplicate beam name `{n}`"),
                ));
            }
        }
        let mut vehicle_names = Vec::new();
        for (i, veh) in self.vehicles.iter().enumerate() {
            let p = root.key("vehicles").index(i);
            if let Some(n) = &veh.name {
                crate::error::require_output_name(&mut v, p.key("name"), n, "vehicle name");
                if vehicle_names.contains(&n) {
                    v.push(Issue::new(p.key("name"), format!("duplicate vehicle name `{n}`")));
                }
                vehicle_names.push(n);
            }
            v.extend(veh.vehicle.validate(&p.key("vehicle")));
            if !veh.start.is_finite() {
                v.push(Issue::new(p.key("start"), "start must be finite (m)"));
            }
            if !veh.force.is_finite() {
                v.push(Issue::new(p.key("force"), "the force must be finite (N)"));
            }
            if let Some(b) = &veh.beam
                && !names.contains(&b.as_str())
            {
                v.push(Issue::new(
                    p.key("beam"),
                    format!("no beam named `{b}`; beams: {}", names.join(", ")),
                ));
            }
            if self.gravity <= 0.0 {
                v.push(Issue::new(
                    p,
                    "vehicles need `gravity` (9.81 m/s²): without weight the wheels carry nothing",
                ));
            }
        }
        if let Some(t) = self.train {
            match crate::trains::find(&t.name) {
                None => {
                    let known: Vec<String> = crate::trains::library().into_iter().map(|t| t.name).collect();
                    v.push(Issue::new(
                        root.key("train").key("name"),
                        format!("unknown train `{}`; known: {}", t.name, known.join(", ")),
                    ));
                }
                Some(def) => {
                    if matches!(def.model, crate::trains::TrainModel::Cars(_)) && self.gravity <= 0.0 {
                        v.push(Issue::new(
                            root.key("train"),
                            "a multi-body train needs `gravity` (9.81 m/s²)",
                        ));
                    }
                }
            }
            if t.cars == Some(0) {
                v.push(Issue::new(root.key("train").key("cars"), "at least one car"));
            }
            if let Some(b) = &t.beam
                && !names.contains(&b.as_str())
            {
                v.push(Issue::new(
                    root.key("train").key("beam"),
                    format!("no beam named `{b}`; beams: {}", names.join(", ")),
                ));
            }
        }
        if self.share == crate::Share::WholeTrack && self.track.is_some() {
            v.push(Issue::new(
                root.key("share"),
                "the layered `track` is described per rail (half a sleeper per rail seat, one rail), \
                 so it needs `share = \"one-rail\"`; describe a whole deck with `structure.beams`",
            ));
        }
        let has_cars = !self.vehicles.is_empty()
            || self
                .train
                .and_then(|t| crate::trains::find(&t.name))
                .is_some_and(|d| matches!(d.model, crate::trains::TrainModel::Cars(_)));
        v.extend(self.damping.validate(&root.key("damping"), self.track.is_some(), has_cars));
        if !self.vehicles.is_empty() || self.train.is_some() {
            v.extend(self.contact.law.validate(&root.key("contact").key("law")));
            v.extend(self.contact.irregularity.validate(&root.key("contact").key("irregularity")));
        }
        for (i, l) in self.loads.iter().enumerate() {
            let p = root.key("loads").index(i);
            v.extend(l.validate(&p));
            if let Some(b) = l.beam()
                && !names.contains(&b)
            {
                v.push(Issue::new(
                    p.key("beam"),
                    format!("no beam named `{b}`; beams: {}", names.join(", ")),
                ));
            }
        }
        let mut envelope_names = Vec::new();
        for (i, e) in self.envelopes.iter().enumerate() {
            let at = root.key("envelopes").index(i);
            v.extend(e.validate(&at));
            if envelope_names.contains(&e.name.as_str()) {
                v.push(Issue::new(at.key("name"), format!("duplicate envelope name `{}`", e.name)));
            }
            envelope_names.push(&e.name);
        }
        let mut seen = Vec::new();
        let extents = self.beam_extents();
        for (i, p) in self.probes.iter().enumerate() {
            if seen.contains(&p.name.as_str()) {
                v.push(Issue::new(
                    root.key("probes").index(i).key("name"),
                    format!("duplicate probe name `{}`", p.name),
                ));
            }
            crate::error::require_output_name(
                &mut v,
                root.key("probes").index(i).key("name"),
                &p.name,
                "probe name",
            );
            seen.push(&p.name);
            let at = root.key("probes").index(i);
            let mass_group = p.beam.as_deref().is_some_and(|b| ["sleeper", "ballast"].contains(&b));
            let beam = match &p.beam {
                Some(_) if mass_group && self.track.is_some() => None,
                Some(b) => match extents.iter().find(|x| &x.0 == b) {
                    Some(x) => Some(x.clone()),
                    None => {
                        v.push(Issue::new(
                            at.key("beam"),
                            format!("no beam named `{b}`; beams: {}", names.join(", ")),
                        ));
                        None
                    }
                },
                None => extents.first().cloned(),
            };
            let along_beam = p.quantity != crate::probe::Quantity::BedEnergy;
            if let Some((name, a, e)) = beam.filter(|_| along_beam)
                && !(p.x.is_finite() && p.x >= a && p.x <= e)
            {
                v.push(Issue::new(at.key("x"), format!("x = {} m is off beam `{name}` ([{a}, {e}] m)", p.x)));
            }
        }
        v
    }

    /// Validates, assembles and compiles everything; all problems found are reported together.
    pub fn build(&self) -> Result<Model, ModelError> {
        let mut issues = self.validate();
        if !issues.is_empty() {
            return Err(ModelError::Invalid(issues));
        }
        let (input, train_loads) = self.structure_input();
        let mut structure = StructuralModel::assemble_input(&input)?;
        let mut loads: Vec<BoundLoad> = self
            .loads
            .iter()
            .map(|l| BoundLoad {
                beam: l.beam().and_then(|b| structure.beam_index(b)).unwrap_or(0),
                load: l.clone(),
            })
            .collect();
        loads.extend(train_loads);
        let mut probes = self.scenario_probes(&structure, &loads, &mut issues);
        let zone = self.default_zone();
        probes.extend(vehicle_probes(&structure, self.wheel_states, zone));
        let envelopes = self.compiled_envelopes(&structure, &mut issues);
        if !issues.is_empty() {
            return Err(ModelError::Invalid(issues));
        }
        let self_weight = (self.gravity > 0.0).then(|| {
            let mut w = structure.gravity_load(self.gravity);
            if !self.structure_weight {
                for (wi, label) in w.iter_mut().zip(&structure.dofs) {
                    if !matches!(label.owner, crate::assembly::Owner::Vehicle(..)) {
                        *wi = 0.0;
                    }
                }
            }
            w
        });
        let vehicle_forces = vehicle_forces(&structure);
        if structure.permanent_contact() {
            if let Some(c) = structure.connections.nonlinear_indices().first() {
                let layer = &structure.connections.layers[structure.connections.items[*c].layer];
                return Err(ModelError::Invalid(vec![Issue::new(
                    KeyPath::root().key("contact").key("law"),
                    format!(
                        "a permanent contact needs a linear track, but layer `{layer}` has a nonlinear law: \
                         the held wheels are solved with the linear step (Lagrange multipliers on the \
                         factorised matrix); use a Hertz or bilateral contact with it, or linear laws"
                    ),
                )]));
            }
            let mut load = self_weight.clone().unwrap_or_else(|| vec![0.0; structure.dim()]);
            for &(d, fz) in &vehicle_forces {
                load[d] += fz;
            }
            structure.set_wheel_rows(&load);
        }
        let nonlinear = structure.connections.any_nonlinear()
            || (structure.has_vehicles() && !structure.permanent_contact());
        let moving = !loads.is_empty() || !structure.vehicles.is_empty();
        let passage = self
            .default_zone()
            .filter(|_| moving && self.speed > 0.0)
            .map(|zone| passage_window(&structure, &loads, self.speed, zone));
        let nonlinear_connections = structure.connections.nonlinear_indices();
        Ok(Model {
            nonlinear_connections,
            structure,
            loads,
            speed: self.speed,
            probes,
            envelopes,
            self_weight,
            vehicle_forces,
            nonlinear,
            passage,
            bridge_frequencies: std::sync::OnceLock::new(),
            has_track: self.track.is_some(),
        })
    }

    /// The structure's input — the track the generator emits, the beams as written, the
    /// vehicles (the scenario's and a library train's cars, scaled to the share) and their
    /// contact — and the moving forces of a library train of forces.
    fn structure_input(&self) -> (StructureInput, Vec<BoundLoad>) {
        let mut input = StructureInput::default();
        if let Some(t) = self.track {
            t.generate(self.zones, self.controls, &mut input);
        }
        let rayleigh = self.damping.resolved();
        if let (Some(_), Some(rail)) = (self.track, input.beams.first_mut()) {
            // The rail's part of the track's damping: its own elements' a₀M + a₁K.
            rail.damping = crate::beam::Damping {
                mass_coefficient: Some(rayleigh.track.mass),
                stiffness_coefficient: Some(rayleigh.track.stiffness),
                ..Default::default()
            };
        }
        input.rayleigh = rayleigh;
        input.generated_beams = input.beams.len();
        input.beams.extend(self.structure.beams.iter().cloned());
        let beam_of = |b: &Option<String>| {
            b.as_ref().and_then(|name| input.beams.iter().position(|x| &x.name == name)).unwrap_or(0)
        };
        let whole = self.share.whole_vehicle_factor();
        for (i, veh) in self.vehicles.iter().enumerate() {
            let mut matrices = veh.vehicle.matrices();
            if veh.vehicle.halves_for_one_rail() {
                matrices.scale(whole);
            }
            matrices.add_rayleigh(rayleigh.vehicles);
            input.vehicles.push(crate::assembly::VehicleInput {
                name: veh.name.clone().unwrap_or_else(|| format!("vehicle{}", i + 1)),
                matrices,
                start: veh.start,
                speed: self.speed,
                beam: beam_of(&veh.beam),
                gravity: self.gravity,
                force: veh.force,
            });
        }
        let mut train_loads: Vec<BoundLoad> = Vec::new();
        if let Some(t) = self.train
            && let Some(def) = crate::trains::find(&t.name)
        {
            let beam = beam_of(&t.beam);
            match def.model {
                crate::trains::TrainModel::Cars(cars) => {
                    for (k, (car, off)) in cars.into_iter().take(t.cars.unwrap_or(usize::MAX)).enumerate() {
                        let mut matrices = crate::vehicle::Vehicle::matrices(&car);
                        matrices.scale(whole);
                        matrices.add_rayleigh(rayleigh.vehicles);
                        input.vehicles.push(crate::assembly::VehicleInput {
                            name: format!("car{}", k + 1),
                            matrices,
                            start: t.start - off,
                            speed: self.speed,
                            beam,
                            gravity: self.gravity,
                            force: 0.0,
                        });
                    }
                }
                crate::trains::TrainModel::Forces { axle_load, axles } => {
                    // One rail of two: half of each axle load; the whole track: all.
                    train_loads.push(BoundLoad {
                        load: Box::new(crate::load::MovingForce {
                            load: self.share.of_axle_load() * axle_load,
                            offsets: axles,
                            start: t.start,
                            beam: None,
                        }),
                        beam,
                    });
                }
            }
        }
        if !input.vehicles.is_empty() {
            input.contact = Some(crate::assembly::Contact {
                law: self.contact.law.clone(),
                irregularity: self.contact.irregularity.clone(),
                wheels: self.share.wheels_per_contact(),
                rows: Vec::new(),
            });
        }
        (input, train_loads)
    }

    /// The scenario's probes (and those the criteria derive), compiled on `structure`; the
    /// problems found go to `issues`.
    fn scenario_probes(
        &self,
        structure: &StructuralModel,
        loads: &[BoundLoad],
        issues: &mut Vec<Issue>,
    ) -> Vec<CompiledProbe> {
        let mut probes = Vec::new();
        let listed = self.probes.iter().enumerate().map(|(i, p)| (KeyPath::root().key("probes").index(i), p));
        let derived = self.derived_probes.iter().map(|(k, p)| (k.clone(), p));
        for (at, p) in listed.chain(derived) {
            let mut p = p.clone();
            if p.quantity == crate::probe::Quantity::BedIntegral {
                p.zone = p.zone.or_else(|| self.default_zone());
                if let (None, Some(zone)) = (p.window, p.zone) {
                    p.window = Some(passage_window(structure, loads, self.speed, zone));
                }
            }
            if p.quantity == crate::probe::Quantity::StaticDisplacement {
                match static_influence(&p, structure, loads, self.speed, &at) {
                    Ok(c) => probes.push(c),
                    Err(e) => issues.push(e),
                }
                continue;
            }
            match CompiledProbe::compile(&p, structure, self.speed, &at) {
                Ok(c) => probes.push(c),
                Err(e) => issues.push(e),
            }
        }
        probes
    }

    /// The scenario's envelopes, compiled on `structure`; problems go to `issues`.
    fn compiled_envelopes(
        &self,
        structure: &StructuralModel,
        issues: &mut Vec<Issue>,
    ) -> Vec<crate::envelope::CompiledEnvelope> {
        let mut envelopes = Vec::new();
        for (i, e) in self.envelopes.iter().enumerate() {
            match crate::envelope::CompiledEnvelope::compile(
                e,
                structure,
                &KeyPath::root().key("envelopes").index(i),
            ) {
                Ok(c) => envelopes.push(c),
                Err(e) => issues.push(e),
            }
        }
        envelopes
    }

    /// The zone the bed criteria integrate over by default: the bridge zone with its
    /// transitions, i.e. a track's zones without the first and the last (the approach
    /// embankments) when there are three or more, else the whole rail or first beam.
    pub fn default_zone(&self) -> Option<[f64; 2]> {
        if self.track.is_some() {
            let z = crate::track::zone_extents(self.zones);
            return match z.len() {
                0 => None,
                1 | 2 => Some([z[0].1, z[z.len() - 1].2]),
                n => Some([z[0].2, z[n - 1].1]),
            };
        }
        self.beam_extents().first().map(|b| [b.1, b.2])
    }

    /// Names of the beams a track generates: `rail`, then one per bridge zone.
    fn generated_names(&self) -> Vec<String> {
        match self.track {
            None => vec![],
            Some(_) => std::iter::once("rail".to_string())
                .chain(self.zones.iter().filter(|z| z.bridge.is_some()).map(|z| z.name.clone()))
                .collect(),
        }
    }

    /// `(name, x_start, x_end)` of every beam, generated ones first.
    fn beam_extents(&self) -> Vec<(String, f64, f64)> {
        let mut v = Vec::new();
        if self.track.is_some() {
            let zones = crate::track::zone_extents(self.zones);
            let total = zones.last().map_or(0.0, |z| z.2);
            v.push(("rail".to_string(), 0.0, total));
            for (z, e) in self.zones.iter().zip(zones) {
                if z.bridge.is_some() {
                    v.push(e);
                }
            }
        }
        v.extend(self.structure.beams.iter().map(|b| (b.name.clone(), b.x0, b.x0 + b.total_length())));
        v
    }
}

/// The three lowest distinct natural frequencies of the bare bridge beams (each beam but the
/// track's rail, alone on its supports), Hz. Simply supported spans in a row repeat each
/// frequency once per span, so enough modes are computed and values within 2 % merged:
/// three equal spans give f₁, 4f₁, 9f₁ as EN 1990 A2 means them.
fn bridge_frequencies(structure: &StructuralModel, has_track: bool) -> Vec<f64> {
    let mut all = Vec::new();
    for b in structure.beams.iter().filter(|b| !(has_track && b.name == "rail")) {
        let mut dofs: Vec<usize> = b.elements.iter().flat_map(|e| e.dofs.iter().flatten().copied()).collect();
        dofs.sort_unstable();
        dofs.dedup();
        let mut local = vec![usize::MAX; structure.dim()];
        for (i, &d) in dofs.iter().enumerate() {
            local[d] = i;
        }
        let sub = |m: &crate::linalg::SparseMatrix| {
            let e: Vec<(usize, usize, f64)> = crate::linalg::entries(m)
                .filter(|&(i, j, _)| local[i] != usize::MAX && local[j] != usize::MAX)
                .map(|(i, j, v)| (local[i], local[j], v))
                .collect();
            crate::linalg::sparse_from_triplets(dofs.len(), &e)
        };
        let (Ok(k), Ok(m)) = (sub(&structure.stiffness), sub(&structure.mass)) else { continue };
        // Enough modes for three distinct values over up to nine repeated spans.
        let count = 30.min(dofs.len());
        if let Ok(modes) = crate::modes::lowest_modes(&k, &m, count) {
            all.extend(
                modes.omega_squared.iter().map(|w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)),
            );
        }
    }
    all.sort_by(f64::total_cmp);
    let mut distinct: Vec<f64> = Vec::new();
    for f in all.into_iter().filter(|f| *f > 1e-3) {
        if distinct.last().is_none_or(|l| f > 1.02 * l) {
            distinct.push(f);
        }
    }
    distinct.truncate(3);
    distinct
}

/// A `static-displacement` probe: the influence line of the point (one static solve of the
/// structure without the vehicles) and the moving axles with their static forces.
fn static_influence(
    spec: &ProbeSpec,
    structure: &StructuralModel,
    loads: &[BoundLoad],
    speed: f64,
    at: &KeyPath,
) -> Result<CompiledProbe, Issue> {
    use crate::probe::{ProbeKind, Quantity};
    let as_displacement = ProbeSpec { quantity: Quantity::Displacement, ..spec.clone() };
    let point = CompiledProbe::compile(&as_displacement, structure, speed, at)?;
    let ProbeKind::Linear { terms, .. } = point.kind else {
        return Err(Issue::new(at.key("quantity"), "a static displacement is read on a beam"));
    };
    // The structure's DOFs come first, the vehicles' last.
    let n = structure
        .dofs
        .iter()
        .position(|d| matches!(d.owner, crate::assembly::Owner::Vehicle(..)))
        .unwrap_or(structure.dim());
    let k: Vec<(usize, usize, f64)> =
        crate::linalg::entries(&structure.stiffness).filter(|&(i, j, _)| i < n && j < n).collect();
    let unsupported =
        || Issue::new(at.clone(), "the structure without its vehicles is not supported: no static response");
    let kk = crate::linalg::sparse_from_triplets(n, &k).map_err(|_| unsupported())?;
    let mut solver =
        crate::linalg::factorise(&kk, crate::linalg::SolverChoice::Auto).map_err(|_| unsupported())?;
    let mut line = vec![0.0; structure.dim()];
    for &(d, w) in &terms {
        line[d] += w;
    }
    solver.solve_in_place(&mut line[..n]);
    if !line.iter().all(|x| x.is_finite()) {
        return Err(unsupported());
    }
    let mut axles = Vec::new();
    for bl in loads {
        for (k, &off) in bl.load.offsets().iter().enumerate() {
            axles.push((bl.beam, bl.load.start() - off, speed, bl.load.force(k, 0.0)));
        }
    }
    for v in &structure.vehicles {
        for &(_, off) in &v.wheels {
            axles.push((v.beam, v.start - off, v.speed, -v.nominal_load));
        }
    }
    Ok(CompiledProbe {
        name: spec.name.clone(),
        quantity: Quantity::StaticDisplacement,
        kind: ProbeKind::StaticInfluence { line, axles },
        channel: crate::response::ChannelKind::Probe,
        inside: None,
    })
}

/// When a point moving at `speed` that stands between `last` and `lead` (m) at t = 0 — one
/// wheel (`last = lead`), or the wheels of one car — is inside `zone`: from the leading point
/// reaching `zone[0]` to the last one leaving `zone[1]`, s (clamped at 0); `None` for a point
/// at rest.
fn inside_window(lead: f64, last: f64, speed: f64, zone: [f64; 2]) -> Option<[f64; 2]> {
    (speed > 0.0).then(|| [((zone[0] - lead) / speed).max(0.0), ((zone[1] - last) / speed).max(0.0)])
}

/// The channels every vehicle records: each wheel's contact force and the rail-bed load under
/// it (the top layer's support nearest to the wheel), and each body point's acceleration; with
/// a zone of interest, each says when its wheel (for a body, its car) is inside it.
fn vehicle_probes(
    structure: &StructuralModel,
    wheel_states: bool,
    zone: Option<[f64; 2]>,
) -> Vec<CompiledProbe> {
    let mut probes = Vec::new();
    let cs = &structure.connections;
    let top = cs.top_layer();
    let supports: Vec<(f64, usize)> = top.map_or(Vec::new(), |layer| {
        let mut s: Vec<(f64, usize)> =
            (0..cs.len()).filter(|&c| cs.items[c].layer == layer).map(|c| (cs.items[c].x, c)).collect();
        s.sort_by(|a, b| a.0.total_cmp(&b.0));
        s
    });
    for (vi, veh) in structure.vehicles.iter().enumerate() {
        // Offsets are behind the leading wheel (0 for it).
        let rearmost = veh.wheels.iter().map(|w| w.1).fold(0.0, f64::max);
        let car_inside = zone.and_then(|z| inside_window(veh.start, veh.start - rearmost, veh.speed, z));
        for (j, &(dof, offset)) in veh.wheels.iter().enumerate() {
            use crate::response::ChannelKind;
            let x = veh.start - offset;
            let inside = zone.and_then(|z| inside_window(x, x, veh.speed, z));
            let contact = ChannelKind::WheelContact { vehicle: veh.name.clone(), wheel: j + 1 };
            probes.push(CompiledProbe {
                name: contact.name().unwrap_or_default(),
                quantity: crate::probe::Quantity::ContactForce,
                kind: crate::probe::ProbeKind::Contact { vehicle: vi, wheel: j },
                channel: contact,
                inside,
            });
            if !supports.is_empty() {
                let bed = ChannelKind::WheelBedLoad { vehicle: veh.name.clone(), wheel: j + 1 };
                probes.push(CompiledProbe {
                    name: bed.name().unwrap_or_default(),
                    channel: bed,
                    inside,
                    quantity: crate::probe::Quantity::BedForce,
                    kind: crate::probe::ProbeKind::MovingBedForce {
                        x0: veh.start - offset,
                        speed: veh.speed,
                        supports: supports.clone(),
                    },
                });
            }
            if wheel_states {
                let (vehicle, wheel) = (veh.name.clone(), j + 1);
                for (channel, quantity, field) in [
                    (
                        ChannelKind::WheelDisplacement { vehicle: vehicle.clone(), wheel },
                        crate::probe::Quantity::Displacement,
                        crate::probe::StateField::Displacement,
                    ),
                    (
                        ChannelKind::WheelVelocity { vehicle, wheel },
                        crate::probe::Quantity::Velocity,
                        crate::probe::StateField::Velocity,
                    ),
                ] {
                    probes.push(CompiledProbe {
                        name: channel.name().unwrap_or_default(),
                        channel,
                        quantity,
                        kind: crate::probe::ProbeKind::Linear { field, terms: vec![(dof, 1.0)] },
                        inside,
                    });
                }
            }
        }
        for (point, terms) in &veh.body_points {
            let channel =
                crate::response::ChannelKind::BodyAcceleration { vehicle: veh.name.clone(), point: *point };
            probes.push(CompiledProbe {
                name: channel.name().unwrap_or_default(),
                channel,
                quantity: crate::probe::Quantity::Acceleration,
                kind: crate::probe::ProbeKind::Linear {
                    field: crate::probe::StateField::Acceleration,
                    terms: terms.clone(),
                },
                inside: car_inside,
            });
        }
    }
    probes
}

/// Each vehicle's constant force distributed over its DOFs as its weight is (`M e`, e = 1 on
/// the vertical DOFs), `(dof, N)`.
fn vehicle_forces(structure: &StructuralModel) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    if structure.vehicles.iter().all(|v| v.force == 0.0) {
        return out;
    }
    // −M e: the weight per unit gravity.
    let unit_weight = structure.gravity_load(1.0);
    for v in structure.vehicles.iter().filter(|v| v.force != 0.0) {
        let share: Vec<(usize, f64)> = v.dofs.iter().map(|&d| (d, -unit_weight[d])).collect();
        let mass: f64 = v
            .dofs
            .iter()
            .filter(|&&d| structure.dofs[d].component == crate::assembly::Component::Displacement)
            .map(|&d| -unit_weight[d])
            .sum();
        out.extend(share.into_iter().filter(|s| s.1 != 0.0).map(|(d, m)| (d, v.force * m / mass)));
    }
    out
}

/// From the first axle reaching `zone[0]` to the last one leaving `zone[1]`, s (clamped at 0;
/// the whole run when nothing moves).
fn passage_window(structure: &StructuralModel, loads: &[BoundLoad], speed: f64, zone: [f64; 2]) -> [f64; 2] {
    let mut lead = f64::NEG_INFINITY;
    let mut last = f64::INFINITY;
    for v in &structure.vehicles {
        lead = lead.max(v.start);
        last = last.min(v.start - v.wheels.iter().map(|w| w.1).fold(0.0, f64::max));
    }
    for bl in loads {
        lead = lead.max(bl.load.start());
        last = last.min(bl.load.start() - bl.load.offsets().iter().copied().fold(0.0, f64::max));
    }
    if speed <= 0.0 || !lead.is_finite() {
        return [0.0, f64::INFINITY];
    }
    [((zone[0] - lead) / speed).max(0.0), ((zone[1] - last) / speed).max(0.0)]
}

impl Model {
    /// The three lowest distinct natural frequencies of the bridge (the bare deck beams: every
    /// beam but a track's rail), Hz; empty without a bridge or if they cannot be computed.
    /// An eigenvalue problem per beam, solved on the first call only: a run whose criteria
    /// do not need them (see `Criterion::needs_bridge_frequencies`) never pays for it.
    pub fn bridge_frequencies(&self) -> &[f64] {
        self.bridge_frequencies.get_or_init(|| bridge_frequencies(&self.structure, self.has_track))
    }

    /// Writes the external load vector at time `t` into `f` (overwriting it): self-weight
    /// plus the moving loads. Allocation-free.
    pub fn external_force(&self, t: f64, f: &mut [f64]) {
        match &self.self_weight {
            Some(w) => f.copy_from_slice(w),
            None => f.iter_mut().for_each(|x| *x = 0.0),
        }
        for &(d, fz) in &self.vehicle_forces {
            f[d] += fz;
        }
        let advance = self.speed * t;
        for bl in &self.loads {
            let lead = bl.load.start() + advance;
            for (k, &off) in bl.load.offsets().iter().enumerate() {
                let x = lead - off;
                let b = &self.structure.beams[bl.beam];
                if x >= b.x0 && x <= b.x0 + b.length {
                    self.structure.add_point_force(bl.beam, x, bl.load.force(k, t), f);
                }
            }
        }
    }

    /// Time at which the last axle of every load has left the end of its beam, and the
    /// leading wheel of every vehicle has reached the end of its (a wheel has no rail beyond
    /// it), s.
    pub fn exit_time(&self) -> f64 {
        let vehicles = self.structure.vehicles.iter().map(|v| self.on_rail_until(v));
        self.loads
            .iter()
            .map(|bl| {
                let b = &self.structure.beams[bl.beam];
                let last = bl.load.offsets().iter().copied().fold(0.0, f64::max);
                (b.x0 + b.length - bl.load.start() + last) / self.speed
            })
            .chain(vehicles)
            .fold(0.0, f64::max)
    }

    /// Last time at which every wheel of `vehicle` is on its beam, s: when its leading wheel
    /// reaches the beam's end.
    fn on_rail_until(&self, vehicle: &crate::assembly::MountedVehicle) -> f64 {
        let b = &self.structure.beams[vehicle.beam];
        let first = vehicle.wheels.iter().map(|w| w.1).fold(f64::INFINITY, f64::min);
        (b.x0 + b.length - vehicle.start + first) / vehicle.speed
    }

    /// Why a run of `duration` seconds cannot be modelled: a wheel that crosses an end of its
    /// beam during the run. Off its beam a wheel runs on rigid rail (the verification cases'
    /// "rigid rail" is a vehicle whose beam lies far away), so a wheel running off the track's
    /// end would drop onto rigid rail from the deflected one — an artificial step of the size
    /// of the track's deflection, and a meaningless impact. `None` when no wheel crosses.
    pub fn wheels_off_rail(&self, duration: f64) -> Option<String> {
        for v in &self.structure.vehicles {
            let b = &self.structure.beams[v.beam];
            for (j, &(_, offset)) in v.wheels.iter().enumerate() {
                let (from, to) = (v.start - offset, v.start - offset + v.speed * duration);
                for end in [b.x0, b.x0 + b.length] {
                    if from < end - 1e-9 && to > end + 1e-9 {
                        let t = (end - from) / v.speed;
                        return Some(format!(
                            "wheel {} of vehicle `{}` crosses the end of its rail (x = {end:.3} m) at t = {t:.6} s, before the run ends at {duration} s: beyond it the wheel would drop onto rigid rail; shorten the duration or lengthen the zones",
                            j + 1,
                            v.name
                        ));
                    }
                }
            }
        }
        None
    }
}
