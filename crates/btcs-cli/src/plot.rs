//! Figures and the report of a run: wheel–rail forces against position with the derailment
//! limit (reference paper, figs. 3–5), rail-bed load under the wheels with its mean and ±σ (figs. 7–9),
//! the controlling functions along the track (figs. 10–12), car-body and deck accelerations
//! with their limits; `report.md` puts them together with the criteria and constraints.
//!
//! Everything is drawn from a [`RunData`] — the histories and `summary.json` — so a figure
//! can be made from a finished run directory (`btcs plot DIR`) or before a run directory is
//! renamed into place (`btcs simulate --plots`). Each figure is written as PNG and SVG.

use std::fmt::Write as _;
use std::path::Path;

use btcs::model::ChannelKind;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

/// The limit of the constraint the run states on criterion `criterion` (its `summary.json`
/// `constraints`), so that a figure draws the limit the verdict used, not a constant of its
/// own.
fn limit_of(data: &RunData, criterion: &str) -> Option<f64> {
    data.summary["constraints"]
        .as_object()?
        .values()
        .find(|c| c["criterion"] == criterion)
        .and_then(|c| c["limit"].as_f64())
}

/// The criteria of plugin type `kind` in `summary.json`, as `(name, entry)`: each entry
/// says what the criterion read (`channels`, `window`, `cutoff_hz`), so a figure draws that.
fn criteria_of<'a>(data: &'a RunData, kind: &'a str) -> impl Iterator<Item = (&'a str, &'a Value)> + 'a {
    data.summary["criteria"]
        .as_object()
        .into_iter()
        .flat_map(|m| m.iter())
        .filter(move |(_, c)| c["type"] == kind)
        .map(|(n, c)| (n.as_str(), c))
}

/// The first criterion of type `kind` that read `channel`: its name and entry.
fn reader_of<'a>(data: &'a RunData, kind: &'a str, channel: &str) -> Option<(&'a str, &'a Value)> {
    criteria_of(data, kind).find(|(_, c)| {
        c["channels"].as_array().is_some_and(|a| a.iter().any(|x| x.as_str() == Some(channel)))
    })
}

/// A criterion entry's time window, s.
fn window_of(entry: &Value) -> Option<(f64, f64)> {
    Some((entry["window"][0].as_f64()?, entry["window"][1].as_f64()?))
}

/// The window a criterion entry read `channel` over, s: its own where the channels' differ
/// (`"each-in-zone"`: `channel_windows`), else the entry's.
fn channel_window_of(entry: &Value, channel: &str) -> Option<(f64, f64)> {
    match entry.get("channel_windows").and_then(|w| w.get(channel)) {
        Some(w) => Some((w[0].as_f64()?, w[1].as_f64()?)),
        None => window_of(entry),
    }
}

/// A history drawn against `points[i]` (recorded at `time[i]`) in `color`, split at a
/// criterion's time window: what the criterion read in colour, the parts before and after it
/// in grey, so the figure shows which samples the value was taken from.
fn split_at_window(
    label: String,
    time: &[f64],
    points: Vec<(f64, f64)>,
    window: Option<(f64, f64)>,
    color: RGBColor,
) -> Vec<Series> {
    let Some((t0, t1)) = window else {
        return vec![Series { label, points, color, dashed: false }];
    };
    let part = |keep: &dyn Fn(f64) -> bool| -> Vec<(f64, f64)> {
        time.iter().zip(&points).filter(|(t, _)| keep(**t)).map(|(_, p)| *p).collect()
    };
    let mut v = vec![Series { label, points: part(&|t| (t0..=t1).contains(&t)), color, dashed: false }];
    for outside in [part(&|t| t < t0), part(&|t| t > t1)] {
        if !outside.is_empty() {
            v.push(Series { label: String::new(), points: outside, color: GREY, dashed: false });
        }
    }
    v
}

/// The bundled font (DejaVu Sans, see `assets/DejaVuSans.LICENSE`): figures look the same
/// on every machine and need no system fonts.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font, checked by the plot tests.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Histories and summary of one run.
pub struct RunData {
    /// Recorded times, s.
    pub time: Vec<f64>,
    /// `(name, values)` per probe.
    pub channels: Vec<(String, Vec<f64>)>,
    /// What each channel records (in the order of `channels`).
    pub kinds: Vec<ChannelKind>,
    /// The `summary.json` document.
    pub summary: Value,
    /// Envelopes along x.
    pub envelopes: Vec<EnvelopeData>,
    /// Snapshots along x.
    pub snapshots: Vec<SnapshotData>,
}

/// One envelope along x: its name and `(x, max, min)` per point.
pub type EnvelopeData = (String, Vec<(f64, f64, f64)>);

/// One snapshot along x: its envelope's name, the time of its step (s) and `(x, value)` per
/// point.
pub type SnapshotData = (String, f64, Vec<(f64, f64)>);

impl RunData {
    /// From the in-memory outcome of a run.
    pub fn from_outcome(outcome: &btcs::Outcome, title: &str) -> Self {
        Self {
            time: outcome.response.time.clone(),
            channels: outcome.response.channels.iter().map(|c| (c.name.clone(), c.values.clone())).collect(),
            kinds: outcome.response.channels.iter().map(|c| c.kind.clone()).collect(),
            summary: btcs::output::summary(outcome, title),
            envelopes: outcome
                .envelopes
                .iter()
                .map(|e| (e.name.clone(), (0..e.x.len()).map(|k| (e.x[k], e.max[k], e.min[k])).collect()))
                .collect(),
            snapshots: outcome
                .envelopes
                .iter()
                .flat_map(|e| {
                    e.snapshots.iter().map(|s| {
                        (e.name.clone(), s.time, e.x.iter().copied().zip(s.values.iter().copied()).collect())
                    })
                })
                .collect(),
        }
    }

    /// From a run directory (`histories.csv` or `histories.parquet`, and `summary.json`).
    pub fn read(dir: &Path) -> Result<Self, String> {
        let summary_path = dir.join("summary.json");
        let text = std::fs::read_to_string(&summary_path)
            .map_err(|e| format!("cannot read {}: {e}", summary_path.display()))?;
        let summary: Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", summary_path.display()))?;
        let envelopes = read_envelopes(&dir.join("envelopes.csv"))?;
        let snapshots = read_snapshots(&dir.join("snapshots.csv"))?;
        let hist = dir.join("histories.csv");
        #[cfg(feature = "parquet")]
        if let Some(parquet) = Some(dir.join("histories.parquet")).filter(|p| !hist.exists() && p.exists()) {
            let (names, mut cols) =
                btcs::parquet::read_histories(&parquet).map_err(|e| format!("{}: {e}", parquet.display()))?;
            let time = if cols.is_empty() { Vec::new() } else { cols.remove(0) };
            let channels = names.into_iter().skip(1).zip(cols).collect();
            return Ok(Self::with_kinds(time, channels, summary, envelopes, snapshots));
        }
        // Strictly: a row of the wrong width or a cell that is not a number is an error
        // naming the file and line (a killed run's prefix is whole rows).
        let table = btcs::table::read_numeric_file(&hist)?;
        let mut cols = table.columns.into_iter();
        let time = cols.next().unwrap_or_default();
        let channels = table.header.into_iter().skip(1).zip(cols).collect();
        Ok(Self::with_kinds(time, channels, summary, envelopes, snapshots))
    }

    /// A run read from files, whose channels are known by name only: their kinds from the
    /// names and the vehicles of the layout.
    fn with_kinds(
        time: Vec<f64>,
        channels: Vec<(String, Vec<f64>)>,
        summary: Value,
        envelopes: Vec<EnvelopeData>,
        snapshots: Vec<SnapshotData>,
    ) -> Self {
        let vehicles: Vec<&str> = summary["layout"]["vehicles"]
            .as_array()
            .map(|v| v.iter().filter_map(|e| e["name"].as_str()).collect())
            .unwrap_or_default();
        let kinds = channels.iter().map(|(n, _)| ChannelKind::of_name(n, &vehicles)).collect();
        Self { time, channels, kinds, summary, envelopes, snapshots }
    }

    /// The channel of `kind`: its name and values.
    fn channel_of(&self, kind: &ChannelKind) -> Option<(&str, &[f64])> {
        let k = self.kinds.iter().position(|c| c == kind)?;
        Some((self.channels[k].0.as_str(), self.channels[k].1.as_slice()))
    }

    fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels.iter().find(|c| c.0 == name).map(|c| c.1.as_slice())
    }

    /// The vehicle to draw: `wanted`, else `car2` (the reference paper's figures), else the first.
    pub fn vehicle(&self, wanted: Option<&str>) -> Option<&Value> {
        let list = self.summary["layout"]["vehicles"].as_array()?;
        let by_name = |n: &str| list.iter().find(|v| v["name"] == n);
        match wanted {
            Some(n) => by_name(n),
            None => by_name("car2").or(list.first()),
        }
    }
}

/// `envelopes.csv` (`envelope,x,max,t_max,min,t_min`) grouped by envelope; none when the
/// run has no envelopes.
fn read_envelopes(path: &Path) -> Result<Vec<EnvelopeData>, String> {
    let mut out: Vec<EnvelopeData> = Vec::new();
    for (name, v) in read_named_rows(path, "envelope,x,max,t_max,min,t_min", 5)? {
        let point = (v[0], v[1], v[3]);
        match out.last_mut() {
            Some((n, points)) if *n == name => points.push(point),
            _ => out.push((name, vec![point])),
        }
    }
    Ok(out)
}

/// `snapshots.csv` (`envelope,requested,time,x,value`) grouped by envelope and requested
/// time; none when the run has no snapshots.
fn read_snapshots(path: &Path) -> Result<Vec<SnapshotData>, String> {
    let mut out: Vec<(f64, SnapshotData)> = Vec::new();
    for (name, v) in read_named_rows(path, "envelope,requested,time,x,value", 4)? {
        let (requested, time, point) = (v[0], v[1], (v[2], v[3]));
        match out.last_mut() {
            Some((r, (n, _, points))) if *n == name && *r == requested => points.push(point),
            _ => out.push((requested, (name, time, vec![point]))),
        }
    }
    Ok(out.into_iter().map(|(_, s)| s).collect())
}

/// The rows of a CSV table whose first column is a name and the next `numbers` columns are
/// numbers (`header` names them in the error); none when the file does not exist. A row that
/// is not so is an error with the file and line.
fn read_named_rows(path: &Path, header: &str, numbers: usize) -> Result<Vec<(String, Vec<f64>)>, String> {
    let Ok(text) = std::fs::read_to_string(path) else { return Ok(Vec::new()) };
    let file = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_bytes());
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| btcs::table::located(&file, &e))?;
        let line = record.position().map_or(0, |p| p.line());
        let values = (1..=numbers)
            .map(|k| record.get(k).and_then(|v| v.parse::<f64>().ok()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| format!("{file}:{line}: expected {header}"))?;
        rows.push((record.get(0).unwrap_or_default().to_string(), values));
    }
    Ok(rows)
}

/// An axis tick label: plain for ordinary magnitudes, in powers of ten for large or small ones
/// (a d21 of 9.5e9 N² s/m reads better than 9500000000.0).
pub fn tick(v: &f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        // Ticks are round numbers; this drops the binary round-off (0.30000000000000004).
        format!("{}", (v * 1e6).round() / 1e6)
    }
}

/// A tick value within round-off of zero on an axis from `lo` to `hi` (−1.110e-16 on an axis
/// of ±1e-4) is zero.
fn snap(v: f64, lo: f64, hi: f64) -> f64 {
    if v.abs() <= 1e-9 * (hi - lo).abs() { 0.0 } else { v }
}

/// One line of a chart.
struct Series {
    label: String,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    dashed: bool,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];
const LIMIT_RED: RGBColor = RGBColor(214, 39, 40);
const GREY: RGBColor = RGBColor(150, 150, 150);

fn range(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
        }
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    // A (nearly) constant function gets a readable band of ±10 % around its value instead
    // of an axis resolving round-off.
    let mid = 0.5 * (y0 + y1);
    if y1 - y0 < 0.02 * mid.abs().max(1e-9) {
        let half = 0.1 * mid.abs().max(1e-9);
        return ((x0, x1), (mid - half, mid + half));
    }
    let pad = 0.06 * (y1 - y0);
    ((x0, x1), (y0 - pad, y1 + pad))
}

/// Draws one chart into `area`: the series, vertical guide lines at `guides` (zone edges),
/// labelled axes and a legend.
fn chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    guides: &[f64],
) -> Result<(), String> {
    let ((x0, x1), (y0, y1)) = range(series);
    let mut c = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let snapped = |lo: f64, hi: f64| move |v: &f64| tick(&snap(*v, lo, hi));
    let (y_tick, x_tick) = (snapped(y0, y1), snapped(x0, x1));
    c.configure_mesh()
        .y_label_formatter(&y_tick)
        .x_label_formatter(&x_tick)
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    for &g in guides.iter().filter(|g| (x0..=x1).contains(*g)) {
        c.draw_series(LineSeries::new([(g, y0), (g, y1)], GREY.stroke_width(1)))
            .map_err(|e| e.to_string())?;
    }
    for s in series {
        let style = s.color.stroke_width(if s.dashed { 2 } else { 1 });
        let drawn = if s.dashed {
            c.draw_series(DashedLineSeries::new(s.points.iter().copied(), 10, 6, style))
        } else {
            c.draw_series(LineSeries::new(s.points.iter().copied(), style))
        }
        .map_err(|e| e.to_string())?;
        if !s.label.is_empty() {
            let color = s.color;
            drawn
                .label(s.label.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2)));
        }
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(GREY)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// A figure with one chart per entry of `charts`, stacked.
type ChartSpec = (String, String, String, Vec<Series>, Vec<f64>);

/// Draws the stacked charts on one root area of any backend.
fn draw_stacked<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    charts: &[ChartSpec],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    for (area, (t, xl, yl, s, g)) in root.split_evenly((charts.len(), 1)).iter().zip(charts) {
        chart(area, t, xl, yl, s, g)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// The figure `name` as PNG and SVG; returns the PNG's file name.
fn stacked(dir: &Path, name: &str, charts: &[ChartSpec]) -> Result<String, String> {
    let size = (1100, 420 * charts.len() as u32);
    let (png, svg) = (dir.join(format!("{name}.png")), dir.join(format!("{name}.svg")));
    draw_stacked(BitMapBackend::new(&png, size).into_drawing_area(), charts)
        .map_err(|e| format!("{}: {e}", png.display()))?;
    draw_stacked(SVGBackend::new(&svg, size).into_drawing_area(), charts)
        .map_err(|e| format!("{}: {e}", svg.display()))?;
    Ok(format!("{name}.png"))
}

/// One chart of [`line_charts`]: title, axis labels, and its lines `(label, points, dashed)`.
pub(crate) type LineChart = (String, String, String, Vec<(String, Vec<(f64, f64)>, bool)>);

/// Stacked line charts `name`.png/.svg in `dir`, each line in the palette's next colour (a
/// dashed line keeps the colour of the line before it: a band around an estimate); returns
/// the PNG's file name. For the study runners' figures (Monte Carlo convergence).
pub(crate) fn line_charts(dir: &Path, name: &str, charts: &[LineChart]) -> Result<String, String> {
    register_font();
    let specs: Vec<ChartSpec> = charts
        .iter()
        .map(|(title, xl, yl, lines)| {
            let mut colour = 0usize;
            let series = lines
                .iter()
                .enumerate()
                .map(|(j, (label, points, dashed))| {
                    if j > 0 && !dashed {
                        colour += 1;
                    }
                    Series {
                        label: label.clone(),
                        points: points.clone(),
                        color: PALETTE[colour % PALETTE.len()],
                        dashed: *dashed,
                    }
                })
                .collect();
            (title.clone(), xl.clone(), yl.clone(), series, Vec::new())
        })
        .collect();
    stacked(dir, name, &specs)
}

fn horizontal(label: &str, y: f64, x: (f64, f64), color: RGBColor) -> Series {
    Series { label: label.into(), points: vec![(x.0, y), (x.1, y)], color, dashed: true }
}

/// Every figure the run's data allow, into `dir`; returns the PNG names with a caption each.
pub fn plot_run(data: &RunData, dir: &Path, vehicle: Option<&str>) -> Result<Vec<(String, String)>, String> {
    register_font();
    let mut made = Vec::new();
    let zones: Vec<f64> = data.summary["layout"]["zones"]
        .as_array()
        .map(|z| z.iter().filter_map(|e| e[1].as_f64()).skip(1).collect())
        .unwrap_or_default();
    if let Some(v) = data.vehicle(vehicle) {
        let name = v["name"].as_str().unwrap_or("vehicle").to_string();
        let (start, speed) = (v["start"].as_f64().unwrap_or(0.0), v["speed"].as_f64().unwrap_or(0.0));
        let offsets: Vec<f64> =
            v["wheels"].as_array().map(|w| w.iter().filter_map(Value::as_f64).collect()).unwrap_or_default();
        let along = |j: usize, values: &[f64], scale: f64| -> Vec<(f64, f64)> {
            data.time.iter().zip(values).map(|(t, y)| (start + speed * t - offsets[j], y * scale)).collect()
        };
        let x_span = |s: &[Series]| range(s).0;
        // Wheel–rail forces against position with R_lim (reference paper, figs. 3–5).
        // Each wheel in colour where R_min read it (its time window), grey elsewhere.
        let mut r_min: Option<(&str, &Value)> = None;
        let mut forces: Vec<Series> = Vec::new();
        for j in 0..offsets.len() {
            let kind = ChannelKind::WheelContact { vehicle: name.clone(), wheel: j + 1 };
            let Some((channel, c)) = data.channel_of(&kind) else { continue };
            let reader = reader_of(data, "min-contact-force", channel);
            r_min = r_min.or(reader);
            let label = format!("wheel {}", j + 1);
            let window = reader.and_then(|r| channel_window_of(r.1, channel));
            forces.extend(split_at_window(
                label,
                &data.time,
                along(j, c, 1e-3),
                window,
                PALETTE[j % PALETTE.len()],
            ));
        }
        if !forces.is_empty() {
            let span = x_span(&forces);
            let mut read = String::new();
            if let Some((criterion, entry)) = r_min {
                if let Some(r) = limit_of(data, criterion) {
                    forces.push(horizontal(
                        &format!("R_lim = {:.3} kN", r * 1e-3),
                        r * 1e-3,
                        span,
                        LIMIT_RED,
                    ));
                }
                if entry.get("channel_windows").is_some() {
                    read = format!(
                        " Coloured: the samples {criterion} reads, each wheel while it is inside the zone; grey: outside."
                    );
                } else if let Some((t0, t1)) = window_of(entry) {
                    read = format!(
                        " Coloured: the samples {criterion} reads (t in [{t0:.3}, {t1:.3}] s); grey: outside its window."
                    );
                }
            }
            let title = format!("Wheel–rail forces of {name}");
            made.push((
                stacked(dir, "wheel-forces", &[(title.clone(), "position of the wheel x (m)".into(), "contact force (kN)".into(), forces, zones.clone())])?,
                format!("{title} against the wheel's position, with the derailment limit R_lim (red); grey lines mark the zone edges.{read} Structure and loads: {}.", share_note(data)),
            ));
        }
        // Rail-bed load under the wheels with mean and ±σ (figs. 7–9).
        let mut bed: Vec<Series> = Vec::new();
        let mut all = Vec::new();
        // The statistics over the passage window, as the criteria take them.
        let passage = &data.summary["layout"]["passage"];
        let (t0, t1) =
            (passage[0].as_f64().unwrap_or(f64::NEG_INFINITY), passage[1].as_f64().unwrap_or(f64::INFINITY));
        for j in 0..offsets.len() {
            if let Some((_, c)) =
                data.channel_of(&ChannelKind::WheelBedLoad { vehicle: name.clone(), wheel: j + 1 })
            {
                all.extend(
                    data.time.iter().zip(c).filter(|(t, _)| (t0..=t1).contains(*t)).map(|(_, x)| x * 1e-3),
                );
                bed.push(Series {
                    label: format!("under wheel {}", j + 1),
                    points: along(j, c, 1e-3),
                    color: PALETTE[j % PALETTE.len()],
                    dashed: false,
                });
            }
        }
        if !bed.is_empty() {
            let n = all.len() as f64;
            let mean = all.iter().sum::<f64>() / n;
            let sd = (all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
            let max = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let span = x_span(&bed);
            bed.push(horizontal(&format!("mean {mean:.1} kN"), mean, span, RGBColor(0, 0, 0)));
            bed.push(horizontal(&format!("mean ± σ (σ = {sd:.1} kN)"), mean + sd, span, GREY));
            bed.push(Series { label: String::new(), ..horizontal("", mean - sd, span, GREY) });
            let title = format!("Rail-bed load under the wheels of {name} (max {max:.1} kN)");
            made.push((
                stacked(dir, "bed-load", &[(title.clone(), "position of the wheel x (m)".into(), "rail-bed load per support (kN)".into(), bed, zones.clone())])?,
                format!("{title}: the top layer's reaction at the support under each wheel, with the mean and ±σ over the wheels while the train is in the bridge zone. Structure and loads: {}.", share_note(data)),
            ));
        }
        // Car-body accelerations against time with ±W_lim.
        // What W_max reads (the centres only with `centre_only`) in colour inside its window;
        // a body point it does not read, and the samples outside its window, in grey.
        let body: Vec<&(String, Vec<f64>)> = data
            .channels
            .iter()
            .zip(&data.kinds)
            .filter(|(_, k)| matches!(k, ChannelKind::BodyAcceleration { vehicle, .. } if *vehicle == name))
            .map(|(c, _)| c)
            .collect();
        let w_max = body.iter().find_map(|(n, _)| reader_of(data, "max-body-acceleration", n));
        let mut acc: Vec<Series> = Vec::new();
        let mut unread = Vec::new();
        for (k, (n, c)) in body.iter().enumerate() {
            let points: Vec<(f64, f64)> = data.time.iter().copied().zip(c.iter().copied()).collect();
            let label = n[name.len() + 1..].to_string();
            match w_max {
                Some((criterion, _)) if reader_of(data, "max-body-acceleration", n).is_none() => {
                    unread.push(label.clone());
                    acc.push(Series {
                        label: format!("{label} (not read by {criterion})"),
                        points,
                        color: GREY,
                        dashed: false,
                    });
                }
                _ => {
                    let window = w_max.and_then(|r| channel_window_of(r.1, n));
                    acc.extend(split_at_window(
                        label,
                        &data.time,
                        points,
                        window,
                        PALETTE[k % PALETTE.len()],
                    ));
                }
            }
        }
        if !acc.is_empty() {
            let span = x_span(&acc);
            let mut read = String::new();
            let mut edges = Vec::new();
            if let Some((criterion, entry)) = w_max {
                if let Some(w) = limit_of(data, criterion) {
                    acc.push(horizontal(&format!("±W_lim = {w} m/s²"), w, span, LIMIT_RED));
                    acc.push(Series { label: String::new(), ..horizontal("", -w, span, LIMIT_RED) });
                }
                if entry.get("channel_windows").is_some() {
                    read = format!(
                        " Coloured: what {criterion} reads, each body while its car is inside the zone; grey: outside."
                    );
                } else if let Some((t0, t1)) = window_of(entry) {
                    read = format!(
                        " Coloured: what {criterion} reads (t in [{t0:.3}, {t1:.3}] s, between the grey verticals); grey: outside its window."
                    );
                    edges = vec![t0, t1];
                }
                if !unread.is_empty() {
                    read.push_str(&format!(" {criterion} does not read {} (grey).", unread.join(", ")));
                }
            }
            let title = format!("Car-body vertical acceleration of {name}");
            made.push((
                stacked(
                    dir,
                    "body-acceleration",
                    &[(title.clone(), "time t (s)".into(), "acceleration (m/s²)".into(), acc, edges)],
                )?,
                format!(
                    "{title} at the centre and over the bogies, with the comfort limit ±W_lim (red).{read}"
                ),
            ));
        }
    }
    // Deck accelerations as the deck criterion reads them: low-pass filtered at its cutoff
    // (EN 1990 A2), the raw history in grey beneath. Without a deck criterion: probes named
    // `*deck*` in m/s², unfiltered.
    let units = &data.summary["probes"];
    let mut deck: Vec<Series> = Vec::new();
    let mut read = String::new();
    let mut limit = None;
    let fs = match (data.time.first(), data.time.last()) {
        (Some(a), Some(b)) if b > a => (data.time.len() - 1) as f64 / (b - a),
        _ => 0.0,
    };
    for (criterion, entry) in criteria_of(data, "deck-acceleration") {
        let cutoff = entry["cutoff_hz"].as_f64();
        for n in entry["channels"].as_array().into_iter().flatten().filter_map(Value::as_str) {
            let Some(c) = data.channel(n) else { continue };
            let raw: Vec<(f64, f64)> = data.time.iter().copied().zip(c.iter().copied()).collect();
            deck.push(Series { label: format!("{n}, unfiltered"), points: raw, color: GREY, dashed: false });
            let filtered = match cutoff {
                Some(f) if fs > 0.0 => btcs::criteria::signal::low_pass(c, f, fs),
                _ => c.to_vec(),
            };
            let color = PALETTE[(deck.len() / 2) % PALETTE.len()];
            deck.push(Series {
                label: format!("{n}, as {criterion} reads it"),
                points: data.time.iter().copied().zip(filtered).collect(),
                color,
                dashed: false,
            });
        }
        limit = limit.or_else(|| limit_of(data, criterion).map(|l| (criterion, l)));
        if let Some(f) = cutoff {
            read.push_str(&format!(
                " {criterion} reads them low-pass filtered at {f:.1} Hz (colour); grey: unfiltered."
            ));
        }
    }
    if deck.is_empty() {
        deck = data
            .channels
            .iter()
            .filter(|(n, _)| n.contains("deck") && units[n]["unit"] == "m/s^2")
            .enumerate()
            .map(|(k, (n, c))| Series {
                label: n.clone(),
                points: data.time.iter().copied().zip(c.iter().copied()).collect(),
                color: PALETTE[k % PALETTE.len()],
                dashed: false,
            })
            .collect();
        read = " Unfiltered: no `deck-acceleration` criterion reads them.".into();
    }
    if !deck.is_empty() {
        let span = range(&deck).0;
        if let Some((criterion, d)) = limit {
            deck.push(horizontal(&format!("±{d} m/s² ({criterion})"), d, span, LIMIT_RED));
            deck.push(Series { label: String::new(), ..horizontal("", -d, span, LIMIT_RED) });
        }
        made.push((
            stacked(
                dir,
                "deck-acceleration",
                &[(
                    "Deck vertical acceleration".into(),
                    "time t (s)".into(),
                    "acceleration (m/s²)".into(),
                    deck,
                    vec![],
                )],
            )?,
            format!("Deck vertical accelerations with the EN 1990 A2 limit for ballasted track (red).{read}"),
        ));
    }
    // Every probe of the scenario's own (not a vehicle's channels, not a criterion's
    // accumulator) against time, one panel per unit: a run without vehicles gets its
    // figure too.
    let mut by_unit: Vec<(String, Vec<Series>)> = Vec::new();
    for ((n, c), kind) in data.channels.iter().zip(&data.kinds) {
        if n.starts_with("criterion.") || *kind != ChannelKind::Probe {
            continue;
        }
        let unit = units[n]["unit"].as_str().unwrap_or("").to_string();
        let k = match by_unit.iter().position(|(u, _)| *u == unit) {
            Some(k) => k,
            None => {
                by_unit.push((unit, Vec::new()));
                by_unit.len() - 1
            }
        };
        let series = &mut by_unit[k].1;
        series.push(Series {
            label: n.clone(),
            points: data.time.iter().copied().zip(c.iter().copied()).collect(),
            color: PALETTE[series.len() % PALETTE.len()],
            dashed: false,
        });
    }
    if !by_unit.is_empty() {
        let charts: Vec<ChartSpec> = by_unit
            .into_iter()
            .map(|(unit, series)| {
                let shown = if unit.is_empty() { "value".to_string() } else { unit.clone() };
                (format!("Probes in {shown}"), "time t (s)".into(), shown, series, vec![])
            })
            .collect();
        made.push((
            stacked(dir, "probes", &charts)?,
            format!("The scenario's probes against time, one panel per unit (as recorded: every `output.every`-th step). Structure and loads: {}.", share_note(data)),
        ));
    }
    // Envelopes along x: one panel each, the largest and smallest value at every point.
    if !data.envelopes.is_empty() {
        let charts: Vec<ChartSpec> = data
            .envelopes
            .iter()
            .map(|(name, points)| {
                let unit = data.summary["envelopes"][name]["unit"].as_str().unwrap_or("").to_string();
                let line = |label: &str, pick: fn(&(f64, f64, f64)) -> f64, color| Series {
                    label: label.into(),
                    points: points.iter().map(|p| (p.0, pick(p))).collect(),
                    color,
                    dashed: false,
                };
                (
                    format!("Envelope {name}"),
                    "x (m)".into(),
                    unit,
                    vec![
                        line("max over time", |p| p.1, PALETTE[3]),
                        line("min over time", |p| p.2, PALETTE[0]),
                    ],
                    zones.clone(),
                )
            })
            .collect();
        made.push((
            stacked(dir, "envelopes", &charts)?,
            format!(
                "Envelopes along x: the largest and smallest value over the run (or the envelope's window) at every node or support; grey lines mark the zone edges. Structure and loads: {}.",
                share_note(data)
            ),
        ));
    }
    // Snapshots along x: one panel per envelope, one line per time.
    if !data.snapshots.is_empty() {
        let mut names: Vec<&str> = data.snapshots.iter().map(|s| s.0.as_str()).collect();
        names.dedup();
        let charts: Vec<ChartSpec> = names
            .iter()
            .map(|name| {
                let unit = data.summary["envelopes"][*name]["unit"].as_str().unwrap_or("").to_string();
                let series = data
                    .snapshots
                    .iter()
                    .filter(|s| s.0 == *name)
                    .enumerate()
                    .map(|(j, (_, t, points))| Series {
                        label: format!("t = {t:.4} s"),
                        points: points.clone(),
                        color: PALETTE[j % PALETTE.len()],
                        dashed: false,
                    })
                    .collect();
                (format!("Snapshots of {name}"), "x (m)".into(), unit, series, zones.clone())
            })
            .collect();
        made.push((
            stacked(dir, "snapshots", &charts)?,
            format!(
                "Snapshots along x: the value at every node or support at the step nearest to each requested time; grey lines mark the zone edges. Structure and loads: {}.",
                share_note(data)
            ),
        ));
    }
    // Controlling functions along the track (figs. 10–12).
    let supports: Vec<[f64; 3]> = data.summary["layout"]["supports"]
        .as_array()
        .map(|a| a.iter().filter_map(|p| Some([p[0].as_f64()?, p[1].as_f64()?, p[2].as_f64()?])).collect())
        .unwrap_or_default();
    let gamma_layer = data.summary["layout"]["gamma_layer"].as_str().unwrap_or("pad").to_string();
    if !supports.is_empty() {
        let mut charts: Vec<ChartSpec> = vec![
            (
                format!("Stiffness multiplier γ(x) of the {gamma_layer} layer"),
                "x (m)".into(),
                "γ (–)".into(),
                vec![Series {
                    label: "γ".into(),
                    points: supports.iter().map(|p| (p[0], p[1])).collect(),
                    color: PALETTE[0],
                    dashed: false,
                }],
                zones.clone(),
            ),
            (
                "Sleeper spacing δ(x)".into(),
                "x (m)".into(),
                "δ (m)".into(),
                vec![Series {
                    label: "δ".into(),
                    points: supports.iter().map(|p| (p[0], p[2])).collect(),
                    color: PALETTE[1],
                    dashed: false,
                }],
                zones.clone(),
            ),
        ];
        let sections: Vec<(f64, f64)> = data.summary["layout"]["sections"]
            .as_array()
            .map(|a| a.iter().filter_map(|p| Some((p[0].as_f64()?, p[1].as_f64()?))).collect())
            .unwrap_or_default();
        if !sections.is_empty() {
            charts.push((
                "Bridge section scale α(x)".into(),
                "x (m)".into(),
                "α (–)".into(),
                vec![Series { label: "α".into(), points: sections, color: PALETTE[2], dashed: false }],
                zones.clone(),
            ));
        }
        made.push((
            stacked(dir, "controls", &charts)?,
            format!(
                "The controlling functions as built: γ and δ at every support of the {gamma_layer} layer (the one γ multiplies), α at every deck element."
            ),
        ));
    }
    Ok(made)
}

/// What the structure and the forces stand for, from `summary.json`'s `layout.share`.
fn share_note(data: &RunData) -> &'static str {
    match data.summary["layout"]["share"].as_str() {
        Some("whole-track") => {
            "the whole track (share = whole-track: library axle loads and cars in full, forces of both rails)"
        }
        _ => {
            "one rail's share (share = one-rail: half of each library axle load and car, forces of one rail)"
        }
    }
}

/// `report.md`: run description, criteria, constraints and the figures.
pub fn report(data: &RunData, figures: &[(String, String)]) -> String {
    let s = &data.summary;
    let mut r = String::new();
    let _ = writeln!(r, "# {}\n", s["title"].as_str().unwrap_or("btcs run"));
    let run = &s["run"];
    let _ = writeln!(r, "Structure and loads: {}.\n", share_note(data));
    let _ = writeln!(
        r,
        "{} DOF, {} steps of {} s ({} s simulated), {} with {}; {} solves, {} refactorisations, {} s wall.\n",
        run["dofs"],
        run["steps"],
        run["dt"],
        run["duration"],
        run["integrator"].as_str().unwrap_or(""),
        run["solver"].as_str().unwrap_or(""),
        run["iterations"],
        run["refactorisations"],
        run["wall_s"].as_f64().map_or("?".into(), |w| format!("{w:.1}")),
    );
    if let Some(c) = s["criteria"].as_object().filter(|c| !c.is_empty()) {
        let _ = writeln!(r, "## Criteria\n\n| criterion | value | unit |\n|---|---:|---|");
        for (k, v) in c {
            let _ =
                writeln!(r, "| {k} | {} | {} |", fmt(v["value"].as_f64()), v["unit"].as_str().unwrap_or(""));
        }
        r.push('\n');
    }
    if let Some(c) = s["constraints"].as_object().filter(|c| !c.is_empty()) {
        let verdict = if s["feasible"] == Value::Bool(true) { "all satisfied" } else { "**violated**" };
        let _ = writeln!(
            r,
            "## Constraints ({verdict})\n\n| constraint | value | limit | margin | verdict |\n|---|---:|---:|---:|---|"
        );
        for (k, v) in c {
            let op = if v["kind"] == "lower" { "≥" } else { "≤" };
            let _ = writeln!(
                r,
                "| {k} | {} | {op} {} | {} | {} |",
                fmt(v["value"].as_f64()),
                fmt(v["limit"].as_f64()),
                fmt(v["margin"].as_f64()),
                if v["pass"] == Value::Bool(true) { "pass" } else { "**FAIL**" }
            );
        }
        r.push('\n');
    }
    if !figures.is_empty() {
        let _ = writeln!(r, "## Figures\n");
        for (file, caption) in figures {
            let _ = writeln!(r, "![{caption}]({file})\n\n*{caption}*\n");
        }
    }
    r
}

fn fmt(x: Option<f64>) -> String {
    match x {
        Some(v) if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-2) => format!("{v:.4e}"),
        Some(v) => format!("{v:.4}"),
        None => "–".into(),
    }
}

/// Draws every figure and writes `report.md` into `dir`.
pub fn write_figures_and_report(data: &RunData, dir: &Path, vehicle: Option<&str>) -> Result<usize, String> {
    let figures = plot_run(data, dir, vehicle)?;
    std::fs::write(dir.join("report.md"), report(data, &figures)).map_err(|e| format!("report.md: {e}"))?;
    Ok(figures.len())
}

#[cfg(test)]
mod tests {
    #[test]
    fn ticks_are_plain_and_round_off_at_zero_is_zero() {
        assert_eq!(super::tick(&0.30000000000000004), "0.3");
        assert_eq!(super::tick(&9.5e9), "9.500e9");
        assert_eq!(super::tick(&super::snap(-1.1102230246251565e-16, -1e-4, 1e-4)), "0");
        assert_eq!(super::tick(&super::snap(-2e-5, -1e-4, 1e-4)), "-2.000e-5");
    }
}
