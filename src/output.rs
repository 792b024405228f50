//! The output contract: `DIR/histories.csv` and `DIR/summary.json`, written atomically.
//!
//! * `histories.csv` — header `t` then one column per probe; SI units; one row per recorded
//!   step; numbers in Rust's shortest round-trip form.
//! * `summary.json` — `{"title", "probes": {NAME: {"max", "min", "t_max", "t_min", "rms",
//!   "unit"}}, "criteria": {NAME: {"value", "unit", "type", "channels" (what it read),
//!   "window" ([t_from, t_to] s, when it reads part of the run), "channel_windows" ({CHANNEL:
//!   [t_from, t_to]}, each channel's own with `window = "each-in-zone"`), "cutoff_hz" (when it
//!   low-pass filters)}}, "constraints": {NAME: {"criterion",
//!   "value", "unit", "kind" ("lower"/"upper"), "limit", "margin" (≥ 0 when satisfied),
//!   "pass"}}, "feasible" (every constraint passes), "envelopes": {NAME: {"unit", "points",
//!   "max", "x_max", "t_max", "min", "x_min", "t_min"}}, "run": {"dofs", "steps", "dt", "duration",
//!   "integrator", "solver", "iterations", "column_solves", "active_points", "refactorisations",
//!   "cluster_factorisations", "newton_iterations", "subdivided_steps", "wall_s"}, "warnings"
//!   (sentences, only when the set-up found something
//!   doubtful, e.g. a contact oscillation the time step does not resolve),
//!   "layout": {"vehicles": [{"name", "start", "speed", "wheels"}], "zones", "zone_of_interest", "passage",
//!   "gamma_layer", "supports": [[x, γ, δ]] (at every support of the layer γ multiplies),
//!   "sections": [[x, α]], "share"}}`.
//! * `envelopes.csv`, `snapshots.csv` — with `[[envelopes]]` (and their `snapshots`).
//!
//! With them, [`Provenance`] writes what the run came from (`input/`, `provenance.json`).
//!
//! `btcs simulate` streams `histories.csv` into the staging directory as the run records
//! ([`Staging`], [`CsvSink`]), so that a killed run leaves a readable prefix there, marked
//! [`INCOMPLETE`].
//!
//! Both files are written into a fresh sibling directory which is renamed onto `DIR` only
//! when complete, so a failed or killed run never leaves a partial `DIR`; an existing `DIR`
//! is replaced only once the new one is whole, and only when it is a previous btcs output
//! (`out_dir.rs`: the marker file `.btcs-output`, written into every output).

use std::fs;
use std::io::{BufWriter, Write};
use std::path::Path;

use serde_json::{Map, Value, json};

use crate::pipeline::Outcome;
use crate::table::TableWriter;

/// Writes `histories.csv`.
pub fn write_histories(w: &mut dyn Write, outcome: &Outcome) -> std::io::Result<()> {
    let r = &outcome.response;
    let mut t = TableWriter::new(w);
    history_header(&mut t, r)?;
    for i in 0..r.time.len() {
        history_row(&mut t, r, i)?;
    }
    t.flush()
}

/// `t` and the channel names.
fn history_header<W: Write>(t: &mut TableWriter<W>, r: &btcs_model::Response) -> std::io::Result<()> {
    t.row(std::iter::once("t").chain(r.channels.iter().map(|c| c.name.as_str())))
}

/// Record `i`: its time and every channel's value.
fn history_row<W: Write>(t: &mut TableWriter<W>, r: &btcs_model::Response, i: usize) -> std::io::Result<()> {
    t.cell(r.time[i])?;
    for c in &r.channels {
        t.cell(c.values[i])?;
    }
    t.end_row()
}

/// Writes `envelopes.csv`: `envelope,x,max,t_max,min,t_min`, one row per point of each
/// envelope, in scenario order and by x.
pub fn write_envelopes(w: &mut dyn Write, outcome: &Outcome) -> std::io::Result<()> {
    let mut t = TableWriter::new(w);
    t.row(["envelope", "x", "max", "t_max", "min", "t_min"])?;
    for e in &outcome.envelopes {
        for k in 0..e.x.len() {
            t.cell(&e.name)?;
            for v in [e.x[k], e.max[k], e.t_max[k], e.min[k], e.t_min[k]] {
                t.cell(v)?;
            }
            t.end_row()?;
        }
    }
    t.flush()
}

/// Writes `snapshots.csv`: `envelope,requested,time,x,value`, one row per point of each
/// snapshot (the envelopes' points at the step nearest to each requested time), in scenario
/// order, by time as requested, then by x.
pub fn write_snapshots(w: &mut dyn Write, outcome: &Outcome) -> std::io::Result<()> {
    let mut t = TableWriter::new(w);
    t.row(["envelope", "requested", "time", "x", "value"])?;
    for e in &outcome.envelopes {
        for snap in &e.snapshots {
            for (x, value) in e.x.iter().zip(&snap.values) {
                t.cell(&e.name)?;
                for v in [snap.requested, snap.time, *x, *value] {
                    t.cell(v)?;
                }
                t.end_row()?;
            }
        }
    }
    t.flush()
}

/// The `summary.json` document.
pub fn summary(outcome: &Outcome, title: &str) -> Value {
    let r = &outcome.response;
    let mut probes = Map::new();
    for c in &r.channels {
        if let Some(s) = btcs_criteria::statistics(&r.time, &c.values) {
            probes.insert(
                c.name.clone(),
                json!({"max": s.max, "min": s.min, "t_max": s.t_max, "t_min": s.t_min, "rms": s.rms, "unit": c.unit}),
            );
        }
    }
    let mut criteria = Map::new();
    let mut constraints = Map::new();
    for c in &outcome.criteria {
        let mut entry =
            json!({"value": c.value, "unit": c.unit, "type": c.kind, "channels": c.basis.channels});
        if let Some(w) = c.basis.window {
            entry["window"] = json!(w);
        }
        if let Some(f) = c.basis.cutoff {
            entry["cutoff_hz"] = json!(f);
        }
        if !c.basis.channel_windows.is_empty() {
            // Each channel's own window (`window = "each-in-zone"`), by channel name.
            let each: Map<String, Value> = c
                .basis
                .channels
                .iter()
                .zip(&c.basis.channel_windows)
                .filter_map(|(n, w)| w.map(|w| (n.clone(), json!(w))))
                .collect();
            entry["channel_windows"] = Value::Object(each);
        }
        criteria.insert(c.name.clone(), entry);
        for check in c.limits.check(c.value) {
            let key = if c.limits.lower.is_some() && c.limits.upper.is_some() {
                format!("{}.{}", c.name, check.kind.name())
            } else {
                c.name.clone()
            };
            constraints.insert(
                key,
                json!({"criterion": c.name, "value": c.value, "unit": c.unit, "kind": check.kind,
                       "limit": check.limit, "margin": check.margin, "pass": check.pass}),
            );
        }
    }
    let mut envelopes = Map::new();
    for e in &outcome.envelopes {
        // The extremes over all points, with where and when.
        let (mut hi, mut lo) = (0, 0);
        for k in 0..e.x.len() {
            if e.max[k] > e.max[hi] {
                hi = k;
            }
            if e.min[k] < e.min[lo] {
                lo = k;
            }
        }
        envelopes.insert(
            e.name.clone(),
            json!({"unit": e.unit, "points": e.x.len(),
                   "max": e.max[hi], "x_max": e.x[hi], "t_max": e.t_max[hi],
                   "min": e.min[lo], "x_min": e.x[lo], "t_min": e.t_min[lo]}),
        );
    }
    let all_pass = constraints.values().all(|c| c["pass"] == Value::Bool(true));
    let mut doc = json!({
        "title": title,
        "probes": probes,
        "criteria": criteria,
        "constraints": constraints,
        "feasible": all_pass,
        "envelopes": envelopes,
        "layout": serde_json::to_value(&outcome.layout).unwrap_or(Value::Null),
        "run": serde_json::to_value(&outcome.run).unwrap_or(Value::Null),
    });
    if !outcome.warnings.is_empty() {
        doc["warnings"] = json!(outcome.warnings);
    }
    doc
}

/// Where a run came from, written beside its results (by [`Provenance::write`]) so that a run
/// directory can be cited and reproduced on its own:
///
/// * `input/<file name>` — the scenario file's bytes as they were read;
/// * `input/scenario-as-run.json` — the scenario as it ran, overrides applied (`btcs simulate`
///   accepts it as it is);
/// * `provenance.json` — `{"btcs_version", "scenario_file", "overrides", "arguments"}`.
///
/// No clock time is written: the same scenario gives the same directory, byte for byte.
pub struct Provenance<'a> {
    /// The scenario as it ran.
    pub scenario: &'a crate::Scenario,
    /// The file it was read from, if any.
    pub source: Option<&'a Path>,
    /// The overrides applied after reading (`--set` arguments, as given).
    pub overrides: &'a [String],
}

impl Provenance<'_> {
    /// Writes the files listed above into `dir`.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let input = dir.join("input");
        fs::create_dir_all(&input)?;
        if let Some(src) = self.source {
            let name = src.file_name().map_or_else(|| "scenario.toml".into(), |n| n.to_os_string());
            fs::write(input.join(name), fs::read(src)?)?;
        }
        let mut f = fs::File::create(input.join("scenario-as-run.json"))?;
        serde_json::to_writer_pretty(&mut f, self.scenario)?;
        writeln!(f)?;
        let doc = json!({
            "btcs_version": env!("CARGO_PKG_VERSION"),
            "scenario_file": self.source.map(|p| p.display().to_string()),
            "overrides": self.overrides,
            "arguments": std::env::args().collect::<Vec<_>>(),
        });
        let mut f = fs::File::create(dir.join("provenance.json"))?;
        serde_json::to_writer_pretty(&mut f, &doc)?;
        writeln!(f)
    }
}

/// Writes both files to `dir` atomically (see the module docs).
pub fn write_run(dir: &Path, outcome: &Outcome, title: &str) -> std::io::Result<()> {
    write_run_with(dir, outcome, title, |_| Ok(()))
}

/// As [`write_run`], with `extra` adding files (figures, a report) to the directory before it
/// is renamed into place: they appear with the results or not at all.
pub fn write_run_with(
    dir: &Path,
    outcome: &Outcome,
    title: &str,
    extra: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let staging = Staging::begin(dir)?;
    let mut h = BufWriter::new(fs::File::create(staging.path().join("histories.csv"))?);
    write_histories(&mut h, outcome)?;
    h.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    finish_run(staging, outcome, title, extra)
}

/// Completes a run staged with [`Staging::begin`] whose `histories.csv` is already there
/// (streamed by a [`CsvSink`]): writes `summary.json`, lets `extra` add files, and renames
/// the whole onto its directory.
pub fn finish_run(
    staging: Staging,
    outcome: &Outcome,
    title: &str,
    extra: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let summary = summary(outcome, title);
    if !outcome.envelopes.is_empty() {
        let mut e = BufWriter::new(fs::File::create(staging.path().join("envelopes.csv"))?);
        write_envelopes(&mut e, outcome)?;
        e.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    }
    if outcome.envelopes.iter().any(|e| !e.snapshots.is_empty()) {
        let mut f = BufWriter::new(fs::File::create(staging.path().join("snapshots.csv"))?);
        write_snapshots(&mut f, outcome)?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    }
    let mut s = fs::File::create(staging.path().join("summary.json"))?;
    serde_json::to_writer_pretty(&mut s, &summary)?;
    writeln!(s)?;
    s.sync_all()?;
    extra(staging.path())?;
    staging.commit()
}

/// Why a run into an output directory failed.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// The directory or one of its files could not be written.
    #[error("cannot write results to {}: {source}", .dir.display())]
    Write {
        /// The output directory.
        dir: std::path::PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// The run itself failed.
    #[error(transparent)]
    Run(#[from] crate::RunError),
}

/// Runs `prepared` into `dir` as `btcs simulate` does: staged beside `dir` from the start —
/// the provenance first, then the histories as they are recorded ([`CsvSink`]), so that a
/// killed run leaves a readable, marked prefix — then `summary.json`, the files `extra` adds
/// (figures, another format), and the rename onto `dir`. `observer` sees every step. Take
/// the directory's lock first ([`crate::out_dir::Lock`]).
pub fn run_into(
    prepared: crate::Prepared,
    dir: &Path,
    provenance: &Provenance,
    observer: &mut dyn btcs_integrators::Observer,
    extra: impl FnOnce(&Path, &Outcome) -> std::io::Result<()>,
) -> Result<Outcome, RunDirError> {
    let cannot_write = |source| RunDirError::Write { dir: dir.to_path_buf(), source };
    let staging = Staging::begin(dir).map_err(cannot_write)?;
    provenance.write(staging.path()).map_err(cannot_write)?;
    let mut sink = CsvSink::create(&staging.path().join("histories.csv")).map_err(cannot_write)?;
    let outcome = prepared.run_streaming(observer, Some(&mut sink))?;
    finish_run(staging, &outcome, &provenance.scenario.title, |tmp| extra(tmp, &outcome))
        .map_err(cannot_write)?;
    Ok(outcome)
}

/// Fills a temporary sibling of `dir` with `fill` (and the [`crate::out_dir::MARKER`]), then
/// renames it onto `dir` ([`Staging`]).
pub fn write_dir_atomically(
    dir: &Path,
    fill: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let staging = Staging::begin(dir)?;
    fill(staging.path())?;
    staging.commit()
}

/// The note in a staging directory until it is complete.
pub const INCOMPLETE: &str = "INCOMPLETE";

/// An output directory being written: a fresh sibling `.NAME.partial-<process>-<ns>` of `dir`
/// that becomes `dir` by [`commit`](Self::commit). `dir` is replaced only if it is a previous
/// btcs output ([`crate::out_dir::check`]) and no other live run holds its lock. Until the
/// commit the staging directory holds the note [`INCOMPLETE`]: a run killed while streaming
/// its histories leaves a readable prefix there (whole rows), marked as such, and `dir`
/// untouched; the next run into `dir` removes it. Dropped without a commit (an error), the
/// staging directory is removed.
pub struct Staging {
    dir: std::path::PathBuf,
    tmp: std::path::PathBuf,
    tag: String,
    committed: bool,
}

impl Staging {
    /// Checks `dir` and creates its staging directory.
    pub fn begin(dir: &Path) -> std::io::Result<Self> {
        crate::out_dir::check(dir, &[]).map_err(std::io::Error::other)?;
        if let Some(pid) = crate::out_dir::held_by_another(dir) {
            return Err(std::io::Error::other(format!(
                "--out {}: another btcs run (process {pid}) is writing it",
                dir.display()
            )));
        }
        if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            fs::create_dir_all(parent)?;
        }
        let tag = format!(
            "{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos())
                .unwrap_or(0)
        );
        let tmp = crate::out_dir::sibling(dir, &format!("partial-{tag}"));
        fs::create_dir(&tmp)?;
        let staging = Self { dir: dir.to_path_buf(), tmp, tag, committed: false };
        fs::write(
            staging.tmp.join(crate::out_dir::MARKER),
            "written by btcs: this directory may be replaced by a later run\n",
        )?;
        fs::write(
            staging.tmp.join(INCOMPLETE),
            format!(
                "This run of btcs into {} has not finished (or was stopped): histories.csv holds \
                 the records made so far, in whole rows, and summary.json is not written yet. \
                 The next btcs run into that directory removes this one.\n",
                dir.display()
            ),
        )?;
        Ok(staging)
    }

    /// The staging directory, to write into.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Removes the [`INCOMPLETE`] note and renames the staging directory onto `dir`
    /// (a previous `dir` moved aside first and removed after).
    pub fn commit(mut self) -> std::io::Result<()> {
        fs::remove_file(self.tmp.join(INCOMPLETE))?;
        if self.dir.exists() {
            let old = crate::out_dir::sibling(&self.dir, &format!("old-{}", self.tag));
            fs::rename(&self.dir, &old)?;
            if let Err(e) = fs::rename(&self.tmp, &self.dir) {
                let _ = fs::rename(&old, &self.dir);
                return Err(e);
            }
            let _ = fs::remove_dir_all(&old);
        } else {
            fs::rename(&self.tmp, &self.dir)?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Streams `histories.csv` as the run records it ([`crate::pipeline::RecordSink`]), in the
/// format of [`write_histories`]. Rows are collected and written in whole rows, some 64 KiB
/// at a time, so that a killed run's file ends on a complete row.
pub struct CsvSink {
    table: Option<TableWriter<WholeRows>>,
}

/// The file under a [`CsvSink`]: what the CSV writer hands it is held until a row is complete
/// (the sink flushes after every row) and written once 64 KiB have gathered.
struct WholeRows {
    file: fs::File,
    pending: Vec<u8>,
}

impl WholeRows {
    /// Rows written together, bytes.
    const CHUNK: usize = 64 * 1024;
}

impl Write for WholeRows {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.pending.extend_from_slice(buf);
        Ok(buf.len())
    }
    /// Called after every complete row: writes the gathered rows once there are enough.
    fn flush(&mut self) -> std::io::Result<()> {
        if self.pending.len() >= Self::CHUNK {
            self.file.write_all(&self.pending)?;
            self.pending.clear();
        }
        Ok(())
    }
}

impl CsvSink {
    /// Creates `path`.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let file = fs::File::create(path)?;
        let rows = WholeRows { file, pending: Vec::with_capacity(2 * WholeRows::CHUNK) };
        Ok(Self { table: Some(TableWriter::new(rows)) })
    }

    fn table(&mut self) -> std::io::Result<&mut TableWriter<WholeRows>> {
        self.table.as_mut().ok_or_else(|| std::io::Error::other("histories.csv is already closed"))
    }
}

impl crate::pipeline::RecordSink for CsvSink {
    fn begin(&mut self, response: &btcs_model::Response) -> std::io::Result<()> {
        let t = self.table()?;
        history_header(t, response)?;
        t.flush()
    }
    fn record(&mut self, response: &btcs_model::Response, i: usize) -> std::io::Result<()> {
        let t = self.table()?;
        history_row(t, response, i)?;
        t.flush()
    }
    fn end(&mut self) -> std::io::Result<()> {
        let Some(t) = self.table.take() else { return Ok(()) };
        let mut rows = t.into_inner()?;
        rows.file.write_all(&rows.pending)?;
        rows.file.sync_all()
    }
}
