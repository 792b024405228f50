//! # btcs-criteria — the criteria stage of btcs
//!
//! A [`Criterion`] turns the [`Response`] of one passage into one named scalar with a unit:
//! the quantity a designer reads and an optimiser minimises or constrains. Criteria are
//! plugins (`type = "probe-statistic"`, …), registered with the model stage's registry.
//! [`statistics`] holds the per-probe statistics every run reports in `summary.json`.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::fmt::Debug;

use btcs_model::error::{Issue, KeyPath};
use btcs_model::probe::ProbeSpec;
use btcs_model::register_plugin;
use btcs_model::registry::kind;
use btcs_model::response::Response;
use dyn_clone::DynClone;
use serde::{Deserialize, Serialize};

/// Why a criterion could not be evaluated.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CriterionError {
    /// The criterion reads a probe the run did not record.
    #[error(
        "criterion `{criterion}` needs probe `{probe}`, which the scenario does not define (probes: {known})"
    )]
    MissingProbe {
        /// Criterion name.
        criterion: String,
        /// Missing probe.
        probe: String,
        /// Probes that exist.
        known: String,
    },
    /// The value is not a finite number: it would pass as `null` into `summary.json` and as
    /// a perfect or a meaningless objective into a study.
    #[error(
        "criterion `{criterion}` is {value}: not a finite number (a history with non-finite samples, or a zero reference?)"
    )]
    NonFinite {
        /// Criterion name.
        criterion: String,
        /// The value.
        value: f64,
    },
    /// The response holds no samples.
    #[error("criterion `{0}`: the response is empty")]
    Empty(String),
}

/// Which part of a run a criterion reads, so that a window the run never reaches is refused
/// before the run instead of giving an empty or zero value after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Span {
    /// The whole run.
    Run,
    /// Its own window `[t_from, t_to]`, s.
    Window([f64; 2]),
    /// The passage: the train in the zone of interest (the whole run without one).
    Passage,
}

/// What a criterion read of one response: the recorded channels, the time window and the
/// low-pass cutoff it applied. Reports and figures draw exactly this, so a figure cannot
/// show a signal the value was not taken from.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Basis {
    /// The channels read (probe names, `<vehicle>.wheel<j>.contact`, …).
    pub channels: Vec<String>,
    /// The time window `[t_from, t_to]`, s; `None`: the whole run.
    pub window: Option<[f64; 2]>,
    /// Low-pass cutoff applied to the channels before the value was taken, Hz.
    pub cutoff: Option<f64>,
    /// Per channel (in the order of `channels`), the window it was read over, where the
    /// channels' windows differ (`window = "each-in-zone"`); empty when every channel was
    /// read over `window`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub channel_windows: Vec<Option<[f64; 2]>>,
}

impl Basis {
    /// The window a [`Span`] resolves to on `response`.
    pub fn window_of(span: Span, response: &Response) -> Option<[f64; 2]> {
        match span {
            Span::Run => None,
            Span::Window(w) => Some(w),
            Span::Passage => response.window,
        }
    }
}

/// A scalar measure of one passage (an extension point).
#[typetag::serde(tag = "type")]
pub trait Criterion: Debug + DynClone + Send + Sync {
    /// Key under which the value is reported.
    fn name(&self) -> String;
    /// SI unit of the value.
    fn unit(&self, response: &Response) -> String;
    /// The value for a response.
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError>;
    /// Semantic checks; `path` points at the criterion's table.
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let _ = path;
        Vec::new()
    }
    /// Probes the run must record for this criterion (e.g. a space–time integral that no
    /// history of the scenario's own probes holds). Default: none.
    fn probes(&self) -> Vec<ProbeSpec> {
        Vec::new()
    }
    /// The user's probes this criterion reads by name, each with the key that names it
    /// (`path` points at the criterion's table, as in [`validate`](Self::validate)), so that
    /// a scenario naming a probe it does not record is refused before the run. Default: none.
    fn reads(&self, path: &KeyPath) -> Vec<(KeyPath, String)> {
        let _ = path;
        Vec::new()
    }
    /// The part of the run it reads. Default: the whole run.
    fn span(&self) -> Span {
        Span::Run
    }
    /// What it read of `response` (for reports and figures). Default: the probes of
    /// [`reads`](Self::reads) over the [`span`](Self::span), unfiltered; a criterion that
    /// reads channels it finds by pattern or filters them says so.
    fn basis(&self, response: &Response) -> Basis {
        Basis {
            channels: self.reads(&KeyPath::root()).into_iter().map(|(_, p)| p).collect(),
            window: Basis::window_of(self.span(), response),
            cutoff: None,
            channel_windows: Vec::new(),
        }
    }
    /// The inequality limits that make this criterion a constraint. Default: none.
    fn limits(&self) -> Limits {
        Limits::default()
    }
    /// `true` when [`evaluate`](Self::evaluate) reads `Response::bridge_frequencies` (an
    /// eigenvalue problem of the bridge, computed only when some criterion asks). Default:
    /// no.
    fn needs_bridge_frequencies(&self) -> bool {
        false
    }
}

/// Inequality limits on a criterion's value: `lower ≤ value ≤ upper`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Lower limit, if any.
    pub lower: Option<f64>,
    /// Upper limit, if any.
    pub upper: Option<f64>,
}

/// Which side a limit bounds a value from (`lower` / `upper` in `summary.json`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Bound {
    /// `value ≥ limit`.
    Lower,
    /// `value ≤ limit`.
    Upper,
}

impl Bound {
    /// `lower` or `upper`.
    pub fn name(self) -> &'static str {
        match self {
            Bound::Lower => "lower",
            Bound::Upper => "upper",
        }
    }
    /// `≥` or `≤`, as reports print the constraint.
    pub fn operator(self) -> &'static str {
        match self {
            Bound::Lower => "≥",
            Bound::Upper => "≤",
        }
    }
}

/// A constraint's verdict on one value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConstraintCheck {
    /// Which limit.
    pub kind: Bound,
    /// The limit.
    pub limit: f64,
    /// Distance to the limit on the admissible side (negative: violated), in the
    /// criterion's unit.
    pub margin: f64,
    /// `margin ≥ 0` (a NaN value fails).
    pub pass: bool,
}

impl Limits {
    /// `true` when there is a limit.
    pub fn any(&self) -> bool {
        self.lower.is_some() || self.upper.is_some()
    }
    /// Each limit's verdict on `value`.
    pub fn check(&self, value: f64) -> Vec<ConstraintCheck> {
        let mut v = Vec::new();
        if let Some(l) = self.lower {
            let margin = value - l;
            v.push(ConstraintCheck { kind: Bound::Lower, limit: l, margin, pass: margin >= 0.0 });
        }
        if let Some(u) = self.upper {
            let margin = u - value;
            v.push(ConstraintCheck { kind: Bound::Upper, limit: u, margin, pass: margin >= 0.0 });
        }
        v
    }
}

pub mod ensemble;
pub mod keys;
pub mod passage;
pub mod signal;

pub use keys::{Keys, Window};

dyn_clone::clone_trait_object!(Criterion);
btcs_model::plugin_slot_schema!(crate::Criterion, kind::CRITERION, "Criterion");

/// Extremes and RMS of one history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Statistics {
    /// Largest value.
    pub max: f64,
    /// Smallest value.
    pub min: f64,
    /// Time of the largest value, s (first occurrence).
    pub t_max: f64,
    /// Time of the smallest value, s (first occurrence).
    pub t_min: f64,
    /// Root mean square over the recorded samples, `√(Σ xᵢ² / N)`.
    pub rms: f64,
}

/// Statistics of `values` sampled at `time`; `None` when there are no samples.
pub fn statistics(time: &[f64], values: &[f64]) -> Option<Statistics> {
    let first = *values.first()?;
    let mut s = Statistics { max: first, min: first, t_max: time[0], t_min: time[0], rms: 0.0 };
    let mut sq = 0.0;
    for (&t, &x) in time.iter().zip(values) {
        if x > s.max {
            s.max = x;
            s.t_max = t;
        }
        if x < s.min {
            s.min = x;
            s.t_min = t;
        }
        sq += x * x;
    }
    s.rms = (sq / values.len() as f64).sqrt();
    Some(s)
}

/// Which statistic of a probe history.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Statistic {
    /// Largest value.
    Max,
    /// Smallest value.
    Min,
    /// Largest absolute value.
    AbsMax,
    /// Root mean square.
    Rms,
    /// Time of the largest value (s).
    TMax,
    /// Time of the smallest value (s).
    TMin,
}

/// A statistic of one probe's history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProbeStatistic {
    /// Probe whose history is read.
    pub probe: String,
    /// Which statistic.
    pub statistic: Statistic,
    /// Name, window and limits (the keys every criterion shares).
    #[serde(flatten)]
    pub keys: Keys,
}

impl ProbeStatistic {
    /// `statistic` of the probe `probe`, reported under its default name, without limits.
    pub fn new(probe: impl Into<String>, statistic: Statistic) -> Self {
        Self { probe: probe.into(), statistic, keys: Keys::default() }
    }
}

#[typetag::serde(name = "probe-statistic")]
impl Criterion for ProbeStatistic {
    fn name(&self) -> String {
        self.keys.name_or(|| {
            let s = serde_json::to_value(self.statistic).ok().and_then(|v| v.as_str().map(String::from));
            format!("{}.{}", self.probe, s.unwrap_or_default())
        })
    }
    fn unit(&self, response: &Response) -> String {
        match self.statistic {
            Statistic::TMax | Statistic::TMin => "s".into(),
            _ => response.channel(&self.probe).map(|c| c.unit.to_string()).unwrap_or_default(),
        }
    }
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError> {
        let c = response.channel(&self.probe).ok_or_else(|| CriterionError::MissingProbe {
            criterion: self.name(),
            probe: self.probe.clone(),
            known: response.channels.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
        })?;
        let s = match self.keys.times() {
            None => statistics(&response.time, &c.values),
            Some([a, b]) => {
                let (time, values): (Vec<f64>, Vec<f64>) = response
                    .time
                    .iter()
                    .zip(&c.values)
                    .filter(|(t, _)| **t >= a && **t <= b)
                    .map(|(t, v)| (*t, *v))
                    .unzip();
                statistics(&time, &values)
            }
        }
        .ok_or_else(|| CriterionError::Empty(self.name()))?;
        Ok(match self.statistic {
            Statistic::Max => s.max,
            Statistic::Min => s.min,
            Statistic::AbsMax => s.max.abs().max(s.min.abs()),
            Statistic::Rms => s.rms,
            Statistic::TMax => s.t_max,
            Statistic::TMin => s.t_min,
        })
    }
    fn limits(&self) -> Limits {
        self.keys.limits_or(Limits::default())
    }
    fn reads(&self, path: &KeyPath) -> Vec<(KeyPath, String)> {
        vec![(path.key("probe"), self.probe.clone())]
    }
    fn span(&self) -> Span {
        self.keys.span_or(Span::Run)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = self.keys.validate(path);
        if self.probe.is_empty() {
            v.push(Issue::new(path.key("probe"), "name the probe to read"));
        }
        self.keys.refuse_each_in_zone(path, "a scenario probe stands still", &mut v);
        v
    }
}

register_plugin! {
    kind: kind::CRITERION,
    name: "probe-statistic",
    ty: ProbeStatistic,
    summary: "max, min, abs-max, rms or the time of an extreme of one probe's history",
    example: r#"{ type = "probe-statistic", probe = "midspan_w", statistic = "abs-max" }"#,
}

#[cfg(test)]
mod tests {
    use super::*;
    use btcs_model::response::Channel;

    #[test]
    fn statistics_are_the_extremes_of_the_history() {
        let r = Response {
            window: None,
            bridge_frequencies: vec![],
            time: vec![0.0, 1.0, 2.0, 3.0],
            channels: vec![Channel {
                name: "w".into(),
                kind: btcs_model::ChannelKind::Probe,
                unit: "m",
                values: vec![0.0, -3.0, 4.0, 1.0],
                inside: None,
            }],
        };
        let s = statistics(&r.time, &r.channels[0].values).unwrap();
        assert_eq!((s.max, s.t_max, s.min, s.t_min), (4.0, 2.0, -3.0, 1.0));
        assert!((s.rms - (26.0f64 / 4.0).sqrt()).abs() < 1e-15);
        let c = ProbeStatistic::new("w", Statistic::AbsMax);
        assert_eq!(c.evaluate(&r).unwrap(), 4.0);
        assert_eq!(c.name(), "w.abs-max");
        let missing = ProbeStatistic::new("x", Statistic::Max);
        assert!(matches!(missing.evaluate(&r), Err(CriterionError::MissingProbe { .. })));
        // Over a window: the samples at t = 1 and 2 s only.
        let windowed =
            ProbeStatistic { keys: Keys::window([0.5, 2.5]), ..ProbeStatistic::new("w", Statistic::Rms) };
        assert!((windowed.evaluate(&r).unwrap() - (25.0f64 / 2.0).sqrt()).abs() < 1e-15);
        assert_eq!(windowed.span(), Span::Window([0.5, 2.5]));
    }
}
