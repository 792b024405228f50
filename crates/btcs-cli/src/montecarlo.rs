//! Monte Carlo over irregularity realisations (`btcs montecarlo FILE --realisations N`): the
//! scenario run once per realisation of its random rail profile, in parallel, and its
//! criteria summarised over the ensemble — mean, σ, percentiles, and for every constraint the
//! probability of violation with its 95 % Wilson interval — with the estimates' convergence
//! against the number of realisations.
//!
//! Realisation k (1-based) draws the profile with seed `base + k − 1`, where `base` is
//! `--seed` or the scenario's own seed: realisation k is exactly the scenario run with that
//! seed (`btcs simulate FILE --set contact.irregularity.seed=…`), and the results do not
//! depend on the number of threads (realisations are collected in their order).
//!
//! **Scattered parameters** (`--scatter KEY=normal(mean, sd)` or `KEY=uniform(low, high)`,
//! any scenario key as `--set` names it: `speed`, `track.pad.stiffness`,
//! `vehicles[0].vehicle.body_mass`): each realisation also draws every such key, from
//! SplitMix64 seeded by the realisation's seed and the scatter's position (Box–Muller for
//! the normal), so a realisation is reproducible on its own; the drawn values are columns of
//! `realisations.csv`.
//!
//! Files: `realisations.csv` (`realisation,seed,<scattered keys…>,<criteria…>,feasible`), `statistics.csv`
//! (`criterion,unit,n,mean,std,standard_error,min,p5,p50,p95,p99,max`), `constraints.csv`
//! (`constraint,criterion,kind,limit,violations,realisations,probability,wilson_low,
//! wilson_high`), `convergence.csv` (the running estimates after each realisation),
//! `convergence.png/svg`, `summary.json` and `report.md`, written atomically with the
//! provenance. Statistics: `btcs_criteria::ensemble`; docs/montecarlo.md.

use std::fmt::Write as _;
use std::path::Path;

use btcs::criteria::ensemble::{EnsembleSummary, Z95, summarise, wilson};
use btcs::pipeline::CriterionValue;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;

use crate::spread::Spread;

/// Most realisations one call runs.
pub const MAX_REALISATIONS: usize = 1_000_000;

/// One realisation's result.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Realisation {
    /// Its number, 1-based.
    pub index: usize,
    /// The profile's seed.
    pub seed: u64,
    /// The values drawn for the scattered parameters, in their order.
    pub drawn: Vec<f64>,
    /// Its criteria, in scenario order.
    #[serde(with = "crate::spread::criteria_wire")]
    pub criteria: Vec<CriterionValue>,
}

/// A distribution of a scattered parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Normal with mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (≥ 0).
        sd: f64,
    },
    /// Uniform on [low, high].
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
}

/// A scenario key drawn anew in every realisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Scatter {
    /// The key, as `--set` names it.
    pub key: String,
    /// Its distribution.
    pub distribution: Distribution,
}

impl Scatter {
    /// Parses `KEY=normal(mean, sd)` or `KEY=uniform(low, high)`.
    pub fn parse(arg: &str) -> Result<Self, String> {
        let bad = || format!("--scatter {arg}: expected KEY=normal(MEAN, SD) or KEY=uniform(LOW, HIGH)");
        let (key, dist) = arg.split_once('=').ok_or_else(bad)?;
        let (name, rest) = dist.trim().split_once('(').ok_or_else(bad)?;
        let args: Vec<f64> = rest
            .strip_suffix(')')
            .ok_or_else(bad)?
            .split(',')
            .map(|a| a.trim().parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        let [a, b] = args[..] else { return Err(bad()) };
        if !(a.is_finite() && b.is_finite()) {
            return Err(bad());
        }
        let distribution = match name.trim() {
            "normal" if b >= 0.0 => Distribution::Normal { mean: a, sd: b },
            "uniform" if b >= a => Distribution::Uniform { low: a, high: b },
            "normal" => return Err(format!("--scatter {arg}: the standard deviation must be ≥ 0")),
            "uniform" => return Err(format!("--scatter {arg}: need LOW ≤ HIGH")),
            _ => return Err(bad()),
        };
        btcs::overrides::KeyOverride::parse(&format!("{}=0", key.trim()))?;
        Ok(Self { key: key.trim().to_string(), distribution })
    }

    /// The value of realisation seed `seed` for the `j`-th scatter.
    pub fn draw(&self, seed: u64, j: usize) -> f64 {
        let mut state = seed ^ 0xD1B5_4A32_D192_ED03u64.wrapping_mul(j as u64 + 1);
        let mut next = || {
            // SplitMix64 (Steele, Lea & Flood 2014), to (0, 1).
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 + 0.5 / (1u64 << 53) as f64
        };
        match self.distribution {
            Distribution::Uniform { low, high } => low + (high - low) * next(),
            Distribution::Normal { mean, sd } => {
                let (u1, u2) = (next(), next());
                mean + sd * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
            }
        }
    }
}

impl Realisation {
    /// `true` when every constraint passes.
    pub fn feasible(&self) -> bool {
        self.criteria.iter().all(|c| c.limits.check(c.value).iter().all(|k| k.pass))
    }
}

/// One constraint over the ensemble.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintEstimate {
    /// `R_min`, or `name.lower`/`name.upper` for a criterion with both limits.
    pub name: String,
    /// The criterion.
    pub criterion: String,
    /// `lower` or `upper`.
    pub kind: &'static str,
    /// The limit.
    pub limit: f64,
    /// Realisations that violate it.
    pub violations: usize,
    /// Realisations.
    pub realisations: usize,
    /// The 95 % Wilson interval of the probability of violation.
    pub interval: (f64, f64),
}

impl ConstraintEstimate {
    /// The estimated probability of violation, violations / realisations.
    pub fn probability(&self) -> f64 {
        self.violations as f64 / self.realisations as f64
    }
}

/// The scenario with the profile of realisation `k` (1-based) from `base`.
pub fn realisation_scenario(scenario: &btcs::Scenario, base: u64, k: usize) -> btcs::Scenario {
    let case = btcs::study::LoadCase {
        name: None,
        train: None,
        speed: None,
        seed: Some(base.wrapping_add(k as u64 - 1)),
        realisations: None,
    };
    scenario.with_case(&case)
}

/// Realisation `k` with its scattered parameters drawn and applied (through the scenario's
/// JSON form, so that every check of a file applies to the result): the scenario and the
/// drawn values.
pub fn scattered_scenario(
    scenario: &btcs::Scenario,
    base: u64,
    k: usize,
    scatters: &[Scatter],
) -> Result<(btcs::Scenario, Vec<f64>), String> {
    let s = realisation_scenario(scenario, base, k);
    if scatters.is_empty() {
        return Ok((s, Vec::new()));
    }
    // The realisation's own seed (the one its profile is drawn with).
    let seed = s.contact.irregularity.seed().unwrap_or(base);
    let drawn: Vec<f64> = scatters.iter().enumerate().map(|(j, sc)| sc.draw(seed, j)).collect();
    let overrides = scatters
        .iter()
        .zip(&drawn)
        .map(|(sc, v)| btcs::overrides::KeyOverride::parse(&format!("{}={v:e}", sc.key)))
        .collect::<Result<Vec<_>, _>>()?;
    let json = serde_json::to_string(&s).map_err(|e| e.to_string())?;
    let text = btcs::overrides::apply(&json, btcs::diagnostics::Format::Json, &overrides)?;
    let name = format!("realisation {k}");
    let s = btcs::diagnostics::parse(&text, &name, btcs::diagnostics::Format::Json).map_err(|e| {
        format!(
            "{name} with {}: {e}",
            overrides.iter().map(|o| o.text.as_str()).collect::<Vec<_>>().join(", ")
        )
    })?;
    Ok((s, drawn))
}

/// The base seed: `seed`, or the scenario's random profile's own; an error when the
/// scenario has no random profile.
pub fn base_seed(scenario: &btcs::Scenario, seed: Option<u64>) -> Result<u64, String> {
    match (scenario.contact.irregularity.seed(), seed) {
        (None, _) => Err("a Monte Carlo over irregularity realisations needs a random rail profile: \
             [contact] irregularity = { type = \"random\", … }"
            .into()),
        (Some(own), given) => Ok(given.unwrap_or(own)),
    }
}

/// Runs realisations 1..=`n` from `base` on `jobs` threads (0: one per core), in order.
pub fn run(
    scenario: &btcs::Scenario,
    n: usize,
    base: u64,
    scatters: &[Scatter],
    jobs: usize,
    quiet: bool,
) -> Result<Vec<Realisation>, String> {
    run_with(scenario, n, base, scatters, &Spread::Threads(jobs), quiet)
}

/// Realisation `k` (1-based) from `base`: its scenario drawn and simulated.
pub fn realisation(
    scenario: &btcs::Scenario,
    base: u64,
    k: usize,
    scatters: &[Scatter],
) -> Result<Realisation, String> {
    let (s, drawn) = scattered_scenario(scenario, base, k, scatters)?;
    let seed = s.contact.irregularity.seed().unwrap_or(base);
    let outcome = btcs::simulate(&s).map_err(|e| format!("realisation {k} (seed {seed}): {e}"))?;
    Ok(Realisation { index: k, seed, drawn, criteria: outcome.criteria })
}

/// [`run`] with the realisations computed where `spread` says (threads, or MPI ranks).
pub fn run_with(
    scenario: &btcs::Scenario,
    n: usize,
    base: u64,
    scatters: &[Scatter],
    spread: &Spread,
    quiet: bool,
) -> Result<Vec<Realisation>, String> {
    if n == 0 || n > MAX_REALISATIONS {
        return Err(format!("--realisations {n}: expected 1 … {MAX_REALISATIONS}"));
    }
    if scenario.criteria.is_empty() {
        return Err("the scenario defines no [[criteria]]: a Monte Carlo summarises criteria".into());
    }
    let bar = ProgressBar::with_draw_target(
        Some(n as u64),
        if quiet { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() },
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} realisations ({eta} left)",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let one = |k: usize| realisation(scenario, base, k + 1, scatters);
    let out = spread.map(n, &one, &|_, _| bar.inc(1));
    bar.finish_and_clear();
    out
}

/// Every constraint of the criteria over `realisations` (the first `m` of them).
pub fn constraints(realisations: &[Realisation]) -> Vec<ConstraintEstimate> {
    let Some(first) = realisations.first() else { return Vec::new() };
    let mut out = Vec::new();
    for (j, c) in first.criteria.iter().enumerate() {
        let both = c.limits.lower.is_some() && c.limits.upper.is_some();
        for (k, check) in c.limits.check(c.value).into_iter().enumerate() {
            let violations = realisations
                .iter()
                .filter(|r| !r.criteria[j].limits.check(r.criteria[j].value)[k].pass)
                .count();
            let kind = check.kind.name();
            out.push(ConstraintEstimate {
                name: if both { format!("{}.{kind}", c.name) } else { c.name.clone() },
                criterion: c.name.clone(),
                kind,
                limit: check.limit,
                violations,
                realisations: realisations.len(),
                interval: wilson(violations, realisations.len(), Z95),
            });
        }
    }
    out
}

/// The estimates after each realisation m = 1 … n, in one pass: every criterion's running
/// mean and standard error (Welford's update), every constraint's running violations.
struct Running {
    /// `[m − 1][criterion]`: (mean, standard error; NaN for m = 1).
    means: Vec<Vec<(f64, f64)>>,
    /// `[m − 1][constraint]`: violations among the first m.
    violations: Vec<Vec<usize>>,
}

impl Running {
    fn of(realisations: &[Realisation]) -> Self {
        let Some(first) = realisations.first() else { return Self { means: vec![], violations: vec![] } };
        let nc = first.criteria.len();
        let (mut mean, mut m2) = (vec![0.0; nc], vec![0.0; nc]);
        let mut count = vec![0usize; constraints(&realisations[..1]).len()];
        let (mut means, mut violations) = (Vec::new(), Vec::new());
        for (i, r) in realisations.iter().enumerate() {
            let m = (i + 1) as f64;
            let mut row = Vec::with_capacity(nc);
            for (j, c) in r.criteria.iter().enumerate() {
                let d = c.value - mean[j];
                mean[j] += d / m;
                m2[j] += d * (c.value - mean[j]);
                let se = if i == 0 { f64::NAN } else { (m2[j] / (m - 1.0) / m).sqrt() };
                row.push((mean[j], se));
            }
            means.push(row);
            let mut k = 0;
            for c in &r.criteria {
                for check in c.limits.check(c.value) {
                    count[k] += usize::from(!check.pass);
                    k += 1;
                }
            }
            violations.push(count.clone());
        }
        Self { means, violations }
    }
}

/// The statistics of each criterion: `(name, unit, summary)`.
pub fn statistics(realisations: &[Realisation]) -> Vec<(String, String, Option<EnsembleSummary>)> {
    let Some(first) = realisations.first() else { return Vec::new() };
    (0..first.criteria.len())
        .map(|j| {
            let values: Vec<f64> = realisations.iter().map(|r| r.criteria[j].value).collect();
            (first.criteria[j].name.clone(), first.criteria[j].unit.clone(), summarise(&values))
        })
        .collect()
}

/// Runs the Monte Carlo and writes its directory `out` (atomically, with `provenance`).
#[allow(clippy::too_many_arguments)]
pub fn montecarlo(
    scenario: &btcs::Scenario,
    n: usize,
    seed: Option<u64>,
    scatters: &[Scatter],
    jobs: usize,
    quiet: bool,
    out: &Path,
    provenance: &btcs::output::Provenance,
) -> Result<Vec<Realisation>, String> {
    let study = Study { realisations: n, seed, scatters };
    montecarlo_with(scenario, &study, &Spread::Threads(jobs), quiet, out, provenance)
}

/// What a Monte Carlo draws: `realisations` realisations from the base `seed` (default the
/// profile's own), with `scatters` drawn per realisation.
pub struct Study<'a> {
    /// How many realisations.
    pub realisations: usize,
    /// The base seed, if given.
    pub seed: Option<u64>,
    /// The scattered parameters.
    pub scatters: &'a [Scatter],
}

/// [`montecarlo`] with the realisations computed where `spread` says (threads, or MPI ranks).
pub fn montecarlo_with(
    scenario: &btcs::Scenario,
    study: &Study,
    spread: &Spread,
    quiet: bool,
    out: &Path,
    provenance: &btcs::output::Provenance,
) -> Result<Vec<Realisation>, String> {
    let Study { realisations: n, seed, scatters } = *study;
    let base = base_seed(scenario, seed)?;
    let realisations = run_with(scenario, n, base, scatters, spread, quiet)?;
    let stats = statistics(&realisations);
    let estimates = constraints(&realisations);
    let keys: Vec<&str> = scatters.iter().map(|s| s.key.as_str()).collect();
    let tables = Tables::of(&realisations, &keys, &stats, &estimates).map_err(|e| e.to_string())?;
    let summary = json!({
        "title": scenario.title,
        "realisations": n,
        "base_seed": base,
        "scattered": scatters.iter().map(|s| s.key.clone()).collect::<Vec<_>>(),
        "statistics": stats.iter().map(|(name, unit, s)| (name.clone(), json!({"unit": unit, "summary": s}))).collect::<serde_json::Map<_, _>>(),
        "constraints": estimates.iter().map(|c| (c.name.clone(), json!({
            "criterion": c.criterion, "kind": c.kind, "limit": c.limit, "violations": c.violations,
            "probability": c.probability(), "wilson_95": [c.interval.0, c.interval.1]}))).collect::<serde_json::Map<_, _>>(),
        "feasible_in_every_realisation": realisations.iter().all(Realisation::feasible),
    });
    btcs::output::write_dir_atomically(out, |tmp| {
        provenance.write(tmp)?;
        for (name, text) in [
            ("realisations.csv", &tables.realisations),
            ("statistics.csv", &tables.statistics),
            ("constraints.csv", &tables.constraints),
            ("convergence.csv", &tables.convergence),
        ] {
            std::fs::write(tmp.join(name), text)?;
        }
        std::fs::write(tmp.join("summary.json"), serde_json::to_string_pretty(&summary)? + "\n")?;
        let figure = convergence_figure(tmp, &realisations, &estimates).map_err(std::io::Error::other)?;
        std::fs::write(tmp.join("report.md"), report(scenario, base, &stats, &estimates, &figure))
    })
    .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    if !quiet {
        eprintln!("{n} realisations → {}", out.display());
    }
    Ok(realisations)
}

/// The four tables as CSV text.
struct Tables {
    realisations: String,
    statistics: String,
    constraints: String,
    convergence: String,
}

impl Tables {
    fn of(
        realisations: &[Realisation],
        scattered: &[&str],
        stats: &[(String, String, Option<EnsembleSummary>)],
        estimates: &[ConstraintEstimate],
    ) -> std::io::Result<Self> {
        let names: Vec<&str> = stats.iter().map(|s| s.0.as_str()).collect();
        let realisations_csv = btcs::table::to_string(|t| {
            t.row(
                ["realisation", "seed"]
                    .into_iter()
                    .chain(scattered.iter().copied())
                    .chain(names.iter().copied())
                    .chain(["feasible"]),
            )?;
            for r in realisations {
                t.cell(r.index)?;
                t.cell(r.seed)?;
                for v in &r.drawn {
                    t.cell(v)?;
                }
                for c in &r.criteria {
                    t.cell(c.value)?;
                }
                t.cell(r.feasible())?;
                t.end_row()?;
            }
            Ok(())
        })?;
        let statistics = btcs::table::to_string(|t| {
            t.row([
                "criterion",
                "unit",
                "n",
                "mean",
                "std",
                "standard_error",
                "min",
                "p5",
                "p50",
                "p95",
                "p99",
                "max",
            ])?;
            for (name, unit, s) in stats {
                t.cell(name)?;
                t.cell(unit)?;
                match s {
                    Some(s) => {
                        t.cell(s.n)?;
                        for v in [s.mean, s.std, s.standard_error, s.min, s.p5, s.p50, s.p95, s.p99, s.max] {
                            t.cell(v)?;
                        }
                    }
                    None => {
                        for _ in 0..10 {
                            t.cell("NaN")?;
                        }
                    }
                }
                t.end_row()?;
            }
            Ok(())
        })?;
        let constraints_csv = btcs::table::to_string(|t| {
            t.row([
                "constraint",
                "criterion",
                "kind",
                "limit",
                "violations",
                "realisations",
                "probability",
                "wilson_low",
                "wilson_high",
            ])?;
            for c in estimates {
                t.cell(&c.name)?;
                t.cell(&c.criterion)?;
                t.cell(c.kind)?;
                t.cell(c.limit)?;
                t.cell(c.violations)?;
                t.cell(c.realisations)?;
                for v in [c.probability(), c.interval.0, c.interval.1] {
                    t.cell(v)?;
                }
                t.end_row()?;
            }
            Ok(())
        })?;
        // After each realisation m: every criterion's running mean and every constraint's
        // running probability of violation.
        let running = Running::of(realisations);
        let convergence = btcs::table::to_string(|t| {
            t.row(
                std::iter::once("n".to_string())
                    .chain(names.iter().map(|n| format!("{n}.mean")))
                    .chain(estimates.iter().map(|c| format!("{}.probability", c.name))),
            )?;
            for (i, (means, violations)) in running.means.iter().zip(&running.violations).enumerate() {
                t.cell(i + 1)?;
                for (mean, _) in means {
                    t.cell(mean)?;
                }
                for v in violations {
                    t.cell(*v as f64 / (i + 1) as f64)?;
                }
                t.end_row()?;
            }
            Ok(())
        })?;
        Ok(Self { realisations: realisations_csv, statistics, constraints: constraints_csv, convergence })
    }
}

/// Each criterion's running mean with its ±1.96 standard-error band, and each constraint's
/// running probability of violation with its Wilson band, against the realisations.
fn convergence_figure(
    dir: &Path,
    realisations: &[Realisation],
    estimates: &[ConstraintEstimate],
) -> Result<String, String> {
    let first = &realisations[0];
    let running = Running::of(realisations);
    let x = |i: usize| (i + 1) as f64;
    let mut charts: Vec<crate::plot::LineChart> = Vec::new();
    for (j, c) in first.criteria.iter().enumerate() {
        let at = |i: usize| running.means[i][j];
        let band = |sign: f64| -> Vec<(f64, f64)> {
            (1..realisations.len()).map(|i| (x(i), at(i).0 + sign * Z95 * at(i).1)).collect()
        };
        charts.push((
            format!("{}: running mean", c.name),
            "realisations".into(),
            c.unit.clone(),
            vec![
                ("mean".into(), (0..realisations.len()).map(|i| (x(i), at(i).0)).collect(), false),
                ("mean − 1.96 SE".into(), band(-1.0), true),
                ("mean + 1.96 SE".into(), band(1.0), true),
            ],
        ));
    }
    if !estimates.is_empty() {
        let mut lines = Vec::new();
        for (k, c) in estimates.iter().enumerate() {
            let p = |i: usize| running.violations[i][k];
            lines.push((
                c.name.clone(),
                (0..realisations.len()).map(|i| (x(i), p(i) as f64 / x(i))).collect(),
                false,
            ));
            lines.push((
                format!("{} Wilson 95 % (upper)", c.name),
                (0..realisations.len()).map(|i| (x(i), wilson(p(i), i + 1, Z95).1)).collect(),
                true,
            ));
        }
        charts.push((
            "Probability of violating each constraint".into(),
            "realisations".into(),
            "P".into(),
            lines,
        ));
    }
    crate::plot::line_charts(dir, "convergence", &charts)
}

fn report(
    scenario: &btcs::Scenario,
    base: u64,
    stats: &[(String, String, Option<EnsembleSummary>)],
    estimates: &[ConstraintEstimate],
    figure: &str,
) -> String {
    let n = stats.first().and_then(|s| s.2).map_or(0, |s| s.n);
    let mut r = format!(
        "# Monte Carlo: {}\n\n{n} realisations of the rail profile, seeds {base} … {} \
         (realisation k uses seed {base} + k − 1). Tables: `realisations.csv`, `statistics.csv`, \
         `constraints.csv`, `convergence.csv`.\n\n## Criteria over the realisations\n\n\
         | criterion | mean | σ | 5 % | 50 % | 95 % | 99 % | unit |\n|---|---:|---:|---:|---:|---:|---:|---|\n",
        scenario.title,
        base.wrapping_add(n as u64).wrapping_sub(1)
    );
    for (name, unit, s) in stats {
        match s {
            Some(s) => {
                let _ = writeln!(
                    r,
                    "| {name} | {:.5e} | {:.3e} | {:.5e} | {:.5e} | {:.5e} | {:.5e} | {unit} |",
                    s.mean, s.std, s.p5, s.p50, s.p95, s.p99
                );
            }
            None => {
                let _ = writeln!(r, "| {name} | not finite in some realisation | | | | | | {unit} |");
            }
        }
    }
    if !estimates.is_empty() {
        r.push_str(
            "\n## Constraints\n\n| constraint | limit | violations | P(violation) | 95 % Wilson interval |\n|---|---:|---:|---:|---|\n",
        );
        for c in estimates {
            let _ = writeln!(
                r,
                "| {} ({}) | {:.5e} | {} of {} | {:.4} | [{:.4}, {:.4}] |",
                c.name,
                c.kind,
                c.limit,
                c.violations,
                c.realisations,
                c.probability(),
                c.interval.0,
                c.interval.1
            );
        }
    }
    let _ = write!(r, "\n## Convergence\n\n![The estimates against the number of realisations]({figure})\n");
    r
}
