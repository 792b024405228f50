//! A measured rail-top profile read from a CSV file.

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath};
use crate::register_plugin;

use super::Irregularity;
use crate::vehicle::kinds;

/// A measured rail-top profile from a CSV file of `x,z` rows (m, m; a header row is allowed),
/// interpolated linearly and 0 outside the measured range. A relative `file` is read from the
/// working directory. The file is read once, when the scenario is validated.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MeasuredProfile {
    /// CSV file with `x,z` rows, m.
    pub file: String,
    #[serde(skip)]
    #[schemars(skip)]
    points: std::sync::OnceLock<Result<Vec<(f64, f64)>, String>>,
}

impl MeasuredProfile {
    /// A profile read from `file`.
    pub fn new(file: impl Into<String>) -> Self {
        Self { file: file.into(), points: std::sync::OnceLock::new() }
    }

    /// Spacing of the rows around x, m (the default difference step where there are none).
    fn spacing(&self, x: f64) -> f64 {
        let Ok(p) = self.points() else { return super::DERIVATIVE_STEP };
        let i = p.partition_point(|q| q.0 <= x).clamp(1, p.len() - 1);
        p[i].0 - p[i - 1].0
    }

    fn points(&self) -> &Result<Vec<(f64, f64)>, String> {
        self.points.get_or_init(|| {
            let text = std::fs::read_to_string(&self.file)
                .map_err(|e| format!("cannot read `{}`: {e}", self.file))?;
            let mut pts = Vec::new();
            let mut header_seen = false;
            for row in crate::csv_input::rows(&text) {
                let (line, record) = row.map_err(|e| format!("`{}` {e}", self.file))?;
                let cells: Vec<&str> = record.iter().collect();
                let found = cells.join(",");
                let numbers = match cells.as_slice() {
                    [x, z] => (x.parse::<f64>(), z.parse::<f64>()),
                    _ => {
                        return Err(format!(
                            "`{}` line {line}: expected `x,z` (two cells), found `{found}`",
                            self.file
                        ));
                    }
                };
                match numbers {
                    (Ok(x), Ok(z)) if x.is_finite() && z.is_finite() => pts.push((x, z)),
                    // `NaN` and `inf` parse as numbers: a hole in a measurement, never a header.
                    (Ok(_), Ok(_)) => {
                        return Err(format!(
                            "`{}` line {line}: x and z must be finite numbers (m), found `{found}`",
                            self.file
                        ));
                    }
                    // One header row, before the first numbers.
                    _ if pts.is_empty() && !header_seen => header_seen = true,
                    _ => {
                        return Err(format!("`{}` line {line}: expected `x,z`, found `{found}`", self.file));
                    }
                }
            }
            if pts.len() < 2 || pts.windows(2).any(|w| w[1].0 <= w[0].0) {
                return Err(format!("`{}`: need at least two rows with increasing x", self.file));
            }
            Ok(pts)
        })
    }
}

#[typetag::serde(name = "measured")]
impl Irregularity for MeasuredProfile {
    fn elevation(&self, x: f64) -> f64 {
        let Ok(p) = self.points() else { return 0.0 };
        if !(x >= p[0].0 && x <= p[p.len() - 1].0) {
            return 0.0;
        }
        let i = p.partition_point(|q| q.0 <= x).clamp(1, p.len() - 1);
        let (a, b) = (p[i - 1], p[i]);
        a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
    }
    /// Central difference over the local row spacing: the rows' slopes interpolated.
    fn slope(&self, x: f64) -> f64 {
        let h = self.spacing(x);
        (self.elevation(x + h) - self.elevation(x - h)) / (2.0 * h)
    }
    /// Second difference over the local row spacing: on evenly spaced rows, the rows' second
    /// differences interpolated linearly (a polyline's own curvature is a row of spikes).
    fn curvature(&self, x: f64) -> f64 {
        let h = self.spacing(x);
        (self.elevation(x + h) - 2.0 * self.elevation(x) + self.elevation(x - h)) / (h * h)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        match self.points() {
            Ok(_) => vec![],
            Err(e) => vec![Issue::new(path.key("file"), e.clone())],
        }
    }
    fn resolve_paths(&mut self, base: &std::path::Path) {
        if std::path::Path::new(&self.file).is_relative() {
            self.file = base.join(&self.file).to_string_lossy().into_owned();
            self.points = std::sync::OnceLock::new();
        }
    }
}

register_plugin! {
    kind: kinds::IRREGULARITY,
    name: "measured",
    ty: MeasuredProfile,
    summary: "measured rail-top profile from a CSV file of x,z rows (m), linear between rows",
    example: r#"{ type = "measured", file = "profile.csv" }"#,
}
