//! A study's final outputs — Pareto set, history, compromise and simplest designs, before/after
//! runs with their figures, `report.md` — staged and published as one set.

use std::fmt::Write as _;
use std::path::Path;

use btcs::opt::Problem;
use btcs::opt::nsga2::Member;
use btcs::optimise::{OptimiseSpec, ScenarioProblem};

use super::figures::figures;
use btcs::model::controls::ControlFunction;
use btcs::opt::select::{compromise, simplest};
use btcs::opt::simplify::Simplified;

use super::*;

/// The study's final outputs (fronts, compromise, runs, figures, report), written as one set:
/// into a staging directory first, then moved into `out` by [`publish`].
pub(super) fn finish(
    scenario: &btcs::Scenario,
    spec: &OptimiseSpec,
    problem: &ScenarioProblem,
    state: &StudyState,
    after: &AfterSearch,
    out: &Path,
    quiet: bool,
) -> Result<(), String> {
    remove_stale_stages(out);
    if !quiet {
        let extra = spec.cases.len() + spec.checks.len();
        eprintln!(
            "btcs: search done ({} evaluations); final runs of the initial and compromise designs{} and figures",
            state.evaluations,
            if extra > 0 { format!(" over {extra} load cases and checks") } else { String::new() }
        );
    }
    let stage = out.join(format!("{STAGE_PREFIX}{}", std::process::id()));
    std::fs::create_dir(&stage).map_err(|e| format!("{}: {e}", stage.display()))?;
    if let Err(e) = write_results(scenario, spec, problem, state, after, &stage)
        .and_then(|()| publish(&stage, out, state))
    {
        let _ = std::fs::remove_dir_all(&stage);
        return Err(e);
    }
    if !quiet {
        eprintln!("{} evaluations → {}", state.evaluations, out.display());
    }
    Ok(())
}

/// Staging directories of the final outputs: `.results-partial-<process>`.
pub(super) const STAGE_PREFIX: &str = ".results-partial-";

/// The manifest of a complete set of final outputs.
pub(super) const MANIFEST: &str = "results.json";

/// Removes the staging directories a killed `finish` left (the study's lock is held, so no
/// live run owns one).
pub(super) fn remove_stale_stages(out: &Path) {
    for e in std::fs::read_dir(out).into_iter().flatten().flatten() {
        if e.file_name().to_string_lossy().starts_with(STAGE_PREFIX) {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// Moves every staged entry onto its namesake in `out` as one set. The previous manifest goes
/// first, so that a set caught half-moved (a kill between two renames) is not described as
/// complete; the new manifest, written last, lists the files and the generation and
/// evaluations they describe.
pub(super) fn publish(stage: &Path, out: &Path, state: &StudyState) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let manifest = out.join(MANIFEST);
    match std::fs::remove_file(&manifest) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(io(&manifest, e)),
    }
    let mut names: Vec<String> = Vec::new();
    for e in std::fs::read_dir(stage).map_err(|e| io(stage, e))? {
        let e = e.map_err(|e| io(stage, e))?;
        names.push(e.file_name().to_string_lossy().into_owned());
    }
    names.sort();
    for name in &names {
        let (from, to) = (stage.join(name), out.join(name));
        // The namesake is the previous set's (the study directory is btcs's own and locked).
        if to.is_dir() {
            std::fs::remove_dir_all(&to).map_err(|e| io(&to, e))?;
        }
        std::fs::rename(&from, &to).map_err(|e| io(&to, e))?;
    }
    std::fs::remove_dir(stage).map_err(|e| io(stage, e))?;
    let doc = serde_json::json!({
        "complete": true,
        "generation": state.optimizer.generation(),
        "evaluations": state.evaluations,
        "files": names,
    });
    write_atomically(&manifest, &serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?)
}

pub(super) fn write_results(
    scenario: &btcs::Scenario,
    spec: &OptimiseSpec,
    problem: &ScenarioProblem,
    state: &StudyState,
    after: &AfterSearch,
    stage: &Path,
) -> Result<(), String> {
    let (finalists, simplified) = (&after.finalists, after.simplified.as_ref());
    let opt: &dyn Search = state.optimizer.as_ref();
    let members = finalists.members(opt);
    // pareto.csv: the first front, feasible or not.
    let header: Vec<String> = problem
        .variables()
        .iter()
        .map(|v| v.name.clone())
        .chain(problem.objectives().iter().map(|o| o.name.clone()))
        .chain(problem.constraints().iter().map(|c| format!("constraint_{}", c.name)))
        .chain(["violation".to_string(), "feasible".to_string()])
        .collect();
    let mut front: Vec<&Member> = members.iter().copied().filter(|m| m.rank == 0).collect();
    front.sort_by(|a, b| a.minimised[0].total_cmp(&b.minimised[0]));
    let n_con = problem.constraints().len();
    let csv = btcs::table::to_string(|t| {
        t.row(&header)?;
        for m in &front {
            // A failed evaluation holds one NaN constraint even when the study has none.
            let constraints =
                (0..n_con).map(|k| m.evaluation.constraints.get(k).copied().unwrap_or(f64::NAN));
            for v in m.design.iter().chain(&m.evaluation.objectives).copied().chain(constraints) {
                t.cell(v)?;
            }
            t.cell(m.violation)?;
            t.cell(feasible(m))?;
            t.end_row()?;
        }
        Ok(())
    })
    .map_err(|e| format!("pareto.csv: {e}"))?;
    write_atomically(&stage.join("pareto.csv"), &csv)?;
    let rerun = match finalists {
        Finalists::Rerun { full, screened, cheap_passages } => Some((full, screened, *cheap_passages)),
        Finalists::Search => None,
    };
    if let Some((full, screened, _)) = rerun {
        write_atomically(&stage.join("screening.csv"), &screening_csv(problem, screened, full)?)?;
    }
    let chosen = compromise(&members).ok_or("the study has no designs")?;
    // The compromise's controlling functions: x, value per knot.
    let best = problem.scenario_for(&chosen.design);
    write_atomically(&stage.join("compromise.csv"), &functions_csv(&best, None))?;
    // One `x,value` file per function, ready for `--set NAME=FILE`.
    for function in ControlFunction::ALL {
        if best.controls.get(function).is_some() {
            write_atomically(
                &stage.join(format!("compromise-{function}.csv")),
                &functions_csv(&best, Some(function)),
            )?;
        }
    }
    // Before and after: the scenario as written and the compromise, each with its figures;
    // then the same pair for every load case that is not the scenario as written, and for
    // every check case. All of them in parallel on the pool, each into its own directory,
    // collected in this order (a failure: the first in it).
    let initial = problem.design_of(scenario);
    let mut jobs: Vec<(std::path::PathBuf, btcs::Scenario)> =
        vec![(stage.join("initial"), scenario.clone()), (stage.join("compromise"), best)];
    let mut names = Vec::new();
    for (kind, before, after) in [
        ("cases", problem.distinct_cases_for(&initial), problem.distinct_cases_for(&chosen.design)),
        ("checks", problem.checks_for(&initial), problem.checks_for(&chosen.design)),
    ] {
        for ((name, b), (_, a)) in before.into_iter().zip(after) {
            let dir = stage.join(kind).join(&name);
            jobs.push((dir.join("initial"), b));
            jobs.push((dir.join("compromise"), a));
            names.push((kind, name));
        }
    }
    let outcomes: Vec<Result<btcs::Outcome, String>> = {
        use rayon::prelude::*;
        jobs.par_iter().map(|(dir, s)| full_run(s, dir)).collect()
    };
    let mut outcomes = outcomes.into_iter().collect::<Result<Vec<_>, _>>()?.into_iter();
    let mut runs = Vec::new();
    for dir in ["initial", "compromise"] {
        runs.push((dir.to_string(), outcomes.next().ok_or("a final run is missing")?));
    }
    let mut pairs = Vec::new();
    for (kind, name) in names {
        let (before, after) = (outcomes.next(), outcomes.next());
        let (Some(before), Some(after)) = (before, after) else {
            return Err("a final run is missing".into());
        };
        pairs.push((kind, name, before, after));
    }
    crate::plot::register_font();
    let units: Vec<(String, String)> =
        runs[0].1.criteria.iter().map(|c| (c.name.clone(), c.unit.clone())).collect();
    let figs = figures(stage, problem, &members, rerun.is_some(), chosen, &state.history, &units)?;
    // report.md
    let mut r = format!("# Optimisation: {}\n\n", scenario.title);
    let _ = writeln!(
        r,
        "{}, {} generations (iterations), {} evaluations; {} designs in the first front, {} feasible. Outputs: `pareto.csv`, `history.csv`, `compromise.csv`, `initial/`, `compromise/`.\n",
        opt.label(),
        opt.generation(),
        state.evaluations,
        front.len(),
        front.iter().filter(|m| feasible(m)).count()
    );
    if let (Some((full, screened, cheap_passages)), Some(screening)) = (rerun, &spec.screening) {
        screening_paragraph(&mut r, scenario, screening, problem, cheap_passages, screened, full);
    }
    let _ = writeln!(
        r,
        "## Compromise design (nearest to the ideal point of the feasible front)\n\nCriteria of the scenario as written (its own train, speed and irregularity) for the initial and the compromise design; the search used the worst value over the load cases (`pareto.csv`).\n\n| criterion | initial | compromise | unit |\n|---|---:|---:|---|"
    );
    criteria_table(&mut r, &runs[0].1, &runs[1].1);
    let _ = writeln!(
        r,
        "\nConstraints of the compromise over every load case: {}.\n",
        if feasible(chosen) { "all satisfied" } else { "**violated** (no feasible design found)" }
    );
    if let (Some(before), Some(after)) = (constraint_verdicts(&runs[0].1), constraint_verdicts(&runs[1].1)) {
        let _ = writeln!(r, "Scenario as written — initial design: {before}; compromise: {after}.\n");
    }
    let _ = writeln!(
        r,
        "Controlling functions of the compromise (`compromise.csv`): {}.\n",
        design_list(problem, &chosen.design)
    );
    // Among the search's designs and, with [optimise.simplify], those of the smoothing path
    // (the same rule accepts both: feasible, every objective within the tolerance).
    let mut candidates = members.clone();
    if let Some(found) = simplified {
        candidates.extend(found.trials.iter().map(|t| &t.member));
    }
    let simple = simplest(&candidates, chosen, spec.simplest_within, &|d| problem.total_variation(d));
    let _ = writeln!(
        r,
        "Simplest design within {:.0} % of the compromise in every objective (least total variation of the knot values: {:.4} against the compromise's {:.4}; `simplest.csv`): {}.\n",
        100.0 * spec.simplest_within,
        problem.total_variation(&simple.design),
        problem.total_variation(&chosen.design),
        design_list(problem, &simple.design)
    );
    if let Some(found) = simplified {
        write_atomically(&stage.join("simplify.csv"), &simplify_csv(problem, found)?)?;
        simplify_paragraph(&mut r, problem, spec, chosen, simple, found);
    }
    write_atomically(
        &stage.join("simplest.csv"),
        &functions_csv(&problem.scenario_for(&simple.design), None),
    )?;
    for (kind, name, before, after) in &pairs {
        let heading = if *kind == "cases" {
            format!(
                "## Load case `{name}`\n\nOne of the cases the search held every constraint in (`cases/{name}/`)."
            )
        } else {
            format!(
                "## Check `{name}`\n\nRun on the initial and the compromise design after the search, not used by it (`checks/{name}/`)."
            )
        };
        let _ = writeln!(r, "{heading}\n\n| criterion | initial | compromise | unit |\n|---|---:|---:|---|");
        criteria_table(&mut r, before, after);
        let _ = writeln!(
            r,
            "\nConstraints on the compromise: {}.\n",
            constraint_verdicts(after).unwrap_or_else(|| "none defined".into())
        );
    }
    if !state.failures.is_empty() {
        // Failed designs count as infeasible in the search; their reasons belong in the report.
        let _ = writeln!(
            r,
            "## Designs that could not be evaluated\n\n{} design(s) failed and were ranked below every other:\n\n| generation | design | reason |\n|---:|---|---|",
            state.failures.len()
        );
        for f in &state.failures {
            let _ = writeln!(
                r,
                "| {} | {} | {} |",
                f.round,
                design_list(problem, &f.design),
                f.reason.replace('|', "\\|")
            );
        }
        let _ = writeln!(r);
    }
    let _ = writeln!(r, "## Figures\n");
    for (file, caption) in figs {
        let _ = writeln!(r, "![{caption}]({file})\n\n*{caption}*\n");
    }
    let _ = writeln!(r, "Before/after figures of each design: `initial/report.md`, `compromise/report.md`.");
    write_atomically(&stage.join("report.md"), &r)?;
    Ok(())
}

/// Simulates `scenario` and writes its run, with figures and report, atomically to `dir`.
pub(super) fn full_run(scenario: &btcs::Scenario, dir: &Path) -> Result<btcs::Outcome, String> {
    let outcome = btcs::simulate(scenario).map_err(|e| format!("{}: {e}", dir.display()))?;
    btcs::output::write_run_with(dir, &outcome, &scenario.title, |tmp| {
        btcs::output::Provenance { scenario, source: None, overrides: &[] }.write(tmp)?;
        let data = crate::plot::RunData::from_outcome(&outcome, &scenario.title);
        crate::plot::write_figures_and_report(&data, tmp, None).map(|_| ()).map_err(std::io::Error::other)
    })
    .map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(outcome)
}

/// Rows `| criterion | before | after | unit |` of two runs of the same criteria.
pub(super) fn criteria_table(r: &mut String, before: &btcs::Outcome, after: &btcs::Outcome) {
    for c in &before.criteria {
        let value = after.criteria.iter().find(|d| d.name == c.name).map_or(f64::NAN, |d| d.value);
        let _ = writeln!(r, "| {} | {:.5e} | {:.5e} | {} |", c.name, c.value, value, c.unit);
    }
}

/// `R_min 3.1e4 ≥ 2.38e4 pass, …` for every limited criterion of a run; `None` without limits.
pub(super) fn constraint_verdicts(outcome: &btcs::Outcome) -> Option<String> {
    let list = verdicts(outcome, "**fail**");
    (!list.is_empty()).then(|| list.join(", "))
}

/// One `NAME VALUE ≥|≤ LIMIT pass|FAIL` per limit of every criterion of a run, `fail` the
/// word for a failed one (for the report and the command line alike).
pub fn verdicts(outcome: &btcs::Outcome, fail: &str) -> Vec<String> {
    outcome
        .criteria
        .iter()
        .flat_map(|c| {
            c.limits.check(c.value).into_iter().map(move |k| {
                let op = k.kind.operator();
                let verdict = if k.pass { "pass" } else { fail };
                format!("{} {:.4e} {op} {:.4e} {verdict}", c.name, c.value, k.limit)
            })
        })
        .collect()
}

/// The controlling functions of a scenario as CSV: `function,x,value` rows for every function,
/// or, for one `function`, plain `x,value` rows (the form `--set NAME=FILE` reads).
pub(super) fn functions_csv(scenario: &btcs::Scenario, function: Option<ControlFunction>) -> String {
    let written = btcs::table::to_string(|t| {
        if function.is_none() {
            t.row(["function", "x", "value"])?;
        }
        for name in ControlFunction::ALL.into_iter().filter(|n| function.is_none_or(|f| f == *n)) {
            if let Some(c) = scenario.controls.get(name) {
                for (x, v) in c.knots.iter().zip(&c.values) {
                    if function.is_none() {
                        t.cell(name)?;
                    }
                    t.cell(x)?;
                    t.cell(v)?;
                    t.end_row()?;
                }
            }
        }
        Ok(())
    });
    // In memory, of numbers and fixed names: it cannot fail.
    written.unwrap_or_default()
}

/// `gamma[1] = 0.4394, …` for a report.
pub(super) fn design_list(problem: &ScenarioProblem, design: &[f64]) -> String {
    design
        .iter()
        .zip(problem.variables())
        .map(|(v, d)| format!("{} = {v:.4}", d.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `screening.csv`: every design run again on the full model, its screened and full values
/// side by side (`NAME_screened`, `NAME_full` per objective and constraint, then both verdicts).
fn screening_csv(problem: &ScenarioProblem, screened: &[Member], full: &[Member]) -> Result<String, String> {
    let mut header: Vec<String> = problem.variables().iter().map(|v| v.name.clone()).collect();
    let names: Vec<String> = problem
        .objectives()
        .iter()
        .map(|o| o.name.clone())
        .chain(problem.constraints().iter().map(|c| format!("constraint_{}", c.name)))
        .collect();
    for n in &names {
        header.push(format!("{n}_screened"));
        header.push(format!("{n}_full"));
    }
    header.extend(["feasible_screened".to_string(), "feasible_full".into(), "first_front_full".into()]);
    let n_con = problem.constraints().len();
    let values = |m: &Member| -> Vec<f64> {
        let constraints = (0..n_con).map(|k| m.evaluation.constraints.get(k).copied().unwrap_or(f64::NAN));
        m.evaluation.objectives.iter().copied().chain(constraints).collect()
    };
    btcs::table::to_string(|t| {
        t.row(&header)?;
        for (s, f) in screened.iter().zip(full) {
            for v in &s.design {
                t.cell(v)?;
            }
            for (a, b) in values(s).into_iter().zip(values(f)) {
                t.cell(a)?;
                t.cell(b)?;
            }
            t.cell(feasible(s))?;
            t.cell(feasible(f))?;
            t.cell(f.rank == 0)?;
            t.end_row()?;
        }
        Ok(())
    })
    .map_err(|e| format!("screening.csv: {e}"))
}

/// The report's account of a screened search: the cheap model, and how its verdicts held on
/// the full one.
fn screening_paragraph(
    r: &mut String,
    scenario: &btcs::Scenario,
    screening: &btcs::optimise::Screening,
    problem: &ScenarioProblem,
    cheap_passages: usize,
    screened: &[Member],
    full: &[Member],
) {
    let mut model = Vec::new();
    if let Some(dt) = screening.time_step {
        model.push(format!("Δt = {dt:e} s (full: {:e} s)", scenario.analysis.time_step));
    }
    if let (Some(h), Some(track)) = (screening.rail_element_length, &scenario.track) {
        model.push(format!("rail elements ≤ {h} m (full: {} m)", track.rail_element_length));
    }
    if let Some(k) = screening.realisations {
        model.push(format!("at most {k} realisation(s) per load case"));
    }
    let kept = screened.iter().zip(full).filter(|(s, f)| feasible(s) && feasible(f)).count();
    let worst_change = |k: usize| {
        screened
            .iter()
            .zip(full)
            .map(|(s, f)| {
                let (a, b) = (s.evaluation.objectives[k], f.evaluation.objectives[k]);
                if b != 0.0 { ((a - b) / b).abs() } else { (a - b).abs() }
            })
            .fold(0.0f64, |m, x| if x.is_nan() { f64::INFINITY } else { m.max(x) })
    };
    let changes: Vec<String> = problem
        .objectives()
        .iter()
        .enumerate()
        .map(|(k, o)| format!("{} {:.2} %", o.name, 100.0 * worst_change(k)))
        .collect();
    let _ = writeln!(
        r,
        "Screening: the search ran on a cheaper model ({}, {} passage(s) a design); its first front's {} design(s) were run again on the full model, and only the full model's values are reported (`pareto.csv`; both side by side in `screening.csv`; `history.csv` and its figure follow the search on the cheaper model). Feasible on both models: {kept} of {} screened-feasible; the largest change of an objective from the cheap to the full model: {}.\n",
        model.join(", "),
        cheap_passages,
        screened.len(),
        screened.iter().filter(|m| feasible(m)).count(),
        changes.join(", ")
    );
}

/// `simplify.csv`: every design of the smoothing path, with s, its total variation, values,
/// and whether it was accepted.
fn simplify_csv(problem: &ScenarioProblem, found: &Simplified) -> Result<String, String> {
    let header: Vec<String> = ["s".to_string(), "total_variation".into()]
        .into_iter()
        .chain(problem.variables().iter().map(|v| v.name.clone()))
        .chain(problem.objectives().iter().map(|o| o.name.clone()))
        .chain(problem.constraints().iter().map(|c| format!("constraint_{}", c.name)))
        .chain(["violation".to_string(), "accepted".into(), "failure".into()])
        .collect();
    let n_con = problem.constraints().len();
    btcs::table::to_string(|t| {
        t.row(&header)?;
        for trial in &found.trials {
            let m = &trial.member;
            t.cell(trial.s)?;
            t.cell(trial.complexity)?;
            let constraints =
                (0..n_con).map(|k| m.evaluation.constraints.get(k).copied().unwrap_or(f64::NAN));
            for v in m.design.iter().chain(&m.evaluation.objectives).copied().chain(constraints) {
                t.cell(v)?;
            }
            t.cell(m.violation)?;
            t.cell(trial.accepted)?;
            t.cell(trial.failure.as_deref().unwrap_or(""))?;
            t.end_row()?;
        }
        Ok(())
    })
    .map_err(|e| format!("simplify.csv: {e}"))
}

/// The report's account of the smoothing path: what was tried, what was kept.
fn simplify_paragraph(
    r: &mut String,
    problem: &ScenarioProblem,
    spec: &OptimiseSpec,
    chosen: &Member,
    simple: &Member,
    found: &Simplified,
) {
    let accepted = found.trials.iter().filter(|t| t.accepted).count();
    let _ = writeln!(
        r,
        "### Smoothing the compromise (`[optimise.simplify]`, `simplify.csv`)\n\n{} designs along the total-variation path of the compromise's functions (s = 0 the compromise; at s = 1 the weight that would flatten each function were none of its knots fixed; values snapped to their catalogue or bounds) were run on the full model; {accepted} kept every constraint and every objective within {:.0} % of the compromise's.\n\n| s | total variation | {} | feasible | accepted |\n|---:|---:|{}---|---|",
        found.trials.len(),
        100.0 * spec.simplest_within,
        problem.objectives().iter().map(|o| o.name.as_str()).collect::<Vec<_>>().join(" | "),
        "---:|".repeat(problem.objectives().len()),
    );
    let row = |r: &mut String, s: &str, m: &Member, accepted: &str| {
        let values: Vec<String> = m.evaluation.objectives.iter().map(|v| format!("{v:.5e}")).collect();
        let _ = writeln!(
            r,
            "| {s} | {:.4} | {} | {} | {accepted} |",
            problem.total_variation(&m.design),
            values.join(" | "),
            if feasible(m) { "yes" } else { "no" }
        );
    };
    row(r, "0 (compromise)", chosen, "–");
    for t in &found.trials {
        let mark = if std::ptr::eq(&t.member, simple) {
            "**kept**"
        } else if t.accepted {
            "yes"
        } else {
            "no"
        };
        row(r, &format!("{:.4}", t.s), &t.member, mark);
    }
    let _ = writeln!(r);
}
