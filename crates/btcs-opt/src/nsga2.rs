//! NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002) with Deb's constrained domination,
//! simulated binary crossover (SBX, Deb & Agrawal 1995) and polynomial mutation (Deb &
//! Goyal 1996), in ask/tell form.
//!
//! Each generation: binary tournaments on (constrained rank, crowding distance) pick parents;
//! SBX and polynomial mutation make `population` children; parents and children together are
//! sorted into constrained non-dominated fronts and the next population is filled front by
//! front, the last front truncated by crowding distance. Variables are searched in a
//! continuous coordinate and repaired to their domain before evaluation: continuous ones are
//! clipped, integers rounded, a catalogue variable is searched over the *index* of its sorted
//! values (so the variation operators see neighbouring grades as neighbours) and the index
//! rounded. The whole state (population, generator) serialises, so a checkpointed run resumes
//! bit for bit. Parameters default to pymoo's (`pymoo.algorithms.moo.nsga2.NSGA2`): SBX
//! probability 0.9 with η_c = 15, mutation probability 1/n per variable with η_m = 20.

use serde::{Deserialize, Serialize};

use crate::pareto::{Scored, crowding_distance, non_dominated_fronts};
use crate::rng::Rng;
use crate::{Domain, Evaluation, Optimizer, Problem, Sense};

/// NSGA-II settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2Settings {
    /// Population size (even; default 100).
    pub population: usize,
    /// Probability that a pair of parents is crossed (default 0.9).
    pub crossover_probability: f64,
    /// SBX distribution index η_c (default 15).
    pub crossover_eta: f64,
    /// Per-variable mutation probability; `None` = 1/n (default).
    pub mutation_probability: Option<f64>,
    /// Polynomial mutation distribution index η_m (default 20).
    pub mutation_eta: f64,
    /// Random seed.
    pub seed: u64,
}

impl Default for Nsga2Settings {
    fn default() -> Self {
        Self {
            population: 100,
            crossover_probability: 0.9,
            crossover_eta: 15.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            seed: 0,
        }
    }
}

/// One evaluated member of the population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Search coordinates (a catalogue variable's index, other variables' values).
    pub genes: Vec<f64>,
    /// The design as evaluated (domain values).
    pub design: Vec<f64>,
    /// The evaluation as reported.
    pub evaluation: Evaluation,
    /// Objectives in minimisation form.
    #[serde(with = "crate::lossless::vec")]
    pub minimised: Vec<f64>,
    /// Total constraint violation.
    #[serde(with = "crate::lossless")]
    pub violation: f64,
    /// Front index (0 = best) in the last sorting.
    pub rank: usize,
    /// Crowding distance in its front.
    #[serde(with = "crate::lossless")]
    pub crowding: f64,
}

impl Member {
    /// An evaluated design: objectives in minimisation form (a NaN counts as +∞, the worst)
    /// and the total violation; unranked.
    pub fn new(problem: &dyn Problem, genes: Vec<f64>, design: Vec<f64>, evaluation: Evaluation) -> Self {
        let minimised = problem
            .objectives()
            .iter()
            .zip(&evaluation.objectives)
            .map(|(o, &v)| {
                let v = if v.is_nan() { f64::INFINITY } else { v };
                if o.sense == Sense::Maximise { -v } else { v }
            })
            .collect();
        let violation = problem.violation(&evaluation);
        Self { genes, design, evaluation, minimised, violation, rank: 0, crowding: 0.0 }
    }
}

impl Member {
    /// Whether this member (from a checkpoint, perhaps edited by hand) has the shape of
    /// `problem`'s designs and evaluations; `Err` says what does not fit.
    pub fn fits(&self, problem: &dyn Problem) -> Result<(), String> {
        let n = problem.variables().len();
        let (o, c) = (problem.objectives().len(), problem.constraints().len());
        let sizes = [
            ("genes", self.genes.len(), n),
            ("design", self.design.len(), n),
            ("objectives", self.evaluation.objectives.len(), o),
            ("minimised objectives", self.minimised.len(), o),
            ("constraints", self.evaluation.constraints.len(), c),
        ];
        for (what, got, want) in sizes {
            if got != want {
                return Err(format!("a member has {got} {what}, the study {want}"));
            }
        }
        if self.genes.iter().chain(&self.design).any(|x| !x.is_finite()) {
            return Err("a member's design is not finite".into());
        }
        Ok(())
    }
}

impl Nsga2 {
    /// Whether a state read from a checkpoint fits `problem` (population size, every
    /// member's shape): a hand-edited or foreign checkpoint is an error, never a panic later.
    pub fn fits(&self, problem: &dyn Problem) -> Result<(), String> {
        let p = self.settings.population;
        if p < 4 || !p.is_multiple_of(2) {
            return Err(format!("the population must be even and at least 4, the checkpoint says {p}"));
        }
        if !self.population.is_empty() && self.population.len() != p {
            return Err(format!("{} members for a population of {p}", self.population.len()));
        }
        self.population.iter().try_for_each(|m| m.fits(problem))
    }
}

impl Scored for Member {
    fn objectives(&self) -> &[f64] {
        &self.minimised
    }
    fn violation(&self) -> f64 {
        self.violation
    }
}

/// The NSGA-II optimiser and its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2 {
    /// Settings.
    pub settings: Nsga2Settings,
    /// Current population (empty before the first `tell`).
    pub population: Vec<Member>,
    /// Generations completed (0 after the initial population).
    pub generation: usize,
    rng: Rng,
    /// Genes of the designs handed out by the last `ask`.
    pending: Vec<Vec<f64>>,
}

impl Nsga2 {
    /// An optimiser with these settings; nothing is sampled until the first `ask`.
    pub fn new(settings: Nsga2Settings) -> Self {
        let rng = Rng::seeded(settings.seed);
        Self { settings, population: Vec::new(), generation: 0, rng, pending: Vec::new() }
    }

    /// The members of the first front (the current approximation of the Pareto set).
    pub fn front(&self) -> Vec<&Member> {
        self.population.iter().filter(|m| m.rank == 0).collect()
    }

    pub(crate) fn bounds(domain: &Domain) -> (f64, f64) {
        match domain {
            Domain::Continuous { lower, upper } => (*lower, *upper),
            Domain::Integer { lower, upper } => (*lower as f64, *upper as f64),
            Domain::Catalogue { values } => (0.0, values.len().saturating_sub(1) as f64),
        }
    }

    pub(crate) fn decode(domain: &Domain, gene: f64) -> f64 {
        match domain {
            Domain::Catalogue { values } => {
                let i = gene.round().clamp(0.0, values.len().saturating_sub(1) as f64) as usize;
                values[i]
            }
            d => d.nearest(gene),
        }
    }

    /// Repairs genes to their domain's search coordinates (integer and index genes rounded).
    pub(crate) fn repair(domain: &Domain, gene: f64) -> f64 {
        let (lo, hi) = Self::bounds(domain);
        let g = gene.clamp(lo, hi);
        match domain {
            Domain::Continuous { .. } => g,
            _ => g.round(),
        }
    }

    /// Binary tournament: lower rank, then larger crowding, then the first drawn.
    fn tournament(&mut self) -> usize {
        let n = self.population.len();
        let (a, b) = (self.rng.below(n), self.rng.below(n));
        let (pa, pb) = (&self.population[a], &self.population[b]);
        if pa.rank != pb.rank {
            return if pa.rank < pb.rank { a } else { b };
        }
        if pa.crowding != pb.crowding {
            return if pa.crowding > pb.crowding { a } else { b };
        }
        a
    }

    /// SBX on one pair of genes within [lo, hi] (pymoo's bounded variant).
    fn sbx(&mut self, x1: f64, x2: f64, lo: f64, hi: f64) -> (f64, f64) {
        if (x1 - x2).abs() <= 1e-14 || hi <= lo {
            return (x1, x2);
        }
        let eta = self.settings.crossover_eta;
        let (y1, y2) = if x1 < x2 { (x1, x2) } else { (x2, x1) };
        let u = self.rng.uniform();
        let child = |beta: f64, sign: f64| {
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            let betaq = if u <= 1.0 / alpha {
                (u * alpha).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
            };
            0.5 * ((y1 + y2) + sign * betaq * (y2 - y1))
        };
        let c1 = child(1.0 + 2.0 * (y1 - lo) / (y2 - y1), -1.0).clamp(lo, hi);
        let c2 = child(1.0 + 2.0 * (hi - y2) / (y2 - y1), 1.0).clamp(lo, hi);
        // Exchange the children with probability ½.
        if self.rng.uniform() < 0.5 { (c2, c1) } else { (c1, c2) }
    }

    /// Polynomial mutation of one gene within [lo, hi].
    fn mutate(&mut self, x: f64, lo: f64, hi: f64) -> f64 {
        if hi <= lo {
            return x;
        }
        let eta = self.settings.mutation_eta;
        let (d1, d2) = ((x - lo) / (hi - lo), (hi - x) / (hi - lo));
        let u = self.rng.uniform();
        let p = 1.0 / (eta + 1.0);
        let dq = if u < 0.5 {
            (2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0)).powf(p) - 1.0
        } else {
            1.0 - (2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0)).powf(p)
        };
        (x + dq * (hi - lo)).clamp(lo, hi)
    }

    fn offspring(&mut self, problem: &dyn Problem) -> Vec<Vec<f64>> {
        let vars = problem.variables();
        let n = vars.len();
        let pm = self.settings.mutation_probability.unwrap_or(1.0 / n.max(1) as f64);
        let mut children = Vec::with_capacity(self.settings.population);
        while children.len() < self.settings.population {
            let (a, b) = (self.tournament(), self.tournament());
            let mut c1 = self.population[a].genes.clone();
            let mut c2 = self.population[b].genes.clone();
            if self.rng.uniform() < self.settings.crossover_probability {
                for (k, v) in vars.iter().enumerate() {
                    // Each variable is crossed with probability ½ (pymoo's SBX, prob_var = 0.5).
                    if self.rng.uniform() < 0.5 {
                        let (lo, hi) = Self::bounds(&v.domain);
                        (c1[k], c2[k]) = self.sbx(c1[k], c2[k], lo, hi);
                    }
                }
            }
            for c in [&mut c1, &mut c2] {
                for (k, v) in vars.iter().enumerate() {
                    if self.rng.uniform() < pm {
                        let (lo, hi) = Self::bounds(&v.domain);
                        c[k] = self.mutate(c[k], lo, hi);
                    }
                    c[k] = Self::repair(&v.domain, c[k]);
                }
            }
            children.push(c1);
            if children.len() < self.settings.population {
                children.push(c2);
            }
        }
        children
    }

    /// Ranks `members` and keeps the best `size` (fronts, then crowding).
    fn survive(members: Vec<Member>, size: usize) -> Vec<Member> {
        let fronts = non_dominated_fronts(&members);
        let mut chosen: Vec<(usize, usize, f64)> = Vec::with_capacity(size); // (member, rank, crowding)
        for (rank, front) in fronts.iter().enumerate() {
            if chosen.len() >= size {
                break;
            }
            let crowd = crowding_distance(&members, front);
            let mut order: Vec<usize> = (0..front.len()).collect();
            if chosen.len() + front.len() > size {
                // Largest crowding first; ties by position for determinism.
                order.sort_by(|&a, &b| crowd[b].total_cmp(&crowd[a]).then(a.cmp(&b)));
                order.truncate(size - chosen.len());
            }
            chosen.extend(order.into_iter().map(|i| (front[i], rank, crowd[i])));
        }
        let mut slots: Vec<Option<Member>> = members.into_iter().map(Some).collect();
        chosen
            .into_iter()
            .map(|(i, rank, crowding)| {
                let mut m = slots[i].take().expect("each member once");
                m.rank = rank;
                m.crowding = crowding;
                m
            })
            .collect()
    }
}

impl Optimizer for Nsga2 {
    fn ask(&mut self, problem: &dyn Problem) -> Vec<Vec<f64>> {
        let vars = problem.variables();
        let genes: Vec<Vec<f64>> = if self.population.is_empty() {
            (0..self.settings.population)
                .map(|_| {
                    vars.iter()
                        .map(|v| {
                            let (lo, hi) = Self::bounds(&v.domain);
                            Self::repair(&v.domain, lo + self.rng.uniform() * (hi - lo))
                        })
                        .collect()
                })
                .collect()
        } else {
            self.offspring(problem)
        };
        let designs = genes
            .iter()
            .map(|g| vars.iter().zip(g).map(|(v, &x)| Self::decode(&v.domain, x)).collect())
            .collect();
        self.pending = genes;
        designs
    }

    fn tell(&mut self, problem: &dyn Problem, designs: Vec<Vec<f64>>, evaluations: Vec<Evaluation>) {
        let genes = std::mem::take(&mut self.pending);
        let mut members: Vec<Member> = genes
            .into_iter()
            .zip(designs)
            .zip(evaluations)
            .map(|((g, d), e)| Member::new(problem, g, d, e))
            .collect();
        let first = self.population.is_empty();
        members.splice(0..0, std::mem::take(&mut self.population));
        self.population = Self::survive(members, self.settings.population);
        if !first {
            self.generation += 1;
        }
    }
}
