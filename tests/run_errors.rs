//! Numerical failure stops with the time, the place and the subsystem — never a panic or a
//! silent garbage result.

mod common;

use common::Edit;

#[test]
fn divergence_names_time_beam_and_position() {
    // Forces of 2e308 N overflow to infinity as soon as the harmonic part adds to the static
    // part: the step that meets them must stop the run and say where.
    let text = include_str!("../examples/verification/fryba.toml").edit(
        "type = \"moving-force\"\nload = 1.0e5",
        "type = \"moving-harmonic-force\"\nload = 1.0e308\namplitude = 1.0e308\nfrequency = 1.0",
    );
    let s = common::parse(&text);
    let err = btcs::simulate(&s).expect_err("must not succeed").to_string();
    assert!(err.contains("numerical divergence at t = "), "{err}");
    assert!(err.contains("beam `bridge`, x = "), "{err}");
}

/// A wheel of 1 000 kg on a bilateral contact of 1.25e12 N/m under Newmark's linear-acceleration
/// scheme at Δt = 1e-4 s: the contact's ωΔt = 3.5 is just past the scheme's limit 2√3, which
/// the set-up check cannot see (the contact is not in K). The solution grows by a few per cent
/// a step and stays finite: without the divergence guard the run ended normally with a
/// mid-span deflection of −9.8e279 m. It must stop, early, with the time, step and place.
const RUNAWAY: &str = r#"
speed = 40.0
gravity = 9.81
[[structure.beams]]
name = "b"
length = 25.0
element_length = 5.0
left_end = "pinned"
right_end = "pinned"
element = { type = "euler-bernoulli", youngs_modulus = 2.943e10, second_moment = 2.9, mass_per_length = 2303.0 }
[[vehicles]]
vehicle = { type = "moving-mass", mass = 1000.0 }
[contact]
law = { type = "bilateral", stiffness = 1.25e12 }
[analysis]
time_step = 1.0e-4
duration = 0.5
integrator = { type = "newmark", variant = "linear-acceleration" }
[[probes]]
name = "mid"
beam = "b"
x = 12.5
quantity = "displacement"
"#;

#[test]
fn a_finite_runaway_is_stopped_with_time_step_and_place() {
    let err = btcs::simulate(&common::parse(RUNAWAY)).expect_err("a runaway must not pass").to_string();
    assert!(err.contains("numerical divergence at t = "), "{err}");
    assert!(err.contains("vehicle `vehicle1`, wheel1 moved"), "{err}");
    assert!(err.contains("analysis.divergence_limit"), "{err}");
    // Stopped within the first tenth of the run, long before the numbers overflow.
    let step: usize = err.split("(step ").nth(1).and_then(|r| r.split(')').next()).unwrap().parse().unwrap();
    assert!(step <= 500, "stopped only at step {step}: {err}");
}

#[test]
fn the_divergence_limit_is_the_users_and_a_sound_run_reports_its_margin() {
    // The same run with the limit raised past 1e300 m ends "normally" with garbage — what the
    // guard exists to prevent; and a sound passage reports how far it stayed from its limit.
    let lax = RUNAWAY.edit("duration = 0.5", "duration = 0.5\ndivergence_limit = 1e300");
    let garbage = btcs::simulate(&common::parse(&lax)).expect("no guard, no error");
    assert!(garbage.run.largest_departure > 1e100, "{}", garbage.run.largest_departure);
    let sound = RUNAWAY.edit(r#"variant = "linear-acceleration""#, r#"variant = "average-acceleration""#);
    let out = btcs::simulate(&common::parse(&sound)).expect("unconditionally stable: no runaway");
    let d = out.run.largest_departure;
    assert!(d > 0.0 && d < 1e-2, "largest departure {d} m");
}

#[test]
fn unstable_explicit_like_scheme_is_refused_before_running() {
    let text = include_str!("../examples/verification/fryba.toml")
        .edit(r#"variant = "average-acceleration""#, r#"beta = 0.0"#);
    // β = 0 is rejected by validation with the key named.
    match btcs::diagnostics::parse(&text, "t.toml", btcs::diagnostics::Format::Toml) {
        Err(btcs::diagnostics::ScenarioError::Invalid { diagnostics, .. }) => {
            assert!(diagnostics.iter().any(|d| d.key == "analysis.integrator.beta"), "{diagnostics:?}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_train_running_off_the_end_of_its_track_is_refused() {
    // The bundled study's train, run 0.3 s longer than its leading wheel has rail: beyond the
    // rail's end a wheel would drop onto rigid rail — an artificial step and a meaningless
    // impact (the first try of the study gave contact forces of 8 MN that way). The run must be
    // refused before it starts, naming the wheel, where and when it leaves.
    let text = include_str!("../examples/paper/bridge-zone-optimise.toml")
        .edit("duration = 1.14 ", "duration = 1.6 ");
    let s = common::parse(&text);
    let err = match btcs::prepare(&s) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a wheel crossing the rail's end must be refused"),
    };
    assert!(err.contains("`analysis.duration`"), "{err}");
    assert!(
        err.contains("wheel 1 of vehicle `car1` crosses the end of its rail (x = 196.000 m) at t = 1.269001 s, before the run ends at 1.6 s"),
        "{err}"
    );
    // Within the rail it runs.
    let ok = common::parse(include_str!("../examples/paper/bridge-zone-optimise.toml"));
    assert!(btcs::prepare(&ok).is_ok());
}

#[test]
fn a_load_that_never_reaches_its_beam_is_refused() {
    // Issue #13, item 2: a force starting beyond the beam's end (or a train that never gets
    // there in the run) put nothing on the structure and gave a run of zeros, exit 0.
    let fryba = include_str!("../examples/verification/fryba.toml");
    assert!(fryba.contains("start = 0.0 "), "the replacement below needs this line");
    let s = common::parse(&fryba.edit_n("start = 0.0 ", "start = 1000.0 ", 1));
    let err = btcs::prepare(&s).err().expect("must be refused").to_string();
    assert!(
        err.contains("`loads[0].start`") && err.contains("no axle of this load is on beam `bridge`"),
        "{err}"
    );
    // A library force train that ends the run before it arrives.
    let hslm = include_str!("../examples/verification/hslm-resonance.toml")
        .edit("start = 0.0 ", "start = -5000.0 ")
        .edit("free_vibration = 0.5", "duration = 1.0");
    let err = btcs::prepare(&common::parse(&hslm)).err().expect("must be refused").to_string();
    assert!(err.contains("`train.start`"), "{err}");
    // Starting before the beam and running onto it is fine (the bundled examples do).
    assert!(btcs::prepare(&common::parse(fryba)).is_ok());
    // A train placed beyond the end of its track, moving away from it.
    let crh = include_str!("../examples/train/crh-bridge-400.toml");
    assert!(crh.contains("start = 200.0 "));
    let far = crh.edit_n("start = 200.0 ", "start = 5000.0 ", 1);
    let err = btcs::prepare(&common::parse(&far)).err().expect("must be refused").to_string();
    assert!(err.contains("`train.start`") && err.contains("starts beyond the end of its rail"), "{err}");
}

/// Sizes derived from the input are bounded before anything is allocated for the run: an
/// absurd duration (1e300 s: 1e304 steps, formerly "ok — 18446744073709551615 steps" and a
/// run that never ended) or a time step above the duration is refused with the key to change.
#[test]
fn absurd_run_lengths_are_refused_before_the_run() {
    let fryba = include_str!("../examples/verification/fryba.toml");
    assert!(fryba.contains("time_step = 1.0e-4"), "the replacements below need this line");
    for (text, key, words) in [
        (
            fryba.edit("time_step = 1.0e-4", "time_step = 1.0e-4\nduration = 1.0e300"),
            "`analysis.duration`",
            "steps of",
        ),
        (
            fryba.edit("time_step = 1.0e-4", "time_step = 1.0e-4\nduration = 1.0e-5"),
            "`analysis.time_step`",
            "exceeds the duration",
        ),
    ] {
        let s = common::parse(&text);
        let err = match btcs::prepare(&s) {
            Err(e) => e.to_string(),
            Ok(p) => panic!("accepted with {} steps", p.steps),
        };
        assert!(err.contains(key) && err.contains(words), "{err}");
    }
}
