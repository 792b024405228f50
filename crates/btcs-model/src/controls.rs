//! Controlling functions: properties that vary along the track but not in time.
//!
//! The reference paper's (Poliakov) designer levers are γ(x) (pad or under-sleeper-pad stiffness multiplier),
//! δ(x) (sleeper spacing, m) and α(x) (bridge section scale: EI × α⁴, mass × α²). Each is a
//! function of x given by knots and values, piecewise constant or piecewise linear, with
//! technological bounds and optionally a catalogue of admissible values (graded,
//! mass-produced pads). The *values* are the design vector an optimiser reads and writes.

use serde::{Deserialize, Serialize};

use crate::error::{Issue, KeyPath};

/// How a control is interpolated between its knots.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// `values[i]` holds on `[knots[i], knots[i+1])`; the last value beyond the last knot.
    Constant,
    /// Linear between knots; constant beyond the first and last.
    #[default]
    Linear,
}

/// A controlling function of x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Control {
    /// Knot positions along the track, m, strictly increasing (or give `zones`).
    #[serde(default)]
    pub knots: Vec<f64>,
    /// Alternatively, names of track zones: one value per zone, constant over the zone (the
    /// knots become the zones' start positions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<String>,
    /// Values at the knots (unit of the function: 1 for γ and α, m for δ).
    pub values: Vec<f64>,
    /// Interpolation between knots; default `linear`.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Technological lower bound of every value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Technological upper bound of every value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// Admissible discrete values (e.g. a graded pad series); values must be among them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub catalogue: Option<Vec<f64>>,
}

impl Control {
    /// The constant function `value`.
    pub fn constant(value: f64) -> Self {
        Self {
            knots: vec![0.0],
            zones: vec![],
            values: vec![value],
            interpolation: Interpolation::Constant,
            lower: None,
            upper: None,
            catalogue: None,
        }
    }

    /// The function's value at `x`.
    pub fn at(&self, x: f64) -> f64 {
        let (k, v) = (&self.knots, &self.values);
        if v.is_empty() {
            return f64::NAN;
        }
        let i = k.partition_point(|&kx| kx <= x);
        match self.interpolation {
            Interpolation::Constant => v[i.saturating_sub(1).min(v.len() - 1)],
            Interpolation::Linear => {
                if i == 0 {
                    v[0]
                } else if i >= k.len() {
                    v[v.len() - 1]
                } else {
                    let t = (x - k[i - 1]) / (k[i] - k[i - 1]);
                    v[i - 1] + t * (v[i] - v[i - 1])
                }
            }
        }
    }

    /// Replaces knots and values from CSV text with rows `x,value`, or rows
    /// `function,x,value` of which those of `name` are taken (the form of a study's
    /// `compromise.csv` and `simplest.csv`, so a chosen design goes straight back into a
    /// run); a header row is allowed.
    pub fn set_from_csv(&mut self, name: &str, text: &str) -> Result<(), String> {
        let (mut knots, mut values) = (Vec::new(), Vec::new());
        let mut rows = 0;
        for row in crate::csv_input::rows(text) {
            let (line, record) = row?;
            let cols: Vec<&str> = record.iter().collect();
            let pair = match cols.as_slice() {
                [x, y] => Some((*x, *y)),
                [f, x, y] if f.parse::<f64>().is_err() => {
                    if *f != name {
                        rows += 1; // a header, or another function's row
                        continue;
                    }
                    Some((*x, *y))
                }
                _ => None,
            };
            let Some((a, b)) = pair else {
                return Err(format!("line {line}: expected `x,value` or `function,x,value`"));
            };
            match (a.parse::<f64>(), b.parse::<f64>()) {
                (Ok(x), Ok(y)) => {
                    knots.push(x);
                    values.push(y);
                }
                _ if knots.is_empty() && rows == 0 => rows += 1, // header
                _ => return Err(format!("line {line}: `{}` is not two numbers", cols.join(","))),
            }
        }
        if knots.is_empty() {
            return Err(format!("no `x,value` rows (nor `{name},x,value` rows)"));
        }
        self.knots = knots;
        self.values = values;
        self.zones.clear();
        Ok(())
    }

    /// Replaces zone names by knots at the zones' starts (`extents`: name, start, end), with
    /// piecewise-constant interpolation. Unknown names are reported by [`ControlsSpec::validate_zones`].
    pub fn resolve_zones(&mut self, extents: &[(String, f64, f64)]) {
        if self.zones.is_empty() {
            return;
        }
        self.knots =
            self.zones.iter().map(|z| extents.iter().find(|e| &e.0 == z).map_or(f64::NAN, |e| e.1)).collect();
        self.interpolation = Interpolation::Constant;
        self.zones.clear();
    }

    /// Semantic checks; `path` points at the control's table.
    pub fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if !self.zones.is_empty() {
            if !self.knots.is_empty() {
                v.push(Issue::new(path.key("zones"), "give either `knots` or `zones`, not both"));
            }
            if self.zones.len() != self.values.len() {
                v.push(Issue::new(
                    path.key("values"),
                    format!("one value per zone: {} zones, {} values", self.zones.len(), self.values.len()),
                ));
            }
            return v;
        }
        if self.knots.is_empty() || self.knots.len() != self.values.len() {
            v.push(Issue::new(
                path.key("values"),
                format!(
                    "need as many values as knots (≥ 1), got {} knots and {} values",
                    self.knots.len(),
                    self.values.len()
                ),
            ));
        }
        if self.knots.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            || self.knots.iter().any(|k| !k.is_finite())
        {
            v.push(Issue::new(path.key("knots"), "knots must be finite and strictly increasing (m)"));
        }
        // The bounds themselves first: NaN compares false with everything, so a NaN bound would
        // silently bound nothing.
        for (key, b) in [("lower", self.lower), ("upper", self.upper)] {
            if b.is_some_and(|b| !b.is_finite()) {
                v.push(Issue::new(path.key(key), format!("the {key} bound must be a finite number")));
            }
        }
        let bounds_sound = match (self.lower, self.upper) {
            (Some(l), Some(u)) if l > u => {
                v.push(Issue::new(
                    path.key("lower"),
                    format!("the lower bound {l} exceeds the upper bound {u}"),
                ));
                false
            }
            _ => true,
        };
        let show = |b: Option<f64>, open: &str| b.map_or(open.to_string(), |b| b.to_string());
        for (i, &x) in self.values.iter().enumerate() {
            let p = path.key("values").index(i);
            if !x.is_finite() {
                v.push(Issue::new(p.clone(), "values must be finite"));
            }
            if bounds_sound && (self.lower.is_some_and(|l| x < l) || self.upper.is_some_and(|u| x > u)) {
                v.push(Issue::new(
                    p.clone(),
                    format!(
                        "{x} lies outside the bounds [{}, {}]",
                        show(self.lower, "-∞"),
                        show(self.upper, "∞")
                    ),
                ));
            }
            if let Some(c) = &self.catalogue
                && !c.iter().any(|&y| (y - x).abs() <= 1e-12 * y.abs().max(1.0))
            {
                let list: Vec<String> = c.iter().map(|y| y.to_string()).collect();
                v.push(Issue::new(p, format!("{x} is not in the catalogue [{}]", list.join(", "))));
            }
        }
        v
    }
}

/// The controlling functions of a track–bridge structure; omitted ones are 1 (γ, α) or the
/// track's nominal sleeper spacing (δ).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControlsSpec {
    /// γ(x): multiplier of the pad (or under-sleeper-pad) stiffness, dimensionless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<Control>,
    /// δ(x): sleeper spacing, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta: Option<Control>,
    /// α(x): bridge section scale, dimensionless (EI × α⁴, mass × α²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<Control>,
}

/// One of the three controlling functions along the track (the reference paper's design levers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ControlFunction {
    /// γ(x): pad stiffness scale.
    Gamma,
    /// δ(x): sleeper spacing.
    Delta,
    /// α(x): bridge section scale.
    Alpha,
}

impl ControlFunction {
    /// All three, in the order of the scenario's `[controls]`.
    pub const ALL: [ControlFunction; 3] =
        [ControlFunction::Gamma, ControlFunction::Delta, ControlFunction::Alpha];

    /// The scenario's key: `gamma`, `delta`, `alpha`.
    pub const fn key(self) -> &'static str {
        match self {
            ControlFunction::Gamma => "gamma",
            ControlFunction::Delta => "delta",
            ControlFunction::Alpha => "alpha",
        }
    }

    /// The function named by its key.
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.key() == key)
    }

    /// Unit of its values: m for δ, dimensionless for γ and α.
    pub fn unit(self) -> &'static str {
        if self == ControlFunction::Delta { "m" } else { "1" }
    }
}

impl std::fmt::Display for ControlFunction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

impl ControlsSpec {
    /// The function `f`, if the scenario sets it.
    pub fn get(&self, f: ControlFunction) -> Option<&Control> {
        match f {
            ControlFunction::Gamma => self.gamma.as_ref(),
            ControlFunction::Delta => self.delta.as_ref(),
            ControlFunction::Alpha => self.alpha.as_ref(),
        }
    }

    /// The slot of the function `f` (empty when the scenario does not set it).
    pub fn slot(&mut self, f: ControlFunction) -> &mut Option<Control> {
        match f {
            ControlFunction::Gamma => &mut self.gamma,
            ControlFunction::Delta => &mut self.delta,
            ControlFunction::Alpha => &mut self.alpha,
        }
    }

    /// Checks that zone names used by the controls exist, in zone order.
    pub fn validate_zones(&self, path: &KeyPath, extents: &[(String, f64, f64)]) -> Vec<Issue> {
        let mut v = Vec::new();
        for f in ControlFunction::ALL {
            let (k, Some(c)) = (f.key(), self.get(f)) else { continue };
            let mut last = f64::NEG_INFINITY;
            for (i, z) in c.zones.iter().enumerate() {
                match extents.iter().find(|e| &e.0 == z) {
                    None => {
                        let known: Vec<&str> = extents.iter().map(|e| e.0.as_str()).collect();
                        v.push(Issue::new(
                            path.key(k).key("zones").index(i),
                            format!("no zone named `{z}`; zones: {}", known.join(", ")),
                        ));
                    }
                    Some(e) if e.1 <= last => {
                        v.push(Issue::new(
                            path.key(k).key("zones").index(i),
                            "zones must be listed from left to right",
                        ));
                    }
                    Some(e) => last = e.1,
                }
            }
        }
        v
    }

    /// The controls with zone names resolved to knots.
    pub fn resolved(&self, extents: &[(String, f64, f64)]) -> Self {
        let mut c = self.clone();
        for slot in [&mut c.gamma, &mut c.delta, &mut c.alpha].into_iter().flatten() {
            slot.resolve_zones(extents);
        }
        c
    }

    /// Semantic checks.
    pub fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        for f in ControlFunction::ALL {
            let k = f.key();
            if let Some(c) = self.get(f) {
                v.extend(c.validate(&path.key(k)));
                if c.values.iter().any(|&x| x <= 0.0) {
                    v.push(Issue::new(path.key(k).key("values"), format!("{k}(x) must be > 0 everywhere")));
                }
            }
        }
        v
    }

    /// The slot of the function keyed `name` (`gamma`, `delta`, `alpha`); `None` for another
    /// name.
    pub fn by_name(&mut self, name: &str) -> Option<&mut Option<Control>> {
        ControlFunction::from_key(name).map(|f| self.slot(f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_and_csv() {
        let mut c =
            Control { knots: vec![0.0, 10.0, 20.0], values: vec![1.0, 2.0, 0.5], ..Control::constant(1.0) };
        c.interpolation = Interpolation::Linear;
        assert_eq!((c.at(-1.0), c.at(5.0), c.at(15.0), c.at(30.0)), (1.0, 1.5, 1.25, 0.5));
        c.interpolation = Interpolation::Constant;
        assert_eq!((c.at(-1.0), c.at(5.0), c.at(10.0), c.at(30.0)), (1.0, 1.0, 2.0, 0.5));
        c.set_from_csv("gamma", "x,gamma\n0,1\n100,0.7\n").unwrap();
        assert_eq!((c.knots.clone(), c.values.clone()), (vec![0.0, 100.0], vec![1.0, 0.7]));
        assert!(c.set_from_csv("gamma", "0,1\n5,abc\n").is_err());
        // A study's compromise.csv / simplest.csv: the rows of the function asked for.
        c.set_from_csv("gamma", "function,x,value\ngamma,60,1\ndelta,60,0.6\ngamma,67,2.76\n").unwrap();
        assert_eq!((c.knots.clone(), c.values.clone()), (vec![60.0, 67.0], vec![1.0, 2.76]));
        assert!(
            c.set_from_csv("alpha", "function,x,value\ngamma,60,1\n").unwrap_err().contains("alpha,x,value")
        );
    }
}
