//! The bundled study's claims, checked on its initial design and on the compromise it found
//! (`btcs optimise examples/paper/bridge-zone-optimise.toml`, the γ knot values of
//! `compromise-gamma.csv`, recorded in VALIDATION.md): the initial design is unsafe for both
//! trains at the bridge's exit, the compromise is safe for both and lowers the rail-bed load's
//! scatter and peak — the reference paper's trends (its figs. 3–5, 7–9).

mod common;

use common::Edit;

const STUDY: &str = include_str!("../examples/paper/bridge-zone-optimise.toml");

/// γ at the knots 60, 67, 74, 98, 122, 129, 136 m of the compromise (seed 1, population 16,
/// 10 generations).
const COMPROMISE: [f64; 7] = [1.0, 2.7624, 0.5466, 1.6133, 0.3189, 0.3806, 1.0];

fn run(gamma: Option<&[f64; 7]>, train: &str) -> std::collections::HashMap<String, f64> {
    let mut text = STUDY.edit("name = \"perspective\"", &format!("name = \"{train}\""));
    if let Some(g) = gamma {
        let values: Vec<String> = g.iter().map(|v| v.to_string()).collect();
        text = text.edit(
            "values = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]",
            &format!("values = [{}]", values.join(", ")),
        );
    }
    let out = btcs::simulate(&common::parse(&text)).unwrap();
    out.criteria.iter().map(|c| (c.name.clone(), c.value)).collect()
}

#[test]
fn the_compromise_is_safe_for_both_trains_and_the_initial_design_is_not() {
    const R_LIM: f64 = 23_814.0;
    for train in ["perspective", "crh"] {
        let before = run(None, train);
        let after = run(Some(&COMPROMISE), train);
        eprintln!("{train}: {before:?}\n  → {after:?}");
        // Initial: the wheels unload below the derailment limit behind the bridge.
        assert!(before["R_min"] < R_LIM, "{train}: initial R_min {}", before["R_min"]);
        // Compromise: R_min above the limit, comfort kept.
        assert!(after["R_min"] >= R_LIM, "{train}: compromise R_min {}", after["R_min"]);
        assert!(after["W_max"] <= 0.35, "{train}: W_max {}", after["W_max"]);
        // The rail-bed load under the second car: scatter and peak lower by a quarter or
        // more, mean nearly unchanged (the train's weight does not change), d23 lower.
        assert!(after["car2.bed-load.std"] < 0.75 * before["car2.bed-load.std"]);
        assert!(after["car2.bed-load.max"] < 0.75 * before["car2.bed-load.max"]);
        assert!((after["car2.bed-load.mean"] / before["car2.bed-load.mean"] - 1.0).abs() < 0.02);
        assert!(after["d23"] < before["d23"]);
    }
}
