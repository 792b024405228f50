//! The keys every criterion shares: the name it is reported under, the time window it reads
//! and the limits that make it a constraint. Each criterion flattens [`Keys`] into its own
//! table (`{ type = "min-contact-force", vehicle = "car2", window = [0.5, 2.0] }`) and
//! supplies only its defaults, so the rules for these keys — and their checks — live here once.

use btcs_model::error::{Issue, KeyPath};
use serde::{Deserialize, Serialize};

use crate::{Limits, Span};

/// The shared keys of a criterion's table.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Keys {
    /// Reported name; default the criterion's own (`R_min`, `W_max`, `d23`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Time window `[t_from, t_to]`, s, of the samples read; default the criterion's own:
    /// the passage (the train in the bridge zone) for the passage criteria, the whole run for
    /// `probe-statistic`, `deck-acceleration` and `dynamic-amplification`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
    /// Constraint: the value must stay at or above this; default the criterion's own
    /// (R_min: 23 814 N), none for the others.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Constraint: the value must stay at or below this; default the criterion's own
    /// (W_max: 0.35 m/s², deck acceleration: 3.5 m/s²), none for the others.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
}

impl Keys {
    /// The keys with only a window.
    pub fn window(window: [f64; 2]) -> Self {
        Self { window: Some(window), ..Self::default() }
    }
    /// The reported name: the user's, else the criterion's `default`.
    pub fn name_or(&self, default: impl FnOnce() -> String) -> String {
        self.name.clone().unwrap_or_else(default)
    }
    /// The part of the run read: the user's window, else the criterion's `default`.
    pub fn span_or(&self, default: Span) -> Span {
        self.window.map_or(default, Span::Window)
    }
    /// The limits: each the user's where given, else the criterion's `default`.
    pub fn limits_or(&self, default: Limits) -> Limits {
        Limits { lower: self.lower.or(default.lower), upper: self.upper.or(default.upper) }
    }
    /// Checks of the shared keys; `path` points at the criterion's table.
    pub fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if let Some([a, b]) = self.window
            && !(a.is_finite() && b.is_finite() && a < b)
        {
            v.push(Issue::new(
                path.key("window"),
                format!("must be an increasing [t_from, t_to] (s), found [{a}, {b}]"),
            ));
        }
        for (key, limit) in [("lower", self.lower), ("upper", self.upper)] {
            if let Some(x) = limit.filter(|x| !x.is_finite()) {
                v.push(Issue::new(path.key(key), format!("must be a finite number, found {x}")));
            }
        }
        if let (Some(lo), Some(hi)) = (self.lower, self.upper)
            && lo > hi
        {
            v.push(Issue::new(
                path.key("upper"),
                format!("the upper limit {hi} is below the lower limit {lo}: no value could pass"),
            ));
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Criterion;

    #[test]
    fn the_users_keys_win_over_the_criterions_defaults() {
        let defaults = Limits { lower: Some(1.0), upper: None };
        let keys = Keys { upper: Some(5.0), ..Keys::window([0.5, 2.0]) };
        assert_eq!(keys.limits_or(defaults), Limits { lower: Some(1.0), upper: Some(5.0) });
        assert_eq!(keys.span_or(Span::Passage), Span::Window([0.5, 2.0]));
        assert_eq!(Keys::default().span_or(Span::Run), Span::Run);
        assert_eq!(keys.name_or(|| "R_min".into()), "R_min");
        let named = Keys { name: Some("R".into()), ..Keys::default() };
        assert_eq!(named.name_or(|| "R_min".into()), "R");
    }

    #[test]
    fn bad_windows_and_crossed_limits_are_refused() {
        let root = KeyPath::root();
        assert!(Keys::window([0.0, 1.0]).validate(&root).is_empty());
        assert_eq!(Keys::window([1.0, 1.0]).validate(&root).len(), 1);
        assert_eq!(Keys::window([0.0, f64::NAN]).validate(&root).len(), 1);
        let crossed = Keys { lower: Some(2.0), upper: Some(1.0), ..Keys::default() };
        let issues = crossed.validate(&root);
        assert_eq!(issues.len(), 1);
        assert!(issues[0].to_string().contains("below the lower limit"), "{}", issues[0]);
    }

    #[test]
    fn the_shared_keys_sit_in_the_criterions_table_and_unknown_keys_are_refused() {
        let c: Box<dyn Criterion> =
            serde_json::from_str(r#"{"type": "min-contact-force", "vehicle": "car2", "window": [0.5, 2.0]}"#)
                .unwrap();
        assert_eq!(c.name(), "R_min");
        assert_eq!(c.span(), Span::Window([0.5, 2.0]));
        let typo =
            serde_json::from_str::<Box<dyn Criterion>>(r#"{"type": "min-contact-force", "lowr": 1.0}"#);
        let message = typo.expect_err("a misspelt key is refused").to_string();
        assert!(message.contains("lowr"), "{message}");
    }
}
