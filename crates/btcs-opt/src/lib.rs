//! # btcs-opt — the optimisation stage of btcs
//!
//! The optimiser sees a design as a vector of numbers and a result as objectives and
//! constraint values: nothing here knows of beams, tracks or vehicles. A *problem* maps a
//! design vector to an [`Evaluation`]; an *optimiser* proposes designs and learns from their
//! evaluations. As in argmin, the loop that drives an optimiser, and what observes it
//! (logging, progress, checkpoints), stay outside the optimiser.
//!
//! This crate holds the stage's vocabulary and extension points, the ask/tell loop
//! ([`executor`]) and the resumable study loop around it ([`study`]: observers, checkpoints,
//! history) with its [`evaluator`]s (threads here; MPI ranks in `btcs-cli`), the algorithms
//! as plugins ([`search`]: NSGA-II with constrained domination, [`nsga2`], on [`pareto`]'s
//! sorting, crowding and hypervolume; compass search, [`pattern`]; ParEGO on Gaussian-process
//! models, [`parego`] on [`gp`], for studies of few, costly designs), the choice of designs
//! from a final population ([`select`]), multi-fidelity screening ([`screening`]: a search on a
//! cheap model, its front run again on the full one), a simpler version of the compromise
//! ([`simplify`]), an evaluator that remembers the work after a search for `--resume`
//! ([`remember`]), a serialisable generator ([`rng`]) and standard test
//! problems ([`test_problems`]). The controlling functions γ(x), δ(x), α(x) become [`DesignVariable`]s
//! in the layer that binds a scenario to a [`Problem`].

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod evaluator;
pub mod executor;
pub mod gp;
pub mod nsga2;
pub mod parego;
pub mod pareto;
pub mod pattern;
pub mod remember;
pub mod rng;
pub mod screening;
pub mod search;
pub mod select;
pub mod simplify;
pub mod study;
pub mod test_problems;

use serde::{Deserialize, Serialize};

// For `register_algorithm!` in other crates.
#[doc(hidden)]
pub use inventory;

/// The admissible values of one design variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Domain {
    /// Any real value in `[lower, upper]`.
    Continuous {
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Integers in `[lower, upper]`.
    Integer {
        /// Lower bound.
        lower: i64,
        /// Upper bound.
        upper: i64,
    },
    /// One of a finite, sorted list (graded mass-produced pads, catalogue sections).
    Catalogue {
        /// Admissible values, ascending.
        values: Vec<f64>,
    },
}

impl Domain {
    /// The admissible value nearest to `x` (clamping, rounding or snapping to the catalogue).
    pub fn nearest(&self, x: f64) -> f64 {
        match self {
            Domain::Continuous { lower, upper } => x.clamp(*lower, *upper),
            Domain::Integer { lower, upper } => x.round().clamp(*lower as f64, *upper as f64),
            Domain::Catalogue { values } => {
                values.iter().copied().min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs())).unwrap_or(x)
            }
        }
    }
}

/// One design variable: a named entry of the design vector with its domain and unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignVariable {
    /// Name, e.g. `gamma[3]`.
    pub name: String,
    /// Unit of the value (`"1"` for multipliers).
    pub unit: String,
    /// Admissible values.
    pub domain: Domain,
}

/// Whether an objective is minimised or maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sense {
    /// Smaller is better.
    Minimise,
    /// Larger is better.
    Maximise,
}

/// An objective: a named criterion and its sense.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Objective {
    /// Criterion name.
    pub name: String,
    /// Sense.
    pub sense: Sense,
}

/// An inequality constraint on a criterion: `value ≥ limit` or `value ≤ limit`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Constraint {
    /// Criterion name.
    pub name: String,
    /// The bound.
    pub limit: f64,
    /// `true` for `value ≥ limit` (e.g. R_min > 23.814 kN), `false` for `value ≤ limit`.
    pub lower_bound: bool,
}

impl Constraint {
    /// Violation of the constraint by `value`: 0 when satisfied, else the distance to the limit.
    pub fn violation(&self, value: f64) -> f64 {
        if value.is_nan() {
            return f64::INFINITY;
        }
        let d = if self.lower_bound { self.limit - value } else { value - self.limit };
        d.max(0.0)
    }
}

/// The result of evaluating one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Objective values, in the problem's order, as reported (not sign-flipped).
    #[serde(with = "lossless::vec")]
    pub objectives: Vec<f64>,
    /// Constraint criterion values, in the problem's order.
    #[serde(with = "lossless::vec")]
    pub constraints: Vec<f64>,
    /// Why the design could not be evaluated, when it could not (its values are then NaN:
    /// infeasible beyond any other design). Kept in checkpoints and reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

impl Evaluation {
    /// A design's objective and constraint values.
    pub fn new(objectives: Vec<f64>, constraints: Vec<f64>) -> Self {
        Self { objectives, constraints, failure: None }
    }

    /// The evaluation of a design of `problem` that failed with `error`: NaN objectives and
    /// constraints (at least one, so that even an unconstrained problem ranks it last) and
    /// the reason.
    pub fn failed(problem: &dyn Problem, error: &EvaluationError) -> Self {
        Self {
            objectives: vec![f64::NAN; problem.objectives().len()],
            constraints: vec![f64::NAN; problem.constraints().len().max(1)],
            failure: Some(error.0.clone()),
        }
    }
}

/// Serde for numbers that may be infinite or NaN (a failed evaluation, an extreme's crowding
/// distance), which JSON has no literal for: finite values as numbers (exact round trip),
/// others as the strings `"inf"`, `"-inf"`, `"nan"`. Checkpoints need every bit back.
pub(crate) mod lossless {
    use serde::{Deserialize, Deserializer, Serializer};

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Number(f64),
        Text(String),
    }

    fn decode<E: serde::de::Error>(r: Repr) -> Result<f64, E> {
        match r {
            Repr::Number(x) => Ok(x),
            Repr::Text(t) => match t.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                other => {
                    Err(E::custom(format!("expected a number, \"inf\", \"-inf\" or \"nan\", got {other:?}")))
                }
            },
        }
    }

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            s.serialize_f64(*x)
        } else if x.is_nan() {
            s.serialize_str("nan")
        } else if *x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        decode(Repr::deserialize(d)?)
    }

    /// The same for vectors.
    pub mod vec {
        use serde::ser::SerializeSeq;
        use serde::{Deserialize, Deserializer, Serializer};

        struct One(f64);
        impl serde::Serialize for One {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                super::serialize(&self.0, s)
            }
        }

        pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
            let mut seq = s.serialize_seq(Some(v.len()))?;
            for x in v {
                seq.serialize_element(&One(*x))?;
            }
            seq.end()
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
            Vec::<super::Repr>::deserialize(d)?.into_iter().map(super::decode).collect()
        }
    }
}

/// Why a design could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("evaluation failed: {0}")]
pub struct EvaluationError(pub String);

/// A constrained multi-objective problem over a design vector.
pub trait Problem: Send + Sync {
    /// The design variables.
    fn variables(&self) -> &[DesignVariable];
    /// The objectives.
    fn objectives(&self) -> &[Objective];
    /// The constraints (empty for an unconstrained problem).
    fn constraints(&self) -> &[Constraint];
    /// Evaluates one design. Must be deterministic for a given design.
    fn evaluate(&self, design: &[f64]) -> Result<Evaluation, EvaluationError>;

    /// Total constraint violation of an evaluation (0 = feasible).
    fn violation(&self, e: &Evaluation) -> f64 {
        self.constraints().iter().zip(&e.constraints).map(|(c, &v)| c.violation(v)).sum()
    }
}

/// An optimiser in ask/tell form: it proposes a batch of designs, is told their evaluations,
/// and proposes the next batch. The executor owns the loop, parallel evaluation, budgets and
/// checkpoints; the optimiser owns only its search state, which must be serialisable so a run
/// can resume bit for bit.
pub trait Optimizer {
    /// Designs to evaluate next; an empty batch means the optimiser has converged.
    fn ask(&mut self, problem: &dyn Problem) -> Vec<Vec<f64>>;
    /// Evaluations of the designs of the last `ask`, in the same order.
    fn tell(&mut self, problem: &dyn Problem, designs: Vec<Vec<f64>>, evaluations: Vec<Evaluation>);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn domains_snap_to_admissible_values() {
        assert_eq!(Domain::Continuous { lower: 0.5, upper: 2.0 }.nearest(3.0), 2.0);
        assert_eq!(Domain::Integer { lower: 0, upper: 9 }.nearest(3.6), 4.0);
        assert_eq!(Domain::Catalogue { values: vec![0.5, 0.8, 1.0, 1.5] }.nearest(0.7), 0.8);
    }

    #[test]
    fn failed_evaluations_survive_a_checkpoint_bit_for_bit() {
        // JSON has no NaN or infinity: a failed evaluation must come back as it went, or a
        // study with one could not be resumed (issue #13, item 3).
        let e = Evaluation {
            objectives: vec![f64::NAN, 1.0 / 3.0],
            constraints: vec![f64::INFINITY, f64::NEG_INFINITY],
            failure: Some("the wheel left the beam".into()),
        };
        let text = serde_json::to_string(&e).unwrap();
        let back: Evaluation = serde_json::from_str(&text).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert!(back.objectives[0].is_nan() && back.objectives[1].to_bits() == (1.0f64 / 3.0).to_bits());
        assert_eq!(bits(&back.constraints), bits(&e.constraints));
        assert_eq!(back.failure, e.failure);
        // A hand-edited value is an error, not a panic.
        assert!(serde_json::from_str::<Evaluation>(r#"{"objectives":["lots"],"constraints":[]}"#).is_err());
    }

    #[test]
    fn violation_is_zero_only_when_satisfied() {
        let rmin = Constraint { name: "R_min".into(), limit: 23_814.0, lower_bound: true };
        assert_eq!(rmin.violation(30_000.0), 0.0);
        assert_eq!(rmin.violation(20_000.0), 3_814.0);
        assert!(rmin.violation(f64::NAN).is_infinite());
        let wmax = Constraint { name: "W_max".into(), limit: 0.35, lower_bound: false };
        assert_eq!(wmax.violation(0.3), 0.0);
        assert!((wmax.violation(0.5) - 0.15).abs() < 1e-15);
    }
}
