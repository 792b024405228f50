//! The study's figures: the Pareto front of two objectives and the iteration history.

use std::path::Path;

use btcs::opt::nsga2::Member;
use btcs::opt::{Problem, Sense};
use btcs::optimise::ScenarioProblem;
use plotters::prelude::*;

use super::*;

/// Pareto front (two objectives) and history figures.
pub(super) fn figures(
    out: &Path,
    problem: &ScenarioProblem,
    members: &[&Member],
    screened: bool,
    chosen: &Member,
    history: &[HistoryRow],
    units: &[(String, String)],
) -> Result<Vec<(String, String)>, String> {
    let mut made = Vec::new();
    let obj = problem.objectives();
    if obj.len() >= 2 {
        let sign = |k: usize| if obj[k].sense == Sense::Maximise { -1.0 } else { 1.0 };
        let pts: Vec<(f64, f64, bool, bool)> = members
            .iter()
            .map(|m| (sign(0) * m.minimised[0], sign(1) * m.minimised[1], feasible(m), m.rank == 0))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let c = (sign(0) * chosen.minimised[0], sign(1) * chosen.minimised[1]);
        let (png, svg) = (out.join("pareto.png"), out.join("pareto.svg"));
        pareto_chart(
            BitMapBackend::new(&png, (900, 640)).into_drawing_area(),
            &pts,
            c,
            &obj[0].name,
            &obj[1].name,
        )?;
        pareto_chart(
            SVGBackend::new(&svg, (900, 640)).into_drawing_area(),
            &pts,
            c,
            &obj[0].name,
            &obj[1].name,
        )?;
        let what =
            if screened { "The screened front run again on the full model" } else { "Final population" };
        made.push(("pareto.png".into(), format!("{what} in ({}, {}): first front feasible (blue), other feasible (grey), infeasible (red), the compromise (black ring).", obj[0].name, obj[1].name)));
    }
    let size = (900, 260 * (obj.len() + problem.constraints().len() + 1) as u32);
    let (png, svg) = (out.join("history.png"), out.join("history.svg"));
    history_chart(BitMapBackend::new(&png, size).into_drawing_area(), history, problem, units)?;
    history_chart(SVGBackend::new(&svg, size).into_drawing_area(), history, problem, units)?;
    made.push(("history.png".into(), "Per generation: the best value of each objective among the feasible designs, each constraint's value for the leading design (the best feasible one in the first objective, else the least infeasible) against its limit (dashed), and the feasible fraction of the population (reference paper, fig. 6).".into()));
    Ok(made)
}

pub(super) fn pareto_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    pts: &[(f64, f64, bool, bool)],
    chosen: (f64, f64),
    xn: &str,
    yn: &str,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in pts {
        (x0, x1, y0, y1) = (x0.min(p.0), x1.max(p.0), y0.min(p.1), y1.max(p.1));
    }
    let px = 0.05 * (x1 - x0).max(x0.abs() * 1e-3).max(1e-12);
    let py = 0.05 * (y1 - y0).max(y0.abs() * 1e-3).max(1e-12);
    let mut c = ChartBuilder::on(&root)
        .caption("Final population and Pareto front", ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(90)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
        .map_err(|err| err.to_string())?;
    c.configure_mesh()
        .y_label_formatter(&crate::plot::tick)
        .x_label_formatter(&crate::plot::tick)
        .x_desc(xn)
        .y_desc(yn)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|err| err.to_string())?;
    let colour = |p: &(f64, f64, bool, bool)| {
        if !p.2 {
            RGBColor(214, 39, 40)
        } else if p.3 {
            RGBColor(31, 119, 180)
        } else {
            RGBColor(150, 150, 150)
        }
    };
    c.draw_series(pts.iter().map(|p| Circle::new((p.0, p.1), 5, colour(p).filled())))
        .map_err(|err| err.to_string())?;
    c.draw_series(std::iter::once(Circle::new(chosen, 10, BLACK.stroke_width(2))))
        .map_err(|err| err.to_string())?;
    root.present().map_err(|err| err.to_string())
}

pub(super) fn history_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    history: &[HistoryRow],
    problem: &ScenarioProblem,
    units: &[(String, String)],
) -> Result<(), String> {
    // "name (unit)" for a criterion with a unit other than 1.
    let with_unit = |name: &str| match units.iter().find(|(n, _)| n == name) {
        Some((_, u)) if !u.is_empty() && u != "1" => format!("{name} ({u})"),
        _ => name.to_string(),
    };
    root.fill(&WHITE).map_err(|err| err.to_string())?;
    // Panels: each objective's best feasible value, each constraint's value for the leading
    // design with its limit, the feasible fraction.
    type Panel = (String, Vec<(f64, f64)>, Option<f64>);
    let mut panels: Vec<Panel> = Vec::new();
    for (k, o) in problem.objectives().iter().enumerate() {
        let pts = history.iter().filter_map(|h| h.best[k].map(|v| (h.generation as f64, v))).collect();
        panels.push((format!("best {}", with_unit(&o.name)), pts, None));
    }
    for (k, c) in problem.constraints().iter().enumerate() {
        let pts = history
            .iter()
            .filter_map(|h| h.best_constraints.get(k).map(|&v| (h.generation as f64, v)))
            .filter(|p| p.1.is_finite())
            .collect();
        let op = if c.lower_bound { "≥" } else { "≤" };
        let unit = units.iter().find(|(n, _)| n == &c.name).map_or("", |(_, u)| u.as_str());
        panels.push((
            format!("{} of the leading design ({op} {} {unit})", c.name, crate::plot::tick(&c.limit)),
            pts,
            Some(c.limit),
        ));
    }
    panels.push((
        "feasible fraction".into(),
        history.iter().map(|h| (h.generation as f64, h.feasible_fraction)).collect(),
        None,
    ));
    let areas = root.split_evenly((panels.len(), 1));
    let g1 = history.last().map_or(1.0, |h| h.generation.max(1) as f64);
    for (area, (name, pts, limit)) in areas.iter().zip(&panels) {
        let (lo, hi) = pts
            .iter()
            .map(|p| p.1)
            .chain(*limit)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = 0.08 * (hi - lo).max(hi.abs() * 0.02).max(1e-12);
        let mut c = ChartBuilder::on(area)
            .caption(name, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..g1, (lo - pad)..(hi + pad))
            .map_err(|err| err.to_string())?;
        c.configure_mesh()
            .y_label_formatter(&crate::plot::tick)
            .x_label_formatter(&crate::plot::tick)
            .x_desc("generation")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|err| err.to_string())?;
        if let Some(l) = limit {
            let red = RGBColor(214, 39, 40);
            c.draw_series(DashedLineSeries::new([(0.0, *l), (g1, *l)], 8, 5, red.stroke_width(2)))
                .map_err(|err| err.to_string())?;
        }
        c.draw_series(LineSeries::new(pts.iter().copied(), RGBColor(31, 119, 180).stroke_width(2)))
            .map_err(|err| err.to_string())?;
        c.draw_series(pts.iter().map(|p| Circle::new(*p, 3, RGBColor(31, 119, 180).filled())))
            .map_err(|err| err.to_string())?;
    }
    root.present().map_err(|err| err.to_string())
}
