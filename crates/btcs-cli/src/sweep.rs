//! Speed sweeps: the scenario run over a range of speeds (and optionally several library
//! trains, e.g. the ten HSLM-A trains of EN 1991-2), in parallel, with a table of every
//! criterion per case, the envelope over the trains, and resonance-curve figures.
//!
//! Each case is an independent run of a copy of the scenario: the speed is replaced, the
//! train too when `--trains` is given, and an explicit `duration` is scaled by v₀/v so every
//! case covers the same distance. Cases are collected in their listed order, so the table is
//! the same whatever the number of threads.

use std::fmt::Write as _;
use std::path::Path;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use plotters::prelude::*;

use crate::spread::Spread;

/// Speeds in km/h from `from:to:step` (inclusive of `to` within round-off).
pub fn parse_speeds(spec: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = spec.split(':').collect();
    let num =
        |s: &str| s.trim().parse::<f64>().map_err(|_| format!("--speeds {spec}: `{s}` is not a number"));
    let (a, b, step) = match parts.as_slice() {
        [a, b, s] => (num(a)?, num(b)?, num(s)?),
        _ => return Err(format!("--speeds {spec}: expected FROM:TO:STEP in km/h, e.g. 200:420:5")),
    };
    if !(a > 0.0 && b >= a && step > 0.0) {
        return Err(format!("--speeds {spec}: need 0 < FROM ≤ TO and STEP > 0"));
    }
    let n = ((b - a) / step + 1e-9).floor() as usize;
    if n > 10_000 {
        return Err(format!("--speeds {spec}: {} speeds is too many", n + 1));
    }
    Ok((0..=n).map(|i| a + i as f64 * step).collect())
}

/// Train names from `--trains`: `hslm-a` expands to `hslm-a1` … `hslm-a10`.
pub fn parse_trains(spec: &str) -> Result<Vec<String>, String> {
    let mut v = Vec::new();
    for name in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if name == "hslm-a" {
            v.extend((1..=10).map(|i| format!("hslm-a{i}")));
        } else if btcs::model::trains::find(name).is_some() {
            v.push(name.to_string());
        } else {
            let known: Vec<String> = btcs::model::trains::library().into_iter().map(|t| t.name).collect();
            return Err(format!("--trains: unknown train `{name}`; known: hslm-a, {}", known.join(", ")));
        }
    }
    Ok(v)
}

/// One case's result: its criteria `(name, value, unit, limits)`.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct CaseResult {
    train: String,
    speed_kmh: f64,
    #[serde(with = "crate::spread::criteria_wire")]
    criteria: Vec<btcs::pipeline::CriterionValue>,
}

/// The cases of a sweep, `(train, speed in km/h)`, train by train: the scenario's own train
/// (or `scenario`) when `trains` is empty.
pub fn cases(
    scenario: &btcs::Scenario,
    speeds: &[f64],
    trains: &[String],
) -> Result<Vec<(String, f64)>, String> {
    if !trains.is_empty() && scenario.train.is_none() {
        return Err("--trains replaces the scenario's [train], but it has none".into());
    }
    if scenario.criteria.is_empty() {
        return Err("the scenario defines no [[criteria]]: a sweep tabulates criteria".into());
    }
    let train_names: Vec<String> = if trains.is_empty() {
        vec![scenario.train.as_ref().map_or_else(|| "scenario".to_string(), |t| t.name.clone())]
    } else {
        trains.to_vec()
    };
    Ok(train_names.iter().flat_map(|t| speeds.iter().map(move |&v| (t.clone(), v))).collect())
}

/// Runs one case: the scenario at its speed, with its train when `replace_train`.
pub fn run_case(
    scenario: &btcs::Scenario,
    replace_train: bool,
    (train, kmh): &(String, f64),
) -> Result<CaseResult, String> {
    let case = btcs::optimise::LoadCase {
        name: None,
        train: replace_train.then(|| train.clone()),
        speed: Some(kmh / 3.6),
        seed: None,
        realisations: None,
    };
    let s = scenario.with_case(&case);
    let outcome = btcs::simulate(&s).map_err(|e| format!("{train} at {kmh} km/h: {e}"))?;
    Ok(CaseResult { train: train.clone(), speed_kmh: *kmh, criteria: outcome.criteria })
}

/// Runs every case and writes `sweep.csv`, `envelope.csv` (several trains), `resonance.png/svg`
/// and `report.md` into `out` (atomically). `jobs` = 0: rayon's default thread count.
pub fn sweep(
    scenario: &btcs::Scenario,
    speeds: &[f64],
    trains: &[String],
    jobs: usize,
    quiet: bool,
    out: &Path,
    provenance: &btcs::output::Provenance,
) -> Result<(), String> {
    sweep_with(scenario, speeds, trains, &Spread::Threads(jobs), quiet, out, provenance)
}

/// [`sweep`] with its cases computed where `spread` says (threads, or MPI ranks).
pub fn sweep_with(
    scenario: &btcs::Scenario,
    speeds: &[f64],
    trains: &[String],
    spread: &Spread,
    quiet: bool,
    out: &Path,
    provenance: &btcs::output::Provenance,
) -> Result<(), String> {
    let cases = cases(scenario, speeds, trains)?;
    // The trains in their order (each has a case at every speed).
    let mut train_names: Vec<String> = cases.iter().map(|c| c.0.clone()).collect();
    train_names.dedup();
    let bar = ProgressBar::with_draw_target(
        Some(cases.len() as u64),
        if quiet { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() },
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs ({eta} left) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let run = |k: usize| run_case(scenario, !trains.is_empty(), &cases[k]);
    let results: Vec<CaseResult> = spread.map(cases.len(), &run, &|_, _| bar.inc(1))?;
    bar.finish_and_clear();

    let names: Vec<String> = results[0].criteria.iter().map(|c| c.name.clone()).collect();
    let table = btcs::table::to_string(|t| {
        t.row(
            ["train", "speed_kmh"].into_iter().chain(names.iter().map(String::as_str)).chain(["feasible"]),
        )?;
        for r in &results {
            t.cell(&r.train)?;
            t.cell(r.speed_kmh)?;
            for c in &r.criteria {
                t.cell(c.value)?;
            }
            t.cell(r.criteria.iter().all(|c| c.limits.check(c.value).iter().all(|k| k.pass)))?;
            t.end_row()?;
        }
        Ok(())
    })
    .map_err(|e| e.to_string())?;
    // Envelope over the trains: the worst value per speed (the minimum for a criterion with
    // only a lower limit, e.g. R_min; the maximum otherwise).
    let worst_is_min: Vec<bool> =
        results[0].criteria.iter().map(|c| c.limits.lower.is_some() && c.limits.upper.is_none()).collect();
    let mut env_rows: Vec<(f64, Vec<f64>)> = Vec::new();
    for &kmh in speeds {
        let rows: Vec<&CaseResult> = results.iter().filter(|r| r.speed_kmh == kmh).collect();
        let vals: Vec<f64> = (0..names.len())
            .map(|k| {
                let it = rows.iter().map(|r| r.criteria[k].value);
                if worst_is_min[k] {
                    it.fold(f64::INFINITY, f64::min)
                } else {
                    it.fold(f64::NEG_INFINITY, f64::max)
                }
            })
            .collect();
        env_rows.push((kmh, vals));
    }
    let envelope = btcs::table::to_string(|t| {
        t.row(std::iter::once("speed_kmh").chain(names.iter().map(String::as_str)))?;
        for (kmh, vals) in &env_rows {
            t.cell(kmh)?;
            for v in vals {
                t.cell(v)?;
            }
            t.end_row()?;
        }
        Ok(())
    })
    .map_err(|e| e.to_string())?;
    let mut report = format!(
        "# Speed sweep: {}\n\n{} runs: {} × speeds {}–{} km/h. Table: `sweep.csv`{}.\n\n",
        scenario.title,
        results.len(),
        train_names.join(", "),
        speeds[0],
        speeds[speeds.len() - 1],
        if train_names.len() > 1 { "; envelope over the trains: `envelope.csv`" } else { "" }
    );
    let _ = writeln!(report, "| criterion | worst | at km/h | unit |\n|---|---:|---:|---|");
    for (k, n) in names.iter().enumerate() {
        let pick = env_rows.iter().map(|(s, v)| (*s, v[k]));
        let (s, v) = if worst_is_min[k] {
            pick.fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
        } else {
            pick.fold((0.0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a })
        };
        let _ = writeln!(report, "| {n} | {v:.5e} | {s} | {} |", results[0].criteria[k].unit);
    }
    btcs::output::write_dir_atomically(out, |tmp| {
        provenance.write(tmp)?;
        std::fs::write(tmp.join("sweep.csv"), &table)?;
        if train_names.len() > 1 {
            std::fs::write(tmp.join("envelope.csv"), &envelope)?;
        }
        let mut figs = String::new();
        for (k, n) in names.iter().enumerate() {
            let file = format!("resonance-{}", sanitize(n));
            resonance_figure(tmp, &file, n, &results[0].criteria[k], &train_names, &results, k, &env_rows)
                .map_err(std::io::Error::other)?;
            let _ = writeln!(figs, "![{n} against speed]({file}.png)\n");
        }
        std::fs::write(tmp.join("report.md"), format!("{report}\n## Resonance curves\n\n{figs}"))
    })
    .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    if !quiet {
        eprintln!("{} runs → {}", results.len(), out.display());
    }
    Ok(())
}

fn sanitize(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// One criterion against speed: a thin line per train, the envelope thick, the limit red.
#[allow(clippy::too_many_arguments)]
fn resonance_figure(
    dir: &Path,
    file: &str,
    name: &str,
    sample: &btcs::pipeline::CriterionValue,
    trains: &[String],
    results: &[CaseResult],
    k: usize,
    envelope: &[(f64, Vec<f64>)],
) -> Result<(), String> {
    crate::plot::register_font();
    let curves: Vec<(String, Vec<(f64, f64)>)> = trains
        .iter()
        .map(|t| {
            (
                t.clone(),
                results
                    .iter()
                    .filter(|r| &r.train == t)
                    .map(|r| (r.speed_kmh, r.criteria[k].value))
                    .collect(),
            )
        })
        .collect();
    let env: Vec<(f64, f64)> = envelope.iter().map(|(s, v)| (*s, v[k])).collect();
    let limits: Vec<f64> = [sample.limits.lower, sample.limits.upper].into_iter().flatten().collect();
    let mut lo =
        env.iter().chain(curves.iter().flat_map(|c| c.1.iter())).map(|p| p.1).fold(f64::INFINITY, f64::min);
    let mut hi = env
        .iter()
        .chain(curves.iter().flat_map(|c| c.1.iter()))
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max);
    for l in &limits {
        lo = lo.min(*l);
        hi = hi.max(*l);
    }
    let pad = 0.06 * (hi - lo).max(1e-12 * hi.abs().max(1e-30));
    let (x0, x1) = (env[0].0, env[env.len() - 1].0.max(env[0].0 + 1.0));
    let fig = Resonance {
        name,
        unit: &sample.unit,
        curves: &curves,
        env: &env,
        limits: &limits,
        x: (x0, x1),
        y: (lo - pad, hi + pad),
    };
    fig.draw(BitMapBackend::new(&dir.join(format!("{file}.png")), (1100, 520)).into_drawing_area())?;
    fig.draw(SVGBackend::new(&dir.join(format!("{file}.svg")), (1100, 520)).into_drawing_area())
}

/// The data of one resonance figure.
struct Resonance<'a> {
    name: &'a str,
    unit: &'a str,
    curves: &'a [(String, Vec<(f64, f64)>)],
    env: &'a [(f64, f64)],
    limits: &'a [f64],
    x: (f64, f64),
    y: (f64, f64),
}

impl Resonance<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        let (name, curves, env) = (self.name, self.curves, self.env);
        let (x0, x1) = self.x;
        root.fill(&WHITE).map_err(|e| format!("{e}"))?;
        let mut c = ChartBuilder::on(&root)
            .caption(format!("{name} against speed"), ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, self.y.0..self.y.1)
            .map_err(|e| format!("{e}"))?;
        c.configure_mesh()
            .y_label_formatter(&crate::plot::tick)
            .x_label_formatter(&crate::plot::tick)
            .x_desc("speed (km/h)")
            .y_desc(format!("{name} ({})", self.unit))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| format!("{e}"))?;
        for (i, (t, pts)) in curves.iter().enumerate() {
            // Skip the palette's red: the limits are red.
            let color = Palette99::pick(i + 1).to_rgba();
            let s = c
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(1)))
                .map_err(|e| format!("{e}"))?;
            s.label(t.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2)));
        }
        if curves.len() > 1 {
            c.draw_series(LineSeries::new(env.iter().copied(), BLACK.stroke_width(3)))
                .map_err(|e| format!("{e}"))?
                .label("envelope")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLACK.stroke_width(3)));
        }
        let red = RGBColor(214, 39, 40);
        for l in self.limits {
            c.draw_series(DashedLineSeries::new([(x0, *l), (x1, *l)], 10, 6, red.stroke_width(2)))
                .map_err(|e| format!("{e}"))?
                .label(format!("limit {l}"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], red.stroke_width(2)));
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(150, 150, 150))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| format!("{e}"))?;
        root.present().map_err(|e| format!("{e}"))
    }
}
