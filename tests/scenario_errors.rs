//! Scenario loading: every kind of mistake is reported with file, line, key and expectation;
//! JSON is accepted as well as TOML; no input makes the loader panic.

mod common;

use common::Edit;

use btcs::diagnostics::{Diagnostic, Format, ScenarioError, parse};
use proptest::prelude::*;

const FRYBA: &str = include_str!("../examples/verification/fryba.toml");

fn diagnostics(text: &str, format: Format) -> Vec<Diagnostic> {
    match parse(text, "test.toml", format) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(ScenarioError::Invalid { diagnostics, .. }) => diagnostics,
        Err(e) => panic!("unexpected error {e}"),
    }
}

fn find<'a>(d: &'a [Diagnostic], key: &str) -> &'a Diagnostic {
    d.iter().find(|d| d.key == key).unwrap_or_else(|| panic!("no diagnostic for `{key}` in {d:#?}"))
}

#[test]
fn four_mistakes_in_one_file_are_all_reported_with_line_and_key() {
    let text = include_str!("data/bad.toml");
    let d = diagnostics(text, Format::Toml);
    let misspelt = find(&d, "structure.beams[0].element_lenght");
    assert_eq!(misspelt.line, 7);
    assert!(
        misspelt.message.contains("unknown key `element_lenght`")
            && misspelt.message.contains("element_length")
    );
    let wrong_type = find(&d, "structure.beams[0].element.youngs_modulus");
    assert_eq!((wrong_type.line, wrong_type.column), (8, 39));
    assert!(
        wrong_type.message.contains("expected a number") && wrong_type.message.contains("Pa"),
        "{}",
        wrong_type.message
    );
    let negative = find(&d, "structure.beams[0].length");
    assert_eq!(negative.line, 6);
    assert!(negative.message.contains("> 0"), "{}", negative.message);
    let plugin = find(&d, "loads[0].type");
    assert_eq!(plugin.line, 11);
    assert!(
        plugin.message.contains("moving-forse")
            && plugin.message.contains("moving-force, moving-harmonic-force")
    );
    // The missing element_length (misspelt) is reported too, at the beam's table.
    assert!(find(&d, "structure.beams[0]").message.contains("missing key `element_length`"));
    // Rendered form: file:line:col: key `…`: message.
    assert!(negative.to_string().starts_with("test.toml:6:1: key `structure.beams[0].length`"));
}

#[test]
fn unknown_key_inside_a_plugin_table_is_caught() {
    // typetag alone would ignore `poisson_ratio` silently.
    let text = FRYBA.edit("mass_per_length = 2303.0 }", "mass_per_length = 2303.0, poisson_ratio = 0.2 }");
    let d = diagnostics(&text, Format::Toml);
    let k = find(&d, "structure.beams[0].element.poisson_ratio");
    assert!(k.message.contains("unknown key") && k.message.contains("youngs_modulus"));
    assert_eq!(k.line, 14);
}

#[test]
fn unknown_integrator_lists_the_known_ones() {
    let text = FRYBA.edit(r#"type = "newmark", variant = "average-acceleration""#, r#"type = "runge-kutta""#);
    let d = diagnostics(&text, Format::Toml);
    let k = find(&d, "analysis.integrator.type");
    assert!(k.message.contains("hht-alpha") && k.message.contains("newmark"), "{}", k.message);
}

#[test]
fn bad_enum_value_lists_the_choices() {
    let text = FRYBA.edit(r#"left_end = "pinned""#, r#"left_end = "hinged""#);
    let d = diagnostics(&text, Format::Toml);
    let k = find(&d, "structure.beams[0].left_end");
    assert!(k.message.contains("\"clamped\"") && k.message.contains("\"free\""), "{}", k.message);
}

#[test]
fn a_key_of_two_forms_names_both() {
    // A criterion's window is `[t_from, t_to]` or "each-in-zone": a misspelt name is told both.
    let text = format!("{FRYBA}\n[[criteria]]\ntype = \"min-contact-force\"\nwindow = \"each\"\n");
    let d = diagnostics(&text, Format::Toml);
    let w = d.iter().find(|d| d.key.ends_with(".window")).unwrap_or_else(|| panic!("{d:#?}"));
    assert!(w.message.contains("[t_from, t_to]") && w.message.contains("\"each-in-zone\""), "{}", w.message);
    assert!(w.message.contains("found string \"each\"") && !w.message.contains("nothing"), "{}", w.message);
}

#[test]
fn inconsistencies_are_located() {
    let text = FRYBA
        .edit("x = 12.5\nquantity = \"displacement\"", "x = 40.0\nquantity = \"displacement\"")
        .edit("name = \"midspan_moment\"\nbeam = \"bridge\"", "name = \"midspan_moment\"\nbeam = \"deck\"");
    let d = diagnostics(&text, Format::Toml);
    let off = find(&d, "probes[0].x");
    assert!(off.message.contains("off beam `bridge`"), "{}", off.message);
    assert_eq!(off.line, text.lines().position(|l| l == "x = 40.0").unwrap() + 1);
    assert!(find(&d, "probes[1].beam").message.contains("no beam named `deck`"));
}

#[test]
fn syntax_errors_name_the_line() {
    let text = FRYBA.edit("speed = 100.0", "speed = 100.0.0");
    let d = diagnostics(&text, Format::Toml);
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].line, text.lines().position(|l| l.starts_with("speed")).unwrap() + 1);
}

#[test]
fn json_is_accepted_and_gives_the_same_run() {
    let toml_value: toml::Table = toml::from_str(FRYBA).unwrap();
    let json = serde_json::to_string_pretty(&toml_value).unwrap();
    let a = parse(FRYBA, "f.toml", Format::Toml).unwrap();
    let b = parse(&json, "f.json", Format::Json).unwrap();
    let (ra, rb) = (btcs::simulate(&a).unwrap(), btcs::simulate(&b).unwrap());
    assert_eq!(ra.response, rb.response);
    // JSON mistakes are located too.
    let bad = json.edit("\"element_length\"", "\"element_lenght\"");
    let d = diagnostics(&bad, Format::Json);
    let k = find(&d, "structure.beams[0].element_lenght");
    assert_eq!(k.line, bad.lines().position(|l| l.contains("element_lenght")).unwrap() + 1);
    let broken = json.replacen('{', "{,", 1);
    assert_eq!(diagnostics(&broken, Format::Json)[0].line, 1);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Random edits of a valid scenario (deleting, duplicating or replacing a span of
    /// characters) are either accepted or rejected with located diagnostics — never a panic —
    /// and an accepted one assembles or fails with an error.
    #[test]
    fn mutated_scenarios_never_panic(start in 0usize..2000, len in 0usize..40, kind in 0u8..3, junk in "[ -~\n]{0,12}") {
        let text = FRYBA;
        let a = start.min(text.len());
        let b = (a + len).min(text.len());
        let (a, b) = (floor(text, a), floor(text, b));
        let mutated = match kind {
            0 => format!("{}{}", &text[..a], &text[b..]),
            1 => format!("{}{}{}", &text[..b], &text[a..b], &text[b..]),
            _ => format!("{}{}{}", &text[..a], junk, &text[b..]),
        };
        for format in [Format::Toml, Format::Json] {
            match parse(&mutated, "m.toml", format) {
                Ok(s) => { let _ = btcs::prepare(&s).map(|p| p.steps); }
                Err(ScenarioError::Invalid { diagnostics, .. }) => prop_assert!(!diagnostics.is_empty() && diagnostics.iter().all(|d| d.line >= 1)),
                Err(e) => prop_assert!(false, "{e}"),
            }
        }
    }

    /// Arbitrary text, too.
    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        let _ = parse(&text, "x.toml", Format::Toml);
        let _ = parse(&text, "x.json", Format::Json);
    }
}

fn floor(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Mesh sizes are bounded before anything is allocated (formerly a 1e9-element mesh aborted
/// with "memory allocation failed", exit 134, naming no key; a 1e-9 m beam panicked inside
/// `check`): refused by validation with the key and line.
#[test]
fn absurd_meshes_are_refused_with_their_key() {
    let fryba = include_str!("../examples/verification/fryba.toml");
    let zone = include_str!("../examples/track/bridge-zone.toml");
    for (text, key) in [
        (
            fryba.edit_n("element_length = 0.5", "element_length = 1.0e-6", 1),
            "structure.beams[0].element_length",
        ),
        (fryba.edit_n("length = 25.0", "length = 1.0e-9", 1), "structure.beams[0].length"),
        (
            zone.edit_n("rail_element_length = 0.3", "rail_element_length = 1.0e-5", 1),
            "track.rail_element_length",
        ),
        (zone.edit_n("sleeper_spacing = 0.6", "sleeper_spacing = 1.0e-5", 1), "track.sleeper_spacing"),
    ] {
        match btcs::diagnostics::parse(&text, "s.toml", btcs::diagnostics::Format::Toml) {
            Err(btcs::diagnostics::ScenarioError::Invalid { diagnostics, .. }) => {
                assert!(diagnostics.iter().any(|d| d.key == key && d.line > 0), "{key}: {diagnostics:?}")
            }
            other => panic!("{key}: {other:?}"),
        }
    }
}

/// A random irregularity's table is bounded before it is built (formerly ±1e10 m aborted
/// with "memory allocation failed", ±1e308 m panicked, 1e10 harmonics aborted).
#[test]
fn absurd_irregularity_tables_are_refused_with_their_key() {
    let crh = include_str!("../examples/train/crh-bridge-400.toml");
    let at = "seed = 1, wavelength_min = 1.0";
    assert!(crh.contains(at), "the replacements below need this text");
    for (extra, key) in [
        ("from = -1.0e308, to = 1.0e308", "contact.irregularity.to"),
        ("from = -1.0e10, to = 1.0e10", "contact.irregularity.to"),
        ("harmonics = 10000000000", "contact.irregularity.harmonics"),
    ] {
        let text = crh.edit_n(at, &format!("seed = 1, {extra}, wavelength_min = 1.0"), 1);
        match btcs::diagnostics::parse(&text, "s.toml", btcs::diagnostics::Format::Toml) {
            Err(btcs::diagnostics::ScenarioError::Invalid { diagnostics, .. }) => {
                assert!(diagnostics.iter().any(|d| d.key == key && d.line > 0), "{extra}: {diagnostics:?}")
            }
            other => panic!("{extra}: {other:?}"),
        }
    }
}

/// The issues `btcs::prepare` (the run's set-up, which `btcs check` runs) finds in a scenario
/// that loads: `(key, message)`.
fn setup_issues(text: &str) -> Vec<(String, String)> {
    match btcs::prepare(&common::parse(text)) {
        Err(
            btcs::RunError::Invalid(issues) | btcs::RunError::Model(btcs::model::ModelError::Invalid(issues)),
        ) => issues.into_iter().map(|i| (i.path.to_string(), i.message)).collect(),
        Err(e) => panic!("expected located issues, got {e}"),
        Ok(_) => Vec::new(),
    }
}

#[test]
fn a_criterion_window_the_run_never_reaches_is_refused_before_the_run() {
    // Before, d23 came out 0.0 (a "perfect" design) and R_min "the response is empty", after
    // the whole integration.
    let study = include_str!("../examples/paper/bridge-zone-optimise.toml");
    let short = study.edit("duration = 1.14 ", "duration = 0.02 ");
    let issues = setup_issues(&short);
    let (key, message) = issues.iter().find(|(k, _)| k == "analysis.duration").expect("the duration named");
    assert!(message.contains("`d23`") && message.contains("0.0450 s"), "{key}: {message}");
    assert!(setup_issues(study).is_empty(), "the bundled study itself is sound");
    let late =
        study.edit_n("type = \"min-contact-force\"", "type = \"min-contact-force\"\nwindow = [5.0, 6.0]", 1);
    let issues = setup_issues(&late);
    assert!(
        issues.iter().any(|(k, m)| k.ends_with("].window") && m.contains("outside the run [0, 1.14] s")),
        "{issues:?}"
    );
}

#[test]
fn a_criterion_on_a_probe_that_is_not_recorded_is_refused_before_the_run() {
    let fryba = include_str!("../examples/verification/fryba.toml");
    let ghost = format!(
        "{fryba}\n[[criteria]]\ntype = \"probe-statistic\"\nprobe = \"ghost\"\nstatistic = \"max\"\n"
    );
    let issues = setup_issues(&ghost);
    assert_eq!(issues.len(), 1, "{issues:?}");
    assert_eq!(issues[0].0, "criteria[1].probe");
    assert!(issues[0].1.contains("no probe named `ghost`"), "{issues:?}");
}

#[test]
fn names_that_would_corrupt_outputs_are_refused() {
    // A comma shifts every later column of histories.csv or pareto.csv; a duplicate vehicle
    // overwrites another's channels; a slash in a load case writes outside `cases/`.
    let keys = |text: &str| -> Vec<String> {
        match parse(text, "n.toml", Format::Toml) {
            Err(ScenarioError::Invalid { diagnostics, .. }) => {
                diagnostics.into_iter().map(|d| d.key).collect()
            }
            other => panic!("expected diagnostics, got {:?}", other.map(|_| ())),
        }
    };
    let fryba = include_str!("../examples/verification/fryba.toml");
    let comma = fryba.edit("name = \"peak_midspan_deflection\"", "name = \"peak,deflection\"");
    assert_eq!(keys(&comma), ["criteria[0].name"]);
    let car = "[[structure.beams]]\nname = \"b\"\nlength = 20.0\nelement_length = 0.5\n\
               element = { type = \"euler-bernoulli\", youngs_modulus = 2.1e11, second_moment = 3e-5, mass_per_length = 60.0 }\n\
               [[vehicles]]\nname = \"twin\"\nvehicle = { type = \"moving-mass\", mass = 1800.0 }\n\
               [[vehicles]]\nname = \"twin\"\nstart = -5.0\nvehicle = { type = \"moving-mass\", mass = 1800.0 }\n\
               [analysis]\ntime_step = 1e-4\nduration = 0.1\n";
    assert_eq!(keys(&format!("speed = 10.0\ngravity = 9.81\n{car}")), ["vehicles[1].name"]);
    let study = include_str!("../examples/paper/bridge-zone-optimise.toml");
    assert!(study.contains("name = \"crh-400\""), "the study names its CRH case");
    let slash = study.edit_n("name = \"crh-400\"", "name = \"../crh\"", 1);
    let k = keys(&slash);
    assert!(k.len() == 1 && k[0].ends_with("].name") && k[0].starts_with("optimise."), "{k:?}");
}

#[test]
fn moving_probes_that_would_record_nothing_are_refused() {
    // A probe travelling with the loads past the end of its beam recorded zeros, and
    // `follow = true` on a sleeper probe was silently ignored (issue #13, item 3).
    let zone = include_str!("../examples/track/bridge-zone.toml");
    assert!(setup_issues(zone).is_empty(), "the bundled example is sound");
    let off = zone.edit_n("x = 225.0\nfollow = true", "x = 590.0\nfollow = true", 1);
    let issues = setup_issues(&off);
    assert!(
        issues
            .iter()
            .any(|(k, m)| k.starts_with("probes[") && k.ends_with("].x") && m.contains("would record zeros")),
        "{issues:?}"
    );
    let fryba = include_str!("../examples/verification/fryba.toml");
    let sleeper = format!(
        "{zone}\n[[probes]]\nname = \"s\"\nbeam = \"sleeper\"\nx = 3.0\nfollow = true\nquantity = \"displacement\"\n"
    );
    let issues = setup_issues(&sleeper);
    assert!(issues.iter().any(|(k, m)| k.ends_with("].follow") && m.contains("cannot travel")), "{issues:?}");
    assert!(setup_issues(fryba).is_empty());
}

/// Every number literal of `text`, as byte ranges (digits with an optional sign, point and
/// exponent, not inside a name).
fn number_spans(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let a = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_digit() || b".eE+-".contains(&b[j])) {
                j += 1;
            }
            spans.push(a..j);
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// Stops a run after `.0` steps.
struct StopAfter(usize);

impl btcs::integrators::Observer for StopAfter {
    fn observe(&mut self, step: usize, _t: f64, _s: &btcs::integrators::State) -> std::ops::ControlFlow<()> {
        if step >= self.0 { std::ops::ControlFlow::Break(()) } else { std::ops::ControlFlow::Continue(()) }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Issue #13: no number in a bundled scenario, replaced by a huge, tiny, zero, negative or
    /// non-finite one, makes the set-up that `btcs check` and every run go through, or the
    /// run's first 20 steps, panic, abort or accept a run past its size limits — it is refused
    /// with located diagnostics, or accepted with a bounded number of steps and runs (or stops
    /// with an error message).
    #[test]
    fn extreme_numbers_never_panic_or_pass_unbounded(which in 0usize..3, pick in 0usize..10_000, value in 0usize..10) {
        let text = [
            FRYBA,
            include_str!("../examples/paper/bridge-zone-optimise.toml"),
            include_str!("../examples/track/bridge-zone.toml"),
        ][which];
        let spans = number_spans(text);
        let span = spans[pick % spans.len()].clone();
        let extreme = ["1e300", "-1e300", "1e-300", "0", "-1", "1e9", "nan", "inf", "-inf", "4e-7"][value];
        let mutated = format!("{}{}{}", &text[..span.start], extreme, &text[span.end..]);
        match parse(&mutated, "m.toml", Format::Toml) {
            Ok(s) => match btcs::prepare(&s) {
                Ok(p) => {
                    prop_assert!((p.steps as f64) <= btcs::pipeline::MAX_STEPS);
                    // The run itself, for its first 20 steps (static state, assembly of the
                    // step, contacts, criteria on what was recorded): an error is a message,
                    // never a panic.
                    match p.run(&mut StopAfter(20)) {
                        Ok(o) => prop_assert!(o.run.steps <= 20),
                        Err(e) => prop_assert!(!e.to_string().is_empty()),
                    }
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            },
            Err(ScenarioError::Invalid { diagnostics, .. }) => {
                prop_assert!(!diagnostics.is_empty() && diagnostics.iter().all(|d| d.line >= 1))
            }
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

#[test]
fn a_beam_beside_a_track_is_reported_at_its_own_index_and_once() {
    // Issue #14, item 2: the assembly reported a problem of `structure.beams[i]` at its index
    // among the assembled beams, which with a track start with the generated rail and decks.
    let zone = include_str!("../examples/track/bridge-zone.toml");
    let beam = |extra: &str| {
        format!(
            "{zone}\n[[structure.beams]]\nname = \"far\"\nx0 = 1000.0\nlength = 2.0\nelement_length = 1.0\n{extra}\n\
             element = {{ type = \"euler-bernoulli\", youngs_modulus = 2.1e11, second_moment = 3e-5, mass_per_length = 60.0 }}\n"
        )
    };
    let s = parse(&beam("damping = { ratio = 0.02, modes = [1, 50] }"), "z.toml", Format::Toml).unwrap();
    let e = btcs::prepare(&s).err().expect("50 modes of a 2-element beam must be refused").to_string();
    assert!(e.contains("structure.beams[0].damping.modes") && e.contains("mode 50"), "{e}");
    // A bad beam is reported once, at its key.
    let d = diagnostics(
        &beam("left_end = \"free\"\nright_end = \"free\"\nsprings = []").edit_n(
            "length = 2.0",
            "length = -2.0",
            1,
        ),
        Format::Toml,
    );
    let at: Vec<&Diagnostic> = d.iter().filter(|d| d.key == "structure.beams[0].length").collect();
    assert_eq!(at.len(), 1, "{d:#?}");
}

#[test]
fn every_bundled_scenario_passes_check() {
    // A newcomer's first command on any of them: parsed, validated and assembled without a
    // problem (the external plugin's scenario with its plugin linked in).
    btcs_example_plugin::link();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut files = Vec::new();
    let mut dirs = vec![root];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() && !p.ends_with("src") {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") && !p.ends_with("Cargo.toml") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 9, "{files:?}");
    for f in &files {
        let s = btcs::diagnostics::load(f).unwrap_or_else(|e| panic!("{}:\n{e}", f.display()));
        if let Err(e) = btcs::prepare(&s) {
            panic!("{}: {e}", f.display());
        }
    }
}
