//! Beam descriptions: geometry, supports, point springs and damping, as written in a scenario.

use serde::{Deserialize, Serialize};

use crate::element::BeamElement;
use crate::error::{Issue, KeyPath, MIN_LENGTH, require_mesh_size, require_non_negative, require_positive};

/// Boundary condition at a beam end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum EndCondition {
    /// Vertical displacement fixed, rotation free (simple support).
    Pinned,
    /// Displacement and rotation fixed.
    Clamped,
    /// No restraint.
    Free,
}

/// A point spring–dashpot from the beam to fixed ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointSpring {
    /// Position along the track (global x), m. A mesh node is placed here.
    pub x: f64,
    /// Vertical stiffness, N/m.
    #[schemars(extend("minimum" = 0))]
    pub stiffness: f64,
    /// Vertical viscous damping, N·s/m.
    #[serde(default)]
    pub damping: f64,
}

/// Structural damping of one beam.
///
/// Either a modal ratio ζ, realised as Rayleigh damping `C = a₀M + a₁K` that gives exactly ζ at
/// the two modes listed in `modes` (and less between, more outside — see
/// `docs/damping.md`), or the Rayleigh coefficients directly. Omitted: undamped.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// Modal damping ratio ζ, dimensionless (0.01 = 1 %).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratio: Option<f64>,
    /// The two mode numbers (1-based) at which `ratio` is matched exactly; default `[1, 2]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes: Option<[usize; 2]>,
    /// Rayleigh mass coefficient a₀, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_coefficient: Option<f64>,
    /// Rayleigh stiffness coefficient a₁, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_coefficient: Option<f64>,
}

impl Damping {
    /// No damping at all.
    pub fn is_none(&self) -> bool {
        self.ratio.unwrap_or(0.0) == 0.0
            && self.mass_coefficient.unwrap_or(0.0) == 0.0
            && self.stiffness_coefficient.unwrap_or(0.0) == 0.0
    }

    /// Rayleigh coefficients `(a₀, a₁)` matching ζ at circular frequencies `ωᵢ`, `ωⱼ`.
    pub fn rayleigh_for_ratio(ratio: f64, omega_i: f64, omega_j: f64) -> (f64, f64) {
        if (omega_i - omega_j).abs() <= 1e-12 * omega_i.abs().max(omega_j.abs()) {
            // One frequency: stiffness-proportional damping gives ζ there.
            (0.0, 2.0 * ratio / omega_i)
        } else {
            let s = omega_i + omega_j;
            (2.0 * ratio * omega_i * omega_j / s, 2.0 * ratio / s)
        }
    }

    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if let Some(r) = self.ratio {
            if !(r.is_finite() && (0.0..1.0).contains(&r)) {
                v.push(Issue::new(path.key("ratio"), format!("damping ratio must be in [0, 1), got {r}")));
            }
            if self.mass_coefficient.is_some() || self.stiffness_coefficient.is_some() {
                v.push(Issue::new(
                    path.key("ratio"),
                    "give either `ratio` (with optional `modes`) or the Rayleigh coefficients, not both",
                ));
            }
        }
        if let Some([i, j]) = self.modes {
            if i == 0 || j == 0 {
                v.push(Issue::new(path.key("modes"), "mode numbers start at 1"));
            }
            if self.ratio.is_none() {
                v.push(Issue::new(path.key("modes"), "`modes` needs `ratio`"));
            }
        }
        for (k, c) in [
            ("mass_coefficient", self.mass_coefficient),
            ("stiffness_coefficient", self.stiffness_coefficient),
        ] {
            if let Some(c) = c {
                require_non_negative(&mut v, path.key(k), c, "Rayleigh coefficient");
            }
        }
        v
    }
}

/// One named beam of the structure.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BeamSpec {
    /// Name, used by loads and probes to refer to this beam.
    pub name: String,
    /// Global x of the left end, m.
    #[serde(default)]
    pub x0: f64,
    /// Span lengths from left to right, m; interior supports sit at the span joints.
    /// Give either `spans` or `length` (a single span).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spans: Option<Vec<f64>>,
    /// Total length of a single-span beam, m (alternative to `spans`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub length: Option<f64>,
    /// Target element length, m; each segment between supports and springs is divided into
    /// equal elements no longer than this.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub element_length: f64,
    /// Condition at the left end.
    #[serde(default = "pinned")]
    pub left_end: EndCondition,
    /// Condition at the right end.
    #[serde(default = "pinned")]
    pub right_end: EndCondition,
    /// `true`: a continuous beam over pinned interior supports; `false`: simply supported spans
    /// in a row (a hinge over each interior support).
    #[serde(default = "yes")]
    pub continuous: bool,
    /// Point spring–dashpots to ground.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub springs: Vec<PointSpring>,
    /// Damping of the beam.
    #[serde(default, skip_serializing_if = "Damping::is_none")]
    pub damping: Damping,
    /// The finite-element formulation and its section properties.
    pub element: Box<dyn BeamElement>,
    /// Extra mesh nodes (global x, m), e.g. sleeper positions; set by generators, not files.
    #[serde(skip)]
    #[schemars(skip)]
    pub extra_nodes: Vec<f64>,
    /// Section scale α per element as a function of x (EI × α⁴, m × α²), sampled at element
    /// midpoints; set from the controlling function α(x), not from files.
    #[serde(skip)]
    #[schemars(skip)]
    pub section_scale: Option<crate::controls::Control>,
}

fn pinned() -> EndCondition {
    EndCondition::Pinned
}
fn yes() -> bool {
    true
}

impl BeamSpec {
    /// A beam named `name` over `spans` (m, from x = 0) of `element`, meshed at
    /// `element_length` (m) — with the defaults a scenario file gives: pinned at both ends,
    /// continuous over its inner supports, no springs, no damping. Change the rest by struct
    /// update: `BeamSpec { x0: 100.0, ..BeamSpec::over_spans(...) }`.
    pub fn over_spans(
        name: impl Into<String>,
        spans: Vec<f64>,
        element_length: f64,
        element: Box<dyn BeamElement>,
    ) -> Self {
        Self {
            name: name.into(),
            x0: 0.0,
            spans: Some(spans),
            length: None,
            element_length,
            left_end: pinned(),
            right_end: pinned(),
            continuous: yes(),
            springs: vec![],
            damping: Damping::default(),
            element,
            extra_nodes: vec![],
            section_scale: None,
        }
    }

    /// Span lengths (a single span when only `length` is given).
    pub fn span_lengths(&self) -> Vec<f64> {
        match (&self.spans, self.length) {
            (Some(s), _) => s.clone(),
            (None, Some(l)) => vec![l],
            (None, None) => Vec::new(),
        }
    }

    /// Total length, m.
    pub fn total_length(&self) -> f64 {
        self.span_lengths().iter().sum()
    }

    /// Semantic checks; `path` points at this beam's table.
    pub fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        fn require_min_length(v: &mut Vec<Issue>, path: KeyPath, l: f64) {
            if l.is_finite() && l > 0.0 && l < MIN_LENGTH {
                v.push(Issue::new(
                    path,
                    format!("a beam or span must be at least {MIN_LENGTH} m long, got {l} m"),
                ));
            }
        }
        let mut v = Vec::new();
        if self.name.trim().is_empty() {
            v.push(Issue::new(path.key("name"), "a beam needs a non-empty name"));
        }
        match (&self.spans, self.length) {
            (Some(_), Some(_)) => {
                v.push(Issue::new(path.key("length"), "give either `spans` or `length`, not both"))
            }
            (None, None) => v.push(Issue::new(path.clone(), "missing `spans` or `length` (m)")),
            (Some(s), None) => {
                if s.is_empty() {
                    v.push(Issue::new(path.key("spans"), "`spans` needs at least one span length"));
                }
                for (i, &l) in s.iter().enumerate() {
                    require_positive(&mut v, path.key("spans").index(i), l, "span length");
                    require_min_length(&mut v, path.key("spans").index(i), l);
                }
            }
            (None, Some(l)) => {
                require_positive(&mut v, path.key("length"), l, "length");
                require_min_length(&mut v, path.key("length"), l);
            }
        }
        if !self.x0.is_finite() {
            v.push(Issue::new(path.key("x0"), "x0 must be finite"));
        }
        require_positive(&mut v, path.key("element_length"), self.element_length, "element length");
        require_mesh_size(
            &mut v,
            path.key("element_length"),
            self.total_length(),
            self.element_length,
            "beam mesh",
        );
        let (a, b) = (self.x0, self.x0 + self.total_length());
        for (i, s) in self.springs.iter().enumerate() {
            let p = path.key("springs").index(i);
            if !(s.x.is_finite() && s.x >= a && s.x <= b) {
                v.push(Issue::new(
                    p.key("x"),
                    format!("spring at x = {} m lies outside the beam [{a}, {b}] m", s.x),
                ));
            }
            require_non_negative(&mut v, p.key("stiffness"), s.stiffness, "spring stiffness");
            require_non_negative(&mut v, p.key("damping"), s.damping, "spring damping");
        }
        v.extend(self.damping.validate(&path.key("damping")));
        v.extend(self.element.validate(&path.key("element")));
        v
    }
}
