//! `btcs montecarlo`: the ensemble against a linear system's transfer function, the
//! realisations against single runs, and the same files for any thread count.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../../../tests/common/mod.rs"]
mod common;

use btcs_cli::montecarlo;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn parse(text: &str) -> btcs::Scenario {
    btcs::diagnostics::parse(text, "mc.toml", btcs::diagnostics::Format::Toml)
        .unwrap_or_else(|e| panic!("{e}"))
}

// A quarter car on a rigid rail, linear contact: a linear system driven by the profile.
const MB: f64 = 4000.0;
const MW: f64 = 400.0;
const KS: f64 = 4.0e5;
const CS: f64 = 8.0e3;
const KC: f64 = 1.0e8;
const V: f64 = 30.0;
const T_END: f64 = 36.0;
const T_FROM: f64 = 6.0;

fn quarter_car() -> String {
    format!(
        r#"speed = {V}
        gravity = 9.81
        [[structure.beams]]
        name = "rail"
        length = 1200.0
        element_length = 50.0
        element = {{ type = "rigid" }}
        [[vehicles]]
        vehicle = {{ type = "sprung-mass", body_mass = {MB}, wheel_mass = {MW}, stiffness = {KS:e}, damping = {CS:e} }}
        start = 10.0
        [contact]
        law = {{ type = "bilateral", stiffness = {KC:e} }}
        irregularity = {{ type = "random", spectrum = "german-low", seed = 11, wavelength_min = 2.0, wavelength_max = 60.0, harmonics = 600, from = 0.0, to = 1200.0, step = 0.02 }}
        [analysis]
        time_step = 1e-3
        duration = {T_END}
        [[criteria]]
        type = "probe-statistic"
        probe = "vehicle1.body.acceleration"
        statistic = "rms"
        window = [{T_FROM}, {T_END}]
        name = "body_rms""#
    )
}

/// |H(ω)|² of the body acceleration to the profile for the quarter car on a rigid rail with
/// a linear contact: (−ω²M + iωC + K) z = (0, k_c) r.
fn body_gain(w: f64) -> f64 {
    use nalgebra::{Complex, Matrix2, Vector2};
    let c = |re: f64, im: f64| Complex::new(re, im);
    let a = Matrix2::new(
        c(KS - w * w * MB, w * CS),
        c(-KS, -w * CS),
        c(-KS, -w * CS),
        c(KS + KC - w * w * MW, w * CS),
    );
    let z = a.lu().solve(&Vector2::new(c(0.0, 0.0), c(KC, 0.0))).expect("regular");
    (z[0] * w * w).norm_sqr()
}

#[test]
fn the_ensemble_mean_square_response_is_the_transfer_functions() {
    // E[σ²] of a linear response to Σ aᵢ cos(Ωᵢx + φᵢ) with independent uniform phases is
    // Σ aᵢ²/2 · |H(Ωᵢ v)|², whatever the phases: the ensemble of realisations must find it
    // within its sampling error (and the time step's and the profile table's, ~0.3 %).
    let s = parse(&quarter_car());
    let n = 120;
    let base = montecarlo::base_seed(&s, None).unwrap();
    assert_eq!(base, 11);
    let rs = montecarlo::run(&s, n, base, &[], 0, true).unwrap();
    let squares: Vec<f64> = rs.iter().map(|r| r.criteria[0].value.powi(2)).collect();
    let stats = btcs::criteria::ensemble::summarise(&squares).unwrap();
    // The scenario's profile: the same spectrum, band, harmonics and seed.
    let mut profile = btcs::model::vehicle::RandomProfile::new(btcs::model::vehicle::Spectrum::GermanLow, 11);
    (profile.wavelength_min, profile.wavelength_max, profile.harmonics) = (2.0, 60.0, 600);
    let reference: f64 =
        profile.components().iter().map(|&(omega, a, _)| 0.5 * a * a * body_gain(omega * V)).sum();
    let error = (stats.mean - reference).abs() / reference;
    let allowed = 4.0 * stats.standard_error / reference + 0.01;
    println!(
        "E[σ²] of the body acceleration: {:.5e} ± {:.2e} (SE) over {n} realisations vs {reference:.5e} m²/s⁴ from H(ω): {error:.2e} (allowed {allowed:.2e})",
        stats.mean, stats.standard_error
    );
    assert!(error < allowed, "{error} ≥ {allowed}");
    // The regression bound: the measured error with this seed and count (a fixed draw).
    common::check_error("Monte Carlo E[σ²] vs transfer function", error, allowed, 0.02);
    // Each realisation is the scenario with seed base + k − 1.
    let third = montecarlo::realisation_scenario(&s, base, 3);
    assert_eq!(third.contact.irregularity.seed(), Some(13));
    let single = btcs::simulate(&third).unwrap();
    assert_eq!(single.criteria[0].value, rs[2].criteria[0].value);
    // A quarter car has no constraint here: none estimated.
    assert!(montecarlo::constraints(&rs).is_empty());
}

fn btcs(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_btcs")).args(args).current_dir(root()).output().expect("run btcs")
}

#[test]
fn the_files_are_the_same_for_any_thread_count_and_name_the_probabilities() {
    let dir = std::env::temp_dir().join(format!("btcs-mc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("pad.toml");
    // The pad-transition study's passage, shortened: four realisations.
    let text = std::fs::read_to_string(root().join("examples/optimise/pad-transition.toml")).unwrap();
    std::fs::write(&scenario, text.replace("duration = 0.85", "duration = 0.3")).unwrap();
    let run = |jobs: &str, out: &str| {
        let o = btcs(&[
            "montecarlo",
            scenario.to_str().unwrap(),
            "-n",
            "4",
            "--seed",
            "5",
            "--jobs",
            jobs,
            "--scatter",
            "speed=normal(83.3, 1.0)",
            "-q",
            "--out",
            dir.join(out).to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run("1", "one");
    run("2", "two");
    for f in [
        "realisations.csv",
        "statistics.csv",
        "constraints.csv",
        "convergence.csv",
        "summary.json",
        "report.md",
    ] {
        assert_eq!(
            std::fs::read(dir.join("one").join(f)).unwrap(),
            std::fs::read(dir.join("two").join(f)).unwrap(),
            "{f}"
        );
    }
    let constraints = std::fs::read_to_string(dir.join("one/constraints.csv")).unwrap();
    assert!(constraints.starts_with(
        "constraint,criterion,kind,limit,violations,realisations,probability,wilson_low,wilson_high"
    ));
    assert!(
        constraints.contains("\nR_min,R_min,lower,23814,")
            && constraints.contains("\nW_max,W_max,upper,0.35,")
    );
    let seeds: Vec<String> = std::fs::read_to_string(dir.join("one/realisations.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().to_string())
        .collect();
    assert_eq!(seeds, ["5", "6", "7", "8"]);
    let header = std::fs::read_to_string(dir.join("one/realisations.csv"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(header.starts_with("realisation,seed,speed,"), "{header}");
    assert!(dir.join("one/convergence.png").exists() && dir.join("one/provenance.json").exists());
    // Without a random profile there is nothing to draw.
    let fryba = btcs(&[
        "montecarlo",
        "examples/verification/fryba.toml",
        "-n",
        "3",
        "--out",
        dir.join("f").to_str().unwrap(),
    ]);
    assert!(!fryba.status.success());
    assert!(String::from_utf8_lossy(&fryba.stderr).contains("needs a random rail profile"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scattered_parameters_are_drawn_per_realisation_from_their_distribution() {
    use montecarlo::{Distribution, Scatter};
    let s = parse(&quarter_car());
    let speed = Scatter::parse("speed=normal(30, 1.5)").unwrap();
    assert_eq!(speed.distribution, Distribution::Normal { mean: 30.0, sd: 1.5 });
    let mass = Scatter::parse("vehicles[0].vehicle.body_mass = uniform(3800, 4200)").unwrap();
    let n = 400;
    let (mut v, mut m) = (Vec::new(), Vec::new());
    for k in 1..=n {
        let (scenario, drawn) =
            montecarlo::scattered_scenario(&s, 11, k, &[speed.clone(), mass.clone()]).unwrap();
        // The drawn value is the scenario's: the key was set, and the file's checks ran.
        assert_eq!(scenario.speed, drawn[0]);
        assert_eq!(scenario.contact.irregularity.seed(), Some(11 + k as u64 - 1));
        v.push(drawn[0]);
        m.push(drawn[1]);
    }
    let sv = btcs::criteria::ensemble::summarise(&v).unwrap();
    let sm = btcs::criteria::ensemble::summarise(&m).unwrap();
    println!(
        "speed: mean {:.4} σ {:.4}; body mass: mean {:.1} σ {:.2}, range [{:.1}, {:.1}]",
        sv.mean, sv.std, sm.mean, sm.std, sm.min, sm.max
    );
    // Sampling bounds at 4 standard errors: the mean's SE is σ/√n, the σ's about σ/√(2n).
    assert!((sv.mean - 30.0).abs() < 4.0 * 1.5 / (n as f64).sqrt(), "{}", sv.mean);
    assert!((sv.std - 1.5).abs() < 4.0 * 1.5 / (2.0 * n as f64).sqrt(), "{}", sv.std);
    let uniform_sd = 400.0 / 12f64.sqrt();
    assert!((sm.mean - 4000.0).abs() < 4.0 * uniform_sd / (n as f64).sqrt(), "{}", sm.mean);
    assert!(sm.min >= 3800.0 && sm.max <= 4200.0);
    // The same realisation draws the same values; another scatter position other values.
    let (_, again) = montecarlo::scattered_scenario(&s, 11, 7, &[speed.clone(), mass.clone()]).unwrap();
    let (_, swapped) = montecarlo::scattered_scenario(&s, 11, 7, &[mass.clone(), speed.clone()]).unwrap();
    assert_eq!(again[0], v[6]);
    assert_ne!(swapped[1], again[0]);
    // Bad input is named.
    for bad in
        ["speed=normal(30)", "speed=gauss(30, 1)", "speed=uniform(5, 1)", "speed=normal(30, -1)", "speed"]
    {
        assert!(Scatter::parse(bad).is_err(), "{bad}");
    }
    // A drawn value the scenario refuses stops with the realisation named.
    let negative = Scatter::parse("speed=uniform(-2, -1)").unwrap();
    let e = montecarlo::scattered_scenario(&s, 11, 2, &[negative]).unwrap_err();
    assert!(e.contains("realisation 2") && e.contains("speed"), "{e}");
}
