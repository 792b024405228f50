//! A sample-efficient constrained multi-objective search: ParEGO (Knowles 2006) with
//! Gaussian-process models of the constraints, for studies whose every design costs passages.
//!
//! Round 0 evaluates a Latin hypercube of `2 × batch` designs. Each later round proposes
//! `batch` designs, each for its own random weight vector λ on the simplex: the objectives,
//! scaled to [0, 1] over the designs evaluated so far, are scalarised by the augmented
//! Tchebycheff function f_λ = maxₖ λₖ f̃ₖ + 0.05 Σₖ λₖ f̃ₖ; a Gaussian process ([`crate::gp`])
//! is fitted to f_λ and one to each constraint's margin, and the design maximising
//! expected improvement over the best feasible f_λ times the probability of feasibility
//! (Schonlau, Welch & Jones 1998) is chosen among random candidates and perturbations of the
//! best designs. Before any design is feasible, the probability of feasibility alone is
//! maximised. Failed designs (NaN values) are left out of the models.
//!
//! Everything is deterministic for a seed and the state (the archive and the generator)
//! serialises, so a study resumes bit for bit; the models are refitted at every ask. The
//! archive's non-dominated sorting gives the members' ranks, so the compromise and the
//! Pareto set are chosen as for NSGA-II. Cost per round: one dense Cholesky factorisation of
//! the archive's size per length scale tried and per model — milliseconds for a few hundred
//! designs, nothing beside a passage.

use serde::{Deserialize, Serialize};

use crate::gp::{Gp, expected_improvement, normal_pdf_cdf};
use crate::nsga2::{Member, Nsga2};
use crate::pareto::non_dominated_fronts;
use crate::rng::Rng;
use crate::{Evaluation, Optimizer, Problem};

/// Settings of the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParegoSettings {
    /// Designs proposed per round (round 0: twice as many, a Latin hypercube).
    pub batch: usize,
    /// Random seed.
    pub seed: u64,
    /// Random candidates scored per proposal (besides perturbations of the best designs).
    pub candidates: usize,
}

impl Default for ParegoSettings {
    fn default() -> Self {
        Self { batch: 8, seed: 1, candidates: 2000 }
    }
}

/// The search and its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parego {
    /// Settings.
    pub settings: ParegoSettings,
    /// Every design evaluated so far, ranked by constrained non-dominated sorting.
    pub archive: Vec<Member>,
    /// Rounds told after the initial one.
    pub round: usize,
    rng: Rng,
    pending: Vec<Vec<f64>>,
}

impl Parego {
    /// A search with these settings.
    pub fn new(settings: ParegoSettings) -> Self {
        let rng = Rng::seeded(settings.seed);
        Self { settings, archive: Vec::new(), round: 0, rng, pending: Vec::new() }
    }

    /// Whether a state read from a checkpoint fits `problem`.
    pub fn fits(&self, problem: &dyn Problem) -> Result<(), String> {
        if self.settings.batch == 0 {
            return Err("a batch of 0 designs".into());
        }
        self.archive.iter().try_for_each(|m| m.fits(problem))
    }

    /// A gene vector's position in the unit cube.
    fn unit(problem: &dyn Problem, genes: &[f64]) -> Vec<f64> {
        problem
            .variables()
            .iter()
            .zip(genes)
            .map(|(v, &g)| {
                let (lo, hi) = Nsga2::bounds(&v.domain);
                if hi > lo { (g - lo) / (hi - lo) } else { 0.0 }
            })
            .collect()
    }

    /// Genes from a unit-cube position, repaired to the domains.
    fn genes(problem: &dyn Problem, unit: &[f64]) -> Vec<f64> {
        problem
            .variables()
            .iter()
            .zip(unit)
            .map(|(v, &u)| {
                let (lo, hi) = Nsga2::bounds(&v.domain);
                Nsga2::repair(&v.domain, lo + u.clamp(0.0, 1.0) * (hi - lo))
            })
            .collect()
    }

    fn latin_hypercube(&mut self, n: usize, d: usize) -> Vec<Vec<f64>> {
        let mut columns: Vec<Vec<f64>> = (0..d)
            .map(|_| {
                let mut c: Vec<f64> = (0..n).map(|i| (i as f64 + self.rng.uniform()) / n as f64).collect();
                for i in (1..n).rev() {
                    c.swap(i, self.rng.below(i + 1));
                }
                c
            })
            .collect();
        (0..n).map(|i| columns.iter_mut().map(|c| c[i]).collect()).collect()
    }

    /// A weight vector drawn uniformly on the simplex.
    fn weights(&mut self, m: usize) -> Vec<f64> {
        let e: Vec<f64> = (0..m).map(|_| -(1.0 - self.rng.uniform()).ln()).collect();
        let s: f64 = e.iter().sum();
        e.into_iter().map(|x| x / s).collect()
    }

    /// One proposal for the weights `lambda`, away from the designs already `taken`.
    fn propose(&mut self, problem: &dyn Problem, lambda: &[f64], taken: &[Vec<f64>]) -> Vec<f64> {
        let d = problem.variables().len();
        let usable: Vec<&Member> =
            self.archive.iter().filter(|m| m.minimised.iter().all(|v| v.is_finite())).collect();
        let points: Vec<Vec<f64>> = usable.iter().map(|m| Self::unit(problem, &m.genes)).collect();
        // Objectives scaled over the archive, scalarised by augmented Tchebycheff.
        let m_obj = lambda.len();
        let (lo, hi): (Vec<f64>, Vec<f64>) = (0..m_obj)
            .map(|k| {
                usable
                    .iter()
                    .map(|m| m.minimised[k])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
            })
            .unzip();
        let scalar = |m: &Member| -> f64 {
            let f: Vec<f64> = (0..m_obj)
                .map(|k| if hi[k] > lo[k] { (m.minimised[k] - lo[k]) / (hi[k] - lo[k]) } else { 0.0 })
                .collect();
            let max = f.iter().zip(lambda).map(|(a, l)| a * l).fold(f64::NEG_INFINITY, f64::max);
            max + 0.05 * f.iter().zip(lambda).map(|(a, l)| a * l).sum::<f64>()
        };
        let values: Vec<f64> = usable.iter().map(|m| scalar(m)).collect();
        let objective = Gp::fit(&points, &values);
        // Constraint margins: negative when satisfied.
        let margins: Vec<Option<Gp>> = problem
            .constraints()
            .iter()
            .enumerate()
            .map(|(c, con)| {
                let g: Vec<f64> = usable
                    .iter()
                    .map(|m| {
                        let v = m.evaluation.constraints[c];
                        if con.lower_bound { con.limit - v } else { v - con.limit }
                    })
                    .collect();
                let scale = g.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
                let scaled: Vec<f64> = g.iter().map(|v| v / scale).collect();
                Gp::fit(&points, &scaled)
            })
            .collect();
        let feasible_best = usable
            .iter()
            .zip(&values)
            .filter(|(m, _)| m.violation == 0.0)
            .map(|(_, v)| *v)
            .fold(f64::INFINITY, f64::min);
        let any_feasible = feasible_best.is_finite();
        let score = |u: &[f64]| -> f64 {
            let pof: f64 = margins
                .iter()
                .map(|g| {
                    g.as_ref().map_or(1.0, |g| {
                        let (mu, s) = g.predict(u);
                        if s > 0.0 {
                            normal_pdf_cdf(-mu / s).1
                        } else if mu <= 0.0 {
                            1.0
                        } else {
                            0.0
                        }
                    })
                })
                .product();
            if !any_feasible {
                return pof;
            }
            let ei = objective.as_ref().map_or(1.0, |g| {
                let (mu, s) = g.predict(u);
                expected_improvement(feasible_best, mu, s)
            });
            ei * pof
        };
        // Candidates: uniform, and perturbations of the five best by f_λ (feasible first).
        let mut order: Vec<usize> = (0..usable.len()).collect();
        order.sort_by(|&a, &b| {
            (usable[a].violation > 0.0)
                .cmp(&(usable[b].violation > 0.0))
                .then(values[a].total_cmp(&values[b]))
                .then(a.cmp(&b))
        });
        let mut best: Option<(f64, Vec<f64>)> = None;
        let n_random = self.settings.candidates.max(1);
        let n_local = (n_random / 5).max(1);
        for i in 0..n_random + n_local {
            let u: Vec<f64> = if i < n_random || order.is_empty() {
                (0..d).map(|_| self.rng.uniform()).collect()
            } else {
                let base = &points[order[(i - n_random) % order.len().min(5)]];
                base.iter()
                    .map(|&b| {
                        // A step of about 5 % of the range (sum of two uniforms, centred).
                        (b + 0.05 * (self.rng.uniform() + self.rng.uniform() - 1.0) * 2.0).clamp(0.0, 1.0)
                    })
                    .collect()
            };
            let genes = Self::genes(problem, &u);
            let u = Self::unit(problem, &genes);
            let near = |x: &Vec<f64>| x.iter().zip(&u).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) < 1e-9;
            if taken.iter().any(near) || points.iter().any(near) {
                continue;
            }
            let s = score(&u);
            if s.is_finite() && best.as_ref().is_none_or(|(b, _)| s > *b) {
                best = Some((s, genes));
            }
        }
        best.map(|(_, g)| g).unwrap_or_else(|| {
            let u: Vec<f64> = (0..d).map(|_| self.rng.uniform()).collect();
            Self::genes(problem, &u)
        })
    }

    fn rank(&mut self) {
        let fronts = non_dominated_fronts(&self.archive);
        for (r, front) in fronts.iter().enumerate() {
            for &i in front {
                self.archive[i].rank = r;
            }
        }
    }
}

impl Optimizer for Parego {
    fn ask(&mut self, problem: &dyn Problem) -> Vec<Vec<f64>> {
        let vars = problem.variables();
        let genes: Vec<Vec<f64>> = if self.archive.is_empty() {
            let n = 2 * self.settings.batch.max(1);
            let cube = self.latin_hypercube(n, vars.len());
            cube.iter().map(|u| Self::genes(problem, u)).collect()
        } else {
            let mut taken: Vec<Vec<f64>> = Vec::new();
            let mut out = Vec::new();
            for _ in 0..self.settings.batch {
                let lambda = self.weights(problem.objectives().len().max(1));
                let g = self.propose(problem, &lambda, &taken);
                taken.push(Self::unit(problem, &g));
                out.push(g);
            }
            out
        };
        let designs = genes
            .iter()
            .map(|g| vars.iter().zip(g).map(|(v, &x)| Nsga2::decode(&v.domain, x)).collect())
            .collect();
        self.pending = genes;
        designs
    }

    fn tell(&mut self, problem: &dyn Problem, designs: Vec<Vec<f64>>, evaluations: Vec<Evaluation>) {
        let first = self.archive.is_empty();
        let genes = std::mem::take(&mut self.pending);
        self.archive.extend(
            genes.into_iter().zip(designs).zip(evaluations).map(|((g, d), e)| Member::new(problem, g, d, e)),
        );
        self.rank();
        if !first {
            self.round += 1;
        }
    }
}
