//! The static analysis (`btcs static FILE --out DIR`): the nonlinear static equilibrium under
//! everything standing on the structure at t = 0 — self-weight, loads, vehicles on their
//! wheels — and the state along the whole structure there.
//!
//! It is the state a passage starts from ([`crate::Prepared::run`] solves the same problem
//! first), written out on its own: the rail's and decks' deflection lines and moments, the
//! force of every pad, ballast or bed support, every wheel load. The solve is Newton's
//! method with a line search on the tangent of the contacts and layers
//! (`btcs_integrators::static_equilibrium`, docs/time-integration.md): a tensionless bed
//! finds its contact pattern in a few iterations and stops at the round-off floor.
//!
//! Files (beside the provenance of every run directory):
//!
//! * `beams.csv` — `beam,x,displacement,rotation,moment` at every node of every beam
//!   (m, rad, N m: positive up, positive sagging);
//! * `layers.csv` — `layer,x,closure,force,load_per_metre,weight` at every support of every
//!   layer (m, N per support positive in compression, N/m of track);
//! * `wheels.csv` — `vehicle,wheel,x,force` (N), with vehicles;
//! * `summary.json` — `{"title", "analysis": "static", "beams": {NAME: {"min", "x_min",
//!   "max", "x_max", "moment_min", "moment_max", "unit"}}, "layers": {NAME: {"supports",
//!   "total" (N: Σ weight · force, the load it carries), "max", "x_max", "min", "x_min"}},
//!   "wheels": {"min", "max"}, "layout", "run": {"dofs", "wall_s"}, "warnings"}`.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::Path;

use btcs_model::static_profile::StaticProfile;
use serde_json::{Map, Value, json};

use crate::output::{Provenance, RunDirError, Staging};
use crate::pipeline::{Layout, Prepared, RunError};
use crate::table::TableWriter;

/// The static state of a scenario.
#[derive(Debug, Clone)]
pub struct StaticOutcome {
    /// The state along the structure.
    pub profile: StaticProfile,
    /// The displacements of every DOF, in the model's numbering.
    pub displacements: Vec<f64>,
    /// Where the vehicles, zones and controlling functions are.
    pub layout: Layout,
    /// Number of degrees of freedom.
    pub dofs: usize,
    /// Wall time of assembly and solve, s.
    pub wall_s: f64,
    /// What the set-up found doubtful.
    pub warnings: Vec<String>,
}

impl Prepared<'_> {
    /// The static equilibrium at t = 0 and the state along the structure there (whatever
    /// `analysis.static_initialisation` says: that switch is the dynamic run's).
    pub fn solve_static(self) -> Result<StaticOutcome, RunError> {
        let s = self.scenario();
        let u = btcs_integrators::static_equilibrium(&self.model, 0.0, s.analysis.solver)?;
        let profile = StaticProfile::of(&self.model, 0.0, &u).map_err(|i| RunError::Invalid(vec![i]))?;
        Ok(StaticOutcome {
            layout: Layout::of(&self.model, s),
            dofs: self.model.structure.dim(),
            profile,
            displacements: u,
            wall_s: self.elapsed(),
            warnings: self.warnings,
        })
    }
}

/// Validates, assembles and solves `scenario`'s static equilibrium.
pub fn static_analysis(scenario: &crate::Scenario) -> Result<StaticOutcome, RunError> {
    crate::prepare(scenario)?.solve_static()
}

/// Writes `beams.csv`.
pub fn write_beams(w: &mut dyn Write, p: &StaticProfile) -> std::io::Result<()> {
    let mut t = TableWriter::new(w);
    t.row(["beam", "x", "displacement", "rotation", "moment"])?;
    for b in &p.beams {
        for k in 0..b.x.len() {
            t.cell(&b.beam)?;
            for v in [b.x[k], b.displacement[k], b.rotation[k], b.moment[k]] {
                t.cell(v)?;
            }
            t.end_row()?;
        }
    }
    t.flush()
}

/// Writes `layers.csv`.
pub fn write_layers(w: &mut dyn Write, p: &StaticProfile) -> std::io::Result<()> {
    let mut t = TableWriter::new(w);
    t.row(["layer", "x", "closure", "force", "load_per_metre", "weight"])?;
    for l in &p.layers {
        t.cell(&l.layer)?;
        for v in [l.x, l.closure, l.force, l.load_per_metre, l.weight] {
            t.cell(v)?;
        }
        t.end_row()?;
    }
    t.flush()
}

/// Writes `wheels.csv`.
pub fn write_wheels(w: &mut dyn Write, p: &StaticProfile) -> std::io::Result<()> {
    let mut t = TableWriter::new(w);
    t.row(["vehicle", "wheel", "x", "force"])?;
    for l in &p.wheels {
        t.cell(&l.vehicle)?;
        t.cell(l.wheel)?;
        t.cell(l.x)?;
        t.cell(l.force)?;
        t.end_row()?;
    }
    t.flush()
}

/// The index and value of the extreme of `v` by `better` (the first on ties).
fn extreme(v: &[f64], better: impl Fn(f64, f64) -> bool) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (i, &x) in v.iter().enumerate() {
        if best.is_none_or(|(_, b)| better(x, b)) {
            best = Some((i, x));
        }
    }
    best
}

/// The static `summary.json` document.
pub fn summary(outcome: &StaticOutcome, title: &str) -> Value {
    let p = &outcome.profile;
    let mut beams = Map::new();
    for b in &p.beams {
        let (Some((lo, min)), Some((hi, max))) =
            (extreme(&b.displacement, |a, b| a < b), extreme(&b.displacement, |a, b| a > b))
        else {
            continue;
        };
        let moment_min = extreme(&b.moment, |a, b| a < b).map_or(0.0, |m| m.1);
        let moment_max = extreme(&b.moment, |a, b| a > b).map_or(0.0, |m| m.1);
        beams.insert(
            b.beam.clone(),
            json!({"min": min, "x_min": b.x[lo], "max": max, "x_max": b.x[hi],
                   "moment_min": moment_min, "moment_max": moment_max, "unit": "m"}),
        );
    }
    let mut layers = Map::new();
    for (name, total) in p.layer_totals() {
        let mine: Vec<&btcs_model::static_profile::LayerSupport> =
            p.layers.iter().filter(|l| l.layer == name).collect();
        let forces: Vec<f64> = mine.iter().map(|l| l.force).collect();
        let (Some((lo, min)), Some((hi, max))) =
            (extreme(&forces, |a, b| a < b), extreme(&forces, |a, b| a > b))
        else {
            continue;
        };
        layers.insert(
            name,
            json!({"supports": mine.len(), "total": total, "max": max, "x_max": mine[hi].x,
                   "min": min, "x_min": mine[lo].x, "unit": "N"}),
        );
    }
    let forces: Vec<f64> = p.wheels.iter().map(|w| w.force).collect();
    let mut doc = json!({
        "title": title,
        "analysis": "static",
        "beams": beams,
        "layers": layers,
        "layout": serde_json::to_value(&outcome.layout).unwrap_or(Value::Null),
        "run": {"dofs": outcome.dofs, "wall_s": outcome.wall_s},
    });
    if let (Some((_, min)), Some((_, max))) = (extreme(&forces, |a, b| a < b), extreme(&forces, |a, b| a > b))
    {
        doc["wheels"] = json!({"min": min, "max": max, "unit": "N"});
    }
    if !outcome.warnings.is_empty() {
        doc["warnings"] = json!(outcome.warnings);
    }
    doc
}

/// Solves `prepared`'s static equilibrium into `dir` atomically (the provenance, the three
/// tables, `summary.json`), as `btcs static` does. Take the directory's lock first
/// ([`crate::out_dir::Lock`]).
pub fn static_into(
    prepared: Prepared,
    dir: &Path,
    provenance: &Provenance,
) -> Result<StaticOutcome, RunDirError> {
    let cannot_write = |source| RunDirError::Write { dir: dir.to_path_buf(), source };
    let staging = Staging::begin(dir).map_err(cannot_write)?;
    provenance.write(staging.path()).map_err(cannot_write)?;
    let outcome = prepared.solve_static()?;
    write_files(staging.path(), &outcome, &provenance.scenario.title).map_err(cannot_write)?;
    staging.commit().map_err(cannot_write)?;
    Ok(outcome)
}

/// Writes one table of a static profile.
type TableFn = fn(&mut dyn Write, &StaticProfile) -> std::io::Result<()>;

fn write_files(dir: &Path, outcome: &StaticOutcome, title: &str) -> std::io::Result<()> {
    let p = &outcome.profile;
    let tables: [(&str, TableFn, bool); 3] = [
        ("beams.csv", write_beams, true),
        ("layers.csv", write_layers, !p.layers.is_empty()),
        ("wheels.csv", write_wheels, !p.wheels.is_empty()),
    ];
    for (name, write, wanted) in tables {
        if wanted {
            let mut f = BufWriter::new(fs::File::create(dir.join(name))?);
            write(&mut f, p)?;
            f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        }
    }
    let mut s = fs::File::create(dir.join("summary.json"))?;
    serde_json::to_writer_pretty(&mut s, &summary(outcome, title))?;
    writeln!(s)?;
    s.sync_all()
}
