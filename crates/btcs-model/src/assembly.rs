//! Finite-element assembly of the structure.
//!
//! Each beam is meshed between its *break points* — its ends, interior supports, point
//! springs and any extra nodes a generator asks for (sleeper positions) — into equal elements
//! no longer than the target length. Point masses (sleepers, ballast blocks) add one vertical
//! DOF each, and connections (pads, ballast, subgrade, distributed beds) couple them.
//! Degrees of freedom are finally **numbered by x** across all subsystems, so a rail over its
//! sleepers over a bridge deck keeps a narrow band, which the banded solver exploits.
//! Constrained degrees of freedom (supports) are eliminated rather than penalised: the
//! assembled matrices are positive definite whenever the structure is supported at all.

use crate::beam::{BeamSpec, Damping, EndCondition};
use crate::connection::{ConnectionItem, ConnectionSet};
use crate::element::{BeamElement, ElementMatrix};
use crate::error::{Issue, KeyPath, ModelError};
use crate::foundation::FoundationLaw;
use crate::linalg::{SparseMatrix, sparse_from_triplets};
use crate::modes::lowest_modes;

/// Which subsystem owns a degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Owner {
    /// A beam, by index in [`StructuralModel::beams`].
    Beam(usize),
    /// A point mass, by index in [`StructuralModel::masses`].
    Mass(usize),
    /// A vehicle DOF: `(vehicle, local DOF)`.
    Vehicle(usize, usize),
}

/// What a global degree of freedom is, for error reports.
#[derive(Debug, Clone, PartialEq)]
pub struct DofLabel {
    /// Its subsystem.
    pub owner: Owner,
    /// Global x of its node or mass, m.
    pub x: f64,
    /// A displacement or a rotation.
    pub component: Component,
}

/// Which motion a degree of freedom is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    /// A vertical displacement `w`, m.
    Displacement,
    /// A rotation `θ` (a beam's slope, a body's pitch), rad.
    Rotation,
}

impl std::fmt::Display for Component {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Component::Displacement => "w",
            Component::Rotation => "θ",
        })
    }
}

/// A point mass with one vertical DOF (a sleeper, a ballast block).
#[derive(Debug, Clone, PartialEq)]
pub struct PointMass {
    /// Group name (`"sleeper"`, `"ballast"`), used by probes.
    pub group: String,
    /// Global x, m.
    pub x: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Its DOF.
    pub dof: usize,
}

/// Where a connection attaches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Attach {
    /// Fixed ground (no DOF).
    Ground,
    /// A point mass, by index in the structure input's `masses`.
    Mass(usize),
    /// A beam at x, read through the element's shape functions (a node or not).
    Beam {
        /// Beam index in the structure input's `beams`.
        beam: usize,
        /// Global x, m.
        x: f64,
    },
}

/// A connection to assemble: a layer between `upper` and `lower`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionSpec {
    /// The body above (rail, sleeper).
    pub(crate) upper: Attach,
    /// The body below (sleeper, ballast, deck, ground).
    pub(crate) lower: Attach,
    /// Law (index in [`StructureInput::laws`]), γ, weight, layer and x, as assembled.
    pub(crate) item: ConnectionItem,
}

/// Everything the assembly needs: beams, point masses, laws and connections.
#[derive(Debug, Clone, Default)]
pub struct StructureInput {
    /// Beams.
    pub(crate) beams: Vec<BeamSpec>,
    /// Point-mass groups: `(group, x, mass)`.
    pub(crate) masses: Vec<(String, f64, f64)>,
    /// Foundation laws used by the connections.
    pub(crate) laws: Vec<Box<dyn FoundationLaw>>,
    /// Layer names.
    pub(crate) layers: Vec<String>,
    /// Connections.
    pub(crate) connections: Vec<ConnectionSpec>,
    /// Extra inertia `m` at an attachment (`M += m t tᵀ`): distributed track mass integrated
    /// at Gauss points of the rail.
    pub(crate) inertias: Vec<(Attach, f64)>,
    /// Mass coupling `m` between two attachments (`M += m (t_a t_bᵀ + t_b t_aᵀ)`): the
    /// off-diagonal of a pad's consistent mass.
    pub(crate) mass_links: Vec<(Attach, Attach, f64)>,
    /// Vehicles on the structure.
    pub(crate) vehicles: Vec<VehicleInput>,
    /// Wheel–rail contact (required with vehicles).
    pub(crate) contact: Option<Contact>,
    /// How many of `beams` come first from a generator (the track's rail and decks) rather
    /// than from `structure.beams`: a problem of beam `i ≥` this is reported at
    /// `structure.beams[i − generated_beams]`, one of a generated beam at `track`.
    pub(crate) generated_beams: usize,
    /// Rayleigh damping of the track's masses and layers (`track`; the rail's is its beam
    /// damping) and of the whole system (`system`); vehicles come with theirs applied.
    pub(crate) rayleigh: crate::rayleigh::Scopes,
}

impl StructureInput {
    /// Where a problem of beam `i` is reported.
    pub fn beam_key(&self, i: usize) -> KeyPath {
        match i.checked_sub(self.generated_beams) {
            Some(own) => KeyPath::root().key("structure").key("beams").index(own),
            None => KeyPath::root().key("track"),
        }
    }
}

/// A vehicle to mount: its matrices and where it runs.
#[derive(Debug, Clone)]
pub struct VehicleInput {
    /// Name (`vehicle1`, …), used in probe columns and messages.
    pub(crate) name: String,
    /// Its matrices and wheels.
    pub(crate) matrices: crate::vehicle::VehicleMatrices,
    /// x of the leading wheel at t = 0, m.
    pub(crate) start: f64,
    /// Speed, m/s.
    pub(crate) speed: f64,
    /// Beam its wheels run on.
    pub(crate) beam: usize,
    /// Gravitational acceleration (for the nominal wheel load of the static start), m/s².
    pub(crate) gravity: f64,
    /// Constant vertical force on the vehicle besides its weight, N (positive up).
    pub(crate) force: f64,
}

/// The wheel–rail contact law and the rail irregularity.
#[derive(Debug, Clone)]
pub struct Contact {
    /// Contact law.
    pub(crate) law: Box<dyn crate::vehicle::ContactLaw>,
    /// Rail-top irregularity.
    pub irregularity: Box<dyn crate::vehicle::Irregularity>,
    /// Real wheels each modelled contact stands for ([`crate::share::Share`]): 1 on one
    /// rail, 2 (a wheelset) on the whole track.
    pub(crate) wheels: f64,
    /// Each wheel's own equation, for the force of a permanent contact (empty otherwise).
    pub(crate) rows: Vec<crate::contact::WheelRow>,
}

impl Contact {
    /// `(P, dP/dδ)` of one modelled contact at penetration `δ`: the law's, times the wheels
    /// it stands for.
    pub fn force(&self, penetration: f64) -> (f64, f64) {
        let (p, k) = self.law.force(penetration);
        (self.wheels * p, self.wheels * k)
    }

    /// The contact stiffness for the static start at a modelled wheel load `load` (N), shared
    /// by its wheels.
    pub fn nominal_stiffness(&self, load: f64) -> f64 {
        self.wheels * self.law.nominal_stiffness(load / self.wheels)
    }
}

/// A vehicle mounted on the structure.
#[derive(Debug, Clone)]
pub struct MountedVehicle {
    /// Name.
    pub name: String,
    /// Global DOF of each local DOF.
    pub dofs: Vec<usize>,
    /// Local DOF names.
    pub names: Vec<String>,
    /// Wheels: `(global DOF, offset behind the leading wheel)`.
    pub wheels: Vec<(usize, f64)>,
    /// x of the leading wheel at t = 0, m.
    pub start: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Beam its wheels run on.
    pub beam: usize,
    /// Nominal static load per wheel, N ((weight − constant force) / wheels).
    pub nominal_load: f64,
    /// Constant vertical force on the vehicle besides its weight, N (positive up).
    pub force: f64,
    /// Recorded body points: `(point, [(global DOF, weight)])`.
    pub body_points: Vec<(crate::response::BodyPoint, Vec<(usize, f64)>)>,
}

/// One element of a meshed beam.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshElement {
    /// Global x of the left node, m.
    pub x_start: f64,
    /// Length, m.
    pub length: f64,
    /// Global DOF of `(w₁, θ₁, w₂, θ₂)`; `None` where a support fixes it.
    pub dofs: [Option<usize>; 4],
}

/// A beam after meshing.
#[derive(Debug, Clone)]
pub struct MeshedBeam {
    /// The beam's name.
    pub name: String,
    /// Global x of the left end, m.
    pub x0: f64,
    /// Total length, m.
    pub length: f64,
    /// Elements from left to right.
    pub elements: Vec<MeshElement>,
    /// The element formulation.
    pub element: Box<dyn BeamElement>,
    /// Rayleigh coefficients `(a₀, a₁)` actually used.
    pub rayleigh: (f64, f64),
    /// Global x of the supports (ends that are not free, interior supports), m.
    pub supports: Vec<f64>,
    /// Section scale α of each element (EI × α⁴, m × α²); all 1 without α(x).
    pub alpha: Vec<f64>,
}

impl MeshedBeam {
    /// The element containing global `x` and the local coordinate `ξ ∈ [0, 1]`, or `None`
    /// when `x` is off the beam. A point on a node belongs to the element on its right
    /// (the last node to the last element).
    pub fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let end = self.x0 + self.length;
        if !(x >= self.x0 - 1e-12 && x <= end + 1e-12) {
            return None;
        }
        let i = self.elements.partition_point(|e| e.x_start <= x).saturating_sub(1);
        let e = &self.elements[i];
        Some((i, ((x - e.x_start) / e.length).clamp(0.0, 1.0)))
    }

    /// Global x of every node, m.
    pub fn node_positions(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.elements.iter().map(|e| e.x_start).collect();
        v.push(self.x0 + self.length);
        v
    }
}

/// The assembled linear structure: `M ü + C u̇ + K u = f(t)`.
#[derive(Debug, Clone)]
pub struct StructuralModel {
    /// Meshed beams.
    pub beams: Vec<MeshedBeam>,
    /// Mass matrix, kg (and kg·m, kg·m²).
    pub mass: SparseMatrix,
    /// Damping matrix, N·s/m (and consistent units).
    pub damping: SparseMatrix,
    /// Stiffness matrix, N/m (and consistent units).
    pub stiffness: SparseMatrix,
    /// Label of every free degree of freedom.
    pub dofs: Vec<DofLabel>,
    /// Point masses.
    pub masses: Vec<PointMass>,
    /// Connections (their reference stiffness and damping are in K and C).
    pub connections: ConnectionSet,
    /// Vehicles (their bodies and suspensions are in M, C, K; contact is a pseudo-force).
    pub vehicles: Vec<MountedVehicle>,
    /// Wheel–rail contact.
    pub contact: Option<Contact>,
}

/// Per-beam result of meshing and DOF numbering.
struct BeamMesh {
    elements: Vec<MeshElement>,
    supports: Vec<f64>,
    /// Spring entries `(dof, k, c)`.
    springs: Vec<(usize, f64, f64)>,
}

fn mesh_beam(spec: &BeamSpec, beam_index: usize, labels: &mut Vec<DofLabel>) -> BeamMesh {
    let owner = Owner::Beam(beam_index);
    let spans = spec.span_lengths();
    let total: f64 = spans.iter().sum();
    let x0 = spec.x0;
    // Break points with their role: span joints (supports) and springs.
    let mut joints = vec![x0];
    let mut acc = x0;
    for s in &spans {
        acc += s;
        joints.push(acc);
    }
    let tol = 1e-9 * total.max(1.0);
    let mut breaks: Vec<f64> = joints.clone();
    for s in &spec.springs {
        breaks.push(s.x);
    }
    breaks.extend(spec.extra_nodes.iter().copied().filter(|&x| x > x0 && x < x0 + total));
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|a, b| (*a - *b).abs() <= tol);

    let mut nodes = Vec::new();
    for w in breaks.windows(2) {
        let n = ((w[1] - w[0]) / spec.element_length - 1e-9).ceil().max(1.0) as usize;
        for k in 0..n {
            nodes.push(w[0] + (w[1] - w[0]) * k as f64 / n as f64);
        }
    }
    nodes.push(*breaks.last().unwrap_or(&x0));

    let is_joint = |x: f64| joints.iter().position(|&j| (j - x).abs() <= tol);
    let rigid = spec.element.is_rigid();
    let n_joints = joints.len();
    let mut elements = Vec::with_capacity(nodes.len().saturating_sub(1));
    let mut supports = Vec::new();
    let mut next = labels.len();
    let mut new_dof = |x: f64, component: Component, labels: &mut Vec<DofLabel>| {
        labels.push(DofLabel { owner, x, component });
        next += 1;
        next - 1
    };
    // DOFs of the previous node as seen from its right-hand element: (w, θ).
    let mut prev: (Option<usize>, Option<usize>) = (None, None);
    for (ni, &x) in nodes.iter().enumerate() {
        let joint = is_joint(x);
        let (fix_w, fix_theta, hinge) = match joint {
            // A rigid beam: every node held (not listed as a support: it has no bearings).
            _ if rigid => (true, true, false),
            Some(0) => (spec.left_end != EndCondition::Free, spec.left_end == EndCondition::Clamped, false),
            Some(j) if j + 1 == n_joints => {
                (spec.right_end != EndCondition::Free, spec.right_end == EndCondition::Clamped, false)
            }
            Some(_) => (true, false, !spec.continuous),
            None => (false, false, false),
        };
        if fix_w && !rigid {
            supports.push(x);
        }
        let w = (!fix_w).then(|| new_dof(x, Component::Displacement, labels));
        let theta_left = (!fix_theta).then(|| new_dof(x, Component::Rotation, labels));
        let theta_right = if hinge { Some(new_dof(x, Component::Rotation, labels)) } else { theta_left };
        if ni > 0 {
            let xs = nodes[ni - 1];
            elements.push(MeshElement { x_start: xs, length: x - xs, dofs: [prev.0, prev.1, w, theta_left] });
        }
        prev = (w, theta_right);
    }
    let mut springs = Vec::new();
    for s in &spec.springs {
        let ni = nodes.iter().position(|&x| (x - s.x).abs() <= tol).unwrap_or(0);
        // The w DOF of that node: from the element on its left or right.
        let dof = if ni > 0 { elements[ni - 1].dofs[2] } else { elements.first().and_then(|e| e.dofs[0]) };
        if let Some(d) = dof {
            springs.push((d, s.stiffness, s.damping));
        }
    }
    BeamMesh { elements, supports, springs }
}

fn scatter(entries: &mut Vec<(usize, usize, f64)>, dofs: &[Option<usize>; 4], m: &ElementMatrix, scale: f64) {
    if scale == 0.0 {
        return;
    }
    for a in 0..4 {
        let Some(i) = dofs[a] else { continue };
        for b in 0..4 {
            if let Some(j) = dofs[b] {
                entries.push((i, j, scale * m[a][b]));
            }
        }
    }
}

/// Triplets `(row, col, value)` of a matrix under assembly.
type Entries = Vec<(usize, usize, f64)>;

/// Section scale α of each element, sampled at its midpoint.
fn element_alpha(spec: &BeamSpec, elements: &[MeshElement]) -> Vec<f64> {
    elements
        .iter()
        .map(|e| spec.section_scale.as_ref().map_or(1.0, |a| a.at(e.x_start + 0.5 * e.length)))
        .collect()
}

/// Mass and stiffness entries of one beam's elements (mass × α², stiffness × α⁴).
fn element_entries(spec: &BeamSpec, elements: &[MeshElement], alpha: &[f64]) -> (Entries, Entries) {
    let (mut m, mut k) = (Vec::new(), Vec::new());
    for (e, &a) in elements.iter().zip(alpha) {
        scatter(&mut m, &e.dofs, &spec.element.mass(e.length), a * a);
        scatter(&mut k, &e.dofs, &spec.element.stiffness(e.length), a.powi(4));
    }
    (m, k)
}

impl StructuralModel {
    /// Meshes and assembles beams alone (see [`StructuralModel::assemble_input`]).
    pub fn assemble(specs: &[BeamSpec]) -> Result<Self, ModelError> {
        Self::assemble_input(&StructureInput { beams: specs.to_vec(), ..Default::default() })
    }

    /// Meshes and assembles beams, point masses and connections. Checks the beam
    /// descriptions first and reports every problem found.
    ///
    /// The steps: number the DOFs of beams, point masses and vehicles (vehicles last); add
    /// the entries of each subsystem to the triplets of M, K and C; then renumber every DOF
    /// by x for a narrow band. Entries are added subsystem by subsystem in this fixed order,
    /// so entries shared by two subsystems are always summed the same way.
    pub fn assemble_input(input: &StructureInput) -> Result<Self, ModelError> {
        let mut issues = Vec::new();
        for (i, b) in input.beams.iter().enumerate() {
            issues.extend(b.validate(&input.beam_key(i)));
        }
        if !issues.is_empty() {
            return Err(ModelError::Invalid(issues));
        }
        let mut labels = Vec::new();
        let meshes: Vec<BeamMesh> =
            input.beams.iter().enumerate().map(|(i, spec)| mesh_beam(spec, i, &mut labels)).collect();
        let mut masses = number_masses(input, &mut labels);
        let vehicle_dofs = number_vehicles(input, &mut labels);
        let n = labels.len();

        let mut t = Triplets { track_mass: input.rayleigh.track.mass, ..Triplets::default() };
        vehicle_entries(input, &vehicle_dofs, &mut t);
        let mut beams = beam_entries(input, meshes, &mut t)?;
        for p in &masses {
            t.mass(p.dof, p.dof, p.mass);
        }
        let mut connections = ConnectionSet {
            laws: input.laws.clone(),
            layers: input.layers.clone(),
            rayleigh_stiffness: input.rayleigh.track.stiffness,
            ..Default::default()
        };
        let mut terms = Vec::new();
        for c in &input.connections {
            terms.clear();
            attach_terms(&beams, &masses, c.lower, 1.0, &mut terms);
            attach_terms(&beams, &masses, c.upper, -1.0, &mut terms);
            connections.push(c.item.clone(), &terms);
        }
        connections.reference_entries(&mut t.k, &mut t.c);
        inertia_entries(input, &beams, &masses, &mut t);
        // Rayleigh damping of the whole system, last: over every mass and stiffness entry
        // assembled above (beams, springs, masses, layers at their reference, vehicles).
        let system = input.rayleigh.system;
        for (coefficient, entries) in [(system.mass, &t.m), (system.stiffness, &t.k)] {
            if coefficient != 0.0 {
                let scaled: Vec<_> = entries.iter().map(|&(i, j, v)| (i, j, coefficient * v)).collect();
                t.c.extend(scaled);
            }
        }

        let (order, new_index) = numbering_by_x(&labels);
        for e in [&mut t.m, &mut t.k, &mut t.c] {
            e.iter_mut().for_each(|t| (t.0, t.1) = (new_index[t.0], new_index[t.1]));
        }
        for b in &mut beams {
            for e in &mut b.elements {
                e.dofs.iter_mut().flatten().for_each(|d| *d = new_index[*d]);
            }
        }
        masses.iter_mut().for_each(|p| p.dof = new_index[p.dof]);
        connections.terms.iter_mut().for_each(|t| t.0 = new_index[t.0]);
        let dofs = order.iter().map(|&old| labels[old].clone()).collect();
        let vehicles = mount_vehicles(input, &vehicle_dofs, &new_index);

        Ok(Self {
            beams,
            mass: sparse_from_triplets(n, &t.m)?,
            damping: sparse_from_triplets(n, &t.c)?,
            stiffness: sparse_from_triplets(n, &t.k)?,
            dofs,
            masses,
            connections,
            vehicles,
            contact: input.contact.clone(),
        })
    }

    /// Number of free degrees of freedom.
    pub fn dim(&self) -> usize {
        self.dofs.len()
    }

    /// Index of the beam named `name`.
    pub fn beam_index(&self, name: &str) -> Option<usize> {
        self.beams.iter().position(|b| b.name == name)
    }

    /// Adds a vertical point force `fz` (N, positive up) at global `x` on beam `beam` to the
    /// load vector `f`, distributed with the element's shape functions (work-equivalent).
    /// Returns `false` (and adds nothing) when `x` is off the beam.
    pub fn add_point_force(&self, beam: usize, x: f64, fz: f64, f: &mut [f64]) -> bool {
        let b = &self.beams[beam];
        let Some((ei, xi)) = b.locate(x) else {
            return false;
        };
        let e = &b.elements[ei];
        let n = b.element.displacement_weights(xi, e.length);
        for (d, w) in e.dofs.iter().zip(n) {
            if let Some(d) = d {
                f[*d] += fz * w;
            }
        }
        true
    }

    /// Readable description of a degree of freedom: subsystem, x, component.
    pub fn describe_dof(&self, dof: usize) -> String {
        match self.dofs.get(dof) {
            Some(DofLabel { owner: Owner::Beam(b), x, component }) => {
                format!("beam `{}`, x = {x:.3} m, {component}", self.beams[*b].name)
            }
            Some(DofLabel { owner: Owner::Mass(m), x, .. }) => {
                format!("{} mass at x = {x:.3} m", self.masses[*m].group)
            }
            Some(DofLabel { owner: Owner::Vehicle(v, j), .. }) => match self.vehicles.get(*v) {
                Some(veh) => format!("vehicle `{}`, {}", veh.name, veh.names[*j]),
                None => format!("vehicle {v}, DOF {j}"),
            },
            None => format!("dof {dof}"),
        }
    }

    /// Shape-function weights `(dof, weight)` of the displacement of beam `beam` at `x`.
    pub fn beam_point_terms(&self, beam: usize, x: f64) -> Option<Vec<(usize, f64)>> {
        let mut t = Vec::new();
        beam_terms(&self.beams[beam], x, 1.0, &mut t).then_some(t)
    }

    /// The gravity load `−g M e` (N), e = 1 on every vertical-displacement DOF: the
    /// consistent self-weight of beams and masses.
    pub fn gravity_load(&self, g: f64) -> Vec<f64> {
        let e: Vec<f64> = self
            .dofs
            .iter()
            .map(|l| if l.component == Component::Displacement { 1.0 } else { 0.0 })
            .collect();
        let mut f = vec![0.0; self.dim()];
        crate::linalg::mul_vec(&self.mass, &e, &mut f);
        f.iter_mut().for_each(|x| *x *= -g);
        f
    }

    /// The lowest `count` natural frequencies of the undamped structure, Hz.
    pub fn natural_frequencies(&self, count: usize) -> Result<Vec<f64>, ModelError> {
        let modes = lowest_modes(&self.stiffness, &self.mass, count)?;
        Ok(modes.omega_squared.iter().map(|w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)).collect())
    }
}

/// The triplets of M, K and C under assembly. A mass entry also adds its share of the
/// track's mass-proportional Rayleigh damping (`track_mass` × the entry) to C; the beams,
/// springs and vehicles add their own damping.
#[derive(Default)]
struct Triplets {
    m: Entries,
    k: Entries,
    c: Entries,
    track_mass: f64,
}

impl Triplets {
    /// A mass entry of the track (point masses, inertias at points, mass links).
    fn mass(&mut self, i: usize, j: usize, value: f64) {
        self.m.push((i, j, value));
        if self.track_mass != 0.0 {
            self.c.push((i, j, self.track_mass * value));
        }
    }
}

/// One DOF per point mass, after the beams'.
fn number_masses(input: &StructureInput, labels: &mut Vec<DofLabel>) -> Vec<PointMass> {
    let mut masses = Vec::new();
    for (i, (group, x, m)) in input.masses.iter().enumerate() {
        labels.push(DofLabel { owner: Owner::Mass(i), x: *x, component: Component::Displacement });
        masses.push(PointMass { group: group.clone(), x: *x, mass: *m, dof: labels.len() - 1 });
    }
    masses
}

/// The vehicles' DOFs, last (x = ∞ in the ordering): they couple only among themselves in M,
/// C and K, so they never widen the band. Returns each vehicle's first DOF.
fn number_vehicles(input: &StructureInput, labels: &mut Vec<DofLabel>) -> Vec<usize> {
    let mut first = Vec::new();
    for (vi, v) in input.vehicles.iter().enumerate() {
        first.push(labels.len());
        for j in 0..v.matrices.n {
            let component =
                if v.matrices.vertical[j] { Component::Displacement } else { Component::Rotation };
            labels.push(DofLabel { owner: Owner::Vehicle(vi, j), x: f64::INFINITY, component });
        }
    }
    first
}

/// The beams' element mass and stiffness, their supports' springs and dampers and their own
/// Rayleigh damping; returns the meshed beams.
fn beam_entries(
    input: &StructureInput,
    meshes: Vec<BeamMesh>,
    t: &mut Triplets,
) -> Result<Vec<MeshedBeam>, ModelError> {
    let mut beams = Vec::new();
    for (bi, (spec, mesh)) in input.beams.iter().zip(meshes).enumerate() {
        let alpha = element_alpha(spec, &mesh.elements);
        let (m_b, mut k_b) = element_entries(spec, &mesh.elements, &alpha);
        for &(d, k, _) in &mesh.springs {
            k_b.push((d, d, k));
        }
        let rayleigh = rayleigh_coefficients(spec, &input.beam_key(bi), &m_b, &k_b)?;
        // Only non-zero contributions: an undamped structure gets an empty C, which the
        // integrators then skip.
        for (coefficient, entries) in [(rayleigh.0, &m_b), (rayleigh.1, &k_b)] {
            if coefficient != 0.0 {
                t.c.extend(entries.iter().map(|&(i, j, v)| (i, j, coefficient * v)));
            }
        }
        t.c.extend(mesh.springs.iter().filter(|s| s.2 != 0.0).map(|&(d, _, c)| (d, d, c)));
        t.m.extend(m_b);
        t.k.extend(k_b);
        beams.push(MeshedBeam {
            name: spec.name.clone(),
            x0: spec.x0,
            length: spec.total_length(),
            elements: mesh.elements,
            element: spec.element.clone(),
            rayleigh,
            supports: mesh.supports,
            alpha,
        });
    }
    Ok(beams)
}

/// Masses at points of beams (a pad's or a sleeper's mass on the rail, lumped or consistent)
/// and mass links between two points, through the points' shape functions.
fn inertia_entries(input: &StructureInput, beams: &[MeshedBeam], masses: &[PointMass], t: &mut Triplets) {
    let (mut terms, mut other) = (Vec::new(), Vec::new());
    for &(at, m) in &input.inertias {
        terms.clear();
        attach_terms(beams, masses, at, 1.0, &mut terms);
        for &(i, wi) in &terms {
            for &(j, wj) in &terms {
                t.mass(i, j, m * wi * wj);
            }
        }
    }
    for &(a, b, m) in &input.mass_links {
        terms.clear();
        other.clear();
        attach_terms(beams, masses, a, 1.0, &mut terms);
        attach_terms(beams, masses, b, 1.0, &mut other);
        for &(i, wi) in &terms {
            for &(j, wj) in &other {
                for (r, c) in [(i, j), (j, i)] {
                    t.mass(r, c, m * wi * wj);
                }
            }
        }
    }
}

/// The vehicles' own mass, stiffness and damping, dense blocks at their DOFs from
/// `vehicle_dofs[v]` on (zeros left out).
fn vehicle_entries(input: &StructureInput, vehicle_dofs: &[usize], t: &mut Triplets) {
    for (v, &first) in input.vehicles.iter().zip(vehicle_dofs) {
        let m = &v.matrices;
        for i in 0..m.n {
            for j in 0..m.n {
                let (a, b) = (first + i, first + j);
                for (e, val) in [
                    (&mut t.m, m.mass[i * m.n + j]),
                    (&mut t.k, m.stiffness[i * m.n + j]),
                    (&mut t.c, m.damping[i * m.n + j]),
                ] {
                    if val != 0.0 {
                        e.push((a, b, val));
                    }
                }
            }
        }
    }
}

/// The DOFs numbered by x (stable: subsystem order breaks ties) for a narrow band: the old
/// index of each new one, and the new index of each old one.
fn numbering_by_x(labels: &[DofLabel]) -> (Vec<usize>, Vec<usize>) {
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by(|&a, &b| labels[a].x.total_cmp(&labels[b].x).then(a.cmp(&b)));
    let mut new_index = vec![0; labels.len()];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new;
    }
    (order, new_index)
}

/// The vehicles as mounted: their DOFs, wheels and body points in the final numbering, and
/// the nominal load per wheel (the vehicle's weight shared by its wheels).
fn mount_vehicles(
    input: &StructureInput,
    vehicle_dofs: &[usize],
    new_index: &[usize],
) -> Vec<MountedVehicle> {
    input
        .vehicles
        .iter()
        .zip(vehicle_dofs)
        .map(|(v, &first)| {
            let g = |j: usize| new_index[first + j];
            let wheels = v.matrices.wheels.iter().map(|&(j, off)| (g(j), off)).collect::<Vec<_>>();
            let nominal_load = (v.matrices.weight(v.gravity) - v.force) / wheels.len().max(1) as f64;
            MountedVehicle {
                name: v.name.clone(),
                dofs: (0..v.matrices.n).map(g).collect(),
                names: v.matrices.names.clone(),
                wheels,
                start: v.start,
                speed: v.speed,
                beam: v.beam,
                nominal_load,
                force: v.force,
                body_points: v
                    .matrices
                    .body_points
                    .iter()
                    .map(|(point, t)| (*point, t.iter().map(|&(j, w)| (g(j), w)).collect()))
                    .collect(),
            }
        })
        .collect()
}

/// Appends the closure terms of an attachment with sign `sign` (+1 lower, −1 upper).
fn attach_terms(
    beams: &[MeshedBeam],
    masses: &[PointMass],
    a: Attach,
    sign: f64,
    out: &mut Vec<(usize, f64)>,
) {
    match a {
        Attach::Ground => {}
        Attach::Mass(i) => out.push((masses[i].dof, sign)),
        Attach::Beam { beam, x } => {
            beam_terms(&beams[beam], x, sign, out);
        }
    }
}

/// Appends `sign · N(ξ)` on the DOFs of the element of `b` containing `x`.
fn beam_terms(b: &MeshedBeam, x: f64, sign: f64, out: &mut Vec<(usize, f64)>) -> bool {
    let Some((ei, xi)) = b.locate(x) else { return false };
    let e = &b.elements[ei];
    let n = b.element.displacement_weights(xi, e.length);
    for (d, w) in e.dofs.iter().zip(n) {
        if let Some(d) = d
            && w != 0.0
        {
            out.push((*d, sign * w));
        }
    }
    true
}

fn rayleigh_coefficients(
    spec: &BeamSpec,
    key: &KeyPath,
    m: &[(usize, usize, f64)],
    k: &[(usize, usize, f64)],
) -> Result<(f64, f64), ModelError> {
    let d: &Damping = &spec.damping;
    if let Some(ratio) = d.ratio.filter(|&r| r > 0.0) {
        let [i, j] = d.modes.unwrap_or([1, 2]);
        // Frequencies of this beam alone: its DOFs form a contiguous block.
        let dofs: Vec<usize> = m.iter().map(|e| e.0).collect();
        let (lo, hi) = (dofs.iter().copied().min().unwrap_or(0), dofs.iter().copied().max().unwrap_or(0));
        let nb = if dofs.is_empty() { 0 } else { hi - lo + 1 };
        let shift =
            |e: &[(usize, usize, f64)]| e.iter().map(|&(r, c, v)| (r - lo, c - lo, v)).collect::<Vec<_>>();
        let mb = sparse_from_triplets(nb, &shift(m))?;
        let kb = sparse_from_triplets(nb, &shift(k))?;
        let need = i.max(j);
        if need > nb {
            return Err(ModelError::Invalid(vec![Issue::new(
                key.key("damping").key("modes"),
                format!("mode {need} requested but the mesh has only {nb} degrees of freedom"),
            )]));
        }
        let modes = lowest_modes(&kb, &mb, need)?;
        let w = |k: usize| modes.omega_squared[k - 1].max(0.0).sqrt();
        Ok(Damping::rayleigh_for_ratio(ratio, w(i), w(j)))
    } else {
        Ok((d.mass_coefficient.unwrap_or(0.0), d.stiffness_coefficient.unwrap_or(0.0)))
    }
}
