//! A complete model: the assembled structure, its moving loads and its probes.

use serde::{Deserialize, Serialize};

use crate::assembly::StructuralModel;
use crate::beam::BeamSpec;
use crate::error::{Issue, KeyPath, ModelError, require_positive};
use crate::load::Load;
use crate::probe::{CompiledProbe, ProbeSpec};

/// The structure section of a scenario.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StructureSpec {
    /// The beams; each is meshed and assembled on its own degrees of freedom.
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
}

impl ModelSpec<'_> {
    /// Checks loads, speed and probes (beams are checked by the assembly).
    pub fn validate(&self) -> Vec<Issue> {
        let root = KeyPath::root();
        let mut v = Vec::new();
        require_positive(&mut v, root.key("speed"), self.speed, "speed (m/s)");
        if self.structure.beams.is_empty() {
            v.push(Issue::new(
                root.key("structure").key("beams"),
                "the structure needs at least one beam",
            ));
        }
        let names: Vec<&str> = self
            .structure
            .beams
            .iter()
            .map(|b| b.name.as_str())
            .collect();
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                v.push(Issue::new(
                    root.key("structure").key("beams").index(i).key("name"),
                    format!("duplicate beam name `{n}`"),
                ));
            }
        }
        for (i, l) in self.loads.iter().enumerate() {
            let p = root.key("loads").index(i);
            v.extend(l.validate(&p));
            if let Some(b) = l.beam() {
                if !names.contains(&b) {
                    v.push(Issue::new(
                        p.key("beam"),
                        format!("no beam named `{b}`; beams: {}", names.join(", ")),
                    ));
                }
            }
        }
        let mut seen = Vec::new();
        for (i, p) in self.probes.iter().enumerate() {
            if seen.contains(&p.name.as_str()) {
                v.push(Issue::new(
                    root.key("probes").index(i).key("name"),
                    format!("duplicate probe name `{}`", p.name),
                ));
            }
            if p.name.is_empty() || p.name.contains([',', '"', '\n']) {
                v.push(Issue::new(
                    root.key("probes").index(i).key("name"),
                    "probe names must be non-empty, without commas, quotes or newlines",
                ));
            }
            seen.push(&p.name);
            let at = root.key("probes").index(i);
            let beam = match &p.beam {
                Some(b) => match self.structure.beams.iter().find(|x| &x.name == b) {
                    Some(x) => Some(x),
                    None => {
                        v.push(Issue::new(
                            at.key("beam"),
                            format!("no beam named `{b}`; beams: {}", names.join(", ")),
                        ));
                        None
                    }
                },
                None => self.structure.beams.first(),
            };
            if let Some(b) = beam {
                let (a, e) = (b.x0, b.x0 + b.total_length());
                if !(p.x.is_finite() && p.x >= a && p.x <= e) {
                    v.push(Issue::new(
                        at.key("x"),
                        format!("x = {} m is off beam `{}` ([{a}, {e}] m)", p.x, b.name),
                    ));
                }
            }
        }
        v
    }

    /// Validates, assembles and compiles everything; all problems found are reported together.
    pub fn build(&self) -> Result<Model, ModelError> {
        let mut issues = self.validate();
        for (i, b) in self.structure.beams.iter().enumerate() {
            issues.extend(b.validate(&KeyPath::root().key("structure").key("beams").index(i)));
        }
        if !issues.is_empty() {
            return Err(ModelError::Invalid(issues));
        }
        let structure = StructuralModel::assemble(&self.structure.beams)?;
        let loads = self
            .loads
            .iter()
            .map(|l| BoundLoad {
                beam: l.beam().and_then(|b| structure.beam_index(b)).unwrap_or(0),
                load: l.clone(),
            })
            .collect();
        let mut probes = Vec::new();
        for (i, p) in self.probes.iter().enumerate() {
            match CompiledProbe::compile(p, &structure, &KeyPath::root().key("probes").index(i)) {
                Ok(c) => probes.push(c),
                Err(e) => issues.push(e),
            }
        }
        if !issues.is_empty() {
            return Err(ModelError::Invalid(issues));
        }
        Ok(Model {
            structure,
            loads,
            speed: self.speed,
            probes,
        })
    }
}

impl Model {
    /// Writes the external load vector at time `t` into `f` (overwriting it). Allocation-free.
    pub fn external_force(&self, t: f64, f: &mut [f64]) {
        f.iter_mut().for_each(|x| *x = 0.0);
        let advance = self.speed * t;
        for bl in &self.loads {
            let lead = bl.load.start() + advance;
            for (k, &off) in bl.load.offsets().iter().enumerate() {
                let x = lead - off;
                let b = &self.structure.beams[bl.beam];
                if x >= b.x0 && x <= b.x0 + b.length {
                    self.structure
                        .add_point_force(bl.beam, x, bl.load.force(k, t), f);
                }
            }
        }
    }

    /// Time at which the last axle of every load has left the end of its beam, s.
    pub fn exit_time(&self) -> f64 {
        self.loads
            .iter()
            .map(|bl| {
                let b = &self.structure.beams[bl.beam];
                let last = bl.load.offsets().iter().copied().fold(0.0, f64::max);
                (b.x0 + b.length - bl.load.start() + last) / self.speed
            })
            .fold(0.0, f64::max)
    }
}
