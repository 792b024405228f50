//! Search algorithms as plugins. A [`Search`] is an [`Optimizer`] whose state can be
//! checkpointed (serialised with its name, so a checkpoint says which algorithm it holds) and
//! whose designs the study's observers can read. Each algorithm registers a builder beside its
//! implementation with [`register_algorithm!`](crate::register_algorithm); a study names it
//! (`algorithm = "nsga2"`) and [`build`] makes it — the study loop never lists algorithms.

use serde::{Deserialize, Serialize};

use crate::nsga2::{Member, Nsga2, Nsga2Settings};
use crate::parego::{Parego, ParegoSettings};
use crate::pattern::{PatternSearch, PatternSettings};
use crate::{Optimizer, Problem};

/// A checkpointable search algorithm (an extension point).
#[typetag::serde(tag = "algorithm")]
pub trait Search: Optimizer + Send {
    /// The designs the outputs describe: a population, or an incumbent.
    fn members(&self) -> Vec<&Member>;
    /// Generations (iterations) completed after the initial round.
    fn generation(&self) -> usize;
    /// A one-line description for reports, e.g. "NSGA-II, population 16".
    fn label(&self) -> String;
    /// Whether a state read from a checkpoint fits `problem` (its variables, objectives and
    /// constraints); the reason when it does not.
    fn fits(&self, problem: &dyn Problem) -> Result<(), String>;

    /// Rounds of ask/tell done, the initial one included.
    fn rounds(&self) -> usize {
        if self.members().is_empty() { 0 } else { self.generation() + 1 }
    }
}

/// What a study gives an algorithm to start from.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SearchSettings {
    /// Designs per generation (population-based methods).
    pub population: usize,
    /// Random seed.
    pub seed: u64,
    /// The design as written (domain values): where a local method starts.
    pub start: Option<Vec<f64>>,
    /// Weights of a weighted sum of the objectives in minimisation form (single-objective
    /// methods); `None`: the first objective alone.
    pub weights: Option<Vec<f64>>,
}

/// A registered algorithm: its name in a study, a one-line summary and its builder.
pub struct AlgorithmEntry {
    /// The name a study gives (`algorithm = "…"`).
    pub name: &'static str,
    /// One line for listings.
    pub summary: &'static str,
    /// Makes a fresh search.
    pub build: fn(&SearchSettings) -> Box<dyn Search>,
}

inventory::collect!(AlgorithmEntry);

/// Registers a search algorithm under a name, beside its implementation (also from another
/// crate linked into the program).
#[macro_export]
macro_rules! register_algorithm {
    (name: $name:expr, summary: $summary:expr, build: $build:expr $(,)?) => {
        $crate::inventory::submit! {
            $crate::search::AlgorithmEntry { name: $name, summary: $summary, build: $build }
        }
    };
}

/// Every registered algorithm, by name.
pub fn algorithms() -> Vec<&'static AlgorithmEntry> {
    let mut v: Vec<&AlgorithmEntry> = inventory::iter::<AlgorithmEntry>.into_iter().collect();
    v.sort_by_key(|a| a.name);
    v
}

/// A fresh search of the algorithm named `name`; the known names when there is none.
pub fn build(name: &str, settings: &SearchSettings) -> Result<Box<dyn Search>, String> {
    algorithms().into_iter().find(|a| a.name == name).map(|a| (a.build)(settings)).ok_or_else(|| {
        let known: Vec<&str> = algorithms().iter().map(|a| a.name).collect();
        format!("unknown algorithm `{name}`; known: {}", known.join(", "))
    })
}

#[typetag::serde(name = "nsga2")]
impl Search for Nsga2 {
    fn members(&self) -> Vec<&Member> {
        self.population.iter().collect()
    }
    fn generation(&self) -> usize {
        self.generation
    }
    fn label(&self) -> String {
        format!("NSGA-II, population {}", self.settings.population)
    }
    fn fits(&self, problem: &dyn Problem) -> Result<(), String> {
        Nsga2::fits(self, problem)
    }
}

register_algorithm! {
    name: "nsga2",
    summary: "NSGA-II with constrained domination: the set of compromise designs",
    build: |s| Box::new(Nsga2::new(Nsga2Settings { population: s.population, seed: s.seed, ..Nsga2Settings::default() })),
}

#[typetag::serde(name = "pattern-search")]
impl Search for PatternSearch {
    fn members(&self) -> Vec<&Member> {
        self.incumbent.iter().collect()
    }
    fn generation(&self) -> usize {
        self.iteration
    }
    fn label(&self) -> String {
        format!("pattern search, final step {:.2e}", self.step)
    }
    fn fits(&self, problem: &dyn Problem) -> Result<(), String> {
        PatternSearch::fits(self, problem)
    }
}

register_algorithm! {
    name: "pattern-search",
    summary: "compass search with feasibility rules: one design (the one written) refined",
    build: |s| Box::new(PatternSearch::new(PatternSettings {
        start: s.start.clone(),
        weights: s.weights.clone(),
        ..PatternSettings::default()
    })),
}

#[typetag::serde(name = "parego")]
impl Search for Parego {
    fn members(&self) -> Vec<&Member> {
        self.archive.iter().collect()
    }
    fn generation(&self) -> usize {
        self.round
    }
    fn label(&self) -> String {
        format!("ParEGO (Gaussian-process surrogates), {} designs per round", self.settings.batch)
    }
    fn fits(&self, problem: &dyn Problem) -> Result<(), String> {
        Parego::fits(self, problem)
    }
}

register_algorithm! {
    name: "parego",
    summary: "ParEGO with Gaussian-process models of objectives and constraints: few, costly designs",
    build: |s| Box::new(Parego::new(ParegoSettings { batch: s.population, seed: s.seed, ..ParegoSettings::default() })),
}
