//! Layer stacks per zone (`[zones.layers]`) and the rail pad's mass (`pad_mass`,
//! `pad_mass_matrix`): against today's single stack, against hand-assembled matrix entries,
//! and the pad–sleeper chain's frequency against its closed form.

mod common;

use btcs::model::linalg::{SparseMatrix, entries};
use common::{Edit, parse};

/// The value of entry (i, j) of a sparse matrix (0 when not stored).
fn at(a: &SparseMatrix, i: usize, j: usize) -> f64 {
    entries(a).filter(|&(r, c, _)| r == i && c == j).map(|e| e.2).sum()
}

#[test]
fn a_bridge_whose_layers_are_the_tracks_gives_the_same_results_exactly() {
    // examples/track/bridge-zone.toml with the track's own stack written out as the bridge
    // zone's layers: nothing may change, not a bit.
    let text = include_str!("../examples/track/bridge-zone.toml");
    let base = parse(text);
    let t = base.track.as_ref().unwrap();
    let mut same = base.clone();
    let bridge = same.zones.iter_mut().find(|z| z.bridge.is_some()).unwrap();
    bridge.layers = Some(t.stack());
    let shorter = |mut s: btcs::Scenario| {
        s.analysis.duration = Some(0.3);
        s
    };
    let (a, b) = (btcs::simulate(&shorter(base)).unwrap(), btcs::simulate(&shorter(same)).unwrap());
    assert_eq!(a.response.channels.len(), b.response.channels.len());
    for (x, y) in a.response.channels.iter().zip(&b.response.channels) {
        assert_eq!(x.name, y.name);
        assert!(x.values == y.values, "{} differs", x.name);
    }
    assert_eq!(a.criteria.len(), b.criteria.len());
}

/// A rail over 6 m of embankment and a 6 m deck; `deck_layers` is the bridge zone's stack.
fn two_zones(deck_layers: &str, pad_mass: f64) -> String {
    format!(
        r#"speed = 10.0
        [track]
        rail = {{ type = "euler-bernoulli", youngs_modulus = 2.059e11, second_moment = 3.217e-5, mass_per_length = 60.64 }}
        rail_element_length = 0.3
        sleeper_spacing = 0.6
        sleeper_mass = 125.0
        pad_mass = {pad_mass}
        pad = {{ type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }}
        ballast = {{ type = "kelvin-voigt", stiffness = 1.3775e8, damping = 5.88e4 }}
        ballast_mass = 531.4
        subgrade = {{ type = "kelvin-voigt", stiffness = 7.75e7, damping = 3.115e4 }}
        [[zones]]
        name = "embankment"
        length = 6.0
        [[zones]]
        name = "bridge"
        bridge = {{ spans = [6.0], element_length = 0.3, element = {{ type = "euler-bernoulli", youngs_modulus = 3.0e10, second_moment = 1.0, mass_per_length = 8000.0 }} }}
        {deck_layers}
        [[loads]]
        type = "moving-force"
        load = 1.0e5
        start = 1.0
        [analysis]
        time_step = 1e-4
        duration = 1e-3"#
    )
}

const DECK: &str = r#"[zones.layers]
        pad = { type = "kelvin-voigt", stiffness = 1.2e8, damping = 5.0e4 }
        pad_mass = 0.8
        sleeper_mass = 150.0
        ballast = { type = "kelvin-voigt", stiffness = 2.4e8, damping = 9.0e4 }
        deck_mass = 400.0"#;

#[test]
fn a_deck_stack_is_assembled_as_written() {
    // On the deck: rail –pad (1.2e8, 5e4)– sleeper 150 kg –ballast (2.4e8, 9e4)– deck, with
    // 400 kg of ballast on the deck at each sleeper, no block, no subgrade; the pads weigh
    // 0.8 kg (consistent: m/3 at each end, m/6 coupling); the embankment keeps the track's
    // stack (massless pads).
    let s = parse(&two_zones(DECK, 0.0));
    let m = btcs::prepare(&s).unwrap().model;
    let st = &m.structure;
    let x = 9.3; // a sleeper on the deck
    let sleeper = st.masses.iter().find(|p| (p.x - x).abs() < 1e-9 && p.group == "sleeper").unwrap();
    assert_eq!(sleeper.mass, 150.0);
    assert!(
        !st.masses.iter().any(|p| (p.x - x).abs() < 1e-9 && p.group == "ballast"),
        "no ballast block on the deck"
    );
    // The DOFs that carry a beam's displacement at the sleeper, with their weights.
    let terms = |beam: &str| st.beam_point_terms(st.beam_index(beam).unwrap(), sleeper.x).unwrap();
    let s_dof = sleeper.dof;
    let (k, c, mm) = (&st.stiffness, &st.damping, &st.mass);
    assert_eq!(at(k, s_dof, s_dof), 1.2e8 + 2.4e8);
    assert_eq!(at(c, s_dof, s_dof), 5.0e4 + 9.0e4);
    // The pad couples the sleeper to the rail, the ballast to the deck, through the shape
    // functions at the sleeper (a rail node: weight 1 on its w).
    for (beam, kk, m_link) in [("rail", 1.2e8, 0.8 / 6.0), ("bridge", 2.4e8, 0.0)] {
        for (d, w) in terms(beam) {
            assert!((at(k, s_dof, d) + kk * w).abs() <= 1e-6 * kk, "{beam}: K({s_dof}, {d})");
            assert!((at(mm, s_dof, d) - m_link * w).abs() <= 1e-12, "{beam}: M({s_dof}, {d})");
        }
    }
    assert!((at(mm, s_dof, s_dof) - (150.0 + 0.8 / 3.0)).abs() < 1e-12);
    let rail = terms("rail").into_iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0;
    let deck = terms("bridge").into_iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0;
    // The deck's mass at that node: its consistent element mass plus the 400 kg carried.
    let plain = parse(&two_zones(&DECK.edit("deck_mass = 400.0", "").edit("pad_mass = 0.8", ""), 0.0));
    let p = btcs::prepare(&plain).unwrap().model;
    assert_eq!(p.structure.dim(), st.dim());
    // The deck's node nearest the sleeper carries the 400 kg through the shape function.
    let n_deck = terms("bridge").into_iter().map(|t| t.1).fold(0.0, f64::max);
    let extra = at(mm, deck, deck) - at(&p.structure.mass, deck, deck);
    assert!((extra - 400.0 * n_deck * n_deck).abs() < 1e-9, "{extra}");
    let extra_rail = at(mm, rail, rail) - at(&p.structure.mass, rail, rail);
    assert!((extra_rail - 0.8 / 3.0).abs() < 1e-12, "{extra_rail}");
    // Off the deck, the track's stack: pad 6.5e7 over a 125 kg sleeper over a block.
    let x = 3.3;
    let emb = st.masses.iter().find(|p| (p.x - x).abs() < 1e-9 && p.group == "sleeper").unwrap();
    assert_eq!((emb.mass, at(k, emb.dof, emb.dof)), (125.0, 6.5e7 + 1.3775e8));
    assert!(st.masses.iter().any(|p| (p.x - x).abs() < 1e-9 && p.group == "ballast"));
    // The boundary at 6 m: the sleeper at 6.3 m (the first on the deck) has the deck's stack,
    // the one at 5.7 m the embankment's.
    let mass_at =
        |x: f64| st.masses.iter().find(|p| (p.x - x).abs() < 1e-9 && p.group == "sleeper").unwrap().mass;
    assert_eq!((mass_at(5.7), mass_at(6.3)), (125.0, 150.0));
}

/// Every natural frequency of `(K, M)`, Hz, ascending, by a dense eigen-solution of the
/// inverted pencil `L⁻¹ M L⁻ᵀ` (K = L Lᵀ): its largest eigenvalues 1/ω² — the lowest modes —
/// come out to the precision of the largest, however stiff the rest of the structure.
fn dense_frequencies(k: &SparseMatrix, m: &SparseMatrix) -> Vec<f64> {
    let dense = |a: &SparseMatrix| {
        let mut d = nalgebra::DMatrix::<f64>::zeros(a.nrows(), a.ncols());
        for (i, j, v) in entries(a) {
            d[(i, j)] += v;
        }
        d
    };
    let l = dense(k).cholesky().expect("K positive definite").l();
    let li = l.try_inverse().unwrap();
    let eig = nalgebra::SymmetricEigen::new(&li * dense(m) * li.transpose());
    let mut f: Vec<f64> = eig
        .eigenvalues
        .iter()
        .map(|inv| (1.0 / inv.max(f64::MIN_POSITIVE)).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

/// A pad–sleeper chain: a rail made nearly rigid (EI × 1e9, 1 kg/m, clamped ends) over pads
/// `k_p` and sleepers `m_s` on ballast `k_b` to the ground.
fn chain(pad_mass: f64, matrix: &str) -> String {
    format!(
        r#"speed = 10.0
        [track]
        rail = {{ type = "euler-bernoulli", youngs_modulus = 2.059e20, second_moment = 3.217e-5, mass_per_length = 1.0 }}
        rail_element_length = 0.3
        rail_ends = "clamped"
        sleeper_mass = 125.0
        pad_mass = {pad_mass}
        pad_mass_matrix = "{matrix}"
        pad = {{ type = "kelvin-voigt", stiffness = 6.5e7 }}
        ballast = {{ type = "kelvin-voigt", stiffness = 1.3775e8 }}
        [[zones]]
        name = "embankment"
        length = 6.0
        [[loads]]
        type = "moving-force"
        load = 1.0
        [analysis]
        time_step = 1e-4
        duration = 1e-3"#
    )
}

#[test]
fn a_pad_sleeper_chain_rings_at_its_closed_form_frequency() {
    // With the rail held, each sleeper is a mass on two springs: ω² = (k_p + k_b)/m with
    // m = m_s + m_p/3 (the consistent bar's far-end share) or m_s + m_p/2 (lumped).
    let (kp, kb, ms, mp) = (6.5e7, 1.3775e8, 125.0, 40.0);
    for (matrix, share) in [("consistent", 1.0 / 3.0), ("lumped", 0.5)] {
        let s = parse(&chain(mp, matrix));
        let model = btcs::prepare(&s).unwrap().model;
        let sleepers = model.structure.masses.len();
        assert_eq!(sleepers, 10);
        let f = dense_frequencies(&model.structure.stiffness, &model.structure.mass);
        let exact = ((kp + kb) / (ms + share * mp)).sqrt() / (2.0 * std::f64::consts::PI);
        let worst = f[..sleepers].iter().map(|fi| (fi - exact).abs() / exact).fold(0.0, f64::max);
        println!(
            "{matrix} pad mass: {sleepers} sleeper modes within {worst:.2e} of {exact:.4} Hz; next {:.1} Hz",
            f[sleepers]
        );
        // The rail's residual compliance (EI × 1e9: ~1e-8 of the pads') and round-off:
        // measured 9.0e-9 (consistent), 6.8e-9 (lumped).
        common::check_error(&format!("pad–sleeper chain, {matrix}"), worst, 1e-5, 1e-7);
        assert!(f[sleepers] > 10.0 * exact, "the rail's own modes stay far above");
    }
    // Massless pads: the sleeper alone.
    let massless = parse(&chain(0.0, "consistent"));
    let model = btcs::prepare(&massless).unwrap().model;
    let f0 = dense_frequencies(&model.structure.stiffness, &model.structure.mass)[0];
    let exact = ((kp + kb) / ms).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((f0 - exact).abs() / exact < 1e-5, "{f0} vs {exact}");
}

#[test]
fn zone_layers_are_checked() {
    let bad = two_zones(
        r#"[zones.layers]
        pad = { type = "kelvin-voigt", stiffness = 1.2e8 }
        sleeper_mass = 150.0
        ballast = { type = "kelvin-voigt", stiffness = 2.4e8 }
        ballast_mass = 500.0"#,
        0.0,
    )
    .edit(
        "name = \"embankment\"\n        length = 6.0",
        "name = \"embankment\"\n        length = 6.0\n        layers = { pad = { type = \"kelvin-voigt\", stiffness = 1e8 }, deck_mass = 10.0 }",
    );
    let err =
        btcs::diagnostics::parse(&bad, "l.toml", btcs::diagnostics::Format::Toml).unwrap_err().to_string();
    for expected in [
        "zones[0].layers.deck_mass",
        "needs a deck below",
        "zones[1].layers.ballast_mass",
        "no block to carry this mass",
    ] {
        assert!(err.contains(expected), "missing `{expected}` in:\n{err}");
    }
}

#[test]
fn the_ballasted_deck_example_stands_on_its_layers() {
    // examples/track/ballasted-deck.toml at rest: the pads carry the rail, the car and the
    // upper half of their own weight (the consistent two-node mass puts m/3 + m/6 = m/2 of
    // each pad's weight on the rail); on the deck there is no subgrade and no block.
    let s = parse(include_str!("../examples/track/ballasted-deck.toml"));
    let out = btcs::statics::static_analysis(&s).unwrap();
    let p = &out.profile;
    let pads = p.layers.iter().filter(|l| l.layer == "pad").count() as f64;
    let total = |name: &str| p.layer_totals().into_iter().find(|t| t.0 == name).unwrap().1;
    let g = 9.81;
    let car = 0.5 * g * (48_000.0 + 2.0 * 3_200.0 + 4.0 * 2_400.0);
    let rail = g * 60.64 * 130.0;
    let expected = car + rail + pads * 0.5 * 0.9 * g;
    let e = (total("pad") - expected).abs() / expected;
    println!("pads carry {:.6e} N, expected {expected:.6e} N ({e:.1e})", total("pad"));
    common::check_error("pads carry rail, car and half their weight", e, 1e-9, 1e-12);
    assert!(
        !p.layers.iter().any(|l| l.layer == "subgrade" && l.x > 40.0 && l.x < 90.0),
        "no subgrade on the deck"
    );
    let blocks = btcs::prepare(&s).unwrap().model.structure.masses;
    assert!(!blocks.iter().any(|m| m.group == "ballast" && m.x > 40.0 && m.x < 90.0), "no block on the deck");
}
