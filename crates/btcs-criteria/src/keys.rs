//! The keys every criterion shares: the name it is reported under, the time window it reads
//! and the limits that make it a constraint. Each criterion flattens [`Keys`] into its own
//! table (`{ type = "min-contact-force", vehicle = "car2", window = [0.5, 2.0] }`) and
//! supplies only its defaults, so the rules for these keys — and their checks — live here once.

use btcs_model::error::{Issue, KeyPath};
use btcs_model::response::{Channel, Response};
use serde::{Deserialize, Serialize};

use crate::{Limits, Span};

/// The time window a criterion reads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Window {
    /// `[t_from, t_to]`, s, for every channel read.
    Times([f64; 2]),
    /// `"each-in-zone"`: each wheel's channels while that wheel is inside the zone of
    /// interest, each body's while its car is (from its leading wheel reaching the zone to its
    /// last leaving it) — so every wheel of a whole train is judged over the bridge zone only.
    /// A channel of a point at rest reads the passage.
    EachInZone(EachInZone),
}

/// `"each-in-zone"`: each wheel while it is inside the zone of interest (the name of
/// [`Window::EachInZone`] in a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum EachInZone {
    /// `"each-in-zone"`.
    EachInZone,
}

impl<'de> Deserialize<'de> for Window {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Window;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a window [t_from, t_to] (s) or \"each-in-zone\"")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Window, E> {
                match v {
                    "each-in-zone" => Ok(Window::EachInZone(EachInZone::EachInZone)),
                    _ => Err(E::custom(format!(
                        "expected a window [t_from, t_to] (s) or \"each-in-zone\", found \"{v}\""
                    ))),
                }
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Window, A::Error> {
                let a: f64 = seq.next_element()?.ok_or_else(|| serde::de::Error::invalid_length(0, &self))?;
                let b: f64 = seq.next_element()?.ok_or_else(|| serde::de::Error::invalid_length(1, &self))?;
                if seq.next_element::<f64>()?.is_some() {
                    return Err(serde::de::Error::invalid_length(3, &self));
                }
                Ok(Window::Times([a, b]))
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl Window {
    /// The window of `channel` in `response`: the given times; or its point's time inside
    /// the zone (`Channel::inside`), else the passage.
    pub fn of(window: Option<Window>, channel: &Channel, response: &Response) -> Option<[f64; 2]> {
        match window {
            Some(Window::Times(w)) => Some(w),
            Some(Window::EachInZone(_)) => channel.inside.or(response.window),
            None => response.window,
        }
    }
}

/// The shared keys of a criterion's table.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Keys {
    /// Reported name; default the criterion's own (`R_min`, `W_max`, `d23`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Time window `[t_from, t_to]`, s, of the samples read, or `"each-in-zone"` (the
    /// criteria of wheels and car bodies: each wheel while it is inside the zone of interest,
    /// see [`Window`]); default the criterion's own: the passage (the train in the bridge
    /// zone) for the passage criteria, the whole run for `probe-statistic`,
    /// `deck-acceleration` and `dynamic-amplification`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<Window>,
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
        Self { window: Some(Window::Times(window)), ..Self::default() }
    }
    /// The keys with the window `"each-in-zone"`.
    pub fn each_in_zone() -> Self {
        Self { window: Some(Window::EachInZone(EachInZone::EachInZone)), ..Self::default() }
    }
    /// The window as given times, if it is.
    pub fn times(&self) -> Option<[f64; 2]> {
        match self.window {
            Some(Window::Times(w)) => Some(w),
            _ => None,
        }
    }
    /// Refuses `"each-in-zone"` for a criterion `what` of points at rest, whose times in the
    /// zone mean nothing (`path` points at the criterion's table).
    pub fn refuse_each_in_zone(&self, path: &KeyPath, what: &str, v: &mut Vec<Issue>) {
        if matches!(self.window, Some(Window::EachInZone(_))) {
            v.push(Issue::new(
                path.key("window"),
                format!("\"each-in-zone\" judges wheels and car bodies while each is inside the zone; {what}: give [t_from, t_to] (s)"),
            ));
        }
    }
    /// The reported name: the user's, else the criterion's `default`.
    pub fn name_or(&self, default: impl FnOnce() -> String) -> String {
        self.name.clone().unwrap_or_else(default)
    }
    /// The part of the run read: the user's window, else the criterion's `default`.
    pub fn span_or(&self, default: Span) -> Span {
        match self.window {
            None => default,
            Some(Window::Times(w)) => Span::Window(w),
            // Every wheel's time in the zone lies within the passage.
            Some(Window::EachInZone(_)) => Span::Passage,
        }
    }
    /// The limits: each the user's where given, else the criterion's `default`.
    pub fn limits_or(&self, default: Limits) -> Limits {
        Limits { lower: self.lower.or(default.lower), upper: self.upper.or(default.upper) }
    }
    /// Checks of the shared keys; `path` points at the criterion's table.
    pub fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if let Some([a, b]) = self.times()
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
        let each: Box<dyn Criterion> =
            serde_json::from_str(r#"{"type": "min-contact-force", "window": "each-in-zone"}"#).unwrap();
        assert_eq!(each.span(), Span::Passage);
        for bad in [r#""each""#, "[1.0]", "[1.0, 2.0, 3.0]", "3.0"] {
            let text = format!(r#"{{"type": "min-contact-force", "window": {bad}}}"#);
            let e = serde_json::from_str::<Box<dyn Criterion>>(&text).expect_err(bad).to_string();
            assert!(e.contains("[t_from, t_to]") && e.contains("each-in-zone"), "{bad}: {e}");
        }
        let typo =
            serde_json::from_str::<Box<dyn Criterion>>(r#"{"type": "min-contact-force", "lowr": 1.0}"#);
        let message = typo.expect_err("a misspelt key is refused").to_string();
        assert!(message.contains("lowr"), "{message}");
    }
}
