//! The `btcs` binary end to end: subcommands, output contract, diagnostics, atomic output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

// The verification tests' helpers (`Edit`: an edit of an example that must find its pattern).
#[path = "../../../tests/common/mod.rs"]
mod common;

use common::Edit;

fn btcs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_btcs")).args(args).current_dir(root()).output().expect("run btcs")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("btcs-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `study` to `file` and asserts that `btcs check` refuses it naming `key`.
fn refused_by_check(file: &Path, study: &str, key: &str) {
    std::fs::write(file, study).unwrap();
    let o = btcs(&["check", file.to_str().unwrap()]);
    let said = unwrapped(&o.stderr);
    assert!(!o.status.success() && said.contains(key), "{key}: {said}");
}

fn text(o: &[u8]) -> String {
    String::from_utf8_lossy(o).into_owned()
}

/// A miette report with its wrapping undone (box-drawing gutters and line breaks as single
/// spaces), so that a message can be looked for whole.
fn unwrapped(o: &[u8]) -> String {
    text(o).replace('│', " ").split_whitespace().collect::<Vec<_>>().join(" ")
}

#[test]
fn plugins_lists_every_kind_and_the_external_plugin() {
    let o = btcs(&["plugins"]);
    assert!(o.status.success());
    let s = text(&o.stdout);
    for name in [
        "euler-bernoulli",
        "lumped-mass-euler-bernoulli",
        "moving-force",
        "moving-harmonic-force",
        "newmark",
        "hht-alpha",
        "probe-statistic",
    ] {
        assert!(s.contains(name), "{name} missing:\n{s}");
    }
    for kind in ["beam-element:", "load:", "integrator:", "criterion:", "foundation-law:"] {
        assert!(s.contains(kind));
    }
    assert!(s.contains("youngs_modulus: Young's modulus E, Pa."));
}

#[test]
fn simulate_writes_the_output_contract() {
    let dir = scratch("sim").join("out");
    let o =
        btcs(&["simulate", "examples/verification/fryba.toml", "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("histories.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,midspan_w,midspan_moment"));
    assert_eq!(lines.count(), 5001);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let w = &summary["probes"]["midspan_w"];
    for k in ["max", "min", "t_max", "t_min", "rms"] {
        assert!(w[k].is_number(), "{k}");
    }
    for k in ["dofs", "steps", "dt", "integrator", "wall_s"] {
        assert!(!summary["run"][k].is_null(), "{k}");
    }
    assert_eq!(summary["run"]["steps"], 5000);
    assert_eq!(summary["layout"]["share"], "one-rail");
    // The criterion is the extreme of the probe history, and the binary gives the library's numbers.
    let peak = summary["criteria"]["peak_midspan_deflection"]["value"].as_f64().unwrap();
    assert_eq!(peak, -w["min"].as_f64().unwrap());
    let s = btcs::diagnostics::load(&root().join("examples/verification/fryba.toml")).unwrap();
    let lib = btcs::simulate(&s).unwrap();
    assert_eq!(peak, lib.criteria[0].value);
    // The histories streamed during the run are the library's, byte for byte.
    let mut whole = Vec::new();
    btcs::output::write_histories(&mut whole, &lib).unwrap();
    assert!(csv.as_bytes() == whole.as_slice(), "streamed histories.csv differs from write_histories");
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

#[test]
fn parquet_histories_hold_the_csv_values_bit_for_bit() {
    // Issue #13, item 5: `--format parquet` for large runs. (pandas and polars read the same
    // file identically: bench/parquet/read_back.py, VALIDATION.md.)
    let dir = scratch("parquet");
    let (pq, csv) = (dir.join("pq"), dir.join("csv"));
    let fryba = "examples/verification/fryba.toml";
    let o = btcs(&["simulate", fryba, "--out", pq.to_str().unwrap(), "--format", "parquet", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = btcs(&["simulate", fryba, "--out", csv.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!pq.join("histories.csv").exists() && !pq.join("INCOMPLETE").exists());
    let (names, columns) = btcs::parquet::read_histories(&pq.join("histories.parquet")).unwrap();
    let text_csv = std::fs::read_to_string(csv.join("histories.csv")).unwrap();
    let mut lines = text_csv.lines();
    assert_eq!(names.join(","), lines.next().unwrap());
    let mut rows = 0;
    for (i, line) in lines.enumerate() {
        for (k, v) in line.split(',').enumerate() {
            assert_eq!(columns[k][i].to_bits(), v.parse::<f64>().unwrap().to_bits(), "row {i}, {}", names[k]);
        }
        rows += 1;
    }
    assert_eq!(rows, 5001);
    assert!(columns.iter().all(|c| c.len() == rows));
    // `btcs plot` reads it back.
    let o = btcs(&["plot", pq.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(pq.join("probes.png").exists());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn check_reports_line_and_key_and_fails() {
    let o = btcs(&["check", "tests/data/bad.toml"]);
    assert!(!o.status.success());
    let e = text(&o.stderr);
    for needle in [
        "tests/data/bad.toml:6:1: key `structure.beams[0].length`",
        "tests/data/bad.toml:7:1: key `structure.beams[0].element_lenght`",
        "tests/data/bad.toml:8:39: key `structure.beams[0].element.youngs_modulus`",
        "tests/data/bad.toml:11:1: key `loads[0].type`",
    ] {
        assert!(e.contains(needle), "`{needle}` not in:\n{e}");
    }
    let ok = btcs(&["check", "examples/verification/fryba.toml"]);
    assert!(ok.status.success());
    assert!(text(&ok.stdout).contains("ok") && text(&ok.stdout).contains("one rail's share"));
}

#[test]
fn check_finds_a_criterion_on_a_missing_probe_with_its_line() {
    // Before, `check` said "ok" and the run failed only after the whole integration.
    let dir = scratch("missing-probe");
    let file = dir.join("ghost.toml");
    let base = std::fs::read_to_string(root().join("examples/verification/fryba.toml")).unwrap();
    let lines = base.lines().count();
    std::fs::write(
        &file,
        format!("{base}\n[[criteria]]\ntype = \"probe-statistic\"\nprobe = \"no_such_probe\"\nstatistic = \"max\"\n"),
    )
    .unwrap();
    let o = btcs(&["check", file.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = unwrapped(&o.stderr);
    let at = format!("ghost.toml:{}:1: key `criteria[1].probe`: no probe named `no_such_probe`", lines + 4);
    assert!(e.contains(&at), "`{at}` not in:\n{e}");
    assert!(e.contains("midspan_w, midspan_moment"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn progress_is_written_as_plain_lines_where_stderr_is_not_a_terminal() {
    // A cluster job's log got nothing before (the bar hides itself off a terminal).
    let dir = scratch("plain-progress");
    let started = std::time::Instant::now();
    let o =
        btcs(&["simulate", "examples/track/bridge-zone.toml", "--out", dir.join("run").to_str().unwrap()]);
    let took = started.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    assert!(!e.contains('\r') && !e.contains("\x1b["), "no bar drawing in a log: {e:?}");
    // Lines start after a second and come at most every two: a run of ≥ 2.5 s shows one.
    if took >= 2.5 {
        let line = e
            .lines()
            .find(|l| l.starts_with("btcs: step "))
            .unwrap_or_else(|| panic!("no progress line in {e}"));
        assert!(line.contains("/18000 (") && line.contains(" %), t = "), "{line}");
        assert!(line.contains("s elapsed, about "), "{line}");
    }
    // The example's envelopes (issue #13, item 5): envelopes.csv, summary.json, and a figure
    // that `btcs plot` draws from the files alone.
    let run = dir.join("run");
    let csv = std::fs::read_to_string(run.join("envelopes.csv")).unwrap();
    assert!(csv.starts_with("envelope,x,max,t_max,min,t_min\n"));
    let pads = csv.lines().filter(|l| l.starts_with("pad_force,")).count();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["envelopes"]["pad_force"]["points"], pads);
    assert!(pads > 300 && summary["envelopes"]["deck_moment"]["max"].as_f64().unwrap() > 0.0);
    let o = btcs(&["plot", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(run.join("envelopes.png").exists() && run.join("envelopes.svg").exists());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_study_reports_every_evaluation_and_its_phases() {
    // Issue #13, item 6: `optimise` showed "generation 0/9" frozen for 45 s, and nothing in a
    // log; now a line per round's last evaluation (and every 5 s within one) with the time
    // left, one per finished generation, and the final phase.
    let dir = scratch("study-progress");
    let file = dir.join("study.toml");
    std::fs::write(&file, TINY_STUDY).unwrap();
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", dir.join("run").to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    assert!(!e.contains('\r') && !e.contains("\x1b["), "no bar drawing in a log: {e:?}");
    for needle in [
        "btcs: generation 0/3: evaluation 6/6 (6 in all)",
        "btcs: generation 3/3: evaluation 6/6 (24 in all)",
        "s left",
        "btcs: generation 3 done: 24 evaluations",
        "btcs: search done (24 evaluations); final runs",
    ] {
        assert!(e.contains(needle), "`{needle}` not in:\n{e}");
    }
    let o =
        btcs(&["simulate", "examples/verification/fryba.toml", "--out", dir.join("fryba").to_str().unwrap()]);
    let e = text(&o.stderr);
    assert!(
        e.contains("btcs: assembling the model") && e.contains("100 DOF; static state, then 5000 steps"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_run_without_vehicles_gets_a_figure_of_its_probes() {
    // Issue #13, item 7: `fryba.toml --plots` drew nothing.
    let dir = scratch("probe-figure");
    let out = dir.join("run");
    let o = btcs(&[
        "simulate",
        "examples/verification/fryba.toml",
        "--out",
        out.to_str().unwrap(),
        "--plots",
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let svg = std::fs::read_to_string(out.join("probes.svg")).expect("probes.svg");
    assert!(svg.contains("midspan_w") && svg.contains("midspan_moment"), "both probes drawn");
    assert!(std::fs::read_to_string(out.join("report.md")).unwrap().contains("probes.png"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn figures_draw_the_limits_the_verdicts_used() {
    // Issue #13, item 7: the limit lines came from constants in plot.rs, so a scenario with
    // its own R_min limit showed 23.814 kN beside a verdict taken against another value.
    let dir = scratch("figure-limits");
    let study = std::fs::read_to_string(root().join("examples/paper/bridge-zone-optimise.toml")).unwrap();
    let own =
        study.edit_n("type = \"min-contact-force\"", "type = \"min-contact-force\"\nlower = 30000.0", 1);
    let file = dir.join("limits.toml");
    std::fs::write(&file, own).unwrap();
    let out = dir.join("run");
    let o = btcs(&["simulate", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plots", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let svg = std::fs::read_to_string(out.join("wheel-forces.svg")).unwrap();
    assert!(svg.contains("R_lim = 30.000 kN") && !svg.contains("23.814"), "the figure's limit line");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_failed_run_leaves_no_output_and_keeps_the_previous_one() {
    let base = scratch("fail");
    let out = base.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // A previous btcs output (its marker file) with a file of its own.
    std::fs::write(out.join(".btcs-output"), "").unwrap();
    std::fs::write(out.join("marker"), "previous run").unwrap();
    // Linear acceleration with Δt far above its stability limit for this mesh: refused.
    let scenario = std::fs::read_to_string(root().join("examples/verification/fryba.toml"))
        .unwrap()
        .edit(r#"variant = "average-acceleration""#, r#"variant = "linear-acceleration""#)
        .edit("time_step = 1.0e-4", "time_step = 1.0e-2");
    let file = base.join("unstable.toml");
    std::fs::write(&file, scenario).unwrap();
    let o = btcs(&["simulate", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("conditionally stable"), "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(out.join("marker")).unwrap(), "previous run");
    let leftovers: Vec<_> = std::fs::read_dir(&base)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(base);
}

#[test]
fn set_overrides_a_controlling_function_and_checks_its_bounds() {
    let base = scratch("set");
    let good = base.join("gamma.csv");
    std::fs::write(&good, "x,gamma\n200,1.0\n250,0.6\n346,0.6\n396,1.0\n").unwrap();
    let o =
        btcs(&["check", "examples/track/bridge-zone.toml", "--set", &format!("gamma={}", good.display())]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let bad = base.join("bad.csv");
    std::fs::write(&bad, "200,1.0\n250,5.0\n").unwrap();
    let o = btcs(&["check", "examples/track/bridge-zone.toml", "--set", &format!("gamma={}", bad.display())]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("controls.gamma.values[1]"), "{}", text(&o.stderr));
    let o = btcs(&["check", "examples/track/bridge-zone.toml", "--set", &format!("beta={}", good.display())]);
    assert!(!o.status.success() && text(&o.stderr).contains("known: gamma, delta, alpha"));
    // A study's simplest.csv / compromise.csv (`function,x,value`) goes straight back in
    // (issue #13, item 6): before, every row was taken for a header and nothing was set.
    let chosen = base.join("simplest.csv");
    std::fs::write(&chosen, "function,x,value\ngamma,200,1\ngamma,250,0.7\ngamma,346,0.7\ngamma,396,1\n")
        .unwrap();
    let o =
        btcs(&["check", "examples/track/bridge-zone.toml", "--set", &format!("gamma={}", chosen.display())]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o =
        btcs(&["check", "examples/track/bridge-zone.toml", "--set", &format!("delta={}", chosen.display())]);
    assert!(!o.status.success() && text(&o.stderr).contains("delta,x,value"), "{}", text(&o.stderr));
    let _ = std::fs::remove_dir_all(base);
}

#[test]
fn trains_lists_the_library_with_key_figures() {
    let o = btcs(&["trains"]);
    assert!(o.status.success());
    let s = text(&o.stdout);
    for name in ["ice3", "crh", "shinkansen-300", "perspective", "hslm-a1", "hslm-a10"] {
        assert!(s.lines().any(|l| l.starts_with(name)), "{name} missing:\n{s}");
    }
    let a1 = s.lines().find(|l| l.starts_with("hslm-a1 ")).unwrap();
    assert!(a1.contains(" 50 ") && a1.contains("397.525") && a1.contains("170.0"), "{a1}");
    let p = s.lines().find(|l| l.starts_with("perspective")).unwrap();
    assert!(p.contains("166.8"), "{p}"); // 17 t axles
    // The loads listed are whole axles; what reaches a one-rail model is said beside them.
    assert!(
        s.contains("whole axle") && s.contains("85 kN per HSLM wheel") && s.contains("whole-track"),
        "{s}"
    );
}

#[test]
fn schema_and_help() {
    let o = btcs(&["schema"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["properties"]["speed"]["description"].as_str().unwrap().contains("m/s"));
    for sub in ["simulate", "check", "plugins", "schema", "trains"] {
        let h = btcs(&[sub, "--help"]);
        assert!(h.status.success(), "{sub} --help");
        assert!(text(&h.stdout).contains("Usage"));
    }
}

#[test]
fn sweep_finds_the_resonance_speed_whatever_the_thread_count() {
    // f1 = 4.000 Hz and coaches of D = 18 m: resonance at v = f1·D = 259.2 km/h.
    let dir = scratch("sweep");
    let (a, b) = (dir.join("two"), dir.join("one"));
    let file = "examples/verification/hslm-resonance.toml";
    let o =
        btcs(&["sweep", file, "--speeds", "200:320:5", "--out", a.to_str().unwrap(), "--jobs", "2", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o =
        btcs(&["sweep", file, "--speeds", "200:320:5", "--out", b.to_str().unwrap(), "--jobs", "1", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let table = std::fs::read_to_string(a.join("sweep.csv")).unwrap();
    assert_eq!(
        table,
        std::fs::read_to_string(b.join("sweep.csv")).unwrap(),
        "thread count changed the results"
    );
    let rows: Vec<(f64, f64)> = table
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[1].parse().unwrap(), f[2].parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 25);
    let peak = rows.iter().fold((0.0, 0.0), |m, r| if r.1 > m.1 { *r } else { m });
    println!("resonance peak at {} km/h (v = f1·D = 259.2 km/h)", peak.0);
    assert!((peak.0 - 259.2f64).abs() <= 5.0, "{peak:?}");
    for f in ["report.md", "resonance-midspan_w_max.png", "resonance-midspan_w_max.svg"] {
        assert!(a.join(f).exists(), "{f} missing");
    }
    // Bad ranges and unknown trains are clear errors.
    let o = btcs(&["sweep", file, "--speeds", "200:320", "--out", a.to_str().unwrap()]);
    assert!(!o.status.success() && text(&o.stderr).contains("FROM:TO:STEP"));
    let o = btcs(&["sweep", file, "--speeds", "200:320:5", "--trains", "tgv", "--out", a.to_str().unwrap()]);
    assert!(!o.status.success() && text(&o.stderr).contains("hslm-a"), "{}", text(&o.stderr));
}

#[test]
fn simulate_with_plots_writes_the_figures_and_the_report() {
    let dir = scratch("plots");
    let scenario = dir.join("car.toml");
    std::fs::write(
        &scenario,
        format!("title = \"coach over a dip\"\nspeed = 70.0\ngravity = 9.81\n{}", common::LINEAR_TRACK)
            + r#"
        [[zones]]
        name = "left"
        length = 30.0
        [[zones]]
        name = "middle"
        length = 10.0
        [[zones]]
        name = "right"
        length = 30.0
        [[vehicles]]
        name = "car2"
        start = 30.0
        vehicle = { type = "car", body_mass = 47800.0, body_pitch_inertia = 1.958e6, bogie_mass = 3500.0, bogie_pitch_inertia = 1715.0, wheelset_mass = 1800.0, primary_stiffness = 2.4e6, primary_damping = 2.0e4, secondary_stiffness = 0.7e6, secondary_damping = 4.0e4, bogie_distance = 17.375, axle_base = 2.5 }
        [contact]
        irregularity = { type = "dip", depth = 1.5e-3, length = 1.0, start = 34.0 }
        [[criteria]]
        type = "min-contact-force"
        [[criteria]]
        type = "max-body-acceleration"
        [[criteria]]
        type = "bed-integral"
        measure = "load"
        [analysis]
        time_step = 1e-4
        duration = 0.15"#,
    )
    .unwrap();
    let out = dir.join("run");
    let o = btcs(&["simulate", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plots", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for f in ["wheel-forces", "bed-load", "body-acceleration", "controls"] {
        let png = std::fs::read(out.join(format!("{f}.png"))).unwrap_or_else(|_| panic!("{f}.png missing"));
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}.png is not a PNG");
        let svg = std::fs::read_to_string(out.join(format!("{f}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("</svg>"), "{f}.svg");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for s in ["| R_min |", "| W_max |", "| d21 |", "## Constraints", "wheel-forces.png"] {
        assert!(report.contains(s), "report.md lacks {s}:\n{report}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["constraints"]["R_min"]["limit"], 23814.0);
    assert!(summary["feasible"].is_boolean());
    // `btcs plot` redraws them from the files alone.
    std::fs::remove_file(out.join("controls.png")).unwrap();
    let o = btcs(&["plot", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(out.join("controls.png").exists());
}

#[test]
fn a_run_directory_says_what_it_came_from() {
    // Issue #13, item 5: the scenario as read, the scenario as run (overrides applied) and the
    // btcs version, beside the results; the scenario as run reproduces them.
    let dir = scratch("provenance");
    let file = dir.join("study.toml");
    std::fs::write(&file, TINY_STUDY).unwrap();
    let pads = dir.join("pads.csv");
    std::fs::write(&pads, "x,value\n0,1.0\n15,2.0\n30,1.0\n").unwrap();
    let out = dir.join("run");
    let set = format!("gamma={}", pads.display());
    let o = btcs(&["simulate", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--set", &set, "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(out.join("input/study.toml")).unwrap(), TINY_STUDY);
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("provenance.json")).unwrap()).unwrap();
    assert_eq!(p["btcs_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(p["overrides"][0], set.as_str());
    assert!(p["scenario_file"].as_str().unwrap().ends_with("study.toml"));
    // The scenario as run holds the override and gives the same results.
    let as_run = out.join("input/scenario-as-run.json");
    let again = dir.join("again");
    let o = btcs(&["simulate", as_run.to_str().unwrap(), "--out", again.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let criteria = |d: &Path| {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        v["criteria"].clone()
    };
    assert_eq!(criteria(&out), criteria(&again));
    let plain = dir.join("plain");
    let o = btcs(&["simulate", file.to_str().unwrap(), "--out", plain.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_ne!(criteria(&out), criteria(&plain), "the override must change the results");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn set_overrides_any_key_of_the_scenario() {
    // Issue #13, item 6: `--set path.to.key=value` for simulate, sweep and check, beside the
    // CSV form; the result is checked as a file is.
    let dir = scratch("set-keys");
    let fryba = "examples/verification/fryba.toml";
    let out = dir.join("run");
    let o = btcs(&[
        "simulate",
        fryba,
        "--out",
        out.to_str().unwrap(),
        "--set",
        "analysis.time_step=2e-4",
        "--set",
        "analysis.integrator={ type = \"hht-alpha\", alpha = -0.05 }",
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["run"]["dt"], 2e-4);
    assert!(summary["run"]["integrator"].as_str().unwrap().starts_with("hht-alpha"), "{}", summary["run"]);
    let as_run = std::fs::read_to_string(out.join("input/scenario-as-run.json")).unwrap();
    assert!(as_run.contains("hht-alpha"));
    // A bad value is refused by the scenario's own checks, naming the key.
    let o = btcs(&["check", fryba, "--set", "analysis.time_step=-1"]);
    let e = unwrapped(&o.stderr);
    assert!(!o.status.success() && e.contains("analysis.time_step") && e.contains("must be > 0"), "{e}");
    // A path the file does not have says where it stops.
    let o = btcs(&["check", fryba, "--set", "probes[7].x=1"]);
    let e = unwrapped(&o.stderr);
    assert!(!o.status.success() && e.contains("probes[7]") && e.contains("2 elements"), "{e}");
    // sweep takes it too.
    let sweep = dir.join("sweep");
    let o = btcs(&[
        "sweep",
        "examples/verification/hslm-resonance.toml",
        "--speeds",
        "250:260:10",
        "--set",
        "free_vibration=0.1",
        "--set",
        "analysis.free_vibration=0.1",
        "--out",
        sweep.to_str().unwrap(),
        "-q",
    ]);
    assert!(!o.status.success(), "an unknown top-level key must be refused");
    assert!(unwrapped(&o.stderr).contains("free_vibration"), "{}", text(&o.stderr));
    let o = btcs(&[
        "sweep",
        "examples/verification/hslm-resonance.toml",
        "--speeds",
        "250:260:10",
        "--set",
        "analysis.free_vibration=0.1",
        "--out",
        sweep.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let p = std::fs::read_to_string(sweep.join("provenance.json")).unwrap();
    assert!(p.contains("analysis.free_vibration=0.1"), "{p}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn figures_draw_what_the_criteria_read() {
    // Issue #13, item 7: the deck figure drew the unfiltered acceleration beside a criterion
    // that filters it; with `centre_only` the body figure drew the bogie-end traces over the
    // limit while the report said pass; neither marked the criteria's time window.
    let dir = scratch("criteria-figures");
    let scenario = dir.join("transition.toml");
    let base = std::fs::read_to_string(root().join("examples/optimise/pad-transition.toml")).unwrap();
    let study = base.find("[optimise]").unwrap();
    std::fs::write(
        &scenario,
        format!(
            "{}\n[[criteria]]\ntype = \"deck-acceleration\"\nprobes = [\"deck_a_mid\"]\ncutoff = 20.0\n",
            &base[..study]
        ),
    )
    .unwrap();
    let out = dir.join("run");
    let o = btcs(&["simulate", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plots", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // summary.json says what each criterion read.
    let w = &summary["criteria"]["W_max"];
    assert_eq!(w["type"], "max-body-acceleration");
    let read: Vec<&str> = w["channels"].as_array().unwrap().iter().filter_map(|c| c.as_str()).collect();
    assert!(
        read.contains(&"car2.body.acceleration") && !read.iter().any(|c| c.ends_with(".front")),
        "{read:?}"
    );
    let window = [w["window"][0].as_f64().unwrap(), w["window"][1].as_f64().unwrap()];
    assert_eq!(Some(window[0]), summary["layout"]["passage"][0].as_f64());
    let deck = &summary["criteria"]["deck_a_max"];
    assert_eq!(deck["cutoff_hz"], 20.0);
    // What the deck figure draws in colour — the history filtered at the recorded cutoff —
    // peaks at exactly the criterion's value.
    let csv = std::fs::read_to_string(out.join("histories.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "deck_a_mid").unwrap();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let (t, a): (Vec<f64>, Vec<f64>) = rows.iter().map(|r| (r[0], r[col])).unzip();
    let fs = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
    let filtered = btcs::criteria::signal::low_pass(&a, 20.0, fs);
    let peak = filtered.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let raw = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    println!("deck: filtered peak {peak} (criterion {}), unfiltered {raw}", deck["value"]);
    assert_eq!(peak, deck["value"].as_f64().unwrap());
    assert!(raw > peak, "the filter should lower the peak here ({raw} vs {peak})");
    let deck_svg = std::fs::read_to_string(out.join("deck-acceleration.svg")).unwrap();
    assert!(deck_svg.contains("as deck_a_max reads it") && deck_svg.contains("unfiltered"));
    let body_svg = std::fs::read_to_string(out.join("body-acceleration.svg")).unwrap();
    assert!(body_svg.contains("(not read by W_max)"), "the bogie-end traces must be marked");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for s in
        ["low-pass filtered at 20.0 Hz", "Coloured: what W_max reads", "Coloured: the samples R_min reads"]
    {
        assert!(report.contains(s), "report.md lacks `{s}`:\n{report}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A tiny study: a force train over a 30 m track, γ at three knots, two bed integrals as
/// objectives, a deflection limit as constraint.
const TINY_STUDY: &str = r#"title = "tiny study"
speed = 50.0
[track]
rail = { type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }
rail_element_length = 0.3
sleeper_mass = 125.0
ballast_mass = 531.4
pad = { type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }
ballast = { type = "kelvin-voigt", stiffness = 1.3775e8, damping = 5.88e4 }
subgrade = { type = "kelvin-voigt", stiffness = 7.75e7, damping = 3.115e4 }
[[zones]]
name = "a"
length = 10.0
[[zones]]
name = "b"
length = 10.0
[[zones]]
name = "c"
length = 10.0
[controls.gamma]
knots = [10.0, 15.0, 20.0]
values = [1.0, 1.0, 1.0]
lower = 0.3
upper = 3.0
[[loads]]
type = "moving-force"
load = 8.0e4
offsets = [0.0, 2.5]
start = 5.0
[[probes]]
name = "w_mid"
x = 15.0
quantity = "displacement"
[[criteria]]
type = "bed-integral"
measure = "load"
[[criteria]]
type = "bed-integral"
measure = "deviation"
target = 3.0e4
[[criteria]]
type = "probe-statistic"
probe = "w_mid"
statistic = "abs-max"
upper = 2.0e-3
[analysis]
time_step = 2e-4
duration = 0.3
[optimise]
variables = ["gamma"]
objectives = [{ criterion = "d21" }, { criterion = "d23" }]
population = 6
generations = 3
seed = 3
"#;

#[test]
fn optimise_writes_its_outputs_and_a_resumed_run_ends_identically() {
    let dir = scratch("optimise");
    let file = dir.join("study.toml");
    std::fs::write(&file, TINY_STUDY).unwrap();
    let (a, b) = (dir.join("straight"), dir.join("resumed"));
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", a.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for f in [
        "pareto.csv",
        "history.csv",
        "compromise.csv",
        "report.md",
        "pareto.png",
        "history.svg",
        "initial/summary.json",
        "compromise/controls.png",
    ] {
        assert!(a.join(f).exists(), "{f} missing");
    }
    let history = std::fs::read_to_string(a.join("history.csv")).unwrap();
    assert_eq!(history.lines().count(), 1 + 4, "{history}");
    // The final outputs arrive as one set, described by its manifest (issue #13, item 1), and
    // every run directory says what it came from (item 5).
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("results.json")).unwrap()).unwrap();
    assert_eq!(manifest["complete"], true);
    let files: Vec<&str> = manifest["files"].as_array().unwrap().iter().filter_map(|f| f.as_str()).collect();
    for f in ["pareto.csv", "compromise.csv", "report.md", "initial", "compromise"] {
        assert!(files.contains(&f), "{f} not in the manifest {files:?}");
    }
    assert_eq!(std::fs::read_to_string(a.join("input/study.toml")).unwrap(), TINY_STUDY);
    assert!(a.join("compromise/input/scenario-as-run.json").exists());
    // Finishing again over a complete set (a resumed finished study) replaces it whole and
    // clears what a killed finish left.
    let stale = a.join(".results-partial-99999999");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join("pareto.csv"), "half-written").unwrap();
    let pareto = std::fs::read_to_string(a.join("pareto.csv")).unwrap();
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", a.to_str().unwrap(), "--resume", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!stale.exists(), "a killed finish's staging directory is left");
    assert_eq!(std::fs::read_to_string(a.join("pareto.csv")).unwrap(), pareto);
    assert!(a.join("results.json").exists() && a.join("initial/summary.json").exists());
    // The simplest design is reported with its total variation, never above the compromise's.
    let report = std::fs::read_to_string(a.join("report.md")).unwrap();
    let line = report.lines().find(|l| l.starts_with("Simplest design within 2 %")).expect("simplest line");
    let nums: Vec<f64> = line
        .split("variation of the knot values: ")
        .nth(1)
        .unwrap()
        .split(" against the compromise's ")
        .map(|t| t.split(';').next().unwrap().trim().parse().unwrap())
        .collect();
    assert!(nums[0] <= nums[1], "{line}");
    assert_eq!(
        std::fs::read_to_string(a.join("simplest.csv")).unwrap().lines().count(),
        std::fs::read_to_string(a.join("compromise.csv")).unwrap().lines().count()
    );
    // Killed (stopped) after two generations, then resumed: the same result, bit for bit.
    let o = btcs(&[
        "optimise",
        file.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
        "--stop-after",
        "2",
        "-q",
        "--jobs",
        "1",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!b.join("pareto.csv").exists() && b.join("checkpoint.json").exists());
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", b.to_str().unwrap(), "--resume", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for f in ["pareto.csv", "history.csv", "compromise.csv"] {
        assert_eq!(
            std::fs::read_to_string(a.join(f)).unwrap(),
            std::fs::read_to_string(b.join(f)).unwrap(),
            "{f} differs after resume"
        );
    }
    // A fresh start over an existing study is refused without --force (nothing is touched);
    // with it the earlier study's files are removed before the new one begins.
    let before = std::fs::read_to_string(b.join("pareto.csv")).unwrap();
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", b.to_str().unwrap(), "-q"]);
    let said = unwrapped(&o.stderr);
    assert!(!o.status.success() && said.contains("holds a study") && said.contains("--force"), "{said}");
    assert_eq!(std::fs::read_to_string(b.join("pareto.csv")).unwrap(), before);
    std::fs::write(b.join("stale-figure.png"), "from the earlier study").unwrap();
    let o = btcs(&[
        "optimise",
        file.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
        "--force",
        "--stop-after",
        "1",
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!b.join("stale-figure.png").exists() && !b.join("pareto.csv").exists());
    assert!(b.join("checkpoint.json").exists() && b.join(".btcs-output").exists());
    // A resume against a changed study is refused.
    std::fs::write(&file, TINY_STUDY.edit("seed = 3", "seed = 4")).unwrap();
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", b.to_str().unwrap(), "--resume", "-q"]);
    let said = unwrapped(&o.stderr);
    assert!(!o.status.success() && said.contains("belongs to another scenario"), "{said}");
    // The pareto table lists variables, objectives, constraints and feasibility.
    let pareto = std::fs::read_to_string(a.join("pareto.csv")).unwrap();
    assert!(
        pareto.starts_with("gamma[0],gamma[1],gamma[2],d21,d23,constraint_w_mid.abs-max,violation,feasible"),
        "{pareto}"
    );
}

#[test]
fn a_passage_budget_ends_the_search_and_writes_its_results() {
    // Population 6, one passage per design: 13 passages allow the initial population and
    // one generation (12), not a second (18).
    let dir = scratch("budget");
    let file = dir.join("study.toml");
    std::fs::write(&file, TINY_STUDY).unwrap();
    let out = dir.join("out");
    let o =
        btcs(&["optimise", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--budget", "13", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(history.lines().count(), 1 + 2, "{history}");
    assert!(out.join("pareto.csv").exists() && out.join("compromise/summary.json").exists());
    // Resumed with a larger budget, it goes on to the generations the study asks for.
    let o = btcs(&[
        "optimise",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
        "--budget",
        "100",
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(history.lines().count(), 1 + 4, "{history}");
    for bad in ["0", "ten", "0.0min", "3days"] {
        let o = btcs(&["optimise", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--budget", bad]);
        let said = unwrapped(&o.stderr);
        assert!(!o.status.success() && said.contains("--budget"), "{bad}: {said}");
    }
}

#[test]
fn a_screened_search_reports_its_front_on_the_full_model() {
    // The search on Δt = 5e-4 s and one rail element per 0.6 m; three designs of its front
    // run again on the model as written (Δt = 2e-4 s, 0.3 m).
    let dir = scratch("screening");
    let file = dir.join("study.toml");
    let study = format!(
        "{TINY_STUDY}[optimise.screening]\ntime_step = 5e-4\nrail_element_length = 0.6\nreevaluate = 3\n"
    );
    std::fs::write(&file, &study).unwrap();
    let out = dir.join("out");
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(history.lines().count(), 1 + 4, "the whole search ran: {history}");
    let table = |name: &str| -> (Vec<String>, Vec<Vec<String>>) {
        let t = std::fs::read_to_string(out.join(name)).unwrap();
        let mut lines = t.lines().map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>());
        let header = lines.next().unwrap();
        (header, lines.collect())
    };
    let (sh, screened) = table("screening.csv");
    assert!((1..=3).contains(&screened.len()), "{screened:?}");
    let col = |h: &[String], n: &str| h.iter().position(|c| c == n).unwrap_or_else(|| panic!("{n} in {h:?}"));
    let num = |r: &[String], k: usize| r[k].parse::<f64>().unwrap();
    // The cheap model's values are not the full model's.
    let (d21s, d21f) = (col(&sh, "d21_screened"), col(&sh, "d21_full"));
    for r in &screened {
        let (a, b) = (num(r, d21s), num(r, d21f));
        assert!((a - b).abs() > 1e-9 * b.abs(), "screened {a} = full {b}");
    }
    // The Pareto set holds only designs run again, with their full values.
    let (ph, pareto) = table("pareto.csv");
    assert!(!pareto.is_empty());
    for p in &pareto {
        let row = screened.iter().find(|r| r[..3] == p[..3]).expect("a design of screening.csv");
        assert_eq!(num(p, col(&ph, "d21")), num(row, d21f));
    }
    // The compromise's run on the scenario as written gives the values the Pareto set holds.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compromise/summary.json")).unwrap()).unwrap();
    let ran = summary["criteria"]["d21"]["value"].as_f64().unwrap();
    let compromise = std::fs::read_to_string(out.join("compromise-gamma.csv")).unwrap();
    let gamma: Vec<f64> = compromise.lines().map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    let row = pareto
        .iter()
        .find(|p| (0..3).all(|k| (num(p, k) - gamma[k]).abs() <= 1e-12 * gamma[k].abs()))
        .expect("the compromise in pareto.csv");
    assert!(
        (num(row, col(&ph, "d21")) - ran).abs() <= 1e-12 * ran.abs(),
        "{} against {ran}",
        row[col(&ph, "d21")]
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("Screening: the search ran on a cheaper model (Δt = 5e-4 s"), "{report}");
    // Resumed when finished, the front is run again with the same result.
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(table("pareto.csv").1, pareto);
    // The full model's outcomes are remembered as they arrive (after-search.json), so a
    // resumed run does not run them again: marked by hand, the file's value is the one reported.
    let memory = out.join("after-search.json");
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&memory).unwrap()).unwrap();
    let entries = doc["entries"].as_array_mut().unwrap();
    assert_eq!(entries.len(), screened.len(), "one entry per design run again");
    entries[0]["evaluation"]["objectives"][0] = serde_json::json!(123.25);
    let marked: Vec<String> =
        entries[0]["design"].as_array().unwrap().iter().map(|v| v.to_string()).collect();
    std::fs::write(&memory, doc.to_string()).unwrap();
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (sh2, rows2) = table("screening.csv");
    let row = rows2
        .iter()
        .find(|r| (0..3).all(|k| r[k].parse::<f64>().unwrap() == marked[k].parse::<f64>().unwrap()))
        .expect("the marked design in screening.csv");
    assert_eq!(num(row, col(&sh2, "d21_full")), 123.25, "the remembered outcome, not a new passage");
    // A fresh start (--force) forgets them.
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--force", "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(table("pareto.csv").1, pareto);
    // A screening model finer than the full one, or equal to it, is refused before any run.
    for (bad, key) in [
        ("time_step = 1e-4", "optimise.screening.time_step"),
        ("rail_element_length = 0.1", "optimise.screening.rail_element_length"),
        ("reevaluate = 0", "optimise.screening.reevaluate"),
        ("reevaluate = 3", "optimise.screening"),
    ] {
        refused_by_check(&file, &format!("{TINY_STUDY}[optimise.screening]\n{bad}\n"), key);
    }
}

#[test]
fn a_smoothed_compromise_is_kept_only_within_the_tolerance() {
    // The compromise's γ smoothed along its total-variation path, each design run on the
    // model: kept only when feasible with every objective within 30 % of the compromise's.
    let dir = scratch("simplify");
    let file = dir.join("study.toml");
    let study = format!(
        "{TINY_STUDY}simplest_within = 0.3\n[optimise.simplify]\nrounds = 2\ndesigns_per_round = 3\n"
    );
    std::fs::write(&file, &study).unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", a.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let read = |p: &std::path::Path| std::fs::read_to_string(p).unwrap();
    let rows = |t: &str| -> Vec<Vec<String>> {
        t.lines().map(|l| l.split(',').map(str::to_string).collect()).collect()
    };
    let table = rows(&read(&a.join("simplify.csv")));
    let header = &table[0];
    let col = |n: &str| header.iter().position(|c| c == n).unwrap_or_else(|| panic!("{n} in {header:?}"));
    let trials = &table[1..];
    assert!((1..=6).contains(&trials.len()), "{trials:?}");
    // The compromise's objectives, from pareto.csv (the row of compromise-gamma.csv's values).
    let gamma_of = |csv: &str| -> Vec<f64> {
        csv.lines()
            .filter(|l| l.starts_with("gamma,"))
            .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
            .collect()
    };
    let compromise = gamma_of(&read(&a.join("compromise.csv")));
    let pareto = rows(&read(&a.join("pareto.csv")));
    let row = pareto[1..]
        .iter()
        .find(|r| (0..3).all(|k| r[k].parse::<f64>().unwrap() == compromise[k]))
        .expect("the compromise in pareto.csv");
    let (d21, d23) = (row[3].parse::<f64>().unwrap(), row[4].parse::<f64>().unwrap());
    let tv = |g: &[f64]| g.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>();
    let num = |r: &[String], n: &str| r[col(n)].parse::<f64>().unwrap();
    let mut least = tv(&compromise);
    for r in trials {
        let within = num(r, "d21") <= d21 * 1.3 && num(r, "d23") <= d23 * 1.3;
        let feasible = num(r, "violation") == 0.0;
        assert_eq!(r[col("accepted")] == "true", within && feasible, "{r:?}");
        let g: Vec<f64> = (0..3).map(|k| num(r, &format!("gamma[{k}]"))).collect();
        assert!((num(r, "total_variation") - tv(&g)).abs() < 1e-12);
        if within && feasible {
            least = least.min(tv(&g));
        }
    }
    // The simplest design is the least varied accepted one (or a simpler design of the search).
    let simplest = gamma_of(&read(&a.join("simplest.csv")));
    assert!(tv(&simplest) <= least + 1e-12, "{simplest:?}: {} against {least}", tv(&simplest));
    let report = read(&a.join("report.md"));
    assert!(report.contains("### Smoothing the compromise"), "{report}");
    // The values recorded are the passage's own: the kept design run by `btcs simulate`.
    if let Some(kept) = trials.iter().find(|r| {
        let g: Vec<f64> = (0..3).map(|k| num(r, &format!("gamma[{k}]"))).collect();
        g == simplest
    }) {
        let run = dir.join("kept");
        let set = format!("gamma={}", a.join("simplest.csv").display());
        let o =
            btcs(&["simulate", file.to_str().unwrap(), "--set", &set, "--out", run.to_str().unwrap(), "-q"]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let summary: serde_json::Value = serde_json::from_str(&read(&run.join("summary.json"))).unwrap();
        let ran = summary["criteria"]["d21"]["value"].as_f64().unwrap();
        assert!((ran - num(kept, "d21")).abs() <= 1e-12 * ran.abs(), "{ran} against {}", num(kept, "d21"));
    }
    // One thread gives the same path, bit for bit.
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", b.to_str().unwrap(), "-q", "--jobs", "1"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(read(&a.join("simplify.csv")), read(&b.join("simplify.csv")));
    // Rounds and batch sizes out of range are refused before any run.
    for (bad, key) in [
        ("rounds = 0", "optimise.simplify.rounds"),
        ("designs_per_round = 65", "optimise.simplify.designs_per_round"),
        ("step = 2", "optimise.simplify"),
    ] {
        refused_by_check(&file, &format!("{TINY_STUDY}[optimise.simplify]\n{bad}\n"), key);
    }
}

#[test]
fn pattern_search_refines_the_nsga2_compromise() {
    let dir = scratch("pattern");
    let file = dir.join("study.toml");
    std::fs::write(&file, TINY_STUDY).unwrap();
    let nsga = dir.join("nsga");
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", nsga.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // The local method from the compromise, on d21 alone.
    let local = TINY_STUDY
        .edit("seed = 3", "seed = 3\nalgorithm = \"pattern-search\"")
        .edit("generations = 3", "generations = 6");
    std::fs::write(&file, local).unwrap();
    let set = format!("gamma={}", nsga.join("compromise-gamma.csv").display());
    let refined = dir.join("refined");
    let o =
        btcs(&["optimise", file.to_str().unwrap(), "--set", &set, "--out", refined.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let history = std::fs::read_to_string(refined.join("history.csv")).unwrap();
    let d21: Vec<f64> =
        history.lines().skip(1).map(|l| l.split(',').nth(3).unwrap().parse().unwrap()).collect();
    println!("pattern search d21 per iteration: {d21:?}");
    assert!(d21.len() >= 2 && d21.windows(2).all(|w| w[1] <= w[0]), "{d21:?}");
    // It started from the compromise (its d21 as the compromise run reports it) and improved it.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(nsga.join("compromise/summary.json")).unwrap())
            .unwrap();
    let start = summary["criteria"]["d21"]["value"].as_f64().unwrap();
    assert!((d21[0] - start).abs() <= 1e-9 * start, "{} vs {start}", d21[0]);
    assert!(*d21.last().unwrap() < d21[0]);
}

#[test]
fn optimise_can_free_some_knots_only() {
    let dir = scratch("knots");
    let file = dir.join("study.toml");
    std::fs::write(
        &file,
        TINY_STUDY
            .edit("variables = [\"gamma\"]", "variables = [\"gamma[0,2]\"]")
            .edit("generations = 3", "generations = 1"),
    )
    .unwrap();
    let out = dir.join("run");
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let pareto = std::fs::read_to_string(out.join("pareto.csv")).unwrap();
    assert!(pareto.starts_with("gamma[0],gamma[2],d21"), "{pareto}");
    let middle = std::fs::read_to_string(out.join("compromise-gamma.csv")).unwrap();
    assert_eq!(middle.lines().nth(1), Some("15,1"), "{middle}");
    // A knot that does not exist is a located error.
    std::fs::write(&file, TINY_STUDY.edit("variables = [\"gamma\"]", "variables = [\"gamma[1..9]\"]"))
        .unwrap();
    let o = btcs(&["check", file.to_str().unwrap()]);
    assert!(!o.status.success() && text(&o.stderr).contains("has 3 knots"), "{}", text(&o.stderr));
}

#[test]
fn load_cases_and_checks_are_run_on_the_initial_and_chosen_designs() {
    let dir = scratch("checks");
    let file = dir.join("study.toml");
    std::fs::write(
        &file,
        TINY_STUDY.edit("generations = 3", "generations = 1").edit(
            "seed = 3",
            "seed = 3\ncases = [{ name = \"as-written\" }, { name = \"fast\", speed = 60.0 }]\nchecks = [{ name = \"slow\", speed = 40.0 }]",
        ),
    )
    .unwrap();
    let out = dir.join("run");
    let o = btcs(&["optimise", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Load case `fast`"), "{report}");
    assert!(report.contains("## Check `slow`"), "{report}");
    // The case that replaces nothing is the scenario as written: no second copy of it.
    assert!(!out.join("cases/as-written").exists());
    for run in
        ["cases/fast/initial", "cases/fast/compromise", "checks/slow/initial", "checks/slow/compromise"]
    {
        let summary = std::fs::read_to_string(out.join(run).join("summary.json")).unwrap();
        assert!(summary.contains("\"d21\""), "{run}: {summary}");
    }
    // A check runs at its own speed: the force train takes 50/40 as long as written.
    let slow: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("checks/slow/initial/summary.json")).unwrap())
            .unwrap();
    assert!((slow["run"]["duration"].as_f64().unwrap() - 0.3 * 50.0 / 40.0).abs() < 1e-9, "{}", slow["run"]);
}

/// `--out` never destroys what btcs did not write: a directory holding the scenario, the
/// scenario itself, `.`, a regular file and a directory of someone else's files are refused
/// before anything runs, and all of them are left as they were; a previous btcs output is
/// replaced; a second run into a directory being written fails at once; what killed runs
/// left beside an output is removed.
#[test]
fn out_never_destroys_what_btcs_did_not_write() {
    let base = scratch("out-safety");
    let fryba = std::fs::read_to_string(root().join("examples/verification/fryba.toml")).unwrap();
    let project = base.join("proj");
    std::fs::create_dir_all(&project).unwrap();
    let scenario = project.join("scenario.toml");
    std::fs::write(&scenario, &fryba).unwrap();
    std::fs::write(project.join("notes.txt"), "mine").unwrap();
    let afile = base.join("afile");
    std::fs::write(&afile, "data").unwrap();
    let foreign = base.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("thesis.tex"), "years of work").unwrap();
    let s = scenario.to_str().unwrap();
    for (out, expected) in [
        (project.to_str().unwrap(), "holds the scenario"),
        (s, "is a file"),
        (afile.to_str().unwrap(), "is a file"),
        (foreign.to_str().unwrap(), "holds files btcs did not write"),
        (".", "current directory"),
    ] {
        let o = btcs(&["simulate", s, "--out", out, "-q"]);
        assert!(!o.status.success(), "--out {out} was accepted");
        // The report wraps its lines: compare the words.
        let said = unwrapped(&o.stderr);
        assert!(said.contains(expected), "--out {out}: {said}");
    }
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), fryba);
    assert_eq!(std::fs::read_to_string(project.join("notes.txt")).unwrap(), "mine");
    assert_eq!(std::fs::read_to_string(&afile).unwrap(), "data");
    assert_eq!(std::fs::read_to_string(foreign.join("thesis.tex")).unwrap(), "years of work");
    // A run's own output is marked and replaced by the next run.
    let out = base.join("out");
    for _ in 0..2 {
        let o = btcs(&["simulate", s, "--out", out.to_str().unwrap(), "-q"]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(out.join(".btcs-output").exists() && out.join("summary.json").exists());
    }
    // A live process holding the lock (process 1 always runs) makes the next run fail at once.
    let lock = base.join(".out.lock");
    std::fs::write(&lock, "1\n").unwrap();
    let o = btcs(&["simulate", s, "--out", out.to_str().unwrap(), "-q"]);
    let said = unwrapped(&o.stderr);
    assert!(!o.status.success() && said.contains("another btcs run"), "{said}");
    // A dead writer's lock and staging directories are an earlier run's leftovers: removed.
    std::fs::write(&lock, "4000000000\n").unwrap();
    std::fs::create_dir_all(base.join(".out.partial-4000000000-1")).unwrap();
    std::fs::create_dir_all(base.join(".out.old-4000000000-1")).unwrap();
    let o = btcs(&["simulate", s, "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let leftovers: Vec<_> = std::fs::read_dir(&base)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(base);
}

/// A closed pipe ends a listing quietly (`btcs schema | head` panicked with exit 101).
#[test]
fn a_closed_pipe_ends_cleanly() {
    for cmd in ["schema", "plugins", "trains"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_btcs"))
            .arg(cmd)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("run btcs");
        drop(child.stdout.take()); // the reader is gone before the first line
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{cmd}: {:?} {}", o.status, text(&o.stderr));
        assert!(!text(&o.stderr).contains("panicked"), "{cmd}: {}", text(&o.stderr));
    }
}

#[test]
fn a_killed_run_leaves_a_marked_readable_prefix_and_the_previous_output() {
    // Issue #13, item 5: histories are written as the run goes, in the staging directory.
    let dir = scratch("killed");
    let out = dir.join("run");
    let o = btcs(&["simulate", "examples/verification/fryba.toml", "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let before = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_btcs"))
        .args(["simulate", "examples/track/bridge-zone.toml", "--out", out.to_str().unwrap(), "-q"])
        .current_dir(root())
        .spawn()
        .unwrap();
    // Wait for the first rows to reach the staging directory, then kill the run.
    let staged = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .find(|p| p.file_name().unwrap().to_string_lossy().starts_with(".run.partial-"))
    };
    let started = std::time::Instant::now();
    let partial = loop {
        if let Some(p) =
            staged().filter(|p| std::fs::metadata(p.join("histories.csv")).is_ok_and(|m| m.len() > 0))
        {
            break p;
        }
        assert!(started.elapsed().as_secs() < 60, "no streamed histories after 60 s");
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it could be killed");
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    // The prefix: whole rows under the header, marked incomplete, no summary yet.
    let csv = std::fs::read_to_string(partial.join("histories.csv")).unwrap();
    assert!(csv.ends_with('\n'), "the prefix must end on a whole row");
    let mut lines = csv.lines();
    let columns = lines.next().unwrap().split(',').count();
    assert!(columns > 2);
    let mut rows = 0;
    for l in lines {
        let cells: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(cells.len(), columns, "{l}");
        rows += 1;
    }
    println!("killed after {rows} rows");
    assert!(rows > 0);
    assert!(partial.join("INCOMPLETE").exists() && !partial.join("summary.json").exists());
    assert!(partial.join("input/bridge-zone.toml").exists(), "the provenance comes first");
    // The previous output is untouched; the next run removes the prefix.
    assert_eq!(std::fs::read_to_string(out.join("summary.json")).unwrap(), before);
    let o = btcs(&["simulate", "examples/verification/fryba.toml", "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!partial.exists() && staged().is_none(), "the killed run's staging directory is left");
    assert!(!out.join("INCOMPLETE").exists());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_full_disk_ends_cleanly_and_keeps_the_previous_output() {
    // Issue #13, item 6. A 64 KiB tmpfs in a private mount namespace holds a small run; the
    // full run does not fit. Needs `unshare -m` and `mount` (root or user namespaces): where
    // they are not allowed the test says so and checks standard output only.
    let o = Command::new(env!("CARGO_BIN_EXE_btcs"))
        .arg("trains")
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("No space left") && !text(&o.stderr).contains("panicked"));
    let dir = scratch("full-disk");
    let bin = env!("CARGO_BIN_EXE_btcs");
    let script = format!(
        "mount -t tmpfs -o size=64k tmpfs {d} || exit 77
         {bin} simulate examples/verification/fryba.toml --out {d}/run --set output.every=1000 -q || exit 78
         {bin} simulate examples/verification/fryba.toml --out {d}/run -q
         echo rc=$?; ls -A {d}; ls -A {d}/run",
        d = dir.display()
    );
    let o = Command::new("unshare").args(["-m", "sh", "-c", &script]).current_dir(root()).output();
    let o = match o {
        Ok(o) if o.status.code() != Some(77) && !text(&o.stderr).starts_with("unshare:") => o,
        _ => {
            println!("skipped the --out part: cannot mount a small tmpfs here");
            return;
        }
    };
    let (said, listing) = (unwrapped(&o.stderr), text(&o.stdout));
    assert!(o.status.success(), "the small run must fit (exit {:?}): {said}", o.status);
    println!("{said}\n{listing}");
    // The run stops as soon as its streamed histories no longer fit (or, for a short run,
    // when its summary does not).
    assert!(
        (said.contains("cannot write the histories as the run goes")
            || said.contains("cannot write results to"))
            && said.contains("No space left"),
        "{said}"
    );
    assert!(listing.contains("rc=1") && !said.contains("panicked"), "{listing}");
    // The first run's files are all there; no staging, old or lock entry is left.
    for f in ["summary.json", "histories.csv", ".btcs-output"] {
        assert!(listing.lines().any(|l| l == f), "{f} lost:\n{listing}");
    }
    assert!(
        !listing.contains("partial") && !listing.contains(".old-") && !listing.contains(".lock"),
        "{listing}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The closing line states the constraints' verdicts even with `-q`, and `--strict` turns a
/// failed constraint into exit status 2 (results written all the same).
#[test]
fn constraints_are_stated_and_strict_fails_on_them() {
    let base = scratch("strict");
    let fryba = std::fs::read_to_string(root().join("examples/verification/fryba.toml")).unwrap();
    let at = r#"name = "peak_midspan_deflection""#;
    assert!(fryba.contains(at));
    for (limit, ok) in [("upper = 1.0", true), ("upper = 1.0e-4", false)] {
        let file = base.join("s.toml");
        std::fs::write(&file, fryba.edit_n(at, &format!("{at}\n{limit}"), 1)).unwrap();
        let out = base.join("out");
        let o = btcs(&["simulate", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q", "--strict"]);
        let said = text(&o.stderr);
        assert!(out.join("summary.json").exists(), "{said}");
        if ok {
            assert!(o.status.success() && said.contains("constraints: all pass"), "{said}");
        } else {
            assert_eq!(o.status.code(), Some(2), "{said}");
            assert!(
                said.contains("constraints: FAILED") && said.contains("peak_midspan_deflection"),
                "{said}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(base);
}

#[test]
fn static_writes_the_state_along_the_structure_and_guards_its_directory() {
    let dir = scratch("static");
    let out = dir.join("st");
    let o = btcs(&["static", "examples/track/soft-to-stiff.toml", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for f in [
        "beams.csv",
        "layers.csv",
        "wheels.csv",
        "summary.json",
        "provenance.json",
        "input/soft-to-stiff.toml",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let err = text(&o.stderr);
    assert!(err.contains("subgrade: carries") && err.contains("rail: lowest w"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["analysis"], "static");
    assert_eq!(summary["layout"]["gamma_layer"], "subgrade");
    // The same scenario gives the same files, byte for byte (no clock time in the tables).
    let again = dir.join("again");
    assert!(
        btcs(&["static", "examples/track/soft-to-stiff.toml", "--out", again.to_str().unwrap(), "-q"])
            .status
            .success()
    );
    for f in ["beams.csv", "layers.csv", "wheels.csv"] {
        assert_eq!(std::fs::read(out.join(f)).unwrap(), std::fs::read(again.join(f)).unwrap(), "{f}");
    }
    // A directory btcs did not write is not replaced.
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("thesis.tex"), "chapter 1").unwrap();
    let o = btcs(&["static", "examples/track/soft-to-stiff.toml", "--out", mine.to_str().unwrap()]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read_to_string(mine.join("thesis.tex")).unwrap(), "chapter 1");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_redraws_snapshots_and_envelopes_from_the_directory() {
    // The figures read back from snapshots.csv and envelopes.csv are those drawn from the run.
    let dir = scratch("replot");
    let run = dir.join("run");
    let o = btcs(&[
        "simulate",
        "examples/track/soft-to-stiff.toml",
        "--out",
        run.to_str().unwrap(),
        "-q",
        "--plots",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let drawn: Vec<(String, Vec<u8>)> = ["snapshots.svg", "envelopes.svg"]
        .iter()
        .map(|f| (f.to_string(), std::fs::read(run.join(f)).unwrap()))
        .collect();
    for (f, _) in &drawn {
        std::fs::remove_file(run.join(f)).unwrap();
    }
    assert!(btcs(&["plot", run.to_str().unwrap()]).status.success());
    for (f, bytes) in &drawn {
        assert_eq!(&std::fs::read(run.join(f)).unwrap(), bytes, "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
